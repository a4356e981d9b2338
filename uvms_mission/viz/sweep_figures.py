"""Figures of a sweep directory: each metric against each swept parameter, or a heat map for two.

Metrics equal at every point go into one table instead of flat lines. A sweep with a success
condition also gets the success rate against each parameter, binned, with Wilson intervals.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from uvms_mission.errors import InputError, Problem
from uvms_mission.sweep.intervals import DEFAULT_LEVEL, wilson_interval
from uvms_mission.sweep.metrics import MACHINE_METRICS
from uvms_mission.sweep.runner import SUCCESS_COLUMN, SUMMARY_FILE, SWEEP_COPY, TABLE_FILE
from uvms_mission.sweep.table import read_table_rows
from uvms_mission.viz.matplotlib_backend import pyplot
from uvms_mission.viz.run_figures import LOG_SPAN
from uvms_mission.viz.units import labelled, metric_unit

Figure = Any
TRAILING_COLUMNS = (SUCCESS_COLUMN, "error", "run_dir", "reused")
SUCCESS_FIGURE = "success_rate"
MAX_BINS = 8  # bins of a parameter's values in the success-rate figure
CONSTANT_FIGURE = "constant_metrics"  # the table of the metrics equal at every point
SAME_VALUE = 1e-9  # relative spread under which a metric is the same at every point (rounding)


def _number(text: str) -> float:
    if text in ("true", "false"):
        return 1.0 if text == "true" else 0.0
    try:
        return float(text)
    except ValueError:
        return math.nan


def read_sweep_table(sweep_dir: Path) -> tuple[list[str], list[str], list[dict[str, str]]]:
    """``(parameters, metrics, ok rows)`` of a sweep directory.

    Raises:
        InputError: not a sweep directory.
    """
    table, copy = sweep_dir / TABLE_FILE, sweep_dir / SWEEP_COPY
    if not table.is_file() or not copy.is_file():
        raise InputError(
            [Problem(str(sweep_dir), 0, 0, "", f"not a sweep directory (needs {TABLE_FILE}, {SWEEP_COPY})")]
        )
    parameters = list((yaml.safe_load(copy.read_text(encoding="utf-8")) or {}).get("parameters", {}))
    header, every = read_table_rows(table)
    rows = [row for row in every if row["status"] == "ok"]
    metrics = [name for name in header if name not in ("index", "status", *parameters, *TRAILING_COLUMNS)]
    return parameters, metrics, rows


def _bins(values: np.ndarray, labels: list[str] | None) -> tuple[list[np.ndarray], list[float], list[str]]:
    """Rows of each bin of a parameter, the bins' positions and tick labels.

    One bin per value when there are at most :data:`MAX_BINS` values (or they are names), else
    :data:`MAX_BINS` bins of (about) equal counts, at the mean value of their rows.
    """
    distinct = np.unique(values)
    if labels is not None or distinct.size <= MAX_BINS:
        members = [np.flatnonzero(values == value) for value in distinct]
        ticks = [_short(labels[int(value)]) if labels else f"{value:.3g}" for value in distinct]
        return members, [float(value) for value in distinct], ticks
    edges = np.quantile(values, np.linspace(0, 1, MAX_BINS + 1))
    bin_of = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, MAX_BINS - 1)
    members = [np.flatnonzero(bin_of == b) for b in range(MAX_BINS) if np.any(bin_of == b)]
    centres = [float(np.mean(values[member])) for member in members]
    return members, centres, [f"{centre:.3g}" for centre in centres]


def _success_figure(sweep_dir: Path, parameters: list[str], rows: list[dict[str, str]]) -> Figure:
    """The success rate against each parameter, binned, with the Wilson interval of each bin."""
    plt = pyplot()
    summary_path = sweep_dir / SUMMARY_FILE
    summary = json.loads(summary_path.read_text(encoding="utf-8")) if summary_path.is_file() else {}
    block = summary.get("success") or {}
    level = block.get("level", DEFAULT_LEVEL)
    succeeded = np.array([row[SUCCESS_COLUMN] == "true" for row in rows])
    figure, axes = plt.subplots(
        len(parameters), 1, figsize=(7, 1.5 + 2.8 * len(parameters)), squeeze=False, layout="constrained"
    )
    for axis, parameter in zip(axes[:, 0], parameters, strict=True):
        values, labels = _axis_values(rows, parameter)
        members, positions, ticks = _bins(values, labels)
        counts = [(int(succeeded[member].sum()), member.size) for member in members]
        rates = np.array([k / n for k, n in counts])
        intervals = np.array([wilson_interval(k, n, level) for k, n in counts])
        errors = np.vstack([rates - intervals[:, 0], intervals[:, 1] - rates])
        axis.errorbar(positions, rates, yerr=errors, fmt="o", capsize=4, color="C0")
        for position, rate, (k, n) in zip(positions, rates, counts, strict=True):
            axis.annotate(f"{k}/{n}", (position, rate), textcoords="offset points", xytext=(6, 4), fontsize=7)
        if labels is not None or len(positions) <= MAX_BINS:
            axis.set_xticks(positions, ticks)
        axis.set_ylim(-0.05, 1.05)
        axis.set_xlabel(parameter + ("" if labels is not None or len(np.unique(values)) <= MAX_BINS else " (binned)"))
        axis.set_ylabel("success rate")
        axis.grid(True, alpha=0.3)
    condition = block.get("condition", "")
    overall = f"{block['successes']}/{block['runs']}" if block.get("runs") else ""
    figure.suptitle(
        f"sweep {summary.get('sweep', sweep_dir.resolve().name)}: success rate {overall} "
        f"({100 * level:g} % Wilson intervals)\n{condition}",
        fontsize=10,
    )
    return figure


def _axis_values(rows: list[dict[str, str]], parameter: str) -> tuple[np.ndarray, list[str] | None]:
    """Numeric positions of a parameter's values, and tick labels when they are not numbers."""
    texts = [row[parameter] for row in rows]
    numbers = np.array([_number(text) for text in texts])
    if not np.any(np.isnan(numbers)):
        return numbers, None
    labels = list(dict.fromkeys(texts))
    return np.array([labels.index(text) for text in texts], dtype=float), labels


def _short(text: str) -> str:
    try:
        value = json.loads(text)
    except ValueError:
        return text
    return ", ".join(f"{v:g}" for v in value) if isinstance(value, list) else text


def _task_types(sweep_dir: Path, rows: list[dict[str, str]]) -> dict[str, str]:
    """Task id -> type, from the scene of the first finished run (for units)."""
    scene = sweep_dir / rows[0]["run_dir"] / "scene.json" if rows and rows[0]["run_dir"] else None
    if scene is None or not scene.is_file():
        return {}
    return {task["id"]: task["type"] for task in json.loads(scene.read_text(encoding="utf-8")).get("tasks", [])}


def _is_constant(rows: list[dict[str, str]], metric: str) -> bool:
    """The same text at every point, or numbers equal to a relative ``SAME_VALUE``."""
    if len(rows) < 2:
        return False
    texts = {row[metric] for row in rows}
    values = np.array([_number(text) for text in texts])
    if len(texts) == 1:
        return True
    return bool(np.all(np.isfinite(values)) and np.ptp(values) <= SAME_VALUE * np.max(np.abs(values)))


def _cell(rows: list[dict[str, str]], metric: str) -> str:
    text = rows[0][metric]
    values = np.array([_number(row[metric]) for row in rows])
    if text in ("true", "false") or np.any(np.isnan(values)):
        return text
    spread = float(np.ptp(values))
    return f"{values[0]:.4g}" + (f" (spread {spread:.1g})" if spread else "")


def _constant_table(name: str, metrics: list[str], rows: list[dict[str, str]], task_types: dict[str, str]) -> Figure:
    """The metrics that are the same at every point, as a table (a line at one value says nothing)."""
    plt = pyplot()
    figure, axis = plt.subplots(figsize=(7, 0.9 + 0.3 * len(metrics)), layout="constrained")
    axis.axis("off")
    cells = [
        [metric, _cell(rows, metric), "-" if rows[0][metric] in ("true", "false") else metric_unit(metric, task_types)]
        for metric in metrics
    ]
    table = axis.table(
        cellText=cells, colLabels=["metric", "value at every point", "unit"], loc="center", cellLoc="left"
    )
    table.auto_set_font_size(False)
    table.set_fontsize(9)
    table.scale(1.0, 1.25)
    figure.suptitle(f"sweep {name}: the same at all {len(rows)} points")
    return figure


def _spans_decades(values: np.ndarray) -> bool:
    """Positive values whose largest and smallest differ by two decades or more (drawn on a log scale)."""
    finite = values[np.isfinite(values)]
    return bool(finite.size and np.all(finite > 0) and finite.max() >= LOG_SPAN * finite.min())


def _heat_map(axis: Any, parameters: list[str], rows: list[dict[str, str]], values: np.ndarray) -> Any:
    from matplotlib.colors import LogNorm, Normalize

    x, x_labels = _axis_values(rows, parameters[0])
    y, y_labels = _axis_values(rows, parameters[1])
    xs, ys = np.unique(x), np.unique(y)
    cells = np.full((ys.size, xs.size), np.nan)
    for xv, yv, value in zip(x, y, values, strict=True):
        cells[np.searchsorted(ys, yv), np.searchsorted(xs, xv)] = value
    finite = cells[np.isfinite(cells)]
    norm = (
        LogNorm(finite.min(), finite.max())
        if _spans_decades(finite)
        else Normalize(finite.min(), finite.max() if finite.max() > finite.min() else finite.min() + 1.0)
    )
    image = axis.imshow(cells, origin="lower", aspect="auto", cmap="viridis", norm=norm)
    for (j, i), value in np.ndenumerate(cells):
        if not math.isnan(value):
            # Dark text on the bright end of viridis, light text on the dark end.
            colour = "k" if norm(value) > 0.6 else "w"
            axis.text(i, j, f"{value:.3g}", ha="center", va="center", color=colour, fontsize=8)
    axis.set_xticks(range(xs.size), [_short(x_labels[int(v)]) if x_labels else f"{v:g}" for v in xs])
    axis.set_yticks(range(ys.size), [_short(y_labels[int(v)]) if y_labels else f"{v:g}" for v in ys])
    axis.set_xlabel(parameters[0])
    axis.set_ylabel(parameters[1])
    return image


def sweep_figures(sweep_dir: Path) -> dict[str, Figure]:
    """One figure per numeric metric that varies (the machine-dependent wall time included), by metric name.

    A metric with the same value at every point (``completed`` when every run completed) is not a
    line at one value: those are one table, the figure ``constant_metrics``. A positive metric
    spanning two decades or more is drawn on a log scale (a log colour scale in a heat map).
    """
    plt = pyplot()
    parameters, metrics, rows = read_sweep_table(sweep_dir)
    figures: dict[str, Figure] = {}
    if not rows:
        return figures
    task_types = _task_types(sweep_dir, rows)
    name = sweep_dir.resolve().name
    grid = len(parameters) == 2
    constant = [metric for metric in metrics if _is_constant(rows, metric)]
    for metric in metrics:
        if metric in constant:
            continue
        label = labelled(metric, metric_unit(metric, task_types))
        values = np.array([_number(row[metric]) for row in rows])
        if np.all(np.isnan(values)):
            continue
        logarithmic = _spans_decades(values)
        if grid:
            figure, axis = plt.subplots(figsize=(7, 5), layout="constrained")
            image = _heat_map(axis, parameters, rows, values)
            figure.colorbar(image, ax=axis, label=label + (" (log scale)" if logarithmic else ""))
        else:
            figure, axes = plt.subplots(
                len(parameters), 1, figsize=(7, 1.5 + 2.8 * len(parameters)), squeeze=False, layout="constrained"
            )
            for axis, parameter in zip(axes[:, 0], parameters, strict=True):
                x, labels = _axis_values(rows, parameter)
                order = np.argsort(x, kind="stable")
                axis.plot(x[order], values[order], "o-" if len(parameters) == 1 else "o")
                if labels:
                    axis.set_xticks(range(len(labels)), [_short(label) for label in labels])
                if logarithmic:
                    axis.set_yscale("log")
                if all(row[metric] in ("true", "false") for row in rows):
                    axis.set_yticks([0, 1], ["false", "true"])
                axis.set_xlabel(parameter)
                axis.set_ylabel(label)
                axis.grid(True, alpha=0.3)
        figure.suptitle(f"sweep {name}: {metric}" + (" (depends on the machine)" if metric in MACHINE_METRICS else ""))
        figures[metric.replace("/", "_").replace("@", "_at_").replace("+", "_plus_")] = figure
    if constant:
        figures[CONSTANT_FIGURE] = _constant_table(name, constant, rows, task_types)
    header, every = read_table_rows(sweep_dir / TABLE_FILE)
    if SUCCESS_COLUMN in header and every:
        figures[SUCCESS_FIGURE] = _success_figure(sweep_dir, parameters, every)
    return figures
