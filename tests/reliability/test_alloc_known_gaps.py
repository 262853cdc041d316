"""Inputs the fuzz found that broke the allocator's "never raises for bad values" contract.

Each was a real failure (a rank-1 Q whose Gram matrix passed the Cholesky pivot test by rounding
made ``np.linalg.solve`` raise in ``update``); kept as regression tests now that it is fixed.
"""

import numpy as np
import pytest

from flexair.allocation import SOLVERS, AllocationStructure, Allocator

# found by benchmarks/bench_fuzz_allocation.py (chunk seed 7): a rank-1 Q on rows (fx, tz)
# whose 2x2 Gram matrix passes the Cholesky pivot test by rounding, then np.linalg.solve raises
WEIGHTS = [5.1075497046479716e+00, 8.9532024740739208e-02, 1.8776276230594930e-06,
           3.4802377398970763e+00, 1.7953736496046345e-04]
Q = np.array([
    [-9.1329509852242652e-05, -1.0590621356210753e-03, 1.9325663212824420e-05,
     -3.2414812004184795e-04, 4.9461742879641660e-04],
    [-1.5244829689164577e-01, -1.7677990294601100e+00, 3.2258625365044251e-02,
     -5.4107187174173843e-01, 8.2562125598757941e-01],
    [8.3194713795508080e-02, 9.6473058277878598e-01, -1.7604310178610100e-02,
     2.9527597506942427e-01, -4.5056143949049704e-01],
    [-9.0402414963112632e-02, -1.0483114911164251e+00, 1.9129486493791939e-02,
     -3.2085766040948938e-01, 4.8959651834749751e-01],
    [-1.1358251650138580e-01, -1.3171092529652930e+00, 2.4034482001733342e-02,
     -4.0312883812813222e-01, 6.1513406082034805e-01],
    [-2.3820089303488265e-01, -2.7621909598825631e+00, 5.0404192940854999e-02,
     -8.4542632271282836e-01, 1.2900355366029683e+00],
])


@pytest.mark.parametrize("solver", SOLVERS)
def test_rank_one_q_update_does_not_raise(solver: str) -> None:
    structure = AllocationStructure(weights=WEIGHTS, lower=[-10.0] * 5, upper=[10.0] * 5,
                                    rows=(0, 5))
    allocator = Allocator(structure, solver=solver)
    allocator.update(Q)
    result = allocator.solve(np.zeros(6))
    assert np.isfinite(result.lambda_full).all()
