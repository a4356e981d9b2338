"""Headless matplotlib, imported on demand (it is the ``plot`` extra)."""

from __future__ import annotations

from types import ModuleType

from uvms_mission.errors import UvmsMissionError

MATPLOTLIB_MISSING = "matplotlib is not installed; install the extra: pip install 'uvms-mission[plot]'"


def pyplot() -> ModuleType:
    """``matplotlib.pyplot`` on the non-interactive Agg backend.

    Raises:
        UvmsMissionError: matplotlib is missing; the message says what to install.
    """
    try:
        import matplotlib
    except ImportError:
        raise UvmsMissionError(MATPLOTLIB_MISSING) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
