"""Every shipped mission against its recorded full-precision trajectory (see tests/trajectories.py).

A change to the numeric code must keep these to 1e-12 (state, commands, activations, task values);
a deliberate difference is recorded anew and named in the CHANGELOG.
"""

import hashlib
import math

import numpy as np
import pytest

from tests.conftest import run_mission
from tests.trajectories import comparable_summary, load, shipped_missions
from uvms_mission.results import results_csv_text

TOLERANCE = 1e-12
# Missions whose results.csv may differ in its last printed digit from the recorded one, and why
# (each also named in the CHANGELOG). Empty: every shipped mission is byte for byte the same.
CSV_DIFFERENCES: dict[str, str] = {}


def _assert_close(actual, expected, path="summary"):
    if isinstance(expected, dict):
        # Keys added to the summary since the recording are new information, not a difference.
        assert set(expected) <= set(actual) if path == "summary" else set(actual) == set(expected), path
        for key in expected:
            _assert_close(actual[key], expected[key], f"{path}.{key}")
    elif isinstance(expected, list):
        assert len(actual) == len(expected), path
        for index, (a, e) in enumerate(zip(actual, expected, strict=True)):
            _assert_close(a, e, f"{path}[{index}]")
    elif isinstance(expected, float) and not isinstance(actual, bool):
        assert actual is not None and math.isclose(actual, expected, rel_tol=0, abs_tol=TOLERANCE), path
    else:
        assert actual == expected, path


@pytest.mark.parametrize("name", list(shipped_missions()))
def test_mission_reproduces_its_recorded_trajectory(name):
    recorded = load(name)
    result = run_mission(shipped_missions()[name])
    assert result.columns == recorded["columns"]
    assert result.phase_names == recorded["phase_names"]
    assert result.data.shape == recorded["data"].shape
    np.testing.assert_allclose(result.data, recorded["data"], rtol=0, atol=TOLERANCE, equal_nan=True)
    _assert_close(comparable_summary(result.summary), recorded["summary"])
    if name not in CSV_DIFFERENCES:
        assert hashlib.sha256(results_csv_text(result).encode()).hexdigest() == recorded["csv_sha256"]
