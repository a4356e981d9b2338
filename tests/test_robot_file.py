import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import changed_copy
from uvms_mission.errors import InputError
from uvms_mission.formats.robot_file import BUILTIN_ROBOTS_DIR, load_robot

ROBUST = yaml.safe_load((BUILTIN_ROBOTS_DIR / "robust.yaml").read_text())


def _robot_file(tmp_path: Path, change) -> Path:
    return changed_copy(BUILTIN_ROBOTS_DIR / "robust.yaml", change, tmp_path / "robot.yaml")


def _problems(path: Path) -> list[str]:
    with pytest.raises(InputError) as caught:
        load_robot(path)
    return [str(problem) for problem in caught.value.problems]


def test_velocity_limits_one_for_all_or_one_per_joint(tmp_path):
    def limits(joint):
        return lambda data: data.update(velocity_limits={"joint": joint, "linear": 0.5, "angular": 0.2})

    robot = load_robot(_robot_file(tmp_path, limits(0.3)))
    np.testing.assert_array_equal(robot.velocity_limits.joint, np.full(7, 0.3))
    robot = load_robot(_robot_file(tmp_path, limits([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])))
    assert robot.velocity_limits.joint[6] == 0.7 and robot.velocity_limits.linear == 0.5


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (
            lambda d: d.update(velocity_limits={"joint": [0.1, 0.2]}),
            r"velocity_limits\.joint: has 2 entries; the arm has 7",
        ),
        (lambda d: d.update(velocity_limits={"joint": 0}), r"velocity_limits\.joint: .*greater than 0"),
        (lambda d: d.update(velocity_limits={"joint": [0.1] * 6 + [0]}), r"velocity_limits\.joint\[6\]: .*positive"),
        (lambda d: d.update(velocity_limits={"joint": float("nan")}), r"velocity_limits\.joint: .*finite number"),
        (lambda d: d.update(velocity_limits={"linear": -1}), r"velocity_limits\.linear: .*greater than 0"),
        (lambda d: d.update(velocity_limits={"angular": float("inf")}), r"velocity_limits\.angular: .*finite"),
        (lambda d: d["arm"]["dh"]["d"].__setitem__(2, float("nan")), r"arm\.dh\.d\[2\]: .*finite number"),
        (lambda d: d["arm"]["dh"]["a"].pop(), r"arm\.dh\.a: has 6 entries; the arm has 7 joints"),
        (lambda d: d["arm"].update(q0=[float("inf")] * 7), r"arm\.q0\[0\]: .*finite number"),
        (lambda d: d["arm"]["joint_limits"]["min"].__setitem__(3, 0.5), r"arm\.joint_limits\.min\[3\]: joint 4: min"),
        (lambda d: d["mounting"].update(xyz=[0, float("nan"), 0]), r"mounting\.xyz\[1\]: .*finite"),
        (lambda d: d["altitude_sensor"].update(range=float("inf")), r"altitude_sensor\.range: .*finite"),
        (lambda d: d["arm"]["dh"].update(d=[0.1] * 65), r"arm\.dh\.d: List should have at most 64 items"),
    ],
)
def test_robot_files_are_checked_for_sense(tmp_path, change, expected):
    path = _robot_file(tmp_path, change)
    problems = _problems(path)
    assert any(re.search(expected, p) for p in problems), problems
    assert all(p.startswith(f"{path}:") for p in problems)


def test_a_robot_may_have_no_arm_joints():
    robot = load_robot("bluerov2_heavy")
    assert robot.joint_count == 0 and robot.control_size == 6
    np.testing.assert_allclose(robot.vTb[:3, 3], [0.2285, 0.0, -0.127])
