import math

import numpy as np
import pytest

from uvms_mission.formats.site_file import load_site
from uvms_mission.math.geometry import rotation_from_rpy
from uvms_mission.models.environment import CompositeSeafloor, Environment, HeightmapSeafloor, Hill, PlaneSeafloor


def test_plane_altitude_is_the_vertical_component():
    floor = Environment("flat", PlaneSeafloor(-40.0))
    for roll, pitch in [(0.0, 0.0), (0.2, -0.1), (-0.4, 0.3)]:
        down = -rotation_from_rpy(roll, pitch, 0.7)[:, 2]
        assert floor.altitude(np.array([1.0, 2.0, -37.0]), down, 50.0) == pytest.approx(3.0, abs=1e-9)
        # The ray is h / (cos(roll) cos(pitch)) long: a range just below that length misses the floor.
        length = 3.0 / (math.cos(roll) * math.cos(pitch))
        assert floor.altitude(np.array([1.0, 2.0, -37.0]), down, length * (1 + 1e-6)) == pytest.approx(3.0)
        assert floor.altitude(np.array([1.0, 2.0, -37.0]), down, length * (1 - 1e-6)) is None
    assert floor.altitude(np.array([0, 0, -37.0]), np.array([0, 0, 1.0]), 50.0) is None
    assert floor.altitude(np.array([0, 0, -37.0]), np.array([0, 0, -1.0]), 2.0) is None


def test_heightmap_is_bilinear():
    floor = HeightmapSeafloor(0.0, 0.0, 1.0, 2.0, np.array([[0.0, 1.0], [2.0, 3.0]]))
    assert floor.height(0.5, 1.0) == pytest.approx(1.5)
    assert floor.height(1.0, 2.0) == pytest.approx(3.0)
    assert floor.height(-5.0, 10.0) == pytest.approx(2.0)


def test_ray_over_a_hill_hits_the_surface():
    seafloor = CompositeSeafloor(-40.0, hills=(Hill((0.0, 0.0), 3.0, (2.0, 2.0)),))
    env = Environment("hill", seafloor)
    direction = -rotation_from_rpy(0.3, 0.2, 0.0)[:, 2]
    origin = np.array([1.0, 0.5, -35.0])
    h = env.altitude(origin, direction, 50.0)
    hit = origin + direction * (h / -direction[2])
    assert hit[2] == pytest.approx(seafloor.height(hit[0], hit[1]), abs=1e-8)


def test_robust_site_matches_the_course_altitudes():
    site = load_site("robust_site")
    assert site.seafloor.height(10.5, 37.5) == pytest.approx(-39.57, abs=1e-3)
    route = [
        site.altitude(np.array([49.0, y, -33.0]), np.array([0, 0, -1.0]), 50.0) for y in np.linspace(11.5, -12.5, 100)
    ]
    assert 0.75 < min(route) < 1.0 and max(route) < 2.2
    np.testing.assert_allclose(site.points["rock"], [12.2025, 37.3748, -39.8860])
    np.testing.assert_allclose(site.frames["rock_goal"][:3, :3], [[0, -1, 0], [-1, 0, 0], [0, 0, -1]], atol=1e-12)
    assert math.isclose(load_site("dexrov_site").frames["pipe_goal"][2, 3], -30.87)


def test_points_resolve_by_coordinates_name_or_frame_origin():
    from uvms_mission.models.environment import resolve_point

    points = {"rock": np.array([1.0, 2.0, 3.0])}
    frames = {"goal": np.array([[1, 0, 0, 4.0], [0, 1, 0, 5.0], [0, 0, 1, 6.0], [0, 0, 0, 1.0]])}
    np.testing.assert_array_equal(resolve_point([7, 8, 9], points), [7, 8, 9])
    np.testing.assert_array_equal(resolve_point("rock", points, frames), [1, 2, 3])
    np.testing.assert_array_equal(resolve_point("goal", points, frames), [4, 5, 6])
    with pytest.raises(ValueError, match="unknown point 'moon' in site s; valid choices: goal, rock"):
        resolve_point("moon", points, frames, "s")
    with pytest.raises(ValueError, match="valid choices: rock"):
        resolve_point("goal", points)


def test_the_heights_of_a_drawing_are_the_compiled_kernels_to_the_bit():
    # A drawing's grid is evaluated in plain Python (no compile for it); the ray reads the kernel.
    from uvms_mission.base import jit
    from uvms_mission.models.environment import Slope, seafloor_height

    rng = np.random.default_rng(7)
    floors = [
        PlaneSeafloor(-39.5),
        HeightmapSeafloor(-3.0, 2.0, 0.7, 1.3, rng.normal(-40.0, 0.5, size=(6, 9))),
        CompositeSeafloor(
            -39.5,
            (Slope((0.01, -0.02), (1.0, 2.0)),),
            (Hill((3.0, -2.0), 1.5, (2.0, 3.0)), Hill((-4.0, 1.0), -0.7, (1.2, 0.8))),
        ),
    ]
    xs, ys = rng.uniform(-12.0, 12.0, 17).tolist(), rng.uniform(-12.0, 12.0, 13).tolist()
    jit.activate()
    for floor in floors:
        kind, parameters, grid = floor.pack()
        compiled = [[float(seafloor_height(kind, parameters, grid, x, y)) for x in xs] for y in ys]
        assert floor.heights_over(xs, ys) == compiled
