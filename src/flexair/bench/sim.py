"""Simulation speed: real-time factor per robot, physics at 1 kHz with the Python controller.

Beside each robot's full run (controller at 200 Hz, sensors, logging) the same plant is stepped
with constant commands and no controller (the baseline: MuJoCo alone), so the ratio shows what
the Python side costs on this machine. Both are timed in wall time (the real-time factor) and in
the thread's CPU time (``time.thread_time``), which on a shared machine leaves out the time other
processes took; the physics-only baseline is measured before and after the full run and averaged.
"""

from __future__ import annotations

import time

import numpy as np

from flexair.control import ControllerSettings
from flexair.description import load_robot
from flexair.sim.plant import Command, Plant
from flexair.sim.runner import RunSettings, run
from flexair.sim.scenario import builtin_scenarios


def _physics_only(description, duration_s: float) -> tuple[float, float, int]:
    """(wall s, CPU s, DOF) of stepping the plant alone for ``duration_s``."""
    plant = Plant(description)
    plant.reset(on_ground=True)
    plant.apply(Command(np.zeros(len(plant.built.thrusters))))
    steps = int(duration_s / plant.dt)
    start, start_cpu = time.perf_counter(), time.thread_time()
    plant.step(steps)
    return time.perf_counter() - start, time.thread_time() - start_cpu, int(plant.model.nv)


def run_sim_benchmark(duration_s: float = 6.0) -> dict:
    results = {}
    for robot in ("loop-link", "serial-link"):
        description = load_robot(robot)
        scenario = builtin_scenarios(robot)["hover"].with_duration(duration_s)
        before = _physics_only(description, duration_s)
        result = run(description, scenario, RunSettings(ControllerSettings.from_description(
            description)))
        after = _physics_only(description, duration_s)
        bare_wall = 0.5 * (before[0] + after[0])
        bare_cpu = 0.5 * (before[1] + after[1])
        bare = duration_s / bare_wall
        results[robot] = {"realtime_factor": result.realtime_factor,
                          "physics_only_realtime_factor": bare,
                          "ratio_to_physics_only": result.realtime_factor / bare,
                          "cpu_ratio_to_physics_only": bare_cpu / result.cpu_time_s,
                          "dof": before[2], "status": result.status}
    return {"duration_s": duration_s, "results": results}


def format_sim_benchmark(report: dict) -> str:
    lines = [f"simulation speed ({report['duration_s']:g} s hover, physics 1 kHz, "
             "control 200 Hz):",
             f"  {'robot':<12} {'DOF':>4} {'with controller':>16} {'physics only':>13} "
             f"{'ratio':>6} {'cpu ratio':>10}"]
    for robot, r in report["results"].items():
        lines.append(f"  {robot:<12} {r['dof']:4d} {r['realtime_factor']:15.1f}x "
                     f"{r['physics_only_realtime_factor']:12.1f}x "
                     f"{r['ratio_to_physics_only']:6.2f} {r['cpu_ratio_to_physics_only']:10.2f}")
    return "\n".join(lines)
