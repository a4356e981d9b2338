from pathlib import Path

import numpy as np
import pytest

from uvms_mission import api
from uvms_mission.errors import OutputExistsError
from uvms_mission.runs.results import read_run, results_csv_text

ASSETS = Path(__file__).parent / "assets"
REPO = Path(__file__).parent.parent


@pytest.fixture(scope="module")
def small():
    return api.run(ASSETS / "small.yaml")


def test_waypoint_reached_and_phase_change(small):
    summary = small.summary
    assert summary["completed"] and summary["end_reason"] == "condition"
    go, stop = summary["phases"]
    assert go["entered_at"] == 0.0 and stop["entered_at"] > 0
    # The switch happens at the first logged step whose errors are below the thresholds.
    position, phases, t = small.column("x.position"), small.phases(), small.column("t")
    first_stop = phases.index("stop")
    assert position[first_stop] < 0.02
    assert phases[first_stop - 1] == "go"
    assert t[first_stop] == pytest.approx(stop["entered_at"], abs=1e-9)
    assert summary["end_time"] == pytest.approx(stop["entered_at"] + 2.0, abs=0.011)


def test_activation_ramp_is_continuous_and_reaches_one(small):
    t, hold = small.column("t"), small.column("A.hold")
    switch = small.summary["phases"][1]["entered_at"]
    before = t < switch - 1e-9
    assert np.all(hold[before] == 0.0)
    ramp = (t >= switch) & (t <= switch + 1.0 + 1e-9)
    assert np.max(np.abs(np.diff(hold[ramp]))) < 0.1
    assert np.all(np.diff(hold[ramp]) >= -1e-12)
    assert np.all(hold[t >= switch + 1.0 - 1e-9] == pytest.approx(1.0))
    position = small.column("A.position")
    assert np.all(position[t >= switch + 1.0 - 1e-9] == pytest.approx(0.0))


def test_vehicle_holds_still_after_the_ramp(small):
    t, speed = (
        small.column("t"),
        np.abs(small.data[:, [small.columns.index(c) for c in ("vx", "vy", "vz")]]).max(axis=1),
    )
    switch = small.summary["phases"][1]["entered_at"]
    assert np.all(speed[(t > switch + 1.0) & (t < t[-1])] < 1e-6)


def test_results_are_deterministic(small):
    again = api.run(ASSETS / "small.yaml")
    assert results_csv_text(again) == results_csv_text(small)


def test_run_directory_round_trip_and_no_overwrite(tmp_path):
    run_dir = tmp_path / "run"
    result = api.run(ASSETS / "small.yaml", overrides=["simulation.duration=1"], output=run_dir)
    columns, phases, summary = read_run(run_dir)
    assert set(phases) == {"go"}
    np.testing.assert_allclose(columns["x"], result.column("x"), rtol=1e-9)
    assert summary["completed"] is False and summary["end_reason"] == "duration"
    assert (run_dir / "mission.yaml").read_text().count("duration: 1") == 1
    with pytest.raises(OutputExistsError):
        api.run(ASSETS / "small.yaml", output=run_dir)
    api.run(ASSETS / "small.yaml", overrides=["simulation.duration=0.5"], output=run_dir, force=True)
    assert read_run(run_dir)[2]["end_time"] == pytest.approx(0.5)
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_measured_velocity_is_the_previous_command_plus_the_current():
    result = api.run(
        REPO / "missions" / "ex6.yaml",
        overrides=["simulation.duration=1", "simulation.log_every=1", "coordination=single"],
    )
    names = ("vx", "vy", "vz", "wx", "wy", "wz")
    command = np.column_stack([result.column(n) for n in names])
    current = np.column_stack([result.column(f"disturbance_{n}") for n in names])
    measured = np.column_stack([result.column(f"measured_{n}") for n in names])
    np.testing.assert_allclose(measured[1:], command[:-1] + current[:-1], atol=1e-12)
    np.testing.assert_array_equal(measured[0], np.zeros(6))
    assert np.max(np.abs(current[:, :2])) > 0.1


def test_parallel_coordination_plans_the_arm_for_the_measured_vehicle_motion():
    result = api.run(REPO / "missions" / "ex6.yaml", overrides=["simulation.duration=25", "simulation.log_every=1"])
    single = api.run(
        REPO / "missions" / "ex6.yaml",
        overrides=["simulation.duration=25", "simulation.log_every=1", "coordination=single"],
    )
    assert "A.tpik2.measured_velocity" not in single.columns
    # TPIK 2's top task is a vehicle_velocity equality task: fully active in every phase.
    np.testing.assert_array_equal(result.column("A.tpik2.measured_velocity"), 1.0)
    vehicle = ("vx", "vy", "vz", "wx", "wy", "wz")
    joints = [f"qdot{i}" for i in range(1, 8)]
    # At the first step nothing has moved yet: TPIK 1 is the single TPIK, and TPIK 2's arm part too.
    np.testing.assert_allclose([result.column(n)[0] for n in vehicle], [single.column(n)[0] for n in vehicle])
    # Once manipulating in the current, the arm moves differently: it plans for the measured
    # vehicle velocity, which the single TPIK ignores.
    t = result.column("t")
    manipulating = t > next(p["entered_at"] for p in result.summary["phases"] if p["name"] == "manipulate") + 2
    rows = manipulating & (t <= single.column("t")[-1])
    difference = np.abs(
        np.column_stack([result.column(n)[rows] for n in joints])
        - np.column_stack([single.column(n)[rows] for n in joints])
    )
    assert difference.max() > 0.01
