"""``uvms run``: run one mission, write its run folder, print its phases and final values."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape
from rich.table import Table

from uvms_mission.cli.app import MaxSteps, command_set
from uvms_mission.cli.examples import resolve_or_note
from uvms_mission.cli.foxglove import (
    FoxgloveHostOption,
    FoxgloveOption,
    FoxgloveOptions,
    FoxgloveWaitOption,
    LiveCommand,
    McapOption,
    foxglove_summary,
    mcap_files,
    run_link,
)
from uvms_mission.cli.output import Reporter
from uvms_mission.cli.viewer import (
    LiveOptions,
    RealtimeOption,
    ViewerAltitudeOption,
    ViewerOption,
    ViewerPortsOption,
    ViewerTimeoutOption,
    show_status,
    status_columns,
    summary_text,
)
from uvms_mission.errors import UvmsMissionError
from uvms_mission.formats.mission.limits import DEFAULT_MAX_STEPS

if TYPE_CHECKING:
    from uvms_mission.runs.folders import NewRunFolder
    from uvms_mission.simulation.live import LiveLink
    from uvms_mission.simulation.run_result import RunResult

# The library is imported inside the command, when it runs (uvms_mission.cli.app).
commands = command_set()


def _phase_table(summary: dict) -> Table:
    table = Table(title=f"mission {summary['mission']}")
    table.add_column("phase")
    table.add_column("action")
    table.add_column("entered at [s]", justify="right")
    table.add_column("exit condition", justify="center")
    phases = summary["phases"]
    for index, phase in enumerate(phases):
        entered = phase["entered_at"]
        next_entered = phases[index + 1]["entered_at"] if index + 1 < len(phases) else None
        if entered is None:
            met = "not reached"
        elif index + 1 < len(phases):
            met = "met" if next_entered is not None else "not met"
        elif summary["end_reason"] == "condition":
            met = "met"
        else:
            # A last phase without a condition runs to the end: the mission completes at its duration.
            met = "none (ran to the end)" if summary["completed"] else "not met (duration)"
        table.add_row(phase["name"], phase["action"], "-" if entered is None else f"{entered:.3f}", met)
    return table


def _final_table(summary: dict) -> Table:
    table = Table(title="final task values")
    table.add_column("task")
    table.add_column("control variable", justify="right")
    for task_id, value in summary["final"].items():
        table.add_row(task_id, "n/a" if value is None else f"{value:.4g}")
    return table


MissionArgument = Annotated[
    Path, typer.Argument(metavar="MISSION", help="mission file, or the name of a shipped example (uvms examples)")
]
OutputOption = Annotated[
    Path | None,
    typer.Option(
        "--output", "-o", metavar="DIR", help="run folder (default: a new runs/<mission name>/<UTC start time>)"
    ),
]
SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", metavar="KEY=VALUE", help="override a field: dotted.path=value (repeatable)"),
]
ForceOption = Annotated[
    bool, typer.Option("--force", help="replace an existing run folder (only one this program wrote)")
]
QuietOption = Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar and no tables")]
JsonOption = Annotated[
    bool, typer.Option("--json", help="print one JSON document (the summary and the run directory), nothing else")
]


@commands.command(cls=LiveCommand)
def run(
    ctx: typer.Context,
    file: MissionArgument,
    output: OutputOption = None,
    set_: SetOption = None,
    force: ForceOption = False,
    quiet: QuietOption = False,
    viewer: ViewerOption = None,
    viewer_ports: ViewerPortsOption = None,
    realtime: RealtimeOption = None,
    viewer_altitude: ViewerAltitudeOption = False,
    viewer_timeout: ViewerTimeoutOption = None,
    foxglove: FoxgloveOption = None,
    foxglove_host: FoxgloveHostOption = None,
    foxglove_wait: FoxgloveWaitOption = None,
    mcap: McapOption = False,
    json_: JsonOption = False,
    max_steps: MaxSteps = DEFAULT_MAX_STEPS,
) -> None:
    """Run a mission and write its run folder: results.csv, summary.json, mission.yaml, scene.json.

    Without -o, every run gets a new folder runs/<mission name>/<UTC start time> and
    runs/<mission name>/latest points at the newest. Exit codes: 0 done, 1 output refused or run
    failed, 2 invalid input, 130 interrupted (nothing is written).
    """
    out = Reporter(quiet, json_)
    live = LiveOptions(viewer, viewer_ports, realtime, viewer_altitude, viewer_timeout)
    fox = FoxgloveOptions(foxglove, foxglove_host, foxglove_wait)
    try:
        where, result, link = _run(ctx, out, file, set_ or [], max_steps, output, force, mcap, live, fox)
    except UvmsMissionError as error:
        raise out.fail(error) from None
    except KeyboardInterrupt:
        raise out.interrupted("no run folder was written") from None
    out.document({"ok": True, "run_dir": str(where), "summary": result.summary})
    out.show(_phase_table(result.summary))
    out.show(_final_table(result.summary))
    out.show(_closing_line(result.summary, where))
    if (link_line := summary_text(link) or foxglove_summary(link, fox)) is not None:
        out.show(link_line)


def _run(
    ctx: typer.Context,
    out: Reporter,
    file: Path,
    set_: list[str],
    max_steps: int,
    output: Path | None,
    force: bool,
    mcap: bool,
    live: LiveOptions,
    fox: FoxgloveOptions,
) -> tuple[Path | None, RunResult, LiveLink | None]:
    """Load the mission, open its live link, run it under a progress bar: where it went, its result, the link."""
    from uvms_mission import api
    from uvms_mission.formats.mission.loader import load_mission
    from uvms_mission.runs.folders import NewRunFolder, check_replaceable, default_folder

    more_files = mcap_files(mcap)
    mission = load_mission(resolve_or_note(file, out=out), set_, max_steps)
    if output is not None:  # refused before a live link waits for its client, not after
        check_replaceable(output, force)
    link = run_link(ctx, fox, live, mission, out)
    run_dir: Path | NewRunFolder = output if output is not None else NewRunFolder(default_folder(mission.spec.name))
    with out.progress(
        "{task.fields[phase]}",
        "t = {task.completed:.1f} / {task.total:.1f} s",
        mission.spec.simulation.duration,
        columns=tuple(status_columns(link)),
        phase="",
    ) as bar:
        show_status(link, bar)
        result = api.run(
            mission,
            output=run_dir,
            force=force,
            progress=lambda t, phase: bar.update(completed=t, phase=escape(phase)),
            link=link,
            notice=out.note,
            more_files=more_files,
        )
    return (run_dir.path if isinstance(run_dir, NewRunFolder) else run_dir), result, link


def _closing_line(summary: dict, where: Path | None) -> str:
    """How the run ended, how fast it ran, its lowest altitude and where its folder is."""
    altitude = summary["min_altitude"]
    return (
        f"{'completed' if summary['completed'] else 'timed out'} at t = {summary['end_time']:.3f} s, "
        f"{summary['steps']} steps in {summary['wall_time_s']:.2f} s "
        f"({summary['steps'] / max(summary['wall_time_s'], 1e-9):.0f} steps/s); "
        f"min altitude {'n/a' if altitude is None else f'{altitude:.3f} m'}; results in {where}"
    )
