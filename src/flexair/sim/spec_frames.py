"""Small MjSpec helpers of the builder: 4x4 frames, their MuJoCo pose, a body's inertial."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from flexair.errors import SimulationError


def set_inertial(body: mujoco.MjsBody, mass: float, com: np.ndarray, inertia: np.ndarray,
                  name: str) -> None:
    inertia = 0.5 * (inertia + inertia.T)
    if mass <= 0.0 or np.linalg.eigvalsh(inertia).min() <= 0.0:
        raise SimulationError(f"{name}: non-positive mass or inertia after combining its parts")
    moments, axes = np.linalg.eigh(inertia)
    if moments[0] + moments[1] < moments[2]:
        # A rigid body's principal moments obey A + B >= C; subtracting a point mass (a rotor
        # unit moved onto its gimbal) can break that by a hair. Raise the two smaller moments
        # just enough, so MuJoCo accepts the body (the change is reported by the test suite's
        # mass-property checks if it ever matters).
        deficit = moments[2] - moments[0] - moments[1]
        moments[:2] += deficit / 2 + 1e-12
        inertia = axes @ np.diag(moments) @ axes.T
    body.explicitinertial = True
    body.mass = float(mass)
    body.ipos = [float(v) for v in com]
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2],
                        inertia[0, 1], inertia[0, 2], inertia[1, 2]]


def quat_z_to(axis: Sequence[float]) -> list[float]:
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, np.asarray(axis, dtype=float))
    return quat.tolist()


def transform(pos: Sequence[float] = (0.0, 0.0, 0.0), rot: np.ndarray | None = None) -> np.ndarray:
    tf = np.eye(4)
    tf[:3, 3] = pos
    if rot is not None:
        tf[:3, :3] = rot
    return tf


TURN_PI = transform(rot=np.diag([-1.0, -1.0, 1.0]))  # Rz(pi): a chain walked backwards


def pose(tf: np.ndarray) -> tuple[list[float], list[float]]:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(tf[:3, :3]).reshape(9))
    return tf[:3, 3].tolist(), quat.tolist()
