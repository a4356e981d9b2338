"""Sweep throughput: this code against a baseline revision, side by side, and its executors warm.

Cold, side by side: the whole command ``uvms sweep FILE -w 2 -q`` (start-up, spawning the
workers, loading the compiled kernels, every run folder written) on a ``--cli-points`` grid
over ex3, for this checkout and for a baseline revision checked out into a temporary git
worktree (default ``HEAD``), alternating, ``--repeat`` times; the table gives the wall time and
runs per minute (median, min-max), the command process's peak memory (the workers not
included) and the run folders written. Then ``uvms sweep FILE --dry-run -q`` of a
``--dry-run-points`` grid, once each (bounded by ``--dry-run-timeout``).

Warm, this code only (``--executors``): every executor is started and warmed with a 2-point
sweep (workers spawned, compiled kernels loaded), that start-up timed on its own; then the
``--points`` sweep runs ``--repeat`` times into fresh folders.

    python benchmarks/bench_sweep.py [--baseline REV] [--cli-points 1000] [--repeat 3]
        [--dry-run-points 100000] [--executors] [--points 24] [--dask]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).parent.parent

# Runs the CLI in this process and reports its peak resident memory (this process only) at exit.
CLI_WITH_MEMORY = r"""
import atexit, resource, sys
atexit.register(lambda: sys.stderr.write(f"\nMAXRSS_KIB {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}\n"))
sys.argv = ["uvms", *sys.argv[1:]]
from uvms_mission.cli import main
main()
"""


def sweep_file(directory: Path, points: int, name: str = "bench") -> Path:
    """A grid of ``points`` ex3 runs: two initial orientations, ``points / 2`` alignment gains."""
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


def _summary(values: list[float], digits: int = 0) -> str:
    return f"{statistics.median(values):.{digits}f} ({min(values):.{digits}f}-{max(values):.{digits}f})"


class Implementation:
    """One checkout, whose ``uvms`` runs in a fresh process with its sources first on the path."""

    def __init__(self, label: str, root: Path) -> None:
        self.label = label
        self.root = root
        self.environment = {**os.environ, "PYTHONPATH": str(root)}
        self.environment.pop("PYTHONDONTWRITEBYTECODE", None)

    def command(self, arguments: list[str], timeout: float | None = None) -> tuple[float, float | None]:
        """Run ``uvms ARGUMENTS``; its wall time [s] and peak memory [MiB] (None: over ``timeout``)."""
        started = time.perf_counter()
        try:
            done = subprocess.run(
                [sys.executable, "-c", CLI_WITH_MEMORY, *arguments],
                cwd=self.root,
                env=self.environment,
                capture_output=True,
                text=True,
                timeout=timeout,
            )
        except subprocess.TimeoutExpired:
            return time.perf_counter() - started, None
        elapsed = time.perf_counter() - started
        if done.returncode != 0:
            raise SystemExit(f"{self.label}: uvms {' '.join(arguments)} failed:\n{done.stderr[-2000:]}")
        line = next(line for line in done.stderr.splitlines() if line.startswith("MAXRSS_KIB"))
        return elapsed, int(line.split()[1]) / 1024


def side_by_side(args: argparse.Namespace, scratch: Path) -> None:
    baseline_root = scratch / "baseline"
    subprocess.run(
        ["git", "worktree", "add", "--detach", str(baseline_root), args.baseline],
        cwd=REPO,
        check=True,
        capture_output=True,
    )
    try:
        implementations = [
            Implementation("this code", REPO),
            Implementation(f"baseline {args.baseline}", baseline_root),
        ]
        sweep = sweep_file(scratch, args.cli_points)
        warm = sweep_file(scratch, 2, "warm")
        for index, implementation in enumerate(implementations):  # the kernels' disk cache filled, files read once
            # A folder each: a version may not own the run folders another one wrote.
            implementation.command(
                ["sweep", str(warm), "-w", "2", "-q", "-o", str(scratch / f"warm{index}"), "--force"]
            )
        times: dict[str, list[float]] = {i.label: [] for i in implementations}
        memory: dict[str, list[float]] = {i.label: [] for i in implementations}
        folders: dict[str, set[int]] = {i.label: set() for i in implementations}
        for repetition in range(args.repeat):
            for index, implementation in enumerate(implementations):
                output = scratch / f"cli{index}-{repetition}"
                seconds, peak = implementation.command(["sweep", str(sweep), "-w", "2", "-q", "-o", str(output)])
                times[implementation.label].append(seconds)
                memory[implementation.label].append(peak or 0.0)
                folders[implementation.label].add(len(list(output.glob("runs/*/results.csv"))))
                subprocess.run(["rm", "-rf", str(output)], check=False)
        print(
            f"\nCold, side by side: `uvms sweep` of {args.cli_points} ex3 runs, `-w 2 -q`, whole command, "
            f"{args.repeat} repetitions alternating"
        )
        print("| code | wall time [s] | runs/min | peak memory of the command [MiB] | run folders written |")
        print("|---|---:|---:|---:|---:|")
        for implementation in implementations:
            label = implementation.label
            rates = [60 * args.cli_points / seconds for seconds in times[label]]
            written = "/".join(str(count) for count in sorted(folders[label]))
            cells = [_summary(times[label], 1), _summary(rates), _summary(memory[label]), written]
            print(f"| {label} | {' | '.join(cells)} |")
        if args.dry_run_points:
            big = scratch / "big.yaml"
            count = args.dry_run_points
            big.write_text(
                f"name: big\nmission: {REPO / 'missions' / 'ex3.yaml'}\nparameters:\n"
                f"  tasks.alignment.gain: {{linspace: [0.05, 1.0, {max(count // 100, 1)}]}}\n"
                f"  tasks.orientation.gain: {{linspace: [0.1, 1.0, {min(count, 100)}]}}\n"
            )
            print(f"\n`uvms sweep --dry-run -q` of a {count}-point grid over ex3, once each")
            print("| code | wall time [s] | peak memory [MiB] |")
            print("|---|---:|---:|")
            for implementation in implementations:
                seconds, peak = implementation.command(["sweep", str(big), "--dry-run", "-q"], args.dry_run_timeout)
                shown = f"{seconds:.1f}" if peak is not None else f"over {args.dry_run_timeout:g} (stopped)"
                print(f"| {implementation.label} | {shown} | {'-' if peak is None else f'{peak:.0f}'} |", flush=True)
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(baseline_root)], cwd=REPO, check=False)


def executors(args: argparse.Namespace, scratch: Path) -> None:
    from uvms_mission.sweep import DaskExecutor, InProcessExecutor, LocalPoolExecutor, load_sweep, run_sweep

    sweep = load_sweep(sweep_file(scratch, args.points))
    warm = load_sweep(sweep_file(scratch, 2, "warm"))
    makers = [
        ("1 worker (in process)", InProcessExecutor),
        ("2 workers (process pool)", lambda: LocalPoolExecutor(2)),
    ]
    if args.dask:
        makers.append(("2 workers (Dask LocalCluster)", lambda: DaskExecutor("local", 2)))
    print(f"\nWarm, this code: {len(sweep.points)} runs of ex3 (about 3300 steps each), {args.repeat} repetitions")
    print("| executor | start-up [s] | runs/min, median (min-max) | speed-up |")
    print("|---|---:|---:|---:|")
    baseline = None
    for index, (label, make) in enumerate(makers):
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
        print(f"| {label} | {startup:.1f} | {_summary(rates)} | {median / baseline:.2f}x |", flush=True)


def main() -> None:
    """Run the benchmark and print its tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="HEAD", help="git revision to compare against (default HEAD)")
    parser.add_argument("--cli-points", type=int, default=1000, help="points of the side-by-side sweep (0: skip)")
    parser.add_argument("--dry-run-points", type=int, default=100_000, help="points of the dry run (0: skip)")
    parser.add_argument("--dry-run-timeout", type=float, default=900.0, help="[s] a dry run is stopped after")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--executors", action="store_true", help="also time this code's executors, warm")
    parser.add_argument("--points", type=int, default=24, help="points of the warm executor sweeps")
    parser.add_argument("--dask", action="store_true", help="with --executors: a Dask LocalCluster too")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch_name:
        scratch = Path(scratch_name)
        if args.cli_points:
            side_by_side(args, scratch)
        if args.executors:
            executors(args, scratch)


if __name__ == "__main__":
    main()
