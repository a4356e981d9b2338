import csv
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import uvms_mission
from uvms_mission import api
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.runs.folders import NewRunFolder
from uvms_mission.runs.results import read_run as read_run_arrays
from uvms_mission.sweep import InProcessExecutor, load_sweep, run_sweep
from uvms_mission.viz import dataframes as frames

ASSETS = Path(__file__).parent / "assets"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("frames") / "run"
    api.run(ASSETS / "small.yaml", overrides=["simulation.duration=8"], output=out)
    return out


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("frames_sweep")
    with InProcessExecutor() as executor:
        report = run_sweep(load_sweep(ASSETS / "sweep_small.yaml"), out, executor)
    return out, report


def test_read_run_is_exported_at_the_top_level():
    assert uvms_mission.read_run is frames.read_run and uvms_mission.read_sweep is frames.read_sweep


def test_read_run_gives_the_results_indexed_by_time(run_dir):
    frame = uvms_mission.read_run(run_dir)
    columns, phases, summary = read_run_arrays(run_dir)
    assert frame.index.name == "t"
    np.testing.assert_array_equal(frame.index.to_numpy(), columns["t"])
    assert list(frame.columns) == ["phase", *(name for name in columns if name != "t")]
    for name in ("z", "x.position", "A.hold", "qdot7"):
        np.testing.assert_array_equal(frame[name].to_numpy(), columns[name])  # every digit kept
    assert isinstance(frame["phase"].dtype, pd.CategoricalDtype)
    assert list(frame["phase"].cat.categories) == ["go", "stop"] and list(frame["phase"]) == phases
    assert frame.attrs["summary"] == summary
    assert frame.attrs["scene"] == json.loads((run_dir / "scene.json").read_text())
    last = frame["x.position"].groupby(frame["phase"], observed=True).last()
    assert last["stop"] == pytest.approx(summary["final"]["position"])


def test_read_run_of_a_folder_without_a_run(tmp_path):
    with pytest.raises(InputError, match="no such run directory"):
        uvms_mission.read_run(tmp_path / "nowhere")
    with pytest.raises(InputError, match="an empty folder; expected a run folder"):
        uvms_mission.read_run(tmp_path)


def test_read_run_of_a_missions_folder_of_runs_reads_its_latest(tmp_path, monkeypatch):
    # The documented example: uvms_mission.read_run("runs/ex3") after `uvms run missions/ex3.yaml`.
    monkeypatch.chdir(tmp_path)
    older = api.run(ASSETS / "small.yaml", overrides=["simulation.duration=1"], output=NewRunFolder(Path("runs/small")))
    newer = NewRunFolder(Path("runs/small"))
    api.run(ASSETS / "small.yaml", overrides=["simulation.duration=2"], output=newer)
    frame = uvms_mission.read_run("runs/small")
    assert frame.attrs["path"] == str(newer.path) and frame.index[-1] == pytest.approx(2.0, abs=0.02)
    assert older.summary["end_time"] < frame.attrs["summary"]["end_time"]


def test_read_sweep_gives_the_table_with_typed_columns(sweep_dir):
    out, report = sweep_dir
    frame = uvms_mission.read_sweep(out)
    with (out / "sweep.csv").open() as handle:
        table = list(csv.DictReader(handle))
    assert frame.index.name == "index" and list(frame.index) == [int(row["index"]) for row in table]
    assert list(frame.columns) == [name for name in table[0] if name != "index"]
    assert frame["completed"].dtype == bool and frame["reused"].dtype == bool
    for row in report.rows:
        assert frame.loc[row.index, "final.position"] == float(f"{row.metrics['final.position']:.10g}")
        assert frame.loc[row.index, "tasks.position.gain"] == row.parameters["tasks.position.gain"]
        assert json.loads(frame.loc[row.index, "tasks.position.target"]) == row.parameters["tasks.position.target"]
    assert (frame["error"] == "").all() and frame.attrs["sweep"]["name"] == "sweep_small"


def test_read_sweep_of_a_run_folder_is_refused(run_dir):
    with pytest.raises(InputError, match=r"not a sweep directory \(needs sweep.csv\)"):
        uvms_mission.read_sweep(run_dir)


def test_missing_pandas_says_what_to_install(run_dir, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(UvmsMissionError, match=r"pip install 'uvms-mission\[pandas\]'"):
        uvms_mission.read_run(run_dir)
