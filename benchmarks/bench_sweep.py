"""Sweep throughput: the same sweep with 1 worker (in process), a 2-worker pool and Dask.

Runs a 8-point grid over ex3 (alignment gain x initial yaw) and prints runs per minute and the
speed-up against one worker. Worker start-up (spawning, loading the compiled kernels) is included:
it is what a user waits for.

    python benchmarks/bench_sweep.py [--points 8] [--dask]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from uvms_mission.sweep import DaskExecutor, InProcessExecutor, LocalPoolExecutor, load_sweep, run_sweep

REPO = Path(__file__).parent.parent


def sweep_file(directory: Path, points: int) -> Path:
    gains = [round(0.05 + 0.95 * i / max(points // 2 - 1, 1), 4) for i in range(points // 2)]
    path = directory / "bench.yaml"
    path.write_text(
        f"""name: bench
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
    parser.add_argument("--points", type=int, default=8)
    parser.add_argument("--dask", action="store_true", help="also time a Dask LocalCluster")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        sweep = load_sweep(sweep_file(Path(scratch), args.points))
        executors = [
            ("1 worker (in process)", InProcessExecutor),
            ("2 workers (process pool)", lambda: LocalPoolExecutor(2)),
        ]
        if args.dask:
            executors.append(("2 workers (Dask LocalCluster)", lambda: DaskExecutor("local", 2)))
        # Warm the kernel cache so the first measurement does not pay the compilation.
        with InProcessExecutor() as warm:
            run_sweep(load_sweep(sweep_file(Path(scratch), 2)), Path(scratch) / "warm", warm)
        baseline = None
        print(f"{len(sweep.points)} runs of ex3 (about 3300 steps each)")
        print(f"{'executor':34s} {'wall [s]':>9s} {'runs/min':>9s} {'speed-up':>9s}")
        for index, (name, make) in enumerate(executors):
            started = time.perf_counter()
            with make() as executor:
                report = run_sweep(sweep, Path(scratch) / f"out{index}", executor)
            elapsed = time.perf_counter() - started
            assert report.failed == 0
            baseline = baseline or elapsed
            print(f"{name:34s} {elapsed:9.2f} {60 * len(sweep.points) / elapsed:9.1f} {baseline / elapsed:8.2f}x")


if __name__ == "__main__":
    main()
