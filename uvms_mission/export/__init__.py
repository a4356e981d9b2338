"""Runs for the tools roboticists use: MCAP files for Foxglove and a live Foxglove WebSocket server.

It imports the viewer's pacing, the run files and what they stand on; only the API and the
command line stand above it.

The names below are loaded on first use (PEP 562), so that the command line, which offers these
commands, does not pay for importing them until one runs.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from uvms_mission.export.channels import NUMERIC_TOPICS, RunChannels, nanoseconds
    from uvms_mission.export.foxglove_live import FoxgloveLink, FoxgloveServer, serve_recorded_run
    from uvms_mission.export.frame_tree import FrameTree, compose, goal_frames, quaternions_from_rotations
    from uvms_mission.export.mcap_file import export_run, mcap_bytes, run_mcap_files, write_mcap
    from uvms_mission.export.sdk import FOXGLOVE_MISSING, FoxgloveMissingError, foxglove_sdk

_MODULES = {
    "NUMERIC_TOPICS": "channels",
    "RunChannels": "channels",
    "nanoseconds": "channels",
    "FoxgloveLink": "foxglove_live",
    "FoxgloveServer": "foxglove_live",
    "serve_recorded_run": "foxglove_live",
    "FrameTree": "frame_tree",
    "compose": "frame_tree",
    "goal_frames": "frame_tree",
    "quaternions_from_rotations": "frame_tree",
    "export_run": "mcap_file",
    "mcap_bytes": "mcap_file",
    "run_mcap_files": "mcap_file",
    "write_mcap": "mcap_file",
    "FOXGLOVE_MISSING": "sdk",
    "FoxgloveMissingError": "sdk",
    "foxglove_sdk": "sdk",
}

__all__ = [
    "FOXGLOVE_MISSING",
    "NUMERIC_TOPICS",
    "FoxgloveLink",
    "FoxgloveMissingError",
    "FoxgloveServer",
    "FrameTree",
    "RunChannels",
    "compose",
    "export_run",
    "foxglove_sdk",
    "goal_frames",
    "mcap_bytes",
    "nanoseconds",
    "quaternions_from_rotations",
    "run_mcap_files",
    "serve_recorded_run",
    "write_mcap",
]


def __getattr__(name: str) -> Any:
    if name not in _MODULES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_MODULES[name]}"), name)
