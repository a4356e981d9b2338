"""Behaviour tests of the shipped ROBUST missions: each asserts what the report shows."""

from pathlib import Path

import numpy as np
import pytest

from tests.conftest import run_mission
from uvms_mission import api
from uvms_mission.simulation.run_result import RunResult

MISSIONS = Path(__file__).parent.parent / "missions"
VARIANTS = MISSIONS / "variants"
POSE = ("x", "y", "z", "roll", "pitch", "yaw")
VELOCITY = ("vx", "vy", "vz", "wx", "wy", "wz")


def columns(result: RunResult, names) -> np.ndarray:
    return np.column_stack([result.column(name) for name in names])


def entered(result: RunResult, phase: str) -> float:
    return next(p["entered_at"] for p in result.summary["phases"] if p["name"] == phase)


def tilt(result: RunResult) -> np.ndarray:
    roll, pitch = result.column("roll"), result.column("pitch")
    return np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1.0, 1.0))


# ------------------------------------------------------------------------------- exercise 1.1


def test_ex1_reaches_the_target_with_horizontal_attitude_inactive():
    result = run_mission(MISSIONS / "ex1.yaml")
    assert result.summary["completed"]
    assert result.summary["final"]["position"] < 0.01
    assert result.summary["final"]["orientation"] < 0.01
    assert np.all(result.column("A.horizontal") == 0.0)
    np.testing.assert_allclose(columns(result, POSE)[-1], [10.5, 37.5, -38, 0, 0, 0], atol=0.01)


@pytest.fixture(scope="module")
def roll_variants():
    names = ("ex1_roll_horizontal_on_top", "ex1_roll_horizontal_disabled", "ex1_roll_priorities_swapped")
    return {name: run_mission(VARIANTS / f"{name}.yaml", overrides=["simulation.duration=20"]) for name in names}


def test_horizontal_attitude_on_top_keeps_the_roll_near_zero(roll_variants):
    result = roll_variants["ex1_roll_horizontal_on_top"]
    assert not result.summary["completed"]
    assert np.max(np.abs(result.column("roll"))) < 0.1 + 0.01
    assert result.summary["final"]["orientation"] > 1.0
    # The conflict keeps the inequality in its buffer, partly active, to the end.
    assert result.column("A.horizontal")[-1] > 0.1
    # The position (no conflict) is still reached.
    assert result.summary["final"]["position"] < 0.01


@pytest.mark.parametrize("name", ["ex1_roll_horizontal_disabled", "ex1_roll_priorities_swapped"])
def test_roll_reaches_pi_half_without_the_constraint_above(roll_variants, name):
    result = roll_variants[name]
    assert result.summary["completed"]
    assert result.column("roll")[-1] == pytest.approx(np.pi / 2, abs=0.02)


def test_horizontal_activation_is_zero_when_disabled_and_one_when_swapped(roll_variants):
    assert np.all(roll_variants["ex1_roll_horizontal_disabled"].column("A.horizontal") == 0.0)
    assert roll_variants["ex1_roll_priorities_swapped"].column("A.horizontal")[-1] == pytest.approx(1.0)


# ------------------------------------------------------------------------------- exercise 1.2


def test_minimum_altitude_one_metre_reaches_the_target_above_one_metre():
    result = run_mission(MISSIONS / "ex1_2.yaml")
    assert result.summary["completed"]
    assert result.summary["final"]["position"] < 0.05
    assert result.summary["min_altitude"] > 1.0 - 0.05
    assert result.summary["altitude_lost_steps"] == 0
    # The route crosses the bump: the task had to act.
    assert np.max(result.column("A.min_altitude")) > 0.5


@pytest.mark.parametrize("minimum", [5.0, 10.0])
def test_minimum_altitude_above_the_target_holds_the_altitude(minimum):
    result = run_mission(
        MISSIONS / "ex1_2.yaml", overrides=[f"tasks.min_altitude.minimum={minimum}", "simulation.duration=40"]
    )
    assert not result.summary["completed"]
    t, altitude = result.column("t"), result.column("altitude")
    settled = t > 30
    assert np.all(altitude[settled] > minimum - 0.05)
    assert np.all(altitude[settled] < minimum + 0.5)
    assert np.all(result.column("A.min_altitude")[settled] > 0.0)
    # The target depth is never reached: the vehicle stays above it by about minimum - 1.8 m.
    assert result.summary["final"]["position"] > minimum - 2.5


# --------------------------------------------------------------------------------- exercise 2


def test_ex2_1_lands_with_the_altitude_equality_always_active():
    result = run_mission(MISSIONS / "ex2_1.yaml")
    assert result.summary["completed"]
    assert result.column("altitude")[-1] == pytest.approx(0.1, abs=0.025)
    assert np.all(result.column("A.landing") == 1.0)
    assert np.max(tilt(result)) < 0.1


def test_ex2_switches_at_the_waypoint_and_activations_are_continuous():
    result = run_mission(MISSIONS / "ex2.yaml")
    assert result.summary["completed"]
    switch = entered(result, "land")
    t = result.column("t")
    at_switch = np.flatnonzero(t >= switch)[0]
    assert result.column("x.position")[at_switch] < 0.05
    assert result.column("x.orientation")[at_switch] < 0.05
    assert result.column("x.position")[at_switch - 1] >= 0.05 or result.column("x.orientation")[at_switch - 1] >= 0.05
    # Logged every 0.05 s; a 2 s transition moves an activation by 0.025 per row at most.
    for name in result.columns:
        if name.startswith("A."):
            assert np.max(np.abs(np.diff(result.column(name)))) < 0.05, name
    assert result.column("altitude")[-1] == pytest.approx(0.1, abs=0.025)


# --------------------------------------------------------------------------------- exercise 3


def test_ex3_lands_facing_the_rock():
    result = run_mission(MISSIONS / "ex3.yaml")
    assert result.summary["completed"]
    assert result.summary["final"]["landing"] < 0.15
    x, y, yaw = (result.column(name)[-1] for name in ("x", "y", "yaw"))
    rock_x, rock_y = 12.2025, 37.3748
    bearing = np.arctan2(rock_y - y, rock_x - x)
    # "Both are reduced down to zero": it touches down facing the rock (0.0104 rad in 0.1.0).
    assert abs(np.angle(np.exp(1j * (yaw - bearing)))) < 0.02
    assert result.summary["final"]["alignment"] < 0.02


def test_ex3_small_alignment_gain_touches_down_before_aligning():
    result = run_mission(MISSIONS / "ex3.yaml", overrides=["tasks.alignment.gain=0.05"])
    assert result.summary["completed"]
    assert result.summary["final"]["alignment"] > 0.2


@pytest.fixture(scope="module")
def tool_variants():
    return {name: run_mission(VARIANTS / f"{name}.yaml") for name in ("ex3_tool_only", "ex3_tool_with_landing")}


def manipulation_rows(result: RunResult) -> np.ndarray:
    return result.column("t") >= entered(result, "manipulate")


def test_tool_only_third_phase_tilts_the_vehicle(tool_variants):
    result = tool_variants["ex3_tool_only"]
    assert result.summary["completed"]
    rows = manipulation_rows(result)
    assert np.max(tilt(result)[rows]) > 0.15
    assert np.max(tilt(result)[~rows]) < 0.1 + 0.01


def test_keeping_the_landing_tasks_slides_the_vehicle_on_the_floor(tool_variants):
    result = tool_variants["ex3_tool_with_landing"]
    assert result.summary["completed"]
    rows = manipulation_rows(result)
    horizontal = columns(result, ("x", "y"))[rows]
    assert np.linalg.norm(horizontal[-1] - horizontal[0]) > 0.3
    assert np.all(result.column("altitude")[rows] < 0.2)
    assert np.max(tilt(result)[rows]) < 0.1 + 0.01


# --------------------------------------------------------------------------------- exercise 4


def assert_fixed_base_manipulation(result: RunResult) -> None:
    assert result.summary["completed"]
    assert result.summary["final"]["tool_position"] < 0.01
    t = result.column("t")
    held = (t >= entered(result, "manipulate") + 2.0) & (t < t[-1])  # the hold task fully faded in
    assert np.count_nonzero(held) > 50
    assert np.max(np.abs(columns(result, VELOCITY)[held])) < 1e-6
    pose = columns(result, POSE)[held]
    assert np.max(np.abs(pose - pose[0])) < 1e-5
    assert np.max(np.abs(columns(result, [f"qdot{i}" for i in range(1, 8)])[held])) > 0.01


def test_ex4_1_tool_reaches_the_rock_from_a_still_vehicle():
    result = run_mission(MISSIONS / "ex4_1.yaml")
    assert_fixed_base_manipulation(result)
    # The rock is at the edge of the arm's reach: the tool orientation, one level below the
    # position, keeps about 0.3 rad (0.329 in 0.1.0), as docs/examples.md says.
    assert 0.25 < result.summary["final"]["tool_orientation"] < 0.4


def test_ex4_keeps_every_joint_inside_its_limits():
    result = run_mission(MISSIONS / "ex4.yaml")
    assert_fixed_base_manipulation(result)
    plan = api.compile(api.load(MISSIONS / "ex4.yaml"))
    q = columns(result, [f"q{i}" for i in range(1, 8)])
    assert np.all(q >= plan.robot.joint_min) and np.all(q <= plan.robot.joint_max)
    assert result.summary["joint_limit_margin"] > 0


def test_floating_vehicle_drifts_in_a_current_despite_null_velocity():
    result = run_mission(VARIANTS / "ex4_1_floating_current.yaml", overrides=["simulation.duration=35"])
    t = result.column("t")
    held = (t >= entered(result, "manipulate") + 2.0) & (t < t[-1])
    assert np.max(np.abs(columns(result, VELOCITY)[held])) < 1e-6
    measured = columns(result, [f"measured_{name}" for name in VELOCITY])[held]
    assert np.max(np.abs(measured[:, :2])) > 0.05
    horizontal = columns(result, ("x", "y"))[held]
    assert np.max(np.linalg.norm(horizontal - horizontal[0], axis=1)) > 0.1


# --------------------------------------------------------------------------------- exercise 5

PREFERRED_SHAPE = np.array([-0.0031, 1.2586, 0.0128, -1.2460])


def first_joints(result: RunResult) -> np.ndarray:
    return columns(result, [f"q{i}" for i in range(1, 5)])


def test_ex5_1_preferred_shape_keeps_the_first_joints_while_the_tool_reaches_the_goal():
    with_shape = run_mission(MISSIONS / "ex5_1.yaml")
    without = run_mission(VARIANTS / "ex5_1_no_preferred_shape.yaml")
    for result in (with_shape, without):
        assert result.summary["completed"]
        assert result.summary["final"]["tool_position"] < 0.005
        assert result.summary["final"]["tool_orientation"] < 0.01
        assert result.summary["joint_limit_margin"] > 0
    kept = np.max(np.abs(first_joints(with_shape)[-1] - PREFERRED_SHAPE))
    moved = np.max(np.abs(first_joints(without)[-1] - PREFERRED_SHAPE))
    # The equality task holds the first joints at the preferred shape (to 1.4e-11 in 0.1.0);
    # without it they end up a radian away (1.02 rad).
    assert kept < 1e-8
    assert moved > 0.5
    # With the task the UVMS had to bring the tool over 6 m: the vehicle did the travelling.
    assert np.linalg.norm(columns(with_shape, ("x", "y"))[-1] - [-1.9379, 4.3813]) > 5.0


def test_ex5_navigates_with_the_arm_still_then_manipulates():
    result = run_mission(MISSIONS / "ex5.yaml")
    assert result.summary["completed"]
    t = result.column("t")
    switch = entered(result, "manipulate")
    joint_speeds = np.abs(columns(result, [f"qdot{i}" for i in range(1, 8)]))
    navigating = t < switch
    assert np.max(joint_speeds[navigating]) < 1e-9
    at_switch = np.flatnonzero(t >= switch)[0]
    np.testing.assert_allclose(columns(result, ("x", "y", "z"))[at_switch], [-1.94, 10.66, -29.37], atol=0.05)
    assert np.max(joint_speeds[~navigating]) > 0.01
    assert result.summary["final"]["tool_position"] < 0.005
    # The null-velocity task sits below the preferred shape: the vehicle moves only where joints 5-7
    # alone cannot place the tool, a fraction of the 6 m travel.
    vehicle = columns(result, ("x", "y", "z"))[~navigating]
    assert np.max(np.linalg.norm(vehicle - vehicle[0], axis=1)) < 0.3


# --------------------------------------------------------------------------------- exercise 6


def held_tool_error(result: RunResult, settle: float = 10.0) -> np.ndarray:
    """The tool error once the manipulation phase has settled."""
    return result.column("x.tool_position")[result.column("t") > entered(result, "manipulate") + settle]


@pytest.fixture(scope="module")
def currents():
    short = ["simulation.duration=40"]
    runs = {"parallel": MISSIONS / "ex6.yaml", "single": VARIANTS / "ex6_single_tpik.yaml"}
    runs |= {f"amplitude {a}": VARIANTS / f"ex6_amplitude_{a.replace('.', '_')}.yaml" for a in ("1.5", "2.5")}
    return {name: run_mission(path, overrides=short) for name, path in runs.items()}


def test_ex6_parallel_coordination_holds_the_tool_while_the_vehicle_swings(currents):
    result = currents["parallel"]
    error = held_tool_error(result)
    assert np.mean(error) < 0.01
    assert np.max(error) < 0.05
    held = result.column("t") > entered(result, "manipulate") + 10.0
    swing = np.ptp(columns(result, ("x", "y"))[held], axis=0)
    assert np.all(swing > 0.2)


def test_ex6_single_tpik_keeps_a_clearly_larger_tool_error(currents):
    assert np.mean(held_tool_error(currents["single"])) > 5 * np.mean(held_tool_error(currents["parallel"]))


def test_ex6_large_current_cannot_be_compensated(currents):
    errors = {name: np.mean(held_tool_error(result)) for name, result in currents.items()}
    assert errors["parallel"] < errors["amplitude 1.5"] < errors["amplitude 2.5"]
    assert errors["amplitude 2.5"] > 0.2
