"""Chosen ``results.csv`` columns of several runs overlaid, one figure per column (``uvms compare``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from uvms_mission.errors import InputError, Problem
from uvms_mission.viz.matplotlib_backend import pyplot
from uvms_mission.viz.run_data import RunData
from uvms_mission.viz.units import column_unit, labelled

Figure = Any  # matplotlib.figure.Figure, imported lazily
# Runs often coincide over a phase: a wide solid line under narrower dashed ones keeps each visible.
LINE_STYLES = (("-", 2.6), ("--", 1.6), (":", 1.6), ("-.", 1.2))


def _task_types(runs: Sequence[RunData]) -> dict[str, str]:
    return {task["id"]: task["type"] for run in runs for task in run.scene.get("tasks", [])}


def overlay_figures(runs: Sequence[RunData], columns: Sequence[str], labels: Sequence[str]) -> dict[str, Figure]:
    """One figure per column: the column of every run against time, one line per run.

    Args:
        runs: the runs.
        columns: ``results.csv`` column names (``z``, ``x.alignment``, ``A.landing``).
        labels: a legend label per run.

    Returns:
        ``overlay_<column>`` -> figure. A run without the column is left out of its figure (and
        named in the title).

    Raises:
        InputError: a column no run has; the message lists the columns.
        UvmsMissionError: matplotlib is missing.
    """
    unknown = [name for name in columns if not any(run.has(name) for run in runs)]
    if unknown:
        known = dict.fromkeys(name for run in runs for name in run.columns if name != "t")
        raise InputError(
            [
                Problem("--columns", 0, 0, name, f"no run has this column; valid choices: {', '.join(known)}")
                for name in unknown
            ]
        )
    plt = pyplot()
    task_types = _task_types(runs)
    figures = {}
    for name in columns:
        figure, axis = plt.subplots(figsize=(9, 4))
        missing = [label for run, label in zip(runs, labels, strict=True) if not run.has(name)]
        for index, (run, label) in enumerate(zip(runs, labels, strict=True)):
            style, width = LINE_STYLES[index % len(LINE_STYLES)]
            if run.has(name):
                axis.plot(run.t, run.columns[name], style, lw=width, label=label)
        axis.set_title(name + (f" (not in {', '.join(missing)})" if missing else ""))
        axis.set_xlabel("time [s]")
        axis.set_ylabel(labelled(name, column_unit(name, task_types)))
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize="small")
        figure.tight_layout()
        figures[f"overlay_{name}"] = figure
    return figures
