"""uvms-mission: declarative missions for underwater vehicle-manipulator systems (iCAT control)."""

from uvms_mission.numba_cache import use_writable_numba_cache

use_writable_numba_cache()  # before any module below imports numba

from uvms_mission.api import compile, load, run  # noqa: E402
from uvms_mission.errors import InputError, UvmsMissionError  # noqa: E402
from uvms_mission.robot import Robot  # noqa: E402
from uvms_mission.robot_file import load_robot  # noqa: E402
from uvms_mission.run_result import RunResult  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "InputError",
    "Robot",
    "RunResult",
    "UvmsMissionError",
    "__version__",
    "compile",
    "load",
    "load_robot",
    "run",
]
