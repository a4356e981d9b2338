"""Figures of a sweep directory: each metric against each swept parameter, or a heat map for two."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from uvms_mission.errors import InputError, Problem
from uvms_mission.sweep.metrics import MACHINE_METRICS
from uvms_mission.sweep.runner import SWEEP_COPY, TABLE_FILE
from uvms_mission.viz.matplotlib_backend import pyplot
from uvms_mission.viz.units import labelled, metric_unit

Figure = Any
TRAILING_COLUMNS = ("error", "run_dir", "reused")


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
    with table.open(newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        header = reader.fieldnames or []
        rows = [row for row in reader if row["status"] == "ok"]
    metrics = [name for name in header if name not in ("index", "status", *parameters, *TRAILING_COLUMNS)]
    return parameters, metrics, rows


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


def sweep_figures(sweep_dir: Path) -> dict[str, Figure]:
    """One figure per numeric metric (the machine-dependent wall time included), by metric name."""
    plt = pyplot()
    parameters, metrics, rows = read_sweep_table(sweep_dir)
    figures: dict[str, Figure] = {}
    if not rows:
        return figures
    task_types = _task_types(sweep_dir, rows)
    grid = len(parameters) == 2
    for metric in metrics:
        label = labelled(metric, metric_unit(metric, task_types))
        values = np.array([_number(row[metric]) for row in rows])
        if np.all(np.isnan(values)):
            continue
        if grid:
            figure, axis = plt.subplots(figsize=(7, 5))
            x, x_labels = _axis_values(rows, parameters[0])
            y, y_labels = _axis_values(rows, parameters[1])
            xs, ys = np.unique(x), np.unique(y)
            cells = np.full((ys.size, xs.size), np.nan)
            for xv, yv, value in zip(x, y, values, strict=True):
                cells[np.searchsorted(ys, yv), np.searchsorted(xs, xv)] = value
            image = axis.imshow(cells, origin="lower", aspect="auto", cmap="viridis")
            for (j, i), value in np.ndenumerate(cells):
                if not math.isnan(value):
                    axis.text(i, j, f"{value:.3g}", ha="center", va="center", color="w", fontsize=8)
            axis.set_xticks(range(xs.size), [_short(x_labels[int(v)]) if x_labels else f"{v:g}" for v in xs])
            axis.set_yticks(range(ys.size), [_short(y_labels[int(v)]) if y_labels else f"{v:g}" for v in ys])
            axis.set_xlabel(parameters[0])
            axis.set_ylabel(parameters[1])
            figure.colorbar(image, ax=axis, label=label)
        else:
            figure, axes = plt.subplots(len(parameters), 1, figsize=(7, 1.5 + 2.8 * len(parameters)), squeeze=False)
            for axis, parameter in zip(axes[:, 0], parameters, strict=True):
                x, labels = _axis_values(rows, parameter)
                order = np.argsort(x, kind="stable")
                axis.plot(x[order], values[order], "o-" if len(parameters) == 1 else "o", label=metric)
                if labels:
                    axis.set_xticks(range(len(labels)), [_short(label) for label in labels])
                axis.set_xlabel(parameter)
                axis.set_ylabel(label)
                axis.grid(True, alpha=0.3)
                axis.legend(fontsize=8)
        name = sweep_dir.resolve().name
        figure.suptitle(f"sweep {name}: {metric}" + (" (depends on the machine)" if metric in MACHINE_METRICS else ""))
        figure.tight_layout()
        figures[metric.replace("/", "_").replace("@", "_at_").replace("+", "_plus_")] = figure
    return figures
