"""The compiled plant: step tracking, trim, currents, saturation with anti-windup, failures, its columns."""

import dataclasses

import numpy as np
import pytest

from uvms_mission.base import jit
from uvms_mission.dynamics.plant import (
    COMMAND_NOT_FINITE,
    OK,
    PITCH_AT_SINGULARITY,
    advance,
    advance_in_run,
    pack_plant,
    plant_columns,
    plant_failure,
)
from uvms_mission.dynamics.profile import ArmServo, DynamicPlant
from uvms_mission.formats.vehicle_file import load_vehicle_profile
from uvms_mission.models.disturbances import Disturbance, pack_disturbances

JOINTS = 2


def _plant(name="bluerov2_heavy", sub_steps=1, **thruster_changes):
    profile = load_vehicle_profile(name)
    if thruster_changes:
        thrusters = tuple(dataclasses.replace(t, **thruster_changes) for t in profile.thrusters)
        profile = dataclasses.replace(profile, thrusters=thrusters)
    return DynamicPlant(profile, sub_steps, ArmServo(0.05, np.array([0.5, 0.5])))


class Runner:
    """Steps a plant the way the step loop will: pose and joints in, pose, joints, velocity and log out."""

    def __init__(self, plant, pose=None, dt=0.01):
        self.plant = plant
        self.dt = dt
        self.pose = np.zeros(6) if pose is None else np.asarray(pose, dtype=float)
        self.parameters, self.integers, self.state = pack_plant(plant, JOINTS, self.pose)
        self.q = np.zeros(JOINTS)
        self.velocity = np.zeros(JOINTS + 6)
        self.log = np.zeros(len(plant_columns(plant)))
        self.rows = []

    def run(self, seconds, command, current=(0.0, 0.0, 0.0)):
        command = np.asarray(command, dtype=float)
        current = np.asarray(current, dtype=float)
        pose_out, q_out = np.empty(6), np.empty(JOINTS)
        for _ in range(round(seconds / self.dt)):
            code = advance(
                self.parameters, self.integers, self.state, self.pose, self.q, command, current, self.dt,
                pose_out, q_out, self.velocity, self.log,
            )  # fmt: skip
            assert code == OK, plant_failure(code)
            self.pose, pose_out = pose_out, self.pose
            self.q, q_out = q_out, self.q
            self.rows.append(self.log.copy())
        return self

    def column(self, name):
        return np.array(self.rows)[:, plant_columns(self.plant).index(name)]


def _surge(speed):
    command = np.zeros(JOINTS + 6)
    command[JOINTS] = speed
    return command


def test_the_controller_tracks_a_step_in_surge():
    runner = Runner(_plant()).run(10.0, _surge(0.3))
    actual = runner.column("actual_vx")
    assert actual.max() < 0.3 * 1.1  # the overshoot of a PI whose integral fills while the speed rises
    assert abs(actual[499] - 0.3) < 0.01 * 0.3  # within 1 % at 5 s
    assert abs(actual[-1] - 0.3) < 0.001 * 0.3  # within 0.1 % at 10 s
    assert np.all(np.abs(runner.velocity[JOINTS + 1 :]) < 1e-6)  # nothing else moves
    # The thrust holds the damping at the speed reached: X_u u + X_|u|u u |u|.
    speed = actual[-1]
    assert runner.column("wrench_fx")[-1] == pytest.approx(13.7 * speed + 141.0 * speed**2, rel=1e-3)


def test_a_trimmed_heavy_vehicle_holds_its_pose():
    # The BlueROV2 Heavy weighs 0.98 N more than it displaces: the vertical thrusters hold it from the start.
    runner = Runner(_plant(), pose=[1.0, 2.0, -5.0, 0.0, 0.0, 0.3]).run(10.0, np.zeros(JOINTS + 6))
    np.testing.assert_allclose(runner.pose, [1.0, 2.0, -5.0, 0.0, 0.0, 0.3], atol=1e-9)
    assert runner.column("wrench_fz")[-1] == pytest.approx(132.57 - 131.588, rel=1e-9)


def test_holding_station_in_a_current_pushes_against_the_drag():
    current = np.array([0.2, 0.0, 0.0])  # product world x
    runner = Runner(_plant()).run(20.0, np.zeros(JOINTS + 6), current)
    assert np.linalg.norm(runner.velocity[JOINTS:]) < 1e-4
    # Relative velocity -0.2 m/s: the thrust balances its drag, against the current.
    assert runner.column("wrench_fx")[-1] == pytest.approx(-(13.7 * 0.2 + 141.0 * 0.04), rel=1e-3)


def test_saturation_keeps_the_wrench_direction_and_the_integral_does_not_wind_up():
    plant = _plant(force_max=4.0, force_min=-4.0)
    runner = Runner(plant).run(15.0, _surge(0.5))
    assert runner.column("saturated.t1")[-1] == 1.0
    # The four horizontal thrusters at 4 N give 4 * 4 / sqrt(2) N of surge at most, minus trim.
    terminal = runner.column("actual_vx")[-1]
    assert terminal < 0.5 * 0.8
    assert abs(runner.column("wrench_fy")[-1]) < 1e-9 and abs(runner.column("wrench_mz")[-1]) < 1e-9
    # Once the command is within reach again, the speed follows it without a long wind-down.
    runner.run(4.0, _surge(0.1))
    assert abs(runner.column("actual_vx")[-1] - 0.1) < 5e-3


def test_the_arm_joints_follow_through_the_servo():
    command = np.zeros(JOINTS + 6)
    command[:JOINTS] = [0.3, 2.0]
    runner = Runner(_plant()).run(1.0, command)
    np.testing.assert_allclose(runner.velocity[:JOINTS], [0.3, 0.5], rtol=1e-6)  # the second at its limit


def test_failures_are_reported_by_code_and_named():
    runner = Runner(_plant())
    nan_command = np.full(JOINTS + 6, np.nan)
    outputs = (np.empty(6), np.empty(JOINTS), np.empty(JOINTS + 6), np.empty(len(runner.log)))
    code = advance(
        runner.parameters, runner.integers, runner.state, np.zeros(6), np.zeros(JOINTS), nan_command,
        np.zeros(3), 0.01, *outputs,
    )  # fmt: skip
    assert code == COMMAND_NOT_FINITE and "commanded velocity" in plant_failure(code)
    tilted = np.array([0.0, 0.0, 0.0, 0.0, np.pi / 2, 0.0])
    code = advance(
        runner.parameters, runner.integers, runner.state, tilted, np.zeros(JOINTS), np.zeros(JOINTS + 6),
        np.zeros(3), 0.01, *outputs,
    )  # fmt: skip
    assert code == PITCH_AT_SINGULARITY and "pitch" in plant_failure(code)


def test_the_columns_name_every_log_entry_once():
    plant = _plant("rexrov")
    names = plant_columns(plant)
    assert len(names) == len(set(names)) == 18 + 2 * len(plant.profile.thrusters)
    assert names[:2] == ["actual_vx", "actual_vy"] and "thrust.t7" in names and names[-1] == "saturated.t7"


def test_the_compiled_plant_computes_what_the_python_one_does():
    plant = _plant("rexrov", sub_steps=3)
    command = np.array([0.1, -0.2, 0.3, -0.1, 0.2, 0.05, 0.02, 0.1])
    current = np.array([0.3, -0.1, 0.05])

    def run():
        runner = Runner(plant, pose=[0, 0, -20, 0.1, -0.05, 1.0])
        for index in range(40):
            runner.run(0.05, command, current * np.sin(index / 5))
        return runner

    plain = run()
    jit.activate()
    advance.dispatcher()
    assert advance.is_compiled
    compiled = run()
    np.testing.assert_allclose(compiled.pose, plain.pose, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.array(compiled.rows), np.array(plain.rows), rtol=1e-10, atol=1e-9)


def test_the_current_comes_from_the_disturbances_in_the_world():
    from uvms_mission.dynamics.plant import current_in_world_into
    from uvms_mission.math.geometry import rotation_from_rpy
    from uvms_mission.models.disturbances import Disturbance, pack_disturbances

    wRv = rotation_from_rpy(0.1, -0.2, 0.7)
    packed = pack_disturbances(
        [
            Disturbance(np.array([0.5, 0.0, 0.0, 0, 0, 0]), 0.5, 0.0, "sinusoidal", True),  # world
            Disturbance(np.array([0.0, 0.2, 0.0, 0, 0, 0]), in_world=False),  # body, constant
        ]
    )
    current = np.empty(3)
    current_in_world_into(packed, 0.5, wRv, current)
    expected = np.array([0.5 * np.sin(2 * np.pi * 0.5 * 0.5), 0, 0]) + wRv @ np.array([0, 0.2, 0])
    np.testing.assert_allclose(current, expected, atol=1e-15)


def _run_step(runner, command, disturbances, wRv, figures):
    """One ``advance_in_run`` call on the runner's plant, the run's state kept in ``figures``."""
    return advance_in_run(
        runner.parameters, runner.integers, runner.state, disturbances, 0.3, wRv, runner.dt,
        figures["pose"], figures["q"], figures["measured"], command, runner.log,
        figures["squares"], figures["counts"], figures["peak"],
        advance.dispatcher() if jit.is_active() else advance.py_func,
    )  # fmt: skip


def test_a_run_step_is_the_plant_step_in_the_current_with_the_summary_figures():
    plant = _plant(force_max=8.0)  # low enough that some steps saturate
    k = len(plant.profile.thrusters)
    world_current = np.array([0.2, -0.1, 0.0])
    # wRv = I: the current the unit takes from the disturbances is the world current to the bit.
    disturbances = pack_disturbances([Disturbance(np.r_[world_current, 0.0, 0.0, 0.0])])
    surge = np.array([0.3, 2.0, 0.4, 0.0, 0.1, 0.0, 0.0, 0.2])
    reference, in_run = Runner(plant), Runner(plant)
    figures = {
        "pose": reference.pose.copy(), "q": reference.q.copy(), "measured": np.zeros(6),
        "squares": np.zeros(6), "counts": np.zeros(2, dtype=np.int64), "peak": np.zeros(2),
    }  # fmt: skip
    squares, saturated, peak, peak_thruster = np.zeros(6), 0, 0.0, 0
    for step in range(1, 30):
        command = surge if step > 10 else np.zeros(JOINTS + 6)  # saturated only once it surges
        reference.run(reference.dt, command, world_current)
        assert _run_step(in_run, command, disturbances, np.eye(3), figures) == OK
        np.testing.assert_array_equal(figures["pose"], reference.pose)
        np.testing.assert_array_equal(figures["q"], reference.q)
        np.testing.assert_array_equal(figures["measured"], reference.velocity[JOINTS:])
        squares += reference.log[6:12] ** 2
        saturated += int(np.any(reference.log[18 + k :] > 0.5))
        forces = np.abs(reference.log[12 : 12 + k])
        if forces.max() > peak:
            peak, peak_thruster = float(forces.max()), int(np.argmax(forces))
        np.testing.assert_allclose(figures["squares"], squares, rtol=1e-14, atol=0.0)
        assert list(figures["counts"]) == [step, saturated]
        assert list(figures["peak"]) == [peak, peak_thruster]
    assert 0 < saturated < 29  # both kinds of step were counted


def test_a_failed_run_step_leaves_the_run_state_as_it_was():
    runner = Runner(_plant())
    figures = {
        "pose": np.array([1.0, 2.0, -3.0, 0.0, 0.0, 0.5]), "q": np.array([0.1, -0.2]), "measured": np.ones(6),
        "squares": np.full(6, 2.0), "counts": np.array([4, 1], dtype=np.int64), "peak": np.array([3.0, 2.0]),
    }  # fmt: skip
    before = {name: value.copy() for name, value in figures.items()}
    code = _run_step(runner, np.full(JOINTS + 6, np.nan), pack_disturbances([]), np.eye(3), figures)
    assert code == COMMAND_NOT_FINITE
    for name, value in figures.items():
        np.testing.assert_array_equal(value, before[name])
