import importlib
import json
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms_mission import api
from uvms_mission.cli import app
from uvms_mission.errors import InputError
from uvms_mission.runs.compare import DEFAULT_ATOL, DEFAULT_RTOL, compare_runs, compare_summaries, same_value
from uvms_mission.viz import RunData, read_run_data
from uvms_mission.viz.overlay_figures import overlay_figures, run_labels

ASSETS = Path(__file__).parent / "assets"
runner = CliRunner()


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("compare")
    fast, slow = root / "fast", root / "slow"
    common = ["simulation.duration=4"]
    api.run(ASSETS / "small.yaml", overrides=common, output=fast)
    api.run(ASSETS / "small.yaml", overrides=[*common, "tasks.position.gain=0.3"], output=slow)
    return fast, slow


def summaries(*run_dirs: Path) -> list[dict]:
    return [json.loads((run_dir / "summary.json").read_text()) for run_dir in run_dirs]


def test_comparison_sets_values_side_by_side_and_finds_the_differences(two_runs):
    fast, slow = two_runs
    comparison = compare_runs([fast, slow])
    values = {value.name: value for value in comparison.values}
    a, b = summaries(fast, slow)
    position = values["final.position"]
    assert position.values == [a["final"]["position"], b["final"]["position"]]
    assert position.differs and position.difference == pytest.approx(b["final"]["position"] - a["final"]["position"])
    assert values["provenance.overrides"].differs and values["provenance.mission_hash"].differs
    assert not values["mission"].differs and not values["steps"].differs and values["steps"].difference == 0
    assert values["completed"].difference is None  # booleans are not numbers to subtract
    differing = {value.name for value in comparison.differing()}
    assert "final.position" in differing and "mission" not in differing and "end_time" not in differing
    assert [name for name in values if name.startswith("entered.")] == ["entered.go", "entered.stop"]


def test_runs_of_different_missions_compare_on_the_union_of_their_values():
    first = {"mission": "a", "final": {"x": 1.0}, "phases": [{"name": "go", "entered_at": 0.0}]}
    second = {"mission": "b", "final": {"y": 2.0}, "phases": []}
    values = {value.name: value.values for value in compare_summaries([first, second])}
    assert values["final.x"] == [1.0, None] and values["final.y"] == [None, 2.0]
    assert values["entered.go"] == [0.0, None] and values["provenance.overrides"] == [None, None]


def test_compare_needs_two_run_directories(two_runs, tmp_path):
    with pytest.raises(InputError, match="two or more"):
        compare_runs([two_runs[0]])
    with pytest.raises(InputError, match="no such run directory"):
        compare_runs([two_runs[0], tmp_path / "nowhere"])


def test_compare_command_prints_the_differences(two_runs):
    fast, slow = two_runs
    result = runner.invoke(app, ["compare", str(fast), str(slow)])
    assert result.exit_code == 0, result.output
    rows = {line.split("│")[1].strip(): line for line in result.stdout.splitlines() if line.startswith("│")}
    a, b = summaries(fast, slow)
    assert f"{a['final']['position']:.4g}" in rows["final.position"]
    assert f"{b['final']['position'] - a['final']['position']:+.4g}" in rows["final.position"]
    assert "mission" not in rows and "equal quantities hidden" in result.stdout
    every = runner.invoke(app, ["compare", str(fast), str(slow), "--all"])
    assert "│ mission " in every.stdout and "hidden" not in every.stdout
    document = json.loads(runner.invoke(app, ["compare", str(fast), str(slow), "--json"]).stdout)
    assert document["runs"] == [str(fast), str(slow)]
    assert {"name": "steps", "values": [a["steps"], b["steps"]], "differs": False} in document["values"]
    single = runner.invoke(app, ["compare", str(fast)])
    assert single.exit_code == 2 and "two or more" in single.output


def test_overlay_figures_draw_each_run_per_column(two_runs):
    runs = [read_run_data(run_dir) for run_dir in two_runs]
    figures = overlay_figures(runs, ["y", "x.position"], ["fast", "slow"])
    assert list(figures) == ["overlay_y", "overlay_x.position"]
    axis = figures["overlay_x.position"].axes[0]
    assert [line.get_label() for line in axis.get_lines()] == ["fast", "slow"]
    assert axis.get_ylabel() == "x.position [m]"
    assert len({line.get_linestyle() for line in axis.get_lines()}) == 2  # coinciding curves both visible
    with pytest.raises(InputError, match=r"nope: no run has this column; valid choices: x, y, z"):
        overlay_figures(runs, ["nope"], ["fast", "slow"])


def made_run(folder: Path, overrides: list[str] | None, mission: str = "small", effective: str = "") -> RunData:
    """A run as read back: its overrides in the provenance, its effective mission in mission.yaml."""
    folder.mkdir(parents=True)
    (folder / "mission.yaml").write_text(effective)
    summary = {"mission": mission, **({} if overrides is None else {"provenance": {"overrides": overrides}})}
    return RunData(folder, {"t": np.zeros(1)}, ["go"], summary, {})


def test_overlay_labels_name_the_overrides_that_differ(two_runs, tmp_path):
    runs = [read_run_data(run_dir) for run_dir in two_runs]
    # small.yaml's position gain is 0.8 (the fast run keeps it); both ran with simulation.duration=4.
    assert run_labels(runs) == ["tasks.position.gain=0.8", "tasks.position.gain=0.3"]
    axis = overlay_figures(runs, ["z"])["overlay_z"].axes[0]
    assert [line.get_label() for line in axis.get_lines()] == ["tasks.position.gain=0.8", "tasks.position.gain=0.3"]
    effective = "tasks:\n  position: {gain: 0.5}\nhierarchy: [position]\n"
    a = made_run(tmp_path / "a", ["tasks.position.gain=0.05", "simulation.dt=0.01"], effective=effective)
    b = made_run(tmp_path / "b", ["simulation.dt=1e-2", "hierarchy.0=position"], effective=effective)
    c = made_run(tmp_path / "c", ["tasks.extra.type=altitude"], effective=effective)
    # hierarchy.0 is "position" in every run (set or effective): not named; 0.01 and 1e-2 are one value.
    assert run_labels([a, b, c]) == [
        "tasks.position.gain=0.05, simulation.dt=0.01, tasks.extra.type unset",
        "tasks.position.gain=0.5, simulation.dt=1e-2, tasks.extra.type unset",
        "tasks.position.gain=0.5, simulation.dt unset, tasks.extra.type=altitude",
    ]


def test_overlay_labels_fall_back_to_the_folder_when_nothing_differs(tmp_path):
    same = [made_run(tmp_path / name, ["simulation.dt=0.01"]) for name in ("first", "second")]
    assert run_labels(same) == ["first", "second"]
    repeated = [made_run(tmp_path / name / "latest", []) for name in ("ex3", "ex4")]
    assert run_labels(repeated) == [str(tmp_path / "ex3" / "latest"), str(tmp_path / "ex4" / "latest")]
    twins = [
        made_run(tmp_path / name, [f"tasks.position.gain={gain}"]) for name, gain in (("p", 1), ("q", 1), ("r", 2))
    ]
    assert run_labels(twins) == ["tasks.position.gain=1 (p)", "tasks.position.gain=1 (q)", "tasks.position.gain=2"]
    other = made_run(tmp_path / "other", None, mission="ex4")  # written before provenance, another mission
    assert run_labels([same[0], other]) == ["small, simulation.dt=0.01", "ex4, simulation.dt unset"]


def test_compare_commands_legends_name_the_overrides_the_table_the_folders(two_runs, tmp_path, monkeypatch):
    run_figures = importlib.import_module("uvms_mission.viz.run_figures")  # the package names a function so
    saved = {}
    original = run_figures.save_figures
    monkeypatch.setattr(run_figures, "save_figures", lambda figures, *a: saved.update(figures) or original(figures, *a))
    fast, slow = two_runs
    result = runner.invoke(app, ["compare", str(fast), str(slow), "-c", "z", "-o", str(tmp_path / "f")])
    assert result.exit_code == 0, result.output
    axis = saved["overlay_z"].axes[0]
    assert [text.get_text() for text in axis.get_legend().get_texts()] == [
        "tasks.position.gain=0.8",
        "tasks.position.gain=0.3",
    ]
    assert str(fast) in result.stdout and str(slow) in result.stdout  # the table's columns


def test_compare_command_writes_overlay_figures(two_runs, tmp_path):
    fast, slow = two_runs
    out = tmp_path / "figures"
    result = runner.invoke(app, ["compare", str(fast), str(slow), "--columns", "z,x.position", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert sorted(path.name for path in out.iterdir()) == ["overlay_x.position.png", "overlay_z.png"]
    assert (out / "overlay_z.png").read_bytes().startswith(b"\x89PNG")
    bad = runner.invoke(app, ["compare", str(fast), str(slow), "-c", "nope"])
    assert bad.exit_code == 2 and "--columns: nope: no run has this column" in bad.output


def test_compare_without_matplotlib_prints_the_table_and_says_what_to_install(two_runs, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    fast, slow = two_runs
    result = runner.invoke(app, ["compare", str(fast), str(slow), "-c", "z", "-o", str(tmp_path / "f")])
    assert result.exit_code == 1
    assert "final.position" in result.stdout and "pip install 'uvms-mission[plot]'" in result.stderr


@pytest.mark.parametrize(
    ("a", "b", "tolerances", "same"),
    [
        (1.234, 1.234 + 6.5e-12, {}, True),  # rounding noise
        (1.234, 1.234 * (1 + 2e-9), {}, False),  # beyond the relative tolerance
        (0.0, 5e-13, {}, True),  # near zero: the absolute floor
        (0.0, 1e-11, {}, False),
        (1.234, 1.234 + 6.5e-12, {"rtol": 0.0, "atol": 0.0}, False),  # exact when asked
        (100.0, 101.0, {"rtol": 0.01}, True),
        (float("nan"), float("nan"), {}, True),
        (float("nan"), 1.0, {}, False),
        (3, 3, {}, True),
        ([1.0, 2.0], [1.0, 2.0 + 1e-13], {}, True),
        ([1.0, 2.0], [1.0], {}, False),
        (True, False, {}, False),
        ("abc", "abc", {}, True),
        (None, 0.0, {}, False),
    ],
)
def test_numbers_are_equal_within_the_tolerances(a, b, tolerances, same):
    assert same_value(a, b, **tolerances) is same
    assert same_value(b, a, **tolerances) is same


def test_rounding_noise_is_not_a_difference(two_runs, tmp_path):
    fast, _ = two_runs
    noisy = tmp_path / "noisy"
    shutil.copytree(fast, noisy)
    summary = json.loads((noisy / "summary.json").read_text())
    summary["min_altitude"] += 6.5e-12
    (noisy / "summary.json").write_text(json.dumps(summary))
    assert "min_altitude" not in {value.name for value in compare_runs([fast, noisy]).differing()}
    exact = compare_runs([fast, noisy], rtol=0.0, atol=0.0)
    assert "min_altitude" in {value.name for value in exact.differing()}
    result = runner.invoke(app, ["compare", str(fast), str(noisy)])
    assert result.exit_code == 0 and "│ min_altitude" not in result.stdout
    assert "numbers equal within --rtol 1e-09, --atol 1e-12" in result.stdout
    strict = runner.invoke(app, ["compare", str(fast), str(noisy), "--rtol", "0", "--atol", "0"])
    assert strict.exit_code == 0 and "│ min_altitude" in strict.stdout
    document = json.loads(runner.invoke(app, ["compare", str(fast), str(noisy), "--json", "--rtol", "1e-6"]).stdout)
    assert (document["rtol"], document["atol"]) == (1e-6, DEFAULT_ATOL)
    bad = runner.invoke(app, ["compare", str(fast), str(noisy), "--rtol", "-1"])
    assert bad.exit_code == 2 and "--rtol" in bad.output
    with pytest.raises(InputError, match="rtol: must be a number >= 0"):
        compare_runs([fast, noisy], rtol=-1.0)


def test_the_compare_commands_help_gives_the_librarys_tolerances():
    text = " ".join(runner.invoke(app, ["compare", "--help"]).stdout.replace("│", " ").split())
    assert [float(value) for value in re.findall(r"\(default ([-+.e0-9]+)\)", text)] == [DEFAULT_RTOL, DEFAULT_ATOL]
