"""Robot descriptions: the one source of truth for the controller's model and the simulator."""

from flexair.description.loader import builtin_robot_names, load_robot, parse_robot
from flexair.description.schema import (
    ControlSettings,
    Description,
    FlexibleLink,
    Joint,
    LeafSpring,
    Loop,
    PidGains,
    PointMass,
    RigidLink,
    SensorSettings,
    Thruster,
    rpy_matrix,
    with_spring_scale,
)

__all__ = [
    "ControlSettings",
    "Description",
    "FlexibleLink",
    "Joint",
    "LeafSpring",
    "Loop",
    "PidGains",
    "PointMass",
    "RigidLink",
    "SensorSettings",
    "Thruster",
    "builtin_robot_names",
    "load_robot",
    "parse_robot",
    "rpy_matrix",
    "with_spring_scale",
]
