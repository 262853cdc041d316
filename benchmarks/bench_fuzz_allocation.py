"""Fuzz the allocator (issue 10): 10^6 hostile inputs through every back-end and objective.

Each input (Q, wrench, prev) goes through all of "daqp", "osqp", "fast" x THRUST,
THRUST_DIFFERENCE, so 10^6 inputs are 6 x 10^6 solves. Prints the counts of NaN outputs,
out-of-bounds outputs, undefined statuses and exceptions (all must be 0), the status and solver
mix, and the wall time. Runs in worker processes; OSQP's C layer prints "ERROR in
osqp_update_data_vec" on hostile Q data, so the workers' stdout/stderr are sent to /dev/null.

    .venv/bin/python benchmarks/bench_fuzz_allocation.py [--inputs 1000000] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor

from flexair.faults.alloc_fuzz import FuzzCounts, fuzz

CHUNK = 25_000


def _quiet_chunk(args: tuple[int, int]) -> FuzzCounts:
    inputs, seed = args
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    warnings.simplefilter("ignore")
    counts = fuzz(inputs, seed=seed)
    counts.examples = [tuple(repr(x) for x in e) for e in counts.examples]
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=1_000_000)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    jobs = []
    left, k = args.inputs, 0
    while left > 0:
        jobs.append((min(CHUNK, left), args.seed * 100_003 + k))
        left -= CHUNK
        k += 1
    total = FuzzCounts()
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for counts in pool.map(_quiet_chunk, jobs):
            total.merge(counts)
            print(f"  {total.inputs:>9} inputs, {total.violations} violations, "
                  f"{time.perf_counter() - start:7.1f} s", flush=True)
    wall = time.perf_counter() - start
    solves = total.inputs * 6
    print(f"inputs {total.inputs}  solves {solves} (3 back-ends x 2 objectives)")
    print(f"nan_outputs {total.nan_outputs}  out_of_bounds {total.out_of_bounds}  "
          f"undefined_status {total.undefined_status}  exceptions {total.exceptions}")
    print("statuses " + ", ".join(f"{k} {v}" for k, v in sorted(total.statuses.items())))
    print("solvers  " + ", ".join(f"{k} {v}" for k, v in sorted(total.solvers.items())))
    print(f"wall {wall:.1f} s ({args.workers} workers, {wall / solves * 1e6:.1f} us per solve)")
    for example in total.examples:
        print("violation:", example, file=sys.stderr)
    return 0 if total.violations == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
