"""Parameter sweeps: many variants of one mission, one table.

It imports the run files (``runs``), the file formats and what they stand on; the studies,
figures, viewer, export and command line stand above it.

The names are imported on first use (:mod:`uvms_mission.base.exports`): validating a sweep file does
not import the executors.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from uvms_mission.base.exports import lazy_exports

_EXECUTORS = "uvms_mission.sweep.executors"
_LOADER = "uvms_mission.sweep.loader"
_RUNNER = "uvms_mission.sweep.runner"
_EXPORTS = {
    "DaskExecutor": _EXECUTORS,
    "Executor": _EXECUTORS,
    "InProcessExecutor": _EXECUTORS,
    "LocalPoolExecutor": _EXECUTORS,
    "make_executor": _EXECUTORS,
    "LoadedSweep": _LOADER,
    "is_sweep_file": "uvms_mission.sweep.files",
    "load_sweep": _LOADER,
    "multirun": _LOADER,
    "validate_sweep": _LOADER,
    "SweepReport": _RUNNER,
    "SweepRow": _RUNNER,
    "run_sweep": _RUNNER,
    "SweepSpec": "uvms_mission.sweep.schema",
}
__all__ = [
    "DaskExecutor",
    "Executor",
    "InProcessExecutor",
    "LoadedSweep",
    "LocalPoolExecutor",
    "SweepReport",
    "SweepRow",
    "SweepSpec",
    "is_sweep_file",
    "load_sweep",
    "make_executor",
    "multirun",
    "run_sweep",
    "validate_sweep",
]
__getattr__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:
    from uvms_mission.sweep.executors import (
        DaskExecutor,
        Executor,
        InProcessExecutor,
        LocalPoolExecutor,
        make_executor,
    )
    from uvms_mission.sweep.files import is_sweep_file
    from uvms_mission.sweep.loader import LoadedSweep, load_sweep, multirun, validate_sweep
    from uvms_mission.sweep.runner import SweepReport, SweepRow, run_sweep
    from uvms_mission.sweep.schema import SweepSpec
