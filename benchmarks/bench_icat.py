"""Time one full hierarchy step of the iCAT core against a straightforward implementation.

A realistic 8-level stack (rows 1, 1, 3, 3, 7, 1, 6, 4 as in a landing / manipulation mission),
all levels active, closing with the minimum-velocity task. The straightforward implementation
writes the DESIGN.md formulas literally: two SVD-based regularized inverses per level, the
three-term ``X``, fresh arrays everywhere. Both run in this process, side by side.

Run: ``python benchmarks/bench_icat.py`` (prints microseconds and ratios).
"""

from __future__ import annotations

import timeit

import numpy as np

from uvms_mission import icat

N = 13
LEVEL_ROWS = (1, 1, 3, 3, 7, 1, 6, 4)


def straightforward_bell_decreasing(x, xmin, xmax, ymin, ymax):
    if x <= xmin:
        return ymax
    if x >= xmax:
        return ymin
    return ymin + (ymax - ymin) * 0.5 * (1 + np.cos(np.pi * (x - xmin) / (xmax - xmin)))


def straightforward_reg_pinv(X, lambda_, threshold):
    U, s, Vt = np.linalg.svd(X)
    m, n = X.shape
    S_pinv = np.zeros((n, m))
    for i, value in enumerate(s):
        p = straightforward_bell_decreasing(value, 0.0, threshold, 0.0, lambda_)
        S_pinv[i, i] = value / (value**2 + p) if value != 0 else 0.0
    return Vt.T @ S_pinv @ U.T


def straightforward_icat_pinv(J, A, Q, lambda_, threshold, weight):
    m, n = J.shape
    I_m, I_n = np.eye(m), np.eye(n)
    X = J.T @ A.T @ A @ J + J.T @ (I_m - A) @ A @ J + weight * (I_n - Q).T @ (I_n - Q)
    return straightforward_reg_pinv(X, lambda_, threshold) @ J.T @ A.T @ A


def straightforward_icat_task(A, J, Q, rho, xdot, lambda_, threshold, weight):
    n = J.shape[1]
    I_n = np.eye(n)
    P1 = straightforward_icat_pinv(J @ Q, A, Q, lambda_, threshold, weight)
    P2 = straightforward_icat_pinv(J @ Q, A, I_n, lambda_, threshold, weight)
    Q_new = Q @ (I_n - P2 @ J @ Q)
    W = J @ Q @ P1
    T = I_n - Q @ P2 @ W @ J
    rho_new = T @ rho + Q @ P2 @ W @ xdot
    return Q_new, rho_new, W


def straightforward_step(levels):
    Q, rho = np.eye(N), np.zeros(N)
    for A, J, xdot in levels:
        Q, rho, _ = straightforward_icat_task(A, J, Q, rho, xdot, 1e-4, 1e-2, 10.0)
    _, rho, _ = straightforward_icat_task(np.eye(N), np.eye(N), Q, rho, np.zeros(N), 1e-4, 1e-2, 10.0)
    return rho


def main() -> None:
    rng = np.random.default_rng(0)
    levels = [(rng.uniform(0.2, 1.0, size=m), rng.normal(size=(m, N)), rng.normal(size=m)) for m in LEVEL_ROWS]
    matrix_levels = [(np.diag(a), J, xdot) for a, J, xdot in levels]
    starts = np.concatenate([[0], np.cumsum(LEVEL_ROWS)]).astype(np.int64)
    J_all = np.ascontiguousarray(np.vstack([J for _, J, _ in levels]))
    a_all = np.concatenate([a for a, _, _ in levels])
    x_all = np.concatenate([x for _, _, x in levels])
    params = [np.full(len(LEVEL_ROWS), value) for value in (1e-4, 1e-2, 10.0)]

    core = icat.solve_stacked(J_all, a_all, x_all, starts, *params)
    reference = straightforward_step(matrix_levels)
    assert np.allclose(core, reference, rtol=1e-8, atol=1e-10), "core and straightforward disagree"

    def best(statement, number):
        return min(timeit.repeat(statement, number=number, repeat=7)) / number * 1e6

    step_core = best(lambda: icat.solve_stacked(J_all, a_all, x_all, starts, *params), 2000)
    step_plain = best(lambda: straightforward_step(matrix_levels), 200)
    A, J, xdot = levels[4]
    Q = np.eye(N) - 0.3 * np.diag(rng.random(N))
    rho = rng.normal(size=N)
    task_core = best(lambda: icat.icat_task(A, J, Q, rho, xdot, 1e-4, 1e-2, 10.0), 5000)
    task_plain = best(lambda: straightforward_icat_task(np.diag(A), J, Q, rho, xdot, 1e-4, 1e-2, 10.0), 1000)
    print(f"{'':32s}{'core [us]':>12s}{'straightforward [us]':>24s}{'speed-up':>10s}")
    print(f"{'8-level step (all active)':32s}{step_core:12.1f}{step_plain:24.1f}{step_plain / step_core:9.1f}x")
    print(f"{'single icat_task (7 rows)':32s}{task_core:12.1f}{task_plain:24.1f}{task_plain / task_core:9.1f}x")


if __name__ == "__main__":
    main()
