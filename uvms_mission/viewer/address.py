"""Where the course's Unity viewer is: its host and UDP ports, and the link's defaults.

Kept apart from the link (sockets, numpy) so that the command line can show the defaults in its
help without importing it.
"""

from __future__ import annotations

from dataclasses import dataclass

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORTS = (15000, 15001, 15003)  # arm, vehicle, altitude (the course's)
DEFAULT_TIMEOUT = 2.0  # [s] without an altitude reply before the run stops


@dataclass(frozen=True)
class ViewerAddress:
    """Where the viewer is: its host and the three UDP ports of the protocol.

    Attributes:
        host: name or address of the machine running the viewer.
        arm_port: where the viewer listens for arm packets.
        vehicle_port: where the viewer listens for vehicle packets.
        altitude_port: where this side listens for the viewer's altitude replies (0: any free port).
    """

    host: str = DEFAULT_HOST
    arm_port: int = DEFAULT_PORTS[0]
    vehicle_port: int = DEFAULT_PORTS[1]
    altitude_port: int = DEFAULT_PORTS[2]
