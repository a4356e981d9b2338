"""The course's Unity viewer: packets, the UDP live link, real-time pacing, streaming a recorded run.

It reads recorded runs through ``runs.reading``, takes the step loop's live hook and what they
stand on; export and the command line stand above it.

The names are imported on first use (:mod:`uvms_mission.base.exports`): the command line reads the
defaults of :mod:`~uvms_mission.viewer.address` without importing the link.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from uvms_mission.base.exports import lazy_exports

_ADDRESS = "uvms_mission.viewer.address"
_LINK = "uvms_mission.viewer.link"
_PACKETS = "uvms_mission.viewer.packets"
_STREAM = "uvms_mission.viewer.stream"
_EXPORTS = {
    "DEFAULT_HOST": _ADDRESS,
    "DEFAULT_PORTS": _ADDRESS,
    "DEFAULT_TIMEOUT": _ADDRESS,
    "ViewerAddress": _ADDRESS,
    "AltitudeReplies": "uvms_mission.viewer.altitude",
    "ViewerError": _LINK,
    "ViewerLink": _LINK,
    "ViewerStatus": _LINK,
    "ViewerTimeoutError": _LINK,
    "Pacer": "uvms_mission.viewer.pacing",
    "altitude_from_packet": _PACKETS,
    "altitude_packet": _PACKETS,
    "arm_packet": _PACKETS,
    "joints_from_arm_packet": _PACKETS,
    "pose_from_vehicle_packet": _PACKETS,
    "vehicle_packet": _PACKETS,
    "vehicle_packet_values": _PACKETS,
    "RecordedStates": _STREAM,
    "frame_step": _STREAM,
    "stream_run": _STREAM,
}
__all__ = [
    "DEFAULT_HOST",
    "DEFAULT_PORTS",
    "DEFAULT_TIMEOUT",
    "AltitudeReplies",
    "Pacer",
    "RecordedStates",
    "ViewerAddress",
    "ViewerError",
    "ViewerLink",
    "ViewerStatus",
    "ViewerTimeoutError",
    "altitude_from_packet",
    "altitude_packet",
    "arm_packet",
    "frame_step",
    "joints_from_arm_packet",
    "pose_from_vehicle_packet",
    "stream_run",
    "vehicle_packet",
    "vehicle_packet_values",
]
__getattr__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:
    from uvms_mission.viewer.address import DEFAULT_HOST, DEFAULT_PORTS, DEFAULT_TIMEOUT, ViewerAddress
    from uvms_mission.viewer.altitude import AltitudeReplies
    from uvms_mission.viewer.link import ViewerError, ViewerLink, ViewerStatus, ViewerTimeoutError
    from uvms_mission.viewer.pacing import Pacer
    from uvms_mission.viewer.packets import (
        altitude_from_packet,
        altitude_packet,
        arm_packet,
        joints_from_arm_packet,
        pose_from_vehicle_packet,
        vehicle_packet,
        vehicle_packet_values,
    )
    from uvms_mission.viewer.stream import RecordedStates, frame_step, stream_run
