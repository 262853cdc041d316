"""Input checks shared by the analysis functions.

Simulation logs end early (a crash, a landing) or carry NaN after a blow-up; an FFT of such data
silently returns garbage, so every entry point validates here and fails with a message that says
what was wrong and where.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flexair.errors import FlexairError

#: Fewest samples an analysis window may hold: below this a spectrum has too few bins to find
#: and interpolate a peak.
MIN_SAMPLES = 8

Window = tuple[float, float] | slice | None


class AnalysisError(FlexairError, ValueError):
    """Signal analysis got unusable input (NaN, a too-short window, a band with no bins...).

    It is a ``ValueError`` for plain-Python callers and a ``FlexairError`` so the command line
    prints it on one line.
    """


def as_signal(signal: ArrayLike, name: str = "signal") -> NDArray[np.float64]:
    """Return ``signal`` as a 1-D float array, refusing other shapes."""
    array = np.asarray(signal, dtype=float)
    if array.ndim != 1:
        raise AnalysisError(f"{name} must be 1-D, got shape {array.shape}")
    return array


def check_rate(rate_hz: float) -> float:
    """Return the sample rate as a float after checking it is positive and finite."""
    rate = float(rate_hz)
    if not math.isfinite(rate) or rate <= 0.0:
        raise AnalysisError(f"rate_hz must be positive and finite, got {rate_hz!r}")
    return rate


def check_finite(samples: NDArray[np.float64], where: str) -> None:
    """Raise if ``samples`` holds NaN or inf, naming how many and the first index."""
    bad = ~np.isfinite(samples)
    count = int(np.count_nonzero(bad))
    if count:
        first = int(np.flatnonzero(bad)[0])
        raise AnalysisError(
            f"{count} NaN/inf sample(s) of {samples.size} in {where} (first at sample {first} "
            "of the window); trim the window to the valid part of the signal"
        )


def window_indices(
    n_samples: int, rate_hz: float, window_s: Window, start_time_s: float = 0.0
) -> tuple[int, int]:
    """Turn a window given in seconds (or as an index slice) into ``[i0, i1)`` sample indices.

    Seconds are on the signal's own clock: sample ``i`` is at ``start_time_s + i / rate_hz``; a
    sample belongs to ``(t0, t1)`` when ``t0 <= t < t1``. A window reaching outside the signal
    is an error rather than silently shortened, because a shorter window changes the resolution
    and the comparison between runs.
    """
    if window_s is None:
        return 0, n_samples
    if isinstance(window_s, slice):
        if window_s.step not in (None, 1):
            raise AnalysisError(f"window slice must have step 1, got {window_s.step}")
        i0, i1, _ = window_s.indices(n_samples)
        return i0, max(i0, i1)
    try:
        t0, t1 = (float(value) for value in window_s)
    except (TypeError, ValueError) as error:
        raise AnalysisError(
            f"window_s must be None, (t0, t1) in seconds or a slice, got {window_s!r}"
        ) from error
    if not t1 > t0:
        raise AnalysisError(f"window_s must have t1 > t0, got ({t0}, {t1})")
    # A tolerance of a millionth of a sample keeps 10.0 s at 100 Hz at index 1000, not 1001.
    eps = 1e-6
    i0 = math.ceil((t0 - start_time_s) * rate_hz - eps)
    i1 = math.ceil((t1 - start_time_s) * rate_hz - eps)
    end_s = start_time_s + n_samples / rate_hz
    if i0 < 0 or i1 > n_samples:
        raise AnalysisError(
            f"window ({t0:g}, {t1:g}) s reaches outside the signal, which covers "
            f"[{start_time_s:g}, {end_s:g}) s ({n_samples} samples at {rate_hz:g} Hz)"
        )
    return i0, i1


def check_length(n_samples: int, where: str) -> None:
    """Raise if a window is too short to analyse."""
    if n_samples < MIN_SAMPLES:
        raise AnalysisError(
            f"{where} holds {n_samples} sample(s); at least {MIN_SAMPLES} are needed"
        )


def rate_from_time(t: ArrayLike, rtol: float = 0.01) -> tuple[float, float]:
    """Return ``(rate_hz, start_time_s)`` of a uniformly sampled time vector.

    The FFT assumes uniform sampling; a log with dropped or jittered samples beyond ``rtol`` of
    the nominal step must be resampled first, so it is refused here instead of mis-analysed.
    """
    times = as_signal(t, "t")
    if times.size < 2:
        raise AnalysisError(f"t must hold at least 2 samples, got {times.size}")
    check_finite(times, "the time vector t")
    steps = np.diff(times)
    dt = float(np.median(steps))
    if dt <= 0.0:
        raise AnalysisError("t must be strictly increasing")
    worst = float(np.max(np.abs(steps - dt)))
    if worst > rtol * dt:
        raise AnalysisError(
            f"t is not uniformly sampled: a step differs from the median {dt:g} s by {worst:g} s "
            f"(more than {rtol:.0%}); resample the signal to a uniform rate first"
        )
    return (times.size - 1) / float(times[-1] - times[0]), float(times[0])
