"""Start-up of the commands that simulate nothing: this code against a baseline, whole processes.

Each command runs in a fresh process (``python -m uvms_mission ...``), from the checkout's own
folder with ``PYTHONPATH`` pointing at it: this checkout, and a baseline revision checked out into
a temporary git worktree (default ``HEAD``; pass the commit before a change to see what it did).
Repetitions alternate between the two, so that both see the same (shared, noisy) machine; the
tables give the median with min and max of wall time to exit, and of the CPU time (user + system)
the process used, which a busy machine inflates less.

- warm: the package's bytecode is cached (every command after the first, as an installed
  package starts: pip compiles it at install);
- cold: the package's own modules compiled from source (the first command after an edit of a
  checkout); its ``__pycache__`` folders are removed before every run. Installed dependencies
  keep their bytecode in both.

The first row, ``python -c "import numpy, yaml, pydantic"``, is the floor the dependencies set;
the second adds what any typer command that validates with pydantic costs before its own code
runs: importing typer, one pydantic model built and used, the command parsed (``FLOOR_CLI``).

    python benchmarks/bench_startup.py [--baseline REV] [--repeat 9] [--no-cold]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).parent.parent
MIN_REPEAT = 7

FLOOR = "python -c 'import numpy, yaml, pydantic'"
FLOOR_CLI = """
import sys, numpy, yaml, pydantic, typer
class Model(pydantic.BaseModel):
    path: str
app = typer.Typer()
@app.command()
def validate(path: str) -> None:
    print("ok", Model(path=path).path)
@app.command()
def other() -> None:
    pass
app()
"""
COMMANDS = {
    FLOOR: ["-c", "import numpy, yaml, pydantic"],
    "the floor with typer and one pydantic model (a two-command typer app)": ["-c", FLOOR_CLI, "validate", "x"],
    "uvms validate missions/ex3.yaml": ["-m", "uvms_mission", "validate", "missions/ex3.yaml"],
    "uvms validate missions/sweeps/ex3_alignment_gain.yaml": [
        "-m",
        "uvms_mission",
        "validate",
        "missions/sweeps/ex3_alignment_gain.yaml",
    ],
    "uvms --help": ["-m", "uvms_mission", "--help"],
    "uvms tasks": ["-m", "uvms_mission", "tasks"],
    "uvms tasks alignment": ["-m", "uvms_mission", "tasks", "alignment"],
    "uvms schema": ["-m", "uvms_mission", "schema"],
}


class Checkout:
    """One implementation: a source tree run with ``PYTHONPATH`` at it."""

    def __init__(self, label: str, root: Path) -> None:
        self.label = label
        self.root = root
        # Whatever the shell says (PYTHONDONTWRITEBYTECODE): warm runs read and write bytecode.
        self.environment = {**os.environ, "PYTHONPATH": str(root), "COLUMNS": "120"}
        self.environment.pop("PYTHONDONTWRITEBYTECODE", None)
        self.environment.pop("PYTHONPYCACHEPREFIX", None)

    def seconds(self, arguments: list[str], cold: bool) -> tuple[float, float] | None:
        """Wall and CPU time of one fresh process running ``python ARGUMENTS`` in the checkout's folder.

        ``None`` when the command fails in the baseline (one it does not have yet); this code must
        run every command.
        """
        environment = self.environment
        if cold:
            for cache in (self.root / "uvms_mission").rglob("__pycache__"):
                shutil.rmtree(cache)
            environment = {**environment, "PYTHONDONTWRITEBYTECODE": "1"}
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        done = subprocess.run(
            [sys.executable, *arguments], cwd=self.root, env=environment, capture_output=True, check=False
        )
        elapsed = time.perf_counter() - started
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
        if done.returncode != 0:
            if self.root != REPO:
                return None
            raise SystemExit(f"{self.label}: python {' '.join(arguments)} failed:\n{done.stderr.decode()}")
        return elapsed, cpu


def _summary(values: list[float]) -> str:
    if not values:
        return "n/a (no such command)"
    return f"{statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})"


Times = dict[str, dict[str, list[float]]]  # command -> checkout -> seconds


def measure(checkouts: list[Checkout], repeat: int, cold: bool) -> tuple[Times, Times]:
    """Wall and CPU seconds of every command, by command and checkout; repetitions alternate between checkouts."""
    times: Times = {}
    cpu: Times = {}
    for label, arguments in COMMANDS.items():
        times[label] = {checkout.label: [] for checkout in checkouts}
        cpu[label] = {checkout.label: [] for checkout in checkouts}
        if not cold:
            for checkout in checkouts:
                checkout.seconds(arguments, cold=False)  # bytecode written
        for _ in range(repeat):
            for checkout in checkouts:
                seconds = checkout.seconds(arguments, cold)
                if seconds is not None:
                    times[label][checkout.label].append(seconds[0])
                    cpu[label][checkout.label].append(seconds[1])
    return times, cpu


def print_table(title: str, checkouts: list[Checkout], times: Times) -> None:
    """One markdown table: median (min-max) per checkout, and the ratio of the medians."""
    print(f"\n{title}")
    print(f"| command | {' | '.join(f'{c.label} [s]' for c in checkouts)} | baseline / this |")
    print("|---|" + "---:|" * (len(checkouts) + 1))
    for label, by_checkout in times.items():
        cells = " | ".join(_summary(by_checkout[c.label]) for c in checkouts)
        medians = [statistics.median(by_checkout[c.label]) if by_checkout[c.label] else None for c in checkouts]
        ratio = "" if None in medians else f"{medians[1] / medians[0]:.2f}x"  # type: ignore[operator]
        print(f"| `{label}` | {cells} | {ratio} |", flush=True)
    floor = {c.label: statistics.median(times[FLOOR][c.label]) for c in checkouts}
    validate = {c.label: statistics.median(times["uvms validate missions/ex3.yaml"][c.label]) for c in checkouts}
    above = ", ".join(f"{c.label} {validate[c.label] - floor[c.label]:.3f} s" for c in checkouts)
    print(f"\n`uvms validate missions/ex3.yaml` above the floor, medians: {above}")


def main() -> None:
    """Check the baseline out, time both, print a warm and a cold table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="HEAD", help="git revision to compare against (default HEAD)")
    parser.add_argument("--repeat", type=int, default=9, help=f"runs per command and checkout (at least {MIN_REPEAT})")
    parser.add_argument("--no-cold", action="store_true", help="only the warm table")
    args = parser.parse_args()
    if args.repeat < MIN_REPEAT:
        parser.error(f"--repeat must be at least {MIN_REPEAT}")
    with tempfile.TemporaryDirectory(prefix="uvms-bench-startup-") as scratch:
        baseline_root = Path(scratch) / "baseline"
        subprocess.run(
            ["git", "worktree", "add", "--detach", "--quiet", str(baseline_root), args.baseline], cwd=REPO, check=True
        )
        try:
            checkouts = [Checkout("this code", REPO), Checkout(f"baseline {args.baseline}", baseline_root)]
            print(f"whole process, fresh each run, median (min-max) of {args.repeat} runs; checkouts alternate")
            warm_wall, warm_cpu = measure(checkouts, args.repeat, cold=False)
            print_table("warm (the package's bytecode cached), wall time", checkouts, warm_wall)
            print_table("warm, CPU time (user + system)", checkouts, warm_cpu)
            if not args.no_cold:
                cold_wall, cold_cpu = measure(checkouts, args.repeat, cold=True)
                print_table("cold (the package's modules compiled from source), wall time", checkouts, cold_wall)
                print_table("cold, CPU time (user + system)", checkouts, cold_cpu)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(baseline_root)], cwd=REPO, check=False)


if __name__ == "__main__":
    main()
