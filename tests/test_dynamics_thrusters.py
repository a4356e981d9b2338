"""Configuration matrix, weighted allocation with direction-keeping saturation, rank check, lag."""

import numpy as np
import pytest

from uvms_mission.dynamics.thrusters import (
    allocate_into,
    allocation_matrix,
    configuration_matrix,
    lag_into,
    missing_axes,
)
from uvms_mission.formats.vehicle_file import load_vehicle_profile

AXES = tuple(range(6))


def _layout(name):
    profile = load_vehicle_profile(name)
    thrusters = profile.thrusters
    limits = (np.array([t.force_min for t in thrusters]), np.array([t.force_max for t in thrusters]))
    return profile.configuration_matrix, limits


def _allocate(name, wrenches):
    """Each wrench allocated on the profile's layout: ``(B, limits, [(wrench, forces, flags, scale)])``."""
    B, (low, high) = _layout(name)
    A = allocation_matrix(B, np.ones(B.shape[1]), AXES)
    results = []
    for tau in wrenches(B, low, high):
        forces, flags = np.empty(B.shape[1]), np.empty(B.shape[1])
        results.append((tau, forces, flags, allocate_into(A, tau, low, high, forces, flags)))
    return B, (low, high), results


def test_bluerov2_heavy_layout_gives_the_papers_moment_arms():
    B, _ = _layout("bluerov2_heavy")
    c = np.sqrt(0.5)
    # von Benzon et al. 2022: surge, sway and yaw rows of the horizontal thrusters.
    np.testing.assert_allclose(B[0, :4], [c, c, -c, -c], atol=1e-12)
    np.testing.assert_allclose(B[1, :4], [-c, c, -c, c], atol=1e-12)
    np.testing.assert_allclose(B[5, :4], [-0.1888, 0.1888, 0.1888, -0.1888], atol=1e-4)
    np.testing.assert_allclose(B[3, 4:], [-0.218, 0.218, -0.218, 0.218], atol=1e-12)
    np.testing.assert_allclose(B[4, 4:], [0.120, 0.120, -0.120, -0.120], atol=1e-12)
    # Point symmetry: the sum of the horizontal thrusters' columns produces no wrench.
    np.testing.assert_allclose(B[:, :4].sum(axis=1), 0, atol=1e-12)


@pytest.mark.parametrize("name", ["bluerov2_heavy", "rexrov"])
def test_an_achievable_wrench_is_allocated_exactly(name):
    rng = np.random.default_rng(7)
    B, _, results = _allocate(name, lambda B, low, high: [B @ rng.uniform(0.2 * low, 0.2 * high) for _ in range(50)])
    for tau, out, flags, scale in results:
        assert scale == 1.0
        np.testing.assert_allclose(B @ out, tau, atol=1e-9 * np.linalg.norm(tau))
        assert not flags.any()


@pytest.mark.parametrize("name", ["bluerov2_heavy", "rexrov"])
def test_a_saturated_wrench_keeps_its_direction(name):
    rng = np.random.default_rng(8)
    B, (low, high), results = _allocate(
        name, lambda B, low, high: [rng.normal(size=6) * 50 * np.abs(high).max() for _ in range(50)]
    )
    for tau, out, flags, scale in results:
        assert 0 < scale < 1
        produced = B @ out
        np.testing.assert_allclose(produced, scale * tau, atol=1e-9 * np.linalg.norm(tau))
        assert np.all(out <= high * (1 + 1e-12)) and np.all(out >= low * (1 + 1e-12))
        at_limit = np.isclose(out, high, rtol=1e-12) | np.isclose(out, low, rtol=1e-12)
        assert at_limit.any() and flags[at_limit].all()


def test_a_heavier_weight_makes_a_thruster_work_less():
    B, _ = _layout("bluerov2_heavy")
    tau = np.array([10.0, 3.0, -5.0, 0.2, 0.1, 0.5])
    plain = allocation_matrix(B, np.ones(8), AXES) @ tau
    weights = np.ones(8)
    weights[4] = 10.0
    weighted = allocation_matrix(B, weights, AXES) @ tau
    assert abs(weighted[4]) < abs(plain[4])
    np.testing.assert_allclose(B @ weighted, tau, atol=1e-12)


def test_only_the_controlled_axes_are_allocated():
    B, _ = _layout("bluerov2_heavy")
    A = allocation_matrix(B, np.ones(8), (0, 1, 2, 5))
    tau = np.array([10.0, 3.0, -5.0, 2.0, 2.0, 0.5])
    produced = B @ (A @ tau)
    np.testing.assert_allclose(produced[[0, 1, 2, 5]], tau[[0, 1, 2, 5]], atol=1e-12)
    np.testing.assert_array_equal(A[:, [3, 4]], 0)


def test_the_rank_check_names_the_axis_that_cannot_be_produced():
    B, _ = _layout("bluerov2_heavy")
    assert missing_axes(B, AXES) == []
    horizontal = B[:, :4]  # without the vertical thrusters, whose moments the horizontal ones need
    assert missing_axes(horizontal, AXES)[2] == "heave"
    assert missing_axes(horizontal, AXES)[0].startswith("surge (only together with")
    planar = configuration_matrix([[1, 1, 0], [1, -1, 0], [-1, -1, 0]], [[1, 0, 0], [0, 1, 0], [1, 0, 0]])
    assert missing_axes(planar, AXES) == ["heave", "roll", "pitch"]
    assert missing_axes(planar, (0, 1, 5)) == []
    same_line = configuration_matrix([[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [1, 0, 0]])
    assert missing_axes(same_line, (0, 5)) == ["yaw"]
    coupled = configuration_matrix([[0, 0, 0.5]], [[1, 0, 0]])  # surge thrust below the origin pitches
    assert missing_axes(coupled, (0, 4)) == ["surge (only together with pitch)", "pitch (only together with surge)"]


def test_the_lag_is_the_exact_first_order_response():
    forces = np.zeros(2)
    mean = np.empty(2)
    commands = np.array([10.0, -4.0])
    time_constants = np.array([0.2, 0.0])
    travelled = np.zeros(2)
    h = 0.01
    for _ in range(30):
        lag_into(forces, commands, time_constants, h, mean)
        travelled += h * mean
    t = 0.3
    np.testing.assert_allclose(forces[0], 10 * (1 - np.exp(-t / 0.2)), rtol=1e-12)
    np.testing.assert_allclose(travelled[0], 10 * (t - 0.2 * (1 - np.exp(-t / 0.2))), rtol=1e-12)
    assert forces[1] == -4.0 and travelled[1] == pytest.approx(-4.0 * t)
