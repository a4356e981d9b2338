"""Cost of one dynamic-plant step (``uvms_mission.dynamics.plant.advance``) beside a kinematic mission step.

The plant alone, against a budget of a dynamic-plant step at most 1.3x a kinematic one: the warm
cost of one ``advance`` call (compiled, called from Python, so an upper bound of its cost inside
the compiled loop) for each shipped profile and sub-step count, next to the warm cost of one step
of a shipped mission (``simulate``, whose step already includes the kinematic plant). The ratio
inside the loop is ``bench_missions.py``'s: ex6 against ``variants/ex6_dynamic``, the same mission
on the dynamic plant. Warm: kernels loaded and one pass done before timing; each repetition times
a block of steps (median, min, max per step). Cold: a fresh process that loads (or compiles) the
plant kernel and makes its first call.

``--compile``: only the cold compile of the plant unit (``advance`` and the kernels it calls),
each repetition a fresh process with its own empty kernel cache (``XDG_CACHE_HOME`` and
``NUMBA_CACHE_DIR`` in a temporary folder); with ``--baseline REV`` that revision (checked out
into a temporary git worktree, run with ``PYTHONPATH``) alternates with this code, so both see
the same machine.

    python benchmarks/bench_plant.py [--repeat 5] [--mission ex6] [--markdown]
    python benchmarks/bench_plant.py --compile [--baseline REV] [--repeat 5]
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

import numpy as np

REPO = Path(__file__).parent.parent
STEPS = 2000
COLD = r"""
import time
started, cpu = time.perf_counter(), time.process_time()
import numpy as np
from uvms_mission.base import jit
jit.activate()
from uvms_mission.dynamics.plant import advance, pack_plant, plant_columns
from uvms_mission.dynamics.profile import DynamicPlant
from uvms_mission.formats.vehicle_file import load_vehicle_profile
plant = DynamicPlant(load_vehicle_profile("rexrov"))
parameters, integers, state = pack_plant(plant, 7)
advance(parameters, integers, state, np.zeros(6), np.zeros(7), np.zeros(13), np.zeros(3), 0.005,
        np.empty(6), np.empty(7), np.empty(13), np.empty(len(plant_columns(plant))))
print(time.perf_counter() - started, time.process_time() - cpu)
"""


def _plant_block(plant, joints: int = 7) -> float:
    from uvms_mission.dynamics.plant import advance, pack_plant, plant_columns

    parameters, integers, state = pack_plant(plant, joints)
    pose, q = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]), np.zeros(joints)
    command = np.zeros(joints + 6)
    command[joints : joints + 3] = [0.2, -0.1, 0.05]
    outputs = (np.empty(6), np.empty(joints), np.empty(joints + 6), np.empty(len(plant_columns(plant))))
    started = time.perf_counter()
    for step in range(STEPS):
        current = np.array([0.5 * np.sin(step * 0.0157), 0.5 * np.sin(step * 0.0157), 0.0])
        advance(parameters, integers, state, pose, q, command, current, 0.005, *outputs)
        pose[:] = outputs[0]
        q[:] = outputs[1]
    return (time.perf_counter() - started) / STEPS


def _cold_compile(root: Path) -> tuple[float, float]:
    """Wall and CPU seconds from a fresh process with an empty kernel cache to the first ``advance`` call."""
    with tempfile.TemporaryDirectory(prefix="bench-plant-cache-") as cache:
        environment = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "UVMS_MISSION_"))}
        environment.update(XDG_CACHE_HOME=cache, NUMBA_CACHE_DIR=str(Path(cache) / "numba"), PYTHONPATH=str(root))
        done = subprocess.run(
            [sys.executable, "-c", COLD], capture_output=True, text=True, check=True, cwd=root, env=environment
        )
    wall, cpu = done.stdout.split()
    return float(wall), float(cpu)


def compile_side_by_side(baseline: str | None, repeat: int) -> None:
    """Print the cold compile of the plant unit, wall and CPU time: median, min, max per implementation.

    The CPU time of the process is the steadier figure on a shared machine (compiling is single-threaded).
    """
    roots = {"this code": REPO}
    if baseline:
        folder = Path(tempfile.mkdtemp(prefix="bench-plant-baseline-"))
        subprocess.run(["git", "worktree", "add", "--detach", str(folder), baseline], cwd=REPO, check=True)
        roots[f"baseline {baseline}"] = folder
    samples: dict[str, list[tuple[float, float]]] = {label: [] for label in roots}
    try:
        for _ in range(repeat):
            for label, root in roots.items():  # alternate: both see the same machine
                samples[label].append(_cold_compile(root))
                print(f"{label}: wall, CPU {samples[label][-1]}", file=sys.stderr, flush=True)
    finally:
        for root in roots.values():
            if root != REPO:
                subprocess.run(["git", "worktree", "remove", "--force", str(root)], cwd=REPO, check=False)
    print("| cold compile of the plant unit [s] | wall median | min | max | CPU median | min | max |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for label, pairs in samples.items():
        cells = [
            f"{statistics.median(values):.2f} | {min(values):.2f} | {max(values):.2f}"
            for values in ([wall for wall, _ in pairs], [cpu for _, cpu in pairs])
        ]
        print(f"| {label} | " + " | ".join(cells) + " |")


def _stats(samples: list[float]) -> str:
    micro = [sample * 1e6 for sample in samples]
    return f"{statistics.median(micro):8.2f} | {min(micro):8.2f} | {max(micro):8.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--mission", default="ex6")
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--compile", action="store_true", help="only the cold compile of the plant unit")
    parser.add_argument("--baseline", default=None, help="with --compile: a git revision to compare against")
    arguments = parser.parse_args()
    if arguments.compile:
        compile_side_by_side(arguments.baseline, arguments.repeat)
        return

    from uvms_mission import api
    from uvms_mission.base import jit
    from uvms_mission.dynamics.profile import DynamicPlant
    from uvms_mission.formats.vehicle_file import load_vehicle_profile
    from uvms_mission.simulation.simulate import simulate

    jit.activate()
    plan = api.compile(api.load(REPO / "missions" / f"{arguments.mission}.yaml"))
    simulate(plan)
    cases = {}
    for name in ("bluerov2_heavy", "rexrov"):
        for sub_steps in (1, 4):
            cases[f"plant advance, {name}, sub_steps {sub_steps}"] = DynamicPlant(load_vehicle_profile(name), sub_steps)
    for plant in cases.values():
        _plant_block(plant)  # compile or load, warm
    rows: dict[str, list[float]] = {f"{arguments.mission} step (kinematic plant), simulate": []}
    rows.update({label: [] for label in cases})
    for _ in range(arguments.repeat):
        result = simulate(plan)
        rows[f"{arguments.mission} step (kinematic plant), simulate"].append(
            result.summary["wall_time_s"] / result.summary["steps"]
        )
        for label, plant in cases.items():
            rows[label].append(_plant_block(plant))
    cold = [
        float(
            subprocess.run(
                [sys.executable, "-c", COLD], capture_output=True, text=True, check=True, cwd=REPO
            ).stdout.split()[0]
        )
        for _ in range(max(1, arguments.repeat // 2))
    ]
    separator = "|" if arguments.markdown else " "
    print(f"{separator} warm, per step [us] {separator} median {separator} min {separator} max {separator}")
    if arguments.markdown:
        print("|---|---:|---:|---:|")
    for label, samples in rows.items():
        print(f"{separator} {label} {separator} {_stats(samples).replace('|', separator)} {separator}")
    print(f"cold: fresh process to the first advance call [s]: median {statistics.median(cold):.2f}, "
          f"min {min(cold):.2f}, max {max(cold):.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
