"""Pose control (paper Sec. IV, end): PID on CoG position and base attitude -> desired wrench.

m r'' = f - m g and I w' = -w x I w + tau (eqs. 7-8), with r'' and w' from PID controllers.
A fully actuated robot (all six wrench rows controllable) keeps its attitude level and makes
horizontal force directly; an under-actuated one (rows fz, tx, ty, tz: all thrust axes parallel)
tilts toward the desired acceleration, bounded by ``max_tilt_command_rad``, and only its
collective thrust along the body z axis is commanded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexair.control.pid import Pid
from flexair.control.types import Setpoint, StateEstimate
from flexair.description import ControlSettings
from flexair.model.small_vectors import norm

GRAVITY = np.array([0.0, 0.0, 9.80665])
_GRAVITY = tuple(GRAVITY.tolist())
POSITION_INTEGRATION_BAND_M = 0.15  # the position integral runs only this close to the setpoint


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """3-vector cross product (np.cross costs ~10 us on tiny arrays; this runs every cycle)."""
    a0, a1, a2 = a.tolist()  # Python floats: the same IEEE products, without numpy scalars
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _floats(vector) -> list[float]:
    return np.asarray(vector, dtype=float).tolist()


def attitude_error(rotation: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """e_R = 1/2 vee(R_d^T R - R^T R_d), body frame (Lee et al.'s geometric error)."""
    E = desired.T @ rotation - rotation.T @ desired
    return 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])


def desired_rotation(thrust_direction: np.ndarray, yaw_rad: float) -> np.ndarray:
    """The rotation whose z axis is ``thrust_direction`` and whose heading is ``yaw_rad``."""
    z = thrust_direction / norm(thrust_direction)
    heading = np.array([np.cos(yaw_rad), np.sin(yaw_rad), 0.0])
    y = cross(z, heading)
    y /= norm(y)
    rotation = np.empty((3, 3))  # the columns x, y, z (np.column_stack costs 3x more)
    rotation[:, 0] = cross(y, z)
    rotation[:, 1] = y
    rotation[:, 2] = z
    return rotation


@dataclass
class MassProperties:
    """What the pose controller needs of the model (refreshed with Q)."""

    mass_kg: float
    cog_base_m: np.ndarray
    inertia_kg_m2: np.ndarray


class PoseController:
    def __init__(self, settings: ControlSettings, fully_actuated: bool) -> None:
        self.settings = settings
        self.fully_actuated = fully_actuated
        self.position_xy = Pid(settings.xy, 2)
        self.position_z = Pid(settings.z, 1)
        self.attitude_rp = Pid(settings.roll_pitch, 2)
        self.attitude_yaw = Pid(settings.yaw, 1)
        self._level_yaw: float | None = None
        self._level = np.eye(3)

    def reset(self) -> None:
        for pid in (self.position_xy, self.position_z, self.attitude_rp, self.attitude_yaw):
            pid.reset()

    def wrench(
        self,
        estimate: StateEstimate,
        setpoint: Setpoint,
        mass: MassProperties,
        dt_s: float,
        hold_integral: bool = False,
    ) -> np.ndarray:
        """The desired wrench [f; tau] in the CoG frame.

        Elementwise steps run on Python floats (the same IEEE operations in the same order as
        numpy's, so the same numbers, without numpy's per-call cost on 3-vectors); products of
        matrices stay numpy's."""
        R = estimate.rotation
        omega = estimate.angular_velocity_rad_s
        cog_world = (estimate.position_m + R @ mass.cog_base_m).tolist()
        cog_velocity = (estimate.velocity_m_s + R @ cross(omega, mass.cog_base_m)).tolist()
        error = [s - c for s, c in zip(_floats(setpoint.position_m), cog_world, strict=True)]
        error_rate = [s - c for s, c in zip(_floats(setpoint.velocity_m_s), cog_velocity,
                                            strict=True)]
        # Anti-windup: integrate the position error only near the setpoint, so a takeoff ramp the
        # robot lags behind (or time spent on the ground) does not wind the integral up.
        hold_position = hold_integral or any(abs(e) > POSITION_INTEGRATION_BAND_M
                                             for e in error)
        correction = (self.position_xy.update_floats(error[:2], error_rate[:2], dt_s,
                                                     hold_position)
                      + self.position_z.update_floats(error[2:], error_rate[2:], dt_s,
                                                      hold_position))
        mass_kg = mass.mass_kg
        force_world = np.array([mass_kg * ((a + c) + g) for a, c, g in zip(
            _floats(setpoint.acceleration_m_s2), correction, _GRAVITY, strict=True)])

        if self.fully_actuated:
            if self._level_yaw != setpoint.yaw_rad:  # level attitude: rebuilt only on a new yaw
                self._level = desired_rotation(np.array([0.0, 0.0, 1.0]), setpoint.yaw_rad)
                self._level_yaw = setpoint.yaw_rad
            desired = self._level
            force = R.T @ force_world
        else:
            direction = force_world / max(norm(force_world), 1e-9)
            cos_tilt = float(direction[2])  # clipped to [-1, 1] (NaN kept), as np.clip would
            tilt = np.arccos(cos_tilt if cos_tilt != cos_tilt else max(-1.0, min(1.0, cos_tilt)))
            limit = self.settings.max_tilt_command_rad
            if tilt > limit:  # keep the horizontal direction, bound the tilt
                horizontal = direction[:2] / max(norm(direction[:2]), 1e-12)
                direction = np.array([*(np.sin(limit) * horizontal), np.cos(limit)])
            desired = desired_rotation(direction, setpoint.yaw_rad)
            force = np.array([0.0, 0.0, max(force_world @ R[:, 2], 0.0)])

        e_R = attitude_error(R, desired).tolist()
        rates = omega.tolist()
        angular_acceleration = np.array([-v for v in (
            self.attitude_rp.update_floats(e_R[:2], rates[:2], dt_s, hold_integral)
            + self.attitude_yaw.update_floats(e_R[2:], rates[2:], dt_s, hold_integral))])
        inertia = mass.inertia_kg_m2
        torque = inertia @ angular_acceleration + cross(omega, inertia @ omega)
        return np.concatenate([force, torque])
