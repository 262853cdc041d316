"""Start-up benchmark: ``python benchmarks/bench_startup.py [--repeat 5]``.

Whole-process wall time (interpreter start to exit) of ``flexair model loop-link`` against
``python -c "import mujoco, numpy, scipy"`` measured in the same run, median of ``--repeat``
runs each, interleaved so all see the same machine load. Goal (issue 13): ratio within 2x.
Two more lines show where the time goes: ``import numpy`` (the floor) and the command's imports.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path


def wall_time_s(command: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    flexair = shutil.which("flexair", path=str(Path(sys.executable).parent)) or "flexair"
    commands = {
        "baseline: python -c 'import mujoco, numpy, scipy'":
            [sys.executable, "-c", "import mujoco, numpy, scipy"],
        # where the command's time goes: the interpreter and numpy (the floor: the model is
        # numpy), then flexair's modules, then the work (load the robot, close the loop, Q,
        # the wrench margins)
        "floor: python -c 'import numpy'": [sys.executable, "-c", "import numpy"],
        "imports: python -c 'import flexair.commands.model'":
            [sys.executable, "-c", "import flexair.cli, flexair.commands.model"],
        "flexair model loop-link": [flexair, "model", "loop-link"],
    }
    for command in commands.values():  # warm the file cache once, not measured
        wall_time_s(command)
    times: dict[str, list[float]] = {label: [] for label in commands}
    for _ in range(args.repeat):
        for label, command in commands.items():
            times[label].append(wall_time_s(command))
    medians = {label: statistics.median(values) for label, values in times.items()}
    baseline = next(iter(medians.values()))
    print(f"whole-process wall time, median of {args.repeat}")
    for label, value in medians.items():
        print(f"  {label:<52} {value:6.3f} s  {value / baseline:4.2f}x")


if __name__ == "__main__":
    main()
