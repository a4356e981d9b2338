import json
import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.formats.mission.compile import compile_mission
from uvms_mission.formats.mission.loader import load_mission
from uvms_mission.sweep import InProcessExecutor, executors
from uvms_mission.sweep.executors import WorkerPool

from .doc_blocks import marked_block
from .processes import exit_with, kill_myself, sleep_then_exit, sleep_then_pid, stage_then_sleep, wait_until

ASSETS = Path(__file__).parent / "assets"
REPO = Path(__file__).parent.parent


def outcomes(pool: WorkerPool, jobs) -> dict:
    try:
        return {key: (value, error) for key, value, error in pool.map(jobs)}
    finally:
        pool.close()


@pytest.mark.parametrize("when", ["while it runs a job", "before it says it is ready"])
def test_a_worker_whose_pool_is_gone_exits_quietly(capfd, when):
    # The pool's end closes, as when the sweep is killed: the worker's answer has nowhere to go.
    context = multiprocessing.get_context("spawn")
    pool_end, worker_end = context.Pipe()
    worker = context.Process(target=executors._serve, args=(worker_end, os.getpid(), sleep_then_pid), daemon=True)
    worker.start()
    worker_end.close()
    if when == "while it runs a job":
        assert pool_end.recv() == "ready"
        pool_end.send((0, 0.5))
    pool_end.close()
    worker.join(timeout=60)
    assert worker.exitcode == 0
    stderr = capfd.readouterr().err
    assert "Traceback" not in stderr and "BrokenPipeError" not in stderr, stderr


def test_a_busy_worker_stopped_by_its_pool_leaves_no_half_written_run_folder(tmp_path):
    # An early stop (--until-halfwidth) closes the pool while points are in flight: a busy worker
    # is terminated (SIGTERM), as WorkerPool.close does, while it writes a run folder.
    context = multiprocessing.get_context("spawn")
    pool_end, worker_end = context.Pipe()
    worker = context.Process(target=executors._serve, args=(worker_end, os.getpid(), stage_then_sleep), daemon=True)
    worker.start()
    worker_end.close()
    assert pool_end.recv() == "ready"
    pool_end.send((0, str(tmp_path / "0000")))
    assert wait_until(lambda: any(".uvms-new-" in name for name in os.listdir(tmp_path)), timeout=60)
    worker.terminate()
    worker.join(timeout=60)
    pool_end.close()
    assert worker.exitcode == 128 + 15 and os.listdir(tmp_path) == []


def test_a_job_over_the_time_limit_is_killed_and_the_others_go_on():
    # Unkilled, the first job would return its worker's pid after 30 s instead of the timeout.
    done = outcomes(WorkerPool(1, sleep_then_pid, timeout=1.0), [(0, 30), (1, 0), (2, 0)])
    assert done[0] == (None, "timed out after 1 s")
    assert done[1][1] is None and done[1][0] == done[2][0]  # the replacement worker ran both


def test_a_dying_worker_fails_its_job_only_and_is_replaced():
    done = outcomes(WorkerPool(2, exit_with), [(0, 3), (1, 4), (2, 5)])
    assert {key: error for key, (_, error) in done.items()} == {
        key: f"the worker process died (exit code {code})" for key, code in ((0, 3), (1, 4), (2, 5))
    }
    killed = outcomes(WorkerPool(1, kill_myself), [(0, None)])
    assert killed == {0: (None, "the worker process died (killed by SIGKILL)")}


def test_an_exception_in_a_job_is_that_jobs_failure():
    done = outcomes(WorkerPool(1, int), [(0, "12"), (1, "twelve"), (2, "3")])
    assert done[0] == (12, None) and done[2] == (3, None)
    assert done[1] == (None, "ValueError: invalid literal for int() with base 10: 'twelve'")


def test_the_pool_takes_a_job_only_when_a_worker_is_free():
    # Job 0 kills its worker while job 1 still runs: until the replacement has started, no worker
    # is free, and a job taken then would wait and go out even if the caller stopped its source
    # meanwhile (an early-stopped sweep hands out nothing after its stopping point).
    pool = WorkerPool(2, sleep_then_exit)
    jobs = [(1.0, 3), (1.5, None), (0.2, None), (0.2, None), (0.2, None)]
    free_when_taken = []

    def source():
        for key, job in enumerate(jobs):
            free_when_taken.append(any(worker.ready and not worker.busy for worker in pool._workers))
            yield key, job

    done = outcomes(pool, source())
    assert free_when_taken[1:] == [True] * (len(jobs) - 1)  # the first is taken to start the workers
    assert done[0] == (None, "the worker process died (exit code 3)")
    assert all(done[key][1] is None for key in range(1, len(jobs)))


def long_plan():
    # About 120 000 steps: far longer than the time limits below.
    return compile_mission(load_mission(ASSETS / "small.yaml", ["simulation.dt=0.0001"]))


def test_the_in_process_executor_honours_the_time_limit():
    with InProcessExecutor(point_timeout=0.5) as executor:
        [(key, outcome)] = list(executor.map([(7, long_plan())]))
    assert key == 7 and outcome.result is None and outcome.error == "timed out after 0.5 s"


@pytest.mark.parametrize("workers", ["1", "2"])
def test_a_point_over_the_time_limit_fails_and_the_sweep_goes_on(tmp_path, workers):
    (tmp_path / "small.yaml").write_text((ASSETS / "small.yaml").read_text())
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        "name: timed\nmission: small.yaml\nmode: grid\nparameters:\n  simulation.dt: [0.01, 0.00002]\n"
        "metrics: [completed]\n"
    )
    # The second point needs some 600 000 steps, minutes; the first one well under a second.
    result = CliRunner().invoke(
        app, ["sweep", str(sweep), "-o", str(tmp_path / "out"), "-w", workers, "--point-timeout", "10", "-q"]
    )
    assert result.exit_code == 1, result.output
    assert "1 of 2 points failed" in result.output
    table = (tmp_path / "out" / "sweep.csv").read_text().splitlines()
    assert table[1].startswith("0,ok,0.01,true,") and table[2].startswith("1,failed,2e-05,,timed out after 10 s,")


FORGOTTEN_GUARD = """
from uvms_mission.sweep import load_sweep, make_executor, run_sweep

with make_executor(workers=2) as executor:
    report = run_sweep(load_sweep({sweep!r}), "out", executor)
print("rows", len(report.rows))
"""


def test_a_script_without_the_main_guard_gets_an_error_naming_the_fix(tmp_path):
    script = tmp_path / "forgot.py"
    script.write_text(FORGOTTEN_GUARD.format(sweep=str(ASSETS / "sweep_small.yaml")))
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    assert "a worker process was asked to start a sweep" in done.stderr
    assert 'if __name__ == "__main__":' in done.stderr.splitlines()[-1]
    assert "--" not in done.stderr.splitlines()[-1]  # API words, no command-line flags


def test_the_documented_sweep_script_runs_as_written(tmp_path):
    snippet = marked_block("python-sweep")  # docs/python.md
    assert 'if __name__ == "__main__":' in snippet
    (tmp_path / "missions").symlink_to(REPO / "missions")
    script = tmp_path / "sweep_script.py"
    script.write_text(snippet)
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert len((tmp_path / "runs" / "gains" / "sweep.csv").read_text().splitlines()) == 4
    assert len(json.loads(done.stdout)) == 3
