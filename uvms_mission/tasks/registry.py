"""The task registry: YAML ``type`` name -> task class."""

from __future__ import annotations

from uvms_mission.errors import UnknownNameError
from uvms_mission.tasks.altitude import AltitudeTask, MinimumAltitudeTask
from uvms_mission.tasks.arm import JointLimitsTask, ManipulabilityTask, PreferredShapeTask
from uvms_mission.tasks.attitude import AlignmentTask, HorizontalAttitudeTask
from uvms_mission.tasks.task import Task
from uvms_mission.tasks.tool import ToolOrientationTask, ToolPositionTask
from uvms_mission.tasks.vehicle import (
    VehicleNullVelocityTask,
    VehicleOrientationTask,
    VehiclePositionTask,
    VehicleVelocityTask,
)

TASK_TYPES: dict[str, type[Task]] = {
    cls.type_name: cls
    for cls in (
        VehiclePositionTask,
        VehicleOrientationTask,
        HorizontalAttitudeTask,
        MinimumAltitudeTask,
        AltitudeTask,
        AlignmentTask,
        ToolPositionTask,
        ToolOrientationTask,
        VehicleNullVelocityTask,
        VehicleVelocityTask,
        JointLimitsTask,
        ManipulabilityTask,
        PreferredShapeTask,
    )
}


def task_class(type_name: str) -> type[Task]:
    """The task class registered under a YAML ``type``.

    Raises:
        UnknownNameError: an unknown type; the message lists the registered ones.
    """
    try:
        return TASK_TYPES[type_name]
    except KeyError:
        raise UnknownNameError("task type", type_name, list(TASK_TYPES)) from None
