"""The compiled parts a run plugs into the step loop: its units, handed over as function pointers.

The step loop (:mod:`uvms_mission.simulation.step`) is compiled once, whatever a mission holds. What varies
between missions reaches it as data (the :class:`~uvms_mission.simulation.layout.Layout`) and as *units*:
kernels compiled for one fixed signature (:func:`uvms_mission.base.jit.kernel` with ``signature``),
gathered here in one :class:`Parts` record of function pointers:

``measures``
    the compiled measurement of each task type the mission uses, by slot
    (``Layout.task_code``); unused slots hold a stub;
``altitude``
    the altitude ray over a packed seafloor (a stub for a robot without altitude sensor);
``manipulability``
    the manipulability part of the snapshot (a stub when no task needs it);
``integrate``
    the vehicle pose integrator the mission names;
``chain``
    the iCAT chain (levels from a given ``(Q, rho)``, then the closing task);
``level``
    one iCAT level (the chain is given it: the chain's code does not carry a copy of it);
``second``
    TPIK 2 of parallel coordination (a stub otherwise);
``plant``
    the dynamic plant's step in a run (:func:`uvms_mission.dynamics.plant.advance_in_run`: the
    current, the plant, the state and the summary's figures; a stub for the kinematic plant,
    whose step is the integrator's);
``log_row``
    the logged row (:func:`uvms_mission.simulation.step.log_row`; every run logs);
``disturbance``
    the step's disturbance (:func:`uvms_mission.models.disturbances.disturbance_into`; a stub
    that gives none for a mission without disturbances);
``frames``
    the vehicle and arm frames that start a step's snapshot
    (:func:`uvms_mission.models.kinematics.frames_part`);
``measure``
    the tasks' measurements of a step, the snapshot's parts they need and the activation rule
    (:func:`uvms_mission.simulation.step.measure_tasks`, given ``measures``, ``manipulability``
    and ``altitude``);
``command``
    the chain(s), the velocity limits and the disturbance of a step
    (:func:`uvms_mission.simulation.step.command`, given ``chain``, ``level``, ``second`` and
    ``disturbance``);
``plant_step``
    the dynamic plant's step proper (:func:`uvms_mission.dynamics.plant.advance`), which the
    step loop hands ``plant`` as a pointer: ``plant`` does not carry a copy of its code (a stub
    for the kinematic plant).

Compiled code that calls a kernel directly carries its own copy of it, and numba optimises and
generates machine code for the whole copy again at every level of calls; through a pointer a
unit is compiled once, cached on its own, and only the units a mission uses are compiled. An
indirect call costs a few nanoseconds. Units that are not compiled yet can be compiled in
parallel worker processes (:func:`compile_units`), which leave them in the disk cache.

This module imports numba: only the code that runs a mission imports it.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numba import types
from numba.experimental import structref

from uvms_mission.base import jit
from uvms_mission.base.interrupts import HOLD
from uvms_mission.dynamics.plant import advance, advance_in_run, advance_in_run_signature, advance_signature
from uvms_mission.math.icat import (
    chain,
    chain_signature,
    icat_level,
    level_signature,
    second_chain,
    second_chain_signature,
)
from uvms_mission.models.disturbances import disturbance_into, disturbance_signature
from uvms_mission.models.environment import packed_ray_altitude
from uvms_mission.models.integrators import integrator
from uvms_mission.models.kinematics import NEEDS_MANIPULABILITY, Snapshot, frames_part, manipulability_part
from uvms_mission.simulation.layout import compiled_types
from uvms_mission.simulation.plan import MAX_TASK_TYPES, Plan
from uvms_mission.simulation.step import (
    command,
    command_signature,
    log_row,
    log_row_signature,
    measure_tasks,
    measure_tasks_signature,
    measures_type,
)
from uvms_mission.tasks.task import FloatArray, IntArray, measure_signature


@structref.register
class PartsType(types.StructRef):
    """The numba type of :class:`Parts`."""

    def preprocess_fields(self, fields: Any) -> Any:
        """Fields as plain (not literal) types."""
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Parts(structref.StructRefProxy):
    """A run's units as function pointers (see the module docstring); made by :func:`parts_for`."""


_FIELDS = (
    "measures",
    "altitude",
    "manipulability",
    "integrate",
    "chain",
    "level",
    "second",
    "plant",
    "log_row",
    "disturbance",
    "frames",
    "plant_step",
    "measure",
    "command",
)
structref.define_proxy(Parts, PartsType, list(_FIELDS))


def _function_types() -> tuple[Any, ...]:
    return (
        measures_type(),
        types.FunctionType(jit.signature_of(packed_ray_altitude)),
        types.FunctionType(jit.signature_of(manipulability_part)),
        types.FunctionType(jit.signature_of(integrator("euler_rpy"))),
        types.FunctionType(chain_signature()),
        types.FunctionType(level_signature()),
        types.FunctionType(second_chain_signature()),
        types.FunctionType(advance_in_run_signature()),
        types.FunctionType(log_row_signature()),
        types.FunctionType(disturbance_signature()),
        types.FunctionType(jit.signature_of(frames_part)),
        types.FunctionType(advance_signature()),
        types.FunctionType(measure_tasks_signature()),
        types.FunctionType(command_signature()),
    )


_FUNCTION_TYPES = _function_types()
PARTS_TYPE = PartsType(list(zip(_FIELDS, _FUNCTION_TYPES, strict=True)))


@jit.kernel(signature=lambda: PARTS_TYPE(*_FUNCTION_TYPES))
def _make_parts(
    measures,
    altitude,
    manipulability,
    integrate,
    chain,
    level,
    second,
    plant,
    log_row,
    disturbance,
    frames,
    plant_step,
    measure,
    command,
):  # type: ignore[no-untyped-def]
    return Parts(
        measures,
        altitude,
        manipulability,
        integrate,
        chain,
        level,
        second,
        plant,
        log_row,
        disturbance,
        frames,
        plant_step,
        measure,
        command,
    )


# ------------------------------------------------------------------------------ stubs


@jit.kernel(signature=measure_signature)
def _no_measure(
    snapshot: Snapshot, parameters: FloatArray, integers: IntArray, J: FloatArray, out: FloatArray, bounded: FloatArray
) -> tuple[float, bool]:
    """An unused slot: never called (no task has its code)."""
    return np.nan, False


@jit.kernel(signature=lambda: jit.signature_of(packed_ray_altitude))
def _no_altitude(
    kind: int, parameters: FloatArray, grid: FloatArray, origin: FloatArray, direction: FloatArray, max_range: float
) -> float:
    """A robot without altitude sensor: never called (its altitude is NaN without a ray)."""
    return np.nan


@jit.kernel(signature=lambda: jit.signature_of(manipulability_part))
def _no_manipulability(snapshot: Snapshot) -> None:
    """No task of the mission needs the manipulability: never called."""
    snapshot.manipulability[0] = np.nan


@jit.kernel(signature=second_chain_signature)
def _no_second_chain(
    J: FloatArray,
    activation: FloatArray,
    reference: FloatArray,
    top_start: int,
    top_stop: int,
    level_starts: IntArray,
    lambdas: FloatArray,
    thresholds: FloatArray,
    weights: FloatArray,
    top_ready: IntArray,
    top_Q: FloatArray,
    top_QP2: FloatArray,
    top_W: FloatArray,
    level: Any,
    chain: Any,
) -> FloatArray:
    """A mission without parallel coordination: never called."""
    return np.full(J.shape[1], np.nan)


@jit.kernel(signature=advance_in_run_signature)
def _no_plant(
    parameters: FloatArray,
    integers: IntArray,
    plant_state: FloatArray,
    packed_disturbances: FloatArray,
    t: float,
    wRv: FloatArray,
    dt: float,
    pose: FloatArray,
    q: FloatArray,
    measured_velocity: FloatArray,
    command: FloatArray,
    log: FloatArray,
    error_squares: FloatArray,
    counts: IntArray,
    peak: FloatArray,
    plant_step: Any,
) -> int:
    """The kinematic plant (the step integrates the command itself): never called."""
    return -1


@jit.kernel(signature=advance_signature)
def _no_plant_step(
    parameters: FloatArray,
    integers: IntArray,
    plant_state: FloatArray,
    pose: FloatArray,
    q: FloatArray,
    command: FloatArray,
    current_world: FloatArray,
    dt: float,
    pose_out: FloatArray,
    q_out: FloatArray,
    velocity_out: FloatArray,
    log_out: FloatArray,
) -> int:
    """The kinematic plant: never called."""
    return -1


@jit.kernel(signature=disturbance_signature)
def _no_disturbance(packed: FloatArray, t: float, vRw: FloatArray, disturbance: FloatArray) -> None:
    """A mission without disturbances: none (what :func:`disturbance_into` gives for no rows)."""
    for i in range(6):
        disturbance[i] = 0.0


# ------------------------------------------------------------------------------ a plan's parts


class TooManyTypesError(ValueError):
    """A mission uses more task types than the parts record has slots."""


def units_for(plan: Plan) -> dict[str, Any]:
    """The units a plan's run needs, by field of :class:`Parts` (``measures``: a list, by slot)."""
    measures = [cls.compiled for cls in compiled_types(plan)]
    if len(measures) > MAX_TASK_TYPES:
        raise TooManyTypesError(f"a mission may use at most {MAX_TASK_TYPES} task types, this one uses {len(measures)}")
    tasks = [*plan.tasks, *([] if plan.tpik2_top is None else [plan.tpik2_top])]
    needs = 0
    for task in tasks:
        needs |= type(task).needs
    return {
        "measures": measures,
        "altitude": packed_ray_altitude if plan.robot.has_altitude_sensor else _no_altitude,
        "manipulability": manipulability_part if needs & NEEDS_MANIPULABILITY else _no_manipulability,
        "integrate": integrator(plan.integrator),
        "chain": chain,
        "level": icat_level,
        "second": second_chain if plan.tpik2_top is not None else _no_second_chain,
        "plant": advance_in_run if plan.plant is not None else _no_plant,
        "plant_step": advance if plan.plant is not None else _no_plant_step,
        "log_row": log_row,
        "disturbance": disturbance_into if plan.disturbances else _no_disturbance,
        "frames": frames_part,
        "measure": measure_tasks,
        "command": command,
    }


def unit_list(units: dict[str, Any]) -> list[jit.Kernel]:
    """Every kernel of :func:`units_for`'s result, each once, and those that make the record of them."""
    found: list[jit.Kernel] = [_make_parts, _no_measure]
    for value in units.values():
        for marked in value if isinstance(value, list) else [value]:
            if marked not in found:
                found.append(marked)
    return found


def parts_for(units: dict[str, Any]) -> Parts:
    """The :class:`Parts` record of :func:`units_for`'s units (compiling or loading each).

    A record holds function pointers only, so the runs of one process that use the same units
    share one (the points of a sweep: typing its fields costs more than a short run's step loop).
    """
    return _parts_of(tuple(units["measures"]), *(units[name] for name in _FIELDS[1:]))


@functools.lru_cache(maxsize=64)
def _parts_of(measure_units: tuple[jit.Kernel, ...], *others: jit.Kernel) -> Parts:
    measures = [marked.dispatcher() for marked in measure_units]
    measures += [_no_measure.dispatcher()] * (MAX_TASK_TYPES - len(measures))
    return _make_parts(tuple(measures), *(marked.dispatcher() for marked in others))


# ------------------------------------------------------------------------------ compiling in parallel


def compile_in_this_process(names: Sequence[tuple[str, str]], claims: str | None = None) -> None:
    """Compile kernels given by ``(module, name)`` here (a worker's job): they land in the disk cache.

    With ``claims`` (a folder shared with the process that started this one), a kernel is compiled
    only if this process claims it first (:func:`_claim`): the other may have taken it.
    """
    jit.activate()
    for owner, marked in zip(names, worker_kernels(names), strict=True):
        if claims is None or _claim(Path(claims), owner):
            marked.dispatcher()


def worker_kernels(names: Sequence[tuple[str, str]]) -> list[jit.Kernel]:
    """The kernels ``(module, name)`` as a fresh process finds them, each with its signature.

    A task type's measurement gets its signature when the type is registered, not when its
    module is imported: the registry is loaded first (else the kernel would have none, and
    asking for its compiled form would compile nothing).
    """
    import importlib

    from uvms_mission.tasks.registry import registered

    registered()
    return [getattr(importlib.import_module(module_name), name) for module_name, name in names]


def _claim(folder: Path, owner: tuple[str, str]) -> bool:
    """Whether this process may compile the unit ``owner``: the first to create its file in ``folder`` may."""
    try:
        os.close(os.open(folder / ".".join(owner), os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
    except FileExistsError:
        return False
    except OSError:  # no claim can be made: compile it (twice at worst, which is harmless)
        return True
    return True


def _owner(marked: jit.Kernel) -> tuple[str, str] | None:
    """Where another process finds a kernel: its module and its name there (None: nowhere)."""
    module = sys.modules.get(marked.__module__)
    for name, value in vars(module).items() if module is not None else ():
        if value is marked:
            return marked.__module__, name
    return None


def _start_worker(names: list[tuple[str, str]], claims: str) -> subprocess.Popen[bytes] | None:
    """A fresh interpreter compiling ``names`` in order, each it claims in ``claims`` (None if it cannot be started).

    A plain subprocess, not multiprocessing: that would import the caller's main script again.
    """
    code = (
        "import json, sys; from uvms_mission.simulation.parts import compile_in_this_process; "
        "compile_in_this_process(json.loads(sys.argv[1]), sys.argv[2])"
    )
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join(path for path in sys.path if path))
    try:
        with open(Path(claims) / WORKER_LOG, "wb") as log:
            # A session of its own: the terminal's Ctrl-C reaches this process only, which decides.
            return subprocess.Popen(
                [sys.executable, "-c", code, json.dumps(names), claims],
                env=environment,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=log,
                start_new_session=True,
            )
    except OSError:
        return None


def _worker_failure(code: int, claims: Path) -> str:
    """The ``note:`` line on a worker that failed: its exit code and the last line it wrote."""
    try:
        lines = (claims / WORKER_LOG).read_text(errors="replace").strip().splitlines()
    except OSError:
        lines = []
    said = f" ({lines[-1].strip()[:200]})" if lines else ""
    return f"note: the compile worker stopped with exit code {code}{said}; this process compiled its units"


SMALL_BATCH = 2  # missing units this process compiles alone when it has nothing else to compile
WORKER_LOG = "worker.log"  # in the claims folder: what the worker wrote to stderr
WAIT_STEP = 0.1  # [s] between looks at a held Ctrl-C while waiting for the worker


def compile_units(
    units: Sequence[jit.Kernel],
    workers: int,
    started: Callable[[], None],
    compile_here: Callable[[], None] | None = None,
) -> None:
    """Compile the units that are neither compiled nor in the disk cache, up to ``workers`` at once.

    With ``workers`` > 1 a second process compiles units and leaves them in the disk cache, from
    which this process then loads them. Both take the units heaviest first (by
    :func:`~uvms_mission.base.jit.code_size`), each unit the other has not started yet, this one
    once done with ``compile_here``: the last to finish is then on a light unit, not a heavy one.

    Args:
        units: the kernels to have compiled.
        workers: the most processes compiling at once (this one included).
        started: called once before compiling anything, when something must be compiled.
        compile_here: other compiling this process does meanwhile (the step loop), if any.
    """
    missing = [marked for marked in units if not marked.is_compiled and not jit.is_cached(marked)]
    if not missing and compile_here is None:
        return
    started()
    missing.sort(key=lambda marked: -jit.code_size(marked.py_func))
    # Every unit is shared once there is the step loop to compile here or enough units to pay for
    # the worker's own start (Python, numpy, numba: ~1.5 s, more than a small unit's compile);
    # one or two units compile here. Shared units go to whichever process claims them first.
    shared = missing if compile_here or len(missing) > SMALL_BATCH else []
    owners = {marked: owner for marked in shared if (owner := _owner(marked)) is not None}
    with _claims_folder(workers > 1 and bool(owners) and jit.cache_dir() is not None) as claims:
        worker = _start_worker(list(owners.values()), claims) if claims is not None else None
        here = [marked for marked in missing if worker is None or marked not in owners]
        try:
            with HOLD.companion(worker) if worker is not None else contextlib.nullcontext():
                _compile_alongside(worker, here, compile_here, owners, Path(claims or "."))
        finally:
            code = None if worker is None else worker.poll()
            if worker is not None and code is None:  # stopped early: an interrupt, an error
                worker.terminate()
                worker.wait()
            elif code:  # its units compile here below; say why, once
                print(_worker_failure(code, Path(claims or ".")), file=sys.stderr)
    if HOLD.pending:  # Ctrl-C: the caller's held section ends now, and acts on it
        return
    # A worker that failed (no memory, killed) leaves its units to this process.
    for marked in missing:
        marked.dispatcher()


def _claims_folder(wanted: bool) -> contextlib.AbstractContextManager[str | None]:
    """A private temporary folder where the two compiling processes claim units (None: no worker)."""
    if not wanted:
        return contextlib.nullcontext(None)
    try:
        return tempfile.TemporaryDirectory(prefix="uvms-mission-claims-")
    except OSError:  # no temporary folder to share: this process compiles alone
        return contextlib.nullcontext(None)


def _compile_alongside(
    worker: subprocess.Popen[bytes] | None,
    here: list[jit.Kernel],
    compile_here: Callable[[], None] | None,
    owners: dict[jit.Kernel, tuple[str, str]],
    claims: Path,
) -> None:
    """This process's share while the worker compiles its own, then the worker's it has not started.

    Each of the worker's units is compiled by the process that claims it first; both go heaviest
    first. Once Ctrl-C is held this stops at the next unit, and stops waiting for the worker.
    """
    if compile_here is not None:
        compile_here()
    for marked in here:
        if HOLD.pending:
            return
        marked.dispatcher()
    if worker is None:
        return
    for marked, owner in owners.items():
        if HOLD.pending:
            break
        if _claim(claims, owner):  # else the worker has it
            marked.dispatcher()
    while not HOLD.pending:
        try:
            worker.wait(timeout=WAIT_STEP)
            return
        except subprocess.TimeoutExpired:
            continue


def default_workers() -> int:
    """How many processes may compile at once: the cores this process may use, at most 2."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(2, cores))
