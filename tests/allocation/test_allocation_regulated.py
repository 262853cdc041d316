"""The regulated-difference objective: least change in the modes' band, minimum thrust below it.

``lambda_k = argmin |lambda - r_k|_W`` with ``r_k`` a first-order low-pass of the baseline's
(bounded minimum-thrust) answer: no state integrates in Q's null space, so the thrust
distribution returns to the minimum-thrust one after every disturbance, at the reference's time
constant.
"""

import numpy as np
import pytest

from flexair.allocation import Allocator, Objective
from flexair.errors import AllocationError

from .reference import exact_allocation
from .robots import LOOP, feasible_problem

REGULATED = Objective.REGULATED_DIFFERENCE


def _twisted(q: np.ndarray, amount: float) -> np.ndarray:
    out = q.copy()
    out[:, 8] = q[:, 8] + amount * np.concatenate([[0.6, -1.0, 0.0], [0.1, 0.2, 0.0]])
    return out


def test_the_first_solve_and_a_restart_are_the_exact_minimum_thrust():
    rng = np.random.default_rng(3)
    q, wrench = feasible_problem(LOOP, rng)
    allocator = Allocator(LOOP.structure, objective=REGULATED, reference_gain=0.01)
    allocator.update(q)
    expected = exact_allocation(q, wrench, LOOP.structure)
    np.testing.assert_allclose(allocator.solve(wrench).lambda_full, expected, atol=1e-6)
    allocator.update(_twisted(q, 0.05))
    allocator.solve(wrench, prev=expected)
    allocator.update(q)
    np.testing.assert_allclose(allocator.solve(wrench, prev=None).lambda_full, expected,
                               atol=1e-6)


def test_a_sudden_change_of_q_gets_the_least_change_like_thrust_difference():
    rng = np.random.default_rng(4)
    q, wrench = feasible_problem(LOOP, rng)
    start = exact_allocation(q, wrench, LOOP.structure)
    twisted = _twisted(q, 0.05)
    steps = {}
    for objective in (REGULATED, Objective.THRUST_DIFFERENCE, Objective.THRUST):
        allocator = Allocator(LOOP.structure, objective=objective, reference_gain=0.005)
        allocator.update(q)
        allocator.solve(wrench)
        allocator.update(twisted)
        change = allocator.solve(wrench, prev=start).lambda_full - start
        steps[objective] = float(change @ (LOOP.structure.weights * change))
    assert steps[REGULATED] <= steps[Objective.THRUST_DIFFERENCE] * 1.05 + 1e-9
    assert steps[REGULATED] < 0.5 * steps[Objective.THRUST]


def test_after_a_change_of_q_the_distribution_returns_to_minimum_thrust_at_its_rate():
    rng = np.random.default_rng(5)
    q, wrench = feasible_problem(LOOP, rng)
    gain = 0.02
    allocator = Allocator(LOOP.structure, objective=REGULATED, reference_gain=gain)
    allocator.update(q)
    lam = allocator.solve(wrench).lambda_full
    twisted = _twisted(q, 0.05)
    allocator.update(twisted)
    minimum = exact_allocation(twisted, wrench, LOOP.structure)
    distances = []
    for _ in range(200):
        lam = allocator.solve(wrench, prev=lam).lambda_full
        distances.append(float(np.linalg.norm(lam - minimum)))
    assert distances[0] > 1e-3  # the change was absorbed, not redistributed at once
    ratio = distances[100] / distances[0]
    assert ratio == pytest.approx((1 - gain) ** 100, rel=0.05)
    assert distances[-1] < 0.05 * distances[0]


def test_thrust_difference_keeps_what_regulated_difference_forgets():
    """The paper's objective has no restoring term: the absorbed redistribution stays."""
    rng = np.random.default_rng(5)
    q, wrench = feasible_problem(LOOP, rng)
    twisted = _twisted(q, 0.05)
    minimum = exact_allocation(twisted, wrench, LOOP.structure)
    allocator = Allocator(LOOP.structure, objective=Objective.THRUST_DIFFERENCE)
    allocator.update(q)
    lam = allocator.solve(wrench).lambda_full
    allocator.update(twisted)
    first = allocator.solve(wrench, prev=lam).lambda_full
    lam = first
    for _ in range(200):
        lam = allocator.solve(wrench, prev=lam).lambda_full
    assert np.linalg.norm(lam - minimum) == pytest.approx(np.linalg.norm(first - minimum),
                                                          rel=1e-6)


@pytest.mark.parametrize("gain", [0.0, -0.1, 1.5, float("nan")])
def test_a_reference_gain_outside_0_1_is_refused(gain):
    with pytest.raises(AllocationError, match="reference_gain"):
        Allocator(LOOP.structure, objective=REGULATED, reference_gain=gain)


def _stream_with_active_bounds(robot, rng, cycles):
    """A fixed Q and a wrench swinging between feasible demands; yields (Q, wrench) pairs."""
    q, _ = feasible_problem(robot, rng)
    thrusts = [robot.inner_thrust(rng, near_bounds=0.6) for _ in range(4)]
    for k in range(cycles):
        phase = (k / 7.0) % len(thrusts)
        a, b = int(phase), (int(phase) + 1) % len(thrusts)
        blend = phase - int(phase)
        yield q, q @ ((1 - blend) * thrusts[a] + blend * thrusts[b])


def test_the_reference_follows_the_baselines_bounded_answer_not_the_unbounded_min_norm():
    """Issue 14 (generated robot 44): r is a low-pass of what the thrust objective answers,
    bounds included, so every answer is the projection of a point inside the box, and it is
    never farther from the baseline's answer than the reference is (the projection onto a
    feasible set that holds the baseline's answer is non-expansive)."""
    rng = np.random.default_rng(8)
    gain = 0.05
    structure = LOOP.structure
    allocator = Allocator(structure, objective=REGULATED, reference_gain=gain)
    reference = None
    active = outside = 0
    lam = None
    for q, wrench in _stream_with_active_bounds(LOOP, rng, 120):
        allocator.update(q)
        baseline = exact_allocation(q, wrench, structure)
        reference = baseline if reference is None else reference + gain * (baseline - reference)
        lam = allocator.solve(wrench, prev=lam).lambda_full
        np.testing.assert_allclose(lam, exact_allocation(q, wrench, structure, target=reference),
                                   atol=1e-5)
        gap = np.sqrt((lam - baseline) @ (structure.weights * (lam - baseline)))
        bound = np.sqrt((reference - baseline) @ (structure.weights * (reference - baseline)))
        assert gap <= bound + 1e-6
        active += bool(np.any((baseline <= structure.lower + 1e-7)
                              | (baseline >= structure.upper - 1e-7)))
        minimum_norm = allocator.operator.gain @ wrench
        outside += bool(np.any((minimum_norm < structure.lower - 1e-6)
                               | (minimum_norm > structure.upper + 1e-6)))
    assert active > 30 and outside > 30  # the stream exercises active bounds, K w off the box
