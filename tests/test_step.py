"""The step loop's logged row (a unit over the arrays it reads): each source, and what may not be NaN."""

import math

import numpy as np
import pytest

from uvms_mission.models.kinematics import new_snapshot
from uvms_mission.simulation.run_result import ColumnSource
from uvms_mission.simulation.step import log_row

JOINTS = 2
SOURCES = [  # (source, index) of each column
    (ColumnSource.TIME, 0),
    (ColumnSource.PHASE, 0),
    (ColumnSource.POSE, 2),
    (ColumnSource.JOINT, 1),
    (ColumnSource.JOINT_RATE, 0),
    (ColumnSource.VEHICLE_RATE, 5),
    (ColumnSource.ALTITUDE, 0),
    (ColumnSource.TOOL_POSITION, 1),
    (ColumnSource.VELOCITY_SCALE, 0),
    (ColumnSource.DISTURBANCE, 3),
    (ColumnSource.MEASURED, 4),
    (ColumnSource.ACTIVATION, 1),
    (ColumnSource.VALUE, 0),
    (ColumnSource.PLANT, 2),
    (ColumnSource.TPIK2_ACTIVATION, 0),
]


@pytest.fixture(params=["python", "compiled"])
def write(request):
    """The unit as plain Python and compiled (the step loop's form)."""
    function = log_row.py_func if request.param == "python" else log_row.dispatcher()
    return lambda **changes: _write(function, **changes)


def _write(function, altitude=1.5, values=(0.25, 0.5), pose_z=-30.0):
    snapshot = new_snapshot(JOINTS)
    snapshot.q[:] = [0.1, 0.2]
    snapshot.pose[:] = [1.0, 2.0, pose_z, 0.0, 0.0, 0.3]
    snapshot.measured_velocity[:] = np.arange(6) / 10
    snapshot.wTt[:3, 3] = [4.0, 5.0, 6.0]
    row = np.zeros(len(SOURCES))
    failed = function(
        np.array([source for source, _ in SOURCES], dtype=np.int64),
        np.array([index for _, index in SOURCES], dtype=np.int64),
        np.array([6, 8, 0], dtype=np.int64),  # rows of tasks 0, 1 and of TPIK 2's top task (2)
        np.array([8, 10, 6], dtype=np.int64),
        2,
        snapshot,
        0.75,
        altitude,
        1,
        np.arange(JOINTS + 6, dtype=np.float64) + 0.5,
        0.8,
        np.array([0.0, 0.0, 0.0, 0.04, 0.0, 0.0]),
        np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.0, 0.9, 0.3]),
        np.array(values, dtype=np.float64),
        np.array([0.0, 0.0, 12.5]),
        row,
    )
    return failed, row


def test_every_column_is_read_from_its_source(write):
    failed, row = write()
    assert failed == -1
    expected = [0.75, 1.0, -30.0, 0.2, 0.5, 7.5, 1.5, 5.0, 0.8, 0.04, 0.4, 0.9, 0.25, 12.5, 0.6]
    np.testing.assert_array_equal(row, expected)


def test_a_missing_altitude_or_task_value_is_logged_as_nan_and_is_no_error(write):
    failed, row = write(altitude=math.nan, values=(math.nan, 0.5))
    assert failed == -1
    assert math.isnan(row[6]) and math.isnan(row[12])


def test_the_first_value_that_may_not_be_nan_or_infinite_is_reported_and_the_row_written_whole(write):
    failed, row = write(values=(math.inf, 0.5), pose_z=math.nan)
    assert failed == 2  # the pose's z, before the infinite value
    assert row[0] == 0.75 and row[-1] == 0.6 and math.isinf(row[12])
