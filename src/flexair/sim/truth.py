"""What the plant reports of the truth (for logging, scoring and tests; never the controller)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


@dataclass(frozen=True)
class TrueState:
    """Ground truth (world frame unless ``_base``; base angular velocity in the base frame)."""

    t_s: float
    base_position_m: np.ndarray
    base_rotation: np.ndarray
    base_velocity_m_s: np.ndarray
    base_angular_velocity_rad_s: np.ndarray
    com_position_m: np.ndarray
    joint_angles_rad: np.ndarray
    joint_velocities_rad_s: np.ndarray
    gimbal_angles_rad: np.ndarray
    thrust_n: np.ndarray  # after the motor lag
    bend_rad: np.ndarray  # total horizontal bend of each tendon link
    thrust5_position_m: np.ndarray
    thrust5_rotation: np.ndarray
    thrust5_position_base_m: np.ndarray
    u5_base: np.ndarray
    psi_roll_rad: float
    loop_error_m: float
    loop_error_rad: float
    qpos: np.ndarray
    qvel: np.ndarray


class LoggedTruth(NamedTuple):
    """What the run loop logs of the truth each cycle (``Plant.logged_truth``; views)."""

    base_position_m: np.ndarray
    base_rotation: np.ndarray
    com_position_m: np.ndarray
    bend_rad: np.ndarray
    thrust5_position_m: np.ndarray
    thrust5_rotation: np.ndarray
    thrust5_position_base_m: np.ndarray
    u5_base: np.ndarray
    psi_roll_rad: float
    thrust_n: np.ndarray
    loop_error_m: float


class ContactForce(NamedTuple):
    robot_geom: str
    other_geom: str
    position_m: np.ndarray
    force_on_robot_n: np.ndarray  # world frame
