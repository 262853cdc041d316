"""Each back-end, reused over many cycles as the allocator reuses it, answers every problem as a
fresh solver would.

The DAQP back-end keeps one model and passes DAQP only the new f each solve: DAQP re-reads the
wrench rows, written in place into the bound buffers it keeps pointers to, when f changes. If a
DAQP release copied those buffers instead, a reused model would answer the previous wrench; the
allocator's wrench check would then hide it behind its exact second opinion (slow, and named
"daqp-rescue"), so it is tested here on the back-end itself.
"""

from __future__ import annotations

import daqp
import numpy as np
import pytest

from flexair.allocation.backends.base import INSIDE, SOLVED
from flexair.allocation.backends.closed_form import ClosedFormBackend
from flexair.allocation.backends.daqp_qp import DaqpBackend
from flexair.allocation.diagnostics import min_norm_operator

from .robots import ROBOTS

CYCLES = 120
Q_EVERY = 10  # a new Q every 10th cycle, as in flight at 200 Hz / 20 Hz


def _fresh_daqp(structure, controlled, rhs, target):
    """The same QP set up from nothing: min 1/2 x^T W x - (W t)^T x, box, A x = rhs."""
    size, rows = structure.size, controlled.shape[0]
    linear = np.zeros(size) if target is None else -structure.weights * target
    sense = np.concatenate([np.zeros(size, dtype=np.intc), np.full(rows, 5, dtype=np.intc)])
    x, _, flag, _ = daqp.solve(np.diag(structure.weights), linear, controlled,
                               np.concatenate([structure.upper, rhs]),
                               np.concatenate([structure.lower, rhs]), sense,
                               primal_tol=1e-9)
    return x, flag


def _cycles(robot, rng):
    """(controlled Q, operator, rhs, target) per cycle: Q held for Q_EVERY cycles, the wrench
    and the target new every cycle (a thrust-difference target every other cycle)."""
    rows = list(robot.structure.rows)
    for k in range(CYCLES):
        if k % Q_EVERY == 0:
            controlled = np.ascontiguousarray(robot.q(rng)[rows])
            operator = min_norm_operator(controlled, robot.structure.weights)
        thrust = robot.hover_thrust(rng) if k % 3 else robot.inner_thrust(rng)
        target = robot.inner_thrust(rng) if k % 2 else None
        yield controlled, operator, controlled @ thrust, target


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_a_reused_daqp_model_answers_each_cycle_as_a_fresh_solve(robot):
    backend = DaqpBackend(robot.structure)
    rng = np.random.default_rng(11)
    for controlled, operator, rhs, target in _cycles(robot, rng):
        backend.update(controlled, operator)
        x, outcome, _ = backend.solve(rhs, target)
        fresh, flag = _fresh_daqp(robot.structure, controlled, rhs, target)
        assert flag == 1 and outcome == SOLVED
        np.testing.assert_allclose(x, fresh, atol=1e-9, rtol=0)
        np.testing.assert_allclose(controlled @ x, rhs, atol=1e-8)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_the_closed_form_hands_back_an_in_bounds_answer_or_the_exact_one(robot):
    backend = ClosedFormBackend(robot.structure)
    rng = np.random.default_rng(12)
    inside = 0
    for controlled, operator, rhs, target in _cycles(robot, rng):
        backend.update(controlled, operator)
        x, outcome, _ = backend.solve(rhs, target)
        fresh, _ = _fresh_daqp(robot.structure, controlled, rhs, target)
        assert outcome in (INSIDE, SOLVED)
        if outcome == INSIDE:  # the allocator does not clip these again: they must be in the box
            inside += 1
            assert np.all(x >= robot.structure.lower) and np.all(x <= robot.structure.upper)
        np.testing.assert_allclose(x, fresh, atol=1e-8, rtol=0)
    assert 0 < inside < CYCLES  # both paths were taken
