"""Frequency and damping of a free-vibration record (zero crossings and peak decay).

Zero crossings rather than an FFT peak: a record of a few periods resolves the frequency to
well under 1 % with crossings (interpolated), while an FFT bin is 1 / T wide.
"""

from __future__ import annotations

import math

import numpy as np


def zero_crossing_times(t_s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Linearly interpolated times where ``x - mean(x)`` changes sign (either direction)."""
    y = np.asarray(x, dtype=float) - float(np.mean(x))
    sign_change = np.nonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))[0]
    t0, t1 = t_s[sign_change], t_s[sign_change + 1]
    y0, y1 = y[sign_change], y[sign_change + 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(y1 != y0, y0 / (y0 - y1), 0.0)
    return t0 + frac * (t1 - t0)


def zero_crossing_frequency_hz(t_s: np.ndarray, x: np.ndarray) -> float:
    """Mean frequency from the first to the last zero crossing (NaN with fewer than 3)."""
    crossings = zero_crossing_times(t_s, x)
    if crossings.size < 3:
        return float("nan")
    half_periods = crossings.size - 1
    return half_periods / (2.0 * (crossings[-1] - crossings[0]))


def peak_decay_damping_ratio(x: np.ndarray, rest: float | None = None) -> float:
    """Damping ratio from the logarithmic decrement of the positive peaks of x - rest.

    x should be one dominant mode decaying about ``rest`` (default: the last sample, for a record
    long enough to be at rest).
    """
    y = np.asarray(x, dtype=float) - (float(x[-1]) if rest is None else rest)
    interior = (y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0.0)
    peaks = y[1:-1][interior]
    if peaks.size < 2:
        return float("nan")
    n = peaks.size - 1
    delta = math.log(peaks[0] / peaks[-1]) / n
    return delta / math.sqrt(4.0 * math.pi**2 + delta**2)
