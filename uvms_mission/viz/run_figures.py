"""The report's figures for one run: activations, vehicle pose, altitude, joints, tool, current.

Each figure is a function of :class:`RunData` returning a matplotlib ``Figure`` (or ``None`` when
the run has nothing to show, e.g. no tool task). Every axis has its quantity and unit; phases are
shaded and named; inequality thresholds and targets are drawn as dashed lines.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from uvms_mission.viz.matplotlib_backend import pyplot
from uvms_mission.viz.run_data import RunData

Figure = Any  # matplotlib.figure.Figure, imported lazily
FORMATS = ("png", "svg", "pdf")
PHASE_COLOURS = ("#f2f2f2", "#e0ecf8")


def _figure(rows: int, title: str, run: RunData, height: float = 2.2) -> tuple[Figure, list[Any]]:
    plt = pyplot()
    figure, axes = plt.subplots(rows, 1, sharex=True, figsize=(9, 1.2 + height * rows), squeeze=False)
    figure.suptitle(f"{run.mission}: {title}")
    axes_list = list(axes[:, 0])
    axes_list[-1].set_xlabel("time [s]")
    for axis in axes_list:
        _shade_phases(axis, run)
        axis.grid(True, alpha=0.3)
    return figure, axes_list


def _shade_phases(axis: Any, run: RunData) -> None:
    spans = run.phase_spans()
    for index, span in enumerate(spans):
        axis.axvspan(span.start, span.end, color=PHASE_COLOURS[index % 2], zorder=0, lw=0)
        if index:
            axis.axvline(span.start, color="0.4", lw=0.8, ls=":")
    axis.set_xlim(float(run.t[0]), float(run.t[-1]) if run.t[-1] > run.t[0] else float(run.t[0]) + 1.0)


def _label_phases(axis: Any, run: RunData) -> None:
    for span in run.phase_spans():
        axis.text(span.start, 1.01, f" {span.name}", transform=axis.get_xaxis_transform(), fontsize=8, va="bottom")


def _finish(figure: Figure, axes: list[Any], run: RunData) -> Figure:
    _label_phases(axes[0], run)
    for axis in axes:
        if axis.get_legend_handles_labels()[0]:
            axis.legend(loc="upper right", fontsize=7, ncol=3)
    figure.tight_layout()
    return figure


def activations(run: RunData) -> Figure | None:
    """Total activation (largest entry) of every task over time."""
    ids = run.task_ids()
    extra = ["tpik2.measured_velocity"] if run.has("A.tpik2.measured_velocity") else []
    figure, axes = _figure(1, "task activations", run, height=3.2)
    axis = axes[0]
    for task_id in ids + extra:
        axis.plot(run.t, run.columns[f"A.{task_id}"], label=task_id, lw=1.2)
    axis.set_ylabel("activation [-]")
    axis.set_ylim(-0.05, 1.1)
    return _finish(figure, axes, run)


def _target_line(axis: Any, value: float, label: str, colour: str = "k") -> None:
    axis.axhline(value, color=colour, ls="--", lw=1, label=label)


def vehicle_position(run: RunData) -> Figure | None:
    """Vehicle position in the world with the position targets."""
    figure, axes = _figure(3, "vehicle position", run)
    targets = [task for task in run.tasks_of_type("vehicle_position") if isinstance(task.get("target"), list)]
    for index, (axis, name) in enumerate(zip(axes, ("x", "y", "z"), strict=True)):
        axis.plot(run.t, run.columns[name], label=name, color=f"C{index}")
        for task in targets:
            _target_line(axis, task["target"][index], f"target ({task['id']})")
        axis.set_ylabel(f"{name} [m]")
    return _finish(figure, axes, run)


def vehicle_orientation(run: RunData) -> Figure | None:
    """Roll, pitch, yaw with the orientation targets, and the tilt with the horizontal-attitude bound."""
    figure, axes = _figure(4, "vehicle orientation", run)
    targets = [task for task in run.tasks_of_type("vehicle_orientation") if "target_rpy" in task]
    for index, (axis, name) in enumerate(zip(axes[:3], ("roll", "pitch", "yaw"), strict=True)):
        axis.plot(run.t, run.columns[name], label=name, color=f"C{index}")
        for task in targets:
            _target_line(axis, task["target_rpy"][index], f"target ({task['id']})")
        axis.set_ylabel(f"{name} [rad]")
    tilt = np.arccos(np.clip(np.cos(run.columns["roll"]) * np.cos(run.columns["pitch"]), -1.0, 1.0))
    axes[3].plot(run.t, tilt, label="tilt of z_v from vertical", color="C3")
    for task in run.tasks_of_type("horizontal_attitude"):
        if task.get("maximum") is not None:
            _target_line(axes[3], task["maximum"], f"maximum ({task['id']})", "r")
            _target_line(axes[3], task["maximum"] - task["buffer"], f"activation starts ({task['id']})", "0.5")
    axes[3].set_ylabel("tilt [rad]")
    return _finish(figure, axes, run)


def altitude(run: RunData) -> Figure | None:
    """Measured altitude with the minimum-altitude thresholds and the landing targets."""
    if not run.has("altitude") or np.all(np.isnan(run.columns["altitude"])):
        return None
    figure, axes = _figure(1, "altitude", run, height=3.0)
    axis = axes[0]
    axis.plot(run.t, run.columns["altitude"], label="altitude", color="C0")
    for task in run.tasks_of_type("minimum_altitude"):
        if task.get("minimum") is not None:
            _target_line(axis, task["minimum"], f"minimum ({task['id']})", "r")
            _target_line(axis, task["minimum"] + task["buffer"], f"minimum + buffer ({task['id']})", "0.5")
    for task in run.tasks_of_type("altitude"):
        _target_line(axis, task["target"], f"target ({task['id']})")
    axis.set_ylabel("altitude [m]")
    axis.set_ylim(bottom=0.0)
    return _finish(figure, axes, run)


def joints(run: RunData) -> Figure | None:
    """Arm joint positions with their limits, and the commanded joint velocities."""
    names = sorted((n for n in run.columns if n.startswith("q") and n[1:].isdigit()), key=lambda n: int(n[1:]))
    figure, axes = _figure(2, "arm joints", run, height=3.0)
    robot = run.scene.get("robot", {})
    for index, name in enumerate(names):
        colour = f"C{index % 10}"
        axes[0].plot(run.t, run.columns[name], label=name, color=colour)
        axes[1].plot(run.t, run.columns[f"qdot{name[1:]}"], label=f"qdot{name[1:]}", color=colour)
        if "joint_min" in robot:
            for bound in (robot["joint_min"][index], robot["joint_max"][index]):
                axes[0].axhline(bound, color=colour, ls="--", lw=0.8)
    axes[0].set_ylabel("joint position [rad]")
    axes[1].set_ylabel("joint velocity [rad/s]")
    if "joint_min" in robot:
        axes[0].plot([], [], color="k", ls="--", lw=0.8, label="limits (same colour)")
    return _finish(figure, axes, run)


def tool(run: RunData) -> Figure | None:
    """Tool position and orientation errors, and the tool position against its goal."""
    position_tasks = [t for t in run.task_ids() if run.task(t).get("type") == "tool_position"]
    orientation_tasks = [t for t in run.task_ids() if run.task(t).get("type") == "tool_orientation"]
    if not position_tasks and not orientation_tasks:
        return None
    figure, axes = _figure(3, "tool", run)
    for task_id in position_tasks:
        axes[0].plot(run.t, run.columns[f"x.{task_id}"], label=task_id)
    axes[0].set_ylabel("position error [m]")
    for task_id in orientation_tasks:
        axes[1].plot(run.t, run.columns[f"x.{task_id}"], label=task_id, color="C1")
    axes[1].set_ylabel("orientation error [rad]")
    for index, name in enumerate(("tool_x", "tool_y", "tool_z")):
        axes[2].plot(run.t, run.columns[name], label=name, color=f"C{index}")
        for task_id in position_tasks[:1]:
            goal = run.task(task_id).get("goal_position")
            if goal is not None:
                axes[2].axhline(goal[index], color=f"C{index}", ls="--", lw=1, label=f"goal {name[-1]}")
    axes[2].set_ylabel("tool position [m]")
    return _finish(figure, axes, run)


def disturbance(run: RunData) -> Figure | None:
    """The current acting on the vehicle and the measured (applied) vehicle velocity, in ``<v>``."""
    if not run.has("disturbance_vx"):
        return None
    figure, axes = _figure(2, "current and measured vehicle velocity", run)
    for index, name in enumerate(("vx", "vy", "vz", "wx", "wy", "wz")):
        style = "-" if index < 3 else ":"
        axes[0].plot(run.t, run.columns[f"disturbance_{name}"], style, label=f"current {name}", color=f"C{index}")
        axes[1].plot(run.t, run.columns[f"measured_{name}"], style, label=f"measured {name}", color=f"C{index}")
    axes[0].set_ylabel("current [m/s, rad/s]")
    axes[1].set_ylabel("measured velocity [m/s, rad/s]")
    return _finish(figure, axes, run)


RUN_FIGURES: dict[str, Callable[[RunData], Figure | None]] = {
    "activations": activations,
    "vehicle_position": vehicle_position,
    "vehicle_orientation": vehicle_orientation,
    "altitude": altitude,
    "joints": joints,
    "tool": tool,
    "disturbance": disturbance,
}


def run_figures(run: RunData) -> dict[str, Figure]:
    """Every figure that applies to the run, by name."""
    figures = {}
    for name, make in RUN_FIGURES.items():
        figure = make(run)
        if figure is not None:
            figures[name] = figure
    return figures


def save_figures(figures: dict[str, Figure], output: Path, fmt: str = "png") -> list[Path]:
    """Write each figure as ``output/<name>.<fmt>`` and close it."""
    plt = pyplot()
    output.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, figure in figures.items():
        path = output / f"{name}.{fmt}"
        staging = path.with_name(f".{path.name}.partial")
        figure.savefig(staging, format=fmt, dpi=110)
        staging.replace(path)
        plt.close(figure)
        paths.append(path)
    return paths
