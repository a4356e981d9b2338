"""``uvms plot``, ``uvms replay`` and ``uvms report``: see what a run or a sweep did."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from uvms_mission.cli.app import EXIT_INPUT, command_set
from uvms_mission.cli.foxglove import (
    FoxgloveHostOption,
    FoxgloveOption,
    FoxgloveOptions,
    FoxgloveWaitOption,
    LiveCommand,
    serve_replay,
)
from uvms_mission.cli.output import Reporter
from uvms_mission.cli.viewer import (
    LiveOptions,
    RealtimeOption,
    ViewerOption,
    ViewerPortsOption,
    stream_replay,
)
from uvms_mission.errors import UvmsMissionError

if TYPE_CHECKING:
    from uvms_mission.viz import RunData

# The library is imported inside the commands, when one runs (uvms_mission.cli.app).
commands = command_set()


@commands.command()
def plot(
    directory: Annotated[
        Path,
        typer.Argument(metavar="DIR", help="a run, sweep (uvms sweep) or study (uvms tune) directory"),
    ],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", metavar="OUT", help="where the figures go (default DIR/figures)")
    ] = None,
    fmt: Annotated[str, typer.Option("--format", "-f", metavar="FORMAT", help="png, svg or pdf")] = "png",
) -> None:
    """Draw the figures of a run (activations, pose, altitude, joints, tool, current), a sweep or a study."""
    from uvms_mission.study.runner import TRIALS_FILE
    from uvms_mission.sweep.runner import TABLE_FILE
    from uvms_mission.viz import read_run_data, run_figures, save_figures, study_figures, sweep_figures
    from uvms_mission.viz.run_figures import FORMATS

    out = Reporter()
    if fmt not in FORMATS:
        out.error(f"--format: unknown format {fmt!r}; valid choices: {', '.join(FORMATS)}")
        raise typer.Exit(EXIT_INPUT)
    try:
        if (directory / TABLE_FILE).is_file():
            figures = sweep_figures(directory)
        elif (directory / TRIALS_FILE).is_file():
            figures = study_figures(directory)
        else:
            figures = run_figures(read_run_data(directory))
        paths = save_figures(figures, output or directory / "figures", fmt)
    except UvmsMissionError as error:
        raise out.fail(error) from None
    for path in paths:
        out.show(f"wrote {path}")


def _write_page(
    out: Reporter, run_dir: Path, output: Path | None, name: str, write: Callable[[RunData, Path], Path]
) -> Path:
    from uvms_mission.viz import read_run_data

    try:
        return write(read_run_data(run_dir), output or run_dir / name)
    except UvmsMissionError as error:
        raise out.fail(error) from None


@commands.command(cls=LiveCommand)
def replay(
    run_dir: Annotated[Path, typer.Argument(metavar="RUN_DIR", help="run directory")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", metavar="FILE", help="HTML file (default RUN_DIR/replay.html)")
    ] = None,
    viewer: ViewerOption = None,
    viewer_ports: ViewerPortsOption = None,
    realtime: RealtimeOption = None,
    foxglove: FoxgloveOption = None,
    foxglove_host: FoxgloveHostOption = None,
    foxglove_wait: FoxgloveWaitOption = None,
) -> None:
    """Write a self-contained 3D replay (HTML, works offline) of a run, or stream it to the Unity viewer or Foxglove."""
    out = Reporter()
    live = LiveOptions(viewer, viewer_ports, realtime)
    fox = FoxgloveOptions(foxglove, foxglove_host, foxglove_wait)
    if fox.given or fox.host is not None or fox.wait is not None:
        try:
            out.show(serve_replay(run_dir, fox, live, output, out))
        except UvmsMissionError as error:
            raise out.fail(error) from None
        return
    if live.given:
        try:
            out.show(stream_replay(run_dir, live, output, out))
        except UvmsMissionError as error:
            raise out.fail(error) from None
        return
    from uvms_mission.viz import write_replay

    path = _write_page(out, run_dir, output, "replay.html", write_replay)
    out.show(f"wrote {path}: open it in a browser (drag to orbit, wheel to zoom)")


@commands.command()
def report(
    run_dir: Annotated[Path, typer.Argument(metavar="RUN_DIR", help="run directory")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", metavar="FILE", help="HTML file (default RUN_DIR/report.html)")
    ] = None,
) -> None:
    """Write one HTML page with what ran, the run's summary tables and every figure, for sharing."""
    from uvms_mission.viz import write_report
    from uvms_mission.viz.report import FIGURES_NEED_PLOT, figures_available

    out = Reporter()
    path = _write_page(out, run_dir, output, "report.html", write_report)
    out.show(f"wrote {path}")
    if not figures_available():
        out.error(f"without figures: {FIGURES_NEED_PLOT}")
