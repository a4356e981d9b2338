import json
from pathlib import Path

import pytest

from uvms_mission.api import compile as compile_mission
from uvms_mission.errors import InputError
from uvms_mission.mission.loader import load_mission
from uvms_mission.mission.schema import mission_json_schema
from uvms_mission.tasks import task_types

ASSETS = Path(__file__).parent / "assets"
REPO = Path(__file__).parent.parent
BROKEN = sorted((ASSETS / "broken").glob("*.yaml"))


def _problems(path, overrides=()):
    with pytest.raises(InputError) as caught:
        compile_mission(load_mission(path, overrides))
    return [str(problem) for problem in caught.value.problems]


@pytest.mark.parametrize("path", BROKEN, ids=lambda path: path.stem)
def test_broken_file_reports_the_expected_line(path):
    # {task_types}: the registered task types, as the message lists them.
    expected = path.read_text().splitlines()[0].removeprefix("# expect: ")
    expected = expected.replace("{task_types}", ", ".join(sorted(task_types())))
    assert f"{path}:{expected}" in _problems(path)


def test_every_problem_is_reported_at_once(tmp_path):
    mission = tmp_path / "many.yaml"
    mission.write_text(
        "name: many\nrobot: robust\nenvironment: robust_site\nsimulation: {dt: 0, duration: -1}\n"
        "initial_state: {pose: [0, 0, -35]}\n"
        "tasks: {p: {type: vehicle_position, target: [0, 0, -36]}}\nhierarchy: [p]\n"
    )
    problems = _problems(mission)
    assert any("simulation.dt" in p for p in problems)
    assert any("simulation.duration" in p for p in problems)
    assert any("initial_state.pose" in p for p in problems)


def test_overrides_are_typed_and_validated():
    loaded = load_mission(
        ASSETS / "small.yaml",
        ["simulation.duration=5", "tasks.position.gain=0.3", "initial_state.pose=[1, 2, -30, 0, 0, pi/2]"],
    )
    assert loaded.spec.simulation.duration == 5
    assert loaded.spec.tasks["position"].gain == 0.3
    assert loaded.spec.initial_state.pose[5] == pytest.approx(1.5707963267948966)
    problems = _problems(ASSETS / "small.yaml", ["simulation.dt=fast"])
    assert any("simulation.dt" in p and "number" in p for p in problems)
    # A bad overridden value is blamed on --set, not on the file line it replaced.
    problems = _problems(ASSETS / "small.yaml", ["simulation.dt=-1", "tasks.position.gainx=1"])
    assert problems == [
        "--set: simulation.dt: Input should be greater than 0",
        "--set: tasks.position.gainx: unknown field",
    ]
    with pytest.raises(InputError, match=r"dotted\.path=value"):
        load_mission(ASSETS / "small.yaml", ["simulation.duration"])
    with pytest.raises(InputError, match="out of range"):
        load_mission(ASSETS / "small.yaml", ["hierarchy.9=position"])


def test_unknown_robot_and_site_list_choices(tmp_path):
    problems = _problems(ASSETS / "small.yaml", ["robot=nautilus", "environment=moon"])
    assert any("robot" in p and "dexrov, robust" in p for p in problems)
    assert any("environment" in p and "dexrov_site, robust_site" in p for p in problems)


def test_shipped_missions_are_valid():
    for path in sorted((REPO / "missions").rglob("*.yaml")):
        if "sweeps" in path.parts:
            continue
        text = path.read_text()
        header = text.splitlines()[0]
        assert header.startswith("# yaml-language-server: $schema="), path
        assert (path.parent / header.split("=", 1)[1]).resolve() == REPO / "schemas" / "mission.schema.json", path
        compile_mission(load_mission(path))


def test_committed_json_schema_is_current():
    committed = json.loads((REPO / "schemas" / "mission.schema.json").read_text())
    assert committed == mission_json_schema(include_plugins=False), (
        "regenerate with: uvms schema --builtin > schemas/mission.schema.json"
    )
