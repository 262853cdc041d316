"""The thrust wrench space: how much force and torque is left while gravity is compensated.

The paper's claim is that thrust5 on the flexible link expands the feasible wrench space. Here
that is measured as margins: for each controllable wrench axis and sign, the largest extra force
(N) or torque (N m) that the thrusters can add to the hover wrench within their bounds, keeping
every other axis at its hover value (a linear programme per axis, solved by HiGHS).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from flexair.model.thrust import WRENCH_ROWS

GRAVITY_M_S2 = 9.80665


@dataclass(frozen=True)
class WrenchMargins:
    hover_feasible: bool
    margins: dict  # e.g. {"fz+": 40.1, "fz-": 45.0, "tx+": ...}; None where hover is infeasible
    min_force_n: float | None  # the smallest force margin over the controllable force axes
    min_torque_n_m: float | None
    hover_max_thrust_ratio: float | None  # largest |lambda| / bound of the least-norm hover

    def to_dict(self) -> dict:
        return {
            "hover_feasible": self.hover_feasible,
            "margins": self.margins,
            "min_force_n": self.min_force_n,
            "min_torque_n_m": self.min_torque_n_m,
            "hover_max_thrust_ratio": self.hover_max_thrust_ratio,
        }


def hover_wrench(mass_kg: float, gravity_m_s2: float = GRAVITY_M_S2) -> np.ndarray:
    """The wrench that holds the robot level against gravity, in the (level) CoG frame."""
    return np.array([0.0, 0.0, mass_kg * gravity_m_s2, 0.0, 0.0, 0.0])


def wrench_margins(
    Q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    rows: tuple[int, ...],
    base_wrench: np.ndarray,
) -> WrenchMargins:
    A = Q[list(rows)]
    b = base_wrench[list(rows)]
    n = Q.shape[1]
    bounds = list(zip(lower, upper, strict=True))
    hover = linprog(np.zeros(n), A_eq=A, b_eq=b, bounds=bounds, method="highs")
    if hover.status != 0:
        margins = {f"{WRENCH_ROWS[r]}{s}": None for r in rows for s in "+-"}
        return WrenchMargins(False, margins, None, None, None)
    # Thrust use at hover: the least-norm solution (bounds aside), as a fraction of each bound.
    least_norm = np.linalg.pinv(A) @ b
    span = np.maximum(np.abs(upper), np.abs(lower))
    ratio = float(np.max(np.abs(least_norm) / np.where(span > 0, span, 1.0)))
    margins: dict = {}
    for k, row in enumerate(rows):
        for sign, label in ((1.0, "+"), (-1.0, "-")):
            # variables (lambda, t): maximise t s.t. A lambda - sign e_k t = b
            column = np.zeros((len(rows), 1))
            column[k, 0] = -sign
            cost = np.zeros(n + 1)
            cost[-1] = -1.0
            result = linprog(
                cost,
                A_eq=np.hstack([A, column]),
                b_eq=b,
                bounds=bounds + [(0.0, None)],
                method="highs",
            )
            margins[f"{WRENCH_ROWS[row]}{label}"] = (
                float(result.x[-1]) if result.status == 0 else 0.0
            )
    force = [v for key, v in margins.items() if key[0] == "f"]
    torque = [v for key, v in margins.items() if key[0] == "t"]
    return WrenchMargins(
        True, margins, min(force) if force else None, min(torque) if torque else None, ratio
    )
