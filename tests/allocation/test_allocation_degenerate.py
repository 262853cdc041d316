"""Rank-deficient Q: a robot shape can make controlled rows dependent (a serial robot stretched in
a line has no roll authority). DAQP's warm start can stick after an inconsistent wrench on such
a Q (later feasible problems reported infeasible, or "optimal" with the equalities ignored); the
allocator must notice, recover, and keep answering exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexair.allocation import SOLVERS, AllocationStatus, AllocationStructure, Allocator, Objective

from .reference import exact_allocation
from .robots import SERIAL, unit_wrench

ROWS = (1, 2, 3, 4, 5)  # fy is identically zero for an all-vertical robot: always dependent


def degenerate_q(kind: str, rng: np.random.Generator) -> np.ndarray:
    """6 x 5 Q of an all-vertical robot whose controlled rows are dependent in a given way."""
    if kind == "in-line":  # rotors on a line through the CoG: tx row is zero too
        xs = np.array([-0.9, -0.3, 0.3, 0.9, 1.3]) + rng.normal(0, 0.02, 5)
        xs -= xs.mean()
        sigmas = [-0.0172, 0.0172, -0.0172, 0.0172, 0.0064]
        return np.array([unit_wrench(np.array([0.0, 0.0, 1.0]), np.array([x, 0.0, 0.0]), s)
                         for x, s in zip(xs, sigmas, strict=True)]).T
    q = SERIAL.q(rng)
    q[:2] = 0.0  # all-vertical: no lateral force
    if kind == "duplicate":
        q[5] = q[3] * 0.05
    elif kind == "tiny":
        q[3] *= 1e-12
    return q


def independent_rows(q: np.ndarray, rows: tuple[int, ...]) -> tuple[int, ...]:
    """A maximal set of linearly independent rows, for the reference solver."""
    kept: list[int] = []
    for row in rows:
        if np.linalg.matrix_rank(q[kept + [row]], tol=1e-9) == len(kept) + 1:
            kept.append(row)
    return tuple(kept)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("kind, bumped", [("in-line", 1), ("in-line", 3), ("duplicate", 5),
                                          ("tiny", 3)])
def test_dependent_rows_recover_after_an_unreachable_wrench(solver, kind, bumped):
    rng = np.random.default_rng(13)
    q = degenerate_q(kind, rng)
    structure = AllocationStructure(SERIAL.structure.weights, SERIAL.structure.lower,
                                    SERIAL.structure.upper, rows=ROWS)
    reference = AllocationStructure(SERIAL.structure.weights, SERIAL.structure.lower,
                                    SERIAL.structure.upper, rows=independent_rows(q, ROWS))
    allocator = Allocator(structure, objective=Objective.THRUST_DIFFERENCE, solver=solver)
    allocator.update(q)
    prev = None
    for cycle in range(40):
        thrust = np.clip(np.full(5, 9.0) + rng.normal(0, 2.0, 5), structure.lower + 0.1,
                         structure.upper - 0.1)
        wrench = q @ thrust
        unreachable = cycle % 3 == 1
        if unreachable:  # ask for what the dependent rows cannot give
            wrench[bumped] += 0.7
        result = allocator.solve(wrench, prev=prev)
        lam = result.lambda_full
        assert np.all(np.isfinite(lam))
        assert np.all(lam >= structure.lower) and np.all(lam <= structure.upper)
        if unreachable:
            assert result.status is AllocationStatus.SATURATED
            assert result.dropped_rows == (bumped,)
        else:
            assert result.status is AllocationStatus.OPTIMAL, (cycle, result)
            expected = exact_allocation(q, wrench, reference, target=prev)
            assert np.abs(lam - expected).max() < 1e-6
        prev = lam
