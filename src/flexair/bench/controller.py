"""Benchmark of the whole controller step (pose PID + allocation, model/Q at its rate).

Side by side in one run, on a recorded-like stream of estimates around hover with a slow morph:

* Q at 20 Hz with the model update on its worker thread (``model_update="thread"``, the
  real-time path). Onboard the loop sleeps out each 5 ms cycle and the worker (0.1-1 ms) runs
  then; here, between timed steps, the loop waits for the worker untimed (that slack), rather
  than sleeping to a wall-clock tick, which on a shared machine would time the scheduler's
  wake-up instead of the step. Each hand-over's delay (submit -> take) is recorded;
* Q at 20 Hz computed inline (the simulation's schedule: the cycle that rebuilds Q carries it);
* Q rebuilt every cycle (the paper's baseline).

Times are of ``Controller.step`` alone, p99 beside every median, twice: wall time, and the
calling thread's CPU time (``time.thread_time``), which leaves out the time the operating system
gives other processes: on a shared machine the wall p99 mostly times those preemptions, the CPU
p99 the work on the control cycle's path.

Beside them, the machine's floor: a fixed workload (the same numpy operations every cycle, sized
to the real-time arm's median) timed the same way in the same run. Its p99 over median is what
this machine does to identical work (caches and cores shared with other processes); a control
step's ratio can only be judged against it.
"""

from __future__ import annotations

import time

import numpy as np

from flexair.control.controller import Controller, ControllerSettings
from flexair.control.types import Setpoint, StateEstimate
from flexair.description import load_robot

WARMUP_CYCLES = 20
ARMS = (  # label, Q rate, schedule, worker given each cycle's slack
    ("Q at 20 Hz, model thread (real time)", 20.0, "thread", True),
    ("Q at 20 Hz, inline (simulation)", 20.0, "inline", False),
    ("Q every cycle (baseline)", None, "inline", False),
)
BASELINE = ARMS[-1][0]


def _stream(description, cycles: int, rate_hz: float, seed: int):
    rng = np.random.default_rng(seed)
    joints0 = description.initial_joint_angles()
    for k in range(cycles):
        t = k / rate_hz
        angles = {n: v + (0.1 * np.sin(0.2 * t) if n in ("q1", "q3") else 0.0)
                  for n, v in joints0.items()}
        estimate = StateEstimate(np.array([0.0, 0.0, 1.0]) + 0.01 * rng.standard_normal(3),
                                 np.eye(3), 0.01 * rng.standard_normal(3),
                                 0.01 * rng.standard_normal(3))
        yield t, angles, estimate


def _time_arm(description, q_rate: float | None, schedule: str, slack: bool, cycles: int,
              seed: int) -> dict:
    controller = Controller(description, ControllerSettings.from_description(
        description, q_rate_hz=q_rate, model_update=schedule))
    setpoint = Setpoint(np.array([0.0, 0.0, 1.0]))
    times = np.empty(cycles)
    cpu = np.empty(cycles)
    try:
        for k, (t, angles, estimate) in enumerate(_stream(description, cycles,
                                                          controller.settings.rate_hz, seed)):
            start, start_cpu = time.perf_counter(), time.thread_time()
            controller.step(t, estimate, angles, setpoint)
            cpu[k] = time.thread_time() - start_cpu
            times[k] = time.perf_counter() - start
            if slack:
                controller.updater.wait(timeout_s=1.0)
    finally:
        controller.close()
    micros = times[WARMUP_CYCLES:] * 1e6
    cpu_micros = cpu[WARMUP_CYCLES:] * 1e6
    entry = {"median_us": float(np.median(micros)), "p99_us": float(np.percentile(micros, 99)),
             "cpu_median_us": float(np.median(cpu_micros)),
             "cpu_p99_us": float(np.percentile(cpu_micros, 99)), "cycles": cycles}
    handovers = controller.updater.handovers
    if handovers:
        delays = np.array([h.handover_s for h in handovers]) * 1e3
        computes = np.array([h.compute_s for h in handovers]) * 1e3
        entry.update(handovers=len(handovers),
                     handover_median_ms=float(np.median(delays)),
                     handover_p99_ms=float(np.percentile(delays, 99)),
                     compute_median_ms=float(np.median(computes)))
    return entry


FLOOR = "fixed workload (machine's floor)"


def _fixed_work(rounds: int, a: np.ndarray, b: np.ndarray) -> None:
    for _ in range(rounds):
        a = a * 0.5 + b


def _time_floor(cycles: int, target_us: float) -> dict:
    """The same small numpy operations every cycle, about ``target_us`` of CPU each."""
    a, b = np.ones(6), np.full(6, 0.25)
    start = time.thread_time()
    _fixed_work(2000, a, b)
    per_round_us = max((time.thread_time() - start) / 2000 * 1e6, 1e-3)
    rounds = max(1, int(round(target_us / per_round_us)))
    times, cpu = np.empty(cycles), np.empty(cycles)
    for k in range(cycles):
        start, start_cpu = time.perf_counter(), time.thread_time()
        _fixed_work(rounds, a, b)
        cpu[k] = time.thread_time() - start_cpu
        times[k] = time.perf_counter() - start
    micros, cpu_micros = times[WARMUP_CYCLES:] * 1e6, cpu[WARMUP_CYCLES:] * 1e6
    return {"median_us": float(np.median(micros)), "p99_us": float(np.percentile(micros, 99)),
            "cpu_median_us": float(np.median(cpu_micros)),
            "cpu_p99_us": float(np.percentile(cpu_micros, 99)), "cycles": cycles}


def run_controller_benchmark(robot: str = "loop-link", cycles: int = 4000, seed: int = 0
                             ) -> dict:
    description = load_robot(robot)
    results = {}
    for label, q_rate, schedule, slack in ARMS:
        results[label] = _time_arm(description, q_rate, schedule, slack, cycles, seed)
    results[FLOOR] = _time_floor(cycles, results[ARMS[0][0]]["cpu_median_us"])
    base = results[BASELINE]["median_us"]
    for entry in results.values():
        entry["speedup_vs_baseline"] = base / entry["median_us"]
        entry["p99_over_median"] = entry["p99_us"] / entry["median_us"]
        entry["cpu_p99_over_median"] = entry["cpu_p99_us"] / entry["cpu_median_us"]
    return {"robot": robot, "cycles": cycles, "results": results}


def format_controller_benchmark(report: dict) -> str:
    lines = [f"controller step ({report['robot']}, 200 Hz, {report['cycles']} cycles; us):",
             f"  {'arm':<38} {'median':>7} {'p99':>7} {'p99/med':>7} {'cpu med':>8} "
             f"{'cpu p99':>8} {'p99/med':>7} {'speed-up':>8}"]
    for label, entry in report["results"].items():
        lines.append(f"  {label:<38} {entry['median_us']:7.1f} {entry['p99_us']:7.1f} "
                     f"{entry['p99_over_median']:7.2f} {entry['cpu_median_us']:8.1f} "
                     f"{entry['cpu_p99_us']:8.1f} {entry['cpu_p99_over_median']:7.2f} "
                     f"{entry['speedup_vs_baseline']:7.2f}x")
        if "handovers" in entry:
            lines.append(f"    {entry['handovers']} Q hand-overs: submit -> take median "
                         f"{entry['handover_median_ms']:.2f} ms, p99 "
                         f"{entry['handover_p99_ms']:.2f} ms (model update itself "
                         f"{entry['compute_median_ms']:.2f} ms)")
    return "\n".join(lines)
