r"""The task abstraction of the iCAT framework, and what a task type declares.

A task ``i`` of ``m`` rows is, at every step, four things read from the kinematics snapshot:

- a control variable ``x`` (reported as one scalar ``value`` for logs and conditions: a norm, an
  angle, an altitude);
- a Jacobian ``J`` (m x (n + 6)) with ``xdot = J ydot``, columns ``[qdot (n), v (3), omega (3)]``,
  the vehicle velocities in ``<v>``;
- a reference rate ``xdot_ref`` (m): ``gain * error`` for most types, a given velocity for the
  velocity tasks; saturated uniformly so that its largest component is at most ``max_speed``;
- an internal activation ``A`` (m, the diagonal of a diagonal matrix) from the bounded quantity:
  ``1`` for an equality, ``bell_increasing(x, maximum - buffer, maximum)`` for an upper bound,
  ``bell_decreasing(x, minimum, minimum + buffer)`` for a lower bound, the sum of both for two
  sides.

A task type supplies the first two and the error (or the reference) in :meth:`Task.measure`; the
base applies the gain, the saturation and the activation rule, once, for every type
(:func:`finish_rows`). The step loop then multiplies ``A`` by the task's phase activation.

A task type is one class in one module. Its class attributes are its declaration:

``name``
    the YAML ``type``;
``summary``
    one line for ``uvms tasks``;
``unit``
    the unit of its value (the ``x.<id>`` column);
``Parameters``
    a frozen dataclass of its own parameters (see :mod:`uvms_mission.tasks.parameters`);
``kinds`` and ``defaults``
    the activation kinds it accepts and its defaults for the common parameters
    (:class:`CommonParameters`);
``uses_gain``
    ``False`` when :meth:`Task.measure` gives the reference itself;
``needs``
    the parts of the snapshot it reads beyond the frames (``NEEDS_*`` of :mod:`uvms_mission.models.kinematics`);
``rate_frame``
    how its Jacobian relates to :meth:`Task.control_variable`: ``"world"`` (``J ydot`` is the rate
    of the control variable), ``"vehicle"`` (the same rate expressed in ``<v>``) or ``"velocity"``
    (``J ydot`` is the controlled velocity itself);
``compiled``
    its measurement as a kernel (:mod:`uvms_mission.base.jit`) ``(snapshot, parameters, integers, J,
    out, bounded) -> (value, active)``, which the compiled step loop calls; ``None`` for a type
    written in Python only (its :meth:`Task.measure` runs on the Python path).

and its methods build it from its parameters (:meth:`Task.build`), pack it for the compiled
measurement (:meth:`Task.pack`), describe it for drawings (:meth:`Task.scene`) and give a typical
instance for the checks every type must pass (:meth:`Task.example`).
"""

from __future__ import annotations

import abc
import dataclasses
import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal, NamedTuple, Protocol

import numpy as np
from annotated_types import Ge, Gt

from uvms_mission.base.jit import kernel
from uvms_mission.math.icat import bell_decreasing, bell_increasing
from uvms_mission.tasks.forms import NOTHING, check_values, finite_number, float_array, parameter_fields
from uvms_mission.tasks.forms import FloatArray as FloatArray
from uvms_mission.tasks.forms import IntArray as IntArray
from uvms_mission.tasks.forms import TaskArgumentError as TaskArgumentError
from uvms_mission.tasks.forms import transform_matrix as transform_matrix
from uvms_mission.tasks.forms import vector as vector
from uvms_mission.tasks.parameters import ActivationKind, GoalRef, NoParameters, PointRef, parameter

if TYPE_CHECKING:
    from uvms_mission.models.kinematics import Kinematics
    from uvms_mission.models.robot import Robot

NO_INTEGERS = np.zeros(0, dtype=np.int64)


class KindCode(enum.IntEnum):
    """An activation kind as the compiled core reads it."""

    EQUALITY = 0
    UPPER = 1  # x <= maximum
    LOWER = 2  # x >= minimum
    TWO_SIDED = 3  # both


KIND_CODES: dict[str, KindCode] = {code.name.lower(): code for code in KindCode}


def measure_signature() -> Any:
    """The numba signature every compiled measurement has (see ``compiled`` in the module docstring).

    ``(snapshot, parameters, integers, J, out, bounded) -> (value, active)``; the arrays are
    C-contiguous float64 (``integers``: int64).
    """
    from numba import types

    from uvms_mission.models.kinematics import snapshot_type

    vector = types.float64[::1]
    result = types.Tuple((types.float64, types.boolean))
    return result(snapshot_type(), vector, types.int64[::1], types.float64[:, ::1], vector, vector)


class TaskState(NamedTuple):
    """What a task contributes to one step."""

    jacobian: FloatArray  # J, (m, n + 6)
    reference: FloatArray  # xdot_ref, (m,)
    activation: FloatArray  # internal activation diagonal, (m,)
    value: float  # the control variable as one scalar, for logs and conditions


@dataclass(frozen=True)
class Activation:
    """Internal activation rule of a task.

    Attributes:
        kind: ``equality``, ``upper`` (``x <= upper``), ``lower`` (``x >= lower``) or ``two_sided``.
        lower: the lower bound (scalar or per row).
        upper: the upper bound (scalar or per row).
        buffer: width of the bell below ``upper`` / above ``lower`` (scalar or per row).

    Raises:
        TaskArgumentError: an unknown kind, a missing bound, a negative buffer, or two-sided bounds
            out of order.
    """

    kind: ActivationKind = "equality"
    lower: float | FloatArray | None = None
    upper: float | FloatArray | None = None
    buffer: float | FloatArray = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or self.kind not in KIND_CODES:
            choices = ", ".join(KIND_CODES)
            raise TaskArgumentError(f"unknown activation kind {self.kind!r}; valid choices: {choices}", "kind")
        if self.kind in ("upper", "two_sided") and self.upper is None:
            raise TaskArgumentError(f"kind {self.kind} needs 'maximum'", "maximum")
        if self.kind in ("lower", "two_sided") and self.lower is None:
            raise TaskArgumentError(f"kind {self.kind} needs 'minimum'", "minimum")
        # The bounds by the names a mission gives them (minimum, maximum).
        lower = None if self.lower is None else float_array(self.lower, "minimum")
        upper = None if self.upper is None else float_array(self.upper, "maximum")
        buffer = float_array(self.buffer, "buffer")
        if not np.all(np.isfinite(buffer)) or np.any(buffer < 0):
            raise TaskArgumentError(f"buffer must be finite and non-negative, got {self.buffer!r}", "buffer")
        if self.kind == "two_sided":
            try:
                ordered = bool(np.all(lower < upper))  # type: ignore[operator]
            except ValueError:  # shapes that do not broadcast
                raise TaskArgumentError(
                    "minimum and maximum must be one value or one per row each", "minimum"
                ) from None
            if not ordered:
                raise TaskArgumentError("minimum must be below maximum", "minimum")

    @property
    def code(self) -> int:
        """The kind as the compiled core reads it (a plain int: numba types an enum member apart)."""
        return int(KIND_CODES[self.kind])

    def bounds(self, rows: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Per-row ``(upper - buffer, upper, lower, lower + buffer)`` (NaN where there is no bound)."""
        buffer = np.broadcast_to(np.asarray(self.buffer, dtype=np.float64), (rows,))
        nan = np.full(rows, np.nan)
        upper = nan if self.upper is None else np.broadcast_to(np.asarray(self.upper, dtype=np.float64), (rows,))
        lower = nan if self.lower is None else np.broadcast_to(np.asarray(self.lower, dtype=np.float64), (rows,))
        bounds = (upper - buffer, upper, lower, lower + buffer)
        return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in bounds)  # type: ignore[return-value]

    def diagonal(self, x: float | FloatArray, rows: int) -> FloatArray:
        """Activation diagonal for the bounded quantity ``x`` (scalar: the same for every row)."""
        bounded = np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (rows,)))
        out = np.empty(rows)
        activation_into(self.code, bounded, *self.bounds(rows), out)
        return out


@kernel(inline=True)
def activation_into(
    kind: int,
    bounded: FloatArray,
    upper_start: FloatArray,
    upper: FloatArray,
    lower: FloatArray,
    lower_end: FloatArray,
    out: FloatArray,
) -> None:
    """The internal activation rule (see the module docstring), row by row, into ``out``."""
    for row in range(out.size):
        if kind == KindCode.EQUALITY:
            out[row] = 1.0
            continue
        value = 0.0
        if kind in (KindCode.UPPER, KindCode.TWO_SIDED):
            value += bell_increasing(bounded[row], upper_start[row], upper[row], 0.0, 1.0)
        if kind in (KindCode.LOWER, KindCode.TWO_SIDED):
            value += bell_decreasing(bounded[row], lower[row], lower_end[row], 0.0, 1.0)
        out[row] = value


@kernel(inline=True)
def finish_rows(
    kind: int,
    gain: float,
    max_speed: float,
    uses_gain: bool,
    active: bool,
    out: FloatArray,
    bounded: FloatArray,
    upper_start: FloatArray,
    upper: FloatArray,
    lower: FloatArray,
    lower_end: FloatArray,
    reference: FloatArray,
    activation: FloatArray,
) -> None:
    """The work every task type shares: ``reference = Sat(gain * out, max_speed)`` and the activation.

    ``out`` is the error (``uses_gain``) or the reference itself; ``max_speed`` is inf for no
    saturation. An inactive measurement (no altitude reading, a degenerate direction) gives a zero
    reference and a zero activation.
    """
    rows = out.size
    if not active:
        for row in range(rows):
            reference[row] = 0.0
            activation[row] = 0.0
        return
    peak = 0.0
    for row in range(rows):
        reference[row] = gain * out[row] if uses_gain else out[row]
        peak = max(peak, abs(reference[row]))
    if peak > max_speed:
        ratio = max_speed / peak
        for row in range(rows):
            reference[row] = reference[row] * ratio
    activation_into(kind, bounded, upper_start, upper, lower, lower_end, activation)


@dataclass(frozen=True)
class CommonParameters:
    """The parameters every task type has; a type may change their defaults (``Task.defaults``)."""

    description: str = parameter("free text for plots and tables", "")
    gain: Annotated[float, Ge(0)] = parameter("reference gain [1/s]", 0.5)
    max_speed: Annotated[float, Gt(0)] | None = parameter(
        "saturation of the reference (its largest component), in the unit of the value per second", None
    )
    kind: ActivationKind = parameter("equality, or an inequality: upper / lower bound (two_sided: both)", "equality")
    minimum: float | None = parameter("lower bound (kind lower or two_sided)", None)
    maximum: float | None = parameter("upper bound (kind upper or two_sided)", None)
    buffer: Annotated[float, Ge(0)] = parameter("width of the activation ramp inside the bound", 0.0)


ALL_COMMON_FIELDS = ("description", "gain", "max_speed", "kind", "minimum", "maximum", "buffer")
# The common fields of a task whose measurement gives the reference itself (no gain).
REFERENCE_FIELDS = ("description", "max_speed", "kind", "minimum", "maximum", "buffer")


def common_problems(task: type[Task], common: CommonParameters) -> list[str]:
    """What is wrong with the common parameters of a task of type ``task`` (empty: nothing)."""
    if common.kind not in task.kinds:
        return [f"kind {common.kind!r} is not available for this task; valid choices: {', '.join(task.kinds)}"]
    if task.bounds_from_task:
        return []
    try:
        Activation(common.kind, common.minimum, common.maximum, common.buffer)
    except TaskArgumentError as error:
        return [str(error)]
    return []


class BuildContext(Protocol):
    """What building a task from its parameters may ask of the mission being compiled."""

    @property
    def robot(self) -> Robot:
        """The mission's robot."""
        ...

    def point(self, ref: PointRef, field: str) -> FloatArray:
        """A world point given as coordinates or a site point name (problems are recorded)."""
        ...

    def frame(self, goal: GoalRef, field: str) -> FloatArray:
        """A goal frame (4x4, in the world) given by site frame name or position and rpy."""
        ...

    def problem(self, field: str, message: str) -> None:
        """Record a problem with one of the task's parameters."""
        ...


class Task(abc.ABC):
    """Base of every task type; see the module docstring for the declaration and the math.

    A task is constructed with its own parameters (the fields of its ``Parameters``) and the
    common ones: ``TaskType(target=[1.0, 2.0, -30.0], gain=0.5, activation=Activation(...))``.
    An omitted ``gain`` or ``activation`` takes the type's defaults.

    Attributes:
        parameters: the task's own parameters, checked (an instance of its ``Parameters``; each
            field also reads as an attribute: ``task.target``).
        gain: reference gain [1/s].
        max_speed: saturation of the reference (largest component), ``None`` for none.
        activation: the internal activation rule.
        rows: number of rows.
    """

    name: ClassVar[str]
    summary: ClassVar[str]
    unit: ClassVar[str]
    Parameters: ClassVar[type] = NoParameters
    kinds: ClassVar[tuple[ActivationKind, ...]] = ("equality", "upper")
    defaults: ClassVar[Mapping[str, Any]] = {}
    uses_gain: ClassVar[bool] = True
    bounds_from_task: ClassVar[bool] = False
    needs: ClassVar[int] = 0
    rate_frame: ClassVar[Literal["world", "vehicle", "velocity"]] = "world"
    compiled: ClassVar[Any] = None
    common_fields: ClassVar[tuple[str, ...]] = ALL_COMMON_FIELDS
    # iCAT parameters of a level holding only tasks of this type, when not the defaults.
    level_parameters: ClassVar[Mapping[str, float]] = {}

    rows: int

    def __init__(
        self,
        *,
        gain: float | None = None,
        max_speed: float | None = None,
        activation: Activation | None = None,
        **values: Any,
    ) -> None:
        declared = self.default_common()
        gain = (declared.gain if "gain" in self.common_fields else 0.0) if gain is None else gain
        if finite_number(gain, "gain") < 0:
            raise TaskArgumentError(f"gain must be finite and non-negative, got {gain!r}", "gain")
        if max_speed is not None and finite_number(max_speed, "max_speed") <= 0:
            raise TaskArgumentError(f"max_speed must be positive and finite, got {max_speed!r}", "max_speed")
        self.gain = float(gain)
        self.max_speed = None if max_speed is None else float(max_speed)
        self.parameters = check_values(self.Parameters, values)
        if activation is None and not self.bounds_from_task:
            activation = activation_from(declared)
        self.activation = activation or Activation()
        self.check()  # which may build the activation (bounds_from_task)
        if self.activation.kind not in self.kinds:
            choices = ", ".join(self.kinds)
            raise TaskArgumentError(
                f"kind {self.activation.kind!r} is not available for {self.name}; valid choices: {choices}", "kind"
            )

    def __getattr__(self, name: str) -> Any:
        # Only called for names not found otherwise: the parameters' fields read as attributes.
        parameters = self.__dict__.get("parameters")
        if parameters is not None and name in {field.name for field in dataclasses.fields(parameters)}:
            return getattr(parameters, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    # ------------------------------------------------------------------------- declaration hooks

    def check(self) -> None:  # noqa: B027 (a hook: most types have nothing to check)
        """Check what no single parameter shows (parameters against each other, the activation).

        Called at the end of construction; raises :class:`TaskArgumentError`. A type whose
        ``bounds_from_task`` builds its activation here (``self.activation = ...``).
        """

    @classmethod
    def resolve(cls, values: dict[str, Any], context: BuildContext) -> dict[str, Any] | None:
        """The parameters of a task built from a mission, completed against its robot.

        ``values`` holds the fields with site names already resolved. A type whose parameters
        depend on the robot (a default per joint, a joint number that must exist) records each
        problem with ``context.problem`` and returns None, or returns the completed values.
        """
        return values

    @classmethod
    def example(cls, robot: Robot) -> Task:
        """A typical instance (no saturation), the fixture of the checks every registered type must pass.

        The default: the type's defaults (a type with required parameters gives its own).
        """
        return cls()

    @classmethod
    def build(cls, parameters: Any, common: CommonParameters, context: BuildContext) -> Task | None:
        """The task from its validated parameters (its own, and the common ones); None after a problem.

        Site names are resolved (each field's form), then :meth:`resolve` completes the values
        against the robot; a value the constructor refuses is recorded as a problem of the task.
        """
        values = {
            field.name: field.form.resolve(getattr(parameters, field.name), context, field.name)
            if getattr(parameters, field.name) is not None
            else None
            for field in parameter_fields(cls.Parameters)
        }
        completed = cls.resolve(values, context)
        if completed is None:
            return None
        try:
            return cls(**completed, **cls.common_arguments(common))
        except TaskArgumentError as error:
            context.problem(error.field, str(error))
            return None

    def pack(self) -> tuple[FloatArray, IntArray]:
        """The numbers and integers the compiled measurement reads (``parameters``, ``integers``).

        The fields' packed forms in declaration order (see :func:`~uvms_mission.tasks.forms.slots`);
        a type that also reads a derived value appends it to the floats.
        """
        floats: list[FloatArray] = [np.zeros(0)]
        integers: list[IntArray] = [NO_INTEGERS]
        for field in parameter_fields(self.Parameters):
            value = getattr(self.parameters, field.name)
            if field.form.floats != NOTHING:
                floats.append(np.asarray(field.form.pack(value), dtype=np.float64))
            elif field.form.integers != NOTHING:
                integers.append(np.asarray(field.form.pack(value), dtype=np.int64))
        return np.ascontiguousarray(np.concatenate(floats)), np.ascontiguousarray(np.concatenate(integers))

    def measure(
        self, kinematics: Kinematics, J: FloatArray, out: FloatArray, bounded: FloatArray
    ) -> tuple[float, bool]:
        """Fill ``J`` (zeroed rows), ``out`` (the error, or the reference) and ``bounded``; return ``(value, active)``.

        The default runs the compiled measurement; a type written in Python overrides this.
        """
        if self.compiled is None:
            raise NotImplementedError(f"task type {self.name} declares neither a compiled nor a Python measurement")
        parameters, integers = self.pack()
        value, active = type(self).compiled(kinematics.snapshot, parameters, integers, J, out, bounded)
        return float(value), bool(active)

    @abc.abstractmethod
    def control_variable(self, kinematics: Kinematics) -> FloatArray:
        """The quantity whose rate ``J ydot`` is (a vector, or a 3x3 rotation; see ``rate_frame``)."""

    def scene(self) -> dict[str, Any]:
        """What drawings need besides the bounds (targets, goals), JSON-ready: each parameter."""
        return {
            field.name: field.form.show(getattr(self.parameters, field.name))
            for field in parameter_fields(self.Parameters)
        }

    @classmethod
    def default_common(cls) -> CommonParameters:
        """The common parameters with this type's defaults."""
        return CommonParameters(**cls.defaults)

    @classmethod
    def common_arguments(cls, common: CommonParameters) -> dict[str, Any]:
        """The constructor arguments the common parameters give (gain, max_speed, activation)."""
        arguments: dict[str, Any] = {}
        if "gain" in cls.common_fields:
            arguments["gain"] = common.gain
        if "max_speed" in cls.common_fields:
            arguments["max_speed"] = common.max_speed
        if not cls.bounds_from_task:
            arguments["activation"] = activation_from(common)
        return arguments

    # ------------------------------------------------------------------------- shared work

    def max_speed_or_inf(self) -> float:
        """``max_speed``, inf for no saturation (as the compiled core reads it)."""
        return math.inf if self.max_speed is None else self.max_speed

    def evaluate(self, kinematics: Kinematics) -> TaskState:
        """Jacobian, reference, internal activation and scalar value at this snapshot."""
        columns = kinematics.robot.control_size
        J, out, bounded = np.zeros((self.rows, columns)), np.zeros(self.rows), np.zeros(self.rows)
        value, active = self.measure(kinematics, J, out, bounded)
        reference, activation = np.empty(self.rows), np.empty(self.rows)
        finish_rows(
            self.activation.code,
            self.gain,
            self.max_speed_or_inf(),
            self.uses_gain,
            active,
            out,
            bounded,
            *self.activation.bounds(self.rows),
            reference,
            activation,
        )
        return TaskState(J, reference, activation, value)

    def __repr__(self) -> str:
        own = [(field.name, getattr(self.parameters, field.name)) for field in dataclasses.fields(self.parameters)]
        common = [("gain", self.gain), ("max_speed", self.max_speed), ("activation", self.activation)]
        shown = ", ".join(f"{name}={_short(value)}" for name, value in [*own, *common])
        return f"{type(self).__name__}({shown})"


def _short(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return np.array2string(value, precision=6, separator=", ", max_line_width=10_000).replace("\n", "")
    return repr(value)


def activation_from(common: CommonParameters) -> Activation:
    """The activation rule the common parameters describe."""
    return Activation(common.kind, common.minimum, common.maximum, common.buffer)
