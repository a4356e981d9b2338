"""Ctrl-C and kill -9 on real ``uvms`` processes: nothing that looks complete is left, workers die, resume finishes."""

import csv
import os
import random
import re
import signal
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.runs.folders import is_our_run_folder
from uvms_mission.sweep.metrics import MACHINE_METRICS

from .processes import group_members, needs_proc, uvms, wait_until

ASSETS = Path(__file__).parent / "assets"
SWEEP = """name: signals
mission: small.yaml
mode: grid
parameters:
  tasks.position.gain: [0.4, 0.5, 0.6, 0.8]
overrides: {simulation.dt: 0.005}
metrics: [completed, end_time, entered.stop, final.position, mean.x.position, wall_time]
"""


def _as_from_a_terminal() -> None:
    # A test run started in the background of a shell ignores SIGINT, and a process that starts
    # ignoring it stays deaf to it (by design: nohup, sweep workers): these commands must hear it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(command: list[str], cwd: Path) -> subprocess.Popen:
    # A session of its own: its process group holds the command and every worker it starts.
    return subprocess.Popen(
        command,
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=_as_from_a_terminal,
    )


def staging_folders(parent: Path) -> list[str]:
    return [name for name in os.listdir(parent) if ".uvms-new-" in name]


def test_ctrl_c_in_a_run_writes_nothing_and_exits_130(tmp_path):
    run = start(uvms("run", str(ASSETS / "small.yaml"), "-o", "out", "--set", "simulation.dt=0.00002"), tmp_path)
    try:
        assert wait_until(lambda: staging_folders(tmp_path), timeout=60)  # the run has begun
        os.killpg(run.pid, signal.SIGINT)
        _, stderr = run.communicate(timeout=60)
    finally:
        run.kill()
    assert run.returncode == 130, stderr
    assert stderr.splitlines()[-1] == "interrupted: no run folder was written" and "Traceback" not in stderr
    assert os.listdir(tmp_path) == []


def test_kill_9_of_a_run_leaves_nothing_that_looks_complete_and_the_next_run_tidies(tmp_path):
    run = start(uvms("run", str(ASSETS / "small.yaml"), "-o", "out", "--set", "simulation.dt=0.00002"), tmp_path)
    try:
        assert wait_until(lambda: staging_folders(tmp_path), timeout=60)
    finally:
        run.kill()
        run.communicate()
    assert not (tmp_path / "out").exists() and len(staging_folders(tmp_path)) == 1
    again = subprocess.run(
        uvms("run", str(ASSETS / "small.yaml"), "-o", "out", "-q"), cwd=tmp_path, capture_output=True, timeout=120
    )
    assert again.returncode == 0 and os.listdir(tmp_path) == ["out"] and is_our_run_folder(tmp_path / "out")


def test_kill_9_during_a_forced_replacement_keeps_a_whole_run(tmp_path):
    command = uvms("run", str(ASSETS / "small.yaml"), "-o", "out", "--force", "-q")
    subprocess.run(command, cwd=tmp_path, check=True, capture_output=True, timeout=120)
    chance = random.Random(13)
    for _ in range(5):
        run = start(command, tmp_path)
        try:
            run.wait(timeout=chance.uniform(0.5, 4.0))
        except subprocess.TimeoutExpired:
            run.kill()
        run.communicate()
        assert is_our_run_folder(tmp_path / "out")
        assert {"results.csv", "summary.json", "mission.yaml", "scene.json"} <= set(os.listdir(tmp_path / "out"))


def sweep_folder(tmp_path: Path) -> Path:
    (tmp_path / "small.yaml").write_text((ASSETS / "small.yaml").read_text())
    (tmp_path / "signals.yaml").write_text(SWEEP)
    return tmp_path / "signals.yaml"


def table_rows(path: Path, drop=(*MACHINE_METRICS, "reused")) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return [{k: v for k, v in row.items() if k not in drop} for row in csv.DictReader(handle)]


@pytest.mark.parametrize("workers", [1, 2])
def test_ctrl_c_in_a_sweep_stops_the_workers_and_leaves_a_true_table(tmp_path, workers):
    needs_proc()
    sweep = start(uvms("sweep", str(sweep_folder(tmp_path)), "-o", "out", "-w", str(workers)), tmp_path)
    try:
        # The command, its workers and multiprocessing's resource tracker; the table exists from the start.
        processes = 1 if workers == 1 else workers + 2
        assert wait_until(lambda: len(group_members(sweep.pid)) >= processes, timeout=60)
        assert wait_until((tmp_path / "out" / "sweep.csv").is_file, timeout=60)
        os.killpg(sweep.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        _, stderr = sweep.communicate(timeout=60)
        assert wait_until(lambda: not group_members(sweep.pid), timeout=10), group_members(sweep.pid)
    finally:
        if group_members(sweep.pid):
            os.killpg(sweep.pid, signal.SIGKILL)
    assert sweep.returncode == 130, stderr
    # Pressed while a kernel compiles, Ctrl-C is first acknowledged by the compile's hold.
    lines = [line for line in stderr.splitlines() if not line.startswith("interrupted: stopping once the compile")]
    assert lines[0] == "interrupted: stopping the workers..." and "Traceback" not in stderr
    said = re.fullmatch(r"interrupted: out/sweep.csv holds the (\d+) finished points.*--resume.*", lines[-1])
    finished = int(said[1])
    with (tmp_path / "out" / "sweep.csv").open(newline="") as handle:
        table = list(csv.reader(handle))
    assert table[0][:3] == ["index", "status", "tasks.position.gain"] and len(table) - 1 == finished
    if finished == 0:
        assert "(header only)" in lines[-1]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("uninterrupted")
    result = CliRunner().invoke(app, ["sweep", str(sweep_folder(folder)), "-o", str(folder / "out"), "-w", "1", "-q"])
    assert result.exit_code == 0, result.output
    return table_rows(folder / "out" / "sweep.csv")


def test_kill_9_of_a_sweep_takes_its_workers_and_resume_finishes_it(tmp_path, uninterrupted):
    needs_proc()
    command = uvms("sweep", str(sweep_folder(tmp_path)), "-o", "out", "-w", "2", "-q")
    sweep = start(command, tmp_path)
    table = tmp_path / "out" / "sweep.csv"
    try:
        assert wait_until(lambda: table.is_file() and len(table_rows(table)) >= 1, timeout=120)
        members = group_members(sweep.pid)
        assert len(members) >= 3  # the workers and the resource tracker are in the command's group
        sweep.kill()
        _, stderr = sweep.communicate()  # read to the end: until the workers, which share it, are gone
        assert "Traceback" not in stderr, stderr  # a worker whose answer has nowhere to go exits quietly
        # Workers notice that their parent is gone (they poll for it) and exit; the tracker follows.
        assert wait_until(lambda: not group_members(sweep.pid), timeout=10), group_members(sweep.pid)
    finally:
        if group_members(sweep.pid):
            os.killpg(sweep.pid, signal.SIGKILL)
    runs = tmp_path / "out" / "runs"
    assert all(is_our_run_folder(runs / name) for name in os.listdir(runs) if not name.startswith("."))
    resumed = subprocess.run([*command, "--resume"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert table_rows(table) == uninterrupted
    assert sorted(os.listdir(runs)) == ["0000", "0001", "0002", "0003"]  # the killed runs' staging is gone
