"""The ``foxglove`` extra, imported on demand: Foxglove's SDK (schemas, MCAP writing, WebSocket server).

Nothing imports it until an export or a live server is asked for, so the default install and the
start-up of the other commands do not change; without it those commands say what to install.
"""

from __future__ import annotations

from types import ModuleType

from uvms_mission.errors import UvmsMissionError

FOXGLOVE_MISSING = (
    "the Foxglove SDK is not installed (MCAP files and the Foxglove server need it); "
    "install the extra: pip install 'uvms-mission[foxglove]'"
)


class FoxgloveMissingError(UvmsMissionError):
    """The ``foxglove`` extra is not installed."""


def foxglove_sdk() -> ModuleType:
    """The ``foxglove`` package with its ``messages``, ``channels`` and ``mcap`` modules loaded.

    Raises:
        FoxgloveMissingError: the extra is not installed.
    """
    try:
        import foxglove
        import foxglove.channels
        import foxglove.mcap
        import foxglove.messages
    except ImportError:
        raise FoxgloveMissingError(FOXGLOVE_MISSING) from None
    return foxglove
