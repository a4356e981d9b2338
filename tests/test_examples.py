import json
import re
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from uvms_mission import api
from uvms_mission.cli import app
from uvms_mission.errors import InputError, OutputExistsError, UnknownNameError
from uvms_mission.formats.examples import EXAMPLES_DIR, examples, find_example, header_description, resolve_input
from uvms_mission.formats.examples import write_new_mission as write_new

REPO = Path(__file__).parent.parent
runner = CliRunner()


def test_the_examples_are_the_repository_missions_folder():
    # One source: the package's examples are missions/ itself, not a copy of it.
    assert EXAMPLES_DIR.resolve() == (REPO / "missions").resolve()
    shipped = {example.path.relative_to(EXAMPLES_DIR).as_posix() for example in examples()}
    in_repo = {path.relative_to(REPO / "missions").as_posix() for path in (REPO / "missions").rglob("*.yaml")}
    assert shipped == in_repo


def test_every_example_has_a_unique_name_and_a_one_sentence_description():
    names = [example.name for example in examples()]
    assert len(names) == len(set(names))
    for example in examples():
        assert example.description.startswith("Exercise ") and example.description.endswith("."), example
        assert "\n" not in example.description and "$schema" not in example.description
    assert find_example("ex3").description == "Exercise 3.1 - navigation, then landing aligned to the rock (ROBUST)."
    assert {e.kind for e in examples()} == {"mission", "variant", "sweep", "study"}


def test_header_description_joins_a_sentence_over_lines():
    text = "# yaml-language-server: $schema=x.json\n# First line of it,\n# ends here. Not this.\n# Nor this.\nname: a\n"
    assert header_description(text) == "First line of it, ends here. Not this."
    assert header_description("name: a\n") == ""


def test_find_example_by_name_file_name_or_folder():
    assert find_example("ex3").path == EXAMPLES_DIR / "ex3.yaml"
    assert find_example("ex3.yaml").name == "ex3"
    assert find_example("variants/ex3_tool_only").kind == "variant"
    assert find_example("ex3_alignment_gain", missions=False).kind == "sweep"
    with pytest.raises(UnknownNameError, match=r"valid choices: ex1, ex1_2, "):
        find_example("ex9")
    with pytest.raises(UnknownNameError):
        find_example("ex3_alignment_gain")  # a sweep is not a mission


def test_resolve_prefers_a_file_then_an_example(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_input(Path("ex3")) == (EXAMPLES_DIR / "ex3.yaml", find_example("ex3"))
    Path("ex3").mkdir()  # a folder of that name is no mission file: the example still wins
    assert resolve_input(Path("ex3"))[1] is not None
    Path("ex3.yaml").write_text("name: mine\n")
    assert resolve_input(Path("ex3.yaml")) == (Path("ex3.yaml"), None)
    assert resolve_input(Path("sub/ex9.yaml")) == (Path("sub/ex9.yaml"), None)
    with pytest.raises(InputError, match="nor a shipped example of that name; valid examples: ex1, "):
        resolve_input(Path("ex9"))


def test_a_name_too_long_to_look_up_is_an_input_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    name = "a" * 300  # longer than a file name may be: looking it up fails with ENAMETOOLONG
    assert resolve_input(Path(name)) == (Path(name), None)
    for command in (["run", name, "-q", "-o", "out"], ["validate", name], ["sweep", name, "--dry-run"]):
        result = runner.invoke(app, command)
        assert result.exit_code == 2, (command, result.output, result.exception)
        assert "cannot read file" in result.output
    assert list(tmp_path.iterdir()) == []


def test_examples_command_lists_names_and_descriptions():
    result = runner.invoke(app, ["examples"])
    assert result.exit_code == 0
    for example in examples():
        assert any(example.name in line and example.description in line for line in result.stdout.splitlines())


def test_new_writes_a_commented_mission_that_validates(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["new", "mine", "--from", "ex3"])
    assert result.exit_code == 0, result.output
    text = Path("mine.yaml").read_text()
    assert yaml.safe_load(text)["name"] == "mine"
    original = find_example("ex3").path.read_text()
    header = [line for line in original.splitlines() if line.startswith("#") and "$schema" not in line]
    assert all(line in text for line in header)  # the example's comments come along
    schema = re.match(r"# yaml-language-server: \$schema=(\S+)\n", text)
    assert schema and Path(schema.group(1)).is_file()
    assert json.loads(Path(schema.group(1)).read_text())["title"] == "MissionSpec"
    api.compile(api.load("mine.yaml"))
    assert runner.invoke(app, ["validate", "mine.yaml"]).exit_code == 0


def test_new_never_overwrites_and_names_valid_templates(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("mine.yaml").write_text("# mine\n")
    result = runner.invoke(app, ["new", "mine"])
    assert result.exit_code == 1 and "already exists" in result.output
    assert Path("mine.yaml").read_text() == "# mine\n"
    with pytest.raises(OutputExistsError):
        write_new("mine.yaml", "ex1")
    bad = runner.invoke(app, ["new", "other", "--from", "ex3_alignment_gain"])
    assert bad.exit_code == 2 and "valid choices: ex1, " in bad.output and not Path("other.yaml").exists()
    nested = runner.invoke(app, ["new", "sub/deep", "--from", "ex1"])
    assert nested.exit_code == 0 and yaml.safe_load(Path("sub/deep.yaml").read_text())["name"] == "deep"


def test_run_and_sweep_take_an_example_name_and_say_so(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["run", "ex3", "-q", "-o", "out", "--set", "simulation.duration=1"])
    assert result.exit_code == 0, result.output
    assert "using the shipped example ex3" in result.stderr and result.stdout == ""
    summary = json.loads(Path("out/summary.json").read_text())
    assert summary["mission"] == "ex3" and summary["provenance"]["mission_file"] == str(
        find_example("ex3").path.resolve()
    )
    sweep = runner.invoke(app, ["sweep", "ex3_alignment_gain", "--dry-run"])
    assert sweep.exit_code == 0 and "using the shipped example ex3_alignment_gain" in sweep.stderr
    assert "0.05" in sweep.stdout  # the sweep's mission: ../ex3.yaml resolved next to the shipped sweep
    missing = runner.invoke(app, ["run", "ex9"])
    assert missing.exit_code == 2 and "valid examples: ex1, " in missing.stderr
