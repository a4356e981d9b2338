"""uvms-mission: declarative missions for underwater vehicle-manipulator systems (iCAT control).

The names below are imported on first use, so that importing one part of the package (the step
loop, the task layer) does not import the others (the file formats, pydantic, YAML, pandas).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from uvms_mission.base.exports import lazy_exports
from uvms_mission.version import __version__

# name -> the module that defines it
_EXPORTS = {
    "compile": "uvms_mission.api",
    "load": "uvms_mission.api",
    "run": "uvms_mission.api",
    "InputError": "uvms_mission.errors",
    "UvmsMissionError": "uvms_mission.errors",
    "read_run": "uvms_mission.viz.dataframes",
    "read_sweep": "uvms_mission.viz.dataframes",
    "read_study": "uvms_mission.viz.dataframes",
    "Robot": "uvms_mission.models.robot",
    "load_robot": "uvms_mission.formats.robot_file",
    "RunResult": "uvms_mission.simulation.run_result",
}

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
    "read_study",
    "read_sweep",
    "run",
]

__getattr__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:
    from uvms_mission.api import compile, load, run
    from uvms_mission.errors import InputError, UvmsMissionError
    from uvms_mission.formats.robot_file import load_robot
    from uvms_mission.models.robot import Robot
    from uvms_mission.simulation.run_result import RunResult
    from uvms_mission.viz.dataframes import read_run, read_study, read_sweep
