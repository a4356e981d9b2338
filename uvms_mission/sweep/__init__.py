"""Parameter sweeps: many variants of one mission, one table."""

from uvms_mission.sweep.executors import DaskExecutor, Executor, InProcessExecutor, LocalPoolExecutor, make_executor
from uvms_mission.sweep.runner import LoadedSweep, SweepReport, SweepRow, load_sweep, run_sweep
from uvms_mission.sweep.schema import SweepSpec

__all__ = [
    "DaskExecutor",
    "Executor",
    "InProcessExecutor",
    "LoadedSweep",
    "LocalPoolExecutor",
    "SweepReport",
    "SweepRow",
    "SweepSpec",
    "load_sweep",
    "make_executor",
    "run_sweep",
]
