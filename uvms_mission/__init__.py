"""uvms-mission: declarative missions for underwater vehicle-manipulator systems (iCAT control)."""

from uvms_mission.api import compile, load, run
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.frames import read_run, read_sweep
from uvms_mission.robot import Robot
from uvms_mission.robot_file import load_robot
from uvms_mission.run_result import RunResult
from uvms_mission.version import __version__

__all__ = [
    "InputError",
    "Robot",
    "RunResult",
    "UvmsMissionError",
    "__version__",
    "compile",
    "load",
    "load_robot",
    "read_run",
    "read_sweep",
    "run",
]
