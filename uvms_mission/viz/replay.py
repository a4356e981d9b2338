"""A 3D replay of a run as one self-contained HTML file (no network at view time).

The page draws with the browser's 2D canvas and a small perspective projection written for it
(``assets/replay.js``): the seafloor surface, the rock or pipe, the vehicle as a box with its
frame, the arm as its chain of links, the targets and the trajectory so far, world axes and a
scale bar, with play/pause, a time slider, the speed, the phase name and time, and a camera that
frames the trajectory on load or follows the vehicle. Under the 3D view a strip plots every task's
control variable and activation over the run; its cursor is the slider's time and clicking it
seeks. Why not plotly's offline bundle or WebGL: the page stays small (about 260 KB for a minute
of mission instead of 4 MB of library), needs no GPU or WebGL (remote desktops, headless
browsers) and has no third-party code to keep in step.

Everything the page shows comes from the run directory: ``results.csv`` for the motion and the
task values, ``scene.json`` for the robot model (forward kinematics of the arm), the seafloor and
the targets.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from uvms_mission.base.files import write_text_atomic
from uvms_mission.errors import InputError, Problem
from uvms_mission.runs.folders import record_output
from uvms_mission.runs.reading import RunData
from uvms_mission.runs.scene import robot_from_description
from uvms_mission.viz.units import column_unit

ASSETS = Path(__file__).parent / "assets"
MAX_FRAMES = 600
VEHICLE_BOX = (1.6, 1.0, 0.7)  # [m] length, width, height drawn for the vehicle
STRIP_DIGITS = 4  # significant digits of the strip's task values (a few pixels high: plenty)


def _significant(values: np.ndarray) -> list[float | int | None]:
    """Values rounded to ``STRIP_DIGITS`` significant digits, integers as integers, NaN as null."""
    out: list[float | int | None] = []
    for value in values.tolist():
        if value != value:  # NaN: no value at this row (e.g. no altitude reading)
            out.append(None)
        elif value == int(value) and abs(value) < 1e15:
            out.append(int(value))
        else:
            out.append(float(f"{value:.{STRIP_DIGITS}g}"))
    return out


def _strip_tasks(run: RunData, rows: np.ndarray) -> list[dict[str, Any]]:
    """Each task's control variable and activation at the replay's frames, with the value's unit."""
    types = {task_id: run.task(task_id).get("type", "") for task_id in run.task_ids()}
    return [
        {
            "id": task_id,
            "unit": column_unit(f"x.{task_id}", types),
            "x": _significant(run.columns[f"x.{task_id}"][rows]),
            "A": _significant(run.columns[f"A.{task_id}"][rows]),
        }
        for task_id in run.task_ids()
        if run.has(f"x.{task_id}")
    ]


def _frame_rows(count: int) -> np.ndarray:
    if count <= MAX_FRAMES:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, MAX_FRAMES).round().astype(int))


def replay_data(run: RunData) -> dict[str, Any]:
    """The data the replay page animates, computed from the run (arm forward kinematics included).

    Raises:
        InputError: the run has no ``scene.json`` (written by ``uvms run`` and ``uvms sweep``).
    """
    if not run.scene:
        raise InputError([Problem(str(run.path), 0, 0, "", "no scene.json: re-run the mission with this version")])
    robot = robot_from_description(run.scene["robot"])
    rows = _frame_rows(run.t.size)
    pose_names = ("x", "y", "z", "roll", "pitch", "yaw")
    poses = np.column_stack([run.columns[name] for name in pose_names])[rows]
    joint_count = len(run.scene["robot"]["dh_d"])
    joints = np.zeros((run.t.size, joint_count))  # no columns for a robot without arm joints
    for i in range(joint_count):
        joints[:, i] = run.columns[f"q{i + 1}"]
    joints = joints[rows]
    arms = []
    for pose, q in zip(poses, joints, strict=True):
        wTb = robot.wTv(pose) @ robot.vTb
        origins = robot.arm_link_origins(q)
        arms.append((origins @ wTb[:3, :3].T + wTb[:3, 3]).round(3).tolist())  # [m] to the millimetre
    phase_names = [span["name"] for span in run.scene.get("phases", [])] or sorted(set(run.phases))
    targets = [
        {"label": f"vehicle target ({task['id']})", "position": task["target"]}
        for task in run.tasks_of_type("vehicle_position")
        if isinstance(task.get("target"), list)
    ]
    goals = [
        {"label": f"tool goal ({task['id']})", "position": task["goal_position"]}
        for task in run.tasks_of_type("tool_position")
    ]
    environment = run.scene["environment"]
    return {
        "title": run.mission,
        "phases": phase_names,
        "t": run.t[rows].round(4).tolist(),
        "phase": [phase_names.index(run.phases[i]) if run.phases[i] in phase_names else 0 for i in rows],
        "pose": poses.round(5).tolist(),
        "arm": arms,
        "seafloor": environment["seafloor"],
        "objects": environment["objects"],
        "targets": targets,
        "goals": goals,
        "tasks": _strip_tasks(run, rows),
        "box": list(VEHICLE_BOX),
        "end_time": run.summary.get("end_time", float(run.t[-1])),
        "completed": bool(run.summary.get("completed", False)),
    }


def replay_html(run: RunData) -> str:
    """The whole replay page: template, script and data in one string."""
    data = json.dumps(replay_data(run), separators=(",", ":"), allow_nan=False)
    template = (ASSETS / "replay.html").read_text(encoding="utf-8")
    script = (ASSETS / "replay.js").read_text(encoding="utf-8")
    return (
        template.replace("{{TITLE}}", html.escape(f"uvms replay: {run.mission}"))
        .replace("{{SCRIPT}}", script)
        # The data sits in a JSON script element; only "</" could end it early.
        .replace("{{DATA}}", data.replace("</", "<\\/"))
    )


def write_replay(run: RunData, output: Path) -> Path:
    """Write the replay page atomically (recorded in the run folder it is written into); returns its path."""
    path = write_text_atomic(output, replay_html(run))
    record_output(path)
    return path
