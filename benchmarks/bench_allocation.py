"""Allocation benchmark: ``python benchmarks/bench_allocation.py [--json] [--cycles N]``.

Same as ``flexair bench allocation``; see ``flexair.bench.allocation`` for what is measured.
"""

import sys

from flexair.commands import bench

if __name__ == "__main__":
    sys.exit(bench.main(["allocation", *sys.argv[1:]]))
