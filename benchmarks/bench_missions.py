"""Steps per second of every shipped mission, and a cold `uvms run`: this code against a baseline.

Two implementations run side by side in one invocation, so that both see the same (shared, noisy)
machine: this checkout and a baseline revision checked out into a temporary git worktree (default
``HEAD``; pass the last release's commit to compare against it). Each runs in its own long-lived
worker process; repetitions alternate between them. Timings:

- ``simulate``, warm: the kernels are loaded and one run is done before timing; each repetition
  runs the mission once and counts steps over the simulation's own wall time (median, min, max);
- cold: a fresh process for ``uvms run missions/ex3.yaml`` (start-up, loading the compiled
  kernels from the disk cache, the 17 s mission, writing the run folder): wall time to exit.
  The commands that simulate nothing are timed by ``benchmarks/bench_startup.py``.

    python benchmarks/bench_missions.py [--baseline REV] [--repeat 5] [--missions ex1,ex4] [--markdown]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).parent.parent

WORKER = r"""
import json, sys, time
from uvms_mission import api
try:  # a baseline from before the package was laid out by layer (0.2.0); the old name first, as
    # the editable install would find the new name in this checkout, not in the baseline's
    from uvms_mission.simulate import simulate
except ImportError:
    from uvms_mission.simulation.simulate import simulate
plans = {}
for line in sys.stdin:
    name = line.strip()
    if name not in plans:
        plans[name] = api.compile(api.load(f"missions/{name}.yaml" if "/" not in name else name))
        simulate(plans[name])  # load the kernels and warm the caches
    started = time.perf_counter()
    result = simulate(plans[name])
    elapsed = result.summary.get("wall_time_s", time.perf_counter() - started)
    print(json.dumps({"steps": result.summary["steps"], "seconds": elapsed}), flush=True)
"""

CLI_COMMANDS = {
    "uvms run missions/ex3.yaml": ["run", "missions/ex3.yaml", "-q", "-o", "{scratch}"],
}


class Implementation:
    """One checkout, with a worker process that runs missions on request."""

    def __init__(self, label: str, root: Path) -> None:
        self.label = label
        self.root = root
        # Installed packages start from compiled bytecode (pip writes it at install): so do both
        # implementations here, whatever the shell says (PYTHONDONTWRITEBYTECODE would charge
        # every cold command ~0.1 s of compiling the package's sources).
        self.environment = {**os.environ, "PYTHONPATH": str(root)}
        self.environment.pop("PYTHONDONTWRITEBYTECODE", None)
        self.worker = subprocess.Popen(
            [sys.executable, "-c", WORKER],
            cwd=root,
            env=self.environment,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )

    def steps_per_second(self, mission: str) -> float:
        assert self.worker.stdin is not None and self.worker.stdout is not None
        self.worker.stdin.write(mission + "\n")
        self.worker.stdin.flush()
        answer = json.loads(self.worker.stdout.readline())
        return answer["steps"] / answer["seconds"]

    def cli_seconds(self, arguments: list[str]) -> float:
        with tempfile.TemporaryDirectory() as scratch:
            arguments = [a.replace("{scratch}", f"{scratch}/run") for a in arguments]
            started = time.perf_counter()
            self._run_cli(arguments)
            return time.perf_counter() - started

    def _run_cli(self, arguments: list[str]) -> None:
        subprocess.run(
            [sys.executable, "-m", "uvms_mission", *arguments],
            cwd=self.root,
            env=self.environment,
            capture_output=True,
            check=True,
        )

    def close(self) -> None:
        if self.worker.stdin is not None:
            self.worker.stdin.close()
        self.worker.wait(timeout=60)


def _summary(values: list[float], digits: int) -> str:
    return f"{statistics.median(values):.{digits}f} ({min(values):.{digits}f}-{max(values):.{digits}f})"


def main() -> None:
    """Run the benchmark and print one table for missions and one for the CLI."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="HEAD", help="git revision to compare against (default HEAD)")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--missions", default="", help="comma-separated names (default: every shipped mission)")
    parser.add_argument("--no-cli", action="store_true", help="skip the cold run")
    args = parser.parse_args()
    names = [n for n in args.missions.split(",") if n] or sorted(
        [p.stem for p in (REPO / "missions").glob("*.yaml")]
        + [f"variants/{p.stem}" for p in (REPO / "missions" / "variants").glob("*.yaml")]
    )
    names = [n if "/" not in n else f"missions/{n}.yaml" for n in names]
    with tempfile.TemporaryDirectory() as scratch:
        baseline_root = Path(scratch) / "baseline"
        subprocess.run(["git", "worktree", "add", "--detach", str(baseline_root), args.baseline], cwd=REPO, check=True)
        try:
            implementations = [
                Implementation("this code", REPO),
                Implementation(f"baseline {args.baseline}", baseline_root),
            ]
            print(f"steps/s, warm, median (min-max) of {args.repeat} runs; implementations alternate")
            print(f"| mission | {' | '.join(i.label for i in implementations)} | speed-up |")
            print("|---|" + "---:|" * (len(implementations) + 1))
            for name in names:
                rates: dict[str, list[float]] = {i.label: [] for i in implementations}
                for _ in range(args.repeat):
                    for implementation in implementations:
                        rates[implementation.label].append(implementation.steps_per_second(name))
                medians = [statistics.median(rates[i.label]) for i in implementations]
                cells = " | ".join(_summary(rates[i.label], 0) for i in implementations)
                label = Path(name).stem if name.endswith(".yaml") else name
                print(f"| {label} | {cells} | {medians[0] / medians[1]:.1f}x |", flush=True)
            if not args.no_cli:
                print(f"\nCold: a fresh process, whole command [s], median (min-max) of {args.repeat} runs")
                print(f"| command | {' | '.join(i.label for i in implementations)} |")
                print("|---|" + "---:|" * len(implementations))
                for label, arguments in CLI_COMMANDS.items():
                    times: dict[str, list[float]] = {i.label: [] for i in implementations}
                    for implementation in implementations:
                        implementation.cli_seconds(arguments)  # the kernels' disk cache filled
                    for _ in range(args.repeat):
                        for implementation in implementations:
                            times[implementation.label].append(implementation.cli_seconds(arguments))
                    print(
                        f"| `{label}` | {' | '.join(_summary(times[i.label], 2) for i in implementations)} |",
                        flush=True,
                    )
            for implementation in implementations:
                implementation.close()
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(baseline_root)], cwd=REPO, check=False)


if __name__ == "__main__":
    main()
