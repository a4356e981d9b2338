"""The report's figures for one run: activations, vehicle pose, altitude, joints, tool, current.

Each figure is a function of :class:`RunData` returning a matplotlib ``Figure`` (or ``None`` when
the run has nothing to show, e.g. no tool task). Every axis has its quantity and unit; phases are
shaded and named; inequality thresholds and targets are drawn as dashed lines.

What keeps them readable at the scale that matters:

- error norms spanning two decades or more are drawn on a log scale (a 1 cm tool error is not
  flattened under a 6 m approach);
- each coordinate has its own axis, against its own goal;
- legends sit to the right of the axes, never over the data;
- curves that are identical over the whole run are drawn once and named together
  (``alignment = landing``); the others get decreasing widths and different dash patterns, so
  that a curve lying under another for a while still shows;
- joints that do not move are grouped: one entry for all of them, and a motionless arm is one
  panel of positions within their limits instead of fourteen flat lines.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uvms_mission.base.files import written_whole
from uvms_mission.runs.folders import record_output
from uvms_mission.runs.reading import RunData
from uvms_mission.viz.matplotlib_backend import pyplot

Figure = Any  # matplotlib.figure.Figure, imported lazily
FORMATS = ("png", "svg", "pdf")
PHASE_COLOURS = ("#f2f2f2", "#e0ecf8")
FIGURE_WIDTH = 11.0  # [in] room for the legends right of the axes
LEGEND_WIDTH = 30  # characters a legend entry is wrapped at
FLAT_JOINT = 1e-9  # [rad] a joint whose range over the run is below this did not move
IDENTICAL = 1e-9  # relative tolerance under which two curves are the same curve
LOG_DECADES = 7  # a log error axis shows at most this many decades below its largest value
LOG_SPAN = 100.0  # errors whose largest and smallest positive values differ by this get a log axis
# Line styles of the distinct curves of one axis, in drawing order: the gaps let what is under show.
DASHES: tuple[Any, ...] = ("-", (0, (7, 2)), (0, (4, 2)), (0, (2, 2)), (0, (7, 2, 2, 2)), (0, (1, 1.5)))


def _figure(rows: int, title: str, run: RunData, height: float = 2.2) -> tuple[Figure, list[Any]]:
    plt = pyplot()
    figure, axes = plt.subplots(
        rows, 1, sharex=True, figsize=(FIGURE_WIDTH, 1.2 + height * rows), squeeze=False, layout="constrained"
    )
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


def _legend(axis: Any) -> None:
    """The axis' legend, right of the axis (outside the data area), if it has entries."""
    if axis.get_legend_handles_labels()[0]:
        axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8, frameon=False)


def _finish(figure: Figure, axes: list[Any], run: RunData) -> Figure:
    _label_phases(axes[0], run)
    for axis in axes:
        _legend(axis)
    return figure


def _wrapped(text: str) -> str:
    return textwrap.fill(text, LEGEND_WIDTH, break_on_hyphens=False, subsequent_indent="  ")


def _joined(names: list[str]) -> str:
    """One legend label for curves drawn as one: ``a = b``, ``current vx = vy`` for a shared prefix."""
    words = [name.split(" ", 1) for name in names]
    if len(names) > 1 and all(len(w) == 2 for w in words) and len({w[0] for w in words}) == 1:
        return f"{words[0][0]} " + " = ".join(w[1] for w in words)
    return " = ".join(names)


@dataclass
class _Curve:
    """Curves of one axis that are the same over the whole run, drawn once."""

    names: list[str]
    values: np.ndarray
    index: int  # position of the first curve among the axis' curves: its colour


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    finite = ~np.isnan(a)
    scale = max(1.0, float(np.max(np.abs(a[finite]), initial=0.0)))
    return bool(np.all(np.abs(a[finite] - b[finite]) <= IDENTICAL * scale))


def _group_identical(series: list[tuple[str, np.ndarray]]) -> list[_Curve]:
    curves: list[_Curve] = []
    for index, (name, values) in enumerate(series):
        twin = next((curve for curve in curves if _same(curve.values, values)), None)
        if twin is None:
            curves.append(_Curve([name], values, index))
        else:
            twin.names.append(name)
    return curves


def _plot_curves(
    axis: Any,
    t: np.ndarray,
    series: list[tuple[str, np.ndarray]],
    label: Callable[[_Curve], str] | None = None,
) -> list[_Curve]:
    """Draw the series, identical ones once under one label, so that partial overlaps show.

    Args:
        axis: where to draw.
        t: time of every row [s].
        series: ``(name, values)`` in legend order.
        label: the legend label of a group of identical curves (default ``a = b``).
    """
    curves = _group_identical(series)
    count = len(curves)
    for rank, curve in enumerate(curves):
        # Widest and solid first, drawn lowest; the later ones thinner and dashed on top: where two
        # curves coincide for a while, both colours stay visible.
        width = 1.2 + (1.2 * (count - 1 - rank) / (count - 1) if count > 1 else 0.3)
        text = label(curve) if label else _joined(curve.names)
        axis.plot(
            t,
            curve.values,
            label=_wrapped(text),
            color=f"C{curve.index % 10}",
            lw=width,
            ls=DASHES[rank % len(DASHES)],
            zorder=2 + rank,
        )
    return curves


def _activation_label(curve: _Curve) -> str:
    names = _joined(curve.names)
    if not np.any(np.nan_to_num(curve.values)):
        return f"{names} (never active)"
    return names


def activations(run: RunData) -> Figure | None:
    """Total activation (largest entry) of every task over time; identical activations named together."""
    ids = run.task_ids()
    extra = ["tpik2.measured_velocity"] if run.has("A.tpik2.measured_velocity") else []
    figure, axes = _figure(1, "task activations", run, height=3.2)
    axis = axes[0]
    series = [(task_id, run.columns[f"A.{task_id}"]) for task_id in ids + extra]
    _plot_curves(axis, run.t, series, label=_activation_label)
    axis.set_ylabel("activation [-]")
    axis.set_ylim(-0.05, 1.1)
    return _finish(figure, axes, run)


def _target_line(axis: Any, value: float, label: str, colour: str = "k") -> None:
    axis.axhline(value, color=colour, ls="--", lw=1, label=_wrapped(label))


def vehicle_position(run: RunData) -> Figure | None:
    """Vehicle position in the world with the position targets, one axis per coordinate."""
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


def _joint_range(names: list[str]) -> str:
    """``q1-q7`` for three or more consecutive joints, ``q2, q5`` otherwise."""
    numbers = [int(name[1:]) for name in names]
    if len(numbers) > 2 and numbers == list(range(numbers[0], numbers[-1] + 1)):
        return f"q{numbers[0]}-q{numbers[-1]}"
    return ", ".join(names)


def _motionless_arm(run: RunData, names: list[str]) -> Figure:
    """One panel for an arm that never moves: each joint's constant position within its limits."""
    plt = pyplot()
    robot = run.scene.get("robot", {})
    figure, axis = plt.subplots(figsize=(FIGURE_WIDTH, 1.4 + 0.38 * len(names)), layout="constrained")
    figure.suptitle(f"{run.mission}: arm joints ({_joint_range(names)} constant: the arm does not move)")
    rows = np.arange(len(names))
    values = np.array([run.columns[name][0] for name in names])
    if "joint_min" in robot:
        low, high = np.array(robot["joint_min"][: len(names)]), np.array(robot["joint_max"][: len(names)])
        axis.barh(rows, high - low, left=low, height=0.5, color="0.88", edgecolor="0.6", label="joint range (limits)")
    axis.plot(values, rows, "o", color="C0", label=_wrapped(f"{_joint_range(names)} (constant over the run)"))
    for row, value in zip(rows, values, strict=True):
        axis.annotate(f"{value:.3f}", (value, row), xytext=(6, 4), textcoords="offset points", fontsize=8)
    axis.set_yticks(rows, names)
    axis.invert_yaxis()
    axis.set_ylabel("joint")
    axis.set_xlabel("joint position [rad]")
    axis.grid(True, axis="x", alpha=0.3)
    _legend(axis)
    return figure


def joints(run: RunData) -> Figure | None:
    """Arm joint positions with their limits, and the commanded joint velocities.

    Joints that never move are one legend entry ("q2, q4 constant"); an arm where no joint moves
    is one panel of positions within their limits.
    """
    names = run.joint_names()
    if not names:
        return None
    moving = [name for name in names if np.ptp(run.columns[name]) > FLAT_JOINT]
    if not moving:
        return _motionless_arm(run, names)
    still = [name for name in names if name not in moving]
    figure, axes = _figure(2, "arm joints", run, height=3.0)
    robot = run.scene.get("robot", {})
    for index, name in enumerate(names):
        if name not in moving:
            continue
        colour = f"C{index % 10}"
        axes[0].plot(run.t, run.columns[name], label=name, color=colour)
        axes[1].plot(run.t, run.columns[f"qdot{name[1:]}"], label=f"qdot{name[1:]}", color=colour)
        if "joint_min" in robot:
            for bound in (robot["joint_min"][index], robot["joint_max"][index]):
                axes[0].axhline(bound, color=colour, ls="--", lw=0.8)
    if still:
        constants = [run.columns[name][0] for name in still]
        axes[0].hlines(constants, run.t[0], run.t[-1], colors="0.45", linestyles=":", lw=1.2)
        axes[0].plot([], [], color="0.45", ls=":", label=_wrapped(f"{_joint_range(still)} constant"))
        axes[1].plot([], [], color="0.45", ls=":", label=_wrapped(f"qdot of {_joint_range(still)}: 0"))
    axes[0].set_ylabel("joint position [rad]")
    axes[1].set_ylabel("joint velocity [rad/s]")
    if "joint_min" in robot:
        axes[0].plot([], [], color="k", ls="--", lw=0.8, label="limits (same colour)")
    return _finish(figure, axes, run)


def _error_axis(axis: Any, values: list[np.ndarray]) -> bool:
    """A log scale when the errors span decades (the approach and the last centimetres alike).

    Returns:
        Whether the axis is logarithmic (errors within two decades stay linear from 0).
    """
    positive = np.concatenate([v[np.isfinite(v) & (v > 0)] for v in values])
    if positive.size == 0 or positive.max() < LOG_SPAN * positive.min():
        axis.set_ylim(bottom=0.0)
        return False
    axis.set_yscale("log", nonpositive="clip")
    top = float(positive.max())
    bottom = max(float(positive.min()), top * 10.0**-LOG_DECADES)
    axis.set_ylim(bottom / 2.0, top * 2.0)
    return True


def _final(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(finite[-1]) if finite.size else float("nan")


def tool(run: RunData) -> Figure | None:
    """Tool position and orientation errors (log scale), and each tool coordinate against its goal."""
    position_tasks = [t for t in run.task_ids() if run.task(t).get("type") == "tool_position"]
    orientation_tasks = [t for t in run.task_ids() if run.task(t).get("type") == "tool_orientation"]
    if not position_tasks and not orientation_tasks:
        return None
    error_panels = [
        (tasks, quantity, unit, colour)
        for tasks, quantity, unit, colour in (
            (position_tasks, "position error", "m", 0),
            (orientation_tasks, "orientation error", "rad", 1),
        )
        if tasks
    ]
    goals = [
        (task_id, goal) for task_id in position_tasks if (goal := run.task(task_id).get("goal_position")) is not None
    ]
    figure, axes = _figure(len(error_panels) + 3, "tool", run, height=1.9)
    for axis, (tasks, quantity, unit, colour) in zip(axes, error_panels, strict=False):
        series = [(task_id, run.columns[f"x.{task_id}"]) for task_id in tasks]
        for offset, (task_id, values) in enumerate(series):
            axis.plot(
                run.t, values, color=f"C{colour + 2 * offset}", label=f"{task_id}\nfinal {_final(values):.3g} {unit}"
            )
        logarithmic = _error_axis(axis, [values for _, values in series])
        axis.set_ylabel(f"{quantity} [{unit}]" + ("\n(log scale)" if logarithmic else ""))
    for index, (axis, name) in enumerate(zip(axes[len(error_panels) :], ("x", "y", "z"), strict=True)):
        axis.plot(run.t, run.columns[f"tool_{name}"], label=f"tool {name}", color=f"C{index}")
        for task_id, goal in goals:
            _target_line(axis, goal[index], f"goal {name} ({task_id})")
        axis.set_ylabel(f"tool {name} [m]")
    return _finish(figure, axes, run)


def disturbance(run: RunData) -> Figure | None:
    """The current acting on the vehicle and the measured (applied) vehicle velocity, in ``<v>``."""
    if not run.has("disturbance_vx"):
        return None
    figure, axes = _figure(2, "current and measured vehicle velocity", run)
    for axis, kind, column in zip(axes, ("current", "measured"), ("disturbance", "measured"), strict=True):
        series = [(f"{kind} {name}", run.columns[f"{column}_{name}"]) for name in ("vx", "vy", "vz", "wx", "wy", "wz")]
        _plot_curves(axis, run.t, series)
    axes[0].set_ylabel("current [m/s, rad/s]")
    axes[1].set_ylabel("measured velocity [m/s, rad/s]")
    return _finish(figure, axes, run)


def plant_velocity(run: RunData) -> Figure | None:
    """The dynamic plant: the commanded body velocity (the kinematic layer's) against the actual one."""
    if not run.has("actual_vx"):
        return None
    figure, axes = _figure(2, "commanded and actual vehicle velocity (dynamic plant)", run)
    for axis, names, unit in zip(axes, (("vx", "vy", "vz"), ("wx", "wy", "wz")), ("m/s", "rad/s"), strict=True):
        for index, name in enumerate(names):
            colour = f"C{index}"
            axis.plot(run.t, run.columns[name], color=colour, linestyle="--", label=f"commanded {name}")
            axis.plot(run.t, run.columns[f"actual_{name}"], color=colour, label=f"actual {name}")
        axis.set_ylabel(f"body velocity [{unit}]")
        _legend(axis)
    return _finish(figure, axes, run)


def thrusters(run: RunData) -> Figure | None:
    """The dynamic plant's thrusters: each one's force, with the steps where one saturated marked."""
    names = [name for name in run.columns if name.startswith("thrust.")]
    if not names:
        return None
    figure, axes = _figure(2, "thrusters (dynamic plant)", run)
    for name in names:
        axes[0].plot(run.t, run.columns[name], label=name.removeprefix("thrust."))
    axes[0].set_ylabel("thrust [N]")
    _legend(axes[0])
    flags = [run.columns[name] for name in run.columns if name.startswith("saturated.")]
    saturated = np.sum(flags, axis=0) if flags else np.zeros_like(run.t)
    axes[1].step(run.t, saturated, where="post", color="C3")
    axes[1].set_ylabel("saturated thrusters")
    return _finish(figure, axes, run)


RUN_FIGURES: dict[str, Callable[[RunData], Figure | None]] = {
    "plant_velocity": plant_velocity,
    "thrusters": thrusters,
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
    """Write each figure as ``output/<name>.<fmt>`` and close it (``output`` is recorded in the run folder it is in)."""
    plt = pyplot()
    output.mkdir(parents=True, exist_ok=True)
    record_output(output)  # before the figures: a folder named in the manifest may be half full, never foreign
    paths = []
    for name, figure in figures.items():
        path = output / f"{name}.{fmt}"
        with written_whole(path) as staging:
            figure.savefig(staging, format=fmt, dpi=110)
        plt.close(figure)
        paths.append(path)
    return paths
