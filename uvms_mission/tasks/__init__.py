"""Task types of the iCAT hierarchy, one module per family."""

from uvms_mission.tasks.altitude import AltitudeTask, MinimumAltitudeTask
from uvms_mission.tasks.arm import JointLimitsTask, ManipulabilityTask, PreferredShapeTask
from uvms_mission.tasks.attitude import AlignmentTask, HorizontalAttitudeTask
from uvms_mission.tasks.registry import TASK_TYPES, task_class
from uvms_mission.tasks.task import Activation, Task, TaskState
from uvms_mission.tasks.tool import ToolOrientationTask, ToolPositionTask
from uvms_mission.tasks.vehicle import (
    VehicleNullVelocityTask,
    VehicleOrientationTask,
    VehiclePositionTask,
    VehicleVelocityTask,
)

__all__ = [
    "TASK_TYPES",
    "Activation",
    "AlignmentTask",
    "AltitudeTask",
    "HorizontalAttitudeTask",
    "JointLimitsTask",
    "ManipulabilityTask",
    "MinimumAltitudeTask",
    "PreferredShapeTask",
    "Task",
    "TaskState",
    "ToolOrientationTask",
    "ToolPositionTask",
    "VehicleNullVelocityTask",
    "VehicleOrientationTask",
    "VehiclePositionTask",
    "VehicleVelocityTask",
    "task_class",
]
