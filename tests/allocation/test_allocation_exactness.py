"""The allocator solves the paper's QP exactly: checked against quadprog and the KKT conditions.

Random feasible problems for both prototypes (loop-link N=9, all 6 rows; serial-link N=5, rows
fz tx ty tz). The default back-end must match quadprog (an independent active-set solver) and
satisfy KKT to 1e-6; OSQP and the closed form must agree with DAQP.
"""

from __future__ import annotations

import numpy as np
import pytest

from flexair.allocation import AllocationStatus, Allocator, Objective

from .reference import exact_allocation, kkt_violation
from .robots import LOOP, ROBOTS, SERIAL, feasible_problem

PROBLEMS = 150
TOLERANCE = 1e-6


def assert_valid(result, structure) -> None:
    lam = result.lambda_full
    assert np.all(np.isfinite(lam))
    assert np.all(lam >= structure.lower) and np.all(lam <= structure.upper)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
@pytest.mark.parametrize("objective", list(Objective), ids=lambda o: o.value)
def test_default_backend_matches_quadprog_and_kkt(robot, objective):
    rng = np.random.default_rng(7)
    allocator = Allocator(robot.structure, objective=objective)
    worst_gap = worst_kkt = 0.0
    active_seen = 0
    for _ in range(PROBLEMS):
        q, wrench = feasible_problem(robot, rng)
        prev = robot.inner_thrust(rng) if objective is Objective.THRUST_DIFFERENCE else None
        allocator.update(q)
        result = allocator.solve(wrench, prev=prev)
        assert result.status is AllocationStatus.OPTIMAL, result
        assert result.solver == "daqp"
        assert_valid(result, robot.structure)
        expected = exact_allocation(q, wrench, robot.structure, target=prev)
        worst_gap = max(worst_gap, np.abs(result.lambda_full - expected).max())
        worst_kkt = max(worst_kkt, kkt_violation(q, wrench, robot.structure, result.lambda_full,
                                                 target=prev))
        lam = result.lambda_full
        active_seen += np.any((lam <= robot.structure.lower + 1e-7)
                              | (lam >= robot.structure.upper - 1e-7))
    assert worst_gap < TOLERANCE
    assert worst_kkt < TOLERANCE
    assert active_seen > PROBLEMS // 10  # the sample exercises active bounds, not just the interior


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
@pytest.mark.parametrize("solver", ["osqp", "fast"])
@pytest.mark.parametrize("objective", list(Objective), ids=lambda o: o.value)
def test_other_backends_agree_with_daqp(robot, solver, objective):
    rng = np.random.default_rng(11)
    reference = Allocator(robot.structure, objective=objective, solver="daqp")
    other = Allocator(robot.structure, objective=objective, solver=solver)
    producers = set()
    for _ in range(PROBLEMS // 2):
        q, wrench = feasible_problem(robot, rng)
        prev = robot.inner_thrust(rng) if objective is Objective.THRUST_DIFFERENCE else None
        reference.update(q)
        other.update(q)
        expected = reference.solve(wrench, prev=prev)
        result = other.solve(wrench, prev=prev)
        assert result.status is AllocationStatus.OPTIMAL
        assert_valid(result, robot.structure)
        assert np.abs(result.lambda_full - expected.lambda_full).max() < TOLERANCE
        producers.add(result.solver)
    if solver == "fast" and objective is not Objective.REGULATED_DIFFERENCE:
        assert producers == {"fast", "daqp"}  # closed form when inside the box, QP otherwise
    elif solver == "fast":
        # regulated-difference restarted (prev=None) targets the baseline's bounded answer
        # itself, which the closed form reproduces: the QP ran inside the reference update
        assert producers == {"fast"}


def test_a_stream_with_q_every_tenth_cycle_stays_exact():
    """Warm starts across cycles and Q updates do not drift from the exact answer."""
    rng = np.random.default_rng(3)
    allocator = Allocator(LOOP.structure, objective=Objective.THRUST_DIFFERENCE)
    thrust = LOOP.hover_thrust(rng)
    prev = None
    for cycle in range(300):
        if cycle % 10 == 0:
            q = LOOP.q(rng)
            allocator.update(q)
        wrench = q @ np.clip(thrust + rng.normal(0, 0.5, thrust.size), LOOP.structure.lower,
                             LOOP.structure.upper)
        result = allocator.solve(wrench, prev=prev)
        expected = exact_allocation(q, wrench, LOOP.structure, target=prev)
        assert np.abs(result.lambda_full - expected).max() < TOLERANCE
        prev = result.lambda_full


@pytest.mark.parametrize("solver", ["daqp", "osqp", "fast"])
def test_restoring_eps_is_the_paper_objective_plus_eps_thrust(solver):
    """Targeting prev / (1 + eps) == min (l - prev)^T W (l - prev) + eps l^T W l."""
    rng = np.random.default_rng(5)
    eps = 0.05  # large, so that the difference from eps = 0 is far above the tolerance
    allocator = Allocator(SERIAL.structure, solver=solver, restoring_eps=eps)
    plain = Allocator(SERIAL.structure, solver=solver)
    moved = 0
    for _ in range(40):
        q, wrench = feasible_problem(SERIAL, rng)
        prev = SERIAL.inner_thrust(rng)
        allocator.update(q)
        plain.update(q)
        result = allocator.solve(wrench, prev=prev)
        expected = exact_allocation(q, wrench, SERIAL.structure, target=prev / (1 + eps))
        augmented = exact_allocation(q, wrench, SERIAL.structure, target=prev, restoring_eps=eps)
        assert np.abs(result.lambda_full - expected).max() < TOLERANCE
        assert np.abs(result.lambda_full - augmented).max() < TOLERANCE
        unrestored = plain.solve(wrench, prev=prev).lambda_full
        moved += np.abs(result.lambda_full - unrestored).max() > 1e-3
    assert moved > 20


def test_kkt_check_has_teeth():
    """A null-space step keeps the wrench but must be caught by the optimality check."""
    rng = np.random.default_rng(1)
    q, wrench = feasible_problem(LOOP, rng)
    allocator = Allocator(LOOP.structure, objective=Objective.THRUST)
    allocator.update(q)
    lam = np.array(allocator.solve(wrench).lambda_full)
    assert kkt_violation(q, wrench, LOOP.structure, lam) < TOLERANCE
    step = allocator.operator.null_projector @ rng.normal(size=lam.size)
    shifted = lam + 1e-3 * step / np.linalg.norm(step)
    assert np.abs(q @ shifted - wrench).max() < 1e-9
    assert kkt_violation(q, wrench, LOOP.structure, shifted) > 1e-5


def test_osqp_follows_a_q_whose_zero_pattern_changes():
    """OSQP keeps A's sparsity from set-up: explicit zeros must be stored so that a later Q with
    non-zeros there is an Ax update of the same pattern (scipy would drop them)."""
    from flexair.allocation.backends.osqp_qp import constraint_matrix

    rng = np.random.default_rng(9)
    q_first, wrench = feasible_problem(LOOP, rng)
    q_first = q_first.copy()
    q_first[0:2, 8] = 0.0  # thrust5 exactly vertical: no fx, fy entries
    q_first[5, 1::2] = 0.0  # and some zero torque entries
    matrix, data = constraint_matrix(q_first)
    assert matrix.nnz == data.size == (6 + 1) * 9
    osqp_allocator = Allocator(LOOP.structure, solver="osqp")
    daqp_allocator = Allocator(LOOP.structure, solver="daqp")
    for q in (q_first, LOOP.q(rng), LOOP.q(rng)):
        thrust = LOOP.hover_thrust(rng)
        for allocator in (osqp_allocator, daqp_allocator):
            allocator.update(q)
        expected = daqp_allocator.solve(q @ thrust).lambda_full
        result = osqp_allocator.solve(q @ thrust)
        assert result.solver == "osqp"
        assert np.abs(result.lambda_full - expected).max() < TOLERANCE
