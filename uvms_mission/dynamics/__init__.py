"""Vehicle dynamics: Fossen's model, thrusters, the velocity controller and the compiled plant.

A sibling of ``models`` (same layer): it imports the math and the base.
"""

from uvms_mission.dynamics.frames import eta_from_pose, flu_from_frd, matrix_between, pose_from_eta
from uvms_mission.dynamics.model import coriolis_matrix, rigid_body_mass, vehicle_acceleration
from uvms_mission.dynamics.plant import advance, pack_plant, plant_columns, plant_failure
from uvms_mission.dynamics.profile import (
    ArmServo,
    DynamicPlant,
    Thruster,
    UnstableLoop,
    VehicleProfile,
    VelocityController,
    unstable_loops,
)
from uvms_mission.dynamics.summary import peak_thrust, plant_summary, saturated_fraction, tracking_rms
from uvms_mission.dynamics.thrusters import AXIS_NAMES, allocation_matrix, configuration_matrix, missing_axes

__all__ = [
    "AXIS_NAMES",
    "ArmServo",
    "DynamicPlant",
    "Thruster",
    "UnstableLoop",
    "VehicleProfile",
    "VelocityController",
    "advance",
    "allocation_matrix",
    "configuration_matrix",
    "coriolis_matrix",
    "eta_from_pose",
    "flu_from_frd",
    "matrix_between",
    "missing_axes",
    "pack_plant",
    "peak_thrust",
    "plant_columns",
    "plant_failure",
    "plant_summary",
    "pose_from_eta",
    "rigid_body_mass",
    "saturated_fraction",
    "tracking_rms",
    "unstable_loops",
    "vehicle_acceleration",
]
