"""The Foxglove options of ``uvms run`` and ``uvms replay`` (``--foxglove [PORT]``), and ``--mcap``.

``--foxglove`` takes an optional port: :class:`LiveCommand` gives it the default port when no
number follows, as ``--viewer`` gets its default host.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from uvms_mission import export
from uvms_mission.cli.output import Reporter
from uvms_mission.cli.viewer import LiveOptions, ViewerCommand, live_link, with_option_default
from uvms_mission.errors import InputError, Problem
from uvms_mission.export.server_address import DEFAULT_HOST, DEFAULT_PORT

if TYPE_CHECKING:
    from uvms_mission.formats.mission.loader import LoadedMission
    from uvms_mission.runs.results import MoreFiles
    from uvms_mission.simulation.live import LiveLink
    from uvms_mission.viewer import Pacer

PANEL = "Foxglove"


def _option(name: str, metavar: str, text: str) -> Any:
    return typer.Option(name, metavar=metavar, help=text, rich_help_panel=PANEL)


FoxgloveOption = Annotated[
    int | None,
    _option("--foxglove", "[PORT]", f"serve the run live to Foxglove on a WebSocket (default port {DEFAULT_PORT})"),
]
FoxgloveHostOption = Annotated[
    str | None,
    _option(
        "--foxglove-host", "HOST", f"interface the Foxglove server listens on (default {DEFAULT_HOST}: this machine)"
    ),
]
FoxgloveWaitOption = Annotated[
    float | None,
    _option("--foxglove-wait", "SECONDS", "wait up to SECONDS for a Foxglove client to subscribe before starting"),
]
McapOption = Annotated[
    bool,
    typer.Option("--mcap", help="also write the run as run.mcap in its folder, for Foxglove (extra: foxglove)"),
]


def with_default_port(args: list[str]) -> list[str]:
    """The command line with ``--foxglove`` given the default port where no port number follows it."""
    return with_option_default(args, "--foxglove", str(DEFAULT_PORT), str.isdigit)


class LiveCommand(ViewerCommand):
    """A command whose ``--viewer`` and ``--foxglove`` options may be given without a value."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        """Parse the command line after giving a bare ``--foxglove`` the default port."""
        return super().parse_args(ctx, with_default_port(list(args)))


@dataclass(frozen=True)
class FoxgloveOptions:
    """The Foxglove options of one command, as given (``None``: not given)."""

    port: int | None = None
    host: str | None = None
    wait: float | None = None

    @property
    def given(self) -> bool:
        """Whether ``--foxglove`` was given."""
        return self.port is not None

    def check(self, live: LiveOptions) -> list[Problem]:
        """Every problem of the options on their own and with the viewer's."""
        problems = []
        for option, value in (("--foxglove-host", self.host), ("--foxglove-wait", self.wait)):
            if value is not None and self.port is None:
                problems.append(Problem(option, 0, 0, "", "needs --foxglove"))
        if self.port is not None and not 0 <= self.port <= 65535:
            problems.append(
                Problem("--foxglove", 0, 0, "", f"the port must be in 0..65535 (0: any free port), got {self.port}")
            )
        if self.wait is not None and not (0.0 <= self.wait < float("inf")):
            problems.append(Problem("--foxglove-wait", 0, 0, "", f"must be >= 0 seconds, got {self.wait:g}"))
        if self.port is not None and live.viewer is not None:
            problems.append(Problem("--foxglove", 0, 0, "", "not with --viewer: one live link per run"))
        return problems

    def pacer(self, live: LiveOptions) -> Pacer | None:
        """Real time by default, ``--realtime`` otherwise."""
        from uvms_mission.viewer import Pacer

        factor = live.realtime if live.realtime is not None else 1.0
        return Pacer(factor) if factor > 0.0 else None

    def server(self) -> export.FoxgloveServer:
        """The server asked for (not started).

        Raises:
            FoxgloveMissingError: the ``foxglove`` extra is missing.
        """
        return export.FoxgloveServer(DEFAULT_PORT if self.port is None else self.port, self.host or DEFAULT_HOST)


def _checked(options: FoxgloveOptions, live: LiveOptions) -> None:
    problems = options.check(live) + live.check()
    if problems:
        raise InputError(problems)
    export.foxglove_sdk()


def _wait(server: export.FoxgloveServer, options: FoxgloveOptions, out: Reporter) -> None:
    out.note(f"serving on {server.url}: in Foxglove, Open connection > Foxglove WebSocket > {server.url}")
    if options.wait:
        out.note(f"waiting up to {options.wait:g} s for a client to subscribe")


def foxglove_link(
    ctx: typer.Context, options: FoxgloveOptions, live: LiveOptions, mission: LoadedMission, out: Reporter
) -> export.FoxgloveLink:
    """The live link of ``uvms run --foxglove``: a started server, its channels, paced (closed with the command).

    Raises:
        InputError: options that contradict each other.
        FoxgloveError: the server cannot listen.
        FoxgloveMissingError: the ``foxglove`` extra is missing.
    """
    _checked(options, live)
    from uvms_mission import api

    server = ctx.with_resource(options.server())
    link = export.FoxgloveLink.for_plan(server, api.compile(mission), options.pacer(live))
    ctx.call_on_close(link.close)
    _wait(server, options, out)
    server.wait_for_client(options.wait or 0.0)
    return link


def run_link(
    ctx: typer.Context, options: FoxgloveOptions, live: LiveOptions, mission: LoadedMission, out: Reporter
) -> LiveLink | None:
    """The live link of ``uvms run``: Foxglove's server, the Unity viewer, a pacer, or none.

    Raises:
        InputError: options that contradict each other or the mission's robot.
        FoxgloveError: the server cannot listen.
        ViewerError: the viewer's host cannot be used.
        FoxgloveMissingError: ``--foxglove`` without the ``foxglove`` extra.
    """
    if options.given:
        return foxglove_link(ctx, options, live, mission, out)
    problems = options.check(live)
    if problems:
        raise InputError(problems + live.check())
    return live_link(ctx, live, mission)


def foxglove_summary(link: LiveLink | None, options: FoxgloveOptions) -> str | None:
    """What the server did over the run, for the end of the output (``None`` without ``--foxglove``)."""
    if not options.given or not isinstance(link, export.FoxgloveLink):
        return None
    return f"foxglove {link.url}: {link.steps} steps served ({link.rows} logged rows on every channel)"


def serve_replay(
    run_dir: Path, options: FoxgloveOptions, live: LiveOptions, html_output: Path | None, out: Reporter | None = None
) -> str:
    """``uvms replay RUN_DIR --foxglove``: serve a recorded run's channels; what to report.

    Raises:
        InputError: not a run directory, or bad options.
        FoxgloveError: the server cannot listen.
        FoxgloveMissingError: the ``foxglove`` extra is missing.
    """
    if html_output is not None:
        raise InputError([Problem("--output", 0, 0, "", "not with --foxglove (the replay is served, not written)")])
    _checked(options, live)
    from uvms_mission.viz import read_run_data

    run = read_run_data(run_dir)
    with options.server() as server:
        _wait(server, options, out or Reporter())
        rows = export.serve_recorded_run(server, run, options.pacer(live), wait=options.wait or 0.0)
        url = server.url
    return f"served {rows} rows of {run_dir} on {url}"


def mcap_files(mcap: bool) -> MoreFiles | None:
    """What ``--mcap`` adds to a run folder (:func:`uvms_mission.export.run_mcap_files`), the extra checked first.

    Raises:
        FoxgloveMissingError: the ``foxglove`` extra is missing.
    """
    if not mcap:
        return None
    export.foxglove_sdk()
    return export.run_mcap_files
