"""Task types of the iCAT hierarchy: the base and its declaration vocabulary, and the registry.

Everything a plug-in needs is named here (``Task``, ``parameter``, ``kernel``, the slots and
the ``NEEDS_*`` bits). It imports the models, the math and the base; the step loop and
everything else stand above it.

The built-in types live one per module (``uvms_mission.tasks.alignment``...); look them up by
name with :func:`task_class`.
"""

from uvms_mission.base.jit import kernel
from uvms_mission.models.kinematics import NEEDS_ALTITUDE, NEEDS_MANIPULABILITY, NEEDS_TOOL_JACOBIAN
from uvms_mission.tasks.forms import Form, Size, choice_of, floats_of, integers_of, slots, value_of
from uvms_mission.tasks.parameters import GoalFrame, GoalRef, NoParameters, PointRef, parameter
from uvms_mission.tasks.registry import (
    ENTRY_POINT_GROUP,
    RegisteredType,
    TaskDeclarationError,
    plugin_failures,
    register,
    registered,
    task_class,
    task_types,
)
from uvms_mission.tasks.task import (
    Activation,
    BuildContext,
    CommonParameters,
    Task,
    TaskArgumentError,
    TaskState,
)

__all__ = [
    "ENTRY_POINT_GROUP",
    "NEEDS_ALTITUDE",
    "NEEDS_MANIPULABILITY",
    "NEEDS_TOOL_JACOBIAN",
    "Activation",
    "BuildContext",
    "CommonParameters",
    "Form",
    "GoalFrame",
    "GoalRef",
    "NoParameters",
    "PointRef",
    "RegisteredType",
    "Size",
    "Task",
    "TaskArgumentError",
    "TaskDeclarationError",
    "TaskState",
    "choice_of",
    "floats_of",
    "integers_of",
    "kernel",
    "parameter",
    "plugin_failures",
    "register",
    "registered",
    "slots",
    "task_class",
    "task_types",
    "value_of",
]
