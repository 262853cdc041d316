"""Dominant spectral peak in a band, interpolated between bins.

With a 10 s window the bins are 0.1 Hz apart and a 3 Hz tone can sit anywhere between two of
them; reading the highest bin would misreport its frequency by up to 0.05 Hz and its amplitude
by up to 15 % (Hann). The paper's comparison is a ratio of peak amplitudes, so both errors
matter: the peak is refined from its two neighbours with the estimator exact for the taper,
and its amplitude divided by the taper's response at the fitted offset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexair.analysis._checks import AnalysisError
from flexair.analysis.spectrum import Spectrum, taper_weights


@dataclass(frozen=True)
class Peak:
    """The dominant peak of a spectrum in a band.

    ``at_band_edge`` is true when the highest bin in the band is not a local maximum of the
    spectrum (it keeps rising outside the band): the reported value is then that edge bin,
    uninterpolated, and the true peak lies outside the band.
    """

    frequency_hz: float
    amplitude: float
    bin_index: int = -1
    at_band_edge: bool = False


def _taper_gain(taper: str, n_samples: int, offset_bins: float) -> float:
    """Taper response at ``offset_bins`` from a bin centre, relative to its response at 0."""
    weights = taper_weights(taper, n_samples)
    phase = np.exp(-2j * np.pi * offset_bins * np.arange(n_samples) / n_samples)
    return float(abs(np.sum(weights * phase)) / weights.sum())


def _offset(spectrum: Spectrum, left: float, mid: float, right: float) -> float:
    """Offset in bins (-0.5..0.5) of the true peak from the bin holding ``mid``."""
    if spectrum.taper == "hann":
        # Exact for the periodic Hann taper: neighbours are (1 -+ d) / (2 +- d) of the centre.
        return 2.0 * (right - left) / (left + 2.0 * mid + right)
    if spectrum.taper == "none":
        # Sinc kernel: the larger neighbour is d / (1 - d) of the centre.
        if right >= left:
            return right / (mid + right)
        return -left / (mid + left)
    # Unknown taper: a parabola through the log amplitudes (a Gaussian fit).
    if min(left, right) <= 0.0:
        return 0.0
    a, b, c = math.log(left), math.log(mid), math.log(right)
    curvature = a - 2.0 * b + c
    return 0.0 if curvature >= 0.0 else 0.5 * (a - c) / curvature


def _refined_amplitude(
    spectrum: Spectrum, mid: float, offset: float, sides: tuple[float, ...]
) -> float:
    if spectrum.taper in ("hann", "none") and spectrum.n_samples > 0:
        return mid / _taper_gain(spectrum.taper, spectrum.n_samples, offset)
    left, right = sides
    if min(left, right) <= 0.0:
        return mid
    return math.exp(math.log(mid) - 0.25 * (math.log(left) - math.log(right)) * offset)


def dominant_peak(
    spectrum: Spectrum, band_hz: tuple[float, float] | None = None, *, interpolate: bool = True
) -> Peak:
    """Highest peak of ``spectrum`` with ``fmin <= f <= fmax``, interpolated between bins.

    The band keeps a strong low-frequency drift or the rotor-speed band from winning over the
    link mode being compared. Interpolation uses the neighbours even when they lie just outside
    the band. Raises :class:`AnalysisError` if the band holds no bin.
    """
    freq = np.asarray(spectrum.freq_hz, dtype=float)
    amp = np.asarray(spectrum.amplitude, dtype=float)
    if freq.size == 0 or freq.shape != amp.shape:
        raise AnalysisError("spectrum is empty or its frequency and amplitude sizes differ")
    if band_hz is None:
        fmin, fmax = float(freq[0]), float(freq[-1])
    else:
        fmin, fmax = (float(value) for value in band_hz)
    if not fmax >= fmin:
        raise AnalysisError(f"band_hz must have fmax >= fmin, got {band_hz}")
    in_band = np.flatnonzero((freq >= fmin) & (freq <= fmax))
    if in_band.size == 0:
        raise AnalysisError(
            f"band ({fmin:g}, {fmax:g}) Hz holds no spectrum bin (bins are "
            f"{spectrum.resolution_hz:g} Hz apart over [{freq[0]:g}, {freq[-1]:g}] Hz); "
            "widen the band or lengthen the window"
        )
    k = int(in_band[np.argmax(amp[in_band])])
    mid = float(amp[k])
    has_sides = 0 < k < freq.size - 1
    left = float(amp[k - 1]) if k > 0 else 0.0
    right = float(amp[k + 1]) if k < freq.size - 1 else 0.0
    at_edge = (k == in_band[0] and left > mid) or (k == in_band[-1] and right > mid)
    if not interpolate or not has_sides or at_edge or mid <= 0.0:
        return Peak(float(freq[k]), mid, k, bool(at_edge))
    offset = min(0.5, max(-0.5, _offset(spectrum, left, mid, right)))
    step = float(freq[1] - freq[0])
    amplitude = _refined_amplitude(spectrum, mid, offset, (left, right))
    return Peak(float(freq[k] + offset * step), float(amplitude), k, False)
