"""``uvms tune``: search a mission's parameters with Optuna for the best value of a metric."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from uvms_mission.cli.app import EXIT_INTERRUPTED, MaxSteps, cell, command_set, fail, literal
from uvms_mission.cli.consoles import console, errors
from uvms_mission.cli.output import error_document, print_json
from uvms_mission.cli.sweep import (
    DEFAULT_POINT_TIMEOUT_S,
    DaskOption,
    WorkersOption,
    input_file,
    interrupt_acknowledged,
)
from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.mission.limits import DEFAULT_MAX_STEPS

if TYPE_CHECKING:
    from uvms_mission.study import LoadedStudy, StudyReport, TrialRow

# The library is imported inside the command, when it runs (uvms_mission.cli.app).
commands = command_set()


def _load(file: Path, params: list[str], set_: list[str], fields: dict[str, Any], max_steps: int) -> LoadedStudy:
    """A study file with its command-line additions, or a study of a mission file built from the options."""
    from uvms_mission.study import is_study_file, load_study, study_from_options

    file = input_file(file, params)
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
    file: Annotated[
        Path,
        typer.Argument(metavar="STUDY", help="study file; or a mission file (or shipped mission) with --param"),
    ],
    param: Annotated[
        list[str] | None,
        typer.Option(
            "--param",
            metavar="PATH=LOW:HIGH|A,B,...",
            help="search a parameter: a range LOW:HIGH (append :log, :int) or choices A,B,C (repeatable)",
        ),
    ] = None,
    log: Annotated[bool, typer.Option("--log", help="search every LOW:HIGH range on a log scale")] = False,
    minimize: Annotated[
        str | None, typer.Option("--minimize", metavar="METRIC", help="the metric to make small (a sweep metric)")
    ] = None,
    maximize: Annotated[
        str | None, typer.Option("--maximize", metavar="METRIC", help="the metric to make large (a sweep metric)")
    ] = None,
    constraint: Annotated[
        str | None,
        typer.Option(
            "--constraint",
            metavar="CONDITION",
            help="what a trial must meet to count: 'completed and min_altitude > 1'",
        ),
    ] = None,
    trials: Annotated[
        int | None, typer.Option("--trials", "-n", min=1, metavar="N", help="trials in the study (default 50)")
    ] = None,
    batch: Annotated[
        int | None,
        typer.Option("--batch", min=1, metavar="N", help="trials asked for together (default 4; not the workers)"),
    ] = None,
    sampler: Annotated[
        str | None, typer.Option("--sampler", metavar="tpe|cmaes|random", help="how trials are chosen (default tpe)")
    ] = None,
    seed: Annotated[int | None, typer.Option("--seed", min=0, metavar="S", help="seed of the sampler")] = None,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", metavar="DIR", help="study directory (default runs/<study name>)")
    ] = None,
    workers: WorkersOption = None,
    dask: DaskOption = None,
    resume: Annotated[bool, typer.Option("--resume", help="continue the study in DIR (its study.db)")] = False,
    force: Annotated[bool, typer.Option("--force", help="redo an existing study from scratch")] = False,
    point_timeout: Annotated[
        float,
        typer.Option("--point-timeout", min=0, help="time limit of one trial [s]; over it the trial fails; 0: none"),
    ] = DEFAULT_POINT_TIMEOUT_S,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", metavar="PATH=VALUE", help="fixed override for every trial (repeatable)"),
    ] = None,
    name: Annotated[
        str | None, typer.Option("--name", metavar="NAME", help="with a mission file: the study's name")
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar and no table")] = False,
    json_: Annotated[
        bool, typer.Option("--json", help="print one JSON document (best trial, trials), nothing else")
    ] = False,
    max_steps: MaxSteps = DEFAULT_MAX_STEPS,
) -> None:
    """Search a mission's parameters for the best value of a metric (Optuna); write DIR/study.db, trials.csv, runs/.

    Prints the best parameters, the metric and the `uvms run ... --set ...` command that
    reproduces the best trial. Exit codes: 0 done, 1 no feasible trial or the output refused,
    2 invalid input, 130 interrupted (--resume continues).
    """
    from uvms_mission.run_folders import default_folder
    from uvms_mission.simulate import prepare_kernels
    from uvms_mission.study import run_study
    from uvms_mission.study.loader import is_range_text
    from uvms_mission.study.runner import TRIALS_FILE
    from uvms_mission.sweep import make_executor
    from uvms_mission.viz import save_figures, study_figures
    from uvms_mission.viz.report import FIGURES_NEED_PLOT, figures_available

    quiet = quiet or json_
    params = [text + ":log" if log and is_range_text(text) and ":log" not in text else text for text in param or []]
    fields = {
        "minimize": minimize,
        "maximize": maximize,
        "constraint": constraint,
        "trials": trials,
        "batch": batch,
        "sampler": sampler,
        "seed": seed,
        "name": name,
    }
    study_dir: Path | None = None
    try:
        loaded = _load(file, params, set_ or [], fields, max_steps)
        study_dir = output if output is not None else default_folder(loaded.spec.name)
        prepare_kernels(lambda message: errors.print(f"note: {message}", markup=False, highlight=False, soft_wrap=True))
        with interrupt_acknowledged(), make_executor(workers, dask, point_timeout or None) as executor:
            if quiet:
                report = run_study(loaded, study_dir, executor, resume=resume, force=force)
            else:
                with Progress(
                    TextColumn("[bold]trials"),
                    BarColumn(),
                    TextColumn("{task.completed}/{task.total}, best {task.fields[best]}"),
                    TimeElapsedColumn(),
                    console=console,
                    transient=True,
                ) as bar:
                    job = bar.add_task("tune", total=loaded.spec.trials, best="-")
                    sign = 1.0 if loaded.spec.direction == "minimize" else -1.0
                    best: list[float] = []

                    def advance(row: TrialRow) -> None:
                        if row.status == "ok" and row.value is not None:
                            best[:] = [min([sign * row.value, *best])]
                        bar.update(job, advance=1, best=f"{sign * best[0]:.4g}" if best else "-")

                    report = run_study(loaded, study_dir, executor, resume=resume, force=force, on_trial=advance)
        figures = []
        if figures_available():
            figures = save_figures(study_figures(study_dir), study_dir / "figures")
    except UvmsMissionError as error:
        if json_:
            print_json(error_document(error))
        raise fail(error) from None
    except KeyboardInterrupt:
        if json_:
            print_json({"ok": False, "interrupted": True, "directory": None if study_dir is None else str(study_dir)})
        where = "nothing was run" if study_dir is None else f"{study_dir / TRIALS_FILE} holds the told trials"
        errors.print(f"interrupted: {where}; --resume continues", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    best_row = report.best
    if json_:
        print_json(
            {
                "ok": best_row is not None,
                "study": loaded.spec.name,
                "directory": str(study_dir),
                "storage": report.storage,
                "table": str(study_dir / TRIALS_FILE),
                "executor": report.executor,
                "objective": loaded.spec.objective,
                "direction": loaded.spec.direction,
                "best": None if best_row is None else _trial_document(best_row),
                "command": report.command,
                "importance": report.importance,
                "counts": {s: report.count(s) for s in ("ok", "infeasible", "failed", "interrupted")},
                "trials": [_trial_document(row) for row in report.trials],
            }
        )
    if not quiet:
        counts = ", ".join(f"{report.count(s)} {s}" for s in ("ok", "infeasible", "failed") if report.count(s))
        table_path = study_dir / TRIALS_FILE
        console.print(f"{len(report.trials)} trials ({counts}) on {report.executor}; table in {table_path}")
        if best_row is not None:
            console.print(_best_table(report, loaded))
            console.print(f"reproduce: {report.command}", soft_wrap=True)
        if figures:
            console.print(f"figures in {study_dir / 'figures'}", soft_wrap=True)
        elif not figures_available():
            errors.print(f"no figures: {FIGURES_NEED_PLOT}", markup=False, highlight=False)
    if best_row is None:
        errors.print("no trial is feasible: no best", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(1)
