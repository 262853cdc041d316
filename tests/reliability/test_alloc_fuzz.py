"""A 10^4-input slice of the allocation fuzz (the full 10^6: benchmarks/bench_fuzz_allocation.py).

Each input goes through every back-end and both objectives; one NaN, one out-of-bounds thrust,
one status outside AllocationStatus or one exception fails the test.
"""

import warnings

from flexair.faults.alloc_fuzz import fuzz


def test_fuzz_subset_has_no_violations() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        counts = fuzz(10_000, seed=12345)
    assert counts.inputs == 10_000
    assert counts.violations == 0, counts.examples
    # every status is reached, so the subset does exercise the rare paths
    assert set(counts.statuses) == {"optimal", "saturated", "invalid-input", "solver-failure"}
