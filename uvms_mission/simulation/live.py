"""What the step loop offers the world outside the simulation while it runs.

A :class:`LiveLink` sees the state of every step (a viewer draws it, a pacer keeps real time) and
may replace the site's seafloor model as the source of the altitude reading (a viewer that
measures the altitude on its own terrain). The step loop knows only this protocol; sockets,
packets and clocks live with the implementations.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol

from uvms_mission.base.arrays import FloatArray


class LiveLink(Protocol):
    """A live companion of one run.

    Attributes:
        altitude_source: ``None`` when the altitude comes from the site's seafloor model; else the
            name of the source that :meth:`altitude` reads (recorded in the summary).
    """

    altitude_source: str | None

    def altitude(self, t: float) -> float | None:
        """The altitude reading for the step at simulated time ``t`` [s] (``None``: no reading).

        Called once per step, before the tasks are evaluated, only when ``altitude_source`` is set.
        May raise :class:`~uvms_mission.errors.UvmsMissionError` to stop the run.
        """
        ...

    def publish(
        self, t: float, q: FloatArray, pose: FloatArray, phase: str, row: Mapping[str, float] | None = None
    ) -> None:
        """The state of the step at simulated time ``t`` [s]: joints [rad], vehicle pose [m, rad], phase.

        Called once per step, the last one included, after the command is computed. ``row`` is the
        row the step logged (``results.csv`` column -> value, in the columns' order; NaN where the
        CSV has an empty cell), ``None`` on a step that logged no row (see ``simulation.log_every``).
        """
        ...
