"""Every task Jacobian against finite differences of its control variable along a random motion."""

import numpy as np
import pytest

from uvms_mission.environment import Environment, PlaneSeafloor
from uvms_mission.geometry import rotation_from_rpy, transform
from uvms_mission.integrators import integrate_exp
from uvms_mission.kinematics import Kinematics, State
from uvms_mission.mission.schema import TASK_SPECS
from uvms_mission.robot_file import load_robot
from uvms_mission.tasks import (
    TASK_TYPES,
    Activation,
    AlignmentTask,
    AltitudeTask,
    HorizontalAttitudeTask,
    JointLimitsTask,
    ManipulabilityTask,
    MinimumAltitudeTask,
    PreferredShapeTask,
    ToolOrientationTask,
    ToolPositionTask,
    VehicleNullVelocityTask,
    VehicleOrientationTask,
    VehiclePositionTask,
    VehicleVelocityTask,
)

ROBOT = load_robot("robust")
FLOOR = Environment("flat", PlaneSeafloor(-40.0))
H = 1e-6


def _snapshot(q, pose):
    return Kinematics(ROBOT, FLOOR, State(np.asarray(q, float), np.asarray(pose, float), np.zeros(6)))


def _moved(q, pose, ydot, step):
    return _snapshot(q + step * ydot[:7], integrate_exp(pose, ydot[7:], step))


def _states(count=8, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(-1.5, 1.0, size=7)
        pose = np.concatenate([np.array([3.0, -2.0, -35.0]) + rng.normal(size=3), rng.uniform(-0.4, 0.4, size=3)])
        yield q, pose, rng.normal(size=13)


def _angular_velocity(R_plus, R_minus, R0):
    dR = (R_plus - R_minus) / (2 * H) @ R0.T
    return np.array([dR[2, 1], dR[0, 2], dR[1, 0]])


def test_registry_and_schema_agree():
    assert set(TASK_TYPES) == set(TASK_SPECS)
    for name, cls in TASK_TYPES.items():
        assert cls.type_name == name
        assert cls.summary


@pytest.mark.parametrize(
    "task",
    [
        HorizontalAttitudeTask(gain=1.0),
        AlignmentTask(target=[10.0, 5.0, -39.0], gain=1.0),
        MinimumAltitudeTask(gain=1.0, activation=Activation("lower", lower=1.0, buffer=0.5)),
        AltitudeTask(target=0.1, gain=1.0),
        ManipulabilityTask(target=0.12, gain=1.0, activation=Activation("lower", lower=0.02, buffer=0.03)),
    ],
    ids=lambda task: task.type_name,
)
def test_scalar_task_jacobians(task):
    for q, pose, ydot in _states():
        state = task.evaluate(_snapshot(q, pose))
        numeric = (task.evaluate(_moved(q, pose, ydot, H)).value - task.evaluate(_moved(q, pose, ydot, -H)).value) / (
            2 * H
        )
        assert state.jacobian.shape == (1, 13)
        assert (state.jacobian @ ydot)[0] == pytest.approx(numeric, abs=1e-6)


@pytest.mark.parametrize("dofs", ["rotation", "translation"])
def test_alignment_partial_dofs_keep_their_block(dofs):
    full = AlignmentTask(target=[10.0, 5.0, -39.0], gain=1.0)
    partial = AlignmentTask(target=[10.0, 5.0, -39.0], gain=1.0, dofs=dofs)
    q, pose, _ = next(_states())
    J_full = full.evaluate(_snapshot(q, pose)).jacobian
    J_part = partial.evaluate(_snapshot(q, pose)).jacobian
    kept = slice(10, 13) if dofs == "rotation" else slice(7, 10)
    np.testing.assert_array_equal(J_part[:, kept], J_full[:, kept])
    assert np.count_nonzero(J_part) == np.count_nonzero(J_full[:, kept])


def test_vehicle_position_and_orientation_jacobians():
    position = VehiclePositionTask(target=[0.0, 0.0, -30.0], gain=1.0)
    orientation = VehicleOrientationTask(wRg=np.eye(3), gain=1.0)
    for q, pose, ydot in _states():
        plus, minus, here = _moved(q, pose, ydot, H), _moved(q, pose, ydot, -H), _snapshot(q, pose)
        linear = (plus.position_vehicle_in_world - minus.position_vehicle_in_world) / (2 * H)
        np.testing.assert_allclose(position.evaluate(here).jacobian @ ydot, linear, atol=1e-7)
        angular = _angular_velocity(plus.wRv, minus.wRv, here.wRv)
        np.testing.assert_allclose(orientation.evaluate(here).jacobian @ ydot, angular, atol=1e-7)


def test_tool_jacobians():
    goal = transform(rotation_from_rpy(0, np.pi, np.pi / 2), [1.0, 2.0, -38.0])
    position, orientation = ToolPositionTask(wTg=goal, gain=1.0), ToolOrientationTask(wTg=goal, gain=1.0)
    for q, pose, ydot in _states():
        plus, minus, here = _moved(q, pose, ydot, H), _moved(q, pose, ydot, -H), _snapshot(q, pose)
        linear_world = (plus.wTt[:3, 3] - minus.wTt[:3, 3]) / (2 * H)
        angular_world = _angular_velocity(plus.wTt[:3, :3], minus.wTt[:3, :3], here.wTt[:3, :3])
        np.testing.assert_allclose(here.wRv @ (position.evaluate(here).jacobian @ ydot), linear_world, atol=1e-7)
        np.testing.assert_allclose(here.wRv @ (orientation.evaluate(here).jacobian @ ydot), angular_world, atol=1e-7)


def test_tool_error_vanishes_at_the_goal():
    q, pose, _ = next(_states())
    here = _snapshot(q, pose)
    for cls in (ToolPositionTask, ToolOrientationTask):
        state = cls(wTg=here.wTt, gain=1.0).evaluate(here)
        assert state.value == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose(state.reference, 0.0, atol=1e-9)


def test_joint_tasks():
    limits = JointLimitsTask(joint_min=ROBOT.joint_min, joint_max=ROBOT.joint_max, buffer=0.2, gain=1.0)
    shape = PreferredShapeTask(joints=[0, 1, 2, 3], shape=[0.0, 1.2, 0.0, -1.2], gain=1.0)
    for q, pose, ydot in _states():
        here = _snapshot(q, pose)
        np.testing.assert_array_equal(limits.evaluate(here).jacobian @ ydot, ydot[:7])
        np.testing.assert_array_equal(shape.evaluate(here).jacobian @ ydot, ydot[:4])


def test_joint_limit_activation_is_two_sided():
    limits = JointLimitsTask(joint_min=ROBOT.joint_min, joint_max=ROBOT.joint_max, buffer=0.2, gain=1.0)
    q = 0.5 * (ROBOT.joint_min + ROBOT.joint_max)
    q[0] = ROBOT.joint_min[0] + 0.01
    q[3] = ROBOT.joint_max[3] - 0.01
    activation = limits.evaluate(_snapshot(q, np.array([0, 0, -35, 0, 0, 0.0]))).activation
    assert activation[0] > 0.9 and activation[3] > 0.9
    np.testing.assert_array_equal(activation[[1, 2, 4, 5, 6]], 0.0)


def test_velocity_tasks():
    for q, pose, ydot in _states(2):
        here = _snapshot(q, pose)
        for task in (VehicleNullVelocityTask(gain=0.0), VehicleVelocityTask(velocity=np.ones(6))):
            np.testing.assert_array_equal(task.evaluate(here).jacobian @ ydot, ydot[7:])
    measured = Kinematics(ROBOT, FLOOR, State(q, pose, np.arange(6.0)))
    np.testing.assert_array_equal(VehicleVelocityTask(measured=True).evaluate(measured).reference, np.arange(6.0))


def test_horizontal_attitude_activation_thresholds():
    task = HorizontalAttitudeTask(gain=0.2, activation=Activation("upper", upper=0.1, buffer=0.075))
    level = task.evaluate(_snapshot(np.zeros(7), [0, 0, -35, 0, 0, 1.0]))
    tilted = task.evaluate(_snapshot(np.zeros(7), [0, 0, -35, 0.3, 0, 1.0]))
    assert level.activation[0] == 0.0 and level.value == pytest.approx(0.0)
    assert tilted.activation[0] == 1.0 and tilted.value == pytest.approx(0.3)
    assert tilted.reference[0] == pytest.approx(-0.06)


def test_altitude_tasks_without_reading_are_inactive():
    robot = load_robot("dexrov")
    here = Kinematics(robot, FLOOR, State(robot.q0, np.array([0, 0, -35, 0, 0, 0.0]), np.zeros(6)))
    state = AltitudeTask(target=0.1, gain=1.0).evaluate(here)
    assert state.activation[0] == 0.0 and np.isnan(state.value)
