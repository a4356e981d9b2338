"""The pose integrators; every declared one is checked against the exact motion under a constant twist."""

import itertools
import math

import numpy as np
import pytest

from tests.conftest import relative_error
from uvms_mission.errors import UnknownNameError
from uvms_mission.math.geometry import rotation_from_rpy, skew
from uvms_mission.models.integrators import INTEGRATORS, Integrator, integrate_euler_rpy, integrate_exp, integrator

DECLARED = pytest.mark.parametrize("declared", list(INTEGRATORS), ids=INTEGRATORS.names)


def test_euler_rpy_matches_reference(kinematics_reference):
    for case in kinematics_reference["integrate_vehicle"]:
        p, nu = np.array(case["p"], dtype=float), np.array(case["v"], dtype=float)
        assert relative_error(integrate_euler_rpy(p, nu, case["dt"]), case["p_next"]) < 1e-9


@DECLARED
def test_integrators_reproduce_the_body_rate(declared: Integrator):
    integrator = declared.step
    rng = np.random.default_rng(8)
    h = 1e-6
    for _ in range(20):
        p = np.concatenate([rng.normal(size=3), rng.uniform(-1.2, 1.2, size=3)])
        nu = rng.normal(size=6)
        p_next = integrator(p, nu, h)
        R0 = rotation_from_rpy(*p[3:])
        R1 = rotation_from_rpy(*p_next[3:])
        skew_omega = R0.T @ (R1 - R0) / h
        omega = np.array([skew_omega[2, 1], skew_omega[0, 2], skew_omega[1, 0]])
        np.testing.assert_allclose(omega, nu[3:], atol=1e-5)
        np.testing.assert_allclose((p_next[:3] - p[:3]) / h, R0 @ nu[:3], atol=1e-9)


def test_exp_integrator_is_exact_for_constant_rate():
    p = np.array([0, 0, 0, 0.2, 1.5, 0.3])  # close to the RPY singularity
    nu = np.array([0, 0, 0, 0.0, 0.0, 1.0])
    dt = 0.01
    pose = p.copy()
    for _ in range(100):
        pose = integrate_exp(pose, nu, dt)
    expected = rotation_from_rpy(*p[3:]) @ rotation_from_rpy(0, 0, 1.0)
    np.testing.assert_allclose(rotation_from_rpy(*pose[3:]), expected, atol=1e-9)


def test_unknown_integrator_lists_choices():
    with pytest.raises(UnknownNameError, match="euler_rpy, exp"):
        integrator("rk4")


def _exact_pose(p0, nu, t):
    """The pose after ``t`` under the constant body twist ``nu``: ``R0 expm(t [w]x)``, ``o0 + R0 V(t) v``."""
    R0 = rotation_from_rpy(*p0[3:])
    W = skew(nu[3:])
    rate = np.linalg.norm(nu[3:])
    angle = rate * t
    rotation = np.eye(3) + math.sin(angle) / rate * W + (1 - math.cos(angle)) / rate**2 * W @ W
    # V(t) = integral over [0, t] of expm(s [w]x) ds
    V = t * np.eye(3) + (1 - math.cos(angle)) / rate**2 * W + (t - math.sin(angle) / rate) / rate**2 * W @ W
    return p0[:3] + R0 @ V @ nu[:3], R0 @ rotation


def _pose_error(step, p0, nu, duration, steps):
    pose = p0.copy()
    for _ in range(steps):
        pose = step(pose, nu, duration / steps)
    position, rotation = _exact_pose(p0, nu, duration)
    rotation_error = np.arccos(np.clip((np.trace(rotation.T @ rotation_from_rpy(*pose[3:])) - 1) / 2, -1.0, 1.0))
    return np.linalg.norm(pose[:3] - position) + rotation_error


@DECLARED
def test_every_integrator_converges_to_the_exact_motion_at_its_declared_order(declared: Integrator):
    # A constant twist (translation and rotation on every axis) away from the pitch singularity:
    # halving dt divides the error after 1 s by 2**order (observed order within 0.15 of the declared).
    p0 = np.array([1.0, -2.0, -30.0, 0.2, -0.3, 0.5])
    nu = np.array([0.4, -0.2, 0.1, 0.3, 0.2, -0.4])
    errors = [_pose_error(declared.step, p0, nu, 1.0, steps) for steps in (100, 200, 400)]
    for coarse, fine in itertools.pairwise(errors):
        assert math.log2(coarse / fine) == pytest.approx(declared.order, abs=0.15)
    assert errors[-1] < 2e-3  # and to the exact motion (measured: 5e-4 and 3e-4), not to another one


@DECLARED
def test_every_integrator_compiles_to_its_python_form(declared: Integrator):
    rng = np.random.default_rng(3)
    compiled = declared.step.dispatcher()
    for _ in range(10):
        p = np.concatenate([rng.normal(size=3), rng.uniform(-1.2, 1.2, size=3)])
        nu = rng.normal(size=6)
        np.testing.assert_allclose(compiled(p, nu, 0.005), declared.step.py_func(p, nu, 0.005), rtol=1e-13, atol=1e-13)


def test_the_schema_offers_the_declared_integrators_the_first_by_default():
    from uvms_mission.formats.mission.schema import SimulationSpec

    field = SimulationSpec.model_json_schema()["properties"]["integrator"]
    assert field["enum"] == list(INTEGRATORS.names)
    assert field["default"] == INTEGRATORS.names[0] == "euler_rpy"  # the course's scheme stays the default
    for declared in INTEGRATORS:
        assert f"{declared.name}, {declared.summary}" in field["description"]
