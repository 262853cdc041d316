"""A minimal plant for controller tests: the robot as one rigid body (paper eqs. 7-8), no MuJoCo.

Thrusts follow their commands with a first-order lag; the wrench they make is Q(q) lambda of the
true shape. Integrated with semi-implicit Euler at 1 kHz.
"""

from __future__ import annotations

import numpy as np

from flexair.control import StateEstimate
from flexair.control.estimator import exp_so3
from flexair.model import ModelState, virtual_thrusts

GRAVITY = np.array([0.0, 0.0, -9.80665])


class RigidBodyPlant:
    def __init__(self, state: ModelState, time_constant_s: float = 0.025) -> None:
        self.state = state
        self.mass = state.model.total_mass_kg
        self.cog_base = state.cog_base_m.copy()
        self.inertia = state.inertia_kg_m2.copy()
        self.Q = state.Q.copy()
        self.layout = state.model.layout
        self.time_constant_s = time_constant_s
        self.cog = np.zeros(3)
        self.R = np.eye(3)
        self.v = np.zeros(3)
        self.omega = np.zeros(3)
        self.lam = np.zeros(self.layout.n_columns)

    def estimate(self) -> StateEstimate:
        base = self.cog - self.R @ self.cog_base
        v_base = self.v - self.R @ np.cross(self.omega, self.cog_base)
        return StateEstimate(base, self.R.copy(), v_base, self.omega.copy())

    def step(self, thrust_n: np.ndarray, gimbal_rad: np.ndarray, dt_s: float = 0.001) -> None:
        target = virtual_thrusts(self.layout, thrust_n, gimbal_rad)
        self.lam += (target - self.lam) * (dt_s / self.time_constant_s)
        wrench = self.Q @ self.lam
        self.v += (self.R @ wrench[:3] / self.mass + GRAVITY) * dt_s
        self.cog += self.v * dt_s
        inertia = self.inertia
        torque = wrench[3:] - np.cross(self.omega, inertia @ self.omega)
        self.omega += np.linalg.solve(inertia, torque) * dt_s
        self.R = self.R @ exp_so3(self.omega * dt_s)
