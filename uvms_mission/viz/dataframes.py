"""Runs and sweeps as pandas DataFrames (pandas is the ``pandas`` extra).

>>> import uvms_mission
>>> frame = uvms_mission.read_run("runs/ex3")                      # doctest: +SKIP
>>> frame["x.alignment"].groupby(frame["phase"], observed=True).last()  # doctest: +SKIP
>>> frame.attrs["summary"]["completed"]                             # doctest: +SKIP
>>> uvms_mission.read_sweep("runs/ex3_alignment_gain").sort_values("final.alignment")  # doctest: +SKIP
>>> uvms_mission.read_study("runs/ex3_tune").query("status == 'ok'")  # doctest: +SKIP
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from types import ModuleType
from typing import Any

import yaml

from uvms_mission.errors import InputError, Problem, UvmsMissionError
from uvms_mission.runs.reading import read_run_data
from uvms_mission.study.runner import STUDY_COPY, SUMMARY_FILE, TRIALS_FILE
from uvms_mission.sweep.runner import SWEEP_COPY, TABLE_FILE

TEXT_COLUMNS = ("status", "error", "run_dir")  # sweep.csv columns that stay text, empty or not
PANDAS_MISSING = "pandas is not installed; install the extra: pip install 'uvms-mission[pandas]'"


def _pandas() -> ModuleType:
    try:
        import pandas
    except ImportError:
        raise UvmsMissionError(PANDAS_MISSING) from None
    return pandas


def _read_table(pd: ModuleType, table: Path, index: str) -> Any:
    """A sweep or study table: numbers as numbers, ``true``/``false`` as booleans, text columns as text."""
    with table.open(newline="", encoding="utf-8") as handle:
        header = next(csv.reader(handle))
    # pandas 3 reads floats back exactly by default; pandas 2 needs to be asked.
    exact = {"float_precision": "round_trip"} if int(pd.__version__.split(".")[0]) < 3 else {}
    return pd.read_csv(
        table,
        index_col=index,
        true_values=["true"],
        false_values=["false"],
        keep_default_na=False,
        na_values={name: [""] for name in header if name not in TEXT_COLUMNS},
        dtype=dict.fromkeys(TEXT_COLUMNS, str),
        **exact,
    )


def read_run(run_dir: str | Path) -> Any:
    """A run folder's ``results.csv`` as a DataFrame.

    Args:
        run_dir: a folder written by ``uvms run`` (or a sweep point's), or a mission's folder of
            runs (``runs/ex3``, where ``uvms run`` writes without ``-o``): its latest run.

    Returns:
        A ``pandas.DataFrame`` indexed by time ``t`` [s], with ``phase`` as a categorical column
        (categories in mission order) and every other column as float (empty cells NaN);
        ``attrs`` holds ``summary`` (``summary.json``), ``scene`` (``scene.json``, empty when
        absent) and ``path``.

    Raises:
        InputError: neither a run folder nor a mission's folder of runs (saying what it is).
        UvmsMissionError: pandas is missing.
    """
    pd = _pandas()
    run = read_run_data(run_dir)
    columns = dict(run.columns)
    time = columns.pop("t")
    phase_names = [phase["name"] for phase in run.summary.get("phases", [])]
    phase_names += [name for name in dict.fromkeys(run.phases) if name not in phase_names]
    frame = pd.DataFrame(columns, index=pd.Index(time, name="t"))
    frame.insert(0, "phase", pd.Categorical(run.phases, categories=phase_names))
    frame.attrs = {"summary": run.summary, "scene": run.scene, "path": str(run.path)}
    return frame


def read_sweep(sweep_dir: str | Path) -> Any:
    """A sweep folder's ``sweep.csv`` as a DataFrame.

    Args:
        sweep_dir: a folder written by ``uvms sweep``.

    Returns:
        A ``pandas.DataFrame`` with one row per run, indexed by the point's ``index``, with the
        columns of ``sweep.csv`` (``status``, the parameters, the metrics, ``error``, ``run_dir``,
        ``reused``): numbers as numbers, ``true``/``false`` as booleans, missing values as NaN,
        vectors as their JSON text; ``attrs`` holds ``sweep`` (the sweep file as data) and ``path``.

    Raises:
        InputError: not a sweep folder.
        UvmsMissionError: pandas is missing.
    """
    pd = _pandas()
    path = Path(sweep_dir)
    table = path / TABLE_FILE
    if not table.is_file():
        raise InputError([Problem(str(path), 0, 0, "", f"not a sweep directory (needs {TABLE_FILE})")])
    frame = _read_table(pd, table, "index")
    frame = frame.sort_index()  # a sweep that was stopped lists its rows in the order they finished
    copy = path / SWEEP_COPY
    frame.attrs = {
        "sweep": yaml.safe_load(copy.read_text(encoding="utf-8")) if copy.is_file() else {},
        "path": str(path),
    }
    return frame


def read_study(study_dir: str | Path) -> Any:
    """A study folder's ``trials.csv`` as a DataFrame.

    Args:
        study_dir: a folder written by ``uvms tune``.

    Returns:
        A ``pandas.DataFrame`` with one row per trial, indexed by ``trial``: ``status`` (ok,
        infeasible, failed, interrupted), the parameters, ``value`` (the objective), the metrics,
        ``error`` and ``run_dir``; numbers as numbers, ``true``/``false`` as booleans, missing
        values as NaN; ``attrs`` holds ``study`` (``study.json``: the best trial and its
        command), ``file`` (the study file as data) and ``path``.

    Raises:
        InputError: not a study folder.
        UvmsMissionError: pandas is missing.
    """
    pd = _pandas()
    path = Path(study_dir)
    table, summary = path / TRIALS_FILE, path / SUMMARY_FILE
    if not table.is_file():
        raise InputError([Problem(str(path), 0, 0, "", f"not a study directory (needs {TRIALS_FILE})")])
    frame = _read_table(pd, table, "trial")
    copy = path / STUDY_COPY
    frame.attrs = {
        "study": json.loads(summary.read_text(encoding="utf-8")) if summary.is_file() else {},
        "file": yaml.safe_load(copy.read_text(encoding="utf-8")) if copy.is_file() else {},
        "path": str(path),
    }
    return frame
