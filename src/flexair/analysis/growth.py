"""Oscillation amplitude over time, to tell a self-excited (growing) mode from a steady one.

A single spectrum over a window says how large the oscillation is, not whether it is still
growing: the baseline arm's instability builds over tens of seconds, while a merely lightly
damped mode settles. ``growth`` slides a short window along the signal and measures the
oscillation in each; ``growth_ratio`` compares the late windows with the early ones.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexair.analysis._checks import (
    AnalysisError,
    Window,
    as_signal,
    check_finite,
    check_length,
    check_rate,
    window_indices,
)
from flexair.analysis.peaks import dominant_peak
from flexair.analysis.spectrum import amplitude_spectrum

Measure = Literal["rms", "peak", "spectral"]
MEASURES: tuple[str, ...] = ("rms", "peak", "spectral")


def growth(
    signal: ArrayLike,
    rate_hz: float,
    window_s: float,
    step_s: float,
    *,
    measure: Measure = "rms",
    band_hz: tuple[float, float] | None = None,
    span_s: Window = None,
    start_time_s: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Oscillation amplitude in windows of ``window_s`` seconds every ``step_s`` seconds.

    Returns ``(t, amplitude)`` with ``t`` the centre of each window on the signal's clock.
    ``measure`` is ``"rms"`` (RMS about the window mean), ``"peak"`` (largest deviation from
    the window mean) or ``"spectral"`` (dominant Hann-spectrum peak in ``band_hz``, which
    ignores drift and other modes). ``span_s`` limits the analysis to ``(t0, t1)`` or a slice.
    Windows holding NaN/inf raise :class:`AnalysisError`.
    """
    samples = as_signal(signal)
    rate = check_rate(rate_hz)
    if measure not in MEASURES:
        raise AnalysisError(f"measure must be one of {MEASURES}, got {measure!r}")
    if measure == "spectral" and band_hz is None:
        raise AnalysisError('measure="spectral" needs band_hz')
    if not (window_s > 0.0 and step_s > 0.0):
        raise AnalysisError(f"window_s and step_s must be positive, got {window_s}, {step_s}")
    i0, i1 = window_indices(samples.size, rate, span_s, start_time_s)
    length = round(window_s * rate)
    hop = max(1, round(step_s * rate))
    check_length(length, f"a growth window of {window_s:g} s")
    if i1 - i0 < length:
        raise AnalysisError(
            f"the span holds {i1 - i0} samples, shorter than one growth window ({length})"
        )
    starts = range(i0, i1 - length + 1, hop)
    centres = np.array([start_time_s + (s + length / 2) / rate for s in starts])
    values = np.empty(len(starts))
    for n, s in enumerate(starts):
        chunk = samples[s : s + length]
        where = f"the growth window at {start_time_s + s / rate:g} s"
        check_finite(chunk, where)
        if measure == "spectral":
            spectrum = amplitude_spectrum(chunk, rate)
            values[n] = dominant_peak(spectrum, band_hz).amplitude
        else:
            deviation = chunk - chunk.mean()
            if measure == "rms":
                values[n] = math.sqrt(float(np.mean(deviation**2)))
            else:
                values[n] = float(np.max(np.abs(deviation)))
    return centres, values


def growth_ratio(amplitude: ArrayLike, *, fraction: float = 0.25) -> float:
    """Mean of the last ``fraction`` of the amplitudes over the mean of the first ``fraction``.

    About 1 for a steady oscillation, well above 1 for a growing (self-excited) one, below 1
    for a decaying one. ``inf`` if the early part is exactly zero and the late is not, ``nan``
    if both are zero.
    """
    values = as_signal(amplitude, "amplitude")
    if values.size < 2:
        raise AnalysisError(f"growth_ratio needs at least 2 amplitudes, got {values.size}")
    if not 0.0 < fraction <= 0.5:
        raise AnalysisError(f"fraction must be in (0, 0.5], got {fraction}")
    check_finite(values, "the amplitudes given to growth_ratio")
    count = max(1, int(values.size * fraction))
    early = float(np.mean(values[:count]))
    late = float(np.mean(values[-count:]))
    if early == 0.0:
        return float("nan") if late == 0.0 else float("inf")
    return late / early
