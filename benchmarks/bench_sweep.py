"""Sweep throughput: one worker (in process), a 2-worker process pool and a Dask LocalCluster.

A grid over ex3 (alignment gain x initial yaw), ``--points`` runs. Every executor is treated
alike: it is started and warmed with a 2-point sweep (workers spawned, compiled kernels loaded),
and that start-up is timed on its own; then the whole sweep runs ``--repeat`` times into fresh
folders, and the table gives runs per minute (median, min-max) and the speed-up of the medians.

    python benchmarks/bench_sweep.py [--points 24] [--repeat 3] [--dask]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from uvms_mission.sweep import DaskExecutor, InProcessExecutor, LocalPoolExecutor, load_sweep, run_sweep

REPO = Path(__file__).parent.parent


def sweep_file(directory: Path, points: int, name: str = "bench") -> Path:
    """A sweep of ``points`` ex3 runs (two initial yaws, ``points / 2`` alignment gains)."""
    count = max(points // 2, 1)
    gains = [round(0.05 + 0.95 * i / max(count - 1, 1), 6) for i in range(count)]
    path = directory / f"{name}.yaml"
    path.write_text(
        f"""name: {name}
mission: {REPO / "missions" / "ex3.yaml"}
mode: grid
parameters:
  tasks.alignment.gain: {gains}
  tasks.orientation.target: [[0, -0.06, 0.5], [0, -0.06, 0.3]]
metrics: [completed, final.alignment, wall_time]
"""
    )
    return path


def main() -> None:
    """Run the benchmark and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=24)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--dask", action="store_true", help="also time a Dask LocalCluster")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch_name:
        scratch = Path(scratch_name)
        sweep = load_sweep(sweep_file(scratch, args.points))
        warm = load_sweep(sweep_file(scratch, 2, "warm"))
        executors = [
            ("1 worker (in process)", InProcessExecutor),
            ("2 workers (process pool)", lambda: LocalPoolExecutor(2)),
        ]
        if args.dask:
            executors.append(("2 workers (Dask LocalCluster)", lambda: DaskExecutor("local", 2)))
        print(f"{len(sweep.points)} runs of ex3 (about 3300 steps each), {args.repeat} repetitions")
        print("| executor | start-up [s] | runs/min, median (min-max) | speed-up |")
        print("|---|---:|---:|---:|")
        baseline = None
        for index, (label, make) in enumerate(executors):
            started = time.perf_counter()
            with make() as executor:
                run_sweep(warm, scratch / f"warm{index}", executor)
                startup = time.perf_counter() - started
                rates = []
                for repetition in range(args.repeat):
                    begun = time.perf_counter()
                    report = run_sweep(sweep, scratch / f"out{index}-{repetition}", executor)
                    assert report.failed == 0, [row.error for row in report.rows if row.error]
                    rates.append(60 * len(sweep.points) / (time.perf_counter() - begun))
            median = statistics.median(rates)
            baseline = baseline or median
            spread = f"{median:.0f} ({min(rates):.0f}-{max(rates):.0f})"
            print(f"| {label} | {startup:.1f} | {spread} | {median / baseline:.2f}x |", flush=True)


if __name__ == "__main__":
    main()
