import numpy as np
import pytest

from tests.conftest import relative_error
from uvms_mission.math import reference

TOLERANCE = 1e-9


def test_bells_match_reference(icat_reference):
    for case in icat_reference["bell"]:
        args = (case["x"], case["xmin"], case["xmax"], case["ymin"], case["ymax"])
        assert reference.bell_increasing(*args) == pytest.approx(case["increasing"], rel=TOLERANCE, abs=1e-15)
        assert reference.bell_decreasing(*args) == pytest.approx(case["decreasing"], rel=TOLERANCE, abs=1e-15)


def test_reg_pinv_matches_reference(icat_reference):
    for case in icat_reference["reg_pinv"]:
        X_pinv, p = reference.reg_pinv(case["X"], case["lambda"], case["threshold"])
        assert relative_error(X_pinv, case["Xinv"]) < TOLERANCE
        assert relative_error(p, case["p"]) < TOLERANCE


def test_every_task_of_every_sequence_matches_reference(icat_reference):
    for sequence in icat_reference["sequences"]:
        for task in sequence["tasks"]:
            Q, rho, W = reference.icat_task(
                task["A"],
                task["J"],
                task["Q_in"],
                task["rho_in"],
                task["xdot"],
                task["lambda"],
                task["threshold"],
                task["weight"],
            )
            assert relative_error(Q, task["Q_out"]) < TOLERANCE
            assert relative_error(rho, task["rho_out"]) < TOLERANCE
            assert relative_error(W, task["W"]) < TOLERANCE


def test_chain_final_rho_matches_reference(icat_reference):
    for sequence in icat_reference["sequences"]:
        levels = [
            reference.Level(
                np.array(t["A"]), np.array(t["J"]), np.array(t["xdot"]), t["lambda"], t["threshold"], t["weight"]
            )
            for t in sequence["tasks"]
        ]
        assert relative_error(reference.solve_chain(levels), sequence["final_rho"]) < TOLERANCE


def test_activation_matrix_and_diagonal_agree(icat_reference):
    task = icat_reference["sequences"][0]["tasks"][0]
    args = (task["J"], task["Q_in"], task["rho_in"], task["xdot"], task["lambda"], task["threshold"], task["weight"])
    from_diagonal = reference.icat_task(task["A"], *args)
    from_matrix = reference.icat_task(np.diag(task["A"]), *args)
    for a, b in zip(from_diagonal, from_matrix, strict=True):
        np.testing.assert_array_equal(a, b)


def test_non_diagonal_activation_is_refused():
    with pytest.raises(ValueError, match="diagonal"):
        reference.icat_task(np.ones((2, 2)), np.ones((2, 13)), np.eye(13), np.zeros(13), np.zeros(2), 1e-4, 1e-2, 10)


def test_zero_activation_level_changes_nothing():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(3, 13))
    Q = np.eye(13) - 0.1 * np.diag(rng.random(13))
    rho = rng.normal(size=13)
    Q_new, rho_new, _ = reference.icat_task(np.zeros(3), J, Q, rho, rng.normal(size=3), 1e-4, 1e-2, 10)
    np.testing.assert_allclose(Q_new, Q, atol=1e-14)
    np.testing.assert_allclose(rho_new, rho, atol=1e-14)


def test_bells_are_monotone_and_bounded():
    rng = np.random.default_rng(7)
    for _ in range(50):
        xmin = rng.normal()
        xmax = xmin + rng.random() * 3 + 1e-3
        ymin, ymax = sorted(rng.normal(size=2))
        x = np.sort(rng.uniform(xmin - 1, xmax + 1, size=200))
        up = reference.bell_increasing(x, xmin, xmax, ymin, ymax)
        down = reference.bell_decreasing(x, xmin, xmax, ymin, ymax)
        assert np.all(np.diff(up) >= -1e-15) and np.all(np.diff(down) <= 1e-15)
        assert np.all((up >= ymin - 1e-15) & (up <= ymax + 1e-15))
        assert np.all((down >= ymin - 1e-15) & (down <= ymax + 1e-15))
        np.testing.assert_allclose(up + down, ymin + ymax, atol=1e-12)


def test_bell_scalar_and_array_inputs():
    assert isinstance(reference.bell_increasing(0.5, 0.0, 1.0), float)
    assert reference.bell_increasing(0.5, 0.0, 1.0) == pytest.approx(0.5)
    np.testing.assert_allclose(reference.bell_increasing([[-1.0, 2.0]], 0.0, 1.0), [[0.0, 1.0]])


def test_reg_pinv_is_the_pseudo_inverse_above_threshold():
    rng = np.random.default_rng(11)
    for shape in [(3, 13), (13, 13), (6, 7), (7, 4)]:
        X = rng.normal(size=shape)
        smallest = np.linalg.svd(X, compute_uv=False).min()
        X_pinv, p = reference.reg_pinv(X, 1e-3, 0.5 * smallest)
        np.testing.assert_allclose(X_pinv, np.linalg.pinv(X), rtol=1e-10, atol=1e-12)
        assert np.all(p == 0)


def test_single_equality_task_is_tracked_exactly():
    rng = np.random.default_rng(5)
    J = rng.normal(size=(3, 13))
    xdot = rng.normal(size=3)
    ydot = reference.solve_chain([reference.Level(np.ones(3), J, xdot)])
    np.testing.assert_allclose(J @ ydot, xdot, rtol=1e-6)
