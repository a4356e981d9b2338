"""Figures of a study folder: the optimisation history, the metric against each parameter, the importances.

Drawn from ``trials.csv`` and ``study.json`` (no Optuna needed to look at a study).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from uvms_mission.errors import InputError, Problem
from uvms_mission.study.runner import SUMMARY_FILE, TRIALS_FILE
from uvms_mission.sweep.table import read_table_rows, typed_cell
from uvms_mission.viz.matplotlib_backend import pyplot

Figure = Any
MARKERS = {"ok": ("o", "C0", "feasible"), "infeasible": ("x", "C3", "violates the constraint")}


def read_study_folder(study_dir: Path) -> tuple[dict[str, Any], list[dict[str, str]]]:
    """``(study.json, trials.csv rows)`` of a study folder.

    Raises:
        InputError: not a study folder.
    """
    table, summary = study_dir / TRIALS_FILE, study_dir / SUMMARY_FILE
    if not table.is_file() or not summary.is_file():
        raise InputError(
            [Problem(str(study_dir), 0, 0, "", f"not a study directory (needs {TRIALS_FILE}, {SUMMARY_FILE})")]
        )
    _, rows = read_table_rows(table)
    return json.loads(summary.read_text(encoding="utf-8")), rows


def _value(text: str) -> float:
    value = typed_cell(text)
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else math.nan


def _history(summary: dict[str, Any], rows: list[dict[str, str]]) -> Figure:
    plt = pyplot()
    figure, axis = plt.subplots(figsize=(7, 4.5), layout="constrained")
    numbers = np.array([int(row["trial"]) for row in rows])
    values = np.array([_value(row["value"]) for row in rows])
    for status, (marker, colour, label) in MARKERS.items():
        chosen = np.array([row["status"] == status for row in rows])
        if chosen.any():
            axis.plot(numbers[chosen], values[chosen], marker, color=colour, label=label, alpha=0.8)
    feasible = np.array([row["status"] == "ok" for row in rows]) & np.isfinite(values)
    if feasible.any():
        better = np.fmin if summary["direction"] == "minimize" else np.fmax
        best = better.accumulate(np.where(feasible, values, np.nan))
        axis.step(numbers, best, where="post", color="C1", label="best so far")
    failed = [int(row["trial"]) for row in rows if row["status"] in ("failed", "interrupted")]
    for number in failed:
        axis.axvline(number, color="0.8", linewidth=0.8, zorder=0)
    axis.set_xlabel("trial")
    axis.set_ylabel(f"{summary['objective']} ({summary['direction']})")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize=8)
    extra = f"; {len(failed)} failed (grey lines)" if failed else ""
    figure.suptitle(f"study {summary['study']}: optimisation history{extra}")
    return figure


def _against_parameters(summary: dict[str, Any], rows: list[dict[str, str]], parameters: list[str]) -> Figure:
    plt = pyplot()
    figure, axes = plt.subplots(
        len(parameters), 1, figsize=(7, 1.5 + 2.8 * len(parameters)), squeeze=False, layout="constrained"
    )
    values = np.array([_value(row["value"]) for row in rows])
    best = (summary.get("best") or {}).get("trial")
    for axis, parameter in zip(axes[:, 0], parameters, strict=True):
        texts = [row[parameter] for row in rows]
        numbers = np.array([_value(text) for text in texts])
        labels = None
        if np.any(np.isnan(numbers) & np.array([text != "" for text in texts])):
            labels = list(dict.fromkeys(texts))
            numbers = np.array([labels.index(text) for text in texts], dtype=float)
        for status, (marker, colour, label) in MARKERS.items():
            chosen = np.array([row["status"] == status for row in rows])
            if chosen.any():
                axis.plot(numbers[chosen], values[chosen], marker, color=colour, label=label, alpha=0.8)
        if best is not None:
            at = [i for i, row in enumerate(rows) if int(row["trial"]) == best]
            axis.plot(numbers[at], values[at], "*", color="C1", markersize=14, label=f"best (trial {best})")
        finite = numbers[np.isfinite(numbers)]
        if labels is None and finite.size and np.all(finite > 0) and finite.max() >= 100 * finite.min():
            axis.set_xscale("log")
        if labels:
            axis.set_xticks(range(len(labels)), labels)
        axis.set_xlabel(parameter)
        axis.set_ylabel(summary["objective"])
        axis.grid(True, alpha=0.3)
    axes[0, 0].legend(loc="best", fontsize=8)
    figure.suptitle(f"study {summary['study']}: {summary['objective']} against each parameter")
    return figure


def _importance(summary: dict[str, Any]) -> Figure:
    plt = pyplot()
    importance = summary["importance"]
    names = sorted(importance, key=importance.get)
    figure, axis = plt.subplots(figsize=(7, 1.2 + 0.45 * len(names)), layout="constrained")
    axis.barh(names, [importance[name] for name in names], color="C0")
    axis.set_xlabel("importance (PED-ANOVA: how much the best trials' values of it stand out)")
    axis.set_xlim(0, 1)
    axis.grid(True, axis="x", alpha=0.3)
    figure.suptitle(f"study {summary['study']}: parameter importance")
    return figure


def study_figures(study_dir: Path) -> dict[str, Figure]:
    """The figures of a study folder by name: ``history``, ``parameters``, ``importance`` (with two or more trials).

    Raises:
        InputError: not a study folder.
        UvmsMissionError: matplotlib is missing.
    """
    summary, rows = read_study_folder(study_dir)
    header_end = list(rows[0]) if rows else []
    parameters = header_end[2 : header_end.index("value")] if "value" in header_end else []
    figures: dict[str, Figure] = {}
    if not rows:
        return figures
    figures["history"] = _history(summary, rows)
    if parameters:
        figures["parameters"] = _against_parameters(summary, rows, parameters)
    if summary.get("importance"):
        figures["importance"] = _importance(summary)
    return figures
