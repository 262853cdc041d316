"""Analysis helpers: the W-weighted minimum-norm operator, null-space drift and bound activity.

The thrust-difference objective has no restoring term in Q's null space, so over a long run its
solution can drift away from the minimum-thrust one while producing the same wrench. These helpers
measure that drift and how many thrusts sit on their bounds, for logging next to each solve.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# Singular values of Q W^-1/2 below this fraction of the largest count as zero (rank loss).
RANK_TOLERANCE = 1e-9
# Cholesky pivots of A W^-1 A^T below this fraction of the largest send the operator to the SVD.
CHOLESKY_PIVOT_RATIO = 1e-6


class MinNormOperator(NamedTuple):
    """``gain`` maps a wrench (controlled rows) to the W-weighted minimum-norm thrust.

    ``gain = W^-1/2 (A W^-1/2)^+`` for A = Q[rows]; ``null_projector = I - gain @ A`` keeps the
    part of a thrust vector that produces no wrench on the controlled rows. ``rank`` < len(rows)
    means some requested wrench combinations cannot be produced at all.
    """

    gain: np.ndarray
    null_projector: np.ndarray
    rank: int


def min_norm_operator(controlled_q: np.ndarray, weights: np.ndarray) -> MinNormOperator:
    """Operator of ``argmin lambda^T W lambda s.t. A lambda = b`` (pseudo-inverse if A is rank
    deficient). A Cholesky factor of A W^-1 A^T serves the usual full-rank case (cheap at the Q
    rate); an SVD takes over when that factor shows (near) rank loss."""
    scaled = controlled_q / weights
    gram = scaled @ controlled_q.T
    try:
        factor = np.linalg.cholesky(gram)
        pivots = np.abs(np.diag(factor))
        full_rank = pivots.min() > CHOLESKY_PIVOT_RATIO * pivots.max()
    except np.linalg.LinAlgError:
        full_rank = False
    if full_rank:
        try:  # the pivot test passes some singular Gram matrices by rounding
            gain = np.linalg.solve(gram, scaled).T
            rank = controlled_q.shape[0]
        except np.linalg.LinAlgError:
            full_rank = False
    if not full_rank:
        scale = 1.0 / np.sqrt(weights)
        u, s, vt = np.linalg.svd(controlled_q * scale, full_matrices=False)
        rank = int(np.sum(s > RANK_TOLERANCE * s[0])) if s.size and s[0] > 0 else 0
        inverse_s = np.zeros_like(s)
        inverse_s[:rank] = 1.0 / s[:rank]
        gain = (scale[:, None] * vt.T) @ (inverse_s[:, None] * u.T)
    null_projector = np.eye(weights.shape[0]) - gain @ controlled_q
    return MinNormOperator(np.ascontiguousarray(gain), np.ascontiguousarray(null_projector), rank)


def nullspace_component(
    q: np.ndarray,
    lambda_full: np.ndarray,
    weights: np.ndarray,
    rows: tuple[int, ...] = (0, 1, 2, 3, 4, 5),
) -> np.ndarray:
    """``lambda_full`` minus the W-weighted minimum-norm thrust giving the same controlled wrench.

    When the wrench is met this is ``lambda - lambda_min_thrust`` (unbounded minimum thrust), which
    lies in null(Q[rows]): the redistribution the allocator added on top of the wrench.
    """
    controlled = np.asarray(q, dtype=float)[list(rows)]
    operator = min_norm_operator(controlled, np.asarray(weights, dtype=float))
    return operator.null_projector @ np.asarray(lambda_full, dtype=float)


class BoundActivity(NamedTuple):
    """Which thrusts sit on their lower or upper bound (within ``tolerance``)."""

    at_lower: np.ndarray
    at_upper: np.ndarray

    @property
    def count(self) -> int:
        """Number of active bounds."""
        return int(self.at_lower.sum() + self.at_upper.sum())


def bound_activity(
    lambda_full: np.ndarray, lower: np.ndarray, upper: np.ndarray, tolerance: float = 1e-6
) -> BoundActivity:
    """Masks of thrusts on their bounds: the allocator has lost freedom there."""
    values = np.asarray(lambda_full, dtype=float)
    return BoundActivity(values <= np.asarray(lower) + tolerance,
                         values >= np.asarray(upper) - tolerance)
