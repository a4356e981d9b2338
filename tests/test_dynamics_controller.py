"""The PI gains, the loop's stability bound and the arm servo."""

import numpy as np
import pytest

from uvms_mission.dynamics.controller import (
    MARGINAL,
    gains_from_bandwidth,
    largest_stable_step,
    loop_spectral_radius,
    servo_into,
)


def test_bandwidth_places_both_poles():
    M = np.diag([10.0, 20.0, 30.0, 1.0, 2.0, 3.0])
    kp, ki = gains_from_bandwidth(M, 2.0, 0.7)
    for axis in range(6):
        # m s^2 + kp s + ki with no damping: natural frequency 2, damping ratio 0.7.
        roots = np.roots([M[axis, axis], kp[axis], ki[axis]])
        assert np.allclose(np.abs(roots), 2.0) and np.allclose(-roots.real / np.abs(roots), 0.7)


def test_the_stability_bound_of_a_pure_gain_loop_is_two_over_the_gain():
    # m v' = -kp v by RK4 with the force held is explicit Euler: stable while h kp / m < 2.
    mass, kp = 30.0, 600.0
    step = largest_stable_step(mass, 0.0, kp, 0.0, 0.0)
    assert step == pytest.approx(2 * mass / kp, rel=1e-9)
    assert loop_spectral_radius(mass, 0.0, kp, 0.0, 0.0, 0.99 * step) <= MARGINAL
    assert loop_spectral_radius(mass, 0.0, kp, 0.0, 0.0, 1.01 * step) > 1.005


def test_a_loop_unstable_even_in_continuous_time_has_no_stable_step():
    # With the lag T: T m s^3 + m s^2 + kp s + ki is stable only while m kp > T m ki (Routh).
    mass, time_constant = 100.0, 0.1
    assert largest_stable_step(mass, 0.0, 10.0, 50.0, time_constant) > 0
    assert largest_stable_step(mass, 0.0, 10.0, 150.0, time_constant) == 0.0


def test_the_servo_follows_its_command_within_its_speed_limits():
    rates, joints = np.zeros(2), np.zeros(2)
    commands = np.array([1.0, -0.2])
    limits = np.array([0.5, 1.0])
    for _ in range(200):
        servo_into(rates, commands, limits, 0.05, 0.005, joints)
        assert np.all(np.abs(rates) <= limits + 1e-15)
    np.testing.assert_allclose(rates, [0.5, -0.2], rtol=1e-7)
    # first order from rest: travel = target (t - T (1 - e^(-t/T)))
    t = 1.0
    np.testing.assert_allclose(joints, np.array([0.5, -0.2]) * (t - 0.05 * (1 - np.exp(-t / 0.05))), rtol=1e-12)
