"""The Unity viewer link: packets, altitude rules, pacing, the UDP link, replay streaming, the CLI.

Every test plays the viewer itself on 127.0.0.1 with ports it chose (bound to port 0), closes what
it opens and runs short missions.
"""

from __future__ import annotations

import json
import math
import select
import socket
import struct
import threading
import time
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms_mission import api
from uvms_mission.cli import app
from uvms_mission.cli.viewer import with_default_host
from uvms_mission.math.geometry import rotation_from_rpy, rpy_from_rotation
from uvms_mission.viewer import (
    AltitudeReplies,
    Pacer,
    RecordedStates,
    ViewerAddress,
    ViewerLink,
    ViewerTimeoutError,
    altitude_from_packet,
    altitude_packet,
    arm_packet,
    joints_from_arm_packet,
    pose_from_vehicle_packet,
    stream_run,
    vehicle_packet,
    vehicle_packet_values,
)
from uvms_mission.viewer.packets import UNITY_WORLD_FROM_WORLD, VEHICLE_FROM_UNITY_VEHICLE
from uvms_mission.viewer.stream import frame_times

DATA = Path(__file__).parent / "data"
MISSIONS = Path(__file__).parent.parent / "missions"
LANDING = MISSIONS / "ex2_1.yaml"
PLATEAU = -39.57  # [m] the floor ex2_1 lands on
FLAT_SITE = f"environment={{name: flat, seafloor: {{type: plane, level: {PLATEAU}}}}}"
runner = CliRunner()


@pytest.fixture(scope="module")
def packet_cases() -> list[dict]:
    return json.loads((DATA / "viewer_packets.json").read_text())["cases"]


def _float32(values) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).astype(np.float32)


def _rotation(pose) -> np.ndarray:
    return rotation_from_rpy(*np.asarray(pose, dtype=float)[3:])


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _ray_length_to_floor(pose: np.ndarray, floor: float) -> float:
    """What a viewer's downward sensor measures over a flat floor (100: no hit)."""
    down = -_rotation(pose)[:, 2]
    if down[2] >= 0.0 or pose[2] <= floor:
        return 100.0
    return float((pose[2] - floor) / -down[2])


class FakeViewer:
    """Plays the course's viewer on 127.0.0.1: records the datagrams, may answer altitudes.

    Over a flat ``floor`` it answers each vehicle packet with the distance its downward sensor
    would measure, computed from the pose the packet carries (converted back from Unity's frame).
    With ``threaded`` it serves in a thread; otherwise :meth:`answer_step` serves one step.
    """

    def __init__(self, floor: float | None = None, altitude_port: int = 0, close_after: int | None = None):
        self.arm = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.vehicle = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        for sock in (self.arm, self.vehicle):
            sock.bind(("127.0.0.1", 0))
        self.floor = floor
        self.altitude_port = altitude_port or _free_udp_port()
        self.close_after = close_after
        self.arm_packets: list[bytes] = []
        self.vehicle_packets: list[bytes] = []
        self.replies = 0
        self._finishing = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def ports(self) -> str:
        return f"{self.arm.getsockname()[1]},{self.vehicle.getsockname()[1]},{self.altitude_port}"

    def address(self, altitude_port: int | None = None) -> ViewerAddress:
        arm, vehicle, altitude = (int(port) for port in self.ports.split(","))
        return ViewerAddress("127.0.0.1", arm, vehicle, altitude if altitude_port is None else altitude_port)

    def start(self) -> FakeViewer:
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()
        return self

    def _take(self, sock: socket.socket) -> None:
        data = sock.recv(64)
        if sock is self.arm:
            self.arm_packets.append(data)
            return
        self.vehicle_packets.append(data)
        if self.floor is not None:
            distance = _ray_length_to_floor(pose_from_vehicle_packet(data), self.floor)
            self.vehicle.sendto(altitude_packet(distance), ("127.0.0.1", self.altitude_port))
            self.replies += 1

    def _serve(self) -> None:
        while True:
            if self.close_after is not None and len(self.vehicle_packets) >= self.close_after:
                self.arm.close()
                self.vehicle.close()  # the viewer goes away: the kernel now answers "port unreachable"
                return
            ready, _, _ = select.select([self.arm, self.vehicle], [], [], 0.05)
            if not ready and self._finishing.is_set():
                return  # nothing came for 50 ms after the run: every datagram is read
            for sock in ready:
                self._take(sock)

    def answer_step(self) -> None:
        """Read this step's arm and vehicle packets (they are already queued) and answer."""
        for sock in (self.arm, self.vehicle):
            ready, _, _ = select.select([sock], [], [], 2.0)
            assert ready, "the link did not send the step's packets"
            self._take(sock)

    def close(self) -> None:
        self._finishing.set()
        if self._thread is not None:
            self._thread.join(timeout=10)
            assert not self._thread.is_alive()
        self.arm.close()
        self.vehicle.close()

    def __enter__(self) -> FakeViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Lockstep:
    """A link whose fake viewer answers every step before the next one: replies exactly one step old.

    A viewer in a thread answers whenever Python lets that thread run (it switches threads every
    5 ms, dozens of steps of an unpaced run); serving it here makes the delay exactly one step,
    which is what the comparison below bounds.
    """

    def __init__(self, link: ViewerLink, viewer: FakeViewer):
        self.link, self.viewer = link, viewer
        self.altitude_source = link.altitude_source

    def altitude(self, t):
        return self.link.altitude(t)

    def publish(self, t, q, pose, phase, row=None):
        self.link.publish(t, q, pose, phase)
        self.viewer.answer_step()


# -- packets -----------------------------------------------------------------------------------


def test_vehicle_packets_match_the_course_code(packet_cases):
    assert len(packet_cases) == 30
    for case in packet_cases:
        expected = _float32(case["packet"])
        values = _float32(vehicle_packet_values(case["pose"]))
        # The course computes in float64 and casts: the same float32, at most one unit apart.
        np.testing.assert_array_max_ulp(values, expected, maxulp=1)
        data = vehicle_packet(case["pose"])
        assert len(data) == 24
        np.testing.assert_array_equal(np.array(struct.unpack("<6f", data), dtype=np.float32), values)


def test_reference_poses_include_the_pitch_singularity(packet_cases):
    pitches = [abs(case["pose"][4]) for case in packet_cases]
    assert sum(math.isclose(p, math.pi / 2, abs_tol=1e-12) for p in pitches) >= 2


def test_arm_packet_is_seven_little_endian_floats():
    q = np.array([0.1, -1.2, 2.5, -0.25, 3.0, -3.0, 1e-3])
    data = arm_packet(q)
    assert len(data) == 28 and data == struct.pack("<7f", *q)
    np.testing.assert_array_equal(joints_from_arm_packet(data), _float32(q).astype(np.float64))


def test_altitude_packet_round_trip():
    assert altitude_from_packet(altitude_packet(2.5)) == 2.5
    assert altitude_from_packet(b"\x00\x00") is None  # a stray datagram of the wrong size


def test_pose_packet_pose_round_trip(packet_cases):
    for case in packet_cases:
        pose = np.array(case["pose"])
        back = pose_from_vehicle_packet(vehicle_packet(pose))
        # float32 keeps about 7 digits: positions of tens of metres to ~4e-6 m.
        np.testing.assert_allclose(back[:3], pose[:3], atol=1e-5, rtol=0)
        # At pitch = +-pi/2 only the rotation is defined, not the split into roll and yaw.
        np.testing.assert_allclose(_rotation(back), _rotation(pose), atol=2e-6)
        if math.cos(pose[4]) > 1e-3:  # a pitch in (-pi/2, pi/2): the angles themselves come back
            wrapped = np.angle(np.exp(1j * (back[3:] - pose[3:])))
            np.testing.assert_allclose(wrapped, 0.0, atol=1e-4)


@pytest.mark.parametrize("turn", [0.0, 0.4, -2.0, math.pi])
def test_unity_pitch_singularity_uses_the_course_branch(turn):
    # The vehicle's -y axis along the world x axis puts Unity's pitch at +-pi/2: the course then
    # sets Unity's yaw to 0 and gives the whole rotation about the vertical to its roll.
    rotation = rotation_from_rpy(turn, 0.0, 0.0) @ rotation_from_rpy(0.0, 0.0, math.pi / 2)
    pose = np.array([1.0, 2.0, -3.0, *rpy_from_rotation(rotation)])
    in_unity = UNITY_WORLD_FROM_WORLD @ rotation @ VEHICLE_FROM_UNITY_VEHICLE
    assert abs(in_unity[0, 0]) < 1e-12 and abs(in_unity[1, 0]) < 1e-12
    values = vehicle_packet_values(pose)
    assert values[5] == 0.0
    assert math.isclose(abs(values[4]), math.pi / 2, abs_tol=1e-12)
    rebuilt = rotation_from_rpy(-values[3], values[4], -values[5])
    np.testing.assert_allclose(rebuilt, in_unity, atol=1e-12)
    np.testing.assert_allclose(_rotation(pose_from_vehicle_packet(values)), rotation, atol=1e-12)


# -- altitude rules ----------------------------------------------------------------------------


def test_altitude_replies_follow_the_course_rules():
    replies = AltitudeReplies()
    assert replies.update(100.0) is None  # no hit before any reading: still no reading
    assert replies.update(2.0) == 2.0
    assert replies.update(100.0) == 2.0  # no hit: keep the last reading
    assert replies.update(1.5) == 1.5
    assert replies.update(100.0) == 1.5  # 1.5 m is not below 1 m: still kept
    assert replies.update(0.4) == 0.4
    assert replies.update(100.0) == 0.0  # no hit right after a reading below 1 m: touchdown
    assert replies.update(100.0) == 0.0
    assert replies.update(float("nan")) == 0.0  # garbage is ignored
    assert replies.update(0.7) == 0.7


# -- pacing ------------------------------------------------------------------------------------


class _FakeClock:
    def __init__(self):
        self.now = 100.0
        self.sleeps: list[float] = []

    def __call__(self) -> float:
        self.now += 1e-5  # every reading costs a little time, so spinning ends
        return self.now

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now += seconds


def test_pacer_holds_each_step_to_its_absolute_deadline():
    clock = _FakeClock()
    pacer = Pacer(2.0, clock=clock, sleep=clock.sleep)
    pacer.wait(0.0)
    origin = clock.now
    pacer.wait(1.0)
    assert clock.now >= origin + 0.5  # 1 simulated second at twice real time
    assert clock.sleeps and clock.sleeps[0] < 0.5  # most of the gap slept, the end spun
    clock.now += 3.0  # a step that came very late...
    sleeps = len(clock.sleeps)
    pacer.wait(2.0)
    assert len(clock.sleeps) == sleeps  # ...is not held: deadlines do not move
    late = clock.now
    pacer.wait(8.0)
    assert clock.now >= origin + 4.0 and clock.now >= late


def test_pacer_factor_zero_never_waits_and_bad_factors_are_refused():
    clock = _FakeClock()
    pacer = Pacer(0.0, clock=clock, sleep=clock.sleep)
    pacer.wait(0.0)
    pacer.wait(1e6)
    assert clock.sleeps == []
    for bad in (-1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="finite and >= 0"):
            Pacer(bad)


def test_a_paced_run_takes_at_least_duration_over_factor():
    factor = 4.0
    started = time.perf_counter()
    result = api.run(LANDING, overrides=["simulation.duration=1"], link=Pacer(factor))
    elapsed = time.perf_counter() - started
    assert result.summary["end_time"] == pytest.approx(1.0)
    assert elapsed >= result.summary["end_time"] / factor


# -- the link ----------------------------------------------------------------------------------


def _uvms_run(mission: Path, out: Path, *options: str):
    return runner.invoke(app, ["run", str(mission), "-o", str(out), *options])


def _landing_overrides(duration: float = 30.0) -> list[str]:
    return [FLAT_SITE, "simulation.log_every=1", f"simulation.duration={duration}"]


def test_the_run_sends_one_arm_and_one_vehicle_datagram_per_step(tmp_path):
    out = tmp_path / "run"
    with FakeViewer().start() as viewer:
        short = ["--set", "simulation.duration=0.3", "--set", "simulation.log_every=1"]
        result = _uvms_run(LANDING, out, "-q", "--viewer", "127.0.0.1", "--viewer-ports", viewer.ports, *short)
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["altitude_source"] == "site"
    table = np.genfromtxt(out / "results.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    steps = summary["steps"] + 1  # the last step is published too
    assert len(table) == steps == 61
    assert len(viewer.arm_packets) == len(viewer.vehicle_packets) == steps
    joints = np.column_stack([table[f"q{i}"] for i in range(1, 8)]).astype(float)
    poses = np.column_stack([table[name] for name in ("x", "y", "z", "roll", "pitch", "yaw")]).astype(float)
    for row, (arm, vehicle) in enumerate(zip(viewer.arm_packets, viewer.vehicle_packets, strict=True)):
        np.testing.assert_allclose(joints_from_arm_packet(arm), joints[row], atol=1e-6)
        pose = pose_from_vehicle_packet(vehicle)
        np.testing.assert_allclose(pose[:3], poses[row, :3], atol=1e-5)
        np.testing.assert_allclose(_rotation(pose), _rotation(poses[row]), atol=2e-6)
    # The vehicle moved: the packets follow the run, they do not repeat one pose.
    assert (
        pose_from_vehicle_packet(viewer.vehicle_packets[-1])[2] < pose_from_vehicle_packet(viewer.vehicle_packets[0])[2]
    )


def test_viewer_altitude_lands_as_on_the_same_floor_in_a_site_file():
    site = api.run(LANDING, overrides=_landing_overrides())
    with FakeViewer(floor=PLATEAU) as viewer, ViewerLink(viewer.address(altitude_port=0), altitude=True) as link:
        viewer.altitude_port = link.altitude_port
        live = api.run(LANDING, overrides=_landing_overrides(), link=Lockstep(link, viewer))
    assert site.summary["altitude_source"] == "site" and live.summary["altitude_source"] == "viewer"
    assert site.summary["completed"] and live.summary["completed"]
    assert live.summary["end_reason"] == "condition"
    # One step without a reading (before the first reply), then readings one step old.
    assert live.summary["altitude_lost_steps"] == 1
    dt = 0.005
    # Landing on an exponential approach (gain k = 0.5) over T ~ 8.6 s with readings tau = dt old:
    # the descent is faster by (1 + k tau) and seen tau later, so touchdown moves by about
    # tau (1 - k T) ~ -3 steps. Five steps bound it; a sign or frame error moves it by seconds.
    assert abs(live.summary["end_time"] - site.summary["end_time"]) <= 5 * dt + 1e-9
    touchdown_site = site.column("z")[-1] - PLATEAU
    touchdown_live = live.column("z")[-1] - PLATEAU
    assert abs(touchdown_live - touchdown_site) < 5e-4  # [m] five steps at the final ~0.01 m/s
    assert live.column("altitude")[-1] < 0.12  # the reading that ended the mission
    # Each reading is the vertical altitude of the previous step's pose (float32 packets).
    z = live.column("z")
    np.testing.assert_allclose(live.column("altitude")[1:], z[:-1] - PLATEAU, atol=2e-5)
    assert viewer.replies == live.summary["steps"] + 1


def test_viewer_altitude_through_the_cli_touches_down_and_is_recorded(tmp_path):
    out = tmp_path / "run"
    with FakeViewer(floor=PLATEAU) as viewer:
        viewer.start()
        live = ["--viewer", "--viewer-ports", viewer.ports, "--viewer-altitude", "--realtime", "5"]
        result = _uvms_run(LANDING, out, *live, "--set", "simulation.log_every=1")
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    scene = json.loads((out / "scene.json").read_text())
    assert summary["altitude_source"] == scene["altitude_source"] == "viewer"
    assert summary["completed"] and summary["end_reason"] == "condition"
    assert "altitude replies (the run's altitude)" in result.output
    # How old a reply is depends on when the OS runs the viewer's thread (timing is pinned by the
    # lockstep test above), but every reading must be the slant range of a pose the run already
    # had, made vertical with the newest pose's attitude: a frame, sign or unit error fits none.
    table = np.genfromtxt(out / "results.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    vertical = np.cos(table["roll"]) * np.cos(table["pitch"])
    slant_ranges, readings = (table["z"] - PLATEAU) / vertical, table["altitude"]
    first = int(np.argmax(np.isfinite(readings)))  # no reading (NaN) until the first reply lands
    assert np.all(np.isfinite(readings[first:])) and first < 0.1 * len(readings)
    for row in range(max(first, 1), len(readings)):
        if readings[row] == 0.0 and readings[row - 1] < 1.0:
            continue  # the course's touchdown rule: "no hit" right after a reading below 1 m
        expected = slant_ranges[:row] * vertical[row - 1]
        assert np.min(np.abs(expected - readings[row])) < 2e-5, row  # float32 packets
    assert table["altitude"][-1] < 0.12  # the reading that ended the mission


def test_a_silent_viewer_stops_the_run_with_exit_1(tmp_path):
    out = tmp_path / "run"
    with FakeViewer() as viewer:  # receives, never answers
        viewer.start()
        altitude = ["--viewer-altitude", "--viewer-timeout", "0.3", "--realtime", "10"]
        result = _uvms_run(LANDING, out, "-q", "--viewer", "127.0.0.1", "--viewer-ports", viewer.ports, *altitude)
    assert result.exit_code == 1
    assert "error: no altitude reply from the viewer in 0.3 s" in result.output
    assert "--viewer-timeout" in result.output and "Traceback" not in result.output
    assert not out.exists()


def test_the_timeout_also_stops_a_viewer_that_stops_answering():
    clock = [0.0]
    with FakeViewer(floor=PLATEAU) as viewer:
        link = ViewerLink(viewer.address(altitude_port=0), altitude=True, timeout=1.0, clock=lambda: clock[0])
        with link:
            viewer.altitude_port = link.altitude_port
            pose = np.array([0.0, 0.0, PLATEAU + 2.0, 0.0, 0.0, 0.0])
            assert link.altitude(0.0) is None
            link.publish(0.0, np.zeros(7), pose, "land")
            viewer.answer_step()
            clock[0] = 0.5
            assert link.altitude(0.1) == pytest.approx(2.0, abs=1e-5)
            clock[0] = 1.4  # 0.9 s without a reply: still within the timeout, the reading is kept
            assert link.altitude(0.2) == pytest.approx(2.0, abs=1e-5)
            clock[0] = 1.6
            with pytest.raises(ViewerTimeoutError, match=r"stopped sending altitudes: none for 1 s at t = 0\.300 s"):
                link.altitude(0.3)


def test_viewer_reading_is_the_vertical_component_of_the_sensor_distance():
    with FakeViewer(floor=PLATEAU) as viewer, ViewerLink(viewer.address(altitude_port=0), altitude=True) as link:
        viewer.altitude_port = link.altitude_port
        tilted = np.array([3.0, 4.0, PLATEAU + 1.5, 0.3, -0.2, 1.0])
        link.altitude(0.0)
        link.publish(0.0, np.zeros(7), tilted, "land")
        viewer.answer_step()
        # The viewer measured 1.5 / (cos 0.3 cos 0.2) along its sensor; the run's altitude is 1.5.
        assert link.altitude(0.005) == pytest.approx(1.5, abs=1e-5)


def test_no_listener_does_not_disturb_the_run():
    plain = api.run(LANDING, overrides=["simulation.duration=0.5"])
    silent = ViewerAddress("127.0.0.1", _free_udp_port(), _free_udp_port(), 0)
    with ViewerLink(silent) as link:
        streamed = api.run(LANDING, overrides=["simulation.duration=0.5"], link=link)
        status = link.status
    np.testing.assert_array_equal(streamed.data, plain.data)
    assert status.unreachable and status.sent == plain.summary["steps"] + 1


def test_a_viewer_that_goes_away_mid_run_does_not_stop_it():
    plain = api.run(LANDING, overrides=["simulation.duration=0.5"])
    # Paced at real time, the run goes on for 0.4 s after the viewer closed (after 20 steps).
    with FakeViewer(close_after=20) as viewer, ViewerLink(viewer.address(altitude_port=0), pacer=Pacer(1.0)) as link:
        viewer.start()
        streamed = api.run(LANDING, overrides=["simulation.duration=0.5"], link=link)
        status = link.status
    np.testing.assert_array_equal(streamed.data, plain.data)
    assert 20 <= len(viewer.vehicle_packets) < status.sent == plain.summary["steps"] + 1
    assert status.unreachable


class _RecordingSocket(socket.socket):
    opened: ClassVar[list[socket.socket]] = []

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        _RecordingSocket.opened.append(self)


@pytest.fixture
def recorded_sockets(monkeypatch):
    _RecordingSocket.opened = []
    monkeypatch.setattr(socket, "socket", _RecordingSocket)
    return _RecordingSocket.opened


def test_every_socket_is_closed_at_the_end_and_on_ctrl_c(tmp_path, recorded_sockets, monkeypatch):
    with FakeViewer() as viewer:
        viewer.start()
        recorded_sockets.clear()  # only the link's from here on
        base = ["run", str(LANDING), "-q", "--viewer", "--viewer-ports", viewer.ports, "--realtime", "0"]
        done = runner.invoke(app, [*base, "-o", str(tmp_path / "a"), "--set", "simulation.duration=0.2"])
        assert done.exit_code == 0, done.output
        # Two senders (arm, vehicle) and the altitude port, all closed.
        assert len(recorded_sockets) == 3 and all(s.fileno() == -1 for s in recorded_sockets)

        recorded_sockets.clear()
        real_wait = Pacer.wait

        def interrupted(self, t):
            if t > 0.1:
                raise KeyboardInterrupt
            real_wait(self, t)

        monkeypatch.setattr(Pacer, "wait", interrupted)
        stopped = runner.invoke(app, [*base[:-1], "1", "-o", str(tmp_path / "b")])
        assert stopped.exit_code != 0 and isinstance(stopped.exception, KeyboardInterrupt | SystemExit)
        assert len(recorded_sockets) == 3 and all(s.fileno() == -1 for s in recorded_sockets)


def test_without_viewer_no_socket_is_opened(tmp_path, monkeypatch):
    def no_socket(*args, **kwargs):
        raise AssertionError("a socket was opened without --viewer")

    monkeypatch.setattr(socket, "socket", no_socket)
    for index, extra in enumerate([[], ["--realtime", "0"], ["--realtime", "50"]]):
        out = tmp_path / f"run{index}"
        result = runner.invoke(app, ["run", str(LANDING), "-o", str(out), "--set", "simulation.duration=0.5", *extra])
        assert result.exit_code == 0, result.output
        assert json.loads((out / "summary.json").read_text())["altitude_source"] == "site"


def test_realtime_without_viewer_paces_the_cli_run(tmp_path):
    started = time.perf_counter()
    result = runner.invoke(
        app, ["run", str(LANDING), "-o", str(tmp_path / "r"), "-q", "--set", "simulation.duration=1", "--realtime", "4"]
    )
    assert result.exit_code == 0, result.output
    assert time.perf_counter() - started >= 1.0 / 4


# -- streaming a recorded run ------------------------------------------------------------------


def test_recorded_states_interpolate_along_the_shortest_rotation():
    poses = np.array([[0.0, 0.0, -30.0, 0.0, 0.0, 3.0], [2.0, -1.0, -31.0, 0.0, 0.0, -3.0]])
    states = RecordedStates(np.array([0.0, 1.0]), poses, np.array([np.zeros(7), np.ones(7)]), ["a", "b"])
    joints, pose, phase = states.at(0.5)
    np.testing.assert_allclose(joints, 0.5)
    np.testing.assert_allclose(pose[:3], [1.0, -0.5, -30.5])
    # Half-way from yaw 3 to yaw -3 through +-pi, not through 0.
    assert abs(abs(pose[5]) - math.pi) < 1e-9 and phase == "a"
    np.testing.assert_allclose(states.at(1.0)[1], poses[1], atol=1e-12)
    np.testing.assert_allclose(states.at(-1.0)[1], poses[0])
    np.testing.assert_allclose(states.at(9.0)[1], poses[1])
    assert states.at(1.0)[2] == "b"


def test_replay_streams_a_recorded_run_at_the_frame_rate(tmp_path):
    run_dir = tmp_path / "run"
    recorded = api.run(LANDING, overrides=["simulation.duration=1.02"], output=run_dir)
    with FakeViewer() as viewer:
        viewer.start()
        result = runner.invoke(
            app, ["replay", "--viewer", str(run_dir), "--viewer-ports", viewer.ports, "--realtime", "0"]
        )
    assert result.exit_code == 0, result.output
    frames = frame_times(1.02, 1 / 60)
    assert len(frames) == 63 and frames[-1] == pytest.approx(1.02)  # every 1/60 s, and the end
    assert len(viewer.vehicle_packets) == len(viewer.arm_packets) == len(frames)
    assert f"streamed {len(frames)} frames" in result.output and "(sent)" in result.output
    assert not (run_dir / "replay.html").exists()
    poses = np.column_stack([recorded.column(name) for name in ("x", "y", "z", "roll", "pitch", "yaw")])
    first, last = (pose_from_vehicle_packet(viewer.vehicle_packets[i]) for i in (0, -1))
    np.testing.assert_allclose(first[:3], poses[0, :3], atol=1e-5)
    np.testing.assert_allclose(last[:3], poses[-1, :3], atol=1e-5)
    # Frame 3 (t = 0.05 s) falls on a logged row (every 10 steps of 5 ms).
    np.testing.assert_allclose(pose_from_vehicle_packet(viewer.vehicle_packets[3])[:3], poses[1, :3], atol=1e-5)


def test_stream_run_publishes_frames_to_any_link():
    class Collect:
        altitude_source = None

        def __init__(self):
            self.times: list[float] = []

        def altitude(self, t):
            return None

        def publish(self, t, q, pose, phase, row=None):
            self.times.append(t)

    states = RecordedStates(np.array([0.0, 0.5]), np.zeros((2, 6)), np.zeros((2, 7)), ["a", "a"])
    link = Collect()
    assert stream_run(states, link, step=0.2) == 4
    np.testing.assert_allclose(link.times, [0.0, 0.2, 0.4, 0.5])


# -- the command line --------------------------------------------------------------------------


def test_viewer_takes_an_optional_host():
    assert with_default_host(["m.yaml", "--viewer"]) == ["m.yaml", "--viewer", "127.0.0.1"]
    assert with_default_host(["m.yaml", "--viewer", "-q"]) == ["m.yaml", "--viewer", "127.0.0.1", "-q"]
    assert with_default_host(["--viewer", "missions/ex3.yaml"]) == ["--viewer", "127.0.0.1", "missions/ex3.yaml"]
    assert with_default_host(["m.yaml", "--viewer", "10.0.0.2"]) == ["m.yaml", "--viewer", "10.0.0.2"]
    assert with_default_host(["m.yaml", "--viewer=viz.lab"]) == ["m.yaml", "--viewer=viz.lab"]
    assert with_default_host(["m.yaml", "--", "--viewer"]) == ["m.yaml", "--", "--viewer"]


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--viewer", "--viewer-ports", "15000,15001"], "--viewer-ports: expected three ports ARM,VEHICLE,ALTITUDE"),
        (["--viewer", "--viewer-ports", "1,2,70000"], "--viewer-ports: expected three ports"),
        (["--viewer-altitude"], "--viewer-altitude: needs --viewer"),
        (["--viewer-ports", "1,2,3"], "--viewer-ports: needs --viewer"),
        (["--viewer", "--realtime", "-1"], "--realtime: must be >= 0 (0 = unpaced), got -1"),
        (["--viewer", "--viewer-timeout", "0.5"], "--viewer-timeout: only applies with --viewer-altitude"),
        (["--viewer", "--viewer-altitude", "--viewer-timeout", "0"], "--viewer-timeout: must be > 0 seconds"),
    ],
)
def test_bad_viewer_options_exit_2(tmp_path, arguments, message):
    out = tmp_path / "run"
    result = runner.invoke(app, ["run", str(LANDING), "-o", str(out), *arguments])
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output
    assert not out.exists()


def test_viewer_altitude_needs_a_robot_with_an_altitude_sensor(tmp_path):
    result = runner.invoke(
        app, ["run", str(MISSIONS / "ex5_1.yaml"), "-o", str(tmp_path / "r"), "--viewer", "--viewer-altitude"]
    )
    assert result.exit_code == 2
    assert "--viewer-altitude: robot 'dexrov' has no altitude sensor" in result.output


def test_unknown_viewer_host_is_a_clear_error(tmp_path):
    # An empty label fails before any name lookup: no network involved.
    result = runner.invoke(app, ["run", str(LANDING), "-o", str(tmp_path / "r"), "-q", "--viewer", "a..b"])
    assert result.exit_code == 1
    assert "error: --viewer: cannot resolve the host 'a..b'" in result.output


def test_replay_options_that_do_not_fit(tmp_path):
    run_dir = tmp_path / "run"
    api.run(LANDING, overrides=["simulation.duration=0.2"], output=run_dir)
    result = runner.invoke(app, ["replay", str(run_dir), "--realtime", "2"])
    assert result.exit_code == 2 and "--realtime: needs --viewer" in result.output
    result = runner.invoke(app, ["replay", str(run_dir), "--viewer", "-o", str(tmp_path / "r.html")])
    assert result.exit_code == 2 and "--output: not with --viewer" in result.output
    missing = runner.invoke(app, ["replay", str(tmp_path / "nothing"), "--viewer"])
    assert missing.exit_code == 2 and "no such run directory" in missing.output


def test_help_lists_the_viewer_options():
    for command in ("run", "replay"):
        result = runner.invoke(app, [command, "--help"])
        assert result.exit_code == 0
        assert "--viewer" in result.output and "--realtime" in result.output
