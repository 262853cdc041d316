"""What the plant reports of the truth (for logging, scoring and tests; never the controller)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


@dataclass(frozen=True)
class TrueState:
    """Ground truth (world frame unless ``_base``; base angular velocity in the base frame).

    ``tracked_*``: one row per tracked thruster (``Description.tracked_thrusters``, in order): its
    rotor site's position and rotation (z along the thrust axis), both also in the base frame
    (``tracked_axis_base`` is the thrust axis u_k), and its roll relative to level
    (``Plant.tracked_roll_rad``; the paper's psi_roll for thrust5).
    """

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
    tracked_position_m: np.ndarray  # (tracked, 3)
    tracked_rotation: np.ndarray  # (tracked, 3, 3)
    tracked_position_base_m: np.ndarray  # (tracked, 3)
    tracked_axis_base: np.ndarray  # (tracked, 3)
    tracked_roll_rad: np.ndarray  # (tracked,)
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
    tracked_position_m: np.ndarray  # (tracked, 3)
    tracked_rotation: np.ndarray  # (tracked, 3, 3)
    tracked_position_base_m: np.ndarray  # (tracked, 3)
    tracked_axis_base: np.ndarray  # (tracked, 3)
    tracked_roll_rad: np.ndarray  # (tracked,)
    thrust_n: np.ndarray
    loop_error_m: float


class ContactForce(NamedTuple):
    robot_geom: str
    other_geom: str
    position_m: np.ndarray
    force_on_robot_n: np.ndarray  # world frame


def in_base_frame(rotation: np.ndarray, origin: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Rows ``R^T (p - o)`` for the rows p of ``points`` (n, 3), one matrix-vector product each:
    the same numbers as the one-point expression (one matrix product over all rows would run
    another BLAS kernel), written into one new array (every cycle: no list of rows)."""
    transposed = rotation.T
    if len(points) == 1:  # the usual one tracked thruster: no loop, the same product
        return transposed.dot(points[0] - origin).reshape(1, 3)
    out = np.empty((len(points), 3))
    for i, point in enumerate(points):
        out[i] = transposed.dot(point - origin)
    return out


def axes_in_base_frame(rotation: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Rows ``R^T r[:, 2]`` (each z axis of ``rotations`` (n, 3, 3) in the frame ``rotation``),
    one matrix-vector product each, as ``in_base_frame``."""
    transposed = rotation.T
    if len(rotations) == 1:
        return transposed.dot(rotations[0][:, 2]).reshape(1, 3)
    out = np.empty((len(rotations), 3))
    for i, other in enumerate(rotations):
        out[i] = transposed.dot(other[:, 2])
    return out
