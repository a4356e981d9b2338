"""Full-precision trajectories of every shipped mission, recorded as test data.

``python -m tests.trajectories --record`` runs each mission of ``missions/`` and
``missions/variants/`` and stores its logged table (every column, float64, not the 10-digit CSV),
its phase names and its summary (less the machine-dependent wall time) in
``tests/data/trajectories/<name>.npz``. ``tests/test_trajectories.py`` holds the code to them.
Record only on purpose: a refactor must reproduce these numbers, not replace them.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

REPO = Path(__file__).parent.parent
DATA = Path(__file__).parent / "data" / "trajectories"
MACHINE_KEYS = ("wall_time_s", "startup_s", "provenance")  # provenance: time, host, versions


def shipped_missions() -> dict[str, Path]:
    """Every shipped mission file by name (``ex3``, ``ex3_tool_only``...)."""
    files = sorted((REPO / "missions").glob("*.yaml")) + sorted((REPO / "missions" / "variants").glob("*.yaml"))
    return {path.stem: path for path in files}


def comparable_summary(summary: dict) -> dict:
    """The summary without the keys that depend on the machine."""
    return {key: value for key, value in summary.items() if key not in MACHINE_KEYS}


def record(names: list[str] | None = None) -> None:
    """Run the missions and write their trajectories."""
    from uvms_mission import api

    DATA.mkdir(parents=True, exist_ok=True)
    for name, path in shipped_missions().items():
        if names and name not in names:
            continue
        result = api.run(path)
        np.savez_compressed(
            DATA / f"{name}.npz",
            columns=np.array(result.columns),
            phase_names=np.array(result.phase_names),
            data=result.data,
            summary=np.array(json.dumps(comparable_summary(result.summary))),
        )
        print(f"recorded {name}: {result.data.shape[0]} rows x {result.data.shape[1]} columns")


def load(name: str) -> dict:
    """A recorded mission: ``columns``, ``phase_names``, ``data``, ``summary``."""
    with np.load(DATA / f"{name}.npz") as stored:
        return {
            "columns": [str(c) for c in stored["columns"]],
            "phase_names": [str(p) for p in stored["phase_names"]],
            "data": stored["data"],
            "summary": json.loads(str(stored["summary"])),
        }


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--record", action="store_true", help="run the missions and overwrite the stored data")
    parser.add_argument("names", nargs="*", help="only these missions")
    arguments = parser.parse_args()
    if not arguments.record:
        parser.error("nothing to do without --record")
    record(arguments.names)
