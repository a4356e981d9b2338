"""Adding task types: a module registered in code, and a plug-in distribution with an entry point.

The plug-ins used here are the documentation's own examples (their ``pyproject.toml`` entry point
and modules are read from docs/plugins.md, tests/doc_blocks.py), so they are exercised as written.
"""

import importlib
import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tests import test_tasks
from tests.doc_blocks import marked_block
from uvms_mission import api
from uvms_mission.formats.mission.schema import mission_json_schema
from uvms_mission.tasks import TaskDeclarationError, register, registered, task_class
from uvms_mission.tasks.registry import unregister
from uvms_mission.testing import check_task_type

MISSION = """\
name: depth_hold
robot: robust
environment: robust_site
simulation: {duration: 20}
initial_state: {pose: [8.5, 38.5, -36, 0, 0, 0]}
tasks:
  horizontal: {type: horizontal_attitude}
  depth: {type: depth, depth: -34.0, gain: 0.5, max_speed: 0.3}
  heading: {type: vehicle_orientation, target: [0, 0, 0.5]}
hierarchy: [horizontal, depth, heading]
actions: {hold: [horizontal, depth, heading]}
phases:
  - {name: hold, action: hold, until: {error_below: {task: depth, value: 0.01}}}
"""


@pytest.fixture
def depth_module(tmp_path, monkeypatch):
    """The documented plug-in module, importable from a temporary folder."""
    (tmp_path / "uvms_depth.py").write_text(marked_block("plugin-module"), encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("uvms_depth")
    yield module
    unregister("depth")
    sys.modules.pop("uvms_depth", None)


def test_a_type_registered_in_code_runs_a_mission_and_passes_the_generated_checks(depth_module, tmp_path):
    register(depth_module.Depth)
    assert task_class("depth") is depth_module.Depth
    check_task_type(depth_module.Depth)
    test_tasks.test_constructor_checks_each_parameter("depth")
    test_tasks.test_repr_shows_every_argument_with_its_value("depth")
    mission = tmp_path / "depth.yaml"
    mission.write_text(MISSION, encoding="utf-8")
    result = api.run(mission)
    assert result.summary["engine"] == "python"
    assert result.summary["completed"]
    assert result.summary["final"]["depth"] < 0.01
    assert result.column("z")[-1] == pytest.approx(-34.0, abs=0.01)
    # The mission schema now knows the type, and editors are told its parameters.
    schema = json.dumps(mission_json_schema())
    assert '"DepthSpec"' in schema and "world z to hold" in schema
    assert '"DepthSpec"' not in json.dumps(mission_json_schema(include_plugins=False))


def test_a_name_taken_by_another_type_is_refused(depth_module):
    clash = type("Clash", (depth_module.Depth,), {"name": "altitude"})
    with pytest.raises(TaskDeclarationError, match="'altitude' is already registered by uvms-mission"):
        register(clash)
    incomplete = type("Incomplete", (depth_module.Depth,), {"name": "incomplete", "unit": ""})
    with pytest.raises(TaskDeclarationError, match="unit"):
        register(incomplete)


def _distribution(site: Path, name: str, entry_points: str, modules: dict[str, str]) -> None:
    """A minimal installed distribution: a dist-info folder with an entry-point file, and its modules."""
    info = site / f"{name.replace('-', '_')}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(entry_points, encoding="utf-8")
    for module, text in modules.items():
        (site / f"{module}.py").write_text(text, encoding="utf-8")


def _uvms(arguments: list[str], site: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    environment = {**os.environ, "PYTHONPATH": str(site), "COLUMNS": "200"}
    command = [sys.executable, "-m", "uvms_mission", *arguments]
    return subprocess.run(command, cwd=cwd, env=environment, capture_output=True, text=True, timeout=600)


def test_an_installed_plugin_is_listed_validated_and_run(tmp_path):
    pyproject = marked_block("plugin-pyproject")
    entry_point = re.search(r'\[project\.entry-points\."uvms_mission\.tasks"\]\s*\n(\w+) = "([\w.:]+)"', pyproject)
    assert entry_point, "the documented pyproject.toml declares the entry point"
    site = tmp_path / "site"
    _distribution(
        site,
        "uvms-depth",
        f"[uvms_mission.tasks]\n{entry_point.group(1)} = {entry_point.group(2)}\n",
        {"uvms_depth": marked_block("plugin-module")},
    )
    (tmp_path / "depth.yaml").write_text(MISSION, encoding="utf-8")
    listing = _uvms(["tasks"], site, tmp_path)
    assert listing.returncode == 0, listing.stderr
    assert re.search(r"depth\s+│\s+uvms-depth", listing.stdout)
    schema = _uvms(["schema"], site, tmp_path)
    assert "DepthSpec" in schema.stdout
    run = _uvms(["run", "depth.yaml", "-o", "out", "-q"], site, tmp_path)
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["engine"] == "python" and summary["completed"]


def test_a_broken_plugin_is_one_line_and_the_rest_works(tmp_path):
    site = tmp_path / "site"
    _distribution(
        site,
        "uvms-broken",
        "[uvms_mission.tasks]\nbroken = uvms_broken:Broken\n",
        {"uvms_broken": "import a_module_that_does_not_exist\n"},
    )
    listing = _uvms(["tasks"], site, tmp_path)
    assert listing.returncode == 0
    lines = [line for line in listing.stderr.splitlines() if line.strip()]
    assert lines == ["plug-in broken: ModuleNotFoundError: No module named 'a_module_that_does_not_exist'"]
    assert "vehicle_position" in listing.stdout
    (tmp_path / "ok.yaml").write_text(
        textwrap.dedent(MISSION).replace(
            "depth: {type: depth, depth: -34.0, gain: 0.5, max_speed: 0.3}", "depth: {type: altitude, target: 2.0}"
        ),
        encoding="utf-8",
    )
    validate = _uvms(["validate", "ok.yaml"], site, tmp_path)
    assert validate.returncode == 0, validate.stderr


def test_builtin_types_come_from_uvms_mission():
    entries = registered(include_plugins=False)
    assert len(entries) == 13
    assert {entry.source for entry in entries.values()} == {"uvms-mission"}
    assert all(entry.cls.compiled is not None for entry in entries.values())
    assert np.all([entry.builtin for entry in entries.values()])


TOOL_ABOVE_MISSION = """\
name: tool_above_plane
robot: robust
environment: robust_site
simulation: {duration: 8}
initial_state: {pose: [8.5, 38.5, -36, 0, 0, 0]}
tasks:
  above: {type: tool_above, plane: -37.2, minimum: 0.5, buffer: 0.2, gain: 1.0}
  reach: {type: tool_position, goal: {position: [9.5, 38.5, -39.5]}, gain: 0.4, max_speed: 0.3}
hierarchy: [above, reach]
actions: {all: [above, reach]}
phases:
  - {name: reach, action: all}
"""


def _compiled_plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, without_needs: bool):  # type: ignore[no-untyped-def]
    source = marked_block("plugin-compiled")
    if without_needs:
        source, removed = re.subn(r"\n    needs = NEEDS_TOOL_JACOBIAN\n", "\n", source)
        assert removed == 1
    folder = tmp_path / name
    folder.mkdir()
    (folder / f"{name}.py").write_text(source, encoding="utf-8")
    monkeypatch.syspath_prepend(str(folder))
    return importlib.import_module(name)


@pytest.mark.parametrize("without_needs", [False, True], ids=["as written", "needs removed"])
def test_the_documented_compiled_plugin_runs_compiled_and_reads_what_it_uses(tmp_path, monkeypatch, without_needs):
    module = _compiled_plugin(tmp_path, monkeypatch, f"uvms_tool_above_{int(without_needs)}", without_needs)
    try:
        register(module.ToolAbove)
        # Whatever the declaration says, what the measurement reads is computed for it.
        assert module.ToolAbove.needs & 1
        check_task_type(module.ToolAbove)
        mission = tmp_path / "above.yaml"
        mission.write_text(TOOL_ABOVE_MISSION, encoding="utf-8")
        result = api.run(mission)
    finally:
        unregister("tool_above")
    assert result.summary["engine"] == "compiled"
    # The goal is 2.3 m below the plane: the bound holds the tool above it (within the buffer's
    # ramp), where a task blind to its Jacobian would let it sink to the goal.
    height = result.column("tool_z") - (-37.2)
    assert height.min() > 0.3
    assert result.column("A.above").max() > 0.5


def test_a_new_task_package_installs_and_passes_its_checks(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from uvms_mission.cli import app

    runner = CliRunner()
    here = tmp_path / "work"
    here.mkdir()
    monkeypatch.chdir(here)
    done = runner.invoke(app, ["new", "hold_depth", "--task"])
    assert done.exit_code == 0, done.output
    folder = here / "uvms-hold-depth"
    again = runner.invoke(app, ["new", "hold_depth", "--task"])
    assert again.exit_code != 0 and "already exists" in again.output
    wrong = runner.invoke(app, ["new", "Hold-Depth", "--task"])
    assert wrong.exit_code == 2 and "--task" in wrong.output
    site = tmp_path / "site"
    install = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "--target",
            str(site),
            str(folder),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert install.returncode == 0, install.stderr
    # Installed, its entry point names the type, and its own test passes.
    listing = _uvms(["tasks"], site, tmp_path)
    assert re.search(r"hold_depth\s+│\s+uvms-hold-depth", listing.stdout), listing.stdout
    test = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(folder / "tests")],
        env={**os.environ, "PYTHONPATH": str(site)},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert test.returncode == 0, test.stdout + test.stderr


def test_a_mission_using_a_broken_plugins_type_names_the_plugin_and_its_error(tmp_path):
    site = tmp_path / "site"
    _distribution(
        site,
        "uvms-depth",
        "[uvms_mission.tasks]\ndepth = uvms_depth:Depth\n",
        {"uvms_depth": "import a_module_that_does_not_exist\n"},
    )
    reason = "plug-in depth failed to load: ModuleNotFoundError: No module named 'a_module_that_does_not_exist'"
    (tmp_path / "depth.yaml").write_text(MISSION, encoding="utf-8")
    for command in (["validate", "depth.yaml"], ["run", "depth.yaml", "-o", "out", "-q"]):
        done = _uvms(command, site, tmp_path)
        assert done.returncode == 2, done.stderr
        expected = f"depth.yaml:8:11: tasks.depth.type: task type 'depth' is not available: {reason}; valid choices: "
        assert done.stderr.splitlines()[0].startswith(expected + "alignment, altitude,"), done.stderr
        assert "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()
    # A type no plug-in is named after: every failed plug-in is listed with the valid choices.
    (tmp_path / "typo.yaml").write_text(MISSION.replace("type: depth,", "type: dept,"), encoding="utf-8")
    done = _uvms(["validate", "typo.yaml"], site, tmp_path)
    assert done.returncode == 2
    message = done.stderr.splitlines()[0]
    assert message.startswith("typo.yaml:8:11: tasks.depth.type: unknown task type 'dept'; valid choices: alignment,")
    assert message.endswith(f"vehicle_velocity (not loaded: {reason})")


def test_a_mission_of_built_in_types_is_validated_without_importing_plugins(tmp_path):
    site = tmp_path / "site"
    marker = tmp_path / "imported"
    module = f"import pathlib\npathlib.Path({str(marker)!r}).touch()\n" + marked_block("plugin-module")
    _distribution(site, "uvms-depth", "[uvms_mission.tasks]\ndepth = uvms_depth:Depth\n", {"uvms_depth": module})
    builtin = MISSION.replace("type: depth, depth: -34.0,", "type: altitude, target: 2.0,")
    (tmp_path / "builtin.yaml").write_text(builtin, encoding="utf-8")
    assert _uvms(["validate", "builtin.yaml"], site, tmp_path).returncode == 0
    assert not marker.exists()  # a built-in name cannot be a plug-in's: no plug-in was looked for
    (tmp_path / "depth.yaml").write_text(MISSION, encoding="utf-8")
    done = _uvms(["validate", "depth.yaml"], site, tmp_path)
    assert done.returncode == 0, done.stderr
    assert marker.exists()
