"""Running a sweep: hand its points to an executor one by one, append the rows that come back.

Output directory layout::

    DIR/.uvms-sweep         the marker of a sweep folder (JSON; ``complete`` once the sweep finished:
                            every point ran or the stopping rule was met)
    DIR/sweep.yaml          copy of the sweep file (the equivalent sweep file of a --param sweep)
    DIR/sweep.csv           one row per finished run: index, status, parameters, metrics, [success], error
    DIR/sweep.json          what the sweep did: counts, executor, and the success rate with its intervals
    DIR/runs/NNNN/          the run folder of point NNNN (as ``uvms run`` writes it) plus
                            point.json: its parameters and the content hash of its mission

Points are built, validated, compiled and run by the workers (:mod:`uvms_mission.sweep.point_run`),
which write their own run folders; this process holds neither the points nor the rows.
``sweep.csv`` is valid at every instant (appended row by row, sorted once at the end), so an
interrupted sweep leaves a valid table of what finished. ``resume`` reuses a run folder whose
hash matches the point's effective mission (defaults filled in, overrides applied) and the
package version, and that holds every file ``more_files`` makes (a missing MCAP file is written
from the folder). Workers that see the run folders decide it; for workers that do not (a remote
Dask cluster) this process does, before handing the point out, and a reused point goes nowhere.

With a success condition, ``until_halfwidth`` stops the sweep once the Wilson interval of the
first k points (in index order, whatever order they finish in) is narrower than plus or minus
the half-width: the table then holds exactly points 0 to k-1, the same on every rerun.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uvms_mission.base.files import write_text_atomic
from uvms_mission.errors import InputError, Problem
from uvms_mission.runs.folders import SweepFolder, open_sweep_folder, remove_run_folder
from uvms_mission.runs.results import MoreFiles, json_text
from uvms_mission.sweep.executors import Executor
from uvms_mission.sweep.intervals import DEFAULT_LEVEL, SuccessRate, wilson_halfwidth
from uvms_mission.sweep.loader import LoadedSweep, sweep_recipe
from uvms_mission.sweep.point_run import PointJob, PointOutcome, reused_here, run_point, write_point
from uvms_mission.sweep.points import Point
from uvms_mission.sweep.table import TableWriter, read_table_rows, typed_cell

TABLE_FILE = "sweep.csv"
SWEEP_COPY = "sweep.yaml"
SUMMARY_FILE = "sweep.json"
RUNS_DIR = "runs"
SUCCESS_COLUMN = "success"
TRAILING_COLUMNS = ("error", "run_dir", "reused")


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
    success: bool | None = None  # the success condition held (None: the sweep declares none)


@dataclass
class SweepReport:
    """What a sweep did; its rows are read back from the table when asked for.

    Attributes:
        table: ``sweep.csv``.
        executor: where the runs ran.
        parameters: the swept parameters (the table's columns after ``status``).
        metrics: the metric columns.
        runs: rows in the table.
        failed: failed rows.
        reused: rows taken from an earlier sweep (``resume``).
        success: the success rate, if the sweep declares a condition.
        stopped_at: the number of points after which ``until_halfwidth`` stopped the sweep (None: it ran them all).
    """

    table: Path
    executor: str
    parameters: list[str]
    metrics: list[str]
    runs: int = 0
    failed: int = 0
    reused: int = 0
    success: SuccessRate | None = None
    stopped_at: int | None = None

    @property
    def rows(self) -> list[SweepRow]:
        """Every row of the table, in index order, values typed."""
        return list(iter_rows(self.table, self.parameters, self.metrics))


def iter_rows(table: Path, parameters: list[str], metrics: list[str]) -> Iterator[SweepRow]:
    """The rows of a sweep table, in index order, values typed (:func:`~uvms_mission.sweep.table.typed_cell`)."""
    _, rows = read_table_rows(table)
    for row in rows:
        success = row.get(SUCCESS_COLUMN)
        yield SweepRow(
            int(row["index"]),
            {path: typed_cell(row[path]) for path in parameters},
            row["status"],
            {name: typed_cell(row[name]) for name in metrics} if row["status"] == "ok" else {},
            row["error"],
            row["run_dir"],
            row["reused"] == "true",
            None if success is None else success == "true",
        )


def table_columns(sweep: LoadedSweep) -> list[str]:
    """The header of ``sweep.csv``."""
    success = [SUCCESS_COLUMN] if sweep.success is not None else []
    return ["index", "status", *sweep.spec.parameters, *sweep.metric_names, *success, *TRAILING_COLUMNS]


class _Prefix:
    """The success count of points 0..k-1 for the longest k that has finished (the sequential stopping rule)."""

    def __init__(self, halfwidth: float, level: float) -> None:
        self.halfwidth = halfwidth
        self.level = level
        self.count = 0
        self.successes = 0
        self.waiting: dict[int, bool] = {}  # finished points beyond the prefix
        self.stopped_at: int | None = None

    def add(self, index: int, success: bool) -> None:
        """Count a finished point; :attr:`stopped_at` is set once the prefix's interval is narrow enough."""
        self.waiting[index] = success
        while self.stopped_at is None and self.count in self.waiting:
            self.successes += self.waiting.pop(self.count)
            self.count += 1
            if wilson_halfwidth(self.successes, self.count, self.level) <= self.halfwidth:
                self.stopped_at = self.count


def run_sweep(
    sweep: LoadedSweep,
    output: str | Path,
    executor: Executor,
    resume: bool = False,
    force: bool = False,
    on_row: Callable[[SweepRow], None] | None = None,
    level: float = DEFAULT_LEVEL,
    until_halfwidth: float | None = None,
    more_files: MoreFiles | None = None,
) -> SweepReport:
    """Run every point of a sweep and write its table.

    The folder is checked before anything runs: a new or empty folder, or (with ``resume`` or
    ``force``) a sweep folder this program wrote, and no folder of others where a point's run
    goes. ``sweep.csv`` is valid at every instant: header only at the start, one line appended
    per finished point, sorted when the sweep stops, interrupted or not.

    Args:
        sweep: the validated sweep.
        output: the sweep folder.
        executor: where the points run.
        resume: reuse runs whose content hash matches.
        force: start over: the sweep's own runs (``runs/NNNN`` with a run marker) are removed,
            anything else in the folder stays.
        on_row: called with every finished row (progress).
        level: confidence level of the success rate's intervals.
        until_halfwidth: stop once the Wilson interval of the first points is within plus or
            minus this (needs a success condition).
        more_files: more files of every point's run folder (``--mcap``: the MCAP file).

    Returns:
        The counts, the success rate and where the table is.

    Raises:
        InputError: ``until_halfwidth`` without a success condition, or a level outside (0, 1).
        OutputExistsError: the folder holds a sweep and neither ``resume`` nor ``force`` is set,
            holds something that is not a sweep of this program, or ``runs/`` holds folders of
            others where points go.
        OutputError: a refused place, another sweep writing there, or not writable.
    """
    if until_halfwidth is not None and sweep.success is None:
        raise InputError([Problem("--until-halfwidth", 0, 0, "", "needs a success condition (success: in the sweep)")])
    if not 0 < level < 1:
        raise InputError([Problem("--level", 0, 0, "", f"a confidence level is between 0 and 1, not {level:g}")])
    sweeping = _Sweeping(sweep, Path(output), executor, resume, on_row, level, until_halfwidth, more_files)
    names = (sweeping.run_dir_of(index).name for index in range(len(sweep.points)))
    with open_sweep_folder(output, names, resume=resume, force=force) as folder:
        sweeping.run(folder, executor, start_over=force and not resume)
    return sweeping.report


@dataclass
class _Sweeping:
    """One sweep as its points come back: the table, the counts, the stopping rule, the run folders."""

    sweep: LoadedSweep
    output: Path
    executor: Executor
    resume: bool
    on_row: Callable[[SweepRow], None] | None
    level: float
    until_halfwidth: float | None
    more_files: MoreFiles | None

    def __post_init__(self) -> None:
        sweep, executor = self.sweep, self.executor
        self.width = max(4, len(str(len(sweep.points) - 1)))
        self.parameters = list(sweep.spec.parameters)
        self.report = SweepReport(self.output / TABLE_FILE, executor.description, self.parameters, sweep.metric_names)
        self.recipe = sweep_recipe(sweep, executor.point_timeout, self.more_files)
        self.writer = TableWriter(self.report.table, table_columns(sweep))
        self.successes = 0
        self.prefix = _Prefix(self.until_halfwidth, self.level) if self.until_halfwidth is not None else None
        self.handed: dict[int, Point] = {}  # the values of the points handed out and not yet back
        self.ahead: dict[
            int, SweepRow
        ] = {}  # rows in the table beyond the stopping rule's prefix (few: those in flight)

    def run_dir_of(self, index: int) -> Path:
        """The run folder of point ``index``."""
        return self.output / RUNS_DIR / f"{index:0{self.width}d}"

    def run(self, folder: SweepFolder, executor: Executor, start_over: bool) -> None:
        """Hand out the points, append their rows; the table sorted and ``sweep.json`` written however it stops."""
        complete = False
        try:
            self.writer.start()  # before the old runs go: the table never lists runs that are not there
            if start_over:
                folder.remove_runs()
            write_text_atomic(self.output / SWEEP_COPY, self.sweep.text)
            # After the stopping rule is met no point is handed out, and the points in flight are
            # waited for (then left out): a worker stopped mid-point would leave a half-written run.
            for index, value, error in executor.run(run_point, self._jobs(executor.shares_files)):
                outcome = value if error is None else PointOutcome("failed", error=error)
                if outcome.status == "failed":  # an earlier run of the point goes (a worker may not see it)
                    remove_run_folder(self.run_dir_of(index))
                self._finish(index, outcome)
            complete = True
        finally:
            self._settle()
            summary = summary_document(self.sweep, self.report, complete, self.until_halfwidth)
            write_text_atomic(self.output / SUMMARY_FILE, json_text(summary))
            if complete:
                folder.mark(complete=True)

    def _jobs(self, shared: bool) -> Iterator[tuple[int, PointJob]]:
        for index, point in enumerate(self.sweep.points):
            if self.prefix is not None and self.prefix.stopped_at is not None:
                return
            self.handed[index] = point
            if self.resume and not shared:  # the workers cannot see the run folders: reuse is decided here
                reused = reused_here(self.recipe, point, self.run_dir_of(index))
                if reused is not None:
                    self._finish(index, reused)
                    continue
            yield index, PointJob(self.recipe, index, point, self.run_dir_of(index) if shared else None, self.resume)

    def _count(self, row: SweepRow, sign: int) -> None:
        self.report.runs += sign
        self.report.failed += sign * (row.status == "failed")
        self.report.reused += sign * row.reused
        self.successes += sign * bool(row.success)

    def _finish(self, index: int, outcome: PointOutcome) -> None:
        """Append a finished point's row and count it (the stopping rule included)."""
        sweep = self.sweep
        point = self.handed.pop(index)
        if outcome.result is not None:  # came back from a worker without our files
            outcome = write_point(
                PointJob(self.recipe, index, point, self.run_dir_of(index), self.resume), outcome.result
            )
        success = None if sweep.success is None else outcome.status == "ok" and sweep.success.holds(outcome.metrics)
        relative = f"{RUNS_DIR}/{self.run_dir_of(index).name}" if outcome.status == "ok" else ""
        row = SweepRow(index, point, outcome.status, outcome.metrics, outcome.error, relative, outcome.reused, success)
        self._append(row)
        self._count(row, +1)
        if self.on_row is not None:
            self.on_row(row)
        if self.prefix is None:
            return
        self.ahead[index] = row
        self.prefix.add(index, bool(success))
        for settled in [i for i in self.ahead if i < self.prefix.count]:
            del self.ahead[settled]

    def _append(self, row: SweepRow) -> None:
        success_cells = [] if self.sweep.success is None else [row.success]
        self.writer.append(
            [
                row.index,
                row.status,
                *(row.parameters[path] for path in self.parameters),
                *(row.metrics.get(name) for name in self.report.metrics),
                *success_cells,
                row.error,
                row.run_dir,
                row.reused,
            ]
        )

    def _settle(self) -> None:
        """Leave out what finished after the stopping point, sort the table, count the success rate."""
        stop = self.prefix.stopped_at if self.prefix is not None else None
        for index, row in self.ahead.items():
            if stop is not None and index >= stop:  # after the stopping point: not part of the result
                self._count(row, -1)
                remove_run_folder(self.run_dir_of(index))
        for index in self.handed:
            if stop is not None and index >= stop:  # stopped while running: a folder it wrote goes too
                remove_run_folder(self.run_dir_of(index))
        self.writer.finish(None if stop is None else lambda index: index < stop)
        self.report.stopped_at = stop
        if self.sweep.success is not None:
            self.report.success = SuccessRate(self.successes, self.report.runs, self.level)


def summary_document(
    sweep: LoadedSweep, report: SweepReport, complete: bool, until_halfwidth: float | None
) -> dict[str, Any]:
    """``sweep.json``: what the sweep did."""
    document: dict[str, Any] = {
        "sweep": sweep.spec.name,
        "points": len(sweep.points),
        "runs": report.runs,
        "ok": report.runs - report.failed,
        "failed": report.failed,
        "reused": report.reused,
        "executor": report.executor,
        "complete": complete,
    }
    if until_halfwidth is not None:
        document["until_halfwidth"] = until_halfwidth
        document["stopped_at"] = report.stopped_at
    if report.success is not None and sweep.success is not None:
        document["success"] = {"condition": sweep.success.text, **report.success.document()}
    return document
