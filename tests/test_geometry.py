import math

import numpy as np
import pytest

from tests.conftest import relative_error
from uvms_mission.math import geometry

TOLERANCE = 1e-9


def _array(values):
    return np.ascontiguousarray(values, dtype=np.float64)


def test_geometry_matches_reference(kinematics_reference):
    for case in kinematics_reference["geometry"]:
        assert relative_error(geometry.rotation_from_rpy(*case["rpy"]), case["R"]) < TOLERANCE
        assert relative_error(geometry.rpy_from_rotation(_array(case["R"])), case["rpy_back"]) < TOLERANCE
        R1, R2 = _array(np.array(case["T1"])[:3, :3]), _array(np.array(case["T2"])[:3, :3])
        assert relative_error(geometry.versor_lemma(R1, R2), case["versor"]) < TOLERANCE
        angular, linear = geometry.cartesian_error(_array(case["T1"]), _array(case["T2"]))
        assert relative_error(angular, case["cart_ang"]) < TOLERANCE
        assert relative_error(linear, case["cart_lin"]) < TOLERANCE
        rho = geometry.reduced_versor_lemma(_array(case["a"]), _array(case["b"]))
        assert relative_error(rho, case["reduced_versor"]) < TOLERANCE
        assert relative_error(geometry.saturate(_array(case["x"]), case["xmax"]), case["saturated"]) < TOLERANCE


def test_kernels_compute_the_same_compiled_or_not():
    """A kernel runs as plain Python before the compiled core is active: the same arithmetic, to the bit."""
    from uvms_mission.base import jit

    jit.activate()
    rng = np.random.default_rng(3)
    for _ in range(50):
        rpy = rng.uniform(-3, 3, size=3)
        R = geometry.rotation_from_rpy(*rpy)
        np.testing.assert_array_equal(R, geometry.rotation_from_rpy.py_func(*rpy))
        T = geometry.transform(R, rng.normal(size=3))
        np.testing.assert_array_equal(geometry.rpy_from_rotation(R), geometry.rpy_from_rotation.py_func(R))
        np.testing.assert_array_equal(geometry.invert_transform(T), geometry.invert_transform.py_func(T))
        a, b = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
        np.testing.assert_allclose(
            geometry.reduced_versor_lemma(a, b), geometry.reduced_versor_lemma.py_func(a, b), rtol=1e-15, atol=1e-15
        )


def test_versor_lemma_round_trips():
    rng = np.random.default_rng(1)
    for _ in range(100):
        R1 = geometry.rotation_from_rpy(*rng.uniform(-3, 3, size=3))
        axis = rng.normal(size=3)
        rho = axis / np.linalg.norm(axis) * rng.uniform(0.01, 3.1)
        R2 = geometry.rotation_from_vector(rho) @ R1
        np.testing.assert_allclose(geometry.versor_lemma(R1, R2), rho, atol=1e-9)


def test_versor_lemma_half_turn():
    R1 = np.eye(3)
    R2 = geometry.rotation_from_vector(np.array([0.0, 0.0, math.pi]))
    rho = geometry.versor_lemma(R1, R2)
    assert np.linalg.norm(rho) == pytest.approx(math.pi)
    np.testing.assert_allclose(geometry.rotation_from_vector(rho) @ R1, R2, atol=1e-12)


def test_reduced_versor_lemma_round_trips_and_antiparallel():
    rng = np.random.default_rng(2)
    for _ in range(100):
        a = rng.normal(size=3)
        a /= np.linalg.norm(a)
        b = rng.normal(size=3)
        b /= np.linalg.norm(b)
        rho = geometry.reduced_versor_lemma(a, b)
        np.testing.assert_allclose(geometry.rotation_from_vector(rho) @ a, b, atol=1e-9)
    a = np.array([0.0, 0.0, 1.0])
    rho = geometry.reduced_versor_lemma(a, -a)
    assert np.linalg.norm(rho) == pytest.approx(math.pi)
    assert abs(rho @ a) < 1e-12
    np.testing.assert_allclose(geometry.rotation_from_vector(rho) @ a, -a, atol=1e-12)
    np.testing.assert_array_equal(geometry.reduced_versor_lemma(a, a), np.zeros(3))


def test_rpy_round_trip_and_transform_inverse():
    rng = np.random.default_rng(4)
    for _ in range(50):
        rpy = rng.uniform([-3, -1.5, -3], [3, 1.5, 3])
        np.testing.assert_allclose(geometry.rpy_from_rotation(geometry.rotation_from_rpy(*rpy)), rpy, atol=1e-12)
        T = geometry.transform(geometry.rotation_from_rpy(*rpy), rng.normal(size=3))
        np.testing.assert_allclose(geometry.invert_transform(T) @ T, np.eye(4), atol=1e-12)


def test_saturate_keeps_direction():
    x = np.array([3.0, -4.0])
    np.testing.assert_allclose(geometry.saturate(x, 2.0), [1.5, -2.0])
    np.testing.assert_array_equal(geometry.saturate(x, 5.0), x)
