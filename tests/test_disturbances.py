import math

import numpy as np
import pytest

from uvms_mission.disturbances import Disturbance, total_disturbance
from uvms_mission.geometry import rotation_from_rpy


@pytest.fixture
def vRw():
    return rotation_from_rpy(0.1, -0.2, 1.3).T


def test_constant_world_current_is_rotated_into_the_body_frame(vRw):
    current = Disturbance(np.array([0.3, -0.2, 0.1, 0.0, 0.0, 0.05]))
    body = current.body_velocity(12.3, vRw)
    np.testing.assert_allclose(body[:3], vRw @ [0.3, -0.2, 0.1])
    np.testing.assert_allclose(body[3:], vRw @ [0.0, 0.0, 0.05])
    np.testing.assert_allclose(vRw.T @ body[:3], [0.3, -0.2, 0.1])


def test_sinusoid_follows_amplitude_frequency_and_phase(vRw):
    amplitude = np.array([0.5, 0.5, 0, 0, 0, 0])
    wave = Disturbance(amplitude, frequency=0.5, phase=0.3, sinusoidal=True, in_world=False)
    for t in (0.0, 0.37, 1.0, 2.5):
        np.testing.assert_allclose(wave.body_velocity(t, vRw), amplitude * math.sin(math.pi * t + 0.3))
    # One period later the same value.
    np.testing.assert_allclose(wave.body_velocity(0.37, vRw), wave.body_velocity(2.37, vRw), atol=1e-12)


def test_body_frame_amplitude_is_not_rotated(vRw):
    body = Disturbance(np.array([0.1, 0, 0, 0, 0, 0]), in_world=False)
    np.testing.assert_allclose(body.body_velocity(0.0, vRw), [0.1, 0, 0, 0, 0, 0])


def test_disturbances_add_up(vRw):
    a = Disturbance(np.array([0.1, 0, 0, 0, 0, 0]))
    b = Disturbance(np.array([0, 0.2, 0, 0, 0, 0.1]), frequency=1.0, sinusoidal=True)
    t = 0.2
    np.testing.assert_allclose(total_disturbance([a, b], t, vRw), a.body_velocity(t, vRw) + b.body_velocity(t, vRw))
    np.testing.assert_array_equal(total_disturbance([], t, vRw), np.zeros(6))
