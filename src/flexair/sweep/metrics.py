"""The numbers a sweep can collect from one flight, computed as the paper's experiments do.

Spectral metrics reuse ``flexair.experiments.execute.analyse_signal`` (Hann-windowed FFT over the
scenario's analysis window, dominant peak in the band), so a sweep point and an experiment arm
with the same settings give the same peak. They are empty when the window is shorter than the
4 s the analysis needs; ``<signal>.std`` is there for short runs (tests, quick looks).
"""

from __future__ import annotations

import numpy as np

from flexair.analysis.summary import jsonable
from flexair.experiments.execute import SIGNALS, analyse_signal, signal_series
from flexair.sim.runner import RunResult
from flexair.sim.scenario import Scenario

SPECTRAL = ("peak_amplitude", "peak_frequency_hz", "rms", "growth_ratio")
_SPECTRAL_TEXT = {
    "peak_amplitude": "amplitude of the dominant FFT peak in the band",
    "peak_frequency_hz": "frequency of the dominant FFT peak in the band (Hz)",
    "rms": "RMS about the mean over the window (empty when too short for a spectrum)",
    "growth_ratio": "oscillation amplitude at the window's end over its start",
}

METRICS: dict[str, str] = {
    **{f"{signal}.{name}": f"{signal}: {_SPECTRAL_TEXT[name]}"
       for signal in SIGNALS for name in SPECTRAL},
    **{f"{signal}.std": f"{signal}: standard deviation over the analysis window (any length)"
       for signal in SIGNALS},
    **{f"{signal}.max_abs_dev": f"{signal}: largest |value - mean| over the analysis window"
       for signal in SIGNALS},
    "lambda5_mean": "thrust5's mean command over the analysis window (N)",
    "mean_total_thrust": "mean of the summed thrust commands over the analysis window (N)",
    "nullspace_norm_mean": "mean null-space norm of the allocation over the window",
    "saturated_fraction": "fraction of control cycles with a saturated allocation",
    "max_tilt": "largest base tilt after the settle time (rad)",
    "position_rms": "CoG position error RMS after the settle time (m)",
    "failed_at_s": "simulated time of the failure (empty when the run flew to the end)",
    "sim_duration_s": "simulated seconds flown",
    "realtime_factor": "simulated seconds per wall second",
    "status": "ok, failed (the flight failed: tilt, ground_hit, ...) or error",
    "reason": "why a point failed or errored (empty when ok)",
}
DEFAULT_METRICS = ("psi_roll.peak_amplitude", "lambda5.peak_amplitude", "max_tilt", "status")


def analysis_window(scenario: Scenario, t: np.ndarray, failed: bool) -> tuple[float, float]:
    """The scenario's window, cut at the failure (what was flown is analysed, as run_arm)."""
    window = scenario.analysis_window_s or (scenario.settle_time_s, scenario.duration_s)
    if failed and len(t):
        window = (window[0], min(window[1], float(t[-1])))
    return window


def collect(result: RunResult, scenario: Scenario, thrusters: list[str],
            flexible_thruster: str | None, rate_hz: float, band_hz: tuple[float, float]
            ) -> dict[str, float | str | None]:
    """Every metric of ``METRICS`` from one run (None where a metric has no value)."""
    arrays = result.log.arrays()
    t = arrays.get("t", np.zeros(0))
    window = analysis_window(scenario, t, result.status != "ok")
    inside = (t >= window[0]) & (t < window[1]) if len(t) else np.zeros(0, dtype=bool)
    out: dict[str, float | str | None] = {name: None for name in METRICS}
    if len(t) and flexible_thruster:
        series = signal_series(arrays, thrusters, flexible_thruster)
        for signal, values in series.items():
            spectral = analyse_signal(t, values, rate_hz, window, band_hz)
            for name in SPECTRAL:
                out[f"{signal}.{name}"] = spectral.get(name)
            if inside.any():
                part = values[inside]
                out[f"{signal}.std"] = float(np.std(part))
                out[f"{signal}.max_abs_dev"] = float(np.max(np.abs(part - np.mean(part))))
        if inside.any():
            out["lambda5_mean"] = float(np.mean(series["lambda5"][inside]))
    if inside.any():
        out["mean_total_thrust"] = float(np.mean(np.sum(arrays["thrust_cmd"][inside], axis=1)))
        out["nullspace_norm_mean"] = float(np.mean(arrays["nullspace_norm"][inside]))
        out["saturated_fraction"] = float(np.mean(arrays["alloc_status"][inside] == 1))
    out["max_tilt"] = result.max_tilt_rad
    out["position_rms"] = result.position_rms_m
    out["failed_at_s"] = float(t[-1]) if result.status != "ok" and len(t) else None
    out["sim_duration_s"] = result.duration_s
    out["realtime_factor"] = result.realtime_factor
    out["status"] = result.status
    out["reason"] = result.reason
    return jsonable(out)
