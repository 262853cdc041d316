"""What every back-end offers the allocator: set up once, update with Q, solve every cycle.

All back-ends solve the same problem, written around a target thrust ``t``::

    minimise (lambda - t)^T W (lambda - t)   s.t.  A lambda = b,  lower <= lambda <= upper

with A = Q[rows] and b = wrench[rows]; ``t = 0`` is the minimum-thrust objective (eq. 7-9) and
``t = lambda_prev`` (or ``lambda_prev / (1 + eps)``) the thrust-difference objective (eq. 11-13).
A back-end never raises inside the loop: it reports an outcome code and the allocator decides.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from flexair.allocation.diagnostics import MinNormOperator

SOLVED = 0
"""The back-end returned the optimum."""
INFEASIBLE = 1
"""No thrust within bounds produces the wrench (saturation)."""
FAILED = 2
"""The back-end failed for another reason (iteration limit, cycling, numerical trouble)."""
INSIDE = 3
"""The optimum, already clipped to the bounds by the back-end (the allocator need not clip it)."""

# DAQP treats |bound| >= 1e30 as absent; numpy inf is mapped onto it.
DAQP_INFINITY = 1e30


Answer = tuple[np.ndarray | None, int, str]
"""(lambda or None, outcome code, name of the solver that produced it)."""


class Backend(Protocol):
    """A QP back-end for one allocation structure (weights, bounds and rows fixed)."""

    name: str

    def update(self, controlled_q: np.ndarray, operator: MinNormOperator) -> None:
        """Take a new A = Q[rows] (C-contiguous, len(rows) x N) and its min-norm operator."""
        ...

    def solve(self, rhs: np.ndarray, target: np.ndarray | None) -> Answer:
        """Solve for the controlled-row wrench ``rhs``, toward ``target`` (None: least thrust)."""
        ...

    def reset(self) -> None:
        """Forget the warm start (the caller found the last answer wrong)."""
        ...


def meets(matrix: np.ndarray, x: np.ndarray, rhs: np.ndarray, tolerance: float) -> bool:
    """True if ``matrix @ x`` reproduces ``rhs`` to ``tolerance`` x (1 + |rhs|); False for NaN."""
    error = matrix @ x - rhs
    scale = 1.0 + float(rhs.dot(rhs))
    return bool(error.dot(error) <= tolerance * tolerance * scale)
