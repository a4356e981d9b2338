"""Shared fixtures: reference vectors (from ../shared when present, else the copies in tests/data)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

TESTS = Path(__file__).parent
REPO = TESTS.parent
SHARED_VECTORS = REPO.parent / "shared" / "vectors"


def reference_file(name: str) -> Path:
    shared = SHARED_VECTORS / name
    return shared if shared.is_file() else TESTS / "data" / name


@pytest.fixture(scope="session")
def icat_reference() -> dict:
    return json.loads(reference_file("icat_reference.json").read_text())


@pytest.fixture(scope="session")
def kinematics_reference() -> dict:
    return json.loads(reference_file("kinematics_reference.json").read_text())


def relative_error(actual, expected) -> float:
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    scale = np.linalg.norm(expected)
    return float(np.linalg.norm(actual - expected) / (scale if scale > 0 else 1.0))


def changed_copy(source: Path, change, target: Path) -> Path:
    """``source`` (YAML) read, changed in place by ``change(data)`` and written to ``target``."""
    import yaml

    data = yaml.safe_load(source.read_text())
    change(data)
    target.write_text(yaml.safe_dump(data, sort_keys=False))
    return target


_MISSION_RUNS: dict = {}


def run_mission(path, overrides=()):
    """``api.run`` once per (mission, overrides) for the whole session: runs are deterministic."""
    from uvms_mission import api

    key = (str(path), tuple(overrides))
    if key not in _MISSION_RUNS:
        _MISSION_RUNS[key] = api.run(path, overrides=list(overrides))
    return _MISSION_RUNS[key]
