"""The live Foxglove server, tested with a WebSocket client on the loopback interface.

The client speaks Foxglove's WebSocket protocol itself (``websockets``, JSON control messages,
binary message data): it waits for the channels to be advertised, subscribes, and collects what
the server sends. Nothing leaves 127.0.0.1; every loop is bounded in time.
"""

from __future__ import annotations

import base64
import json
import struct
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from tests.foxglove_decoding import message_class, pose_in_root, rpy_matrix
from uvms_mission import api
from uvms_mission.export.foxglove_live import FoxgloveError, FoxgloveLink, FoxgloveServer, serve_recorded_run
from uvms_mission.runs.scene import robot_from_description
from uvms_mission.simulation.run_result import POSE_NAMES
from uvms_mission.viewer import Pacer
from uvms_mission.viz import read_run_data

REPO = Path(__file__).parent.parent
SUBPROTOCOL = "foxglove.sdk.v1"
DRAIN = 1.0  # [s] without a message, once the publisher is done, after which the client stops
DEADLINE = 600.0  # [s] the most a client listens (the first live run may compile kernels)


class Client(threading.Thread):
    """Subscribes to ``topics`` once all are advertised; collects ``(log time [ns], payload)`` per topic.

    It listens until the publisher is done and nothing came for :data:`DRAIN` seconds.
    """

    def __init__(self, url: str, topics: list[str]) -> None:
        super().__init__(daemon=True)
        self.url, self.topics = url, topics
        self.channels: dict[str, dict] = {}
        self.received: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic in topics}
        self.subscribed = threading.Event()
        self.publisher_done = threading.Event()
        self.error: BaseException | None = None

    def run(self) -> None:
        try:
            self._listen()
        except BaseException as error:
            self.error = error

    def _listen(self) -> None:
        started = time.monotonic()
        with connect(self.url, subprotocols=[SUBPROTOCOL], open_timeout=10) as socket:
            while not set(self.topics) <= self.channels.keys():
                message = json.loads(socket.recv(timeout=10))
                if message["op"] == "advertise":
                    self.channels.update({channel["topic"]: channel for channel in message["channels"]})
            topic_of = {}
            subscriptions = []
            for number, topic in enumerate(self.topics, start=1):
                topic_of[number] = topic
                subscriptions.append({"id": number, "channelId": self.channels[topic]["id"]})
            socket.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            self.subscribed.set()
            while time.monotonic() - started < DEADLINE:
                try:
                    data = socket.recv(timeout=DRAIN)
                except TimeoutError:
                    if self.publisher_done.is_set():
                        return
                    continue
                except ConnectionClosed:  # the server stopped: everything it sent has arrived
                    return
                if isinstance(data, bytes) and data[0] == 0x01:  # message data
                    _, subscription, log_time = struct.unpack_from("<BIQ", data)
                    self.received[topic_of[subscription]].append((log_time, data[13:]))

    def decoded(self, topic: str) -> list:
        channel = self.channels[topic]
        if channel["encoding"] == "json":
            return [json.loads(payload) for _, payload in self.received[topic]]
        cls = message_class(channel["schemaName"], base64.b64decode(channel["schema"]))
        return [cls.FromString(payload) for _, payload in self.received[topic]]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("live") / "ex3"
    api.run(REPO / "missions" / "ex3.yaml", output=folder)
    return folder


def test_the_server_listens_on_loopback_only_by_default():
    with FoxgloveServer(port=0) as server:
        assert server.host == "127.0.0.1"
        assert server.url == f"ws://127.0.0.1:{server.port}"
        assert server.port > 0


def test_a_taken_port_is_a_clear_error():
    with (
        FoxgloveServer(port=0) as first,
        pytest.raises(FoxgloveError, match=f"cannot listen on 127.0.0.1:{first.port}"),
    ):
        FoxgloveServer(port=first.port).start()


def test_a_replay_serves_the_run_channels(run_dir):
    run = read_run_data(run_dir)
    topics = ["/tf", "/tasks/value", "/phases", "/scene"]
    with FoxgloveServer(port=0) as server:
        client = Client(server.url, topics)
        client.start()
        rows = serve_recorded_run(server, run, Pacer(5.0), wait=30.0)
        client.publisher_done.set()
        client.join(DEADLINE)
    assert client.error is None
    assert rows == len(run.t)
    times = [round(t * 1e9) for t in run.t]
    assert [log_time for log_time, _ in client.received["/tf"]] == times
    assert [log_time for log_time, _ in client.received["/tasks/value"]] == times
    values = client.decoded("/tasks/value")
    for task_id in run.task_ids():
        assert [v[task_id] for v in values] == run.columns[f"x.{task_id}"].tolist()
    entered = [p["name"] for p in run.summary["phases"] if p["entered_at"] is not None]
    assert [log.message.split()[1] for log in client.decoded("/phases")] == entered
    assert len(client.received["/scene"]) >= 1
    robot = robot_from_description(run.scene["robot"])
    for row, message in enumerate(client.decoded("/tf")):
        q = [run.columns[name][row] for name in run.joint_names()]
        pose = [run.columns[name][row] for name in POSE_NAMES]
        wTt, root = pose_in_root(message, "tool")
        assert root == "world"
        assert np.max(np.abs(wTt - robot.wTt(q, pose))) < 1e-9


def _live_run(overrides: list[str], topics: list[str], pacer: Pacer | None = None):
    """A live ex3 run served to a client subscribed to ``topics``: (result, link, client)."""
    mission = api.load(REPO / "missions" / "ex3.yaml", overrides)
    with FoxgloveServer(port=0) as server:
        link = FoxgloveLink.for_plan(server, api.compile(mission), pacer)
        client = Client(server.url, topics)
        client.start()
        assert server.wait_for_client(30.0)
        result = api.run(mission, link=link)
        link.close()
        client.publisher_done.set()
        client.join(DEADLINE)
    assert client.error is None
    return result, link, client


def test_a_live_run_serves_every_step():
    topics = ["/tf", "/phases", "/tool/pose", "/tasks/value", "/tasks/activation"]
    result, link, client = _live_run(["simulation.duration=4"], topics, Pacer(4.0))
    steps = result.summary["steps"]
    assert link.steps == len(client.received["/tf"]) >= steps
    by_time = dict(zip((t for t, _ in client.received["/tf"]), client.decoded("/tf"), strict=True))
    assert list(by_time) == sorted(by_time)
    tool = np.column_stack([result.column(f"tool_{name}") for name in POSE_NAMES])
    for row, t in enumerate(result.column("t")):
        wTt, _ = pose_in_root(by_time[round(t * 1e9)], "tool")
        assert np.max(np.abs(wTt - rpy_matrix(tool[row, :3], tool[row, 3:]))) < 1e-9
    tool_poses = dict(zip((t for t, _ in client.received["/tool/pose"]), client.decoded("/tool/pose"), strict=True))
    last = tool_poses[round(result.column("t")[-1] * 1e9)]
    assert np.allclose([last[name] for name in POSE_NAMES], tool[-1], rtol=0, atol=1e-9)
    assert client.decoded("/phases")[0].message.split()[1] == result.phase_names[0]


def test_a_live_run_serves_each_logged_row_on_the_files_channels():
    # Logging every 5th step: the numeric channels carry the logged rows exactly, as the file does.
    topics = ["/tasks/value", "/tasks/activation", "/vehicle/velocity_command", "/arm/joint_states", "/tf"]
    result, link, client = _live_run(["simulation.duration=2", "simulation.log_every=5"], topics)
    times = [round(t * 1e9) for t in result.column("t")]
    assert link.rows == len(times) < link.steps
    for topic in ("/tasks/value", "/tasks/activation", "/vehicle/velocity_command"):
        assert [log_time for log_time, _ in client.received[topic]] == times, topic
    values, activations = client.decoded("/tasks/value"), client.decoded("/tasks/activation")
    for task_id in {name[2:] for name in result.columns if name.startswith("x.")}:
        field = task_id.replace(".", "_")
        assert [v[field] for v in values] == result.column(f"x.{task_id}").tolist()
        assert [a[field] for a in activations] == result.column(f"A.{task_id}").tolist()
    commands = client.decoded("/vehicle/velocity_command")
    assert [c["vx"] for c in commands] == result.column("vx").tolist()
    # Every step moves the robot; the logged ones carry the commanded joint rates too.
    assert len(client.received["/tf"]) == link.steps
    received, decoded = client.received["/arm/joint_states"], client.decoded("/arm/joint_states")
    rates = {t: m for (t, _), m in zip(received, decoded, strict=True)}
    for row, t in enumerate(times):
        assert [joint.velocity for joint in rates[t].joints] == [result.column(f"qdot{i + 1}")[row] for i in range(7)]
