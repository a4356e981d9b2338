"""Checks every registered task type must pass, generated from the registry, and type-specific ones.

Each type gives one example instance (its declaration's ``example``) and passes every check of
:mod:`uvms_mission.testing` (the ones a plug-in's own tests run with ``check_task_type``); its
constructor also rejects vectors of the wrong size.

A plug-in type registered in a test gets the same checks (see tests/test_registry.py).
"""

import ast
import dataclasses

import numpy as np
import pytest

from uvms_mission.formats.robot_file import load_robot
from uvms_mission.math.geometry import rotation_from_rpy
from uvms_mission.tasks import Activation, TaskArgumentError, task_class, task_types
from uvms_mission.testing import CHECKS, arguments_of
from uvms_mission.testing import kinematics as kinematics_of
from uvms_mission.testing import random_states as states_of

ROBOT = load_robot("robust")


def kinematics(q, pose, measured=None, robot=ROBOT):
    return kinematics_of(q, pose, robot, measured)


def random_states(count=6, seed=0):
    return states_of(ROBOT, count, seed)


TYPES = sorted(task_types())


def example(name):
    return task_class(name).example(ROBOT)


@pytest.mark.parametrize("check", CHECKS, ids=lambda check: check.__name__)
@pytest.mark.parametrize("name", TYPES)
def test_every_type_passes_the_public_checks(name, check):
    check(task_class(name), ROBOT)


@pytest.mark.parametrize("name", TYPES)
def test_repr_shows_every_argument_with_its_value(name):
    task = example(name)
    call = ast.parse(repr(task), mode="eval").body  # Python text: Class(argument=value, ...)
    assert isinstance(call, ast.Call) and isinstance(call.func, ast.Name) and not call.args
    assert call.func.id == type(task).__name__
    names = {"Activation": Activation, "array": np.array}
    shown = {
        keyword.arg: eval(compile(ast.Expression(keyword.value), "<repr>", "eval"), names) for keyword in call.keywords
    }
    assert set(arguments_of(task)) <= set(shown) and {"gain", "max_speed", "activation"} <= set(shown)
    for argument, value in shown.items():
        actual = getattr(task, argument)
        pairs = (
            [(getattr(value, f.name), getattr(actual, f.name)) for f in dataclasses.fields(actual)]
            if isinstance(actual, Activation)
            else [(value, actual)]
        )
        for given, expected in pairs:
            if isinstance(expected, np.ndarray):
                # Six decimals shown: within half a unit of the sixth (5e-7), with a margin of 2.
                np.testing.assert_allclose(np.asarray(given, dtype=float), expected, rtol=0, atol=1e-6)
            else:
                assert given == expected, argument


@pytest.mark.parametrize("name", TYPES)
def test_constructor_checks_each_parameter(name):
    task = example(name)
    arguments = arguments_of(task)
    if "gain" in task.common_fields:
        with pytest.raises(TaskArgumentError, match="gain"):
            type(task)(**{**arguments, "gain": -1.0})
    for argument, value in arguments.items():
        if isinstance(value, np.ndarray) and value.ndim == 1 and value.size > 1 and value.dtype == np.float64:
            with pytest.raises(TaskArgumentError):
                type(task)(**{**arguments, argument: value[:-1]})
            with pytest.raises(TaskArgumentError, match=argument):
                type(task)(**{**arguments, argument: np.full(value.size, np.nan)})
    with pytest.raises(TaskArgumentError, match="unknown parameter 'no_such_parameter'"):
        type(task)(**arguments, no_such_parameter=1.0)


# ------------------------------------------------------------------------------- type-specific


@pytest.mark.parametrize(
    ("arguments", "field", "message"),
    [
        ({"joints": [1], "shape": ["x"]}, "shape", r"shape must be numbers, got \['x'\]"),
        ({"joints": ["a"], "shape": [0]}, "joints", r"joints must be whole joint numbers, got \['a'\]"),
        ({"joints": [1.7, 2.2], "shape": [0, 0]}, "joints", r"joints must be whole joint numbers, got \[1.7, 2.2\]"),
        ({"joints": [1], "shape": [0], "gain": "fast"}, "gain", "gain must be a finite number, got 'fast'"),
        ({"joints": [1], "shape": [0], "max_speed": np.nan}, "max_speed", "max_speed must be a finite number"),
    ],
)
def test_a_task_built_from_python_names_the_field_of_a_bad_value(arguments, field, message):
    with pytest.raises(TaskArgumentError, match=message) as refused:
        task_class("preferred_shape")(**arguments)
    assert refused.value.field == field


def test_a_task_takes_numbers_of_numpy_types():
    altitude = task_class("altitude")
    assert altitude(target=np.int64(3)).target == 3.0 and altitude(target=np.float32(2.5), gain=np.int64(1)).gain == 1.0
    shape = task_class("preferred_shape")(joints=np.array([2, 4]), shape=[np.float32(0.5), 0])
    assert shape.joints.tolist() == [2, 4] and shape.shape.tolist() == [0.5, 0.0]


@pytest.mark.parametrize(
    ("arguments", "field"),
    [
        ({"kind": "two_sided", "lower": [0.0, 1.0], "upper": [1.0, 2.0, 3.0]}, "minimum"),
        ({"kind": "upper", "upper": "high"}, "maximum"),
        ({"kind": "lower", "lower": ["low"]}, "minimum"),
        ({"kind": ["upper"]}, "kind"),
        ({"buffer": "wide"}, "buffer"),
        ({"buffer": -1.0}, "buffer"),
    ],
)
def test_an_activation_names_the_field_of_a_bad_value(arguments, field):
    with pytest.raises(TaskArgumentError, match=field) as refused:
        Activation(**arguments)
    assert refused.value.field == field


def test_check_packing_finds_an_end_slot_that_is_not_after_the_fields(monkeypatch):
    from uvms_mission.testing import checks

    real_slots = checks.slots

    def one_too_far(parameters):
        layout = real_slots(parameters)
        return layout._replace(end=(layout.end[0] + 1, *layout.end[1:]))

    checks.check_packing(task_class("minimum_altitude"), ROBOT)  # it packs the top of its buffer at end
    monkeypatch.setattr(checks, "slots", one_too_far)
    with pytest.raises(AssertionError, match=r"minimum_altitude: SLOTS.end \(1, 0, 0, 1, 0, 0\) is entry 1"):
        checks.check_packing(task_class("minimum_altitude"), ROBOT)


def test_joint_limits_name_a_bad_buffer():
    limits = task_class("joint_limits")
    for buffer, message in (("wide", "buffer must be numbers"), ([0.1, -0.1] * 3 + [0.1], "non-negative")):
        with pytest.raises(TaskArgumentError, match=message) as refused:
            limits(joint_min=ROBOT.joint_min, joint_max=ROBOT.joint_max, buffer=buffer)
        assert refused.value.field == "buffer"


@pytest.mark.parametrize("dofs", ["rotation", "translation"])
def test_alignment_partial_dofs_keep_their_block(dofs):
    Alignment = task_class("alignment")
    full = Alignment(target=[10.0, 5.0, -39.0], gain=1.0)
    partial = Alignment(target=[10.0, 5.0, -39.0], gain=1.0, dofs=dofs)
    q, pose, _ = next(random_states())
    J_full = full.evaluate(kinematics(q, pose)).jacobian
    J_part = partial.evaluate(kinematics(q, pose)).jacobian
    kept = slice(10, 13) if dofs == "rotation" else slice(7, 10)
    np.testing.assert_array_equal(J_part[:, kept], J_full[:, kept])
    assert np.count_nonzero(J_part) == np.count_nonzero(J_full[:, kept])
    with pytest.raises(TaskArgumentError, match="valid choices: both, rotation, translation"):
        Alignment(target=[10.0, 5.0, -39.0], dofs="sideways")


def test_joint_limit_activation_is_two_sided():
    limits = task_class("joint_limits").example(ROBOT)
    q = 0.5 * (ROBOT.joint_min + ROBOT.joint_max)
    q[0] = ROBOT.joint_min[0] + 0.01
    q[3] = ROBOT.joint_max[3] - 0.01
    state = limits.evaluate(kinematics(q, np.array([0, 0, -35, 0, 0, 0.0])))
    assert state.activation[0] > 0.9 and state.activation[3] > 0.9
    np.testing.assert_array_equal(state.activation[[1, 2, 4, 5, 6]], 0.0)
    assert state.value == pytest.approx(0.01)
    np.testing.assert_allclose(state.reference, 0.5 * (0.5 * (ROBOT.joint_min + ROBOT.joint_max) - q))


def test_horizontal_attitude_activation_thresholds():
    task = task_class("horizontal_attitude")(gain=0.2, activation=Activation("upper", upper=0.1, buffer=0.075))
    level = task.evaluate(kinematics(np.zeros(7), [0, 0, -35, 0, 0, 1.0]))
    tilted = task.evaluate(kinematics(np.zeros(7), [0, 0, -35, 0.3, 0, 1.0]))
    assert level.activation[0] == 0.0 and level.value == pytest.approx(0.0)
    assert tilted.activation[0] == 1.0 and tilted.value == pytest.approx(0.3)
    assert tilted.reference[0] == pytest.approx(-0.06)


def test_altitude_tasks_without_reading_are_inactive():
    robot = load_robot("dexrov")
    here = kinematics(robot.q0, np.array([0, 0, -35, 0, 0, 0.0]), robot=robot)
    for name in ("altitude", "minimum_altitude"):
        state = task_class(name).example(robot).evaluate(here)
        assert state.activation[0] == 0.0 and state.reference[0] == 0.0 and np.isnan(state.value)


def test_minimum_altitude_pushes_up_to_the_top_of_its_buffer():
    task = task_class("minimum_altitude")(activation=Activation("lower", lower=6.0, buffer=1.0), gain=0.5)
    state = task.evaluate(kinematics(ROBOT.q0, np.array([0, 0, -35.0, 0, 0, 0])))  # 5 m above the floor
    assert state.value == pytest.approx(5.0)
    assert state.activation[0] == 1.0
    assert state.reference[0] == pytest.approx(0.5 * (7.0 - 5.0))


def test_vehicle_velocity_tracks_the_measured_velocity():
    measured = np.arange(6.0) / 10
    here = kinematics(ROBOT.q0, np.array([0, 0, -35, 0, 0, 0.0]), measured=measured)
    state = task_class("vehicle_velocity")(velocity="measured").evaluate(here)
    np.testing.assert_array_equal(state.reference, measured)
    assert state.value == 0.0
    saturated = task_class("vehicle_velocity")(velocity="measured", max_speed=0.25).evaluate(here)
    np.testing.assert_allclose(saturated.reference, measured * 0.25 / 0.5)


def test_tool_error_vanishes_at_the_goal():
    q, pose, _ = next(random_states())
    here = kinematics(q, pose)
    for name in ("tool_position", "tool_orientation"):
        state = task_class(name)(goal=here.wTt, gain=1.0).evaluate(here)
        assert state.value == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose(state.reference, 0.0, atol=1e-9)


def test_tool_goal_must_be_a_rigid_transform():
    goal = np.eye(4)
    goal[:3, :3] = 2 * rotation_from_rpy(0.1, 0.2, 0.3)
    with pytest.raises(TaskArgumentError, match="not a rigid transform"):
        task_class("tool_position")(goal=goal)


def test_the_committed_task_catalogue_is_current():
    from pathlib import Path

    from uvms_mission.formats.mission.task_specs import catalogue_markdown

    committed = (Path(__file__).parent.parent / "docs" / "tasks.md").read_text(encoding="utf-8")
    assert committed == catalogue_markdown(include_plugins=False), (
        "regenerate with: uvms tasks --markdown > docs/tasks.md"
    )
