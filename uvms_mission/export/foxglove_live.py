"""The channels of a run served live on Foxglove's WebSocket protocol (``--foxglove [PORT]``).

:class:`FoxgloveServer` runs Foxglove's own server (``foxglove-sdk``) on one port, bound to the
loopback interface unless a host is given. Two things feed it:

- :class:`FoxgloveLink`, a :class:`~uvms_mission.simulation.live.LiveLink` for ``uvms run --foxglove``: every
  row the run logs, on the channels of a recorded row (the MCAP file's), the transforms and joints
  of the steps between logged rows, and each phase as it is entered, optionally paced to real time;
- :func:`serve_recorded_run` for ``uvms replay RUN_DIR --foxglove``: every channel of the MCAP file,
  paced at the replay's speed.

The scene (site and robot body) is logged at the start and again every :data:`SCENE_EVERY` seconds of
wall time, so that a client connecting late draws it too.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uvms_mission.errors import UvmsMissionError
from uvms_mission.export.channels import RunChannels
from uvms_mission.export.recorded_run import open_channels, publish_run
from uvms_mission.export.sdk import foxglove_sdk
from uvms_mission.export.server_address import DEFAULT_HOST, DEFAULT_PORT
from uvms_mission.runs.reading import RunData
from uvms_mission.runs.results import initial_scene
from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import column_layout
from uvms_mission.viewer.pacing import Pacer

SCENE_EVERY = 2.0  # [s] of wall time between repeats of the scene
FLUSH_TIME = 0.5  # [s] the server is kept up after the last message, for the clients to receive it
BACKLOG = 8192  # messages queued per client before the oldest is dropped (a few seconds of a paced run)


class FoxgloveError(UvmsMissionError):
    """The Foxglove server cannot run as asked (port taken, unknown host)."""


class _Subscriptions:
    """A server listener that notes the first subscription of a client."""

    def __init__(self) -> None:
        self.subscribed = threading.Event()

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.subscribed.set()

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        """Nothing to do: the server stops sending that channel to the client."""


class FoxgloveServer:
    """Foxglove's WebSocket server with a context of its own; use it as a context manager.

    Attributes:
        host: the interface it listens on.
        context: the ``foxglove.Context`` whose channels it serves.
    """

    def __init__(self, port: int = DEFAULT_PORT, host: str = DEFAULT_HOST, name: str = "uvms-mission") -> None:
        """Prepare a server; :meth:`start` (or ``with``) starts it.

        Args:
            port: TCP port (0: any free port; see :attr:`port`).
            host: interface to bind (default: loopback only).
            name: the name clients show.
        """
        self.host = host
        self._requested_port = port
        self._name = name
        self._fox = foxglove_sdk()
        self.context = self._fox.Context()
        self._listener = _Subscriptions()
        self._server: Any = None

    def start(self) -> FoxgloveServer:
        """Start listening.

        Raises:
            FoxgloveError: the port is taken or the host cannot be bound.
        """
        if self._server is None:
            try:
                self._server = self._fox.start_server(
                    name=self._name,
                    host=self.host,
                    port=self._requested_port,
                    context=self.context,
                    server_listener=self._listener,
                    message_backlog_size=BACKLOG,
                )
            except Exception as error:  # the SDK raises its own RuntimeError-like errors
                raise FoxgloveError(
                    f"--foxglove: cannot listen on {self.host}:{self._requested_port} ({error}); "
                    "choose another port with --foxglove PORT (or another --foxglove-host)"
                ) from None
        return self

    @property
    def port(self) -> int:
        """The TCP port the server listens on."""
        return int(self._server.port) if self._server is not None else self._requested_port

    @property
    def url(self) -> str:
        """The address to open in Foxglove (Open connection, Foxglove WebSocket)."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"ws://{host}:{self.port}"

    def wait_for_client(self, timeout: float) -> bool:
        """Wait up to ``timeout`` seconds for a client to subscribe to a channel; whether one did."""
        return self._listener.subscribed.wait(timeout) if timeout > 0 else self._listener.subscribed.is_set()

    def flush(self) -> None:
        """Give the clients :data:`FLUSH_TIME` to receive what was sent (when one subscribed)."""
        if self._server is not None and self._listener.subscribed.is_set():
            time.sleep(FLUSH_TIME)

    def stop(self) -> None:
        """Stop the server (idempotent)."""
        if self._server is not None:
            self._server.stop()
            self._server = None

    def __enter__(self) -> FoxgloveServer:
        return self.start()

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.stop()


class _SceneRepeats:
    """Logs the scene at the first call and again every :data:`SCENE_EVERY` seconds of wall time."""

    def __init__(self, channels: RunChannels, clock: Callable[[], float], logged_now: bool = False) -> None:
        self._channels = channels
        self._clock = clock
        self._last = clock() if logged_now else -math.inf

    def __call__(self, t: float) -> None:
        now = self._clock()
        if now - self._last >= SCENE_EVERY:
            self._last = now
            self._channels.log_scene(t)


class FoxgloveLink:
    """A live link that serves each step of a run on a :class:`FoxgloveServer`.

    Attributes:
        altitude_source: always ``None``: the server measures nothing.
        url: where the server listens.
        steps: steps published.
    """

    altitude_source: str | None = None

    def __init__(
        self,
        server: FoxgloveServer,
        scene: dict[str, Any],
        columns: Sequence[str],
        phase_actions: dict[str, str] | None = None,
        pacer: Pacer | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        """Create the run's channels on the server.

        Args:
            server: a started server.
            scene: the run's scene (robot, site, tasks; :func:`uvms_mission.runs.results.initial_scene`).
            columns: the run's ``results.csv`` columns: the numeric channels the run's rows fill.
            phase_actions: each phase's action, for the phase messages.
            pacer: real-time pacing applied before each step is published.
            clock: monotonic wall clock [s] (the scene's repeats).
        """
        self.channels = RunChannels(server.context, scene, columns, phase_actions)
        self._server = server
        self.url = server.url
        self.pacer = pacer
        self.steps = 0
        self.rows = 0
        self._phase: str | None = None
        self._scene = _SceneRepeats(self.channels, clock)

    @classmethod
    def for_plan(cls, server: FoxgloveServer, plan: Plan, pacer: Pacer | None = None) -> FoxgloveLink:
        """The link of a compiled mission: its scene, its columns and its phases' actions."""
        columns = [column.name for column in column_layout(plan)]
        return cls(server, initial_scene(plan), columns, {p.name: p.action for p in plan.phases}, pacer)

    def altitude(self, t: float) -> float | None:
        """No altitude: the server does not replace the site's seafloor."""
        return None

    def publish(
        self,
        t: float,
        q: NDArray[np.float64],
        pose: NDArray[np.float64],
        phase: str,
        row: Mapping[str, float] | None = None,
    ) -> None:
        """Serve the step at simulated time ``t`` [s] (after pacing it).

        A step that logged a row serves every channel of a recorded row (task values, activations,
        velocities...); any other step serves the transforms, the joint angles and the poses.
        """
        if self.pacer is not None:
            self.pacer.wait(t)
        self._scene(t)
        if phase != self._phase:
            self._phase = phase
            self.channels.log_phase(t, phase)
        if row is None:
            self.channels.log_state(t, q, pose)
        else:
            self.channels.log_row(row)
            self.rows += 1
        self.steps += 1

    def close(self) -> None:
        """Close the run's channels, once the clients had time to receive the last steps."""
        self._server.flush()
        self.channels.close()


def serve_recorded_run(
    server: FoxgloveServer,
    run: RunData,
    pacer: Pacer | None = None,
    wait: float = 0.0,
    clock: Callable[[], float] = time.monotonic,
) -> int:
    """Serve every channel of a recorded run on a started server, paced; the rows served.

    Args:
        server: a started server.
        run: the recorded run.
        pacer: real-time pacing of the messages.
        wait: once the channels are advertised, wait up to this long [s] for a client to subscribe.
        clock: monotonic wall clock [s] (the scene's repeats).

    Raises:
        InputError: the run lacks what the channels need (scene, pose or joint columns).
    """
    channels = open_channels(server.context, run)
    server.wait_for_client(wait)
    scene = _SceneRepeats(channels, clock, logged_now=True)  # publish_run logs it first

    def before(t: float) -> None:
        if pacer is not None:
            pacer.wait(t)
        scene(t)

    try:
        rows = publish_run(channels, run, before)
        server.flush()
    finally:
        channels.close()
    return rows
