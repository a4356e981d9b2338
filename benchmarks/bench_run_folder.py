"""What the run folder's manifest costs: writing a run folder, and checking one for ``--force``, side by side.

The two variants run in one invocation, repetitions alternating, so that both see the same (shared,
noisy) machine:

- *without manifest*: as 0.1.x wrote a run folder (marker, then the files; the manifest write is
  replaced by nothing) and checked it (the fixed list of earlier versions' files);
- *with manifest*: as now (marker, manifest naming the entries, then the files; the check reads it).

Timings:

- warm: in one process, one folder of each variant written first; ``write_run`` of a run of ex3's
  size (``ROWS`` rows, ``results.csv`` as ``uvms run`` writes it) with ``force`` into the same
  folder (staging, swap, removal of the old run), and ``check_replaceable`` of that folder alone;
- cold: a fresh process that imports the package and writes one run folder (start-up included).

Each table gives the median with min and max [ms], and the overhead of the median.

    python benchmarks/bench_run_folder.py [--repeat 21] [--rows 337] [--markdown]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path
from typing import Any

REPO = Path(__file__).parent.parent
ROWS = 337  # ex3's rows of results.csv (60 s at dt 0.005, one row in 10)
COLUMNS = 80  # about ex3's columns

COLD = """
import sys, time
started = time.perf_counter()
import numpy as np
from uvms_mission.runs import folders as run_folders
from uvms_mission.runs.results import write_run
from uvms_mission.simulation.run_result import RunResult
if sys.argv[2] == "without":
    run_folders._write_manifest = lambda folder, entries: None
data = np.random.default_rng(0).normal(size=({rows}, {columns}))
data[:, 1] = 0.0
result = RunResult(["t", "phase", *(f"c{{i}}" for i in range({columns} - 2))], data, ["go"], {{"mission": "bench"}})
write_run(sys.argv[1], result, "name: bench\\n", force=True, extra={{"scene.json": "{{}}"}})
print(time.perf_counter() - started)
"""


def _summary(values: list[float]) -> str:
    return f"{statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})"


def _overhead(without: list[float], with_manifest: list[float]) -> str:
    return f"{100.0 * (statistics.median(with_manifest) / statistics.median(without) - 1.0):+.1f} %"


@contextmanager
def _variant(name: str) -> Any:
    from uvms_mission.runs import folders as run_folders

    original = run_folders._write_manifest
    if name == "without":
        run_folders._write_manifest = lambda folder, entries: None
    try:
        yield
    finally:
        run_folders._write_manifest = original


def _timed(action: Callable[[], object]) -> float:
    started = time.perf_counter()
    action()
    return 1000.0 * (time.perf_counter() - started)


def warm(repeat: int, rows: int, scratch: Path) -> dict[str, dict[str, list[float]]]:
    import numpy as np

    from uvms_mission.runs.folders import check_replaceable
    from uvms_mission.runs.results import write_run
    from uvms_mission.simulation.run_result import RunResult

    data = np.random.default_rng(0).normal(size=(rows, COLUMNS))
    data[:, 1] = 0.0
    result = RunResult(["t", "phase", *(f"c{i}" for i in range(COLUMNS - 2))], data, ["go"], {"mission": "bench"})
    extra = {"scene.json": "{}"}
    times: dict[str, dict[str, list[float]]] = {name: {"write": [], "check": []} for name in ("without", "with")}
    for name in times:
        with _variant(name):
            write_run(scratch / name, result, "name: bench\n", force=True, extra=extra)
    for _ in range(repeat):
        for name, measured in times.items():
            folder = scratch / name
            with _variant(name):
                measured["write"].append(_timed(lambda at=folder: write_run(at, result, "name: bench\n", True, extra)))
                measured["check"].append(_timed(lambda at=folder: check_replaceable(at, force=True)))
    return times


def cold(repeat: int, rows: int, scratch: Path) -> dict[str, list[float]]:
    script = COLD.format(rows=rows, columns=COLUMNS)
    times: dict[str, list[float]] = {"without": [], "with": []}
    for _ in range(repeat):
        for name, measured in times.items():
            done = subprocess.run(
                [sys.executable, "-c", script, str(scratch / f"cold-{name}"), name],
                check=True,
                capture_output=True,
                text=True,
                cwd=REPO,
            )
            measured.append(1000.0 * float(done.stdout))
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=21)
    parser.add_argument("--rows", type=int, default=ROWS)
    parser.add_argument("--markdown", action="store_true", help="print the tables as Markdown")
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory(dir=REPO) as scratch_name:  # on the repository's file system
        scratch = Path(scratch_name)
        warmed = warm(arguments.repeat, arguments.rows, scratch)
        started = cold(max(3, arguments.repeat // 3), arguments.rows, scratch)
    rows = [
        ("warm: write_run, force (staging, swap, removal)", warmed["without"]["write"], warmed["with"]["write"]),
        ("warm: check_replaceable (--force check)", warmed["without"]["check"], warmed["with"]["check"]),
        ("cold: fresh process, import + one write_run", started["without"], started["with"]),
    ]
    header = ("measure [ms]", "without manifest", "with manifest", "overhead")
    lines = [(name, _summary(a), _summary(b), _overhead(a, b)) for name, a, b in rows]
    if arguments.markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for line in lines:
            print("| " + " | ".join(line) + " |")
    else:
        widths = [max(len(str(row[i])) for row in [header, *lines]) for i in range(len(header))]
        for line in [header, *lines]:
            print("  ".join(str(cell).ljust(width) for cell, width in zip(line, widths, strict=True)))
    print(f"{arguments.rows} rows x {COLUMNS} columns; median (min-max) of {arguments.repeat} warm repetitions")


if __name__ == "__main__":
    main()
