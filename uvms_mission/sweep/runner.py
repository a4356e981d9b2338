"""Running a sweep: validate it, expand its points, run them on an executor, write the table.

Output directory layout::

    DIR/sweep.yaml          copy of the sweep file (the equivalent sweep file of a --param sweep)
    DIR/sweep.csv           one row per finished run: index, status, parameters, metrics, error
    DIR/runs/NNNN/          the run directory of point NNNN (as ``uvms run`` writes it) plus
                            point.json: its parameters and the content hash of its mission

``sweep.csv`` is rewritten atomically after every finished run, so an interrupted sweep leaves a
valid table of what finished. ``resume`` reuses a run directory whose hash matches the point's
effective mission (defaults filled in, overrides applied) and the package version.
"""

from __future__ import annotations

import csv
import io
import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uvms_mission.api import write_run_directory
from uvms_mission.errors import InputError, OutputExistsError, UvmsMissionError
from uvms_mission.mission.compile import compile_mission
from uvms_mission.mission.loader import LoadedMission
from uvms_mission.plan import Plan
from uvms_mission.provenance import mission_hash
from uvms_mission.results import read_run, write_text_atomic
from uvms_mission.run_result import RunResult
from uvms_mission.sweep.executors import Executor
from uvms_mission.sweep.loader import LoadedSweep, load_point
from uvms_mission.sweep.metrics import Columns, metric_text
from uvms_mission.sweep.points import Point

TABLE_FILE = "sweep.csv"
SWEEP_COPY = "sweep.yaml"
POINT_FILE = "point.json"
RUNS_DIR = "runs"


@dataclass
class SweepRow:
    """One finished run of a sweep."""

    index: int
    parameters: Point
    status: str  # ok | failed
    metrics: dict[str, Any] = field(default_factory=dict)
    error: str = ""
    run_dir: str = ""
    reused: bool = False


@dataclass
class SweepReport:
    """What a sweep did."""

    rows: list[SweepRow]
    table: Path
    executor: str

    @property
    def failed(self) -> int:
        """Number of failed runs."""
        return sum(row.status == "failed" for row in self.rows)

    @property
    def reused(self) -> int:
        """Number of runs taken from an earlier sweep (``resume``)."""
        return sum(row.reused for row in self.rows)


def _columns(result: RunResult) -> Columns:
    return {name: result.column(name) for name in result.columns if name != "phase"}


def _metrics(sweep: LoadedSweep, columns: Columns, phases: list[str], summary: dict[str, Any]) -> dict[str, Any]:
    return {metric.name: metric.compute(columns, phases, summary) for metric in sweep.metrics}


def table_text(sweep: LoadedSweep, rows: list[SweepRow]) -> str:
    """The ``sweep.csv`` text of the finished rows, in point order."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    metric_names = [metric.name for metric in sweep.metrics]
    writer.writerow(["index", "status", *sweep.spec.parameters, *metric_names, "error", "run_dir", "reused"])
    for row in sorted(rows, key=lambda r: r.index):
        writer.writerow(
            [
                row.index,
                row.status,
                *(metric_text(row.parameters[path]) for path in sweep.spec.parameters),
                *(metric_text(row.metrics.get(name)) for name in metric_names),
                row.error,
                row.run_dir,
                metric_text(row.reused),
            ]
        )
    return buffer.getvalue()


def _reusable(run_dir: Path, digest: str) -> tuple[Columns, list[str], dict[str, Any]] | None:
    try:
        recorded = json.loads((run_dir / POINT_FILE).read_text(encoding="utf-8"))
        if recorded.get("hash") != digest:
            return None
        columns, phases, summary = read_run(run_dir)
    except (OSError, ValueError, InputError):
        return None
    return columns, phases, summary


def run_sweep(
    sweep: LoadedSweep,
    output: str | Path,
    executor: Executor,
    resume: bool = False,
    force: bool = False,
    on_row: Callable[[SweepRow], None] | None = None,
) -> SweepReport:
    """Run every point of a sweep and write its table.

    Args:
        sweep: the validated sweep.
        output: the sweep directory.
        executor: where the simulations run.
        resume: reuse runs whose content hash matches.
        force: start over in an existing sweep directory.
        on_row: called with every finished row (progress).

    Returns:
        The rows and where the table is.

    Raises:
        OutputExistsError: the directory holds a sweep and neither ``resume`` nor ``force`` is set.
    """
    output = Path(output)
    table = output / TABLE_FILE
    if output.exists() and any(output.iterdir()) and not (resume or force):
        raise OutputExistsError(f"{output} already holds a sweep; pass --resume to continue it or --force to redo it")
    if force and not resume and (output / RUNS_DIR).is_dir():
        shutil.rmtree(output / RUNS_DIR)
    (output / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    write_text_atomic(output / SWEEP_COPY, sweep.text)
    width = max(4, len(str(len(sweep.points) - 1)))
    rows: list[SweepRow] = []

    def finish(row: SweepRow) -> None:
        rows.append(row)
        write_text_atomic(table, table_text(sweep, rows))
        if on_row is not None:
            on_row(row)

    jobs: list[tuple[int, Plan]] = []
    pending: dict[int, tuple[LoadedMission, Plan, str, Path]] = {}
    for index, point in enumerate(sweep.points):
        run_dir = output / RUNS_DIR / f"{index:0{width}d}"
        relative = str(run_dir.relative_to(output))
        try:
            mission = load_point(sweep, point)
            digest = mission_hash(mission)
            reusable = _reusable(run_dir, digest) if resume else None
            if reusable is not None:
                columns, phases, summary = reusable
                metrics = _metrics(sweep, columns, phases, summary)
                finish(SweepRow(index, point, "ok", metrics, run_dir=relative, reused=True))
                continue
            plan = compile_mission(mission)
            jobs.append((index, plan))
            pending[index] = (mission, plan, digest, run_dir)
        except UvmsMissionError as error:
            shutil.rmtree(run_dir, ignore_errors=True)
            finish(SweepRow(index, point, "failed", error=_one_line(error)))

    for index, outcome in executor.map(jobs):
        mission, plan, digest, run_dir = pending.pop(index)
        point = sweep.points[index]
        if outcome.result is None:
            shutil.rmtree(run_dir, ignore_errors=True)
            finish(SweepRow(index, point, "failed", error=outcome.error or "failed"))
            continue
        record = json.dumps({"index": index, "parameters": point, "hash": digest}, indent=2) + "\n"
        write_run_directory(run_dir, plan, mission, outcome.result, force=True, extra={POINT_FILE: record})
        result = outcome.result
        metrics = _metrics(sweep, _columns(result), result.phases(), result.summary)
        finish(SweepRow(index, point, "ok", metrics, run_dir=str(run_dir.relative_to(output))))
    if not rows:
        write_text_atomic(table, table_text(sweep, rows))
    return SweepReport(sorted(rows, key=lambda r: r.index), table, executor.description)


def _one_line(error: UvmsMissionError) -> str:
    if isinstance(error, InputError):
        return "; ".join(str(problem) for problem in error.problems)
    return str(error).replace("\n", " ")
