"""Run one arm of one experiment for one seed, and analyse it as the paper did.

Signals (paper Sec. VI-B): thrust5's command lambda5 and thrust5's roll angle psi_roll (true,
from the simulator). Each is analysed by a Hann-windowed single-sided FFT amplitude spectrum
over the scenario's analysis window (after the morphing command); the dominant peak in the
experiment's band gives the frequency and amplitude compared with the paper's.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from flexair.analysis import amplitude_spectrum, dominant_peak, growth, growth_ratio
from flexair.analysis.summary import jsonable
from flexair.control import ControllerSettings
from flexair.description import load_robot, with_spring_scale
from flexair.experiments.definitions import Arm, Experiment
from flexair.experiments.shape import check_shape
from flexair.sim.runner import RunSettings, run

SIGNALS = ("lambda5", "psi_roll")
MIN_WINDOW_S = 4.0  # shorter windows resolve peaks too coarsely (0.25 Hz) to be compared


def signal_series(log_arrays: dict, thruster_names: list[str], flexible_thruster: str
                  ) -> dict[str, np.ndarray]:
    index = thruster_names.index(flexible_thruster)
    return {"lambda5": log_arrays["thrust_cmd"][:, index],
            "psi_roll": log_arrays["psi_roll_true"]}


def analyse_signal(t: np.ndarray, signal: np.ndarray, rate_hz: float,
                   window: tuple[float, float], band: tuple[float, float]) -> dict:
    """Peak frequency and amplitude in ``band`` over ``window``, plus growth over the window."""
    t0, t1 = window
    slack = 1.0 / rate_hz + 1e-9  # the last sample stands for one sample period
    if t1 - t0 < MIN_WINDOW_S - 1e-9 or len(t) == 0 or t[-1] + slack < t0 + MIN_WINDOW_S:
        return {"peak_frequency_hz": None, "peak_amplitude": None, "rms": None,
                "growth_ratio": None, "window_s": [t0, t1], "note": "window too short"}
    t1 = min(t1, float(t[-1]) + 1.0 / rate_hz)
    spectrum = amplitude_spectrum(signal, rate_hz, window_s=(t0, t1), start_time_s=float(t[0]))
    peak = dominant_peak(spectrum, band_hz=band)
    inside = (t >= t0) & (t < t1)
    rms = float(np.std(signal[inside]))
    try:
        _, amplitude = growth(signal[inside], rate_hz, window_s=max((t1 - t0) / 8, 1.0),
                              step_s=max((t1 - t0) / 16, 0.5))
        ratio = growth_ratio(amplitude)
    except ValueError:
        ratio = None
    return jsonable({"peak_frequency_hz": peak.frequency_hz, "peak_amplitude": peak.amplitude,
                     "rms": rms, "growth_ratio": ratio, "window_s": [t0, t1]})


def run_arm(experiment: Experiment, arm: Arm, seed: int, duration_s: float | None,
            out_dir: str | Path | None, keep_series: bool = False,
            stiffness_scale: float = 1.0) -> dict:
    """Fly one arm; returns plain data (picklable, JSON-ready) for the results and figures.

    ``stiffness_scale`` scales the flexible links' vertical-bending and torsion stiffness (the
    out-of-plane compliance through which thrust5's motion feeds back into Q).
    """
    description = with_spring_scale(load_robot(experiment.robot), vertical=stiffness_scale,
                                    torsion=stiffness_scale)
    scenario = experiment.scenario
    if duration_s is not None:
        scenario = scenario.with_duration(duration_s)
    controller = ControllerSettings.from_description(description, **arm.controller)
    settings = replace(RunSettings(controller=controller, seed=seed), **arm.run)
    result = run(description, scenario, settings, out_dir=out_dir)
    arrays = result.log.arrays()
    t = arrays["t"]
    series = signal_series(arrays, result.log.meta["thrusters"], description.flexible_thruster)
    window = scenario.analysis_window_s or (scenario.settle_time_s, scenario.duration_s)
    if result.status != "ok" and len(t):  # analyse what was flown before the failure
        window = (window[0], min(window[1], float(t[-1])))
    rate = controller.rate_hz
    analysis = {name: analyse_signal(t, values, rate, window, experiment.band_hz)
                for name, values in series.items()}
    index = result.log.meta["thrusters"].index(description.flexible_thruster)
    inside = (t >= window[0]) & (t < window[1]) if len(t) else np.zeros(0, dtype=bool)
    diagnostics = {
        "lambda5_mean": float(np.mean(arrays["thrust_cmd"][inside, index])) if inside.any()
        else None,
        "nullspace_norm_mean": float(np.mean(arrays["nullspace_norm"][inside])) if inside.any()
        else None,
        "saturated_fraction": float(np.mean(arrays["alloc_status"][inside] == 1))
        if inside.any() else None,
        "max_tilt_rad": result.max_tilt_rad,
    }
    # a failed flight's shape is judged before its last second (the crash bends everything)
    shape_window = window if result.status == "ok" else (window[0], window[1] - 1.0)
    shape = check_shape(description, arrays, result.log.meta, shape_window)
    out = {
        "experiment": experiment.name,
        "arm": arm.label,
        "role": arm.role,
        "seed": seed,
        "stiffness_scale": stiffness_scale,
        "status": result.status,
        "reason": result.reason,
        "failed_at_s": float(t[-1]) if result.status != "ok" and len(t) else None,
        "duration_s": result.duration_s,
        "wall_time_s": result.wall_time_s,
        "realtime_factor": result.realtime_factor,
        "window_s": list(window),
        "signals": analysis,
        "diagnostics": jsonable(diagnostics),
        "shape": shape.to_dict(),
        "log_dir": str(out_dir) if out_dir else None,
    }
    if keep_series:
        out["series"] = {"t": t.tolist(),
                         **{name: values.tolist() for name, values in series.items()}}
    return out
