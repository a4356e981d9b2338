"""The course's Unity viewer: packets, the UDP live link, real-time pacing, streaming a recorded run."""

from uvms_mission.viewer.altitude import AltitudeReplies
from uvms_mission.viewer.link import (
    DEFAULT_HOST,
    DEFAULT_PORTS,
    DEFAULT_TIMEOUT,
    ViewerAddress,
    ViewerError,
    ViewerLink,
    ViewerStatus,
    ViewerTimeoutError,
)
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
