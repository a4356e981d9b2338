"""Running a study: Optuna asks for trials here, the executor's workers run them as sweep points.

Output directory layout::

    DIR/.uvms-sweep         the folder's marker (a study folder is a sweep folder of trials)
    DIR/study.db            the Optuna study (SQLite, Optuna's own schema: optuna-dashboard reads it)
    DIR/study.yaml          copy of the study file (the equivalent study file of a --param study)
    DIR/trials.csv          one row per trial: trial, status, parameters, value, metrics, error, run_dir
    DIR/study.json          the best trial (parameters, value, the command that reproduces it), counts
    DIR/runs/NNNN/          the run folder of trial NNNN, as a sweep point's

Trials are asked for in batches of ``batch`` (a study's course depends on the batch, not on the
number of workers), each batch with the sampler seeded from the study's seed and the number of
its first trial, and each trial is told as soon as its run is back; so a study gives the same
trials on every executor and on every rerun with the same seed. A trial whose run failed, or
whose objective has no value, is told as failed; one that violates the constraint is complete
but infeasible (its constraint value, which TPE learns from, is positive) and never the best.
``resume`` continues a study: trials left running by a killed ``uvms tune`` are run again
(their run folder is reused when it was complete) and told, then new ones are asked for until
the study has ``trials`` trials.
"""

from __future__ import annotations

import csv
import io
import json
import math
import shlex
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uvms_mission.base.files import write_text_atomic
from uvms_mission.errors import OutputError, UvmsMissionError
from uvms_mission.formats.mission.loader import DEFAULT_MAX_STEPS
from uvms_mission.runs.folders import open_sweep_folder, remove_run_folder
from uvms_mission.runs.results import json_text
from uvms_mission.study.loader import LoadedStudy
from uvms_mission.study.schema import Sampler
from uvms_mission.study.space import distributions, point_of
from uvms_mission.sweep.executors import Executor
from uvms_mission.sweep.metrics import metric_text
from uvms_mission.sweep.point_run import PointJob, PointOutcome, reused_here, run_point, write_point
from uvms_mission.sweep.points import Point

OPTUNA_MISSING = "Optuna is not installed; install the extra: pip install 'uvms-mission[tune]'"
STORAGE_FILE = "study.db"
TRIALS_FILE = "trials.csv"
STUDY_COPY = "study.yaml"
SUMMARY_FILE = "study.json"
RUNS_DIR = "runs"
STATUS = "status"  # user attribute: ok | infeasible | failed (and, in the table, interrupted)
METRICS = "metrics"
ERROR = "error"
RUN_DIR = "run_dir"


@dataclass
class TrialRow:
    """One told trial, as ``trials.csv`` has it."""

    number: int
    status: str
    parameters: dict[str, Any]
    value: float | None
    metrics: dict[str, Any]
    error: str
    run_dir: str


@dataclass
class StudyReport:
    """What a study did.

    Attributes:
        directory: the study folder.
        storage: the study's database URL.
        trials: every trial, by number.
        best: the best feasible trial (None: none yet).
        command: the ``uvms run`` command that reproduces the best trial.
        importance: parameter -> importance (PED-ANOVA) of the complete trials (empty with fewer than two).
        executor: where the runs ran.
    """

    directory: Path
    storage: str
    trials: list[TrialRow]
    best: TrialRow | None
    command: str | None
    importance: dict[str, float]
    executor: str

    def count(self, status: str) -> int:
        """Trials with this status."""
        return sum(row.status == status for row in self.trials)


def _optuna() -> Any:
    try:
        import optuna
    except ImportError:
        raise UvmsMissionError(OPTUNA_MISSING) from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def make_sampler(kind: Sampler, seed: int) -> Any:
    """The Optuna sampler called ``kind`` (tpe, cmaes, random), seeded.

    Raises:
        UvmsMissionError: Optuna (or, for cmaes, the cmaes package) is not installed.
    """
    optuna = _optuna()
    if kind == "tpe":
        return optuna.samplers.TPESampler(seed=seed)
    if kind == "cmaes":
        try:
            import cmaes  # noqa: F401 - CmaEsSampler needs it
        except ImportError:
            raise UvmsMissionError(OPTUNA_MISSING.replace("Optuna is", "cmaes is")) from None
        return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)
    return optuna.samplers.RandomSampler(seed=seed)


def _finite(value: Any) -> Any:
    return None if isinstance(value, float) and not math.isfinite(value) else value


def reproduce_command(study: LoadedStudy, parameters: dict[str, Any]) -> str:
    """The ``uvms run`` command that runs a trial's mission again (every value to its last digit)."""
    overrides = {**study.spec.overrides, **parameters}
    words = ["uvms", "run", str(study.mission_path)]
    for path, value in overrides.items():
        words += ["--set", f"{path}={json.dumps(value)}"]
    if study.max_steps != DEFAULT_MAX_STEPS:
        words += ["--max-steps", str(study.max_steps)]
    return shlex.join(words)


def _tell(
    optuna: Any, study: Any, trial: Any, outcome: PointOutcome, loaded: LoadedStudy, point: dict[str, Any], run_dir: str
) -> TrialRow:
    """Record a trial's run in the study (attributes and constraint before it is told); its row."""
    objective = loaded.spec.objective
    metrics = {name: _finite(value) for name, value in outcome.metrics.items()}
    trial.set_user_attr(METRICS, metrics)
    value = metrics.get(objective)
    if outcome.status != "ok" or not isinstance(value, int | float) or isinstance(value, bool):
        error = outcome.error or f"the objective {objective} has no value"
        run_dir = run_dir if outcome.status == "ok" else ""
        for key, text in ((STATUS, "failed"), (ERROR, error), (RUN_DIR, run_dir)):
            trial.set_user_attr(key, text)
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        return TrialRow(trial.number, "failed", point, None, metrics, error, run_dir)
    status = "ok" if loaded.constraint is None or loaded.constraint.holds(metrics) else "infeasible"
    if loaded.constraint is not None:  # what TPE learns feasibility from: <= 0 is feasible
        trial.set_constraint("constraint", 0.0 if status == "ok" else 1.0)
    trial.set_user_attr(STATUS, status)
    trial.set_user_attr(RUN_DIR, run_dir)
    study.tell(trial, float(value))
    return TrialRow(trial.number, status, point, float(value), metrics, "", run_dir)


def trial_rows(optuna: Any, study: Any, loaded: LoadedStudy) -> list[TrialRow]:
    """Every trial of the study as a table row (a trial still running is ``interrupted``)."""
    rows = []
    for trial in study.get_trials(deepcopy=False):
        running = trial.state == optuna.trial.TrialState.RUNNING
        status = "interrupted" if running else trial.user_attrs.get(STATUS, trial.state.name.lower())
        parameters = point_of(loaded.spec.parameters, trial.params)
        value = trial.value if trial.state == optuna.trial.TrialState.COMPLETE else None
        metrics = trial.user_attrs.get(METRICS, {})
        rows.append(
            TrialRow(
                trial.number,
                status,
                parameters,
                value,
                metrics,
                trial.user_attrs.get(ERROR, ""),
                trial.user_attrs.get(RUN_DIR, ""),
            )
        )
    return rows


def best_trial(rows: list[TrialRow], direction: str) -> TrialRow | None:
    """The best feasible trial (the first of equals); None when there is none."""
    feasible = [row for row in rows if row.status == "ok" and row.value is not None]
    if not feasible:
        return None
    sign = 1.0 if direction == "minimize" else -1.0
    return min(feasible, key=lambda row: (sign * (row.value or 0.0), row.number))


def trials_table_text(loaded: LoadedStudy, rows: list[TrialRow]) -> str:
    """The text of ``trials.csv``."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    parameters = list(loaded.spec.parameters)
    writer.writerow(["trial", "status", *parameters, "value", *loaded.metric_names, "error", "run_dir"])
    for row in rows:
        writer.writerow(
            [
                row.number,
                row.status,
                *(metric_text(row.parameters.get(path)) for path in parameters),
                metric_text(row.value),
                *(metric_text(row.metrics.get(name)) for name in loaded.metric_names),
                row.error,
                row.run_dir,
            ]
        )
    return buffer.getvalue()


def _importance(optuna: Any, study: Any) -> dict[str, float]:
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(complete) < 2:
        return {}
    from optuna.importance import PedAnovaImportanceEvaluator

    try:
        found = optuna.importance.get_param_importances(study, evaluator=PedAnovaImportanceEvaluator())
    except (ValueError, RuntimeError, ZeroDivisionError):  # too few distinct trials to tell
        return {}
    return {name: float(value) for name, value in found.items()}


def summary_document(loaded: LoadedStudy, report: StudyReport) -> dict[str, Any]:
    """``study.json``: the study, its counts, the best trial and how to run it again."""
    spec = loaded.spec
    best = report.best
    return {
        "study": spec.name,
        "directory": str(report.directory),
        "storage": report.storage,
        "objective": spec.objective,
        "direction": spec.direction,
        "constraint": spec.constraint,
        "sampler": spec.sampler,
        "seed": spec.seed,
        "batch": spec.batch,
        "trials": len(report.trials),
        **{status: report.count(status) for status in ("ok", "infeasible", "failed", "interrupted")},
        "best": None
        if best is None
        else {
            "trial": best.number,
            "value": best.value,
            "parameters": best.parameters,
            "run_dir": best.run_dir,
            "command": report.command,
        },
        "importance": report.importance,
        "executor": report.executor,
    }


def run_study(
    loaded: LoadedStudy,
    output: str | Path,
    executor: Executor,
    resume: bool = False,
    force: bool = False,
    on_trial: Callable[[TrialRow], None] | None = None,
) -> StudyReport:
    """Run a study's trials on an executor, store them in ``DIR/study.db``, write the table and the best trial.

    Args:
        loaded: the validated study.
        output: the study folder.
        executor: where the trials run.
        resume: continue the study stored there.
        force: start over (the study's own runs and its database are removed).
        on_trial: called with every told trial (progress).

    Returns:
        Every trial, the best one and the command that reproduces it.

    Raises:
        UvmsMissionError: Optuna is not installed, or the stored study is another one.
        OutputExistsError: the folder holds a study and neither ``resume`` nor ``force`` is set,
            or holds something that is not ours.
        OutputError: a refused place, another run writing there, or not writable.
    """
    optuna = _optuna()
    output = Path(output)
    names = (f"{number:04d}" for number in range(loaded.spec.trials))
    with open_sweep_folder(output, names, resume=resume, force=force) as folder:
        database = output / STORAGE_FILE
        if force and not resume:
            database.unlink(missing_ok=True)
            folder.remove_runs()
        study, storage = _open_study(optuna, loaded, database)
        write_text_atomic(output / STUDY_COPY, loaded.text)
        trials = _Trials(optuna, study, storage, loaded, output, executor, on_trial)
        pending = trials.left_running()
        complete = False
        try:
            trials.run(pending)
            complete = True
        finally:
            report = trials.write_outputs()
            report.importance = _importance(optuna, study)
            write_text_atomic(output / SUMMARY_FILE, json_text(summary_document(loaded, report)))
            if complete:
                folder.mark(complete=True)
    return report


def _open_study(optuna: Any, loaded: LoadedStudy, database: Path) -> tuple[Any, str]:
    """The Optuna study stored in ``database`` (made if new), and its storage URL.

    Raises:
        OutputError: the database is not Optuna's, or is locked.
        UvmsMissionError: the stored study goes the other way.
    """
    spec = loaded.spec
    storage = f"sqlite:///{database.resolve()}"
    try:
        study = optuna.create_study(
            storage=storage,
            study_name=spec.name,
            direction=spec.direction,
            sampler=make_sampler(spec.sampler, spec.seed),
            load_if_exists=True,
        )
    except Exception as error:  # SQLAlchemy's errors: a database that is not Optuna's, or locked
        raise OutputError(f"{database}: cannot open the study: {error}") from None
    if study.direction.name.lower() != spec.direction:
        raise UvmsMissionError(
            f"{database} holds a study that goes the other way ({study.direction.name.lower()}); "
            "use another folder or --force"
        )
    return study, storage


@dataclass
class _Trials:
    """A study's trials as they are asked for, run on the executor and told."""

    optuna: Any
    study: Any
    storage: str
    loaded: LoadedStudy
    output: Path
    executor: Executor
    on_trial: Callable[[TrialRow], None] | None

    def __post_init__(self) -> None:
        self.recipe = self.loaded.recipe(self.executor.point_timeout)
        self.space = distributions(self.loaded.spec.parameters)

    def run_dir_of(self, number: int) -> Path:
        """The run folder of trial ``number``."""
        return self.output / RUNS_DIR / f"{number:04d}"

    def left_running(self) -> list[Any]:
        """The trials a killed run asked for and never told, to run again first.

        One killed before all its values were chosen is told as interrupted (and not counted).
        """
        optuna, study = self.optuna, self.study
        pending = []
        for frozen in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
            trial = optuna.trial.Trial(study, frozen._trial_id)
            if set(frozen.params) == set(self.space):
                pending.append(trial)
                continue
            trial.set_user_attr(STATUS, "interrupted")
            trial.set_user_attr(ERROR, "interrupted before its values were chosen")
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
        return pending

    def run(self, pending: list[Any]) -> None:
        """Run ``pending``, then ask for batches until the study has its trials; the table after every batch."""
        spec, study = self.loaded.spec, self.study
        while True:
            if not pending:
                room = spec.trials - self._counted()
                if room <= 0:
                    break
                first = len(study.get_trials(deepcopy=False))
                study.sampler = make_sampler(spec.sampler, spec.seed + first)
                pending = [study.ask(self.space) for _ in range(min(spec.batch, room))]
            self._run_batch(pending)
            pending = []
            self.write_outputs()

    def _run_batch(self, pending: list[Any]) -> None:
        """Run a batch of asked trials on the executor, telling each as soon as its run is back."""
        trials = {trial.number: trial for trial in pending}
        points = {number: point_of(self.loaded.spec.parameters, trial.params) for number, trial in trials.items()}
        shared = self.executor.shares_files
        jobs = []
        for number, point in points.items():
            # Workers that cannot see the run folders cannot reuse one (a trial a killed tune left written).
            reused = None if shared else reused_here(self.recipe, point, self.run_dir_of(number))
            if reused is not None:
                self._tell_outcome(trials[number], points[number], reused)
            else:
                run_dir = self.run_dir_of(number) if shared else None
                jobs.append((number, PointJob(self.recipe, number, point, run_dir, resume=True)))
        for number, value, failure in self.executor.run(run_point, jobs):
            outcome = value if failure is None else PointOutcome("failed", error=failure)
            if failure is not None:
                remove_run_folder(self.run_dir_of(number))
            if outcome.result is not None:  # from a worker without our files
                job = PointJob(self.recipe, number, points[number], self.run_dir_of(number))
                outcome = write_point(job, outcome.result)
            self._tell_outcome(trials[number], points[number], outcome)

    def _tell_outcome(self, trial: Any, point: Point, outcome: PointOutcome) -> None:
        relative = f"{RUNS_DIR}/{self.run_dir_of(trial.number).name}"
        row = _tell(self.optuna, self.study, trial, outcome, self.loaded, point, relative)
        if self.on_trial is not None:
            self.on_trial(row)

    def _counted(self) -> int:
        """Trials that count towards ``trials``: told, and not cut short by a kill."""
        running = self.optuna.trial.TrialState.RUNNING
        return sum(
            trial.state != running and trial.user_attrs.get(STATUS) != "interrupted"
            for trial in self.study.get_trials(deepcopy=False)
        )

    def write_outputs(self) -> StudyReport:
        """Write ``trials.csv``; the report of the trials so far (without the importance)."""
        rows = trial_rows(self.optuna, self.study, self.loaded)
        best = best_trial(rows, self.loaded.spec.direction)
        command = None if best is None else reproduce_command(self.loaded, best.parameters)
        write_text_atomic(self.output / TRIALS_FILE, trials_table_text(self.loaded, rows))
        return StudyReport(self.output, self.storage, rows, best, command, {}, self.executor.description)
