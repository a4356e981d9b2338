import numpy as np
import pytest

from tests.conftest import relative_error
from uvms_mission.errors import UnknownNameError
from uvms_mission.formats.robot_file import load_robot

TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def robots():
    return {name: load_robot(name) for name in ("robust", "dexrov")}


def test_arm_matches_reference(kinematics_reference, robots):
    robot = robots["robust"]
    for case in kinematics_reference["arm"]:
        bTe, bJe, dJdq = robot.arm_kinematics(case["q"])
        mu, gradient = robot.manipulability(case["q"])
        assert relative_error(bTe, case["bTe"]) < TOLERANCE
        assert relative_error(bJe, case["bJe"]) < TOLERANCE
        assert relative_error(dJdq, case["djdq"]) < TOLERANCE
        assert mu == pytest.approx(case["mu"], rel=TOLERANCE, abs=1e-12)
        assert (
            relative_error(gradient, case["Jmu"]) < 1e-9 or np.linalg.norm(np.subtract(gradient, case["Jmu"])) < 1e-12
        )


def test_tool_jacobian_and_transforms_match_reference(kinematics_reference, robots):
    for case in kinematics_reference["tool_jacobian"]:
        robot = robots[case["robot"]]
        assert relative_error(robot.wTv(case["p"]), case["wTv"]) < TOLERANCE
        assert relative_error(robot.vTt(case["q"]), case["vTt"]) < TOLERANCE
        assert relative_error(robot.wTt(case["q"], case["p"]), case["wTt"]) < TOLERANCE
        assert relative_error(robot.tool_jacobian(case["q"], case["p"]), case["Jt"]) < TOLERANCE


@pytest.mark.parametrize(
    ("name", "q", "origin", "mu"),
    [
        ("robust", np.zeros(7), (-0.1455, 0.0, 1.2665), 0.0),
        ("robust", None, (-0.59612, -0.00758, 0.72749), 0.11660),
        ("dexrov", None, (0.23988, -0.01018, 0.98680), 0.15405),
    ],
)
def test_design_check_values(robots, name, q, origin, mu):
    robot = robots[name]
    q = robot.q0 if q is None else q
    bTe, _, _ = robot.arm_kinematics(q)
    np.testing.assert_allclose(bTe[:3, 3], origin, atol=5e-6)
    if not np.any(q):
        np.testing.assert_allclose(bTe[:3, :3], np.eye(3), atol=1e-15)
    assert robot.manipulability(q)[0] == pytest.approx(mu, abs=5e-6)


def _fk(robot, q):
    return robot.arm_kinematics(q)[0]


def test_jacobian_against_finite_differences(robots):
    robot = robots["robust"]
    rng = np.random.default_rng(0)
    h = 1e-6
    for _ in range(10):
        q = rng.uniform(-2, 2, size=7)
        bTe, bJe, dJdq = robot.arm_kinematics(q)
        for k in range(7):
            dq = np.zeros(7)
            dq[k] = h
            T_plus, T_minus = _fk(robot, q + dq), _fk(robot, q - dq)
            linear = (T_plus[:3, 3] - T_minus[:3, 3]) / (2 * h)
            dR = (T_plus[:3, :3] - T_minus[:3, :3]) / (2 * h) @ bTe[:3, :3].T
            angular = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
            np.testing.assert_allclose(bJe[3:, k], linear, atol=1e-8)
            np.testing.assert_allclose(bJe[:3, k], angular, atol=1e-8)
            J_plus, J_minus = robot.arm_kinematics(q + dq)[1], robot.arm_kinematics(q - dq)[1]
            np.testing.assert_allclose(dJdq[k], (J_plus - J_minus) / (2 * h), atol=1e-8)


def test_manipulability_gradient_against_finite_differences(robots):
    robot = robots["dexrov"]
    rng = np.random.default_rng(9)
    h = 1e-6
    for _ in range(10):
        q = rng.uniform(-2, 2, size=7)
        _, gradient = robot.manipulability(q)
        for k in range(7):
            dq = np.zeros(7)
            dq[k] = h
            numeric = (robot.manipulability(q + dq)[0] - robot.manipulability(q - dq)[0]) / (2 * h)
            assert gradient[k] == pytest.approx(numeric, abs=1e-7)


def test_tool_jacobian_against_finite_difference_tool_velocity(robots):
    rng = np.random.default_rng(12)
    h = 1e-6
    for robot in robots.values():
        for _ in range(5):
            q = rng.uniform(-2, 2, size=7)
            p = np.concatenate([rng.normal(size=3) * 5, rng.uniform(-1, 1, size=3)])
            ydot = rng.normal(size=13)
            # Move the state along ydot: joints directly, the vehicle with the exact body-velocity motion.
            from uvms_mission.models.integrators import integrate_exp

            def tool(step, q=q, p=p, ydot=ydot, robot=robot):
                return robot.wTt(q + step * ydot[:7], integrate_exp(p, ydot[7:], step))

            T_plus, T_minus, T0 = tool(h), tool(-h), robot.wTt(q, p)
            wRv = robot.wTv(p)[:3, :3]
            linear_world = (T_plus[:3, 3] - T_minus[:3, 3]) / (2 * h)
            dR = (T_plus[:3, :3] - T_minus[:3, :3]) / (2 * h) @ T0[:3, :3].T
            angular_world = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
            Jt = robot.tool_jacobian(q, p)
            np.testing.assert_allclose(wRv @ (Jt[:3] @ ydot), angular_world, atol=1e-7)
            np.testing.assert_allclose(wRv @ (Jt[3:] @ ydot), linear_world, atol=1e-7)


def test_unknown_robot_lists_choices():
    with pytest.raises(UnknownNameError, match="dexrov, robust"):
        load_robot("nautilus")


def test_arm_link_origins_end_at_the_forward_kinematics():
    from uvms_mission.formats.robot_file import load_robot

    robot = load_robot("robust")
    q = np.random.default_rng(3).uniform(robot.joint_min, robot.joint_max)
    origins = robot.arm_link_origins(q)
    assert origins.shape == (robot.joint_count + 2, 3)
    np.testing.assert_allclose(origins[0], 0.0)
    np.testing.assert_allclose(origins[-2], robot.arm_kinematics(q)[0][:3, 3], atol=1e-12)
    np.testing.assert_allclose(origins[-1], (robot.arm_kinematics(q)[0] @ robot.eTt)[:3, 3], atol=1e-12)
    # Consecutive origins are a link length apart: the DH offsets.
    np.testing.assert_allclose(np.linalg.norm(origins[1] - origins[0]), robot.dh_d[0], atol=1e-12)
