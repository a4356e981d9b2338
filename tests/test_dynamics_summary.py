"""Summary figures from the plant's logged columns."""

import numpy as np
import pytest

from uvms_mission.dynamics.summary import peak_thrust, plant_summary, saturated_fraction, tracking_rms


def test_tracking_rms_per_axis():
    errors = np.zeros((4, 6))
    errors[:, 0] = [1.0, -1.0, 1.0, -1.0]
    errors[:, 5] = [0.0, 0.0, 0.0, 2.0]
    rms = tracking_rms(errors)
    assert rms["vx"] == 1.0 and rms["wz"] == 1.0 and rms["vy"] == 0.0


def test_saturated_fraction_counts_rows_with_any_saturated_thruster():
    flags = np.array([[0, 0], [1, 0], [1, 1], [0, 0]], dtype=float)
    assert saturated_fraction(flags) == 0.5
    assert saturated_fraction(np.zeros((0, 2))) == 0.0


def test_peak_thrust_is_the_largest_magnitude_and_its_thruster():
    thrusts = np.array([[1.0, -3.0], [2.5, 0.0]])
    assert peak_thrust(thrusts, ["a", "b"]) == (3.0, "b")


def test_plant_summary_reads_the_named_columns():
    rows = 5
    columns = {f"velocity_error_{axis}": np.full(rows, 0.1) for axis in ("vx", "vy", "vz", "wx", "wy", "wz")}
    columns |= {"thrust.t1": np.arange(rows, dtype=float), "saturated.t1": np.array([0, 0, 0, 1, 1.0])}
    summary = plant_summary(columns, ["t1"])
    assert summary["tracking_rms"]["vz"] == pytest.approx(0.1)
    assert summary["saturated_fraction"] == 0.4
    assert summary["peak_thrust_N"] == 4.0 and summary["peak_thrust_thruster"] == "t1"
