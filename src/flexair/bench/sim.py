"""Simulation speed: real-time factor per robot, physics at 1 kHz with the Python controller.

Beside each robot's full run (controller at 200 Hz, sensors, logging) the same plant is stepped
with constant commands and no controller (the baseline: MuJoCo alone), so the ratio shows what
the Python side costs on this machine.
"""

from __future__ import annotations

import time

import numpy as np

from flexair.control import ControllerSettings
from flexair.description import load_robot
from flexair.sim.plant import Command, Plant
from flexair.sim.runner import RunSettings, run
from flexair.sim.scenario import builtin_scenarios


def run_sim_benchmark(duration_s: float = 6.0) -> dict:
    results = {}
    for robot in ("loop-link", "serial-link"):
        description = load_robot(robot)
        scenario = builtin_scenarios(robot)["hover"].with_duration(duration_s)
        result = run(description, scenario, RunSettings(ControllerSettings.from_description(
            description)))
        plant = Plant(description)
        plant.reset(on_ground=True)
        hover = np.full(len(plant.built.thrusters), 0.0)
        plant.apply(Command(hover))
        steps = int(duration_s / plant.dt)
        start = time.perf_counter()
        plant.step(steps)
        bare = duration_s / (time.perf_counter() - start)
        results[robot] = {"realtime_factor": result.realtime_factor,
                          "physics_only_realtime_factor": bare,
                          "ratio_to_physics_only": result.realtime_factor / bare,
                          "dof": int(plant.model.nv), "status": result.status}
    return {"duration_s": duration_s, "results": results}


def format_sim_benchmark(report: dict) -> str:
    lines = [f"simulation speed ({report['duration_s']:g} s hover, physics 1 kHz, "
             "control 200 Hz):",
             f"  {'robot':<12} {'DOF':>4} {'with controller':>16} {'physics only':>13} "
             f"{'ratio':>6}"]
    for robot, r in report["results"].items():
        lines.append(f"  {robot:<12} {r['dof']:4d} {r['realtime_factor']:15.1f}x "
                     f"{r['physics_only_realtime_factor']:12.1f}x "
                     f"{r['ratio_to_physics_only']:6.2f}")
    return "\n".join(lines)
