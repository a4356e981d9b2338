"""Real-time pacing: simulated time that runs no faster than wall time times a factor.

The course slows its loop down to real time so that the viewer animates at true speed. A
:class:`Pacer` at factor ``F`` holds the step at simulated time ``t`` until ``t / F`` seconds of wall
time have passed since the first step, so a run of duration ``T`` takes at least ``T / F``. The
deadlines are absolute: a step that comes late (a slow step, a busy machine) does not delay the
following ones, they catch up. ``F = 0`` means unpaced.

It is also a :class:`~uvms_mission.simulation.live.LiveLink` on its own (``uvms run --realtime F`` without a
viewer): it supplies no altitude and paces at every published step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray

# Sleep until this close to a deadline, then spin: sleep wakes up late by up to about 0.1 ms on
# Linux, a short spin keeps frames regular without burning a core.
SPIN_WINDOW = 2e-4  # [s]


class Pacer:
    """Holds simulated time to ``factor`` times wall time.

    Attributes:
        factor: simulated seconds per wall-clock second (2 = twice real time); 0 = unpaced.
        altitude_source: always ``None`` (a pacer measures nothing).
    """

    altitude_source: str | None = None

    def __init__(
        self,
        factor: float,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        """Make a pacer.

        Args:
            factor: simulated seconds per wall-clock second, finite and >= 0 (0: unpaced).
            clock: monotonic wall clock [s].
            sleep: how to wait [s].

        Raises:
            ValueError: a negative or non-finite factor.
        """
        if not (math.isfinite(factor) and factor >= 0.0):
            raise ValueError(f"the real-time factor must be finite and >= 0 (0 = unpaced), got {factor}")
        self.factor = factor
        self._clock = clock
        self._sleep = sleep
        self._origin: float | None = None  # wall time at which simulated time 0 is due

    def wait(self, t: float) -> None:
        """Return once the step at simulated time ``t`` [s] is due; the first call sets the origin."""
        if self.factor == 0.0:
            return
        now = self._clock()
        if self._origin is None:
            self._origin = now - t / self.factor
            return
        deadline = self._origin + t / self.factor
        if deadline - now > SPIN_WINDOW:
            self._sleep(deadline - now - SPIN_WINDOW)
        while self._clock() < deadline:
            pass

    def altitude(self, t: float) -> float | None:
        """No altitude: a pacer does not replace the site's seafloor."""
        return None

    def publish(
        self,
        t: float,
        q: NDArray[np.float64],
        pose: NDArray[np.float64],
        phase: str,
        row: Mapping[str, float] | None = None,
    ) -> None:
        """Pace the step at simulated time ``t`` [s]."""
        self.wait(t)
