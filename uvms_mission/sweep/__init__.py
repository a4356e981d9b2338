"""Parameter sweeps: many variants of one mission, one table."""

from uvms_mission.sweep.executors import DaskExecutor, Executor, InProcessExecutor, LocalPoolExecutor, make_executor
from uvms_mission.sweep.loader import LoadedSweep, is_sweep_file, load_sweep, multirun, validate_sweep
from uvms_mission.sweep.runner import SweepReport, SweepRow, run_sweep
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
    "is_sweep_file",
    "load_sweep",
    "make_executor",
    "multirun",
    "run_sweep",
    "validate_sweep",
]
