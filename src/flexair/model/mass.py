"""Mass properties of rigidly joined parts, shared by the controller's model and the simulator."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def combine_parts(parts: Sequence[tuple[float, np.ndarray, np.ndarray]]
                  ) -> tuple[float, np.ndarray, np.ndarray]:
    """Total mass, CoM and inertia about that CoM of parts (mass, com, inertia about own com).

    A negative mass subtracts a part (e.g. a rotor unit that the simulator moves onto a gimbal).
    """
    mass = sum(p[0] for p in parts)
    com = sum(p[0] * np.asarray(p[1]) for p in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = np.asarray(c) - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia
