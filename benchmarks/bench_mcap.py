"""What writing the MCAP file adds to a run: ``uvms run`` without and with ``--mcap``, side by side.

Both variants run in one invocation, repetitions alternating, so that both see the same (shared,
noisy) machine. Timings:

- warm: in one process with the kernels loaded and one run of each variant done, ``api.run`` of
  the mission into a run folder (simulation, results, scene) without and with the MCAP file
  (``more_files=run_mcap_files``): wall time of the call; and the MCAP file alone
  (``run_mcap_files`` on the finished run), the least noisy measure of what it adds;
- cold: a fresh process for ``uvms run MISSION -q -o DIR --force`` and the same with ``--mcap``
  (start-up, loading the cached kernels, importing the Foxglove SDK, the run, the folder): wall time
  to exit; and ``uvms export DIR`` alone.

Each table gives the median with min and max, and the overhead of the median.

    python benchmarks/bench_mcap.py [--repeat 7] [--missions ex3,ex4,ex6] [--markdown]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).parent.parent


def _summary(values: list[float], digits: int = 3) -> str:
    return f"{statistics.median(values):.{digits}f} ({min(values):.{digits}f}-{max(values):.{digits}f})"


def _overhead(without: list[float], with_mcap: list[float]) -> str:
    return f"{100.0 * (statistics.median(with_mcap) / statistics.median(without) - 1.0):+.1f} %"


def warm(
    missions: list[str], repeat: int, scratch: Path
) -> list[tuple[str, int, list[float], list[float], list[float]]]:
    from uvms_mission import api
    from uvms_mission.export import run_mcap_files
    from uvms_mission.runs.results import effective_mission_text
    from uvms_mission.runs.scene import scene_description

    rows = []
    for name in missions:
        mission = api.load(REPO / "missions" / f"{name}.yaml")
        plan = api.compile(mission)
        folder = scratch / name

        def once(more_files, mission=mission, folder=folder):
            started = time.perf_counter()
            result = api.run(mission, output=folder, force=True, more_files=more_files)
            return time.perf_counter() - started, result

        _, result = once(None)
        once(run_mcap_files)  # warm both paths (the SDK imported, the kernels loaded)
        text, scene = effective_mission_text(mission.record()), scene_description(plan, result)
        without, with_mcap, alone = [], [], []
        for _ in range(repeat):
            without.append(once(None)[0])
            with_mcap.append(once(run_mcap_files)[0])
            started = time.perf_counter()
            run_mcap_files(result, text, scene)
            alone.append(time.perf_counter() - started)
        rows.append((name, len(result.data), without, with_mcap, alone))
    return rows


def _cli(arguments: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "uvms_mission", *arguments], check=True, cwd=REPO, capture_output=True)
    return time.perf_counter() - started


def cold(mission: str, repeat: int, scratch: Path) -> tuple[list[float], list[float], list[float]]:
    folder = str(scratch / f"cold-{mission}")
    base = ["run", f"missions/{mission}.yaml", "-q", "-o", folder, "--force"]
    _cli(base)
    _cli([*base, "--mcap"])
    without, with_mcap, export = [], [], []
    for _ in range(repeat):
        without.append(_cli(base))
        with_mcap.append(_cli([*base, "--mcap"]))
        export.append(_cli(["export", folder, "-o", str(scratch / "export.mcap")]))
    return without, with_mcap, export


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--missions", default="ex3,ex4,ex6")
    parser.add_argument("--cold-mission", default="ex3")
    parser.add_argument("--markdown", action="store_true", help="print the tables as Markdown")
    options = parser.parse_args()
    missions = [name for name in options.missions.split(",") if name]
    with tempfile.TemporaryDirectory() as scratch_name:
        scratch = Path(scratch_name)
        warm_rows = warm(missions, options.repeat, scratch)
        cold_rows = cold(options.cold_mission, options.repeat, scratch)
    separator = " | " if options.markdown else "  "
    print(f"warm api.run into a run folder, {options.repeat} alternating repetitions [s]")
    header = ["mission", "rows", "without MCAP", "with MCAP", "overhead", "MCAP alone", "alone / without"]
    print(separator.join(header))
    if options.markdown:
        print("|".join(["---", *["---:"] * 6]))
    for name, rows, without, with_mcap, alone in warm_rows:
        share = f"{100.0 * statistics.median(alone) / statistics.median(without):.1f} %"
        cells = [name, str(rows), _summary(without), _summary(with_mcap), _overhead(without, with_mcap)]
        print(separator.join([*cells, _summary(alone), share]))
    without, with_mcap, export = cold_rows
    print()
    print(f"cold commands (fresh process), {options.repeat} alternating repetitions [s]")
    print(separator.join(["command", "wall time", "overhead"]))
    if options.markdown:
        print("|".join(["---", "---:", "---:"]))
    mission = f"missions/{options.cold_mission}.yaml"
    print(separator.join([f"`uvms run {mission}`", _summary(without), ""]))
    print(separator.join([f"`uvms run {mission} --mcap`", _summary(with_mcap), _overhead(without, with_mcap)]))
    print(separator.join(["`uvms export RUN_DIR`", _summary(export), ""]))


if __name__ == "__main__":
    main()
