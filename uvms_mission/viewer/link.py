"""The UDP link to the course's Unity viewer: a :class:`~uvms_mission.simulation.live.LiveLink`.

Every step the link sends one arm packet and one vehicle packet (see
:mod:`uvms_mission.viewer.packets`) to the viewer's host, optionally paced to real time. Sending is
best-effort: the sockets are non-blocking and connected, so a viewer that is not there (no
listener: the host answers "port unreachable") or goes away mid-run only shows in
:attr:`ViewerLink.status`; the run goes on.

With ``altitude=True`` the link is the run's altitude sensor. Each step it drains the replies
waiting on the altitude port, keeps the last and reads it with the course's rules
(:class:`~uvms_mission.viewer.altitude.AltitudeReplies`). The viewer measures along the vehicle's
downward sensor; the link reports the vertical component of that distance, ``d cos(roll)
cos(pitch)`` with the attitude of the pose it last sent, which is the altitude the site's seafloor
model gives too. The reading is at least one step old: a reply answers a pose sent before. Until
the first reply there is no reading (the altitude tasks wait); with no reply for ``timeout``
seconds of wall time, from the first pose sent or since the last reply, the link stops the run
with :class:`ViewerTimeoutError`.

The link owns its sockets: use it as a context manager, which closes them at the end of the run,
on an error and on Ctrl-C.
"""

from __future__ import annotations

import ipaddress
import math
import socket
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import TracebackType

from uvms_mission.base.arrays import FloatArray
from uvms_mission.errors import UvmsMissionError
from uvms_mission.viewer.address import DEFAULT_TIMEOUT, ViewerAddress
from uvms_mission.viewer.altitude import AltitudeReplies
from uvms_mission.viewer.pacing import Pacer
from uvms_mission.viewer.packets import ARM_JOINTS, altitude_from_packet, arm_packet, vehicle_packet

STATUS_EVERY = 0.1  # [s] of wall time between status reports
UNREACHABLE_MEMORY = 1.0  # [s] a "port unreachable" answer keeps the viewer marked absent this long
_MAX_DRAIN = 4096  # datagrams read per step at most: a flooding peer cannot stall the run
_DATAGRAM_BYTES = 64


class ViewerError(UvmsMissionError):
    """The viewer link cannot work as asked (unknown host, port in use, unsuitable robot)."""


class ViewerTimeoutError(ViewerError):
    """No altitude reply came from the viewer within the timeout."""


@dataclass(frozen=True)
class ViewerStatus:
    """How the link is doing, for a status line.

    Attributes:
        t: simulated time of the last step sent [s].
        phase: its phase.
        host: the viewer's host.
        sent: steps sent (one arm and one vehicle datagram each).
        unreachable: the viewer's host answered "port unreachable" within the last second.
        listening: whether the altitude port is open (it may be taken by another program).
        replies: altitude replies received.
        since_reply: wall time since the last reply [s]; ``None`` before the first.
        altitude: the current altitude reading [m]; ``None`` for none.
        altitude_source: ``"viewer"`` when the replies are the run's altitude.
    """

    t: float
    phase: str
    host: str
    sent: int
    unreachable: bool
    listening: bool
    replies: int
    since_reply: float | None
    altitude: float | None
    altitude_source: str | None


def _resolve(host: str, port: int) -> tuple[socket.AddressFamily, str]:
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
    except (socket.gaierror, UnicodeError) as error:
        raise ViewerError(f"--viewer: cannot resolve the host {host!r} ({error})") from None
    family, _, _, _, address = infos[0]
    return family, str(address[0])


def _is_loopback(address: str) -> bool:
    return ipaddress.ip_address(address.split("%")[0]).is_loopback


class ViewerLink:
    """Streams a run to the course's viewer and, optionally, reads its altitude.

    Attributes:
        altitude_source: ``"viewer"`` with ``altitude=True``, else ``None``.
        on_status: called with a :class:`ViewerStatus` about every 0.1 s of wall time while the
            run is sent (set it before the run).
    """

    def __init__(
        self,
        address: ViewerAddress | None = None,
        *,
        altitude: bool = False,
        timeout: float = DEFAULT_TIMEOUT,
        pacer: Pacer | None = None,
        on_status: Callable[[ViewerStatus], None] | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        """Prepare a link; :meth:`open` (or ``with``) opens its sockets.

        Args:
            address: the viewer's host and ports (default: the course's, on this machine).
            altitude: take the run's altitude from the viewer's replies.
            timeout: wall time without a reply after which the run stops [s] (``altitude`` only).
            pacer: real-time pacing applied before each step is sent.
            on_status: status callback (see :attr:`on_status`).
            clock: monotonic wall clock [s].
        """
        self.address = address or ViewerAddress()
        self.altitude_source: str | None = "viewer" if altitude else None
        self.timeout = timeout
        self.pacer = pacer
        self.on_status = on_status
        self._clock = clock
        self._senders: list[socket.socket] = []
        self._receiver: socket.socket | None = None
        self._viewer_ip = ""
        self._loopback = True
        self._replies = AltitudeReplies()
        self._reply_count = 0
        self._last_reply_at: float | None = None
        self._first_sent_at: float | None = None
        self._unreachable_at = -math.inf
        self._sent = 0
        self._down = 1.0  # cos(roll) cos(pitch) of the last pose sent
        self._t = 0.0
        self._phase = ""
        self._status_at = -math.inf

    # -- sockets -------------------------------------------------------------------------------

    def open(self) -> ViewerLink:
        """Open the sending sockets and the altitude port.

        Raises:
            ViewerError: the host does not resolve, cannot be reached, or (with ``altitude``) the
                altitude port cannot be opened.
        """
        if self._senders:
            return self
        address = self.address
        family, self._viewer_ip = _resolve(address.host, address.arm_port)
        self._loopback = _is_loopback(self._viewer_ip)
        try:
            for port in (address.arm_port, address.vehicle_port):
                sender = socket.socket(family, socket.SOCK_DGRAM)
                self._senders.append(sender)
                sender.setblocking(False)
                # Connected: the kernel then reports the host's "port unreachable" on later sends.
                sender.connect((self._viewer_ip, port))
        except OSError as error:
            self.close()
            raise ViewerError(f"--viewer: cannot reach {address.host} ({error.strerror or error})") from None
        self._open_receiver(family)
        return self

    def _open_receiver(self, family: socket.AddressFamily) -> None:
        # Only the viewer's machine needs to reach this port: loopback when the viewer is local.
        if family == socket.AF_INET6:
            bind_host = "::1" if self._loopback else "::"
        else:
            bind_host = "127.0.0.1" if self._loopback else "0.0.0.0"
        receiver = socket.socket(family, socket.SOCK_DGRAM)
        try:
            receiver.setblocking(False)
            receiver.bind((bind_host, self.address.altitude_port))
        except OSError as error:
            receiver.close()
            if self.altitude_source is not None:
                self.close()
                raise ViewerError(
                    f"--viewer-altitude: cannot listen on UDP port {self.address.altitude_port} "
                    f"({error.strerror or error}); choose another with --viewer-ports ARM,VEHICLE,ALTITUDE"
                ) from None
            return  # without --viewer-altitude the replies only feed the status line
        self._receiver = receiver

    @property
    def altitude_port(self) -> int | None:
        """The UDP port the link listens on for altitude replies (``None`` when not listening)."""
        return None if self._receiver is None else int(self._receiver.getsockname()[1])

    def close(self) -> None:
        """Close every socket (idempotent)."""
        for sock in [*self._senders, *([self._receiver] if self._receiver is not None else [])]:
            sock.close()
        self._senders = []
        self._receiver = None

    def __enter__(self) -> ViewerLink:
        return self.open()

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, traceback: TracebackType | None
    ) -> None:
        self.close()

    # -- the LiveLink protocol -----------------------------------------------------------------

    def altitude(self, t: float) -> float | None:
        """The viewer's altitude for the step at simulated time ``t`` [s] (``None``: no reading).

        Raises:
            ViewerTimeoutError: no reply for :attr:`timeout` seconds of wall time.
        """
        now = self._clock()
        self._drain(now)
        # The clock starts with the first pose sent: before it the viewer has nothing to measure.
        since = self._first_sent_at if self._last_reply_at is None else self._last_reply_at
        if since is not None and now - since > self.timeout:
            where = f"UDP port {self.altitude_port} on this machine"
            if self._last_reply_at is None:
                raise ViewerTimeoutError(
                    f"no altitude reply from the viewer in {self.timeout:g} s (listening on {where}); "
                    "is the course's viewer running with the ROBUST scene? "
                    "Run without --viewer-altitude, or wait longer with --viewer-timeout"
                )
            raise ViewerTimeoutError(
                f"the viewer stopped sending altitudes: none for {self.timeout:g} s at t = {t:.3f} s "
                f"(listening on {where}); --viewer-timeout sets the wait"
            )
        distance = self._replies.distance
        return None if distance is None or self._down <= 0.0 else distance * self._down

    def publish(
        self, t: float, q: FloatArray, pose: FloatArray, phase: str, row: Mapping[str, float] | None = None
    ) -> None:
        """Pace, then send the step's arm and vehicle packets (best-effort).

        Raises:
            ViewerError: the arm does not have the viewer's 7 joints (on the first step).
        """
        if self.pacer is not None:
            self.pacer.wait(t)
        if self._sent == 0 and len(q) != ARM_JOINTS:
            raise ViewerError(f"the course's viewer draws a {ARM_JOINTS}-joint arm; this robot has {len(q)} joints")
        now = self._clock()
        if self._first_sent_at is None:
            self._first_sent_at = now
        if self._senders:
            self._send(self._senders[0], arm_packet(q), now)
            self._send(self._senders[1], vehicle_packet(pose), now)
        self._sent += 1
        self._down = math.cos(float(pose[3])) * math.cos(float(pose[4]))
        self._t, self._phase = t, phase
        if self.altitude_source is None:
            self._drain(now)  # the replies then only tell the status line that the viewer is there
        if self.on_status is not None and now - self._status_at >= STATUS_EVERY:
            self._status_at = now
            self.on_status(self.status)

    # -- internals -----------------------------------------------------------------------------

    def _send(self, sender: socket.socket, packet: bytes, now: float) -> None:
        try:
            sender.send(packet)
        except ConnectionRefusedError:
            self._unreachable_at = now  # the host said "port unreachable": nobody listens (yet)
        except OSError:
            pass  # a full buffer, a network that went down: this packet is lost, the next may pass

    def _drain(self, now: float) -> None:
        if self._receiver is None:
            return
        last: float | None = None
        for _ in range(_MAX_DRAIN):
            try:
                data, source = self._receiver.recvfrom(_DATAGRAM_BYTES)
            except OSError:  # BlockingIOError: nothing left
                break
            if not self._from_viewer(str(source[0])):
                continue
            distance = altitude_from_packet(data)
            if distance is not None:
                last = distance
                self._reply_count += 1
        if last is not None:
            self._last_reply_at = now
            self._replies.update(last)

    def _from_viewer(self, source: str) -> bool:
        if source == self._viewer_ip:
            return True
        try:
            return self._loopback and _is_loopback(source)
        except ValueError:
            return False

    @property
    def status(self) -> ViewerStatus:
        """The link's current :class:`ViewerStatus`."""
        now = self._clock()
        distance = self._replies.distance
        return ViewerStatus(
            t=self._t,
            phase=self._phase,
            host=self.address.host,
            sent=self._sent,
            unreachable=now - self._unreachable_at < UNREACHABLE_MEMORY,
            listening=self._receiver is not None,
            replies=self._reply_count,
            since_reply=None if self._last_reply_at is None else now - self._last_reply_at,
            altitude=None if distance is None else distance * max(self._down, 0.0),
            altitude_source=self.altitude_source,
        )
