import csv
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.errors import InputError, OutputExistsError, UvmsMissionError
from uvms_mission.formats.mission.compile import compile_mission
from uvms_mission.formats.mission.loader import load_mission
from uvms_mission.sweep import (
    DaskExecutor,
    InProcessExecutor,
    LocalPoolExecutor,
    SweepSpec,
    load_sweep,
    run_sweep,
)
from uvms_mission.sweep.metrics import MACHINE_METRICS, default_metric_names
from uvms_mission.sweep.points import expand

ASSETS = Path(__file__).parent / "assets"
REPO = Path(__file__).parent.parent
SMALL_SWEEP = ASSETS / "sweep_small.yaml"


def read_table(path: Path, drop=(*MACHINE_METRICS, "reused")) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return [{k: v for k, v in row.items() if k not in drop} for row in csv.DictReader(handle)]


def write_sweep(tmp_path: Path, text: str) -> Path:
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def pool_table(tmp_path_factory):
    output = tmp_path_factory.mktemp("pool")
    with LocalPoolExecutor(2) as executor:
        report = run_sweep(load_sweep(SMALL_SWEEP), output, executor)
    assert report.failed == 0
    return output


def test_grid_sweep_writes_one_row_and_one_run_directory_per_point(pool_table):
    rows = read_table(pool_table / "sweep.csv")
    assert [row["index"] for row in rows] == ["0", "1", "2", "3"]
    assert [row["tasks.position.gain"] for row in rows] == ["0.4", "0.4", "0.8", "0.8"]
    assert rows[1]["tasks.position.target"] == "[10.8, 36.0, -37.2]"
    assert all(row["status"] == "ok" and row["error"] == "" for row in rows)
    for row in rows:
        run_dir = pool_table / row["run_dir"]
        assert {p.name for p in run_dir.iterdir()} == {
            ".uvms-run",
            ".uvms-manifest",
            "results.csv",
            "summary.json",
            "mission.yaml",
            "scene.json",
            "point.json",
        }
    # The higher gain reaches the waypoint sooner.
    assert float(rows[2]["entered.stop"]) < float(rows[0]["entered.stop"])
    assert (pool_table / "sweep.yaml").read_text() == SMALL_SWEEP.read_text()


def test_dask_local_cluster_and_in_process_give_the_pool_table(pool_table, tmp_path):
    pytest.importorskip("dask.distributed")
    expected = read_table(pool_table / "sweep.csv")
    with DaskExecutor("local", 2) as executor:
        run_sweep(load_sweep(SMALL_SWEEP), tmp_path / "dask", executor)
        executor.shares_files = False  # as a remote cluster: the results come back, this process writes them
        run_sweep(load_sweep(SMALL_SWEEP), tmp_path / "remote", executor)
        resumed = run_sweep(load_sweep(SMALL_SWEEP), tmp_path / "remote", executor, resume=True)
    assert resumed.reused == 4
    assert read_table(tmp_path / "remote" / "sweep.csv") == expected
    with InProcessExecutor() as executor:
        run_sweep(load_sweep(SMALL_SWEEP), tmp_path / "serial", executor)
    assert read_table(tmp_path / "dask" / "sweep.csv") == expected
    assert read_table(tmp_path / "serial" / "sweep.csv") == expected
    for row in expected:
        assert (tmp_path / "dask" / row["run_dir"] / "results.csv").read_bytes() == (
            pool_table / row["run_dir"] / "results.csv"
        ).read_bytes()


def test_resume_reuses_finished_runs_and_recomputes_changed_ones(tmp_path):
    output = tmp_path / "sweep"
    sweep = load_sweep(SMALL_SWEEP)
    with InProcessExecutor() as executor:
        run_sweep(sweep, output, executor)
        first = read_table(output / "sweep.csv", drop=("reused",))
        stamps = {p: p.stat().st_mtime_ns for p in output.glob("runs/*/results.csv")}
        with pytest.raises(OutputExistsError):
            run_sweep(sweep, output, executor)
        again = run_sweep(sweep, output, executor, resume=True)
        assert again.reused == 4
        assert read_table(output / "sweep.csv", drop=("reused",)) == first
        assert {p: p.stat().st_mtime_ns for p in output.glob("runs/*/results.csv")} == stamps
        # A run whose mission changed (another fixed override) is recomputed.
        shorter = load_sweep(
            write_sweep(tmp_path, SMALL_SWEEP.read_text().replace("simulation.duration: 15", "simulation.duration: 5"))
        )
        changed = run_sweep(shorter, output, executor, resume=True)
    assert changed.reused == 0
    assert all(float(row.metrics["end_time"]) <= 5.0 for row in changed.rows)


class NotSharingExecutor(InProcessExecutor):
    """Runs in this process as a remote Dask cluster does: jobs without a run folder; records the points sent."""

    shares_files = False

    def __init__(self) -> None:
        super().__init__()
        self.sent: list[int] = []

    def run(self, function, jobs):
        def sent():
            for key, job in jobs:
                assert job.run_dir is None
                self.sent.append(key)
                yield key, job

        return super().run(function, sent())


def run_stamps(output: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in output.glob("runs/*/results.csv")}


def test_resume_on_workers_without_the_run_folders_sends_only_the_points_to_run(pool_table, tmp_path):
    # A remote cluster's workers cannot see the run folders: this process decides what to reuse.
    output = tmp_path / "sweep"
    sweep = load_sweep(SMALL_SWEEP)
    with NotSharingExecutor() as executor:
        run_sweep(sweep, output, executor)
        assert executor.sent == [0, 1, 2, 3]
        assert read_table(output / "sweep.csv") == read_table(pool_table / "sweep.csv")
        stamps = run_stamps(output)
        executor.sent.clear()
        again = run_sweep(sweep, output, executor, resume=True)
        assert executor.sent == [] and again.reused == 4
        assert read_table(output / "sweep.csv") == read_table(pool_table / "sweep.csv")
        assert all(row.reused for row in again.rows)
        assert run_stamps(output) == stamps  # nothing written again
        # A folder that no longer holds its point (another hash recorded) is the only one sent.
        point_file = output / "runs" / "0002" / "point.json"
        point_file.write_text(point_file.read_text().replace('"hash": "', '"hash": "changed'))
        once_more = run_sweep(sweep, output, executor, resume=True)
    assert executor.sent == [2] and once_more.reused == 3
    assert read_table(output / "sweep.csv") == read_table(pool_table / "sweep.csv")


def plain_more_files(result, mission_text, scene):
    """More files made only from a finished run (no way to add them to a written folder)."""
    return {"notes.txt": f"{result.summary['steps']} steps\n".encode()}


@pytest.mark.parametrize("executor_kind", [InProcessExecutor, NotSharingExecutor])
def test_resume_with_more_files_reuses_a_point_only_with_all_of_them(tmp_path, executor_kind):
    from mcap.reader import make_reader

    from uvms_mission.export import run_mcap_files
    from uvms_mission.runs.folders import read_manifest

    output = tmp_path / "sweep"
    sweep = load_sweep(SMALL_SWEEP)
    with executor_kind() as executor:
        first = run_sweep(sweep, output, executor)  # without --mcap
        table = read_table(output / "sweep.csv")
        with_mcap = run_sweep(sweep, output, executor, resume=True, more_files=run_mcap_files)
        assert with_mcap.reused == 4 and read_table(output / "sweep.csv") == table
        for row in first.rows:
            run_dir = output / row.run_dir
            assert "run.mcap" in (read_manifest(run_dir) or ())
            with (run_dir / "run.mcap").open("rb") as handle:
                assert make_reader(handle).get_summary().statistics.message_count > 0
        # Files a plain function makes from a finished run only: its points run again.
        plain = run_sweep(sweep, output, executor, resume=True, more_files=plain_more_files)
    assert plain.reused == 0
    assert all((output / row.run_dir / "notes.txt").is_file() for row in plain.rows)
    assert read_table(output / "sweep.csv") == table


@pytest.mark.parametrize("executor_kind", [InProcessExecutor, NotSharingExecutor])
def test_a_point_that_fails_on_resume_leaves_no_earlier_run_folder(tmp_path, executor_kind):
    text = """name: turns_invalid
mission: small.yaml
mode: zip
parameters:
  tasks.orientation.gain: [0.8, {gain}]
overrides: {{simulation.duration: 2}}
metrics: [completed]
"""
    output = tmp_path / "out"
    with executor_kind() as executor:
        run_sweep(load_sweep(write_sweep(tmp_path, text.format(gain=0.5))), output, executor)
        assert (output / "runs" / "0001").is_dir()
        again = run_sweep(load_sweep(write_sweep(tmp_path, text.format(gain=-1))), output, executor, resume=True)
    assert [row.status for row in again.rows] == ["ok", "failed"]
    assert sorted(p.name for p in (output / "runs").iterdir()) == ["0000"]  # the table lists no run 0001


def test_broken_points_are_recorded_and_the_rest_completes(tmp_path):
    path = write_sweep(
        tmp_path,
        """name: broken
mission: small.yaml
mode: zip
parameters:
  tasks.orientation.gain: [0.8, -1, 1e308, 0.5]
overrides: {simulation.duration: 3}
metrics: [completed, final.position]
""",
    )
    with InProcessExecutor() as executor:
        report = run_sweep(load_sweep(path), tmp_path / "out", executor)
    statuses = [row.status for row in report.rows]
    assert statuses == ["ok", "failed", "failed", "ok"]
    assert "tasks.orientation.gain" in report.rows[1].error and "greater than or equal to 0" in report.rows[1].error
    assert "finite" in report.rows[2].error
    rows = read_table(tmp_path / "out" / "sweep.csv")
    assert [row["status"] for row in rows] == statuses
    assert rows[1]["final.position"] == "" and rows[1]["run_dir"] == ""
    assert not (tmp_path / "out" / "runs" / "0001").exists()
    result = CliRunner().invoke(app, ["sweep", str(path), "-o", str(tmp_path / "cli"), "-w", "1", "-q"])
    assert result.exit_code == 1  # some points failed
    assert "2 of 4 points failed" in result.output


def test_random_mode_is_reproducible_from_its_seed():
    def spec(seed):
        return SweepSpec.model_validate(
            {
                "name": "r",
                "mission": "m.yaml",
                "mode": "random",
                "n": 20,
                "seed": seed,
                "parameters": {"a": {"uniform": [0.1, 0.2]}, "b": [1, 2, 3], "c": {"logspace": [-2, 0, 3]}},
            }
        )

    first, again, other = expand(spec(7)), expand(spec(7)), expand(spec(8))
    assert first == again and first != other
    assert all(0.1 <= p["a"] < 0.2 and p["b"] in (1, 2, 3) and p["c"] in (0.01, 0.1, 1.0) for p in first)
    assert len({p["b"] for p in first}) == 3


def test_linspace_grid_and_zip_expansion():
    grid = SweepSpec.model_validate(
        {"name": "g", "mission": "m", "parameters": {"a": {"linspace": [0, 1, 3]}, "b": ["x", "y"]}}
    )
    assert expand(grid) == [{"a": a, "b": b} for a in (0.0, 0.5, 1.0) for b in ("x", "y")]
    zipped = SweepSpec.model_validate(
        {"name": "z", "mission": "m", "mode": "zip", "parameters": {"a": [1, 2], "b": ["pi/2", 3]}}
    )
    assert expand(zipped) == [{"a": 1, "b": "pi/2"}, {"a": 2, "b": 3}]


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("mode: zip\nparameters: {a: [1, 2], b: [1]}\n", "same number of values"),
        ("parameters: {a: {uniform: [0, 1]}}\n", "uniform draws need mode random"),
        ("mode: random\nparameters: {a: [1]}\n", "needs 'n'"),
        ("parameters: {tasks.position.gain: [1]}\nmetrics: [final.nowhere]\n", "valid choices: horizontal, hold"),
        ("parameters: {tasks.position.gain: [1]}\nmetrics: [p95.x]\n", "unknown metric 'p95.x'"),
        ("parameters: {tasks.position.gain: [1]}\nmetrics: [mean.x.position@nowhere]\n", "unknown phase 'nowhere'"),
        ("parameters: {tasks.position.gain: [1]}\nmetrics: [mean.x.position@stop+soon]\n", "number of seconds"),
        ("parameters: {tasks.position.gain: [1]}\noverrides: {simulation.dt: -1}\n", "overrides.simulation.dt"),
    ],
)
def test_invalid_sweep_files_are_located(tmp_path, body, expected):
    path = write_sweep(tmp_path, "name: bad\nmission: small.yaml\n" + body)
    with pytest.raises(InputError) as caught:
        load_sweep(path)
    text = str(caught.value)
    assert expected in text
    assert text.startswith(str(path) + ":")


def test_unknown_metric_error_points_at_its_line(tmp_path):
    path = write_sweep(
        tmp_path,
        "name: bad\nmission: small.yaml\nparameters: {tasks.position.gain: [1]}\nmetrics:\n  - completed\n  - nope\n",
    )
    result = CliRunner().invoke(app, ["sweep", str(path), "--dry-run"])
    assert result.exit_code == 2
    assert f"{path}:6:5: metrics[1]: unknown metric 'nope'" in result.output


def test_phase_restricted_aggregates_use_only_the_settled_rows_of_that_phase():
    from uvms_mission import api
    from uvms_mission.sweep.metrics import resolve_metric

    mission = load_mission(ASSETS / "small.yaml")
    plan = compile_mission(mission)
    result = api.run(mission)
    columns = {name: result.column(name) for name in result.columns if name != "phase"}
    phases, summary = result.phases(), result.summary
    t, position = result.column("t"), result.column("x.position")
    stop = summary["phases"][1]["entered_at"]
    settled = np.array([p == "stop" for p in phases]) & (t >= stop + 0.5 - 1e-9)
    metric = resolve_metric("max.x.position@stop+0.5", plan)
    assert metric.compute(columns, phases, summary) == pytest.approx(np.max(position[settled]))
    whole = resolve_metric("max.x.position", plan).compute(columns, phases, summary)
    assert whole == pytest.approx(np.max(position)) and whole > 0.5
    go = resolve_metric("last.t@go", plan).compute(columns, phases, summary)
    assert go < stop


def test_default_metrics_cover_phases_tasks_and_the_tool():
    plan = compile_mission(load_mission(REPO / "missions" / "ex4.yaml"))
    names = default_metric_names(plan)
    assert names[:2] == ["completed", "end_time"]
    assert {"entered.land", "entered.manipulate", "final.tool_position", "tool_error", "wall_time"} <= set(names)
    assert "entered.navigate" not in names  # the first phase always starts at 0


def test_shipped_sweeps_are_valid():
    sweeps = sorted((REPO / "missions" / "sweeps").glob("*.yaml"))
    assert {p.stem for p in sweeps} >= {"ex1_2_min_altitude", "ex3_alignment_gain", "ex6_current_amplitude"}
    for path in sweeps:
        assert path.read_text().startswith("# yaml-language-server: $schema=../../schemas/sweep.schema.json")
        assert load_sweep(path).points


def test_missing_dask_says_what_to_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(UvmsMissionError, match=r"pip install 'uvms-mission\[dask\]'"):
        DaskExecutor("local", 1)


def test_ex3_alignment_gain_sweep_shows_the_small_gain_lands_first(tmp_path):
    result = CliRunner().invoke(
        app, ["sweep", str(REPO / "missions" / "sweeps" / "ex3_alignment_gain.yaml"), "-o", str(tmp_path), "-w", "2"]
    )
    assert result.exit_code == 0, result.output
    rows = read_table(tmp_path / "sweep.csv")
    alignment = {float(row["tasks.alignment.gain"]): float(row["final.alignment"]) for row in rows}
    assert all(row["completed"] == "true" for row in rows)
    assert alignment[0.05] > 0.2 and alignment[0.5] < 0.05 and alignment[1.0] < 0.05
    assert np.isclose(float(rows[0]["final.landing"]), float(rows[1]["final.landing"]), atol=0.01)
