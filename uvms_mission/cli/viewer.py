"""The viewer options of ``uvms run`` and ``uvms replay``, and the glue between them and the link.

``--viewer`` takes an optional host: :class:`ViewerCommand` gives it the default host when no
value follows (the end of the line, another option, or what is clearly the command's file or
directory argument).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.progress import ProgressColumn, Task
from rich.text import Text
from typer.core import TyperCommand

from uvms_mission.cli.output import ProgressBar, Reporter
from uvms_mission.errors import InputError, Problem
from uvms_mission.viewer.address import DEFAULT_HOST, DEFAULT_PORTS, DEFAULT_TIMEOUT, ViewerAddress

if TYPE_CHECKING:
    from uvms_mission.formats.mission.loader import LoadedMission
    from uvms_mission.simulation.live import LiveLink
    from uvms_mission.viewer.link import ViewerStatus
    from uvms_mission.viewer.pacing import Pacer

# The link, the pacer and the recorded runs are imported where they are used: the options are
# declared (and shown by --help) without them (uvms_mission.cli.app).
PANEL = "Unity viewer"
DEFAULT_PORTS_TEXT = ",".join(str(port) for port in DEFAULT_PORTS)
REPLY_LATE = 0.5  # [s] without a reply before the status line says so

ViewerOption = Annotated[
    str | None,
    typer.Option(
        "--viewer",
        metavar="[HOST]",
        help=f"stream to the course's Unity viewer on HOST (default {DEFAULT_HOST}), paced to real time",
        rich_help_panel=PANEL,
    ),
]
ViewerPortsOption = Annotated[
    str | None,
    typer.Option(
        "--viewer-ports",
        metavar="ARM,VEHICLE,ALTITUDE",
        help=f"the viewer's UDP ports (default {DEFAULT_PORTS_TEXT})",
        rich_help_panel=PANEL,
    ),
]
RealtimeOption = Annotated[
    float | None,
    typer.Option(
        "--realtime",
        metavar="FACTOR",
        help="pace at FACTOR times real time (2 = twice as fast, 0 = unpaced); default 1 live (--viewer, --foxglove)",
        rich_help_panel=PANEL,
    ),
]
ViewerAltitudeOption = Annotated[
    bool,
    typer.Option(
        "--viewer-altitude",
        help="take the altitude from the viewer's replies (its terrain) instead of the site's seafloor",
        rich_help_panel=PANEL,
    ),
]
ViewerTimeoutOption = Annotated[
    float | None,
    typer.Option(
        "--viewer-timeout",
        metavar="SECONDS",
        help=f"with --viewer-altitude, stop when no reply came for SECONDS (default {DEFAULT_TIMEOUT:g})",
        rich_help_panel=PANEL,
    ),
]


def _is_argument(token: str) -> bool:
    """Whether the token after ``--viewer`` is the command's file or directory rather than a host."""
    return "/" in token or "\\" in token or token.endswith((".yaml", ".yml")) or Path(token).exists()


def with_option_default(args: list[str], option: str, default: str, is_value: Callable[[str], bool]) -> list[str]:
    """The command line with ``option`` given ``default`` where what follows it is not its value."""
    completed: list[str] = []
    for index, token in enumerate(args):
        if token == "--":
            return completed + args[index:]
        completed.append(token)
        following = args[index + 1] if index + 1 < len(args) else None
        if token == option and (following is None or not is_value(following)):
            completed.append(default)
    return completed


def with_default_host(args: list[str]) -> list[str]:
    """The command line with ``--viewer`` given the default host where no host follows it."""
    return with_option_default(
        args, "--viewer", DEFAULT_HOST, lambda token: not (token.startswith("-") or _is_argument(token))
    )


class ViewerCommand(TyperCommand):
    """A command whose ``--viewer`` option may be given without a host."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        """Parse the command line after giving a bare ``--viewer`` the default host."""
        return super().parse_args(ctx, with_default_host(list(args)))


def _problem(option: str, message: str) -> InputError:
    return InputError([Problem(option, 0, 0, "", message)])


def parse_ports(text: str) -> tuple[int, int, int]:
    """``ARM,VEHICLE,ALTITUDE`` as three ports.

    Raises:
        InputError: not three integers in 1..65535.
    """
    parts = [part.strip() for part in text.split(",")]
    if len(parts) != 3 or not all(part.isdigit() and 1 <= int(part) <= 65535 for part in parts):
        raise _problem(
            "--viewer-ports",
            f"expected three ports ARM,VEHICLE,ALTITUDE in 1..65535 (e.g. {DEFAULT_PORTS_TEXT}), got {text!r}",
        )
    arm, vehicle, altitude = (int(part) for part in parts)
    return arm, vehicle, altitude


@dataclass(frozen=True)
class LiveOptions:
    """The viewer options of one command, as given (``None``: not given)."""

    viewer: str | None = None
    ports: str | None = None
    realtime: float | None = None
    altitude: bool = False
    timeout: float | None = None

    @property
    def given(self) -> bool:
        """Whether any of the options was given."""
        return self != LiveOptions()

    def check(self) -> list[Problem]:
        """Every problem of the options on their own (one per option)."""
        problems = []
        needs_viewer = [("--viewer-ports", self.ports is not None), ("--viewer-altitude", self.altitude)]
        needs_viewer.append(("--viewer-timeout", self.timeout is not None))
        for option, given in needs_viewer:
            if given and self.viewer is None:
                problems.append(Problem(option, 0, 0, "", "needs --viewer"))
        if self.ports is not None:
            try:
                parse_ports(self.ports)
            except InputError as error:
                problems += error.problems
        if self.realtime is not None and not (0.0 <= self.realtime < float("inf")):
            problems.append(Problem("--realtime", 0, 0, "", f"must be >= 0 (0 = unpaced), got {self.realtime:g}"))
        if self.timeout is not None and not (0.0 < self.timeout < float("inf")):
            problems.append(Problem("--viewer-timeout", 0, 0, "", f"must be > 0 seconds, got {self.timeout:g}"))
        if self.timeout is not None and not self.altitude and not problems:
            problems.append(Problem("--viewer-timeout", 0, 0, "", "only applies with --viewer-altitude"))
        return problems

    def address(self) -> ViewerAddress:
        """Where the viewer is."""
        arm, vehicle, altitude = parse_ports(self.ports) if self.ports is not None else DEFAULT_PORTS
        return ViewerAddress(self.viewer or DEFAULT_HOST, arm, vehicle, altitude)

    def pacer(self) -> Pacer | None:
        """The pacing asked for: real time by default with a viewer, none without."""
        from uvms_mission.viewer.pacing import Pacer

        factor = self.realtime if self.realtime is not None else (1.0 if self.viewer is not None else 0.0)
        return Pacer(factor) if factor > 0.0 else None


def live_link(ctx: typer.Context, options: LiveOptions, mission: LoadedMission) -> LiveLink | None:
    """The live link of ``uvms run``, open until the command ends (``None``: no option, no socket).

    The link's sockets are closed when the command's context closes: at its end, on an error and
    on Ctrl-C.

    Raises:
        InputError: options that contradict each other or the mission's robot.
        ViewerError: the viewer's host cannot be used.
    """
    problems = options.check()
    if problems:
        raise InputError(problems)
    pacer = options.pacer()
    if options.viewer is None:
        return pacer
    from uvms_mission import api
    from uvms_mission.viewer.link import ViewerLink

    robot = api.compile(mission).robot
    if options.altitude and not robot.has_altitude_sensor:
        raise _problem(
            "--viewer-altitude",
            f"robot {robot.name!r} has no altitude sensor (the viewer measures for the ROBUST scene)",
        )
    timeout = options.timeout if options.timeout is not None else DEFAULT_TIMEOUT
    return ctx.with_resource(ViewerLink(options.address(), altitude=options.altitude, timeout=timeout, pacer=pacer))


def status_text(status: ViewerStatus) -> str:
    """One short line (rich markup): is the viewer there, do altitude replies arrive."""
    viewer = "viewer [red]not answering[/]" if status.unreachable else "viewer sending"
    reading = "no hit" if status.altitude is None else f"{status.altitude:.2f} m"
    if not status.listening:
        altitude = "[yellow]altitude port taken by another program[/]"
    elif status.since_reply is None:
        altitude = "[yellow]waiting for its altitude[/]" if status.altitude_source else "no altitude replies"
    elif status.since_reply > REPLY_LATE:
        altitude = f"[yellow]no altitude reply for {status.since_reply:.1f} s[/]"
    elif status.altitude_source:
        altitude = f"altitude {reading} from the viewer"
    else:
        altitude = f"viewer measures {reading} (not used)"
    return f"{viewer} · {altitude}"


class _StatusColumn(ProgressColumn):
    """The viewer's status line, empty until the first report."""

    def render(self, task: Task) -> Text:
        return Text.from_markup(task.fields.get("viewer", ""))


def status_columns(link: LiveLink | None) -> list[ProgressColumn]:
    """The progress columns a viewer link adds (none for other links)."""
    from uvms_mission.viewer.link import ViewerLink

    return [_StatusColumn()] if isinstance(link, ViewerLink) else []


def show_status(link: LiveLink | None, bar: ProgressBar) -> None:
    """Feed a viewer link's status (time, phase, viewer, altitude) to a progress bar."""
    from uvms_mission.viewer.link import ViewerLink

    if isinstance(link, ViewerLink):

        def update(status: ViewerStatus) -> None:
            bar.update(completed=status.t, phase=status.phase, viewer=status_text(status))

        link.on_status = update


def summary_text(link: LiveLink | None) -> str | None:
    """What the link did over the run, for the end of the output (``None`` without a viewer)."""
    from uvms_mission.viewer.link import ViewerLink

    if not isinstance(link, ViewerLink):
        return None
    status = link.status
    replies = f"{status.replies} altitude replies" + (" (the run's altitude)" if status.altitude_source else "")
    return f"viewer {status.host}: {status.sent} steps sent, {replies}"


def stream_replay(
    run_dir: Path, options: LiveOptions, html_output: Path | None = None, out: Reporter | None = None
) -> str:
    """``uvms replay RUN_DIR --viewer``: stream a recorded run to the viewer; what to report.

    Raises:
        InputError: not a run directory, or bad options.
        ViewerError: the viewer's host cannot be used.
    """
    problems = options.check()
    if options.viewer is None and options.realtime is not None:
        problems.append(
            Problem("--realtime", 0, 0, "", "needs --viewer or --foxglove (the HTML replay has its own speed control)")
        )
    if options.viewer is not None and html_output is not None:
        problems.append(Problem("--output", 0, 0, "", "not with --viewer (the replay is streamed, not written)"))
    if problems:
        raise InputError(problems)
    from uvms_mission.viewer.link import ViewerLink
    from uvms_mission.viewer.stream import RecordedStates, frame_step, stream_run
    from uvms_mission.viz import read_run_data

    states = RecordedStates.from_run(read_run_data(run_dir))
    pacer = options.pacer()
    step = frame_step(pacer.factor if pacer else 0.0)
    with (
        ViewerLink(options.address(), pacer=pacer) as link,
        (out or Reporter()).progress(
            "{task.fields[phase]}",
            "t = {task.completed:.1f} / {task.total:.1f} s",
            float(states.t[-1]),
            bar=False,
            columns=tuple(status_columns(link)),
            phase="",
        ) as bar,
    ):
        show_status(link, bar)
        frames = stream_run(states, link, step)
        answering = "not answering" if link.status.unreachable else "sent"
    return f"streamed {frames} frames of {run_dir} to the viewer at {link.address.host} ({answering})"
