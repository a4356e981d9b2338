r"""The iCAT task-priority solver: bell functions, regularized pseudo-inverse, task chain.

This is the hot path of every run. The math (``docs/icat.md``, after Simetti and Casalino's
iCAT framework):

- Bells: ``bell_increasing(x, xmin, xmax, ymin, ymax)`` is ``ymin`` below ``xmin``, ``ymax`` above
  ``xmax`` and ``ymin + (ymax - ymin)(1 - cos(pi s))/2`` in between, ``s = (x - xmin)/(xmax - xmin)``;
  ``bell_decreasing`` is its mirror.
- Regularized pseudo-inverse of ``X = U S V^T``: ``X# = V diag(s_i / (s_i^2 + p_i)) U^T`` with
  ``p_i = bell_decreasing(s_i, 0, threshold, 0, lambda_)``.
- One priority level, with activation ``A`` (diagonal, m x m), Jacobian ``J`` (m x n), reference
  ``xdot`` (m), and the projector ``Q`` (n x n) and solution ``rho`` (n) of the levels above::

      P1 = reg_pinv(Jq^T A A Jq + Jq^T (I - A) A Jq + weight (I - Q)^T (I - Q)) Jq^T A A,  Jq = J Q
      P2 = the same with Q = I (the last term vanishes)
      Q_new   = Q (I - P2 Jq)
      W       = Jq P1
      rho_new = (I - Q P2 W J) rho + Q P2 W xdot

- A chain starts from ``Q = I, rho = 0``, runs one level per priority, highest first, and closes with
  the minimum-velocity task ``A = I, J = I, xdot = 0`` at ``(1e-4, 1e-2, 10)``. Its ``rho`` is the
  commanded velocity ``ydot``.

How it is made fast without changing results: activations are diagonal, so ``A A + (I - A) A = A``
and ``X = Jq^T A Jq + weight (I - Q)^T (I - Q)``, symmetric positive semi-definite: a symmetric
eigendecomposition replaces the SVD (``|eigenvalue|`` is the singular value). For ``P2``, ``X`` has
rank at most m, and ``X# Jq^T A A = M^T U diag(e / (e^2 + p(e))) U^T A^(3/2)`` with ``M = A^(1/2) Jq``
and ``M M^T = U diag(e) U^T``: an m x m problem instead of n x n. ``rho_new = rho + Q P2 W (xdot - J rho)``.
A level whose activation is exactly zero leaves ``Q`` and ``rho`` unchanged and is skipped, and so
is a row of zero activation inside a level. The closing task's ``X1`` is positive definite with
eigenvalues of at least 10/11, so its regularized inverse is the plain one (Cholesky). The
kernels are compiled with numba on first use (:mod:`uvms_mission.base.jit`; cached on disk, so only the
first run after install compiles).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uvms_mission.base.arrays import FloatArray, IntArray
from uvms_mission.base.jit import kernel

# The closing minimum-velocity task and the default per-level parameters.
DEFAULT_LAMBDA = 1e-4
DEFAULT_THRESHOLD = 1e-2
DEFAULT_WEIGHT = 10.0


@kernel
def bell_increasing(x: float, xmin: float, xmax: float, ymin: float, ymax: float) -> float:
    """Smooth step from ``ymin`` (at and below ``xmin``) to ``ymax`` (at and above ``xmax``)."""
    if x <= xmin:
        return ymin
    if x >= xmax:
        return ymax
    s = (x - xmin) / (xmax - xmin)
    return ymin + (ymax - ymin) * 0.5 * (1.0 - math.cos(math.pi * s))


@kernel
def bell_decreasing(x: float, xmin: float, xmax: float, ymin: float, ymax: float) -> float:
    """Smooth step from ``ymax`` (at and below ``xmin``) down to ``ymin`` (at and above ``xmax``)."""
    if x <= xmin:
        return ymax
    if x >= xmax:
        return ymin
    s = (x - xmin) / (xmax - xmin)
    return ymin + (ymax - ymin) * 0.5 * (1.0 + math.cos(math.pi * s))


@kernel
def regularized_pinv(X: FloatArray, lambda_: float, threshold: float) -> tuple[FloatArray, FloatArray]:
    """``(X#, p)``: the regularized pseudo-inverse by SVD and each singular value's damping."""
    U, s, Vt = np.linalg.svd(X, full_matrices=False)
    p = np.empty(s.size)
    for i in range(s.size):
        p[i] = bell_decreasing(s[i], 0.0, threshold, 0.0, lambda_)
    gain = np.zeros(s.size)
    for i in range(s.size):
        if s[i] != 0.0:
            gain[i] = s[i] / (s[i] * s[i] + p[i])
    return (Vt.T * gain) @ U.T, p


@kernel
def damped_gains(e: FloatArray, lambda_: float, threshold: float) -> FloatArray:
    """``e_i / (e_i^2 + p(|e_i|))``: eigenvalue form of the regularized inverse of a PSD matrix."""
    gains = np.zeros(e.size)
    for i in range(e.size):
        magnitude = abs(e[i])
        if magnitude != 0.0:
            gains[i] = e[i] / (e[i] * e[i] + bell_decreasing(magnitude, 0.0, threshold, 0.0, lambda_))
    return gains


@kernel
def gram_gains(M: FloatArray, lambda_: float, threshold: float) -> FloatArray:
    """``U diag(e / (e^2 + p(e))) U^T`` with ``M M^T = U diag(e) U^T`` (m x m; m = 1 directly)."""
    if M.shape[0] == 1:
        e = np.sum(M * M)
        return damped_gains(np.array([e]), lambda_, threshold).reshape((1, 1))
    e_small, U_small = np.linalg.eigh(M @ M.T)
    return (U_small * damped_gains(e_small, lambda_, threshold)) @ U_small.T


def level_signature() -> Any:
    """The numba signature of :func:`icat_level` (a unit: the step loop calls it through a pointer)."""
    from numba import types

    vector, matrix = types.float64[::1], types.float64[:, ::1]
    result = types.Tuple((matrix, vector, matrix, matrix))
    return result(vector, matrix, matrix, vector, vector, types.float64, types.float64, types.float64, types.int64)


def chain_signature() -> Any:
    """The numba signature of :func:`chain` (a unit: the step loop calls it through a pointer).

    Its last argument is the level (:func:`icat_level`), itself a pointer: the chain does not
    carry a copy of the level's code.
    """
    from numba import types

    vector, matrix, integers = types.float64[::1], types.float64[:, ::1], types.int64[::1]
    level = types.FunctionType(level_signature())
    return vector(matrix, vector, vector, integers, vector, vector, vector, matrix, vector, types.int64, level)


def second_chain_signature() -> Any:
    """The numba signature of :func:`second_chain` (a unit)."""
    from numba import types

    vector, matrix, integers = types.float64[::1], types.float64[:, ::1], types.int64[::1]
    level, chain = types.FunctionType(level_signature()), types.FunctionType(chain_signature())
    return vector(
        matrix, vector, vector, types.int64, types.int64, integers, vector, vector, vector, integers, matrix, matrix,
        matrix, level, chain,
    )  # fmt: skip


@kernel(signature=level_signature)
def icat_level(
    a: FloatArray,
    J: FloatArray,
    Q: FloatArray,
    rho: FloatArray,
    xdot: FloatArray,
    lambda_: float,
    threshold: float,
    weight: float,
    used_rows: int,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """One level: ``(Q_new, rho_new, QP2, W)`` (see the module docstring).

    ``used_rows``: the active rows of the levels above (0: ``Q`` is the identity, exactly), or -1
    when unknown. It bounds the rank of ``X1``, and so says when its plain inverse may serve.
    """
    n = J.shape[1]
    m = J.shape[0]
    JQ = J @ Q
    root_a = np.sqrt(a)
    M = JQ * root_a.reshape(-1, 1)

    # P2: the rank-m problem through the m x m Gram matrix.
    gram = gram_gains(M, lambda_, threshold)
    P2 = M.T @ (gram * (a * root_a))

    if used_rows == 0:
        # Q = I: X1 = M^T M, whose damped inverse times M^T is the Gram form of P2 (same
        # nonzero eigenvalues), so P1 = P2 and no n x n eigendecomposition is needed.
        P1 = P2
    else:
        # P1: the full n x n problem with the control-direction regularization. Its rank is at
        # most m + the rows above: below n it is singular and needs the eigendecomposition.
        I_minus_Q = np.eye(n) - Q
        X1 = M.T @ M + weight * (I_minus_Q.T @ I_minus_Q)
        ok, X1_inverse = False, X1
        if used_rows < 0 or used_rows + m >= n:
            ok, _, X1_inverse = well_conditioned_inverse(X1, threshold)
        if ok:
            P1 = X1_inverse @ (JQ.T * (a * a))
        else:
            e_full, V_full = np.linalg.eigh(X1)
            gains_full = damped_gains(e_full, lambda_, threshold)
            P1 = (V_full * gains_full) @ (V_full.T @ (JQ.T * (a * a)))

    QP2 = Q @ P2
    Q_new = Q - QP2 @ JQ
    W = JQ @ P1
    rho_new = rho + QP2 @ (W @ (xdot - J @ rho))
    return Q_new, rho_new, QP2, W


@kernel
def well_conditioned_inverse(X: FloatArray, bound: float) -> tuple[bool, FloatArray, FloatArray]:
    """``(ok, L, X^-1)`` for a symmetric ``X = L L^T`` by Cholesky; ``ok``: every eigenvalue >= ``bound``.

    ``ok`` needs the factorisation to succeed and ``1 / |X^-1|_F >= bound``: a lower bound of the
    smallest eigenvalue, so ``ok`` is always exact. Then a regularized inverse whose damping stops
    at ``bound`` is the plain inverse, without an eigendecomposition. When the factorisation fails,
    ``L`` is partial and the third array is meaningless.
    """
    n = X.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        total = X[j, j]
        for k in range(j):
            total -= L[j, k] * L[j, k]
        if total <= 0.0:
            return False, L, L
        L[j, j] = math.sqrt(total)
        for i in range(j + 1, n):
            total = X[i, j]
            for k in range(j):
                total -= L[i, k] * L[j, k]
            L[i, j] = total / L[j, j]
    # X^-1 = L^-T L^-1 from the triangular inverse.
    L_inverse = np.zeros((n, n))
    for j in range(n):
        L_inverse[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, n):
            total = 0.0
            for k in range(j, i):
                total -= L[i, k] * L_inverse[k, j]
            L_inverse[i, j] = total / L[i, i]
    inverse = L_inverse.T @ L_inverse
    return 1.0 / math.sqrt(np.sum(inverse * inverse)) >= bound, L, inverse


@kernel
def close_chain(Q: FloatArray, rho: FloatArray, level: Any) -> FloatArray:
    """The closing minimum-velocity task ``A = I, J = I, xdot = 0`` at ``(1e-4, 1e-2, 10)``.

    Its ``X1 = Q^T Q + 10 (I - Q)^T (I - Q)`` is positive definite with every eigenvalue at least
    10/11 (``|Qx| + |(I - Q)x| >= |x|``), far above the threshold: its regularized inverse is the
    plain inverse, computed by Cholesky (the general level's path serves if that ever fails).
    """
    n = Q.shape[0]
    I_minus_Q = np.eye(n) - Q
    X1 = Q.T @ Q + DEFAULT_WEIGHT * (I_minus_Q.T @ I_minus_Q)
    ok, _, X1_inverse = well_conditioned_inverse(X1, DEFAULT_THRESHOLD)
    if not ok:
        _, rho_new, _, _ = level(
            np.ones(n), np.eye(n), Q, rho, np.zeros(n), DEFAULT_LAMBDA, DEFAULT_THRESHOLD, DEFAULT_WEIGHT, -1
        )
        return rho_new
    QP2 = Q @ (Q.T @ gram_gains(Q, DEFAULT_LAMBDA, DEFAULT_THRESHOLD))
    W = Q @ (X1_inverse @ Q.T)
    return rho + QP2 @ (W @ (-rho))


@kernel(signature=chain_signature)
def chain(
    J_all: FloatArray,
    a_all: FloatArray,
    xdot_all: FloatArray,
    level_starts: IntArray,
    lambdas: FloatArray,
    thresholds: FloatArray,
    weights: FloatArray,
    Q: FloatArray,
    rho: FloatArray,
    used_rows: int,
    level: Any,
) -> FloatArray:
    """Run the levels from ``(Q, rho)`` and close the chain; the commanded velocity.

    ``used_rows``: the active rows that produced ``Q`` (0 for the identity); ``level``: one level
    (:func:`icat_level`).

    A level whose activation is exactly zero is skipped, and so are the rows with zero
    activation inside a level: they change neither ``Q`` nor ``rho`` (their rows of ``sqrt(A) J Q``
    and their columns of ``P2`` and ``W`` are exactly zero).
    """
    n = J_all.shape[1]
    used = used_rows
    for index in range(level_starts.size - 1):
        start = level_starts[index]
        stop = level_starts[index + 1]
        active = 0
        for row in range(start, stop):
            if a_all[row] != 0.0:
                active += 1
        if active == 0:
            continue
        if active == stop - start:
            J = np.ascontiguousarray(J_all[start:stop])
            a, xdot = a_all[start:stop], xdot_all[start:stop]
        else:
            J, a, xdot = np.empty((active, n)), np.empty(active), np.empty(active)
            kept = 0
            for row in range(start, stop):
                if a_all[row] != 0.0:
                    # Entry by entry: a row assignment brings numba's broadcasting code (seconds of compiling).
                    for column in range(n):
                        J[kept, column] = J_all[row, column]
                    a[kept], xdot[kept] = a_all[row], xdot_all[row]
                    kept += 1
        Q, rho, _, _ = level(a, J, Q, rho, xdot, lambdas[index], thresholds[index], weights[index], used)
        used += active
    return close_chain(Q, rho, level)


@kernel(signature=second_chain_signature)
def second_chain(
    J: FloatArray,
    activation: FloatArray,
    reference: FloatArray,
    top_start: int,
    top_stop: int,
    level_starts: IntArray,
    lambdas: FloatArray,
    thresholds: FloatArray,
    weights: FloatArray,
    top_ready: IntArray,
    top_Q: FloatArray,
    top_QP2: FloatArray,
    top_W: FloatArray,
    level: Any,
    chain: Any,
) -> FloatArray:
    """TPIK 2 of parallel coordination: its top task's level first, then the hierarchy's levels.

    ``J``, ``activation``, ``reference``: every stacked row, the top task's at
    ``top_start:top_stop``; ``level_starts`` and the per-level parameters: the top level's first
    (offsets over all rows). The top level's ``A``, ``J``, ``Q = I`` and ``rho = 0`` never change, so
    its ``Q_new``, ``Q P2`` and ``W`` are computed once into ``top_Q``, ``top_QP2``, ``top_W``
    (``top_ready`` set); each step only applies them to the reference (the same arithmetic as
    recomputing the level: ``rho_new = 0 + Q P2 (W (xdot - J 0))``).
    """
    size = J.shape[1]
    if not top_ready[0]:
        Q_top, _, QP2, W = level(
            activation[top_start:top_stop],
            np.ascontiguousarray(J[top_start:top_stop]),
            np.eye(size),
            np.zeros(size),
            reference[top_start:top_stop],
            lambdas[0],
            thresholds[0],
            weights[0],
            0,
        )
        # Entry by entry: a slice assignment brings numba's broadcasting code (seconds of compiling).
        for source, target in ((Q_top, top_Q), (QP2, top_QP2), (W, top_W)):
            for i in range(target.shape[0]):
                for j in range(target.shape[1]):
                    target[i, j] = source[i, j]
        top_ready[0] = 1
    rho = top_QP2 @ (top_W @ reference[top_start:top_stop])
    return chain(
        J,
        activation,
        reference,
        level_starts[1:],
        lambdas[1:],
        thresholds[1:],
        weights[1:],
        top_Q.copy(),
        rho,
        top_stop - top_start,
        level,
    )
