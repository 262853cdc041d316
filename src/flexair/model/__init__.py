"""The controller's model: kinematics, loop closure, thrust model, Q(q) and the wrench space."""

from flexair.model.robot import MeasuredThrusterPose, ModelState, RobotModel
from flexair.model.thrust import (
    WRENCH_ROWS,
    ThrustLayout,
    allocation_matrix,
    thrust_commands,
    thrust_layout,
    unit_wrench,
    virtual_thrusts,
)

__all__ = [
    "WRENCH_ROWS",
    "MeasuredThrusterPose",
    "ModelState",
    "RobotModel",
    "ThrustLayout",
    "allocation_matrix",
    "thrust_commands",
    "thrust_layout",
    "unit_wrench",
    "virtual_thrusts",
]
