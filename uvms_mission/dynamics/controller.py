"""The vehicle's velocity controller (PI per axis with anti-windup) and the arm's joint servo.

Per body axis ``i`` the controller tracks the kinematic layer's velocity relative to the water:
the reference ``nu_ref - nu_c`` against the measured ``nu - nu_c`` (``nu_c`` the current in the
body frame), so the error is ``e = nu_ref - nu`` and the model feed-forward, when on, is the
load at the reference relative velocity ``C(nu_r,ref) nu_r,ref + D(nu_r,ref) nu_r,ref + g(eta)``::

    tau_i = kp_i e_i + ki_i integral(e_i) + feed_forward_i

Anti-windup is conditional integration: the integral stands still while the allocation
saturates (the wrench is being scaled down), so it does not keep growing against a limit.

Default gains place both closed-loop poles of an axis at ``bandwidth`` with ``damping_ratio``
for the rigid body plus added mass ``m_i = M_ii``: ``kp = 2 zeta omega m_i``, ``ki = omega^2 m_i``
(the vehicle's own damping only adds to it).

The arm's joints follow their commanded rates through a first-order servo with the time
constant ``T_q`` and speed limits: ``T_q qdot' = clip(qdot_cmd) - qdot``, integrated exactly.
The arm's multibody dynamics and its reaction on the vehicle are not modelled.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uvms_mission.base.jit import kernel

FloatArray = NDArray[np.float64]

# The largest stable step is searched down to this [s]; below it a loop counts as unstable at any step.
SMALLEST_STEP = 1e-6
# A spectral radius up to this is stable: a mode at exactly 1 (an integrator nothing feeds back) stays bounded.
MARGINAL = 1.0 + 1e-12


def gains_from_bandwidth(
    mass_matrix: ArrayLike, bandwidth: ArrayLike, damping_ratio: float
) -> tuple[FloatArray, FloatArray]:
    """``(kp, ki)`` (6 each) that place an axis's poles at ``bandwidth`` [rad/s] with ``damping_ratio``.

    Args:
        mass_matrix: ``M = M_RB + M_A`` (6x6); its diagonal is the inertia of each axis.
        bandwidth: closed-loop natural frequency per axis [rad/s] (6, or one for all).
        damping_ratio: of the closed loop.
    """
    inertia = np.diag(np.asarray(mass_matrix, dtype=np.float64))
    omega = np.broadcast_to(np.asarray(bandwidth, dtype=np.float64), (6,))
    return 2.0 * damping_ratio * omega * inertia, omega**2 * inertia


def loop_spectral_radius(inertia: float, damping: float, kp: float, ki: float, time_constant: float, h: float) -> float:
    """Spectral radius of one axis's discrete loop (velocity, integral, thrust) at the step ``h`` [s].

    The map is the plant's own sub-step, linearised at rest: the PI command held over the step,
    the exact thrust lag, and the fourth-order Runge-Kutta update of ``m v' = f - d v``.
    Stable when at most 1 (:data:`MARGINAL`): an integral with ``ki = 0``, or an axis with no
    gain and no damping, keeps a mode at exactly 1 that does not grow.
    """
    x = h * damping / inertia
    decay = math.exp(-h / time_constant) if time_constant > 0 else 0.0
    lag_mean = time_constant / h * (1.0 - decay) if time_constant > 0 else 0.0
    phi = 1.0 - x + x * x / 2.0 - x**3 / 6.0 + x**4 / 24.0
    psi = h / inertia * (1.0 - x / 2.0 + x * x / 6.0 - x**3 / 24.0)
    # State [v, integral, f]; command u = -kp v + ki integral (reference 0).
    u_row = np.array([-kp, ki, 0.0])
    mean_force = (1.0 - lag_mean) * u_row + np.array([0.0, 0.0, lag_mean])
    step = np.zeros((3, 3))
    step[0] = psi * mean_force
    step[0, 0] += phi
    step[1] = [-h, 1.0, 0.0]
    step[2] = (1.0 - decay) * u_row + np.array([0.0, 0.0, decay])
    return float(np.max(np.abs(np.linalg.eigvals(step))))


def largest_stable_step(
    inertia: float, damping: float, kp: float, ki: float, time_constant: float, upper: float = 10.0
) -> float:
    """The largest sub-step [s] up to ``upper`` at which the loop of :func:`loop_spectral_radius` is stable.

    Returns 0 when no step down to :data:`SMALLEST_STEP` is stable.
    """
    if loop_spectral_radius(inertia, damping, kp, ki, time_constant, upper) <= MARGINAL:
        return upper
    low, high = SMALLEST_STEP, upper
    if loop_spectral_radius(inertia, damping, kp, ki, time_constant, low) > MARGINAL:
        return 0.0
    # Stable at `low`, unstable at `high`: bisect on the logarithm of the step.
    for _ in range(60):
        middle = math.sqrt(low * high)
        if loop_spectral_radius(inertia, damping, kp, ki, time_constant, middle) <= MARGINAL:
            low = middle
        else:
            high = middle
    return low


@kernel
def pi_command_into(
    kp: FloatArray,
    ki: FloatArray,
    integral: FloatArray,
    error: FloatArray,
    feed_forward: FloatArray,
    controlled: FloatArray,
    tau: FloatArray,
) -> None:
    """``tau = kp e + ki integral + feed_forward`` on the controlled axes (``controlled`` 1/0), else 0."""
    for i in range(6):
        if controlled[i] != 0.0:
            tau[i] = kp[i] * error[i] + ki[i] * integral[i] + feed_forward[i]
        else:
            tau[i] = 0.0


@kernel
def integrate_error_into(integral: FloatArray, error: FloatArray, controlled: FloatArray, h: float) -> None:
    """``integral += h e`` on the controlled axes (call only when the allocation did not saturate)."""
    for i in range(6):
        if controlled[i] != 0.0:
            integral[i] += h * error[i]


@kernel
def servo_into(
    rates: FloatArray,
    commands: FloatArray,
    speed_limits: FloatArray,
    time_constant: float,
    h: float,
    joints: FloatArray,
) -> None:
    """Advance the joint ``rates`` by ``h`` towards the clipped ``commands``; ``joints`` += the travel."""
    decay = math.exp(-h / time_constant) if time_constant > 0.0 else 0.0
    mean = time_constant / h * (1.0 - decay) if time_constant > 0.0 else 0.0
    for i in range(rates.size):
        target = min(max(commands[i], -speed_limits[i]), speed_limits[i])
        offset = rates[i] - target
        joints[i] += h * (target + offset * mean)
        rates[i] = target + offset * decay
