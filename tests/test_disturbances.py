import math

import numpy as np
import pytest

from uvms_mission.errors import UnknownNameError
from uvms_mission.math.geometry import rotation_from_rpy
from uvms_mission.models.disturbances import (
    DISTURBANCE_SHAPES,
    Disturbance,
    DisturbanceShape,
    disturbance_into,
    pack_disturbances,
    total_disturbance,
)

WORLD_FROM_VEHICLE = rotation_from_rpy(0.1, -0.2, 1.3)


@pytest.fixture
def vRw():
    return np.ascontiguousarray(WORLD_FROM_VEHICLE.T)


def test_a_world_current_is_the_same_vector_seen_from_the_vehicle(vRw):
    current = Disturbance(np.array([0.3, -0.2, 0.1, 0.0, 0.0, 0.05]))
    body = current.body_velocity(12.3, vRw)
    # Rotating the body-frame velocity back gives the world current: same length, same direction.
    np.testing.assert_allclose(WORLD_FROM_VEHICLE @ body[:3], [0.3, -0.2, 0.1], atol=1e-15)
    np.testing.assert_allclose(WORLD_FROM_VEHICLE @ body[3:], [0.0, 0.0, 0.05], atol=1e-15)
    assert not np.allclose(body[:3], [0.3, -0.2, 0.1])  # the frames differ: it was rotated


def test_a_body_current_is_not_rotated(vRw):
    body = Disturbance(np.array([0.1, 0, 0, 0, 0, 0]), in_world=False)
    np.testing.assert_array_equal(body.body_velocity(0.0, vRw), [0.1, 0, 0, 0, 0, 0])


def test_sinusoid_has_its_amplitude_period_and_phase(vRw):
    amplitude = np.array([0.5, 0.25, 0, 0, 0, 0])
    wave = Disturbance(amplitude, frequency=0.5, phase=0.3, shape="sinusoidal", in_world=False)
    times = np.linspace(0.0, 2.0, 2001)  # one period at 0.5 Hz
    samples = np.array([wave.body_velocity(t, vRw) for t in times])
    np.testing.assert_allclose(samples.max(axis=0), amplitude, rtol=1e-5)
    np.testing.assert_allclose(samples.min(axis=0), -amplitude, rtol=1e-5)
    np.testing.assert_allclose(wave.body_velocity(0.37, vRw), wave.body_velocity(2.37, vRw), atol=1e-12)
    # The phase shifts the wave: at t = 0 it is amplitude * sin(phase).
    np.testing.assert_allclose(samples[0], amplitude * math.sin(0.3), atol=1e-15)
    # Crossing zero upwards where 2 pi f t + phase = 2 pi.
    crossing = (2 * math.pi - 0.3) / math.pi
    assert wave.body_velocity(crossing, vRw)[0] == pytest.approx(0.0, abs=1e-12)


def test_disturbances_superpose(vRw):
    a = Disturbance(np.array([0.1, 0, 0, 0, 0, 0]))
    b = Disturbance(np.array([0, 0.2, 0, 0, 0, 0.1]), frequency=1.0, shape="sinusoidal")
    t = 0.2
    both = total_disturbance(pack_disturbances([a, b]), t, vRw)
    np.testing.assert_allclose(both, a.body_velocity(t, vRw) + b.body_velocity(t, vRw), atol=1e-15)
    np.testing.assert_array_equal(total_disturbance(pack_disturbances([]), t, vRw), np.zeros(6))


DECLARED = pytest.mark.parametrize("shape", list(DISTURBANCE_SHAPES), ids=DISTURBANCE_SHAPES.names)


@DECLARED
def test_every_shape_evaluates_finite_and_as_its_python_form(shape: DisturbanceShape, vRw):
    # In <v> (not rotated), the kernel's value is the amplitude times the shape's declared factor,
    # as plain Python and compiled (the kernel branches on the packed code: a shape declared
    # without its branch fails here).
    amplitude = np.array([0.3, -0.2, 0.1, 0.02, -0.01, 0.05])
    packed = pack_disturbances([Disturbance(amplitude, frequency=0.7, phase=0.4, shape=shape.name, in_world=False)])
    compiled = total_disturbance.dispatcher()
    for t in np.linspace(0.0, 30.0, 61):
        expected = amplitude * shape.modulation(t, 0.7, 0.4)
        for evaluate in (total_disturbance.py_func, compiled):
            value = evaluate(packed, t, vRw)
            assert np.all(np.isfinite(value))
            np.testing.assert_allclose(value, expected, rtol=1e-14, atol=1e-15)


def test_shapes_are_told_apart_in_the_packed_rows():
    codes = [shape.code for shape in DISTURBANCE_SHAPES]
    assert len(set(codes)) == len(codes)
    assert DISTURBANCE_SHAPES.default == "constant"


def test_an_unknown_shape_is_refused_with_the_valid_ones():
    with pytest.raises(
        UnknownNameError, match="unknown disturbance type 'square'; valid choices: constant, sinusoidal"
    ):
        Disturbance(np.zeros(6), shape="square")


def test_the_schema_offers_the_declared_shapes():
    from uvms_mission.formats.mission.schema import DisturbanceSpec

    field = DisturbanceSpec.model_json_schema()["properties"]["type"]
    assert field["enum"] == list(DISTURBANCE_SHAPES.names)
    for shape in DISTURBANCE_SHAPES:
        assert f"{shape.name}, {shape.summary}" in field["description"]


def test_the_step_loops_unit_writes_the_total_disturbance(vRw):
    packed = pack_disturbances(
        [Disturbance(np.array([0.1, 0.0, 0.2, 0.0, 0.0, 0.0])), Disturbance(np.ones(6), 0.2, 0.1, "sinusoidal", False)]
    )
    for unit in (disturbance_into.py_func, disturbance_into.dispatcher()):
        written = np.full(6, np.nan)
        unit(packed, 1.7, vRw, written)
        np.testing.assert_array_equal(written, total_disturbance.py_func(packed, 1.7, vRw))
        assert np.all(written != 0.0)
