"""Why a control step costs more in a simulated flight than in ``flexair bench controller``.

``python benchmarks/bench_controller_in_flight.py [robot ...]``: one 6 s hover is flown and every
``Controller.step`` call it made is recorded (its arguments, copied). The same calls are then
replayed into a fresh controller, each timed in thread CPU time (``thread_time_ns``: the time
other processes take on a shared machine stays out), in four arms alternating twice: back to
back; with physics between calls (5 ``mj_step`` of the plant, as a 5 ms control cycle at 1 kHz
has); with a 4 MiB memory sweep between calls (no MuJoCo, only what it does to the caches); back
to back without the measured thruster poses (what the benchmark's synthetic stream passes).
Median and mean (the mean carries the inline model update of every 10th cycle) per arm.
Timings only: nothing here feeds a result.
"""

from __future__ import annotations

import copy
import sys
import time
from functools import partial

import mujoco
import numpy as np

from flexair.control import Controller, ControllerSettings
from flexair.description import load_robot
from flexair.sim.plant import Plant
from flexair.sim.runner import RunSettings, run
from flexair.sim.scenario import builtin_scenarios

WARMUP = 20


def recorded_calls(description, robot: str) -> list[tuple]:
    calls: list[tuple] = []
    step = Controller.step

    def recording(self, *args):
        calls.append(copy.deepcopy(args))
        return step(self, *args)

    Controller.step = recording
    try:
        run(description, builtin_scenarios(robot)["hover"].with_duration(6.0),
            RunSettings(ControllerSettings.from_description(description)))
    finally:
        Controller.step = step
    return calls


def replay(description, calls, between, measured: bool = True) -> tuple[float, float]:
    controller = Controller(description, ControllerSettings.from_description(description))
    times = []
    for args in calls:
        between()
        arguments = args if measured else (*args[:4], None)
        start = time.thread_time_ns()
        controller.step(*arguments)
        times.append(time.thread_time_ns() - start)
    micros = np.array(times[WARMUP:]) / 1e3
    return float(np.median(micros)), float(np.mean(micros))


def main(robots: list[str]) -> None:
    for robot in robots:
        description = load_robot(robot)
        calls = recorded_calls(description, robot)
        plant = Plant(description)
        plant.reset(on_ground=True)
        model, data = plant.model, plant.data
        memory = np.zeros(4 << 17)  # 4 MiB of float64
        arms = {"back to back": (lambda: None, True),
                "5 mj_step between calls": (partial(mujoco.mj_step, model, data, 5), True),
                "4 MiB memory sweep between calls": (memory.sum, True),
                "back to back, no measured poses": (lambda: None, False)}
        print(f"{robot}: {len(calls)} recorded control steps, us per step (median / mean)")
        for _ in range(2):
            for label, (between, measured) in arms.items():
                median, mean = replay(description, calls, between, measured)
                print(f"  {label:<34} {median:7.1f} / {mean:7.1f}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["loop-link", "serial-link"])
