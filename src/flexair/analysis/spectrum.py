"""Single-sided amplitude spectra of logged signals, scaled so peaks read as sinusoid amplitudes.

The paper (Sec. VI-B) compares the *peak amplitude* of the FFT of ``lambda5`` (N) and
``psi_roll`` (rad) between arms, so the spectrum must be scaled in signal units: a sinusoid
``A sin(2 pi f t)`` shows a peak of height ``A`` at ``f``, whatever the window length or taper.

Scaling: with ``x`` the detrended window of ``N`` samples and ``w`` the taper,
``amplitude[k] = c_k |DFT(w x)[k]| / sum(w)`` where ``c_k = 2`` except ``c_0 = 1`` (and the
Nyquist bin when ``N`` is even). Dividing by ``sum(w)`` rather than ``N`` corrects the taper's
coherent gain (0.5 for Hann). Bins are ``1 / T = rate_hz / N`` apart (``T`` the window
duration); a tone between bins reads low on the bins themselves (up to 15 % for Hann, 36 % for
no taper), which :func:`flexair.analysis.dominant_peak` corrects by interpolation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import detrend as _scipy_detrend

from flexair.analysis._checks import (
    AnalysisError,
    Window,
    as_signal,
    check_finite,
    check_length,
    check_rate,
    window_indices,
)

Detrend = Literal["mean", "linear", "none"]
Taper = Literal["hann", "none"]
TAPERS: tuple[str, ...] = ("hann", "none")
DETRENDS: tuple[str, ...] = ("mean", "linear", "none")


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A single-sided amplitude spectrum in the signal's units (see the module docstring).

    ``taper`` and ``n_samples`` are kept because peak interpolation needs the taper's exact
    shape; ``window_s`` is the span ``[t0, t1)`` actually analysed, on the signal's clock.
    """

    freq_hz: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    taper: str = "hann"
    n_samples: int = 0
    rate_hz: float = float("nan")
    window_s: tuple[float, float] = (float("nan"), float("nan"))

    @property
    def resolution_hz(self) -> float:
        """Bin spacing ``1 / T``: two tones closer than about twice this are not separated."""
        if len(self.freq_hz) < 2:
            return float("nan")
        return float(self.freq_hz[1] - self.freq_hz[0])

    @property
    def duration_s(self) -> float:
        """Length ``T`` of the analysed window."""
        return self.n_samples / self.rate_hz


def taper_weights(taper: str, n_samples: int) -> NDArray[np.float64]:
    """Return the taper of length ``n_samples``.

    Hann is the *periodic* one (``0.5 - 0.5 cos(2 pi n / N)``): its DFT has only three
    non-zero terms, which is what makes the closed-form peak interpolation exact.
    """
    if taper == "hann":
        return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n_samples) / n_samples)
    if taper == "none":
        return np.ones(n_samples)
    raise AnalysisError(f"taper must be one of {TAPERS}, got {taper!r}")


def remove_trend(samples: NDArray[np.float64], detrend: str) -> NDArray[np.float64]:
    """Remove the mean or a straight line, so offsets and drift do not leak into low bins."""
    if detrend == "mean":
        return samples - samples.mean()
    if detrend == "linear":
        return np.asarray(_scipy_detrend(samples, type="linear"), dtype=float)
    if detrend == "none":
        return samples.copy()
    raise AnalysisError(f"detrend must be one of {DETRENDS}, got {detrend!r}")


def amplitude_spectrum(
    signal: ArrayLike,
    rate_hz: float,
    *,
    window_s: Window = None,
    detrend: Detrend = "mean",
    taper: Taper = "hann",
    start_time_s: float = 0.0,
) -> Spectrum:
    """Amplitude spectrum of ``signal`` sampled at ``rate_hz`` over an analysis window.

    ``window_s`` is ``None`` (whole signal), ``(t0, t1)`` in seconds on the clock where sample 0
    is at ``start_time_s`` (samples with ``t0 <= t < t1``), or an index ``slice``. NaN/inf inside
    the window raise :class:`AnalysisError` (a ``ValueError``) naming their count; NaN outside
    the window is ignored, so a run that blew up after the window can still be analysed.
    """
    samples = as_signal(signal)
    rate = check_rate(rate_hz)
    i0, i1 = window_indices(samples.size, rate, window_s, start_time_s)
    where = f"the analysis window [{start_time_s + i0 / rate:g}, {start_time_s + i1 / rate:g}) s"
    chunk = samples[i0:i1]
    check_length(chunk.size, where)
    check_finite(chunk, where)
    weights = taper_weights(taper, chunk.size)
    values = np.abs(np.fft.rfft(remove_trend(chunk, detrend) * weights)) / weights.sum()
    values[1:] *= 2.0
    if chunk.size % 2 == 0:
        values[-1] /= 2.0
    return Spectrum(
        freq_hz=np.fft.rfftfreq(chunk.size, d=1.0 / rate),
        amplitude=values,
        taper=taper,
        n_samples=int(chunk.size),
        rate_hz=rate,
        window_s=(start_time_s + i0 / rate, start_time_s + i1 / rate),
    )
