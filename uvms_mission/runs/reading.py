"""A run directory read back for drawing: columns, phases, summary and scene."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uvms_mission.runs.results import SCENE_FILE, read_json_object, read_run, run_folder_of


@dataclass(frozen=True)
class PhaseSpan:
    """A phase over time: ``[start, end)`` [s]."""

    name: str
    start: float
    end: float


@dataclass(frozen=True)
class RunData:
    """Everything drawn from one run directory.

    Attributes:
        path: the run folder read.
        columns: ``results.csv`` columns (empty cells are NaN).
        phases: the phase name of every row.
        summary: ``summary.json``.
        scene: ``scene.json`` (empty for a run written without it).
    """

    path: Path
    columns: dict[str, np.ndarray]
    phases: list[str]
    summary: dict[str, Any]
    scene: dict[str, Any]

    @property
    def mission(self) -> str:
        """The mission's name (the directory's name for a summary without one)."""
        return str(self.summary.get("mission", self.path.name))

    @property
    def t(self) -> np.ndarray:
        """Simulated time of every row [s]."""
        return self.columns["t"]

    def has(self, name: str) -> bool:
        """Whether ``results.csv`` has this column."""
        return name in self.columns

    def joint_names(self) -> list[str]:
        """The joint columns ``q1``, ``q2``... in joint order."""
        return sorted((n for n in self.columns if n.startswith("q") and n[1:].isdigit()), key=lambda n: int(n[1:]))

    def task_ids(self) -> list[str]:
        """Task ids, in hierarchy order."""
        return [name[2:] for name in self.columns if name.startswith("A.") and not name.startswith("A.tpik2")]

    def task(self, task_id: str) -> dict[str, Any]:
        """The scene entry of a task (bounds, targets); empty when unknown."""
        return next((task for task in self.scene.get("tasks", []) if task["id"] == task_id), {})

    def tasks_of_type(self, task_type: str) -> list[dict[str, Any]]:
        """Scene entries of every task of one type."""
        return [task for task in self.scene.get("tasks", []) if task["type"] == task_type]

    def phase_spans(self) -> list[PhaseSpan]:
        """Each entered phase with its time span."""
        entered = [(p["name"], p["entered_at"]) for p in self.summary.get("phases", []) if p["entered_at"] is not None]
        end_time = float(self.summary.get("end_time", self.t[-1]))
        return [
            PhaseSpan(name, start, entered[index + 1][1] if index + 1 < len(entered) else end_time)
            for index, (name, start) in enumerate(entered)
        ]


def read_run_data(run_dir: str | Path) -> RunData:
    """Read a run folder for drawing: a run folder, or a mission's folder of runs (its latest run).

    Args:
        run_dir: a run folder, or ``runs/<mission>`` (see :func:`~uvms_mission.runs.results.run_folder_of`).

    Returns:
        The run; its ``path`` is the run folder read (``runs/ex3/20261214-203015`` for ``runs/ex3``).

    Raises:
        InputError: neither a run folder nor a mission's folder of runs (one line: what it is instead).
    """
    path = run_folder_of(run_dir)
    columns, phases, summary = read_run(path)
    scene_path = path / SCENE_FILE
    scene = read_json_object(scene_path) if scene_path.is_file() else {}
    return RunData(path, columns, phases, summary, scene)
