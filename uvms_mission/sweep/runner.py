"""Running a sweep: validate it, expand its points, run them on an executor, write the table.

Output directory layout::

    DIR/.uvms-sweep         the marker of a sweep folder (JSON; ``complete`` once every point ran)
    DIR/sweep.yaml          copy of the sweep file (the equivalent sweep file of a --param sweep)
    DIR/sweep.csv           one row per finished run: index, status, parameters, metrics, error
    DIR/runs/NNNN/          the run folder of point NNNN (as ``uvms run`` writes it) plus
                            point.json: its parameters and the content hash of its mission

``sweep.csv`` is valid at every instant (rewritten atomically after every finished run and when
the sweep stops), so an interrupted sweep leaves a valid table of what finished. ``resume``
reuses a run folder whose hash matches the point's effective mission (defaults filled in,
overrides applied) and the package version.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.mission.compile import compile_mission
from uvms_mission.mission.loader import LoadedMission
from uvms_mission.plan import Plan
from uvms_mission.provenance import mission_hash
from uvms_mission.results import MoreFiles, json_text, read_run, write_run_directory, write_text_atomic
from uvms_mission.run_folders import open_sweep_folder, remove_run_folder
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
    more_files: MoreFiles | None = None,
) -> SweepReport:
    """Run every point of a sweep and write its table.

    The folder is checked before anything runs: a new or empty folder, or (with ``resume`` or
    ``force``) a sweep folder this program wrote, and no folder of others where a point's run
    goes. ``sweep.csv`` is valid at every instant: header only at the start (unless resuming),
    rewritten after every finished point and when the sweep stops, interrupted or not.

    Args:
        sweep: the validated sweep.
        output: the sweep folder.
        executor: where the simulations run.
        resume: reuse runs whose content hash matches.
        force: start over: the sweep's own runs (``runs/NNNN`` with a run marker) are removed,
            anything else in the folder stays.
        on_row: called with every finished row (progress).
        more_files: more files of every point's run folder (``--mcap``: the MCAP file).

    Returns:
        The rows and where the table is.

    Raises:
        OutputExistsError: the folder holds a sweep and neither ``resume`` nor ``force`` is set,
            holds something that is not a sweep of this program, or ``runs/`` holds folders of
            others where points go.
        OutputError: a refused place, another sweep writing there, or not writable.
    """
    output = Path(output)
    table = output / TABLE_FILE
    width = max(4, len(str(len(sweep.points) - 1)))
    names = [f"{index:0{width}d}" for index in range(len(sweep.points))]
    rows: list[SweepRow] = []

    def write_table() -> None:
        write_text_atomic(table, table_text(sweep, rows))

    def finish(row: SweepRow) -> None:
        rows.append(row)
        write_table()
        if on_row is not None:
            on_row(row)

    with open_sweep_folder(output, names, resume=resume, force=force) as folder:
        try:
            if not resume:
                write_table()  # before the old runs go: the table never lists runs that are not there
                if force:
                    folder.remove_runs()
            write_text_atomic(output / SWEEP_COPY, sweep.text)
            jobs: list[tuple[int, Plan]] = []
            pending: dict[int, tuple[LoadedMission, Plan, str, Path]] = {}
            for index, point in enumerate(sweep.points):
                run_dir = output / RUNS_DIR / names[index]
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
                    remove_run_folder(run_dir)
                    finish(SweepRow(index, point, "failed", error=_one_line(error)))

            for index, outcome in executor.map(jobs):
                mission, plan, digest, run_dir = pending.pop(index)
                point = sweep.points[index]
                result = outcome.result
                if result is None:
                    remove_run_folder(run_dir)
                    finish(SweepRow(index, point, "failed", error=outcome.error or "failed"))
                    continue
                record = json_text({"index": index, "parameters": point, "hash": digest})
                try:
                    write_run_directory(
                        run_dir, plan, mission, result, force=True, extra={POINT_FILE: record}, more_files=more_files
                    )
                    # From the files, as a resumed sweep computes them: the same digits either way.
                    metrics = _metrics(sweep, *read_run(run_dir))
                except UvmsMissionError as error:
                    finish(SweepRow(index, point, "failed", error=_one_line(error)))
                    continue
                finish(SweepRow(index, point, "ok", metrics, run_dir=str(run_dir.relative_to(output))))
            folder.mark(complete=True)
        finally:
            write_table()
    return SweepReport(sorted(rows, key=lambda r: r.index), table, executor.description)


def _one_line(error: UvmsMissionError) -> str:
    if isinstance(error, InputError):
        return "; ".join(str(problem) for problem in error.problems)
    return str(error).replace("\n", " ")
