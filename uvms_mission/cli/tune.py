"""``uvms tune``: search a mission's parameters with Optuna for the best value of a metric."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from uvms_mission.cli.app import EXIT_FAILURE, MaxSteps, cell, command_set, literal
from uvms_mission.cli.options import (
    DEFAULT_POINT_TIMEOUT_S,
    DaskOption,
    ExecutorOptions,
    QuietOption,
    RunsOptions,
    WorkersOption,
)
from uvms_mission.cli.output import Reporter
from uvms_mission.cli.sweep import input_file, interrupt_acknowledged
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.formats.mission.limits import DEFAULT_MAX_STEPS

if TYPE_CHECKING:
    from uvms_mission.study import LoadedStudy, StudyReport, TrialRow

# The library is imported inside the command, when it runs (uvms_mission.cli.app).
commands = command_set()

StudyArgument = Annotated[
    Path, typer.Argument(metavar="STUDY", help="study file; or a mission file (or shipped mission) with --param")
]
ParamOption = Annotated[
    list[str] | None,
    typer.Option(
        "--param",
        metavar="PATH=LOW:HIGH|A,B,...",
        help="search a parameter: a range LOW:HIGH (append :log, :int) or choices A,B,C (repeatable)",
    ),
]
LogOption = Annotated[bool, typer.Option("--log", help="search every LOW:HIGH range on a log scale")]
MinimizeOption = Annotated[
    str | None, typer.Option("--minimize", metavar="METRIC", help="the metric to make small (a sweep metric)")
]
MaximizeOption = Annotated[
    str | None, typer.Option("--maximize", metavar="METRIC", help="the metric to make large (a sweep metric)")
]
ConstraintOption = Annotated[
    str | None,
    typer.Option(
        "--constraint", metavar="CONDITION", help="what a trial must meet to count: 'completed and min_altitude > 1'"
    ),
]
TrialsOption = Annotated[
    int | None, typer.Option("--trials", "-n", min=1, metavar="N", help="trials in the study (default 50)")
]
BatchOption = Annotated[
    int | None,
    typer.Option("--batch", min=1, metavar="N", help="trials asked for together (default 4; not the workers)"),
]
SamplerOption = Annotated[
    str | None, typer.Option("--sampler", metavar="tpe|cmaes|random", help="how trials are chosen (default tpe)")
]
SeedOption = Annotated[int | None, typer.Option("--seed", min=0, metavar="S", help="seed of the sampler")]
OutputOption = Annotated[
    Path | None, typer.Option("--output", "-o", metavar="DIR", help="study directory (default runs/<study name>)")
]
ResumeOption = Annotated[bool, typer.Option("--resume", help="continue the study in DIR (its study.db)")]
ForceOption = Annotated[bool, typer.Option("--force", help="redo an existing study from scratch")]
PointTimeoutOption = Annotated[
    float,
    typer.Option("--point-timeout", min=0, help=r"time limit of one trial \[s]; over it the trial fails; 0: none"),
]
SetOption = Annotated[
    list[str] | None, typer.Option("--set", metavar="PATH=VALUE", help="fixed override for every trial (repeatable)")
]
NameOption = Annotated[str | None, typer.Option("--name", metavar="NAME", help="with a mission file: the study's name")]
JsonOption = Annotated[bool, typer.Option("--json", help="print one JSON document (best trial, trials), nothing else")]


def _load(
    file: Path, params: list[str], set_: list[str], fields: dict[str, Any], max_steps: int, out: Reporter
) -> LoadedStudy:
    """A study file with its command-line additions, or a study of a mission file built from the options."""
    from uvms_mission.study import is_study_file, load_study, study_from_options

    file = input_file(file, params, out)
    if is_study_file(file):
        if fields.get("name") is not None:
            raise InputError([Problem("--name", 0, 0, "", f"is for a study of a mission file; {file} is a study file")])
        return load_study(file, set_, params, {k: v for k, v in fields.items() if k != "name"}, max_steps)
    if not params:
        message = f"{file} is a mission file: search it with --param path=LOW:HIGH and --minimize/--maximize METRIC"
        raise InputError([Problem("--param", 0, 0, "", message)])
    return study_from_options(file, params, fields, set_, max_steps)


def _best_table(report: StudyReport, loaded: LoadedStudy) -> Table:
    best = report.best
    assert best is not None
    table = Table(title=f"best of {len(report.trials)} trials: trial {best.number}")
    table.add_column("", justify="left")
    table.add_column("value", justify="right")
    for path, value in best.parameters.items():
        table.add_row(literal(path), literal(cell(value)))
    table.add_row(literal(f"{loaded.spec.direction} {loaded.spec.objective}"), literal(cell(best.value)))
    return table


def _trial_document(row: TrialRow) -> dict[str, Any]:
    return {
        "trial": row.number,
        "status": row.status,
        "parameters": row.parameters,
        "value": row.value,
        "metrics": row.metrics,
        "error": row.error,
        "run_dir": row.run_dir,
    }


@commands.command()
def tune(
    file: StudyArgument,
    param: ParamOption = None,
    log: LogOption = False,
    minimize: MinimizeOption = None,
    maximize: MaximizeOption = None,
    constraint: ConstraintOption = None,
    trials: TrialsOption = None,
    batch: BatchOption = None,
    sampler: SamplerOption = None,
    seed: SeedOption = None,
    output: OutputOption = None,
    workers: WorkersOption = None,
    dask: DaskOption = None,
    resume: ResumeOption = False,
    force: ForceOption = False,
    point_timeout: PointTimeoutOption = DEFAULT_POINT_TIMEOUT_S,
    set_: SetOption = None,
    name: NameOption = None,
    quiet: QuietOption = False,
    json_: JsonOption = False,
    max_steps: MaxSteps = DEFAULT_MAX_STEPS,
) -> None:
    """Search a mission's parameters for the best value of a metric (Optuna); write DIR/study.db, trials.csv, runs/.

    Prints the best parameters, the metric and the `uvms run ... --set ...` command that
    reproduces the best trial. Exit codes: 0 done, 1 no feasible trial or the output refused,
    2 invalid input, 130 interrupted (--resume continues).
    """
    from uvms_mission.study.loader import is_range_text

    out = Reporter(quiet, json_)
    params = [text + ":log" if log and is_range_text(text) and ":log" not in text else text for text in param or []]
    fields = {"minimize": minimize, "maximize": maximize, "constraint": constraint, "trials": trials}
    fields |= {"batch": batch, "sampler": sampler, "seed": seed, "name": name}
    runs = RunsOptions(output, ExecutorOptions(workers, dask, point_timeout), resume, force)
    where: list[Path] = []  # the study folder, once known
    try:
        loaded = _load(file, params, set_ or [], fields, max_steps, out)
        report, figures = _run(out, loaded, runs, where)
    except UvmsMissionError as error:
        raise out.fail(error) from None
    except KeyboardInterrupt:
        raise _interrupted(out, where[0] if where else None) from None
    _report(out, loaded, report, figures)


def _run(out: Reporter, loaded: LoadedStudy, runs: RunsOptions, where: list[Path]) -> tuple[StudyReport, list[Path]]:
    """Run the study on its executor under a progress bar, then draw its figures (when matplotlib is there)."""
    from uvms_mission.simulation.simulate import prepare_kernels
    from uvms_mission.study import run_study
    from uvms_mission.viz import save_figures, study_figures
    from uvms_mission.viz.report import figures_available

    study_dir = runs.folder(loaded.spec.name)
    where.append(study_dir)
    prepare_kernels(out.note)
    sign = 1.0 if loaded.spec.direction == "minimize" else -1.0
    best: list[float] = []
    counter = "{task.completed}/{task.total}, best {task.fields[best]}"
    with (
        interrupt_acknowledged(out),
        runs.executor.executor() as executor,
        out.progress("trials", counter, loaded.spec.trials, best="-") as bar,
    ):

        def advance(row: TrialRow) -> None:
            if row.status == "ok" and row.value is not None:
                best[:] = [min([sign * row.value, *best])]
            bar.update(advance=1, best=f"{sign * best[0]:.4g}" if best else "-")

        report = run_study(loaded, study_dir, executor, resume=runs.resume, force=runs.force, on_trial=advance)
    figures = save_figures(study_figures(study_dir), study_dir / "figures") if figures_available() else []
    return report, figures


def _interrupted(out: Reporter, study_dir: Path | None) -> typer.Exit:
    """What an interrupted study says: what ``trials.csv`` holds; ``--resume`` continues."""
    from uvms_mission.study.runner import TRIALS_FILE

    out.document({"ok": False, "interrupted": True, "directory": None if study_dir is None else str(study_dir)})
    where = "nothing was run" if study_dir is None else f"{study_dir / TRIALS_FILE} holds the told trials"
    return out.interrupted(f"{where}; --resume continues")


def _report(out: Reporter, loaded: LoadedStudy, report: StudyReport, figures: list[Path]) -> None:
    """The study's JSON document, or its counts, best trial and figures; exit 1 when no trial is feasible."""
    from uvms_mission.study.runner import TRIALS_FILE
    from uvms_mission.viz.report import FIGURES_NEED_PLOT, figures_available

    out.document(_study_document(loaded, report))
    counts = ", ".join(f"{report.count(s)} {s}" for s in ("ok", "infeasible", "failed") if report.count(s))
    out.show(f"{len(report.trials)} trials ({counts}) on {report.executor}; table in {report.directory / TRIALS_FILE}")
    if report.best is not None:
        out.show(_best_table(report, loaded))
        out.show(f"reproduce: {report.command}", soft_wrap=True)
    if figures:
        out.show(f"figures in {report.directory / 'figures'}", soft_wrap=True)
    elif out.rich and not figures_available():
        out.error(f"no figures: {FIGURES_NEED_PLOT}")
    if report.best is None:
        out.error("no trial is feasible: no best")
        raise typer.Exit(EXIT_FAILURE)


def _study_document(loaded: LoadedStudy, report: StudyReport) -> dict[str, Any]:
    """What ``--json`` prints for a finished study: where it is, its best trial and every trial."""
    from uvms_mission.study.runner import TRIALS_FILE

    best = report.best
    return {
        "ok": best is not None,
        "study": loaded.spec.name,
        "directory": str(report.directory),
        "storage": report.storage,
        "table": str(report.directory / TRIALS_FILE),
        "executor": report.executor,
        "objective": loaded.spec.objective,
        "direction": loaded.spec.direction,
        "best": None if best is None else _trial_document(best),
        "command": report.command,
        "importance": report.importance,
        "counts": {s: report.count(s) for s in ("ok", "infeasible", "failed", "interrupted")},
        "trials": [_trial_document(row) for row in report.trials],
    }
