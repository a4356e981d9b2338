"""The mission's plant field: kinematic by default and unchanged, dynamic with overrides, located errors."""

import re
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import changed_copy
from uvms_mission.api import compile, load
from uvms_mission.errors import InputError
from uvms_mission.runs.provenance import mission_hash
from uvms_mission.runs.results import effective_mission_text

REPO = Path(__file__).parent.parent
SHIPPED = sorted((REPO / "missions").glob("*.yaml")) + sorted((REPO / "missions" / "variants").glob("*.yaml"))


def test_the_kinematic_default_leaves_the_mission_as_it_was():
    mission = load(REPO / "missions" / "ex6.yaml")
    assert mission.spec.plant == "kinematic"
    assert "plant" not in mission.spec.model_dump()
    assert "plant" not in effective_mission_text(mission.record())
    assert compile(mission).plant is None
    assert mission_hash(load(REPO / "missions" / "ex6.yaml", ["plant=kinematic"]).record()) == mission_hash(
        mission.record()
    )


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_every_shipped_mission_validates_with_the_dynamic_plant(path):
    plan = compile(load(path, ["plant=dynamic"]))
    assert plan.plant is not None and plan.plant.sub_steps >= 1
    assert len(plan.plant.profile.thrusters) == 8


def test_overrides_reach_the_plan():
    overrides = [
        "plant.profile=bluerov2_heavy",
        "plant.sub_steps=4",
        "plant.controller.bandwidth=1.5",
        "plant.controller.feed_forward=false",
        "plant.thrusters.force_max=20",
        "plant.thrusters.time_constant=[0.1, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2, 0.2]",
        "plant.arm_servo.speed_limit=0.4",
        "plant.arm_servo.time_constant=0.02",
    ]
    plant = compile(load(REPO / "missions" / "ex6.yaml", overrides)).plant
    assert plant.profile.name == "bluerov2_heavy" and plant.sub_steps == 4
    assert not plant.profile.controller.feed_forward
    inertia = np.diag(plant.profile.mass_matrix)
    np.testing.assert_allclose(plant.profile.controller.ki, 1.5**2 * inertia)
    assert {t.force_max for t in plant.profile.thrusters} == {20.0}
    assert plant.profile.thrusters[0].force_min == -30.0  # only force_max was given
    assert [t.time_constant for t in plant.profile.thrusters][3:5] == [0.1, 0.2]
    np.testing.assert_array_equal(plant.arm_servo.speed_limits, np.full(7, 0.4))
    assert plant.arm_servo.time_constant == 0.02


def _mission_file(tmp_path: Path, plant) -> Path:
    return changed_copy(
        REPO / "missions" / "ex6.yaml", lambda data: data.update(plant=plant), tmp_path / "mission.yaml"
    )


def _problems(path: Path, overrides=()) -> list[str]:
    with pytest.raises(InputError) as caught:
        compile(load(path, list(overrides)))
    return [str(problem) for problem in caught.value.problems]


def test_gains_unstable_for_the_step_name_the_gain_and_the_largest_stable_step(tmp_path):
    path = _mission_file(tmp_path, {"controller": {"kp": [2e7, 6000, 11000, 2000, 3000, 1800]}})
    problems = _problems(path)
    assert len(problems) == 1, problems
    message = problems[0]
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if text.strip().startswith("kp:"))
    assert message.startswith(f"{path}:{line}:")
    match = re.search(r"surge velocity loop \(kp\[0\] = 2e\+07.*largest stable step is ([0-9.e-]+) s: set "
                      r"plant.sub_steps to (\d+) or more", message)  # fmt: skip
    assert match, message
    largest, needed = float(match.group(1)), int(match.group(2))
    assert needed == int(np.ceil(0.005 / largest))
    compile(load(path, [f"plant.sub_steps={needed + 1}"]))  # more sub-steps: stable


def test_profile_problems_and_sizes_are_located(tmp_path):
    path = _mission_file(tmp_path, {"profile": "nautilus", "thrusters": {"force_max": [10, 20]}})
    problems = _problems(path)
    assert any("plant.profile: unknown vehicle profile 'nautilus'" in p and "rexrov" in p for p in problems)
    path = _mission_file(tmp_path, {"thrusters": {"force_max": [10, 20]}, "arm_servo": {"speed_limit": [1, 2]}})
    problems = _problems(path)
    assert any("plant.thrusters.force_max: has 2 entries; give one, or one per thruster (8)" in p for p in problems)
    assert any("plant.arm_servo.speed_limit: has 2 entries; give one, or one per joint (7)" in p for p in problems)
    path = _mission_file(tmp_path, {"thrusters": {"force_min": -50, "force_max": 1e-9}})
    assert compile(load(path)).plant is not None  # a tiny limit is a choice, not an error
    infinite = _problems(path, ["plant.thrusters.force_max=.inf"])
    assert "plant.thrusters.force_max: expected a finite number" in infinite[0]


def test_a_profile_file_next_to_the_mission(tmp_path):
    profile = (REPO / "uvms_mission" / "data" / "vehicles" / "bluerov2_heavy.yaml").read_text()
    (tmp_path / "mine.yaml").write_text(profile.replace("name: bluerov2_heavy", "name: mine"))
    plan = compile(load(_mission_file(tmp_path, {"profile": "mine.yaml"})))
    assert plan.plant.profile.name == "mine"


def test_the_dynamic_plant_takes_currents_without_an_angular_part(tmp_path):
    path = _mission_file(tmp_path, "dynamic")
    problems = _problems(path, ["disturbances.0.amplitude=[0.5, 0.5, 0, 0, 0, 0.1]"])
    assert (
        len(problems) == 1
        and "disturbances[0].amplitude: with plant: dynamic a disturbance is a current" in problems[0]
    )
