"""Chosen ``results.csv`` columns of several runs overlaid, one figure per column (``uvms compare``).

Each run's legend label names what sets it apart: the overrides whose values differ between the
runs (``tasks.position.gain=0.05``), see :func:`run_labels`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import yaml

from uvms_mission.errors import InputError, Problem
from uvms_mission.runs.provenance import PROVENANCE_KEY
from uvms_mission.runs.reading import RunData
from uvms_mission.runs.results import MISSION_FILE
from uvms_mission.viz.matplotlib_backend import pyplot
from uvms_mission.viz.units import column_unit, labelled

Figure = Any  # matplotlib.figure.Figure, imported lazily
# Runs often coincide over a phase: a wide solid line under narrower dashed ones keeps each visible.
LINE_STYLES = (("-", 2.6), ("--", 1.6), (":", 1.6), ("-.", 1.2))


def _task_types(runs: Sequence[RunData]) -> dict[str, str]:
    return {task["id"]: task["type"] for run in runs for task in run.scene.get("tasks", [])}


_UNSET = object()  # a field the effective mission does not have


def _overrides(run: RunData) -> dict[str, str]:
    """The run's overrides as ``path -> value`` text, as given (the last of one path wins)."""
    given = run.summary.get(PROVENANCE_KEY, {}).get("overrides") or []
    pairs = (str(text).split("=", 1) for text in given if "=" in str(text))
    return {path.strip(): value.strip() for path, value in pairs}


def _effective_mission(run: RunData) -> Any:
    """The run's ``mission.yaml`` as data (None when absent or unreadable)."""
    try:
        return yaml.safe_load((run.path / MISSION_FILE).read_text(encoding="utf-8"))
    except (OSError, UnicodeError, yaml.YAMLError):
        return None


def _field(data: Any, path: str) -> Any:
    """The value at a dotted override path in mission data (``tasks.position.gain``, ``hierarchy.2``)."""
    for key in path.split("."):
        if isinstance(data, dict) and key in data:
            data = data[key]
        elif isinstance(data, list) and key.isdigit() and int(key) < len(data):
            data = data[int(key)]
        else:
            return _UNSET
    return data


def _value(text: str) -> Any:
    """An override's value as data, so that ``0.05`` and ``5e-2`` are one value."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def _text(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def run_labels(runs: Sequence[RunData]) -> list[str]:
    """A legend label per run: the overrides whose values differ between the runs.

    A run that does not override a path shows its effective value there (its ``mission.yaml``),
    or ``PATH unset``; when missions differ, the label starts with the mission's name. A run
    that nothing sets apart (no override differs), or whose label another run has too, is named
    by its folder (its path when folder names repeat).
    """
    overrides = [_overrides(run) for run in runs]
    paths = list(dict.fromkeys(path for given in overrides for path in given))
    missions: list[Any] = [None] * len(runs)
    parts: list[list[str]] = [[] for _ in runs]
    for path in paths:
        texts: list[str | None] = []
        values: list[Any] = []
        for index, (run, given) in enumerate(zip(runs, overrides, strict=True)):
            if path in given:
                texts.append(given[path])
                values.append(_value(given[path]))
                continue
            if missions[index] is None:
                missions[index] = _effective_mission(run)
            value = _field(missions[index], path)
            texts.append(None if value is _UNSET else _text(value))
            values.append(value)
        if any(value != values[0] for value in values[1:]):
            for part, text in zip(parts, texts, strict=True):
                part.append(f"{path} unset" if text is None else f"{path}={text}")
    if len({run.mission for run in runs}) > 1:
        parts = [[run.mission, *part] for run, part in zip(runs, parts, strict=True)]
    labels = [", ".join(part) for part in parts]
    names = [run.path.name for run in runs]
    folders = names if len(set(names)) == len(names) else [str(run.path) for run in runs]
    return [
        label if label and labels.count(label) == 1 else (f"{label} ({folder})" if label else folder)
        for label, folder in zip(labels, folders, strict=True)
    ]


def overlay_figures(
    runs: Sequence[RunData], columns: Sequence[str], labels: Sequence[str] | None = None
) -> dict[str, Figure]:
    """One figure per column: the column of every run against time, one line per run.

    Args:
        runs: the runs.
        columns: ``results.csv`` column names (``z``, ``x.alignment``, ``A.landing``).
        labels: a legend label per run (default :func:`run_labels`: the overrides that differ).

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
    labels = run_labels(runs) if labels is None else labels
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
