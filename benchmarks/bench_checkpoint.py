"""Checkpoint cost: ``python benchmarks/bench_checkpoint.py [--duration 90]``.

Flies one hover with a checkpoint every 2 s (as ``flexair sim`` does) and times every
checkpoint: appended checkpoints (issue 18) must cost the same at the end of a long flight as
at its start, and a small share of the flight's wall time. Times are measured in this run only
and printed as ratios (first vs last checkpoints, checkpoints vs the whole flight).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from flexair.control import ControllerSettings
from flexair.description import load_robot
from flexair.log import FlightLog
from flexair.sim.runner import RunSettings, run
from flexair.sim.scenario import builtin_scenarios


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=90.0)
    parser.add_argument("--robot", default="serial-link")
    args = parser.parse_args()
    description = load_robot(args.robot)
    scenario = builtin_scenarios(description.name)["hover"].with_duration(args.duration)
    controller = ControllerSettings.from_description(description)
    costs: list[float] = []
    checkpoint = FlightLog.checkpoint

    def timed(self, directory):
        started = time.perf_counter()
        path = checkpoint(self, directory)
        costs.append(time.perf_counter() - started)
        return path

    FlightLog.checkpoint = timed
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        run(description, scenario, RunSettings(controller=controller, seed=0, log_qpos=True,
                                               checkpoint_s=2.0), out_dir=out)
        wall = time.perf_counter() - started
    FlightLog.checkpoint = checkpoint
    third = max(1, len(costs) // 3)
    early, late = statistics.median(costs[:third]), statistics.median(costs[-third:])
    print(f"{args.robot} hover, {args.duration:g} s simulated, {len(costs)} checkpoints")
    print(f"  checkpoint cost, last third / first third (median): {late / early:4.2f}x")
    print(f"  all checkpoints / whole flight wall time:            {sum(costs) / wall:6.1%}")


if __name__ == "__main__":
    main()
