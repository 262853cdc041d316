"""Simulation speed: real-time factor per robot, physics at 1 kHz with the Python controller.

Beside each robot's full run (controller at 200 Hz, sensors, logging) the same plant is stepped
with constant commands and no controller (the baseline: MuJoCo alone), so the ratio shows what
the Python side costs on this machine. Both are timed in wall time (the real-time factor) and in
the thread's CPU time (``time.thread_time``), which on a shared machine leaves out the time other
processes took; the physics-only baseline is measured before and after the full run and averaged.

A third, separate flight says where a control cycle's CPU time goes (``stages``: thread CPU per
cycle of each step of the run loop, from timers put around them for that flight only, so the
ratios above are measured without them). The controller's share is split into the model update
(inline in the simulation: every 10th cycle rebuilds Q) and the rest.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from flexair.control import Controller, ControllerSettings, Estimator
from flexair.control.model_update import ModelUpdater
from flexair.description import load_robot
from flexair.sim import runner
from flexair.sim.cycle_log import CycleLog
from flexair.sim.plant import Command, Plant
from flexair.sim.runner import RunSettings, run
from flexair.sim.scenario import builtin_scenarios
from flexair.sim.timeline import Timeline

# stage label -> (class, method) timed in the profile flight; "model update" runs inside
# "controller", whose figure is given without it
STAGES = {
    "physics (Plant.step)": (Plant, "step"),
    "controller (without the model update)": (Controller, "step"),
    "model update (inline, every 10th cycle)": (ModelUpdater, "compute"),
    "sensors (Plant.sensors)": (Plant, "sensors"),
    "estimator": (Estimator, "update"),
    "truth for the log (Plant.logged_truth)": (Plant, "logged_truth"),
    "log row (CycleLog.write)": (CycleLog, "write"),
    "command to the plant (Plant.apply)": (Plant, "apply"),
    "failure check": (runner.FailureMonitor, "check"),
    "setpoint and timeline": (Timeline, "setpoint"),
}
CYCLE = (runner._Flight, "cycle")


@contextmanager
def _timed(methods: dict[str, tuple[type, str]], totals: dict[str, int]) -> Iterator[None]:
    """Wrap each class method so that its thread CPU time adds up in ``totals`` (ns)."""
    originals = {label: getattr(cls, name) for label, (cls, name) in methods.items()}

    def timer(label, method):
        def timed(*args, **kwargs):
            start = time.thread_time_ns()
            try:
                return method(*args, **kwargs)
            finally:
                totals[label] = totals.get(label, 0) + time.thread_time_ns() - start
        return timed

    try:
        for label, (cls, name) in methods.items():
            setattr(cls, name, timer(label, originals[label]))
        yield
    finally:
        for label, (cls, name) in methods.items():
            setattr(cls, name, originals[label])


def _stages(description, scenario) -> dict[str, float]:
    """Thread CPU per control cycle (us) of each stage of the run loop, and the whole cycle."""
    totals: dict[str, int] = {}
    with _timed({**STAGES, "cycle": CYCLE}, totals):
        result = run(description, scenario, RunSettings(ControllerSettings.from_description(
            description)))
    cycles = max(len(result.log.array("t")), 1)
    per_cycle = {label: totals.get(label, 0) / cycles / 1e3 for label in (*STAGES, "cycle")}
    controller, model = list(STAGES)[1:3]
    per_cycle[controller] -= per_cycle[model]
    per_cycle["other (the loop itself, timers)"] = per_cycle["cycle"] - sum(
        per_cycle[label] for label in STAGES)
    return per_cycle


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
        stages = _stages(description, scenario)
        bare_wall = 0.5 * (before[0] + after[0])
        bare_cpu = 0.5 * (before[1] + after[1])
        bare = duration_s / bare_wall
        results[robot] = {"realtime_factor": result.realtime_factor,
                          "physics_only_realtime_factor": bare,
                          "ratio_to_physics_only": result.realtime_factor / bare,
                          "cpu_ratio_to_physics_only": bare_cpu / result.cpu_time_s,
                          "dof": before[2], "status": result.status,
                          "stages_us_per_cycle": stages}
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
    lines.append("  where a control cycle's CPU goes (us per cycle, a separate timed flight):")
    robots = list(report["results"])
    lines.append(f"    {'stage':<42}" + "".join(f" {robot:>12}" for robot in robots))
    first = report["results"][robots[0]]["stages_us_per_cycle"]
    for label in first:
        lines.append(f"    {label:<42}" + "".join(
            f" {report['results'][robot]['stages_us_per_cycle'][label]:12.1f}"
            for robot in robots))
    return "\n".join(lines)
