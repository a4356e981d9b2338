"""The fixed change between Fossen's frames (NED, FRD) and the product's (world z up, FLU)."""

import numpy as np

from uvms_mission.dynamics.frames import eta_from_pose, flu_from_frd, matrix_between, pose_from_eta
from uvms_mission.math.geometry import rotation_from_rpy, rotation_from_rpy_into

F = np.diag([1.0, -1.0, -1.0])


def _random_pose(rng):
    return np.concatenate((rng.normal(size=3) * 10, rng.uniform(-1.4, 1.4, size=3)))


def test_pose_round_trip():
    rng = np.random.default_rng(1)
    for _ in range(50):
        pose = _random_pose(rng)
        np.testing.assert_array_equal(pose_from_eta(eta_from_pose(pose)), pose)


def test_the_orientation_is_the_same_rotation_in_both_frames():
    rng = np.random.default_rng(2)
    for _ in range(50):
        pose = _random_pose(rng)
        eta = eta_from_pose(pose)
        R_ned_frd = np.empty((3, 3))
        rotation_from_rpy_into(R_ned_frd, eta[3], eta[4], eta[5])
        np.testing.assert_allclose(R_ned_frd, F @ rotation_from_rpy(*pose[3:]) @ F, atol=1e-15)
        np.testing.assert_allclose(eta[:3], F @ pose[:3], atol=0)


def test_a_body_velocity_moves_the_vehicle_the_same_way():
    rng = np.random.default_rng(4)
    for _ in range(20):
        pose = _random_pose(rng)
        nu_flu = rng.normal(size=6)
        nu_frd = flu_from_frd(nu_flu)
        eta = eta_from_pose(pose)
        R = np.empty((3, 3))
        rotation_from_rpy_into(R, eta[3], eta[4], eta[5])
        world_velocity = rotation_from_rpy(*pose[3:]) @ nu_flu[:3]
        np.testing.assert_allclose(F @ (R @ nu_frd[:3]), world_velocity, atol=1e-14)
        np.testing.assert_array_equal(flu_from_frd(nu_frd), nu_flu)


def test_matrices_change_with_the_frames_and_keep_the_energy():
    rng = np.random.default_rng(6)
    root = rng.normal(size=(6, 6))
    M_flu = root @ root.T
    M_frd = matrix_between(M_flu)
    np.testing.assert_array_equal(matrix_between(M_frd), M_flu)
    nu_flu = rng.normal(size=6)
    nu_frd = flu_from_frd(nu_flu)
    assert abs(nu_flu @ M_flu @ nu_flu - nu_frd @ M_frd @ nu_frd) < 1e-12 * abs(nu_flu @ M_flu @ nu_flu)
    inertia = root[:3, :3] @ root[:3, :3].T
    np.testing.assert_allclose(matrix_between(inertia), F @ inertia @ F, atol=0)
