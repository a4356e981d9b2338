"""The checks every task type must pass, for a plug-in's own test suite (and ours).

.. code-block:: python

    from uvms_mission.testing import check_task_type
    from my_package.depth import Depth

    def test_depth_is_a_sound_task_type():
        check_task_type(Depth)

:func:`check_task_type` runs each check of :data:`CHECKS` on the type's ``example``, at seeded
random states of the course's ``robust`` robot over a flat floor, and raises ``AssertionError``
naming the first that fails:

- the declaration is complete and the mission schema has a model for it;
- each parameter is written once: the packed numbers, the slots a kernel reads them by (and
  ``end``, where the values a type derives follow them) and the construction all derive from the
  ``Parameters`` fields;
- ``J ydot`` is the rate of the control variable (central finite differences along random
  motions, in the frame the declaration names), or, for velocity tasks, a fixed map of full row
  rank;
- the reference drives the error down at the rate of the gain (``d|e|/dt = -gain |e|`` along
  ``ydot = J^+ xdot_ref``), or, for a type that gives the reference itself, that velocity is what
  the next step measures;
- a negative gain is refused, and so is a gain that is not a number;
- each parameter read as numbers refuses a value that is not one (a string, a list of strings,
  ``None`` where its annotation does not admit it, a fraction for whole numbers) with a
  ``TaskArgumentError`` naming it, and takes a number of numpy's types as the same number;
- the measurement reads only the parts of the snapshot the step computes for the type: run on a
  snapshot whose other parts hold NaN, it gives the same rows;
- a type with a compiled measurement gives the same rows compiled and as plain Python.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from uvms_mission.models.environment import Environment, PlaneSeafloor
from uvms_mission.models.integrators import integrate_exp
from uvms_mission.models.kinematics import NEEDS_OF_ATTRIBUTE, Kinematics, State
from uvms_mission.models.robot import Robot
from uvms_mission.tasks.forms import (
    NOTHING,
    choice_of,
    floats_of,
    integers_of,
    packed_size,
    parameter_fields,
    slots,
    value_of,
)
from uvms_mission.tasks.registry import check_declaration
from uvms_mission.tasks.task import Task, TaskArgumentError

STEP = 1e-6  # finite-difference step [s]
# Central differences with a 1e-6 step on quantities of tens of metres: rounding ~1e-9, truncation ~1e-12.
RATE_TOLERANCE = 2e-7


def _robot() -> Robot:
    from uvms_mission.formats.robot_file import load_robot

    return load_robot("robust")


FLOOR = Environment("flat", PlaneSeafloor(-40.0))


def kinematics(q: Any, pose: Any, robot: Robot, measured: Any = None, environment: Environment = FLOOR) -> Kinematics:
    """Every part of the snapshot of a state (for checks and tests)."""
    velocity = np.zeros(6) if measured is None else np.asarray(measured, dtype=float)
    return Kinematics.of(robot, environment, State(np.asarray(q, float), np.asarray(pose, float), velocity))


def random_states(robot: Robot, count: int = 6, seed: int = 0) -> Iterator[tuple[Any, Any, Any]]:
    """Seeded ``(q, pose, ydot)``: joints inside their limits, a vehicle near the floor, a random motion."""
    rng = np.random.default_rng(seed)
    low, high = robot.joint_min + 0.3, robot.joint_max - 0.3
    for _ in range(count):
        q = rng.uniform(low, np.maximum(high, low + 0.1))
        pose = np.concatenate([np.array([3.0, -2.0, -35.0]) + rng.normal(size=3), rng.uniform(-0.4, 0.4, size=3)])
        yield q, pose, rng.normal(size=q.size + 6)


def _moved(q: Any, pose: Any, ydot: Any, step: float, robot: Robot) -> Kinematics:
    n = q.size
    return kinematics(q + step * ydot[:n], integrate_exp(pose, np.ascontiguousarray(ydot[n:]), step), robot)


def rate_of(task: Task, q: Any, pose: Any, ydot: Any, robot: Robot) -> Any:
    """Finite-difference rate of the task's control variable along ``ydot``, in its declared frame."""
    plus, minus = _moved(q, pose, ydot, STEP, robot), _moved(q, pose, ydot, -STEP, robot)
    here = kinematics(q, pose, robot)
    x_plus, x_minus, x_here = (np.asarray(task.control_variable(k)) for k in (plus, minus, here))
    if x_here.shape == (3, 3):  # a rotation: its world angular velocity
        rate_matrix = (x_plus - x_minus) / (2 * STEP) @ x_here.T
        rate = np.array([rate_matrix[2, 1], rate_matrix[0, 2], rate_matrix[1, 0]])
    else:
        rate = (x_plus - x_minus) / (2 * STEP)
    return here.vRw @ rate if type(task).rate_frame == "vehicle" else rate


def check_declaration_and_schema(cls: type[Task], robot: Robot) -> None:
    """The declaration is complete, the schema has a model, the example is an instance with rows."""
    from uvms_mission.formats.mission.task_specs import task_spec_model

    check_declaration(cls)
    assert task_spec_model(cls).model_fields["type"].is_required()
    task = cls.example(robot)
    assert isinstance(task, cls) and task.rows >= 1, f"{cls.name}.example() is not a task of its type with rows"


def check_jacobian(cls: type[Task], robot: Robot) -> None:
    """``J ydot`` is the rate of the control variable (velocity tasks: a fixed full-rank map)."""
    task = cls.example(robot)
    jacobians = []
    for q, pose, ydot in random_states(robot):
        state = task.evaluate(kinematics(q, pose, robot))
        assert state.jacobian.shape == (task.rows, robot.control_size), f"J has shape {state.jacobian.shape}"
        jacobians.append(state.jacobian)
        if cls.rate_frame == "velocity":
            continue
        np.testing.assert_allclose(
            state.jacobian @ ydot, rate_of(task, q, pose, ydot, robot), atol=RATE_TOLERANCE, rtol=0,
            err_msg=f"{cls.name}: J ydot is not the rate of the control variable",
        )  # fmt: skip
    if cls.rate_frame == "velocity":
        for J in jacobians[1:]:
            np.testing.assert_array_equal(J, jacobians[0])
        assert np.linalg.matrix_rank(jacobians[0]) == task.rows


def _error_norm(task: Task, here: Kinematics, robot: Robot) -> float:
    J, out, bounded = np.zeros((task.rows, robot.control_size)), np.zeros(task.rows), np.zeros(task.rows)
    task.measure(here, J, out, bounded)
    return float(np.linalg.norm(out))


def check_reference(cls: type[Task], robot: Robot) -> None:
    """The reference drives the error down at the rate of the gain (or is the velocity measured next)."""
    task = cls.example(robot)
    for q, pose, _ in random_states(robot, seed=1):
        here = kinematics(q, pose, robot)
        state = task.evaluate(here)
        ydot = np.linalg.pinv(state.jacobian) @ state.reference
        if task.uses_gain:
            error = _error_norm(task, here, robot)
            after = _error_norm(task, _moved(q, pose, ydot, STEP, robot), robot)
            before = _error_norm(task, _moved(q, pose, ydot, -STEP, robot), robot)
            rate = (after - before) / (2 * STEP)
            assert error > 1e-3, f"{cls.name}.example() should be away from its goal at the checked states"
            assert math.isclose(rate, -task.gain * error, rel_tol=1e-5, abs_tol=RATE_TOLERANCE), (
                f"{cls.name}: the error changes at {rate:.6g}/s, not -gain |e| = {-task.gain * error:.6g}/s"
            )
        else:
            np.testing.assert_allclose(state.jacobian @ ydot, state.reference, atol=1e-12)
            next_step = kinematics(q, pose, robot, measured=ydot[robot.joint_count :])
            assert abs(task.evaluate(next_step).value) <= 1e-12


def check_gain_refused(cls: type[Task], robot: Robot) -> None:
    """A negative gain, or one that is not a number, is refused by the constructor (types with a gain)."""
    task = cls.example(robot)
    if not task.uses_gain or "gain" not in cls.common_fields:
        return
    for gain in (-1.0, NOT_A_NUMBER):
        _refused(cls, {**arguments_of(task), "gain": gain}, "gain")


NOT_A_NUMBER = "not a number"


def _refused(cls: type[Task], arguments: dict[str, Any], name: str) -> None:
    """Constructing with ``arguments`` raises a ``TaskArgumentError`` that names the parameter ``name``."""
    given = arguments[name]
    try:
        cls(**arguments)
    except TaskArgumentError as error:
        assert error.field == name and name in str(error), (
            f"{cls.name}({name}={given!r}) is refused without naming {name}: {error} (field {error.field!r})"
        )
        return
    except Exception as error:
        raised = f"{type(error).__name__}: {error}"
        raise AssertionError(
            f"{cls.name}({name}={given!r}) raises {raised}, not a TaskArgumentError naming {name}"
        ) from error
    raise AssertionError(f"{cls.name} accepts {name}={given!r}")


def _numbers_only(annotation: Any) -> bool:
    """Whether an annotation admits numbers (and lists of them, or None) only."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _numbers_only(typing.get_args(annotation)[0])
    if origin is typing.Union or origin is types.UnionType:
        members = [member for member in typing.get_args(annotation) if member is not type(None)]
        return bool(members) and all(_numbers_only(member) for member in members)
    if origin is list:
        return _numbers_only(typing.get_args(annotation)[0])
    return annotation is float or annotation is int


def check_values_refused(cls: type[Task], robot: Robot) -> None:
    """Each parameter read as numbers refuses what is not one, naming itself, and takes numpy's numbers.

    A parameter that packs numbers or whose annotation admits only numbers, given a string, a list
    of strings or (its annotation not admitting it) ``None``, and an integer parameter given
    fractions, raise a ``TaskArgumentError`` whose ``field`` is the parameter and whose message
    names it. A number given as numpy's ``float64`` (and a whole one as ``int64`` or ``int``) packs
    the same as the example's.
    """
    task = cls.example(robot)
    arguments = arguments_of(task)
    hints = typing.get_type_hints(cls.Parameters, include_extras=True)
    floats, integers = task.pack()
    for field in parameter_fields(cls.Parameters):
        packs = field.form.floats != NOTHING or field.form.integers != NOTHING
        if not (packs or _numbers_only(hints[field.name])):
            continue
        value = arguments[field.name]
        wrong: list[Any] = [NOT_A_NUMBER, [NOT_A_NUMBER]] + ([] if field.optional else [None])
        if isinstance(value, np.ndarray) and value.dtype.kind in "iu" and value.size:
            wrong.append(value + 0.5)
        for bad in wrong:
            _refused(cls, {**arguments, field.name: bad}, field.name)
        if isinstance(value, float):
            same = [np.float64(value)] + ([np.int64(value), int(value)] if value.is_integer() else [])
            for number in same:
                again_floats, again_integers = cls(**{**arguments, field.name: number}).pack()
                np.testing.assert_array_equal(
                    again_floats, floats, err_msg=f"{cls.name}: {field.name}={number!r} ({type(number).__name__})"
                )
                np.testing.assert_array_equal(again_integers, integers)


def arguments_of(task: Task) -> dict[str, Any]:
    """The constructor arguments that make ``task`` again: its parameters and the common ones."""
    own = {field.name: getattr(task.parameters, field.name) for field in dataclasses.fields(task.parameters)}
    common = {"gain": task.gain, "max_speed": task.max_speed}
    return {**own, **common, **({} if type(task).bounds_from_task else {"activation": task.activation})}


def check_packing(cls: type[Task], robot: Robot) -> None:
    """Each parameter is written once: packing, the kernel's slots and construction derive from it.

    The packed numbers are the fields' packed forms in declaration order (derived values may
    follow the floats); each field's slot (what a kernel reads by name, through the accessors a
    kernel calls) addresses its own, and ``end`` the entry right after the fields' floats; a
    task constructed from the example's parameters packs the same numbers.
    """
    task = cls.example(robot)
    floats, integers = task.pack()
    assert floats.dtype == np.float64 and integers.dtype == np.int64, f"{cls.name}.pack() dtypes"
    layout = slots(cls.Parameters)
    joints, rows = robot.joint_count, task.rows
    for field in parameter_fields(cls.Parameters):
        if field.name not in layout._fields:
            continue
        slot = getattr(layout, field.name)
        reads_integers = field.form.floats == NOTHING
        packed = integers if reads_integers else floats
        expected = np.asarray(field.form.pack(getattr(task.parameters, field.name)))
        read = (integers_of if reads_integers else floats_of).py_func(packed, slot, joints, rows)
        np.testing.assert_array_equal(
            read, expected, err_msg=f"{cls.name}: the slot of {field.name} does not address its values"
        )
        if tuple(slot[3:]) == (1, 0, 0):  # one entry: what value_of / choice_of read
            one = (choice_of if reads_integers else value_of).py_func
            assert one(packed, slot, joints, rows) == expected[0], f"{cls.name}: reading {field.name} by its slot"
            if slot[1] == slot[2] == 0:
                assert one(packed, slot) == expected[0], f"{cls.name}: reading {field.name} at its fixed place"
    expected_floats, expected_integers = packed_size(cls.Parameters)
    assert integers.size == expected_integers.fixed + expected_integers.per_joint * joints + (
        expected_integers.per_row * rows
    ), f"{cls.name}.pack() gives {integers.size} integers, its fields {expected_integers}"
    fields_floats = expected_floats.fixed + expected_floats.per_joint * joints + expected_floats.per_row * rows
    assert floats.size >= fields_floats, f"{cls.name}.pack() gives {floats.size} floats, its fields {fields_floats}"
    end = layout.end
    end_first = end[0] + end[1] * joints + end[2] * rows
    assert end_first == fields_floats and tuple(end[3:]) == (1, 0, 0), (
        f"{cls.name}: SLOTS.end {tuple(end)} is entry {end_first}, the fields' floats end at {fields_floats}"
    )
    if floats.size > fields_floats:  # what pack() derives after the fields, where a kernel reads it
        assert value_of.py_func(floats, end, joints, rows) == floats[fields_floats]
    again_floats, again_integers = type(task)(**arguments_of(task)).pack()
    np.testing.assert_array_equal(again_floats, floats, err_msg=f"{cls.name}: rebuilt from its parameters")
    np.testing.assert_array_equal(again_integers, integers, err_msg=f"{cls.name}: rebuilt from its parameters")


def _rows(task: Task, here: Kinematics, robot: Robot) -> tuple[Any, ...]:
    J, out, bounded = np.zeros((task.rows, robot.control_size)), np.zeros(task.rows), np.zeros(task.rows)
    value, active = task.measure(here, J, out, bounded)
    return J, out, bounded, value, active


def check_needs(cls: type[Task], robot: Robot) -> None:
    """The measurement reads only what the step computes for the type (its ``needs``)."""
    task = cls.example(robot)
    for q, pose, _ in random_states(robot, count=3, seed=2):
        here = kinematics(q, pose, robot)
        expected = _rows(task, here, robot)
        for name, bit in NEEDS_OF_ATTRIBUTE.items():
            if not cls.needs & bit:
                getattr(here.snapshot, name)[...] = np.nan
        got = _rows(task, here, robot)
        for reference, value in zip(expected, got, strict=True):
            np.testing.assert_array_equal(
                value, reference, err_msg=f"{cls.name} reads a part of the snapshot its needs do not name"
            )


def check_compiled_matches_python(cls: type[Task], robot: Robot) -> None:
    """A compiled measurement gives the same rows compiled and run as plain Python."""
    if cls.compiled is None:
        return
    task = cls.example(robot)
    parameters, integers = task.pack()
    for q, pose, _ in random_states(robot, count=3, seed=3):
        here = kinematics(q, pose, robot)
        outputs = []
        for function in (cls.compiled, cls.compiled.py_func):
            J, out, bounded = np.zeros((task.rows, robot.control_size)), np.zeros(task.rows), np.zeros(task.rows)
            value, active = function(
                here.snapshot, np.ascontiguousarray(parameters, dtype=float), integers, J, out, bounded
            )
            outputs.append((J, out, bounded, float(value), bool(active)))
        for compiled, plain in zip(*outputs, strict=True):
            np.testing.assert_allclose(compiled, plain, rtol=1e-12, atol=1e-12)


CHECKS: tuple[Callable[[type[Task], Robot], None], ...] = (
    check_declaration_and_schema,
    check_packing,
    check_jacobian,
    check_reference,
    check_gain_refused,
    check_values_refused,
    check_needs,
    check_compiled_matches_python,
)


def check_task_type(cls: type[Task], robot: Robot | None = None) -> None:
    """Run every check of :data:`CHECKS` on a task type.

    Args:
        cls: the task class.
        robot: the robot of the example (default: the course's ``robust`` robot).

    Raises:
        AssertionError: the first check that fails, with what is wrong.
    """
    robot = robot or _robot()
    for check in CHECKS:
        check(cls, robot)
