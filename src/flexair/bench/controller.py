"""Benchmark of the whole controller step (pose PID + allocation, model/Q at its rate).

Side by side in one run: Q held at 20 Hz (the paper's setting) and Q rebuilt every cycle (the
baseline), on a recorded-like stream of estimates around hover with a slow morph.
"""

from __future__ import annotations

import time

import numpy as np

from flexair.control.controller import Controller, ControllerSettings
from flexair.control.types import Setpoint, StateEstimate
from flexair.description import load_robot


def run_controller_benchmark(robot: str = "loop-link", cycles: int = 4000, seed: int = 0
                             ) -> dict:
    description = load_robot(robot)
    rng = np.random.default_rng(seed)
    joints0 = description.initial_joint_angles()
    results = {}
    for label, q_rate in (("Q at 20 Hz", 20.0), ("Q every cycle (baseline)", None)):
        controller = Controller(description, ControllerSettings.from_description(
            description, q_rate_hz=q_rate))
        setpoint = Setpoint(np.array([0.0, 0.0, 1.0]))
        times = np.empty(cycles)
        for k in range(cycles):
            t = k / controller.settings.rate_hz
            angles = {n: v + (0.1 * np.sin(0.2 * t) if n in ("q1", "q3") else 0.0)
                      for n, v in joints0.items()}
            estimate = StateEstimate(np.array([0.0, 0.0, 1.0]) + 0.01 * rng.standard_normal(3),
                                     np.eye(3), 0.01 * rng.standard_normal(3),
                                     0.01 * rng.standard_normal(3))
            start = time.perf_counter()
            controller.step(t, estimate, angles, setpoint)
            times[k] = time.perf_counter() - start
        micros = times[20:] * 1e6
        results[label] = {"median_us": float(np.median(micros)),
                          "p99_us": float(np.percentile(micros, 99))}
    base = results["Q every cycle (baseline)"]["median_us"]
    for entry in results.values():
        entry["speedup_vs_baseline"] = base / entry["median_us"]
    return {"robot": robot, "cycles": cycles, "results": results}


def format_controller_benchmark(report: dict) -> str:
    lines = [f"controller step ({report['robot']}, {report['cycles']} cycles at 200 Hz):",
             f"  {'Q rate':<28} {'median us':>10} {'p99 us':>10} {'speed-up':>9}"]
    for label, entry in report["results"].items():
        lines.append(f"  {label:<28} {entry['median_us']:10.1f} {entry['p99_us']:10.1f} "
                     f"{entry['speedup_vs_baseline']:8.2f}x")
    return "\n".join(lines)
