"""One point of a sweep (or one trial of a study), run where the executor puts it.

A worker gets a :class:`PointJob` (the base mission's data, the point's values, where its run
folder goes) and does everything a point needs: load and validate its mission, compile it, reuse
a matching run folder (``resume``) or simulate, write the run folder and compute the metrics from
the written files. The calling process only hands out jobs and appends the rows that come back,
so its work and memory do not grow with the number of points. When the workers do not share this
machine's files (a remote Dask cluster), the job has no run folder: the result comes back and
:func:`write_point` writes it here, and ``resume`` is decided here before the point is handed
out (:func:`reused_here`).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.formats.mission.compile import compile_mission
from uvms_mission.formats.mission.loader import LoadedMission, load_mission, mission_from_data
from uvms_mission.formats.yamlfile import Positions
from uvms_mission.runs.folders import remove_run_folder
from uvms_mission.runs.provenance import mission_hash
from uvms_mission.runs.results import FolderFiles, MoreFiles, json_text, read_run, write_run_directory
from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import RunResult
from uvms_mission.sweep.executors import simulate_plan
from uvms_mission.sweep.metrics import Columns, resolve_metric
from uvms_mission.sweep.points import Point

POINT_FILE = "point.json"


@dataclass(frozen=True)
class PointRecipe:
    """What every point of a sweep shares: the base mission and what to measure.

    Attributes:
        mission_path: the base mission file (named in the run folders; read only without ``mission_data``).
        mission_data: the base mission file's data and positions, read once by the caller.
        fixed: the fixed overrides, dotted path -> value.
        max_steps: the most steps a point's mission may need.
        metric_names: the metrics of a row.
        timeout: time limit of one simulation [s]; None for none.
        more_files: more files of every point's run folder (``--mcap``: the MCAP file); a
            module-level function, so that workers receive it.
    """

    mission_path: Path
    mission_data: tuple[Any, Positions] | None
    fixed: dict[str, Any]
    max_steps: int
    metric_names: tuple[str, ...]
    timeout: float | None = None
    more_files: MoreFiles | None = None


@dataclass(frozen=True)
class PointJob:
    """One point to run.

    Attributes:
        recipe: what the points share.
        index: the point's number.
        point: its values, dotted path -> value.
        run_dir: where its run folder goes; None when the caller writes it (:func:`write_point`).
        resume: reuse the run folder there if it holds this very point.
    """

    recipe: PointRecipe
    index: int
    point: Point
    run_dir: Path | None
    resume: bool = False


@dataclass
class PointOutcome:
    """What a point gave: its metrics, or why it failed.

    Attributes:
        status: ``ok`` or ``failed``.
        metrics: metric name -> value (ok points).
        error: the one-line reason of a failed point.
        reused: the run folder was already there (``resume``).
        result: the run, when the job had no run folder (the caller writes it).
        digest: the content hash of the point's mission.
    """

    status: str
    metrics: dict[str, Any] = field(default_factory=dict)
    error: str = ""
    reused: bool = False
    result: RunResult | None = None
    digest: str = ""


def overrides_of(values: dict[str, Any]) -> list[str]:
    """``path=value`` overrides; JSON is YAML, so every value reads back as written (floats to the last digit)."""
    return [f"{path}={json.dumps(value)}" for path, value in values.items()]


def point_mission(recipe: PointRecipe, point: Point) -> LoadedMission:
    """The validated mission of one point: the base mission, the fixed overrides, then the point's values.

    Raises:
        InputError: the point's mission is invalid.
    """
    overrides = overrides_of({**recipe.fixed, **point})
    if recipe.mission_data is None:
        return load_mission(recipe.mission_path, overrides, recipe.max_steps)
    data, positions = recipe.mission_data
    return mission_from_data(data, positions, recipe.mission_path, overrides, recipe.max_steps)


def one_line(error: UvmsMissionError) -> str:
    """An error as one line for a table cell."""
    if isinstance(error, InputError):
        return "; ".join(str(problem) for problem in error.problems)
    return str(error).replace("\n", " ")


def point_metrics(names: Sequence[str], plan: Plan, run_dir: Path) -> dict[str, Any]:
    """The metrics of a written run folder (read back, so that a reused folder gives the same digits)."""
    columns: Columns
    columns, phases, summary = read_run(run_dir)
    return {name: resolve_metric(name, plan).compute(columns, phases, summary) for name in names}


def _recorded_hash(run_dir: Path) -> str | None:
    try:
        return json.loads((run_dir / POINT_FILE).read_text(encoding="utf-8")).get("hash")
    except (OSError, ValueError, AttributeError):
        return None


def _holds_more_files(more_files: MoreFiles | None, run_dir: Path) -> bool:
    """Whether ``run_dir`` holds every file ``more_files`` makes, the missing ones written now when they can be."""
    if more_files is None:
        return True
    if not isinstance(more_files, FolderFiles):
        return False  # its files are made from a finished run only
    if all((run_dir / name).is_file() for name in more_files.names):
        return True
    try:
        more_files.into_folder(run_dir)
    except UvmsMissionError:
        return False
    return all((run_dir / name).is_file() for name in more_files.names)


def reused_run(recipe: PointRecipe, plan: Plan, digest: str, run_dir: Path) -> PointOutcome | None:
    """The outcome of a run folder that already holds this very point (``resume``); None when it must run.

    The folder is reused when its recorded hash is the point's, it reads back as a whole run, and
    it holds every file ``recipe.more_files`` makes (a missing MCAP file is written from the folder).
    """
    if _recorded_hash(run_dir) != digest:
        return None
    return _reused(recipe, plan, digest, run_dir)


def _reused(recipe: PointRecipe, plan: Plan, digest: str, run_dir: Path) -> PointOutcome | None:
    """:func:`reused_run` once the folder's recorded hash is known to be the point's."""
    try:
        metrics = point_metrics(recipe.metric_names, plan, run_dir)
    except (OSError, ValueError, UvmsMissionError):
        return None  # not a complete run after all: run it again
    if not _holds_more_files(recipe.more_files, run_dir):
        return None
    return PointOutcome("ok", metrics, reused=True, digest=digest)


def reused_here(recipe: PointRecipe, point: Point, run_dir: Path) -> PointOutcome | None:
    """``resume`` decided where the run folders are, before the point goes to a worker that cannot see them.

    Only the point's mission is built and hashed (validation, no simulation); None when the point
    must run: no matching run folder, or an invalid point (its worker reports why).
    """
    recorded = _recorded_hash(run_dir)
    if recorded is None:
        return None
    try:
        mission = point_mission(recipe, point)
        digest = mission_hash(mission.record())
        if digest != recorded:
            return None
        plan = compile_mission(mission)
    except UvmsMissionError:
        return None
    return _reused(recipe, plan, digest, run_dir)


def run_point(job: PointJob) -> PointOutcome:
    """Run one point: validate, compile, reuse or simulate, write its run folder, measure it.

    Never raises for the point's own trouble (an invalid value, a diverging simulation, the time
    limit, a folder that cannot be written): that is a failed outcome, and the sweep goes on.
    """
    recipe, run_dir = job.recipe, job.run_dir
    try:
        mission = point_mission(recipe, job.point)
        digest = mission_hash(mission.record())
        plan = compile_mission(mission)
    except UvmsMissionError as error:
        if run_dir is not None:
            remove_run_folder(run_dir)
        return PointOutcome("failed", error=one_line(error))
    if job.resume and run_dir is not None:
        reused = reused_run(recipe, plan, digest, run_dir)
        if reused is not None:
            return reused
    outcome = simulate_plan(plan, recipe.timeout)
    if outcome.result is None:
        if run_dir is not None:
            remove_run_folder(run_dir)
        return PointOutcome("failed", error=outcome.error or "failed")
    if run_dir is None:
        return PointOutcome("ok", result=outcome.result, digest=digest)
    return write_point(job, outcome.result, mission, plan, digest)


def write_point(
    job: PointJob,
    result: RunResult,
    mission: LoadedMission | None = None,
    plan: Plan | None = None,
    digest: str | None = None,
    run_dir: Path | None = None,
) -> PointOutcome:
    """Write a point's run folder (``point.json`` included) and measure it from the written files.

    ``mission``, ``plan`` and ``digest`` are rebuilt from the job when not given (a result that
    came back from a worker without this machine's files).
    """
    run_dir = run_dir or job.run_dir
    assert run_dir is not None
    try:
        if mission is None or plan is None or digest is None:
            mission = point_mission(job.recipe, job.point)
            plan, digest = compile_mission(mission), mission_hash(mission.record())
        record = json_text({"index": job.index, "parameters": job.point, "hash": digest})
        write_run_directory(
            run_dir,
            plan,
            mission.record(),
            result,
            force=True,
            extra={POINT_FILE: record},
            more_files=job.recipe.more_files,
        )
        return PointOutcome("ok", point_metrics(job.recipe.metric_names, plan, run_dir), digest=digest)
    except UvmsMissionError as error:
        remove_run_folder(run_dir)
        return PointOutcome("failed", error=one_line(error))
