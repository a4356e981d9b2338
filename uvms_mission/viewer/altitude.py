"""The course's reading of the viewer's altitude replies.

The viewer measures the distance along the vehicle's downward range sensor on its own terrain and
sends ``100`` when the sensor hits nothing. The course keeps its last reading through a ``100``,
except right after a reading below 1 m: the vehicle is then sitting on the terrain (the sensor,
closer than its minimum range, stops hitting) and the reading becomes 0.
"""

from __future__ import annotations

import math

from uvms_mission.viewer.packets import ALTITUDE_NO_HIT

TOUCHDOWN_BELOW = 1.0  # [m] a no-hit right after a reading below this is a touchdown


class AltitudeReplies:
    """The reading the viewer's replies give, with the course's rules.

    The course drains every pending reply once per step and applies the rules to the last one;
    :meth:`update` takes that one.

    Attributes:
        distance: the current reading along the sensor [m]; ``None`` until a reply with a hit.
    """

    def __init__(self) -> None:
        self.distance: float | None = None

    def update(self, distance: float) -> float | None:
        """Take one reply (the viewer's raw value [m]) and return the reading it leaves."""
        if not math.isfinite(distance):
            return self.distance
        if distance != ALTITUDE_NO_HIT:
            self.distance = distance
        elif self.distance is not None and self.distance < TOUCHDOWN_BELOW:
            self.distance = 0.0
        return self.distance
