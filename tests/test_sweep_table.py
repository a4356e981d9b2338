"""sweep.csv is appended row by row, valid after a kill, and --resume completes it to an uninterrupted run's rows."""

import csv
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

from uvms_mission.sweep import InProcessExecutor, load_sweep, run_sweep
from uvms_mission.sweep.executors import WorkerPool
from uvms_mission.sweep.table import TableWriter, read_table_rows, typed_cell

from .processes import sleep_then_pid, uvms, wait_until

ASSETS = Path(__file__).parent / "assets"
SWEEP = """name: many
mission: small.yaml
mode: grid
parameters:
  tasks.position.gain: {linspace: [0.3, 1.2, 12]}
  tasks.orientation.gain: [0.5, 0.8]
overrides: {simulation.duration: 6}
metrics: [completed, end_time, final.position, wall_time]
"""


def _table(path: Path) -> list[dict[str, str]]:
    _, rows = read_table_rows(path)
    return [{k: v for k, v in row.items() if k not in ("wall_time", "reused")} for row in rows]


def test_the_table_is_appended_and_sorted_once(tmp_path):
    path = tmp_path / "t.csv"
    writer = TableWriter(path, ["index", "status", "value"])
    writer.start()
    assert path.read_text() == "index,status,value\n"
    for index in (2, 0, 1):
        writer.append([index, "ok", index / 3])
        # Valid at every instant: the rows so far, in completion order.
        assert [row[0] for row in csv.reader(path.open())][1:][-1] == str(index)
    with path.open("a") as handle:
        handle.write("3,ok,0.5")  # a last line cut short by a kill
    assert [row["index"] for row in read_table_rows(path)[1]] == ["0", "1", "2"]
    writer.finish(keep=lambda index: index != 1)
    assert path.read_text() == "index,status,value\n0,ok,0\n2,ok,0.6666666667\n"
    assert [typed_cell(text) for text in ("", "true", "3", "0.5", "[1, 2]", "pi/2")] == [
        None,
        True,
        3,
        0.5,
        [1, 2],
        "pi/2",
    ]


def test_a_pool_takes_jobs_only_as_workers_free_up():
    taken = []

    def jobs():
        for key in range(6):
            taken.append(key)
            yield key, 0.2

    pool = WorkerPool(2, sleep_then_pid)
    try:
        first = None
        for _key, _, error in pool.map(jobs()):
            assert error is None
            if first is None:
                first = len(taken)
        assert first is not None and first <= 3  # two running, at most one taken ahead
        assert taken == list(range(6))
    finally:
        pool.close()


def test_a_killed_sweep_leaves_a_valid_table_and_resume_completes_it(tmp_path):
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    path = tmp_path / "many.yaml"
    path.write_text(SWEEP)
    with InProcessExecutor() as executor:
        run_sweep(load_sweep(path), tmp_path / "whole", executor)
    expected = _table(tmp_path / "whole" / "sweep.csv")
    assert len(expected) == 24
    output = tmp_path / "killed"
    command = subprocess.Popen(uvms("sweep", str(path), "-o", str(output), "-w", "2", "-q"), start_new_session=True)
    table = output / "sweep.csv"

    def finished_rows() -> int:
        return len(read_table_rows(table)[1]) if table.is_file() else 0

    try:
        assert wait_until(lambda: finished_rows() >= 5, timeout=240), "the sweep did not get going"
        os.kill(command.pid, signal.SIGKILL)
        command.wait(timeout=30)
    finally:
        if command.poll() is None:
            os.killpg(command.pid, signal.SIGKILL)
    time.sleep(0.5)
    with table.open(newline="") as handle:
        lines = list(csv.reader(handle))
    header, rows = lines[0], lines[1:]
    assert header[:4] == ["index", "status", "tasks.position.gain", "tasks.orientation.gain"]
    assert 5 <= len(rows) < 24 and all(len(row) == len(header) for row in rows)
    by_index = {row["index"]: row for row in expected}
    assert all(row == by_index[row["index"]] for row in _table(table))  # what finished is right
    resumed = subprocess.run(
        uvms("sweep", str(path), "-o", str(output), "-w", "2", "-q", "--resume"), capture_output=True, text=True
    )
    assert resumed.returncode == 0, resumed.stderr
    assert _table(table) == expected
    assert len(list(output.glob("runs/*/results.csv"))) == 24
