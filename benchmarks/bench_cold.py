"""Compiling: the first run from an empty kernel cache, and what later changes cost; this code against a baseline.

Every timing is a whole command in a fresh process, with its own empty cache folder
(``XDG_CACHE_HOME`` and ``NUMBA_CACHE_DIR`` point into a temporary folder), so nothing is shared
with the user's cache or between repetitions. Both implementations run in one invocation,
alternating, on the same (shared, noisy) machine; the baseline is a revision checked out into a
temporary git worktree and run with ``PYTHONPATH``.

- ``first run``: ``uvms run missions/ex3.yaml`` with an empty cache (wall time to exit);
- ``new kind``: after ex3 ran (cache warm), ex3 with another seafloor (a heightmap), another
  integrator (``exp``) and a current (a disturbance): the extra wall time over a warm ex3 run;
- ``first dynamic run``: ``uvms run missions/variants/ex6_dynamic.yaml`` (the dynamic plant,
  parallel coordination, a current) for 1 s with an empty cache (wall time to exit);
- ``all kernels``: every shipped mission run once, in order, from an empty cache (the sum of the
  ``startup_s`` in their summaries: what CI spends compiling); then each once more, warm, and
  the difference of the sums: the compiling alone, without what every run's start-up costs
  anyway (importing numba, loading the cached kernels);
- ``edit elsewhere``: a copy of the package with a help text of the command line edited, after the
  original ran: the start-up of a run (``startup_s``).

    python benchmarks/bench_cold.py [--baseline REV] [--repeat 3] [--only first,dynamic,new,all,edit]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).parent.parent
NEW_KINDS = [
    "simulation.integrator=exp",
    "disturbances=[{type: constant, amplitude: [0.05, 0, 0, 0, 0, 0], frame: world}]",
]


def _heightmap_site(folder: Path) -> Path:
    """The course site with its floor as a heightmap grid (the same level, a gentle slope)."""
    import yaml

    site = yaml.safe_load((REPO / "uvms_mission" / "data" / "sites" / "robust_site.yaml").read_text())
    site["name"] = "robust_site_heightmap"
    site["seafloor"] = {"type": "heightmap", "file": "grid.csv", "origin": [-20.0, -20.0], "spacing": [1.0, 1.0]}
    rows = [",".join(f"{-39.57 + 0.002 * (i + j):.4f}" for i in range(100)) for j in range(100)]
    (folder / "grid.csv").write_text("\n".join(rows) + "\n")
    path = folder / "robust_site_heightmap.yaml"
    path.write_text(yaml.safe_dump(site))
    return path


def _environment(cache: Path, root: Path) -> dict[str, str]:
    environment = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "UVMS_MISSION_"))}
    environment.update(XDG_CACHE_HOME=str(cache), NUMBA_CACHE_DIR=str(cache / "numba"), PYTHONPATH=str(root))
    return environment


def _uvms(root: Path, cache: Path, *arguments: str) -> tuple[float, dict]:
    """Wall time [s] of one ``uvms`` command in a fresh process, and the run's summary (if it wrote one)."""
    output = Path(tempfile.mkdtemp(prefix="bench-cold-run-"))
    command = [sys.executable, "-m", "uvms_mission", *arguments, "-q", "-o", str(output / "run")]
    started = time.perf_counter()
    done = subprocess.run(command, cwd=root, env=_environment(cache, root), capture_output=True, text=True)
    elapsed = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(arguments)} failed in {root}:\n{done.stderr}")
    summary_file = output / "run" / "summary.json"
    summary = json.loads(summary_file.read_text()) if summary_file.is_file() else {}
    shutil.rmtree(output, ignore_errors=True)
    return elapsed, summary


def first_run(root: Path) -> float:
    with tempfile.TemporaryDirectory(prefix="bench-cold-cache-") as cache:
        return _uvms(root, Path(cache), "run", "missions/ex3.yaml")[0]


def first_dynamic_run(root: Path) -> float:
    with tempfile.TemporaryDirectory(prefix="bench-cold-cache-") as cache:
        arguments = ["run", "missions/variants/ex6_dynamic.yaml", "--set", "simulation.duration=1"]
        return _uvms(root, Path(cache), *arguments)[0]


def new_kind(root: Path) -> float:
    with tempfile.TemporaryDirectory(prefix="bench-cold-cache-") as cache:
        _uvms(root, Path(cache), "run", "missions/ex3.yaml")
        warm = _uvms(root, Path(cache), "run", "missions/ex3.yaml")[0]
        arguments = ["run", "missions/ex3.yaml", "--set", f"environment={_heightmap_site(Path(cache))}"]
        for override in NEW_KINDS:
            arguments += ["--set", override]
        return _uvms(root, Path(cache), *arguments)[0] - warm


def all_kernels(root: Path) -> dict[str, float]:
    missions = sorted(str(path.relative_to(root)) for path in (root / "missions").glob("*.yaml"))
    totals = {"all": 0.0, "warm": 0.0}
    with tempfile.TemporaryDirectory(prefix="bench-cold-cache-") as cache:
        for name in totals:  # from the empty cache, then again with every kernel cached
            for mission in missions:
                _, summary = _uvms(root, Path(cache), "run", mission, "--set", "simulation.duration=1")
                totals[name] += float(summary.get("startup_s", 0.0))
    return {"all": totals["all"], "compiling": totals["all"] - totals["warm"]}


def edit_elsewhere(root: Path) -> float:
    with tempfile.TemporaryDirectory(prefix="bench-cold-cache-") as cache, tempfile.TemporaryDirectory() as copy:
        _uvms(root, Path(cache), "run", "missions/ex3.yaml")
        edited = Path(copy)
        shutil.copytree(root / "uvms_mission", edited / "uvms_mission", ignore=shutil.ignore_patterns("__pycache__"))
        shutil.copytree(root / "missions", edited / "missions")
        app = edited / "uvms_mission" / "cli" / "app.py"
        app.write_text(app.read_text() + "\n# an edited help text\nEDITED = 'yes'\n")
        return float(_uvms(edited, Path(cache), "run", "missions/ex3.yaml")[1].get("startup_s", float("nan")))


MEASURES: dict[str, Callable[[Path], float | dict[str, float]]] = {
    "first": first_run,
    "dynamic": first_dynamic_run,
    "new": new_kind,
    "all": all_kernels,
    "edit": edit_elsewhere,
}
LABELS = {
    "first": "first `uvms run missions/ex3.yaml`, empty cache, whole command [s]",
    "dynamic": "first `uvms run missions/variants/ex6_dynamic.yaml` (1 s), empty cache, whole command [s]",
    "new": "a new seafloor, integrator and disturbance after ex3 ran, extra [s]",
    "all": "every shipped mission from an empty cache, kernel start-up summed [s]",
    "compiling": "the same, less their warm start-up (the compiling alone) [s]",
    "edit": "start-up after an edit to a module without kernels [s]",
}


def _baseline(revision: str) -> Path:
    folder = Path(tempfile.mkdtemp(prefix="bench-cold-baseline-"))
    subprocess.run(["git", "worktree", "add", "--detach", str(folder), revision], cwd=REPO, check=True)
    return folder


def _cell(values: list[float]) -> str:
    return f"{statistics.median(values):.2f} ({min(values):.2f}-{max(values):.2f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default=None, help="a git revision to compare against")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", default=",".join(MEASURES), help="comma-separated: " + ",".join(MEASURES))
    arguments = parser.parse_args()
    roots = {"this code": REPO}
    if arguments.baseline:
        roots[f"baseline {arguments.baseline}"] = _baseline(arguments.baseline)
    results: dict[str, dict[str, list[float]]] = {name: {label: [] for label in roots} for name in LABELS}
    rows: list[str] = []
    try:
        for _ in range(arguments.repeat):
            for name in arguments.only.split(","):
                for label, root in roots.items():  # alternate: both see the same machine
                    measured = MEASURES[name](root)
                    for row, value in (measured if isinstance(measured, dict) else {name: measured}).items():
                        results[row][label].append(value)
                        if row not in rows:
                            rows.append(row)
                        print(f"{row} {label}: {value:.2f}", file=sys.stderr, flush=True)
    finally:
        for root in roots.values():
            if root != REPO:
                subprocess.run(["git", "worktree", "remove", "--force", str(root)], cwd=REPO, check=False)
    print("| what | " + " | ".join(roots) + " |")
    print("|---|" + "---:|" * len(roots))
    for row in rows:
        print(f"| {LABELS[row]} | " + " | ".join(_cell(results[row][label]) for label in roots) + " |")


if __name__ == "__main__":
    main()
