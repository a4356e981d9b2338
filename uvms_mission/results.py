"""Result files of a run: ``results.csv`` and ``summary.json``, written atomically, and read back.

A run directory is written under a temporary name next to its final place and renamed when
complete, so a directory named like a run is always a whole run; an existing run is replaced
only when asked (``force``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
import tempfile
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from uvms_mission.errors import InputError, OutputExistsError, Problem
from uvms_mission.mission.loader import LoadedMission
from uvms_mission.plan import Plan
from uvms_mission.provenance import PROVENANCE_KEY, provenance, utc_now
from uvms_mission.run_result import RunResult
from uvms_mission.scene import scene_description

RESULTS_FILE = "results.csv"
SUMMARY_FILE = "summary.json"
MISSION_FILE = "mission.yaml"
SCENE_FILE = "scene.json"


def _format(value: float) -> str:
    if math.isnan(value):
        return ""
    # 10 significant digits: exact enough for plots and metrics, stable byte for byte.
    return f"{value:.10g}"


def results_csv_text(result: RunResult) -> str:
    """The ``results.csv`` text of a run (empty cells for missing values, e.g. no altitude)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(result.columns)
    phase_column = result.columns.index("phase")
    for row in result.data:
        cells = [_format(float(value)) for value in row]
        cells[phase_column] = result.phase_names[int(row[phase_column])]
        writer.writerow(cells)
    return buffer.getvalue()


def write_text_atomic(path: Path, text: str) -> Path:
    """Write a text file under a temporary name and rename it: never a half-written file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = path.with_name(f".{path.name}.partial")
    staging.write_text(text, encoding="utf-8")
    os.replace(staging, path)
    return path


def check_writable(run_dir: Path, force: bool) -> None:
    """Refuse early to overwrite an existing, non-empty run directory.

    Raises:
        OutputExistsError: it exists and ``force`` is false.
    """
    if run_dir.exists() and (not run_dir.is_dir() or any(run_dir.iterdir())) and not force:
        raise OutputExistsError(f"{run_dir} already exists; choose another directory or pass --force to replace it")


def write_run(
    run_dir: Path,
    result: RunResult,
    mission_text: str | None = None,
    force: bool = False,
    extra: dict[str, Any] | None = None,
) -> Path:
    """Write a run directory atomically.

    Args:
        run_dir: where the run goes.
        result: the run.
        mission_text: the effective mission (copied as ``mission.yaml``), if given.
        force: replace an existing run directory.
        extra: more files to write, name -> text.

    Returns:
        ``run_dir``.

    Raises:
        OutputExistsError: ``run_dir`` exists and ``force`` is false.
    """
    run_dir = Path(run_dir)
    check_writable(run_dir, force)
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{run_dir.name}.partial-", dir=run_dir.parent))
    try:
        (staging / RESULTS_FILE).write_text(results_csv_text(result), encoding="utf-8")
        (staging / SUMMARY_FILE).write_text(
            json.dumps(result.summary, indent=2, allow_nan=False) + "\n", encoding="utf-8"
        )
        if mission_text is not None:
            (staging / MISSION_FILE).write_text(mission_text, encoding="utf-8")
        for name, text in (extra or {}).items():
            (staging / name).write_text(text, encoding="utf-8")
        os.chmod(staging, 0o755)
        if run_dir.exists():
            shutil.rmtree(run_dir) if run_dir.is_dir() else run_dir.unlink()
        os.replace(staging, run_dir)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return run_dir


def effective_mission_text(mission: LoadedMission) -> str:
    """The mission as validated (defaults filled in, overrides applied), as YAML."""
    data = mission.spec.model_dump(mode="json", by_alias=True)
    header = (
        f"# effective mission of {mission.path}"
        + (f" with overrides {list(mission.overrides)}" if mission.overrides else "")
        + "\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False)


def write_run_directory(
    run_dir: str | Path,
    plan: Plan,
    mission: LoadedMission,
    result: RunResult,
    force: bool = False,
    extra: dict[str, Any] | None = None,
    started_at: datetime | None = None,
) -> Path:
    """Write a run directory: results, summary (with its provenance), effective mission and scene, atomically.

    Args:
        run_dir: where the run goes.
        plan: the compiled mission.
        mission: the validated mission.
        result: the run.
        force: replace an existing run directory.
        extra: more files to write, name -> text.
        started_at: when the run started (default: now less the run's wall time, for runs that
            come back from a worker); ignored when the summary already has its provenance.

    Raises:
        OutputExistsError: ``run_dir`` exists and ``force`` is false.
    """
    if PROVENANCE_KEY not in result.summary:
        started_at = started_at or utc_now() - timedelta(seconds=round(result.summary.get("wall_time_s", 0.0)))
        result.summary[PROVENANCE_KEY] = provenance(mission, started_at)
    scene = json.dumps(scene_description(plan, result), allow_nan=False) + "\n"
    return write_run(
        Path(run_dir), result, effective_mission_text(mission), force=force, extra={SCENE_FILE: scene, **(extra or {})}
    )


def read_run(run_dir: str | Path) -> tuple[dict[str, np.ndarray], list[str], dict[str, Any]]:
    """Read a run directory back.

    Args:
        run_dir: a directory written by :func:`write_run`.

    Returns:
        ``(columns, phases, summary)``: every numeric column as an array (empty cells are NaN),
        the phase name of every row, and the summary.

    Raises:
        InputError: the directory holds no complete run.
    """
    run_dir = Path(run_dir)
    csv_path, summary_path = run_dir / RESULTS_FILE, run_dir / SUMMARY_FILE
    if not csv_path.is_file() or not summary_path.is_file():
        raise InputError(
            [Problem(str(run_dir), 0, 0, "", f"not a run directory (needs {RESULTS_FILE} and {SUMMARY_FILE})")]
        )
    with csv_path.open(newline="", encoding="utf-8") as handle:
        reader = csv.reader(handle)
        header = next(reader)
        rows = list(reader)
    phase_index = header.index("phase")
    phases = [row[phase_index] for row in rows]
    columns = {}
    for index, name in enumerate(header):
        if index != phase_index:
            columns[name] = np.array([float(row[index]) if row[index] != "" else math.nan for row in rows])
    return columns, phases, json.loads(summary_path.read_text(encoding="utf-8"))
