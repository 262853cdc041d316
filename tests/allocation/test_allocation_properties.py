"""Properties that hold for every input, checked by hypothesis over seeds, robots and back-ends.

* feasible wrench -> the controlled rows are met exactly (status OPTIMAL);
* every answer, whatever the input, is finite and inside [lower, upper];
* thrust-difference returns prev unchanged when prev already produces the wrench;
* an out-of-reach wrench gives SATURATED, within bounds, and names the rows it dropped;
* NaN/inf anywhere gives INVALID_INPUT with a finite, in-bounds thrust (never an exception).
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexair.allocation import SOLVERS, AllocationStatus, Allocator, Objective

from .robots import ROBOTS, feasible_problem

SETTINGS = settings(max_examples=200, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(min_value=0, max_value=2**32 - 1)
robots = st.sampled_from(ROBOTS)
solvers = st.sampled_from(SOLVERS)
objectives = st.sampled_from(list(Objective))
bad_values = st.sampled_from([np.nan, np.inf, -np.inf])


def in_bounds(result, structure) -> bool:
    lam = result.lambda_full
    return bool(np.all(np.isfinite(lam)) and np.all(lam >= structure.lower)
                and np.all(lam <= structure.upper))


@SETTINGS
@given(seed=seeds, robot=robots, solver=solvers, objective=objectives)
def test_feasible_wrench_is_met_exactly(seed, robot, solver, objective):
    rng = np.random.default_rng(seed)
    q, wrench = feasible_problem(robot, rng)
    allocator = Allocator(robot.structure, objective=objective, solver=solver)
    allocator.update(q)
    prev = robot.inner_thrust(rng) if rng.uniform() < 0.8 else None
    result = allocator.solve(wrench, prev=prev)
    rows = list(robot.structure.rows)
    assert result.status is AllocationStatus.OPTIMAL
    assert result.solver in (solver, "daqp", "daqp-rescue")
    assert result.dropped_rows == ()
    assert np.abs(q[rows] @ result.lambda_full - wrench[rows]).max() < 1e-6
    assert np.allclose(result.residual, q @ result.lambda_full - wrench, atol=1e-12)
    assert in_bounds(result, robot.structure)


@SETTINGS
@given(seed=seeds, robot=robots, solver=solvers, scale=st.floats(0.0, 200.0))
def test_bounds_hold_for_any_wrench(seed, robot, solver, scale):
    """Random (mostly infeasible) wrenches of any size: the thrust stays in the box."""
    rng = np.random.default_rng(seed)
    q = robot.q(rng)
    allocator = Allocator(robot.structure, solver=solver)
    allocator.update(q)
    prev = None
    for _ in range(3):
        wrench = rng.normal(0.0, 1.0, 6) * scale
        result = allocator.solve(wrench, prev=prev)
        assert in_bounds(result, robot.structure)
        assert result.status in (AllocationStatus.OPTIMAL, AllocationStatus.SATURATED)
        prev = result.lambda_full


@SETTINGS
@given(seed=seeds, robot=robots, solver=solvers)
def test_thrust_difference_keeps_prev_when_it_already_produces_the_wrench(seed, robot, solver):
    rng = np.random.default_rng(seed)
    q = robot.q(rng)
    prev = robot.inner_thrust(rng)
    wrench = q @ prev
    allocator = Allocator(robot.structure, objective=Objective.THRUST_DIFFERENCE, solver=solver)
    allocator.update(q)
    result = allocator.solve(wrench, prev=prev)
    assert result.status is AllocationStatus.OPTIMAL
    assert np.abs(result.lambda_full - prev).max() < 1e-7
    assert result.objective_value < 1e-12


@SETTINGS
@given(seed=seeds, robot=robots, solver=solvers, row=st.sampled_from([2, 3, 4, 5]),
       push=st.floats(3.0, 50.0), sign=st.sampled_from([-1.0, 1.0]))
def test_out_of_reach_wrench_saturates_within_bounds(seed, robot, solver, row, push, sign):
    rng = np.random.default_rng(seed)
    q, wrench = feasible_problem(robot, rng)
    wrench = wrench.copy()
    wrench[row] += sign * push * 50.0  # >= 150 N or N m: beyond any thrust, whatever is given up
    allocator = Allocator(robot.structure, solver=solver)
    allocator.update(q)
    result = allocator.solve(wrench, prev=robot.inner_thrust(rng))
    assert result.status is AllocationStatus.SATURATED
    assert in_bounds(result, robot.structure)
    assert row in result.dropped_rows
    assert set(result.dropped_rows) <= set(robot.structure.rows)
    errors = np.abs(result.residual)
    tolerance = robot.structure.tolerance
    assert all(errors[r] > tolerance for r in result.dropped_rows)
    assert all(errors[r] <= tolerance for r in robot.structure.rows if r not in result.dropped_rows)


@SETTINGS
@given(seed=seeds, robot=robots, solver=solvers, where=st.sampled_from(["wrench", "prev", "q"]),
       bad=bad_values, index=st.integers(0, 53))
def test_non_finite_input_gives_invalid_input_and_a_safe_thrust(seed, robot, solver, where, bad,
                                                                index):
    rng = np.random.default_rng(seed)
    q, wrench = feasible_problem(robot, rng)
    prev = robot.inner_thrust(rng)
    allocator = Allocator(robot.structure, solver=solver)
    held = None
    if rng.uniform() < 0.5:  # with or without a valid solution to hold
        allocator.update(q)
        held = allocator.solve(wrench, prev=prev).lambda_full
    wrench, prev, q = wrench.copy(), prev.copy(), q.copy()
    if where == "wrench":
        wrench[index % 6] = bad
    elif where == "prev":
        prev[index % prev.size] = bad
    else:
        q.flat[index % q.size] = bad
    accepted = allocator.update(q) if (where == "q" or held is None) else True
    assert accepted is (where != "q")
    result = allocator.solve(wrench, prev=prev)
    assert result.status is AllocationStatus.INVALID_INPUT
    assert in_bounds(result, robot.structure)
    if held is not None:
        assert np.array_equal(result.lambda_full, held)
    else:
        expected = np.clip(np.zeros(prev.size), robot.structure.lower, robot.structure.upper)
        assert np.array_equal(result.lambda_full, expected)
    assert result.dropped_rows == robot.structure.rows
