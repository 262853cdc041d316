"""Independent answers for the allocation tests: quadprog (Goldfarb-Idnani) and a KKT check.

The QP is ``min 1/2 (lambda - t)^T G (lambda - t)`` (G = W, or (1 + eps) W with the target
scaled), s.t. ``A lambda = b`` and ``lower <= lambda <= upper``.
"""

from __future__ import annotations

import numpy as np
import quadprog
from scipy.optimize import lsq_linear


def quadprog_solution(a: np.ndarray, b: np.ndarray, hessian: np.ndarray, linear: np.ndarray,
                      lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """``argmin 1/2 x^T H x - linear^T x`` s.t. ``A x = b``, bounds (quadprog's sign convention)."""
    size = lower.size
    constraints = np.vstack([a, np.eye(size), -np.eye(size)]).T
    rhs = np.concatenate([b, lower, -upper])
    return quadprog.solve_qp(hessian, linear, constraints, rhs, meq=a.shape[0])[0]


def exact_allocation(q: np.ndarray, wrench: np.ndarray, structure, target=None,
                     restoring_eps: float = 0.0) -> np.ndarray:
    """The paper's QP by quadprog: thrust (target None) or thrust-difference toward ``target``;
    with ``restoring_eps`` the objective gains ``eps * lambda^T W lambda``."""
    rows = list(structure.rows)
    weights = structure.weights
    t = np.zeros(weights.size) if target is None else np.asarray(target, dtype=float)
    hessian = np.diag(weights * (1.0 + (restoring_eps if target is not None else 0.0)))
    return quadprog_solution(q[rows], wrench[rows], hessian, weights * t, structure.lower,
                             structure.upper)


def kkt_violation(q: np.ndarray, wrench: np.ndarray, structure, solution: np.ndarray,
                  target: np.ndarray | None = None, active_tol: float = 1e-7) -> float:
    """Largest violation of the KKT conditions of the allocation QP at ``solution``.

    Primal: |A x - b| and bound excess. Dual: the smallest residual of
    ``W (x - t) + A^T nu - mu_lower + mu_upper = 0`` with mu >= 0 supported only on the active
    bounds (bounded least squares, so degenerate active sets are handled).
    """
    rows = list(structure.rows)
    a = q[rows]
    b = wrench[rows]
    lower, upper, weights = structure.lower, structure.upper, structure.weights
    t = np.zeros(weights.size) if target is None else target
    primal = max(np.abs(a @ solution - b).max(),
                 np.max(lower - solution, initial=0.0), np.max(solution - upper, initial=0.0))
    at_lower = np.flatnonzero(solution <= lower + active_tol)
    at_upper = np.flatnonzero(solution >= upper - active_tol)
    size = weights.size
    columns = [a.T, -np.eye(size)[:, at_lower], np.eye(size)[:, at_upper]]
    matrix = np.hstack(columns)
    free = a.shape[0]
    low = np.concatenate([np.full(free, -np.inf), np.zeros(at_lower.size + at_upper.size)])
    high = np.full(matrix.shape[1], np.inf)
    gradient = weights * (solution - t)
    fit = lsq_linear(matrix, -gradient, bounds=(low, high), method="bvls", tol=1e-14)
    dual = float(np.abs(matrix @ fit.x + gradient).max())
    return max(float(primal), dual)
