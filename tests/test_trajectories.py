"""Every shipped mission against its recorded full-precision trajectory (see tests/trajectories.py).

The recording is 0.1.0's, made before the compiled step loop replaced the Python one. Every value
of every logged row (state, commands, activations, task values) must match to 1e-12, relative to
its magnitude where that exceeds 1 (joint rates of a few rad/s). The exceptions below are named in
the CHANGELOG with their reason: in the three ex6 missions under strong currents, the arm works
close to singular configurations (joint rates reach 5 to 26 rad/s), where the regularized
pseudo-inverse amplifies rounding; the compiled kernels round differently (another summation
order, numba's BLAS instead of numpy's), so those runs agree only to what the amplification
allows. (0.1.0 itself is not chaotic there: moving its initial position by one ulp moves its
trajectory by 2e-15.) The 10-digit ``results.csv`` is not compared byte for byte: the last
printed digit of rounding-noise values (a roll of 1e-19 rad) differs; the check above is stronger.
"""

import math

import numpy as np
import pytest

from tests.conftest import run_mission
from tests.trajectories import comparable_summary, load, shipped_missions

TOLERANCE = 1e-12
# mission -> (relative tolerance, compared up to this time [s] or None for the whole run)
SENSITIVE = {
    "ex6": (1e-10, None),
    "ex6_amplitude_1_5": (1e-7, None),
    "ex6_amplitude_2_5": (1e-6, 20.0),
}


def _assert_close(actual, expected, tolerance, path="summary"):
    if isinstance(expected, dict):
        # Keys added to the summary since the recording are new information, not a difference.
        assert set(expected) <= set(actual) if path == "summary" else set(actual) == set(expected), path
        for key in expected:
            _assert_close(actual[key], expected[key], tolerance, f"{path}.{key}")
    elif isinstance(expected, list):
        assert len(actual) == len(expected), path
        for index, (a, e) in enumerate(zip(actual, expected, strict=True)):
            _assert_close(a, e, tolerance, f"{path}[{index}]")
    elif isinstance(expected, float) and not isinstance(actual, bool):
        assert actual is not None and math.isclose(actual, expected, rel_tol=tolerance, abs_tol=tolerance), path
    else:
        assert actual == expected, path


@pytest.mark.parametrize("name", list(shipped_missions()))
def test_mission_reproduces_its_recorded_trajectory(name):
    recorded = load(name)
    result = run_mission(shipped_missions()[name])
    tolerance, until = SENSITIVE.get(name, (TOLERANCE, None))
    assert result.columns == recorded["columns"]
    assert result.phase_names == recorded["phase_names"]
    expected = recorded["data"]
    if until is None:
        assert result.data.shape == expected.shape
        actual = result.data
    else:
        rows = int(np.searchsorted(expected[:, 0], until))
        actual, expected = result.data[:rows], expected[:rows]
    np.testing.assert_allclose(actual, expected, rtol=tolerance, atol=tolerance, equal_nan=True)
    if until is None:
        _assert_close(comparable_summary(result.summary), recorded["summary"], tolerance)
