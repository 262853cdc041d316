"""Fuzz the allocator's contract: lambda_full finite and inside [lower, upper], a defined status.

The allocator promises never to raise for bad *values* and never to hand out NaN or an
out-of-bounds thrust. This module generates the inputs most likely to break that promise
(NaN/inf and huge wrenches, singular and degenerate Q, lower == upper, a prev far outside the
box) and counts every breach, so a benchmark can run 10^6 of them and a test a subset.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from flexair.allocation import SOLVERS, AllocationStatus, AllocationStructure, Allocator, Objective

OBJECTIVES = (Objective.THRUST, Objective.THRUST_DIFFERENCE)
STATUSES = frozenset(AllocationStatus)
# Values a wrench, prev or Q entry may be replaced with: the poison and the extremes.
SPECIAL = np.array([np.nan, np.inf, -np.inf, 1e300, -1e300, 1e150, 1e-300, 0.0, -0.0])


@dataclass
class FuzzCounts:
    """Tallies over one fuzz run; ``violations`` must stay 0."""

    inputs: int = 0
    nan_outputs: int = 0
    out_of_bounds: int = 0
    undefined_status: int = 0
    exceptions: int = 0
    statuses: Counter = field(default_factory=Counter)
    solvers: Counter = field(default_factory=Counter)
    examples: list = field(default_factory=list)  # first few violating inputs, for the report
    seconds: float = 0.0

    @property
    def violations(self) -> int:
        return self.nan_outputs + self.out_of_bounds + self.undefined_status + self.exceptions

    def merge(self, other: FuzzCounts) -> None:
        for name in ("inputs", "nan_outputs", "out_of_bounds", "undefined_status", "exceptions"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.statuses.update(other.statuses)
        self.solvers.update(other.solvers)
        self.examples.extend(other.examples[: max(0, 5 - len(self.examples))])
        self.seconds += other.seconds


def random_structure(rng: np.random.Generator) -> AllocationStructure:
    """Sizes 1-12, weights over 12 decades, bounds normal / degenerate / infinite / huge."""
    size = int(rng.integers(1, 13))
    weights = 10.0 ** rng.uniform(-6, 6, size)
    centre = rng.normal(0, 10, size)
    half = np.abs(rng.normal(0, 10, size))
    style = rng.integers(0, 6)
    if style == 1:  # some bounds degenerate
        half[rng.random(size) < 0.5] = 0.0
    elif style == 2:  # all degenerate: lambda is fixed
        half[:] = 0.0
    elif style == 3:  # infinite sides
        centre[:] = 0.0
        half[:] = np.inf
    elif style == 4:  # huge
        centre *= 1e12
        half *= 1e12
    lower, upper = centre - half, centre + half
    if style == 3:
        lower[rng.random(size) < 0.5] = -5.0
    if style == 5:  # one-sided infinite
        upper[rng.random(size) < 0.5] = np.inf
        lower[rng.random(size) < 0.5] = -np.inf
    rows = tuple(sorted(rng.choice(6, size=int(rng.integers(1, min(6, size) + 1)), replace=False)))
    return AllocationStructure(weights=weights, lower=lower, upper=upper, rows=rows)


def random_q(rng: np.random.Generator, size: int) -> np.ndarray:
    """Q: well conditioned, rank deficient, zero, duplicate columns, huge/tiny scale, poisoned."""
    q = rng.normal(size=(6, size))
    style = rng.integers(0, 9)
    if style == 1:
        q[rng.integers(0, 6)] = 0.0  # a zero row
    elif style == 2:
        q = np.outer(rng.normal(size=6), rng.normal(size=size))  # rank 1
    elif style == 3:
        q[:] = 0.0
    elif style == 4 and size > 1:
        q[:, 1] = q[:, 0]  # duplicate columns
        q[2] = q[1]  # dependent rows
    elif style == 5:
        q *= 10.0 ** rng.uniform(-150, 150)
    elif style == 6:
        q.flat[rng.integers(0, q.size)] = rng.choice(SPECIAL)
    elif style == 7:
        q *= 1e-9  # nearly singular
        q[0] += 1.0
    return q


def random_wrench(rng: np.random.Generator, q: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Reachable, out of reach, huge, or with NaN/inf entries."""
    style = rng.integers(0, 7)
    if style == 0:  # reachable by construction when Q is finite
        lam = rng.uniform(-1, 1, q.shape[1]) * np.where(np.isfinite(upper), np.abs(upper), 10.0)
        with np.errstate(all="ignore"):
            w = q @ lam
        return np.nan_to_num(w)
    if style == 1:
        return rng.normal(0, 1e3, 6)
    if style == 2:
        return rng.normal(0, 1, 6) * 10.0 ** rng.uniform(-300, 300)
    if style == 3:
        w = rng.normal(0, 10, 6)
        w[rng.integers(0, 6)] = rng.choice(SPECIAL)
        return w
    if style == 4:
        return np.zeros(6)
    return rng.normal(0, 20, 6)


def random_prev(rng: np.random.Generator, structure: AllocationStructure,
                last: np.ndarray | None) -> np.ndarray | None:
    """None, the last answer, inside the box, far outside it, or poisoned."""
    size = structure.size
    style = rng.integers(0, 7)
    if style == 0:
        return None
    if style in (1, 2) and last is not None:
        return last
    if style == 3:
        return rng.normal(0, 1, size) * 10.0 ** rng.uniform(3, 200)  # far outside
    if style == 4:
        prev = rng.normal(0, 10, size)
        prev[rng.integers(0, size)] = rng.choice(SPECIAL)
        return prev
    lo = np.where(np.isfinite(structure.lower), structure.lower, -10.0)
    hi = np.where(np.isfinite(structure.upper), structure.upper, 10.0)
    return rng.uniform(lo, np.maximum(lo, hi))


def _check(counts: FuzzCounts, structure: AllocationStructure, result, context: tuple) -> None:
    lam = np.asarray(result.lambda_full)
    bad = False
    if lam.shape != (structure.size,) or not np.isfinite(lam).all():
        counts.nan_outputs += 1
        bad = True
    elif np.any(lam < structure.lower) or np.any(lam > structure.upper):
        counts.out_of_bounds += 1
        bad = True
    if result.status not in STATUSES:
        counts.undefined_status += 1
        bad = True
    counts.statuses[result.status.value if result.status in STATUSES else "?"] += 1
    counts.solvers[result.solver] += 1
    if bad and len(counts.examples) < 5:
        counts.examples.append(context + (repr(result),))


def fuzz(inputs: int, seed: int = 0, solves_per_q: int = 20, q_per_structure: int = 10,
         solvers: tuple[str, ...] = SOLVERS,
         objectives: tuple[Objective, ...] = OBJECTIVES) -> FuzzCounts:
    """Run ``inputs`` fuzzed (Q, wrench, prev) inputs through every solver x objective.

    Each input is one solve per combination (so ``inputs * len(solvers) * len(objectives)``
    solves); allocators live across a structure's Q updates so warm starts are exercised too.
    """
    rng = np.random.default_rng(seed)
    counts = FuzzCounts()
    start = time.perf_counter()
    while counts.inputs < inputs:
        structure = random_structure(rng)
        allocators = [(s, o, Allocator(structure, objective=o, solver=s))
                      for s in solvers for o in objectives]
        last: list[np.ndarray | None] = [None] * len(allocators)
        for _ in range(q_per_structure):
            q = random_q(rng, structure.size)
            for solver, objective, allocator in allocators:
                try:
                    allocator.update(q)
                except Exception as error:  # noqa: BLE001 - update must not raise for values
                    counts.exceptions += 1
                    if len(counts.examples) < 5:
                        counts.examples.append((solver, objective.value, structure, q,
                                                "update", repr(error)))
            for _ in range(solves_per_q):
                if counts.inputs >= inputs:
                    break
                wrench = random_wrench(rng, q, structure.upper)
                prev_seed = int(rng.integers(0, 2**31))
                counts.inputs += 1
                for k, (solver, objective, allocator) in enumerate(allocators):
                    prev = random_prev(np.random.default_rng(prev_seed), structure, last[k])
                    context = (solver, objective.value, structure, q, wrench, prev)
                    try:
                        result = allocator.solve(wrench, prev=prev)
                    except Exception as error:  # noqa: BLE001 - any exception is a finding
                        counts.exceptions += 1
                        if len(counts.examples) < 5:
                            counts.examples.append(context + (repr(error),))
                        continue
                    _check(counts, structure, result, context)
                    last[k] = result.lambda_full
    counts.seconds = time.perf_counter() - start
    return counts
