import numpy as np
import pytest

from tests.conftest import relative_error
from uvms_mission.errors import UnknownNameError
from uvms_mission.geometry import rotation_from_rpy
from uvms_mission.integrators import integrate_euler_rpy, integrate_exp, integrator


def test_euler_rpy_matches_reference(kinematics_reference):
    for case in kinematics_reference["integrate_vehicle"]:
        p, nu = np.array(case["p"], dtype=float), np.array(case["v"], dtype=float)
        assert relative_error(integrate_euler_rpy(p, nu, case["dt"]), case["p_next"]) < 1e-9


@pytest.mark.parametrize("integrator", [integrate_euler_rpy, integrate_exp])
def test_integrators_reproduce_the_body_rate(integrator):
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
