"""Fossen's model: the reference file, the energy properties, terminal speed and righting."""

import json

import numpy as np
import pytest

from tests.conftest import reference_file, relative_error
from uvms_mission.dynamics.model import (
    coriolis_matrix,
    derivatives_into,
    model_from_mapping,
    restoring_into,
    rigid_body_mass,
    vehicle_acceleration,
)
from uvms_mission.dynamics.plant import _runge_kutta_into
from uvms_mission.formats.vehicle_file import load_vehicle_profile


@pytest.fixture(scope="module")
def reference() -> dict:
    return json.loads(reference_file("dynamics_reference.json").read_text())


def test_reproduces_the_reference_accelerations(reference):
    for case in reference["cases"]:
        model = reference["models"][case["model"]]
        nu_dot, eta_dot = vehicle_acceleration(model, case["eta"], case["nu"], case["current"], case["tau"])
        assert relative_error(nu_dot, case["nu_dot"]) < 1e-9
        assert relative_error(eta_dot, case["eta_dot"]) < 1e-9


def test_reproduces_the_reference_terms(reference):
    for case in reference["cases"]:
        model = reference["models"][case["model"]]
        rigid = rigid_body_mass(model["mass"], model["r_g"], model["inertia_cg"])
        assert relative_error(rigid, case["M_RB"]) < 1e-12
        total = rigid + np.array(model["added_mass"])
        # C = m2c(M_RB) + m2c(M_A) = m2c(M_RB + M_A): m2c is linear in M.
        assert relative_error(coriolis_matrix(total, case["nu_r"]), case["C"]) < 1e-12
        g = np.empty(6)
        eta = case["eta"]
        restoring_into(
            model["weight"], model["buoyancy"], np.array(model["r_g"]), np.array(model["r_b"]), eta[3], eta[4], g
        )
        assert relative_error(g, case["g"]) < 1e-12


def _random_spd(rng, size):
    root = rng.normal(size=(size, size))
    return root @ root.T + size * np.eye(size)


def test_coriolis_is_skew_symmetric_for_random_states():
    rng = np.random.default_rng(3)
    for _ in range(200):
        M = _random_spd(rng, 6) * rng.uniform(1, 1000)
        nu = rng.normal(size=6) * rng.uniform(0.1, 5)
        C = coriolis_matrix(M, nu)
        x = rng.normal(size=6)
        scale = np.linalg.norm(C) * np.linalg.norm(nu) ** 2
        assert abs(nu @ C @ nu) <= 1e-13 * scale
        assert abs(x @ C @ x) <= 1e-13 * np.linalg.norm(C) * (x @ x)


def _without_restoring(model: dict) -> dict:
    return {**model, "weight": 0.0, "buoyancy": 0.0}


def _kinetic_energy(M, eta, nu, current):
    from uvms_mission.math.geometry import rotation_from_rpy_into

    R = np.empty((3, 3))
    rotation_from_rpy_into(R, eta[3], eta[4], eta[5])
    nu_r = nu - np.concatenate((R.T @ current, np.zeros(3)))
    return 0.5 * nu_r @ M @ nu_r


def test_kinetic_energy_never_increases_without_thrust_and_restoring(reference):
    # dE/dt = -nu_r^T D(nu_r) nu_r <= 0 with C skew-symmetric, for any constant current.
    rng = np.random.default_rng(5)
    for model in reference["models"]:
        packed = model_from_mapping(_without_restoring(model))
        M = rigid_body_mass(model["mass"], model["r_g"], model["inertia_cg"]) + np.array(model["added_mass"])
        eta = np.concatenate((rng.normal(size=3), rng.uniform(-0.5, 0.5, size=3)))
        nu = rng.normal(size=6)
        current = rng.normal(size=3) * 0.5
        energy = _kinetic_energy(M, eta, nu, current)
        for _ in range(300):
            _runge_kutta_into(packed, eta, nu, current, np.zeros(3), np.zeros(6), 0.002)
            next_energy = _kinetic_energy(M, eta, nu, current)
            assert next_energy <= energy * (1 + 1e-12) + 1e-15
            energy = next_energy


def _neutral(profile_name: str) -> dict:
    profile = load_vehicle_profile(profile_name)
    return {
        "mass": profile.mass,
        "r_g": profile.center_of_gravity,
        "inertia_cg": profile.inertia_at_cg,
        "added_mass": profile.added_mass,
        "linear_damping": profile.linear_damping,
        "quadratic_damping": profile.quadratic_damping,
        "weight": profile.weight,
        "buoyancy": profile.weight,  # neutrally buoyant
        "r_b": profile.center_of_buoyancy,
    }


def test_constant_surge_force_reaches_the_terminal_speed():
    model = _neutral("bluerov2_heavy")
    packed = model_from_mapping({**model, "r_b": model["r_g"]})
    force = 20.0  # [N]
    linear, quadratic = model["linear_damping"][0], model["quadratic_damping"][0]
    # X_u u + X_|u|u u|u| = F for u > 0
    terminal = (-linear + np.sqrt(linear**2 + 4 * quadratic * force)) / (2 * quadratic)
    eta, nu = np.zeros(6), np.zeros(6)
    tau = np.array([force, 0, 0, 0, 0, 0])
    for _ in range(2000):
        _runge_kutta_into(packed, eta, nu, np.zeros(3), np.zeros(3), tau, 0.005)
    assert abs(nu[0] - terminal) < 1e-9 * terminal
    assert np.all(np.abs(nu[1:]) < 1e-12)


def test_neutrally_buoyant_vehicle_with_cb_above_cg_returns_level():
    # RexROV's centre of buoyancy is 0.3 m above its CG (given in FLU, so this checks the conversion too).
    model = _neutral("rexrov")
    assert model["r_b"][2] < model["r_g"][2]  # above: smaller z in FRD
    packed = model_from_mapping(model)
    eta = np.array([0, 0, 10, 0.4, -0.3, 0.2])
    nu = np.zeros(6)
    for _ in range(3000):  # 60 s
        _runge_kutta_into(packed, eta, nu, np.zeros(3), np.zeros(3), np.zeros(6), 0.02)
    assert abs(eta[3]) < 1e-3 and abs(eta[4]) < 1e-3
    assert np.linalg.norm(nu[3:]) < 1e-3


def test_cb_below_cg_capsizes():
    # The same vehicle upside down in its ballast: level is an unstable equilibrium, a tilt grows.
    model = _neutral("rexrov")
    model["r_b"] = -np.asarray(model["r_b"])
    packed = model_from_mapping(model)
    eta = np.array([0, 0, 10, 0.05, 0.0, 0.0])
    nu = np.zeros(6)
    for _ in range(1000):
        _runge_kutta_into(packed, eta, nu, np.zeros(3), np.zeros(3), np.zeros(6), 0.02)
    assert abs(eta[3]) > 0.5


def test_current_carries_a_vehicle_without_thrust():
    # In a constant current the relative velocity decays: the vehicle ends moving with the water
    # (it may turn on the way: the Munk moment of the added mass).
    from uvms_mission.math.geometry import rotation_from_rpy_into

    model = _neutral("bluerov2_heavy")
    packed = model_from_mapping({**model, "r_b": model["r_g"]})
    current = np.array([0.3, -0.2, 0.0])
    eta, nu = np.zeros(6), np.zeros(6)
    for _ in range(5000):  # 100 s
        _runge_kutta_into(packed, eta, nu, current, np.zeros(3), np.zeros(6), 0.02)
    R = np.empty((3, 3))
    rotation_from_rpy_into(R, eta[3], eta[4], eta[5])
    np.testing.assert_allclose(R @ nu[:3], current, atol=2e-3)


def test_derivatives_take_the_current_acceleration():
    model = _neutral("bluerov2_heavy")
    packed = model_from_mapping(model)
    eta, nu = np.array([0, 0, 0, 0, 0, 0.7]), np.zeros(6)
    base, with_rate = np.empty(6), np.empty(6)
    rate = np.array([0.5, 0.1, 0.0])
    derivatives_into(packed, eta, nu, np.zeros(3), np.zeros(3), np.zeros(6), base, np.empty(6))
    derivatives_into(packed, eta, nu, np.zeros(3), rate, np.zeros(6), with_rate, np.empty(6))
    c, s = np.cos(0.7), np.sin(0.7)
    np.testing.assert_allclose(with_rate[:3] - base[:3], [c * 0.5 + s * 0.1, -s * 0.5 + c * 0.1, 0.0], atol=1e-15)
