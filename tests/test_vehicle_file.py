"""Vehicle profile files: the shipped ones, their sources, and located errors for bad ones."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import changed_copy, reference_file
from uvms_mission.errors import InputError, UnknownNameError
from uvms_mission.formats.robot_file import robot_dynamics_profile
from uvms_mission.formats.vehicle_file import BUILTIN_VEHICLES_DIR, load_vehicle_profile


def test_bluerov2_heavy_is_the_reference_files_model_zero():
    reference = json.loads(reference_file("dynamics_reference.json").read_text())["models"][0]
    profile = load_vehicle_profile("bluerov2_heavy")
    assert profile.mass == reference["mass"]
    np.testing.assert_allclose(profile.added_mass, reference["added_mass"], rtol=0)
    np.testing.assert_allclose(profile.inertia_at_cg, reference["inertia_cg"], rtol=0)
    np.testing.assert_allclose(profile.linear_damping, reference["linear_damping"], rtol=0)
    np.testing.assert_allclose(profile.quadratic_damping, reference["quadratic_damping"], rtol=0)
    np.testing.assert_allclose(profile.center_of_buoyancy, reference["r_b"], rtol=0)
    assert profile.weight == pytest.approx(reference["weight"], rel=1e-12)
    assert profile.buoyancy == pytest.approx(reference["buoyancy"], rel=1e-12)
    assert len(profile.thrusters) == 8 and {t.force_max for t in profile.thrusters} == {30.0}


def test_rexrov_is_converted_from_its_flu_description():
    profile = load_vehicle_profile("rexrov")
    assert profile.mass == 1862.87
    # ixy and ixz change sign from FLU to FRD, iyz does not; the added mass's couplings likewise.
    assert profile.inertia_at_cg[0, 1] == -1.44 and profile.inertia_at_cg[0, 2] == -33.41
    assert profile.inertia_at_cg[1, 2] == 2.6
    assert profile.added_mass[1, 3] == -409.44 and profile.added_mass[0, 4] == 165.54
    np.testing.assert_array_equal(profile.center_of_buoyancy, [0.0, -0.0, -0.3])
    assert profile.buoyancy == pytest.approx(1028.0 * 9.81 * 1.83826, rel=1e-12)
    assert all(t.direction[2] < 0 for t in profile.thrusters[:4])  # the vertical ones push up: -z in FRD


@pytest.mark.parametrize("path", sorted(BUILTIN_VEHICLES_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_profile_cites_its_source(path):
    data = yaml.safe_load(path.read_text())
    assert len(data["source"]) > 80
    load_vehicle_profile(path.stem)


def test_the_shipped_robots_name_a_profile():
    assert robot_dynamics_profile("robust") == "rexrov"
    assert robot_dynamics_profile("dexrov") == "rexrov"
    assert robot_dynamics_profile("bluerov2_heavy") == "bluerov2_heavy"


def _profile_file(tmp_path: Path, change) -> Path:
    return changed_copy(BUILTIN_VEHICLES_DIR / "bluerov2_heavy.yaml", change, tmp_path / "vehicle.yaml")


def _drop_vertical_thrusters(data):
    data["thrusters"] = data["thrusters"][:4]


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (lambda d: d.update(mass=0), r"mass: .*greater than 0"),
        (lambda d: d.update(mass=-13.5), r"mass: .*greater than 0"),
        (lambda d: d.update(inertia=[0.26, -0.23, 0.37]), r"inertia: the inertia must be positive definite"),
        (
            lambda d: d.update(inertia=[[0.26, 0.1, 0], [0, 0.23, 0], [0, 0, 0.37]]),
            r"inertia: the inertia must be symmetric: entry \[0\]\[1\] = 0.1 but \[1\]\[0\] = 0",
        ),
        (
            lambda d: d.update(
                added_mass=[
                    [6.36 if i == j else (1.0 if (i, j) == (2, 4) else 0.0) for j in range(6)] for i in range(6)
                ]
            ),
            r"added_mass: the added mass must be symmetric",
        ),
        (lambda d: d.update(added_mass=[6.36, 7.12, 0.0, 0.189, 0.135, 0.222]), r"added_mass: .*positive definite"),
        (_drop_vertical_thrusters, r"thrusters: the thrusters cannot produce heave, which the controller needs"),
        (lambda d: d["thrusters"][2].update(force_max=float("inf")), r"thrusters\[2\]\.force_max: .*finite"),
        (lambda d: d["thrusters"][2].update(force_max=float("nan")), r"thrusters\[2\]\.force_max: .*finite"),
        (lambda d: d["thrusters"][3].update(force_min=5.0), r"thrusters\[3\]\.force_min: .*less than or equal to 0"),
        (lambda d: d["thrusters"][1].update(direction=[0, 0, 0]), r"thrusters\[1\]\.direction: .*must not be zero"),
        (lambda d: d["thrusters"][5].update(name="t1"), r"thrusters\[5\]\.name: name 't1' is taken by thruster 0"),
        (lambda d: d["thrusters"][0].update(time_constant=-0.1), r"thrusters\[0\]\.time_constant: .*greater than"),
        (lambda d: d.update(linear_damping=[13.7, 0, -33, 0, 0.8, 0]), r"linear_damping\[2\]: .*greater than"),
        (lambda d: d.pop("source"), r"source: Field required"),
        (lambda d: d.update(frame="enu"), r"frame: Input should be 'frd' or 'flu'"),
        (lambda d: d["controller"].pop("bandwidth"), r"controller: give controller\.kp or controller\.bandwidth"),
    ],
)
def test_bad_profiles_are_reported_located(tmp_path, change, expected):
    path = _profile_file(tmp_path, change)
    with pytest.raises(InputError) as caught:
        load_vehicle_profile(path)
    problems = [str(problem) for problem in caught.value.problems]
    assert any(re.search(expected, p) for p in problems), problems
    assert all(re.match(rf"{re.escape(str(path))}:\d+:\d+: ", p) for p in problems), problems


def test_an_unknown_profile_lists_the_built_in_ones():
    with pytest.raises(UnknownNameError, match="bluerov2_heavy, rexrov"):
        load_vehicle_profile("nautilus")


def test_a_profile_may_give_its_gains_and_leave_axes_uncontrolled(tmp_path):
    def change(data):
        data["controller"] = {"kp": [50, 50, 80, 0, 0, 2], "ki": [10, 10, 20, 0, 0, 1], "axes": ["surge", "sway",
                              "heave", "yaw"]}  # fmt: skip
        _drop_vertical_thrusters(data)
        data["thrusters"].append({"name": "up", "position": [0, 0, 0], "direction": [0, 0, 1], "force_max": 30,
                                  "time_constant": 0.05})  # fmt: skip

    profile = load_vehicle_profile(_profile_file(tmp_path, change))
    assert profile.controller.controlled_axes == (0, 1, 2, 5)
    np.testing.assert_array_equal(profile.controller.kp, [50, 50, 80, 0, 0, 2])
