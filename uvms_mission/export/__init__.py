"""Runs for the tools roboticists use: MCAP files for Foxglove and a live Foxglove WebSocket server."""

from uvms_mission.export.channels import NUMERIC_TOPICS, RunChannels, nanoseconds
from uvms_mission.export.frame_tree import FrameTree, compose, goal_frames, quaternions_from_rotations
from uvms_mission.export.mcap_file import MCAP_FILE, export_run, mcap_bytes, run_mcap_files, write_mcap
from uvms_mission.export.sdk import FOXGLOVE_MISSING, FoxgloveMissingError

__all__ = [
    "FOXGLOVE_MISSING",
    "MCAP_FILE",
    "NUMERIC_TOPICS",
    "FoxgloveMissingError",
    "FrameTree",
    "RunChannels",
    "compose",
    "export_run",
    "goal_frames",
    "mcap_bytes",
    "nanoseconds",
    "quaternions_from_rotations",
    "run_mcap_files",
    "write_mcap",
]
