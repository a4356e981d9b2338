"""The MCAP file of a run, read back with the ``mcap`` library's reader (a client nobody here wrote)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from typer.testing import CliRunner

from tests.foxglove_decoding import message_class, pose_in_root, rpy_matrix, stamp_ns
from uvms_mission import api
from uvms_mission.cli import app
from uvms_mission.export import export_run, run_mcap_files
from uvms_mission.export import mcap_file as mcap_module
from uvms_mission.runs.folders import NewRunFolder, read_manifest
from uvms_mission.runs.results import MCAP_FILE
from uvms_mission.runs.scene import robot_from_description
from uvms_mission.simulation.run_result import POSE_NAMES

REPO = Path(__file__).parent.parent
# A site with altitude; parallel TPIKs in a current; the same on the dynamic plant (thrusters).
RUNS = {
    "ex3": ("ex3.yaml", ()),
    "ex6": ("ex6.yaml", ("simulation.duration=6",)),
    "ex6_dynamic": ("variants/ex6_dynamic.yaml", ("simulation.duration=3",)),
}

FOXGLOVE_SCHEMAS = {
    "/tf": "foxglove.FrameTransforms",
    "/scene": "foxglove.SceneUpdate",
    "/phases": "foxglove.Log",
    "/arm/joint_states": "foxglove.JointStates",
    "/altitude_ray": "foxglove.SceneUpdate",
}
NUMERIC_SCHEMAS = {
    "/vehicle/pose": "uvms_mission.VehiclePose",
    "/tool/pose": "uvms_mission.ToolPose",
    "/vehicle/velocity_command": "uvms_mission.VehicleVelocity",
    "/vehicle/measured_velocity": "uvms_mission.VehicleVelocity",
    "/vehicle/disturbance": "uvms_mission.VehicleVelocity",
    "/arm/joint_rate_command": "uvms_mission.JointRates",
    "/vehicle/altitude": "uvms_mission.Altitude",
    "/control/velocity_scale": "uvms_mission.VelocityScale",
    "/tasks/value": "uvms_mission.TaskValues",
    "/tasks/activation": "uvms_mission.TaskActivations",
    "/vehicle/actual_velocity": "uvms_mission.VehicleVelocity",
    "/vehicle/velocity_error": "uvms_mission.VehicleVelocity",
    "/thrusters/force": "uvms_mission.ThrusterForces",
    "/thrusters/wrench": "uvms_mission.Wrench",
    "/thrusters/saturated": "uvms_mission.ThrusterSaturation",
}
PLANT_TOPICS = {  # topic -> the columns' prefix
    "/vehicle/actual_velocity": "actual_",
    "/vehicle/velocity_error": "velocity_error_",
    "/thrusters/force": "thrust.",
    "/thrusters/wrench": "wrench_",
    "/thrusters/saturated": "saturated.",
}


class Recording:
    """An MCAP file read back whole: channels, schemas, messages per topic (in file order), metadata."""

    def __init__(self, path: Path) -> None:
        with path.open("rb") as handle:
            reader = make_reader(handle)
            self.summary = reader.get_summary()
            self.messages: dict[str, list] = {}
            self.order: list[int] = []
            self.schemas = {}
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                self.messages.setdefault(channel.topic, []).append(message)
                self.schemas[channel.topic] = (schema, channel)
                self.order.append(message.log_time)
            self.metadata = {record.name: dict(record.metadata) for record in reader.iter_metadata()}

    def decoded(self, topic: str) -> list:
        schema, channel = self.schemas[topic]
        if channel.message_encoding == "json":
            return [json.loads(message.data) for message in self.messages[topic]]
        cls = message_class(schema.name, schema.data)
        return [cls.FromString(message.data) for message in self.messages[topic]]


@pytest.fixture(scope="module", params=sorted(RUNS))
def written(request, tmp_path_factory):
    """A run written with its MCAP file (``uvms run --mcap``'s path), and the run as simulated."""
    name = request.param
    run_dir = tmp_path_factory.mktemp(name) / "run"
    path, overrides = RUNS[name]
    result = api.run(REPO / "missions" / path, overrides, output=run_dir, more_files=run_mcap_files)
    return name, run_dir, result, Recording(run_dir / MCAP_FILE)


def _row_times(result) -> list[int]:
    return [round(t * 1e9) for t in result.column("t")]


def test_every_channel_has_the_schema_named(written):
    _, _, result, recording = written
    import foxglove.messages

    for topic, (schema, channel) in recording.schemas.items():
        if topic in FOXGLOVE_SCHEMAS:
            assert schema.name == FOXGLOVE_SCHEMAS[topic]
            assert (schema.encoding, channel.message_encoding) == ("protobuf", "protobuf")
            # Foxglove's own definition of the type, as its SDK ships it.
            expected = getattr(foxglove.messages, schema.name.removeprefix("foxglove.")).get_schema()
            assert schema.data == expected.data
        else:
            assert schema.name == NUMERIC_SCHEMAS[topic], topic
            assert (schema.encoding, channel.message_encoding) == ("jsonschema", "json")
            properties = json.loads(schema.data)["properties"]
            assert all(message.keys() == properties.keys() for message in recording.decoded(topic))
    expected_topics = {"/tf", "/scene", "/phases", "/arm/joint_states", "/tasks/value", "/tasks/activation"}
    assert expected_topics <= recording.schemas.keys()
    has_current = "disturbance_vx" in result.columns
    assert ("/vehicle/disturbance" in recording.schemas) == has_current
    assert ("/vehicle/measured_velocity" in recording.schemas) == has_current
    dynamic = "actual_vx" in result.columns
    assert all((topic in recording.schemas) == dynamic for topic in PLANT_TOPICS)


def test_message_counts_match_the_logged_rows(written):
    _, _, result, recording = written
    rows = len(result.data)
    entered = [p for p in result.summary["phases"] if p["entered_at"] is not None]
    assert {chunk.compression for chunk in recording.summary.chunk_indexes} == {"lz4"}
    counts = recording.summary.statistics.channel_message_counts
    by_topic = {channel.topic: counts[channel_id] for channel_id, channel in recording.summary.channels.items()}
    for topic, count in by_topic.items():
        assert len(recording.messages[topic]) == count
        if topic == "/scene":
            assert count == 1
        elif topic == "/phases":
            assert count == len(entered) >= 1
        else:
            assert count == rows, topic


def test_the_chain_of_transforms_gives_the_logged_tool_pose(written):
    _, _, result, recording = written
    tool = np.column_stack([result.column(f"tool_{name}") for name in POSE_NAMES])
    pose = np.column_stack([result.column(name) for name in POSE_NAMES])
    transforms = recording.decoded("/tf")
    assert len(transforms) == len(tool)
    for row, message in enumerate(transforms):
        wTt, root = pose_in_root(message, "tool")
        assert root == "world"
        assert np.max(np.abs(wTt - rpy_matrix(tool[row, :3], tool[row, 3:]))) < 1e-9
        wTv, _ = pose_in_root(message, "vehicle")
        assert np.max(np.abs(wTv - rpy_matrix(pose[row, :3], pose[row, 3:]))) < 1e-9
        assert all(stamp_ns(t.timestamp) == recording.messages["/tf"][row].log_time for t in message.transforms)


def test_the_tree_names_every_arm_link_and_the_goals(written):
    name, _, result, recording = written
    frames = {t.child_frame_id: t.parent_frame_id for t in recording.decoded("/tf")[0].transforms}
    joints = len([c for c in result.columns if c.startswith("q") and c[1:].isdigit()])
    chain = ["world", "vehicle", "arm_base", *(f"arm_link_{i}" for i in range(1, joints + 1)), "tool"]
    assert [frames.get(child) for child in chain[1:]] == chain[:-1]
    goals = {child for child in frames if child.startswith(("goal/", "target/"))}
    scene = json.loads((written[1] / "scene.json").read_text())
    for task in scene["tasks"]:
        if "goal_position" in task:
            assert f"goal/{task['id']}" in goals
    if name == "ex6":
        assert goals  # the tool goal at the pipe


def test_time_stamps_are_simulated_time_and_monotone(written):
    _, _, result, recording = written
    assert recording.order == sorted(recording.order)
    for topic, messages in recording.messages.items():
        times = [m.log_time for m in messages]
        if topic not in ("/scene", "/phases"):
            assert times == _row_times(result), topic
    entered = [round(p["entered_at"] * 1e9) for p in result.summary["phases"] if p["entered_at"] is not None]
    assert [m.log_time for m in recording.messages["/phases"]] == entered


def test_numeric_topics_hold_the_logged_values(written):
    _, _, result, recording = written
    for topic, prefix in (("/tasks/value", "x."), ("/tasks/activation", "A.")):
        # Field names are the task ids (A.tpik2.measured_velocity: dots as _, since Plot paths split on dots).
        columns = {c[len(prefix) :].replace(".", "_"): c for c in result.columns if c.startswith(prefix)}
        for row, message in enumerate(recording.decoded(topic)):
            assert message.keys() == columns.keys()
            for field, value in message.items():
                expected = float(result.column(columns[field])[row])
                assert (value is None and math.isnan(expected)) or value == expected, (topic, field)
    commanded = recording.decoded("/vehicle/velocity_command")
    assert [m["vx"] for m in commanded] == result.column("vx").tolist()
    joints = recording.decoded("/arm/joint_states")
    assert [j.position for j in joints[-1].joints] == [
        float(result.column(f"q{i + 1}")[-1]) for i in range(len(joints[-1].joints))
    ]
    assert [j.velocity for j in joints[-1].joints] == [
        float(result.column(f"qdot{i + 1}")[-1]) for i in range(len(joints[-1].joints))
    ]


def test_plant_topics_hold_the_plant_columns(written):
    name, _, result, recording = written
    if name != "ex6_dynamic":
        pytest.skip("a kinematic plant has no thrusters")
    for topic, prefix in PLANT_TOPICS.items():
        columns = {c[len(prefix) :].replace(".", "_"): c for c in result.columns if c.startswith(prefix)}
        assert len(columns) >= 6, topic
        messages = recording.decoded(topic)
        assert len(messages) == len(result.data)
        for field, column in columns.items():
            assert [m[field] for m in messages] == result.column(column).tolist(), (topic, field)
    thrust = np.column_stack([result.column(c) for c in result.columns if c.startswith("thrust.")])
    assert np.max(np.abs(thrust)) > 0.0  # the thrusters work against the current


def test_phases_are_log_messages_at_their_entry(written):
    _, _, result, recording = written
    logs = recording.decoded("/phases")
    entered = [p for p in result.summary["phases"] if p["entered_at"] is not None]
    for log, phase in zip(logs, entered, strict=True):
        assert f"phase {phase['name']} (action {phase['action']})" in log.message
        assert stamp_ns(log.timestamp) == round(phase["entered_at"] * 1e9)


def test_the_scene_draws_the_site_and_the_altitude_ray(written):
    name, run_dir, result, recording = written
    (update,) = recording.decoded("/scene")
    entities = {entity.id: entity for entity in update.entities}
    scene = json.loads((run_dir / "scene.json").read_text())
    grid = scene["environment"]["seafloor"]
    floor = entities["seafloor"].triangles[0]
    assert len(floor.points) == len(grid["x"]) * len(grid["y"])
    assert len(floor.indices) == 6 * (len(grid["x"]) - 1) * (len(grid["y"]) - 1)
    assert max(p.z for p in floor.points) == pytest.approx(max(max(row) for row in grid["z"]))
    for obj in scene["environment"]["objects"]:
        assert f"object/{obj['name']}" in entities
    joints = len(scene["robot"]["dh_d"])
    assert {f"robot/link_{i}" for i in range(1, joints + 1)} | {"robot/vehicle", "robot/tool"} <= entities.keys()
    if name == "ex3":  # the robust robot has an altitude sensor
        rays = recording.decoded("/altitude_ray")
        roll, pitch, altitude = result.column("roll"), result.column("pitch"), result.column("altitude")
        for row in (0, len(rays) // 2, len(rays) - 1):
            (line,) = rays[row].entities[0].lines
            length = -line.points[1].z
            # The logged altitude is the vertical component of the ray along -z_v.
            assert length * math.cos(roll[row]) * math.cos(pitch[row]) == pytest.approx(altitude[row], abs=1e-12)


def test_metadata_hold_the_mission_overrides_and_provenance(written):
    name, run_dir, result, recording = written
    metadata = recording.metadata
    assert metadata["mission"]["name"] == result.summary["mission"]
    assert metadata["mission"]["effective_yaml"] == (run_dir / "mission.yaml").read_text()
    provenance = result.summary["provenance"]
    assert [metadata.get("overrides", {})[str(i)] for i in range(len(provenance["overrides"]))] == list(RUNS[name][1])
    assert metadata["provenance"]["mission_hash"] == provenance["mission_hash"]
    assert json.loads(metadata["summary"]["completed"]) == result.summary["completed"]


def test_export_of_a_run_folder_reads_the_csv(written, tmp_path):
    _, run_dir, _, _ = written
    output = export_run(run_dir, tmp_path / "out.mcap")
    assert output == tmp_path / "out.mcap"
    recording = Recording(output)
    scene = json.loads((run_dir / "scene.json").read_text())
    robot = robot_from_description(scene["robot"])
    csv = np.genfromtxt(run_dir / "results.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    for row, message in enumerate(recording.decoded("/tf")):
        q = [csv[f"q{i + 1}"][row] for i in range(robot.joint_count)]
        pose = [csv[name][row] for name in POSE_NAMES]
        wTt, _ = pose_in_root(message, "tool")
        # The same inputs through the robot model's own product: equal to rounding.
        assert np.max(np.abs(wTt - robot.wTt(q, pose))) < 1e-9
        # The CSV's tool pose has 10 significant digits: ~5e-9 m at 40 m from the origin.
        logged = rpy_matrix(
            [csv[f"tool_{n}"][row] for n in POSE_NAMES[:3]], [csv[f"tool_{n}"][row] for n in POSE_NAMES[3:]]
        )
        assert np.max(np.abs(wTt - logged)) < 1e-7


def test_a_failed_export_leaves_no_file(written, tmp_path, monkeypatch):
    _, run_dir, _, _ = written

    def broken(*args, **kwargs):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(mcap_module, "publish_run", broken)
    with pytest.raises(RuntimeError):
        export_run(run_dir, tmp_path / "out.mcap")
    assert list(tmp_path.iterdir()) == []


def test_cli_export_and_its_errors(written, tmp_path):
    _, run_dir, _, _ = written
    runner = CliRunner()
    result = runner.invoke(app, ["export", str(run_dir), "-o", str(tmp_path / "a.mcap")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "a.mcap").stat().st_size > 0
    result = runner.invoke(app, ["export", str(run_dir), "--format", "bag"])
    assert result.exit_code == 2
    assert "--format: unknown format 'bag'; valid choices: mcap" in result.output
    result = runner.invoke(app, ["export", str(tmp_path / "nothing")])
    assert result.exit_code == 2
    assert "no such run directory" in result.output
    assert "Traceback" not in result.output


def test_without_the_extra_the_commands_say_what_to_install(written, tmp_path, monkeypatch):
    _, run_dir, _, _ = written
    monkeypatch.setitem(sys.modules, "foxglove", None)  # import foxglove now raises ImportError
    runner = CliRunner()
    for args in (
        ["export", str(run_dir)],
        ["run", "ex3", "--mcap", "-o", str(tmp_path / "r"), "-q"],
        ["replay", str(run_dir), "--foxglove"],
        ["run", "ex3", "--foxglove", "-q", "-o", str(tmp_path / "r")],
    ):
        result = runner.invoke(app, args)
        assert result.exit_code == 1, (args, result.output)
        assert "pip install 'uvms-mission[foxglove]'" in result.output
        assert "Traceback" not in result.output
    assert not (tmp_path / "r").exists()


def test_a_run_folder_with_its_mcap_file_is_still_a_run_folder(tmp_path):
    folder = tmp_path / "run"
    short = ["simulation.duration=1"]
    api.run(REPO / "missions" / "ex3.yaml", short, output=folder, more_files=run_mcap_files)
    export_run(folder)  # replaced whole, in place
    assert MCAP_FILE in read_manifest(folder)
    api.run(REPO / "missions" / "ex3.yaml", short, output=folder, force=True)  # --force may replace it
    assert not (folder / MCAP_FILE).exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_export_of_a_missions_folder_of_runs_writes_into_its_latest_run(tmp_path):
    base = tmp_path / "runs" / "ex3"
    newest = NewRunFolder(base)
    api.run(REPO / "missions" / "ex3.yaml", ["simulation.duration=1"], output=NewRunFolder(base))
    api.run(REPO / "missions" / "ex3.yaml", ["simulation.duration=1"], output=newest)
    result = CliRunner().invoke(app, ["export", str(base)])
    assert result.exit_code == 0, result.output
    assert (newest.path / MCAP_FILE).is_file() and MCAP_FILE in read_manifest(newest.path)
    assert not (base / MCAP_FILE).exists() and str(newest.path / MCAP_FILE) in result.output


def test_a_sweep_with_mcap_writes_one_file_per_run(tmp_path):
    runner = CliRunner()
    folder = tmp_path / "sweep"
    args = ["sweep", str(REPO / "missions" / "ex3.yaml"), "--param", "tasks.alignment.gain=0.3,0.5"]
    args += ["--set", "simulation.duration=1", "-o", str(folder), "-w", "1", "-q", "--mcap"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    for point in ("0000", "0001"):
        run_dir = folder / "runs" / point
        recording = Recording(run_dir / MCAP_FILE)
        rows = len((run_dir / "results.csv").read_text().splitlines()) - 1
        assert len(recording.messages["/tf"]) == rows
        assert recording.metadata["overrides"] == {
            "0": "simulation.duration=1",
            "1": f"tasks.alignment.gain={0.3 if point == '0000' else 0.5}",
        }


def test_json_numbers_read_back_exactly_and_not_finite_as_null():
    from uvms_mission.export.channels import json_payloads

    values = [0.1, -0.0, 1e-5, 1e300, -5e-324, 2.0 / 3.0, math.nan, math.inf, -math.inf]
    payloads = json_payloads(["a", "b%s", "c.d"], [np.array(values), np.array(values[::-1]), np.zeros(len(values))])
    for row, payload in enumerate(payloads):
        message = json.loads(payload)
        assert list(message) == ["a", "b%s", "c.d"]
        for got, expected in ((message["a"], values[row]), (message["b%s"], values[::-1][row])):
            assert (got is None and not math.isfinite(expected)) or (
                got == expected and math.copysign(1, got) == math.copysign(1, expected)
            )


def test_the_robot_body_joins_each_frame_to_its_parent(written):
    _, _, _, recording = written
    (update,) = recording.decoded("/scene")
    entities = {entity.id: entity for entity in update.entities}
    transforms = recording.decoded("/tf")[len(recording.messages["/tf"]) // 2]
    parents = {t.child_frame_id: t.parent_frame_id for t in transforms.transforms}
    bodies = {"robot/mounting": "arm_base", "robot/tool": "tool"}
    bodies |= {name: f"arm_link_{name.rsplit('_', 1)[1]}" for name in entities if name.startswith("robot/link_")}
    for name, frame in bodies.items():
        (line,) = entities[name].lines
        assert entities[name].frame_id == frame and entities[name].frame_locked
        first, last = line.points[0], line.points[-1]
        frame_pose, _ = pose_in_root(transforms, frame)
        parent_pose, _ = pose_in_root(transforms, parents[frame])
        # Drawn in its own frame from its origin back to its parent's origin: whatever the joints.
        assert np.allclose(frame_pose @ [first.x, first.y, first.z, 1], frame_pose[:, 3], atol=1e-12)
        assert np.allclose(frame_pose @ [last.x, last.y, last.z, 1], parent_pose[:, 3], atol=1e-9)
