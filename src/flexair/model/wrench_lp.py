"""The wrench margins as linear programmes (HiGHS): the fallback for robots too large for the
exact zonotope geometry of ``wrench_space`` (more than ``MAX_FACET_CANDIDATES`` facets), and the
independent answer its tests compare against.

Hover is feasible iff ``A lambda = b`` has a solution within the bounds; the margin along
``sign * e_k`` is ``max t`` s.t. ``A lambda - sign e_k t = b``, bounds, ``t >= 0``. scipy's
``optimize`` is imported here only (it costs ~0.4 s), so ``flexair model`` on an ordinary robot
never loads it.
"""

from __future__ import annotations

import numpy as np


def lp_margins(A: np.ndarray, lower: np.ndarray, upper: np.ndarray, b: np.ndarray,
               rows: tuple[int, ...]) -> dict[tuple[int, float], float] | None:
    """{(row, sign): margin} for the controllable rows ``A`` (of ``rows``) and their hover
    wrench ``b``, or None where HiGHS finds hover infeasible."""
    from scipy.optimize import linprog

    n = A.shape[1]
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
            # t = 0 is feasible once hover is; HiGHS may land a hair below an exact zero
            margins[(row, sign)] = max(float(result.x[-1]), 0.0) if result.status == 0 else 0.0
    return margins

