"""An independent answer for the wrench-margin tests: the margins as linear programmes (HiGHS).

Hover is feasible iff ``A lambda = b`` has a solution within the bounds; the margin along
``sign * e_k`` is ``max t`` s.t. ``A lambda - sign e_k t = b``, bounds, ``t >= 0``.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog


def highs_margins(Q: np.ndarray, lower: np.ndarray, upper: np.ndarray, rows: tuple[int, ...],
                  base_wrench: np.ndarray) -> dict[tuple[int, float], float] | None:
    """{(row, sign): margin}, or None where HiGHS finds the hover wrench infeasible."""
    A = Q[list(rows)]
    b = base_wrench[list(rows)]
    n = Q.shape[1]
    bounds = list(zip(lower, upper, strict=True))
    if linprog(np.zeros(n), A_eq=A, b_eq=b, bounds=bounds, method="highs").status != 0:
        return None
    margins = {}
    for k, row in enumerate(rows):
        for sign in (1.0, -1.0):
            column = np.zeros((len(rows), 1))
            column[k, 0] = -sign
            cost = np.zeros(n + 1)
            cost[-1] = -1.0
            result = linprog(cost, A_eq=np.hstack([A, column]), b_eq=b,
                             bounds=bounds + [(0.0, None)], method="highs")
            assert result.status == 0  # t = 0 is feasible once hover is
            margins[(row, sign)] = float(result.x[-1])
    return margins
