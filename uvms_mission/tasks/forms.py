"""How each kind of task parameter is checked, resolved, packed for the compiled measurement and shown.

A task type writes each of its parameters once, as a field of its ``Parameters`` dataclass. The
field's annotation (or, for an unusual one, its ``form=``) gives it a :class:`Form`, and from the
forms the rest is derived:

- *construction*: ``TaskType(target=[1, 2, 3], gain=0.5)`` checks each value (size, finiteness,
  choices, the ``Ge``/``Gt`` bounds of its annotation) and keeps them, as the ``Parameters``
  instance that is the task's state (``task.parameters``; ``task.target`` reads it too);
- *building from a mission*: a site point or frame name is resolved against the mission's site;
- *packing*: the values the compiled measurement reads, in field order, floats in ``parameters``
  and integers (choices, flags, joint indices) in ``integers``;
- *named access in the kernel*: :func:`slots` gives a constant per field, and
  :func:`floats_of` / :func:`integers_of` / :func:`value_of` read a field by it
  (``floats_of(parameters, SLOTS.target, joints, rows)``), so a kernel never counts offsets;
- *drawings*: each value as JSON (``task.scene()``).

A field's size is a number of entries, a number per arm joint or a number per task row, so a
slot is ``(start, start per joint, start per row, size, size per joint, size per row)``.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import types
import typing
from collections import namedtuple
from typing import Any, Literal, NamedTuple, Protocol

import numpy as np
from annotated_types import Ge, Gt, Le, Len, Lt
from numpy.typing import ArrayLike
from typing_extensions import override

from uvms_mission.base.arrays import FloatArray, IntArray
from uvms_mission.base.jit import kernel
from uvms_mission.errors import UvmsMissionError


class TaskArgumentError(UvmsMissionError, ValueError):
    """A task was constructed with an argument it cannot take (a negative gain, a 2-vector for a 3-vector...).

    Attributes:
        field: the parameter it is about, when it is about one (a mission's error then points at it).
    """

    def __init__(self, message: str, field: str = "") -> None:
        super().__init__(message)
        self.field = field


class Resolver(Protocol):
    """What resolving a parameter may ask of the mission being compiled (see ``BuildContext``)."""

    def point(self, ref: Any, field: str) -> FloatArray:
        """A world point given as coordinates or a site point name."""
        ...

    def frame(self, goal: Any, field: str) -> FloatArray:
        """A goal frame (4x4, in the world) given by site frame name or position and rpy."""
        ...


def is_real(value: Any) -> bool:
    """Whether ``value`` is one real number: any ``numbers.Real`` (numpy's scalars too) but a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def finite_number(value: Any, name: str) -> float:
    """``value`` as a float: one finite real number (numpy's scalars too; not a bool).

    Raises:
        TaskArgumentError: anything else; it names ``name``.
    """
    try:
        number = float(value) if is_real(value) else math.nan
    except OverflowError:  # a Python integer beyond float64
        number = math.inf
    if not math.isfinite(number):
        raise TaskArgumentError(f"{name} must be a finite number, got {value!r}", name)
    return number


def float_array(value: Any, name: str, what: str = "numbers") -> FloatArray:
    """``value`` as a new float64 array, every entry a real number (not a bool, a string or a complex).

    Raises:
        TaskArgumentError: an entry that is not a real number, or ragged nesting; it names ``name``
            (``what`` the entries must be: "numbers").
    """
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):  # ragged nesting
        array = None
    if array is None or not (
        array.dtype.kind in "iuf" or (array.dtype.kind == "O" and all(is_real(entry) for entry in array.flat))
    ):
        raise TaskArgumentError(f"{name} must be {what}, got {value!r}", name)
    try:
        return array.astype(np.float64)
    except OverflowError:  # a Python integer beyond float64
        raise TaskArgumentError(f"{name} must be finite, got {value!r}", name) from None


def vector(value: ArrayLike, size: int, name: str) -> FloatArray:
    """``value`` as a finite float64 vector of ``size`` entries.

    Raises:
        TaskArgumentError: an entry that is not a number, another shape, or a non-finite entry.
    """
    array = float_array(value, name)
    if array.shape != (size,):
        raise TaskArgumentError(f"{name} must have {size} entries, got shape {array.shape}", name)
    if not np.all(np.isfinite(array)):
        raise TaskArgumentError(f"{name} must be finite, got {array.tolist()}", name)
    return array


def transform_matrix(value: ArrayLike, name: str) -> FloatArray:
    """``value`` as a finite 4x4 rigid transform.

    Raises:
        TaskArgumentError: an entry that is not a number, another shape, a non-finite entry or a
            rotation block that is not one.
    """
    array = float_array(value, name)
    if array.shape != (4, 4) or not np.all(np.isfinite(array)):
        raise TaskArgumentError(f"{name} must be a finite 4x4 transform, got shape {array.shape}", name)
    rotation = array[:3, :3]
    if not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9) or not np.allclose(array[3], [0, 0, 0, 1]):
        raise TaskArgumentError(f"{name} is not a rigid transform", name)
    return array


class Size(NamedTuple):
    """A number of packed entries: ``fixed + per_joint * joints + per_row * rows``."""

    fixed: int = 0
    per_joint: int = 0
    per_row: int = 0

    def __add__(self, other: object) -> Size:  # type: ignore[override]
        assert isinstance(other, Size)
        return Size(self.fixed + other.fixed, self.per_joint + other.per_joint, self.per_row + other.per_row)


NOTHING = Size()


class Form:
    """One kind of parameter: how it is checked, resolved, packed and shown.

    A form packs ``floats`` entries into the measurement's ``parameters`` and ``integers`` into
    its ``integers`` (at most one of them is not :data:`NOTHING`).
    """

    floats: Size = NOTHING
    integers: Size = NOTHING

    def check(self, value: Any, name: str) -> Any:
        """The value a task keeps for ``value`` given in Python (raises :class:`TaskArgumentError`)."""
        return value

    def resolve(self, value: Any, context: Resolver, name: str) -> Any:
        """The value for ``value`` as a mission file gave it (names resolved against the site)."""
        return value

    def pack(self, value: Any) -> FloatArray | IntArray:
        """What the compiled measurement reads of the kept value (empty: nothing)."""
        return np.zeros(0)

    def show(self, value: Any) -> Any:
        """The kept value as JSON, for drawings."""
        return value.tolist() if isinstance(value, np.ndarray) else value


class Scalar(Form):
    """A finite number [its unit]; one float."""

    floats = Size(1)

    @override
    def check(self, value: Any, name: str) -> float:
        return finite_number(value, name)

    @override
    def pack(self, value: float) -> FloatArray:
        return np.array([value])


class FloatVector(Form):
    """A vector of a fixed number of finite entries."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.floats = Size(size)

    @override
    def check(self, value: Any, name: str) -> FloatArray:
        return vector(value, self.size, name)

    @override
    def pack(self, value: FloatArray) -> FloatArray:
        return value


class FloatList(Form):
    """A list of finite numbers, one per task row (or, ``per="joint"``, one per arm joint)."""

    def __init__(self, per: Literal["row", "joint"] = "row") -> None:
        self.per = per
        self.floats = Size(per_row=1) if per == "row" else Size(per_joint=1)

    @override
    def check(self, value: Any, name: str) -> FloatArray:
        array = float_array(value, name)
        if array.ndim != 1 or array.size == 0 or not np.all(np.isfinite(array)):
            raise TaskArgumentError(f"{name} must be a non-empty list of finite numbers, got {np.shape(value)}", name)
        return array

    @override
    def pack(self, value: FloatArray) -> FloatArray:
        return value


class Point(FloatVector):
    """A world point [m]: coordinates, or (in a mission) the name of a site point."""

    def __init__(self) -> None:
        super().__init__(3)

    @override
    def check(self, value: Any, name: str) -> FloatArray:
        if isinstance(value, str):
            raise TaskArgumentError(
                f"{name}: a site point name ({value!r}) needs a mission's site; give coordinates", name
            )
        return super().check(value, name)

    @override
    def resolve(self, value: Any, context: Resolver, name: str) -> FloatArray:
        return context.point(value, name)


class Frame(Form):
    """A goal frame in the world, a 4x4 transform packed row by row.

    In a mission: a site frame name or ``{position, rpy}``.
    """

    floats = Size(16)

    @override
    def check(self, value: Any, name: str) -> FloatArray:
        if isinstance(value, str):
            raise TaskArgumentError(
                f"{name}: a site frame name ({value!r}) needs a mission's site; give a 4x4 transform", name
            )
        return transform_matrix(value, name)

    @override
    def resolve(self, value: Any, context: Resolver, name: str) -> FloatArray:
        return context.frame(value, name)

    @override
    def pack(self, value: FloatArray) -> FloatArray:
        return np.ascontiguousarray(value.ravel())


class Choice(Form):
    """One of a few names; packed as its index among them."""

    integers = Size(1)

    def __init__(self, choices: tuple[str, ...]) -> None:
        self.choices = choices

    @override
    def check(self, value: Any, name: str) -> str:
        if not isinstance(value, str) or value not in self.choices:
            raise TaskArgumentError(f"unknown {name} {value!r}; valid choices: {', '.join(self.choices)}", name)
        return str(value)

    @override
    def pack(self, value: str) -> IntArray:
        return np.array([self.choices.index(value)], dtype=np.int64)


class Flag(Form):
    """Yes or no; packed as 1 or 0."""

    integers = Size(1)

    @override
    def check(self, value: Any, name: str) -> bool:
        if not isinstance(value, bool | np.bool_):
            raise TaskArgumentError(f"{name} must be true or false, got {value!r}", name)
        return bool(value)

    @override
    def pack(self, value: bool) -> IntArray:
        return np.array([int(value)], dtype=np.int64)


class JointNumbers(Form):
    """Distinct 1-based arm joint numbers, one per task row; packed as 0-based indices."""

    integers = Size(per_row=1)

    @override
    def check(self, value: Any, name: str) -> IntArray:
        given = float_array(value, name, "whole joint numbers")
        if given.ndim != 1 or given.size == 0:
            raise TaskArgumentError(f"{name} must be a non-empty list of joint numbers, got {value!r}", name)
        if not np.all(np.isfinite(given) & (given == np.floor(given))):
            raise TaskArgumentError(f"{name} must be whole joint numbers, got {given.tolist()}", name)
        numbers = given.astype(np.int64)
        if np.any(numbers < 1):
            raise TaskArgumentError(f"{name} must be 1-based joint numbers, got {numbers.tolist()}", name)
        if len(set(numbers.tolist())) != numbers.size:
            raise TaskArgumentError(f"a joint appears twice in {name}", name)
        return numbers

    @override
    def pack(self, value: IntArray) -> IntArray:
        return value - 1


class Unpacked(Form):
    """A value the measurement does not read (it shapes the activation, say); kept as given."""


# ------------------------------------------------------------------------------ fields and forms


def _bounds_check(value: Any, name: str, metadata: tuple[Any, ...]) -> None:
    """The ``Ge``/``Gt``/``Le``/``Lt`` bounds of an annotation, on a number or every entry."""
    if not metadata:
        return
    entries = np.atleast_1d(float_array(value, name))
    for bound in metadata:
        if isinstance(bound, Ge) and np.any(entries < float(bound.ge)):  # type: ignore[arg-type]
            raise TaskArgumentError(f"{name} must be at least {bound.ge}, got {value!r}", name)
        if isinstance(bound, Gt) and np.any(entries <= float(bound.gt)):  # type: ignore[arg-type]
            raise TaskArgumentError(f"{name} must be above {bound.gt}, got {value!r}", name)
        if isinstance(bound, Le) and np.any(entries > float(bound.le)):  # type: ignore[arg-type]
            raise TaskArgumentError(f"{name} must be at most {bound.le}, got {value!r}", name)
        if isinstance(bound, Lt) and np.any(entries >= float(bound.lt)):  # type: ignore[arg-type]
            raise TaskArgumentError(f"{name} must be below {bound.lt}, got {value!r}", name)


def form_of(annotation: Any) -> Form | None:
    """The form an annotation implies (None: it names none; the field must give ``form=``)."""
    from uvms_mission.tasks import parameters as vocabulary

    if annotation == vocabulary.PointRef:
        return Point()
    if annotation == vocabulary.GoalRef:
        return Frame()
    if annotation == vocabulary.JointNumbers:
        return JointNumbers()
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        base, *metadata = typing.get_args(annotation)
        lengths = [item for item in metadata if isinstance(item, Len)]
        if typing.get_origin(base) is list and lengths and lengths[0].min_length == lengths[0].max_length:
            return FloatVector(lengths[0].min_length)
        return form_of(base)
    if origin is Literal and all(isinstance(choice, str) for choice in typing.get_args(annotation)):
        return Choice(typing.get_args(annotation))
    if annotation is bool:
        return Flag()
    if annotation is float or annotation is int:
        return Scalar()
    if origin is list and typing.get_args(annotation) == (float,):
        return FloatList()
    return None


def admits_none(annotation: Any) -> bool:
    """Whether an annotation admits ``None`` (``X | None``, ``Optional[X]``, ``Any``)."""
    if annotation is None or annotation is type(None) or annotation is Any:
        return True
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return admits_none(typing.get_args(annotation)[0])
    if origin is typing.Union or origin is types.UnionType:
        return any(admits_none(member) for member in typing.get_args(annotation))
    return False


class ParameterField(NamedTuple):
    """One field of a ``Parameters`` dataclass with its form and the bounds of its annotation.

    ``optional``: its annotation admits ``None`` (the value then stands for "not given").
    """

    name: str
    form: Form
    bounds: tuple[Any, ...]
    optional: bool = True


def parameter_fields(parameters_class: type) -> tuple[ParameterField, ...]:
    """The fields of a ``Parameters`` dataclass with their forms, in declaration order.

    Raises:
        TaskArgumentError: a field whose annotation implies no form and that gives none.
    """
    cached = _FIELDS.get(parameters_class)
    if cached is not None:
        return cached
    hints = typing.get_type_hints(parameters_class, include_extras=True)
    result = []
    for field in dataclasses.fields(parameters_class):
        annotation = hints[field.name]
        form = field.metadata.get("form") or form_of(annotation)
        if form is None:
            raise TaskArgumentError(
                f"{parameters_class.__name__}.{field.name}: its annotation {annotation!r} implies no form; "
                "give parameter(..., form=...)"
            )
        bounds = typing.get_args(annotation)[1:] if typing.get_origin(annotation) is typing.Annotated else ()
        result.append(ParameterField(field.name, form, tuple(bounds), admits_none(annotation)))
    _FIELDS[parameters_class] = tuple(result)
    return _FIELDS[parameters_class]


_FIELDS: dict[type, tuple[ParameterField, ...]] = {}


def check_values(parameters_class: type, values: dict[str, Any]) -> Any:
    """The ``Parameters`` instance of checked values (defaults for those not given).

    Raises:
        TaskArgumentError: an unknown or missing parameter, or a value its form refuses.
    """
    known = {field.name for field in dataclasses.fields(parameters_class)}
    unknown = sorted(set(values) - known)
    if unknown:
        valid = ", ".join(sorted(known)) or "(none)"
        raise TaskArgumentError(f"unknown parameter {unknown[0]!r}; valid choices: {valid}")
    try:
        given = parameters_class(**values)
    except TypeError as error:  # a required parameter is missing
        raise TaskArgumentError(str(error).partition(".__init__() ")[2] or str(error)) from None
    checked = {}
    for field in parameter_fields(parameters_class):
        value = getattr(given, field.name)
        if value is None and not field.optional:
            raise TaskArgumentError(f"{field.name} must be given, got None", field.name)
        if value is not None:
            value = field.form.check(value, field.name)
            _bounds_check(value, field.name, field.bounds)
        checked[field.name] = value
    return dataclasses.replace(given, **checked)


def packed_size(parameters_class: type) -> tuple[Size, Size]:
    """How many floats and integers the fields pack, together."""
    floats, integers = NOTHING, NOTHING
    for field in parameter_fields(parameters_class):
        floats, integers = floats + field.form.floats, integers + field.form.integers
    return floats, integers


def slots(parameters_class: type) -> Any:
    """A constant per field for the kernel's named access (see the module docstring).

    A field that packs nothing has no slot; ``end`` is the slot after the last float (where a
    type that packs a derived value after its fields puts it).
    """
    entries: dict[str, tuple[int, ...]] = {}
    floats, integers = NOTHING, NOTHING
    for field in parameter_fields(parameters_class):
        packs_floats = field.form.floats != NOTHING
        start, size = (floats, field.form.floats) if packs_floats else (integers, field.form.integers)
        if size != NOTHING:
            entries[field.name] = (*start, *size)
        floats, integers = floats + field.form.floats, integers + field.form.integers
    entries["end"] = (*floats, 1, 0, 0)
    fields_type = namedtuple(f"{parameters_class.__name__}Slots", list(entries))  # type: ignore[misc]
    return fields_type(*entries.values())


@kernel(inline=True)
def _start_and_stop(slot: tuple[int, int, int, int, int, int], joints: int, rows: int) -> tuple[int, int]:
    start = slot[0] + slot[1] * joints + slot[2] * rows
    return start, start + slot[3] + slot[4] * joints + slot[5] * rows


@kernel(inline=True)
def floats_of(parameters: FloatArray, slot: tuple[int, int, int, int, int, int], joints: int, rows: int) -> FloatArray:
    """A field's floats, by its slot (``joints``: the arm's joint count, ``rows``: the task's rows)."""
    start, stop = _start_and_stop(slot, joints, rows)
    return parameters[start:stop]


@kernel(inline=True)
def integers_of(integers: IntArray, slot: tuple[int, int, int, int, int, int], joints: int, rows: int) -> IntArray:
    """A field's integers, by its slot."""
    start, stop = _start_and_stop(slot, joints, rows)
    return integers[start:stop]


_MOVING_SLOT = (
    "this slot starts after a per-joint or per-row field: read it with the arm's joint count and the "
    "task's rows, value_of(parameters, slot, joints, rows) or choice_of(integers, slot, joints, rows)"
)


@kernel(inline=True)
def _entry(slot: tuple[int, int, int, int, int, int], joints: int | None, rows: int | None) -> int:
    """Where a one-entry slot is: only a fixed place without ``joints`` and ``rows``, any with them."""
    if joints is None or rows is None:
        if slot[1] != 0 or slot[2] != 0:
            raise ValueError(_MOVING_SLOT)
        return slot[0]
    return _start_and_stop(slot, joints, rows)[0]


@kernel(inline=True)
def value_of(
    parameters: FloatArray,
    slot: tuple[int, int, int, int, int, int],
    joints: int | None = None,
    rows: int | None = None,
) -> float:
    """A one-entry field (a :class:`Scalar`) or the first value after the fields (``SLOTS.end``), by its slot.

    With ``joints`` and ``rows`` it reads any slot; without them, only one at a fixed place (before
    any per-joint or per-row field): another raises ``ValueError``, which names the fix. The slot is
    a module constant of the kernel, so the check and the offsets cost nothing at run time.
    """
    return parameters[_entry(slot, joints, rows)]


@kernel(inline=True)
def choice_of(
    integers: IntArray,
    slot: tuple[int, int, int, int, int, int],
    joints: int | None = None,
    rows: int | None = None,
) -> int:
    """A :class:`Choice` or :class:`Flag`, by its slot: the choice's index, or 0/1.

    ``joints`` and ``rows`` as for :func:`value_of`.
    """
    return integers[_entry(slot, joints, rows)]
