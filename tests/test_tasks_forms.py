"""Task parameters written once: forms inferred from annotations, checks, packing and the kernels' slots."""

from dataclasses import dataclass
from fractions import Fraction
from typing import Literal

import numpy as np
import pytest

from uvms_mission.base import jit
from uvms_mission.tasks import forms
from uvms_mission.tasks.forms import (
    Choice,
    Flag,
    FloatList,
    FloatVector,
    Frame,
    JointNumbers,
    Point,
    Scalar,
    Size,
    TaskArgumentError,
    Unpacked,
    check_values,
    choice_of,
    floats_of,
    form_of,
    integers_of,
    packed_size,
    slots,
    value_of,
)
from uvms_mission.tasks.parameters import GoalRef, NonNegative, PointRef, Positive, Vector3, Vector6, parameter
from uvms_mission.tasks.parameters import JointNumbers as JointNumbersType


@pytest.mark.parametrize(
    ("annotation", "form", "floats", "integers"),
    [
        (float, Scalar, Size(1), Size()),
        (NonNegative, Scalar, Size(1), Size()),
        (Positive, Scalar, Size(1), Size()),
        (Vector3, FloatVector, Size(3), Size()),
        (Vector6, FloatVector, Size(6), Size()),
        (PointRef, Point, Size(3), Size()),
        (GoalRef, Frame, Size(16), Size()),
        (Literal["a", "b"], Choice, Size(), Size(1)),
        (bool, Flag, Size(), Size(1)),
        (JointNumbersType, JointNumbers, Size(), Size(per_row=1)),
        (list[float], FloatList, Size(per_row=1), Size()),
    ],
)
def test_an_annotation_names_its_form_and_packed_size(annotation, form, floats, integers):
    found = form_of(annotation)
    assert isinstance(found, form) and found.floats == floats and found.integers == integers


def test_an_annotation_without_a_form_is_none():
    assert form_of(dict[str, float]) is None and form_of(list[float] | None) is None


@dataclass(frozen=True)
class Mixed:
    gain_like: float = parameter("[1/s]", 1.0)
    joints: JointNumbersType = parameter("1-based", factory=lambda: [2, 4])
    limits: list[float] | None = parameter("per joint [rad]", None, form=FloatList("joint"))
    mode: Literal["slow", "fast"] = parameter("which", "fast")
    shape: list[float] = parameter("per row [rad]", factory=lambda: [0.5, -0.5])
    note: str = parameter("not read", "", form=Unpacked())
    target: PointRef = parameter("[m]", factory=lambda: [1.0, 2.0, 3.0])


def test_slots_address_fixed_per_joint_and_per_row_fields():
    layout = slots(Mixed)
    # floats: gain_like (1), limits (1 per joint), shape (1 per row), target (3); integers: joints, mode.
    assert layout.gain_like == (0, 0, 0, 1, 0, 0)
    assert layout.limits == (1, 0, 0, 0, 1, 0)
    assert layout.shape == (1, 1, 0, 0, 0, 1)
    assert layout.target == (1, 1, 1, 3, 0, 0)
    assert layout.joints == (0, 0, 0, 0, 0, 1) and layout.mode == (0, 0, 1, 1, 0, 0)
    assert layout.end == (4, 1, 1, 1, 0, 0) and "note" not in layout._fields
    assert packed_size(Mixed) == (Size(4, 1, 1), Size(1, 0, 1))


@pytest.mark.parametrize("compiled", [False, True])
def test_the_slot_accessors_read_what_the_fields_packed(compiled):
    values = check_values(Mixed, {"limits": [0.1, 0.2, 0.3, 0.4, 0.5]})
    joints, rows = 5, 2
    packed = np.concatenate([[1.0], values.limits, values.shape, values.target])
    integers = np.array([1, 3, 1], dtype=np.int64)  # joints 2, 4 as 0-based indices, then "fast"
    layout = slots(Mixed)
    if compiled:
        jit.activate()
    read_floats = floats_of if compiled else floats_of.py_func
    read_integers = integers_of if compiled else integers_of.py_func
    np.testing.assert_array_equal(read_floats(packed, layout.limits, joints, rows), values.limits)
    np.testing.assert_array_equal(read_floats(packed, layout.shape, joints, rows), values.shape)
    np.testing.assert_array_equal(read_floats(packed, layout.target, joints, rows), [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(read_integers(integers, layout.joints, joints, rows), [1, 3])
    assert read_integers(integers, layout.mode, joints, rows)[0] == 1
    assert JointNumbers().pack(values.joints).tolist() == [1, 3]


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"gain_like": float("nan")}, "gain_like must be a finite number"),
        ({"mode": "medium"}, "unknown mode 'medium'; valid choices: slow, fast"),
        ({"joints": [2, 2]}, "a joint appears twice in joints"),
        ({"joints": [0]}, "joints must be 1-based joint numbers"),
        ({"target": [1.0, 2.0]}, "target must have 3 entries"),
        ({"target": "dock"}, r"a site point name .* needs a mission's site"),
        ({"shape": []}, "shape must be a non-empty list"),
        ({"colour": 1}, "unknown parameter 'colour'; valid choices: gain_like, joints, limits, mode, note, shape"),
        ({"shape": ["x"]}, r"shape must be numbers, got \['x'\]"),
        ({"shape": [[0.1, 0.2], [0.3]]}, "shape must be numbers"),  # ragged
        ({"shape": [True, False]}, "shape must be numbers"),
        ({"shape": [1j]}, "shape must be numbers"),
        ({"joints": ["a"]}, r"joints must be whole joint numbers, got \['a'\]"),
        ({"joints": [1.7, 2.2]}, r"joints must be whole joint numbers, got \[1.7, 2.2\]"),
        ({"joints": [2, float("nan")]}, "joints must be whole joint numbers"),
        ({"joints": None}, "joints must be given, got None"),
        ({"gain_like": True}, "gain_like must be a finite number, got True"),
        ({"gain_like": "1.0"}, "gain_like must be a finite number"),
        ({"gain_like": 10**400}, "gain_like must be a finite number"),
        ({"target": ["a", "b", "c"]}, "target must be numbers"),
        ({"mode": ["fast"]}, r"unknown mode \['fast'\]; valid choices: slow, fast"),
        ({"mode": np.array([1, 2])}, "unknown mode"),
    ],
)
def test_a_value_its_form_refuses_is_named(values, message):
    with pytest.raises(TaskArgumentError, match=message) as refused:
        check_values(Mixed, values)
    assert refused.value.field in (*values, "")


@pytest.mark.parametrize(
    "number", [3, np.int64(3), np.int32(3), np.uint8(3), np.float32(3.0), np.float64(3.0), Fraction(3)]
)
def test_any_real_number_is_a_number(number):
    values = check_values(Mixed, {"gain_like": number, "joints": [np.int64(2), 4.0], "shape": (number, 0.5)})
    assert values.gain_like == 3.0 and type(values.gain_like) is float
    assert values.joints.tolist() == [2, 4] and values.joints.dtype == np.int64
    assert values.shape.tolist() == [3.0, 0.5] and values.shape.dtype == np.float64


def test_a_kept_list_is_a_copy_of_the_one_given():
    given = np.array([0.5, -0.5])
    values = check_values(Mixed, {"shape": given})
    given[0] = 9.0
    assert values.shape.tolist() == [0.5, -0.5]


def test_a_frame_given_by_name_needs_a_site_and_a_bad_one_is_named():
    form = Frame()
    with pytest.raises(TaskArgumentError, match=r"goal: a site frame name \('dock'\) needs a mission's site") as named:
        form.check("dock", "goal")
    assert named.value.field == "goal"
    with pytest.raises(TaskArgumentError, match="goal must be numbers") as refused:
        form.check([["a"] * 4] * 4, "goal")
    assert refused.value.field == "goal"


@dataclass(frozen=True)
class Trailing:
    """One-entry fields after per-joint and per-row ones (where only the full start reads them)."""

    limits: list[float] = parameter("per joint", form=FloatList("joint"))
    height: float = parameter("[m]", 1.5)
    joints: JointNumbersType = parameter("1-based", factory=lambda: [1, 3])
    mode: Literal["slow", "fast"] = parameter("which", "fast")


@pytest.mark.parametrize("compiled", [False, True])
def test_value_of_and_choice_of_read_a_slot_after_sized_fields_with_joints_and_rows(compiled):
    layout = slots(Trailing)
    assert (
        layout.height == (0, 1, 0, 1, 0, 0) and layout.mode == (0, 0, 1, 1, 0, 0) and layout.end == (1, 1, 0, 1, 0, 0)
    )
    joints, rows = 3, 2
    packed = np.array([0.1, 0.2, 0.3, 1.5, 7.0])  # limits, height, then a derived value at end
    integers = np.array([0, 2, 1], dtype=np.int64)  # joints 1, 3 (0-based), then "fast"
    if compiled:
        jit.activate()
    read_value = value_of if compiled else value_of.py_func
    read_choice = choice_of if compiled else choice_of.py_func
    assert read_value(packed, layout.height, joints, rows) == 1.5
    assert read_value(packed, layout.end, joints, rows) == 7.0
    assert read_choice(integers, layout.mode, joints, rows) == 1
    # Without the joints and rows, such a slot is refused (it was read at its fixed part: the wrong entry).
    for read, array, slot in ((read_value, packed, layout.height), (read_value, packed, layout.end),
                              (read_choice, integers, layout.mode)):  # fmt: skip
        with pytest.raises(
            ValueError, match=r"starts after a per-joint or per-row field.*value_of\(parameters, slot, joints, rows\)"
        ):
            read(array, slot)


@pytest.mark.parametrize("compiled", [False, True])
def test_a_slot_at_a_fixed_place_reads_the_same_with_or_without_joints_and_rows(compiled):
    layout = slots(Mixed)
    packed = np.array([0.25, 9.0, 9.0])
    if compiled:
        jit.activate()
    read_value = value_of if compiled else value_of.py_func
    read_choice = choice_of if compiled else choice_of.py_func
    assert read_value(packed, layout.gain_like) == read_value(packed, layout.gain_like, 5, 2) == 0.25
    assert read_choice(np.array([4, 2, 0], dtype=np.int64), (0, 0, 0, 1, 0, 0)) == 4


def test_the_bounds_of_an_annotation_are_checked():
    @dataclass(frozen=True)
    class Bounded:
        height: NonNegative = parameter("[m]", 0.0)
        width: Positive = parameter("[m]", 1.0)

    assert check_values(Bounded, {"height": 0.0, "width": 0.5}).width == 0.5
    with pytest.raises(TaskArgumentError, match="height must be at least 0"):
        check_values(Bounded, {"height": -0.1})
    with pytest.raises(TaskArgumentError, match="width must be above 0"):
        check_values(Bounded, {"width": 0.0})


def test_a_required_parameter_left_out_is_named():
    @dataclass(frozen=True)
    class Needy:
        depth: float = parameter("[m]")

    with pytest.raises(TaskArgumentError, match="depth"):
        check_values(Needy, {})


def test_a_field_whose_annotation_names_no_form_is_refused_at_registration():
    from uvms_mission.tasks import Task
    from uvms_mission.tasks.registry import TaskDeclarationError, check_declaration

    @dataclass(frozen=True)
    class Odd:
        table: dict[str, float] = parameter("?", factory=dict)

    class OddTask(Task):
        name = "odd"
        summary = "odd"
        unit = "-"
        Parameters = Odd
        rows = 1

        def control_variable(self, kinematics):
            return np.zeros(1)

    forms._FIELDS.pop(Odd, None)
    with pytest.raises(TaskDeclarationError, match=r"Odd.table: its annotation .* implies no form"):
        check_declaration(OddTask)
