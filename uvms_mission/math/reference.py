"""The kernels' Python entry points, for tests, benchmarks and exploring the math.

Each function here takes plain Python or numpy values, checks and converts them, and calls the
compiled kernels of :mod:`uvms_mission.math.icat` (compiling them on first use): the bells over
arrays, the regularized pseudo-inverse, one iCAT level, and a whole chain. The step loop does not
use them; it calls the kernels themselves.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from uvms_mission.base import jit
from uvms_mission.base.arrays import FloatArray, IntArray
from uvms_mission.base.jit import kernel
from uvms_mission.math.icat import (
    DEFAULT_LAMBDA,
    DEFAULT_THRESHOLD,
    DEFAULT_WEIGHT,
    chain,
    icat_level,
    regularized_pinv,
)
from uvms_mission.math.icat import bell_decreasing as bell_decreasing_at
from uvms_mission.math.icat import bell_increasing as bell_increasing_at


@kernel
def bells(
    x: FloatArray, xmin: FloatArray, xmax: FloatArray, ymin: FloatArray, ymax: FloatArray, increasing: bool
) -> FloatArray:
    """Either bell at every entry (the arrays of one size)."""
    out = np.empty(x.size)
    for i in range(x.size):
        if increasing:
            out[i] = bell_increasing_at(x[i], xmin[i], xmax[i], ymin[i], ymax[i])
        else:
            out[i] = bell_decreasing_at(x[i], xmin[i], xmax[i], ymin[i], ymax[i])
    return out


def _bell(x: ArrayLike, xmin: ArrayLike, xmax: ArrayLike, ymin: ArrayLike, ymax: ArrayLike, increasing: bool):  # type: ignore[no-untyped-def]
    jit.activate()
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x, xmin, xmax, ymin, ymax)))
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a).ravel() for a in arrays]
    out = bells(flat[0], flat[1], flat[2], flat[3], flat[4], increasing).reshape(shape)
    return float(out) if out.ndim == 0 else out


def bell_increasing(x: ArrayLike, xmin: ArrayLike, xmax: ArrayLike, ymin: ArrayLike = 0.0, ymax: ArrayLike = 1.0):  # type: ignore[no-untyped-def]
    """Smooth step from ``ymin`` (at and below ``xmin``) to ``ymax`` (at and above ``xmax``).

    Args:
        x: where to evaluate; a scalar or an array.
        xmin: start of the ramp (broadcasts against ``x``).
        xmax: end of the ramp (broadcasts against ``x``).
        ymin: value below the ramp.
        ymax: value above the ramp.

    Returns:
        A float for scalar inputs, else an array of the broadcast shape.
    """
    return _bell(x, xmin, xmax, ymin, ymax, True)


def bell_decreasing(x: ArrayLike, xmin: ArrayLike, xmax: ArrayLike, ymin: ArrayLike = 0.0, ymax: ArrayLike = 1.0):  # type: ignore[no-untyped-def]
    """Smooth step from ``ymax`` (at and below ``xmin``) down to ``ymin`` (at and above ``xmax``).

    Args:
        x: where to evaluate; a scalar or an array.
        xmin: start of the ramp (broadcasts against ``x``).
        xmax: end of the ramp (broadcasts against ``x``).
        ymin: value above the ramp.
        ymax: value below the ramp.

    Returns:
        A float for scalar inputs, else an array of the broadcast shape.
    """
    return _bell(x, xmin, xmax, ymin, ymax, False)


def reg_pinv(X: ArrayLike, lambda_: float, threshold: float) -> tuple[FloatArray, FloatArray]:
    """Regularized pseudo-inverse by SVD: small singular values are damped by a bell.

    Args:
        X: m x n matrix.
        lambda_: damping added to ``s_i^2`` when ``s_i`` is 0.
        threshold: singular values at or above it are not damped.

    Returns:
        ``(X_pinv, p)``: the n x m regularized pseudo-inverse and the damping of each singular value.
    """
    jit.activate()
    X = np.ascontiguousarray(np.asarray(X, dtype=np.float64))
    if X.ndim != 2:
        raise ValueError(f"reg_pinv expects a 2-D matrix, got shape {X.shape}")
    return regularized_pinv(X, float(lambda_), float(threshold))


@kernel
def _icat_task(
    a: FloatArray,
    J: FloatArray,
    Q: FloatArray,
    rho: FloatArray,
    xdot: FloatArray,
    lambda_: float,
    threshold: float,
    weight: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    Q_new, rho_new, _, W = icat_level(a, J, Q, rho, xdot, lambda_, threshold, weight, -1)
    return Q_new, rho_new, W


def _solve_stacked(
    J_all: FloatArray,
    a_all: FloatArray,
    xdot_all: FloatArray,
    level_starts: IntArray,
    lambdas: FloatArray,
    thresholds: FloatArray,
    weights: FloatArray,
) -> FloatArray:
    """The whole chain from ``Q = I, rho = 0`` (from Python: the level is handed over compiled)."""
    n = J_all.shape[1]
    level = icat_level.dispatcher() if jit.is_active() else icat_level
    return chain(J_all, a_all, xdot_all, level_starts, lambdas, thresholds, weights, np.eye(n), np.zeros(n), 0, level)


def _activation_diagonal(A: ArrayLike, rows: int) -> FloatArray:
    A = np.asarray(A, dtype=np.float64)
    if A.ndim == 2:
        if A.shape != (rows, rows):
            raise ValueError(f"activation matrix must be {rows}x{rows}, got {A.shape}")
        diagonal = np.diag(A).copy()
        if not np.array_equal(A, np.diag(diagonal)):
            raise ValueError("iCAT activation matrices are diagonal; got off-diagonal entries")
        return diagonal
    if A.shape != (rows,):
        raise ValueError(f"activation diagonal must have {rows} entries, got shape {A.shape}")
    return np.ascontiguousarray(A)


def icat_task(
    A: ArrayLike,
    J: ArrayLike,
    Q: ArrayLike,
    rho: ArrayLike,
    xdot: ArrayLike,
    lambda_: float,
    threshold: float,
    weight: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One iCAT priority level (see the module docstring for the update).

    Args:
        A: activation, the 1-D diagonal (m) or the diagonal m x m matrix.
        J: task Jacobian, m x n.
        Q: projector of the levels above, n x n.
        rho: solution of the levels above, n.
        xdot: task reference, m.
        lambda_: regularization at zero singular value.
        threshold: singular values above it are not regularized.
        weight: weight of the control-direction regularization.

    Returns:
        ``(Q, rho, W)``: the updated projector (n x n), solution (n), and the m x m matrix ``W``.

    Raises:
        ValueError: when the shapes disagree or ``A`` is not diagonal.
    """
    jit.activate()
    J = np.ascontiguousarray(np.asarray(J, dtype=np.float64))
    if J.ndim != 2:
        raise ValueError(f"J must be 2-D, got shape {J.shape}")
    rows, cols = J.shape
    a = _activation_diagonal(A, rows)
    Q = np.ascontiguousarray(np.asarray(Q, dtype=np.float64))
    rho = np.ascontiguousarray(np.asarray(rho, dtype=np.float64))
    xdot = np.ascontiguousarray(np.asarray(xdot, dtype=np.float64))
    if Q.shape != (cols, cols) or rho.shape != (cols,) or xdot.shape != (rows,):
        raise ValueError(f"shapes disagree: J {J.shape}, Q {Q.shape}, rho {rho.shape}, xdot {xdot.shape}")
    return _icat_task(a, J, Q, rho, xdot, float(lambda_), float(threshold), float(weight))


class Level(NamedTuple):
    """One priority level: the stacked rows of its tasks and its iCAT parameters."""

    activation: FloatArray  # diagonal of A, (m,)
    jacobian: FloatArray  # J, (m, n)
    reference: FloatArray  # xdot, (m,)
    lambda_: float = DEFAULT_LAMBDA
    threshold: float = DEFAULT_THRESHOLD
    weight: float = DEFAULT_WEIGHT


def solve_stacked(
    jacobian: FloatArray,
    activation: FloatArray,
    reference: FloatArray,
    level_starts: IntArray,
    lambdas: FloatArray,
    thresholds: FloatArray,
    weights: FloatArray,
) -> FloatArray:
    """Run a whole chain from pre-stacked arrays (the per-step entry point of the simulator).

    Level ``k`` owns rows ``level_starts[k]:level_starts[k+1]`` of the stacked arrays.

    Args:
        jacobian: all levels' Jacobians stacked, (rows, n), C-contiguous float64.
        activation: all activation diagonals, (rows,).
        reference: all references, (rows,).
        level_starts: row offsets, (levels + 1,), int64, starting at 0 and ending at ``rows``.
        lambdas: per-level ``lambda_``.
        thresholds: per-level ``threshold``.
        weights: per-level ``weight``.

    Returns:
        The velocity ``ydot`` (n) after the closing minimum-velocity task.
    """
    jit.activate()
    return _solve_stacked(jacobian, activation, reference, level_starts, lambdas, thresholds, weights)


def solve_chain(levels: Sequence[Level], n: int = 13) -> FloatArray:
    """Run a priority chain, highest level first, closing with the minimum-velocity task.

    Args:
        levels: the priority levels, highest first.
        n: size of the control vector.

    Returns:
        The velocity ``ydot`` (n).
    """
    if not levels:
        return np.zeros(n)
    jit.activate()
    starts = np.zeros(len(levels) + 1, dtype=np.int64)
    starts[1:] = np.cumsum([len(level.activation) for level in levels])
    return _solve_stacked(
        np.ascontiguousarray(
            np.vstack([np.asarray(level.jacobian, dtype=np.float64).reshape(-1, n) for level in levels])
        ),
        np.concatenate([np.asarray(level.activation, dtype=np.float64) for level in levels]),
        np.concatenate([np.asarray(level.reference, dtype=np.float64) for level in levels]),
        starts,
        np.array([level.lambda_ for level in levels], dtype=np.float64),
        np.array([level.threshold for level in levels], dtype=np.float64),
        np.array([level.weight for level in levels], dtype=np.float64),
    )
