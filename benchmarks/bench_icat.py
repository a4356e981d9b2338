"""Time the iCAT chain of the core against a straightforward implementation of the same formulas.

Two kinds of input:

- a random dense 8-level stack (rows 1, 1, 3, 3, 7, 1, 6, 4), every level and row active, which no
  mission has but which exercises every level;
- the chains of real missions: the stacked Jacobians, activations and references of ex4, ex5_1
  and ex6 recorded at every 10th step of a run (most levels and rows of a real step have zero
  activation: the core skips them).

The straightforward implementation writes the formulas of ``docs/icat.md`` literally: two
SVD-based regularized inverses per level, the three-term ``X``, fresh arrays everywhere, every
level computed. Both run in this process, side by side; times are the best of 7 repetitions.

Run: ``python benchmarks/bench_icat.py`` (prints microseconds and ratios).
"""

from __future__ import annotations

import timeit
from pathlib import Path

import numpy as np

from uvms_mission.math import reference

REPO = Path(__file__).parent.parent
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


def recorded_chains(mission: str, every: int = 10) -> tuple[list[tuple[np.ndarray, ...]], tuple[np.ndarray, ...]]:
    """The chain inputs of TPIK 1 at every ``every``-th step of a run of ``mission``."""
    from uvms_mission import api
    from uvms_mission.models.kinematics import new_snapshot
    from uvms_mission.simulation import step
    from uvms_mission.simulation.layout import lay_out, new_run_state
    from uvms_mission.simulation.simulate import _bind_kernels

    plan = api.compile(api.load(REPO / "missions" / f"{mission}.yaml"))
    _bind_kernels(None)
    layout, state = lay_out(plan), new_run_state(plan, lay_out(plan))
    snapshot = new_snapshot(plan.robot.joint_count)
    first = layout.first_row
    chains = []
    while not state.finished[0]:
        step.begin_step(layout, state, snapshot)
        step.end_step(layout, state, snapshot)
        if int(state.step[0]) % every == 0:
            chains.append(tuple(np.array(part[first:]) for part in (state.J, state.activation, state.reference)))
    parameters = tuple(layout.chain)
    return chains, parameters


def straightforward_chain(J_all, a_all, x_all, starts, lambdas, thresholds, weights):
    Q, rho = np.eye(N), np.zeros(N)
    for level in range(len(starts) - 1):
        rows = slice(starts[level], starts[level + 1])
        Q, rho, _ = straightforward_icat_task(
            np.diag(a_all[rows]), J_all[rows], Q, rho, x_all[rows], lambdas[level], thresholds[level], weights[level]
        )
    _, rho, _ = straightforward_icat_task(np.eye(N), np.eye(N), Q, rho, np.zeros(N), 1e-4, 1e-2, 10.0)
    return rho


def mission_chains() -> None:
    print(f"\n{'real chains, per step':32s}{'core [us]':>12s}{'straightforward [us]':>24s}{'speed-up':>10s}")
    for mission in ("ex4", "ex5_1", "ex6"):
        chains, parameters = recorded_chains(mission)
        for J_all, a_all, x_all in chains[:3]:
            core = reference.solve_stacked(np.ascontiguousarray(J_all), a_all, x_all, *parameters)
            plain = straightforward_chain(J_all, a_all, x_all, *parameters)
            assert np.allclose(core, plain, rtol=1e-8, atol=1e-10), f"{mission}: core and straightforward disagree"

        def run_core(chains=chains, parameters=parameters):
            for J_all, a_all, x_all in chains:
                reference.solve_stacked(np.ascontiguousarray(J_all), a_all, x_all, *parameters)

        def run_plain(chains=chains, parameters=parameters):
            for J_all, a_all, x_all in chains:
                straightforward_chain(J_all, a_all, x_all, *parameters)

        core = min(timeit.repeat(run_core, number=3, repeat=7)) / 3 / len(chains) * 1e6
        plain = min(timeit.repeat(run_plain, number=1, repeat=7)) / len(chains) * 1e6
        active = np.mean([np.count_nonzero(a) for _, a, _ in chains])
        label = f"{mission} ({len(parameters[1])} levels, {active:.0f} active rows)"
        print(f"{label:32s}{core:12.1f}{plain:24.1f}{plain / core:9.1f}x", flush=True)


def main() -> None:
    rng = np.random.default_rng(0)
    levels = [(rng.uniform(0.2, 1.0, size=m), rng.normal(size=(m, N)), rng.normal(size=m)) for m in LEVEL_ROWS]
    matrix_levels = [(np.diag(a), J, xdot) for a, J, xdot in levels]
    starts = np.concatenate([[0], np.cumsum(LEVEL_ROWS)]).astype(np.int64)
    J_all = np.ascontiguousarray(np.vstack([J for _, J, _ in levels]))
    a_all = np.concatenate([a for a, _, _ in levels])
    x_all = np.concatenate([x for _, _, x in levels])
    params = [np.full(len(LEVEL_ROWS), value) for value in (1e-4, 1e-2, 10.0)]

    core = reference.solve_stacked(J_all, a_all, x_all, starts, *params)
    plain = straightforward_step(matrix_levels)
    assert np.allclose(core, plain, rtol=1e-8, atol=1e-10), "core and straightforward disagree"

    def best(statement, number):
        return min(timeit.repeat(statement, number=number, repeat=7)) / number * 1e6

    step_core = best(lambda: reference.solve_stacked(J_all, a_all, x_all, starts, *params), 2000)
    step_plain = best(lambda: straightforward_step(matrix_levels), 200)
    A, J, xdot = levels[4]
    Q = np.eye(N) - 0.3 * np.diag(rng.random(N))
    rho = rng.normal(size=N)
    task_core = best(lambda: reference.icat_task(A, J, Q, rho, xdot, 1e-4, 1e-2, 10.0), 5000)
    task_plain = best(lambda: straightforward_icat_task(np.diag(A), J, Q, rho, xdot, 1e-4, 1e-2, 10.0), 1000)
    print(f"{'':32s}{'core [us]':>12s}{'straightforward [us]':>24s}{'speed-up':>10s}")
    print(f"{'8-level step (all active)':32s}{step_core:12.1f}{step_plain:24.1f}{step_plain / step_core:9.1f}x")
    print(f"{'single icat_task (7 rows)':32s}{task_core:12.1f}{task_plain:24.1f}{task_plain / task_core:9.1f}x")
    mission_chains()


if __name__ == "__main__":
    main()
