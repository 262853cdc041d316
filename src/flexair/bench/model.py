"""Benchmark of one model update (kinematics + loop closure + CoG + Q), with a baseline.

The baseline is the same update through the general 3-D path (forward kinematics body by body,
6-D closure residual, Gauss-Newton Hessian), which any robot that is not planar takes; the
planar fast path is what the paper's robots use. Both run the same morphing stream in one run,
so the ratio is meaningful on a noisy machine.
"""

from __future__ import annotations

import time

import numpy as np

from flexair.description import load_robot
from flexair.model.robot import ModelState, RobotModel


def _stream(n: int) -> list[dict[str, float]]:
    """Joint angles of a slow in-air morph q1 = q3: 1.0 -> 1.5 -> 1.0 rad (20 Hz samples)."""
    phase = np.linspace(0.0, 2.0 * np.pi, n)
    q13 = 1.25 - 0.25 * np.cos(phase)
    return [{"q1": float(q), "q2": 1.3, "q3": float(q)} for q in q13]


def time_updates(state: ModelState, stream: list[dict[str, float]]
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Per update: wall time and the thread's CPU time (without other processes' share), us."""
    times = np.empty(len(stream))
    cpu = np.empty(len(stream))
    for i, angles in enumerate(stream):
        start, start_cpu = time.perf_counter(), time.thread_time()
        state.update(angles)
        cpu[i] = time.thread_time() - start_cpu
        times[i] = time.perf_counter() - start
    return times * 1e6, cpu * 1e6


def run_model_benchmark(robot: str = "loop-link", updates: int = 2000) -> dict:
    description = load_robot(robot)
    model = RobotModel(description)
    stream = _stream(updates)
    results = {}
    seed_state = ModelState(model).update(stream[0])
    for label, variant in (("planar fast path", model), ("general 3-D path (baseline)",
                                                          RobotModel(description, False))):
        state = ModelState(variant)
        # both start warm from the same closed shape, as in flight (the general path's cold
        # start cannot tell an O shape from a figure eight)
        state.q[:] = seed_state.q
        state._closed_once = model.loop is not None
        state.update(stream[0])
        micros, cpu = time_updates(state, stream)
        results[label] = {"median_us": float(np.median(micros)),
                          "p99_us": float(np.percentile(micros, 99)),
                          "cpu_median_us": float(np.median(cpu)),
                          "cpu_p99_us": float(np.percentile(cpu, 99)),
                          "iterations_last": state.closure.iterations}
    base = results["general 3-D path (baseline)"]["median_us"]
    for entry in results.values():
        entry["speedup_vs_baseline"] = base / entry["median_us"]
    return {"robot": robot, "updates": updates, "results": results}


def format_model_benchmark(report: dict) -> str:
    lines = [f"model update ({report['robot']}, {report['updates']} updates of a q1 = q3 morph; "
             "us):",
             f"  {'path':<30} {'median':>8} {'p99':>8} {'cpu med':>8} {'cpu p99':>8} "
             f"{'speed-up':>9}"]
    for label, entry in report["results"].items():
        lines.append(f"  {label:<30} {entry['median_us']:8.1f} {entry['p99_us']:8.1f} "
                     f"{entry['cpu_median_us']:8.1f} {entry['cpu_p99_us']:8.1f} "
                     f"{entry['speedup_vs_baseline']:8.2f}x")
    return "\n".join(lines)
