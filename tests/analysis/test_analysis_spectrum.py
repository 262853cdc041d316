"""Amplitude spectrum scaling and dominant-peak interpolation on injected sinusoids."""

import numpy as np
import pytest

from flexair.analysis import AnalysisError, amplitude_spectrum, dominant_peak

RATE = 200.0


def tone(freq, amp, duration=20.0, offset=0.0, phase=0.4, noise=0.0, seed=0):
    t = np.arange(round(duration * RATE)) / RATE
    x = offset + amp * np.sin(2 * np.pi * freq * t + phase)
    if noise:
        x = x + np.random.default_rng(seed).normal(0.0, noise, t.size)
    return t, x


@pytest.mark.parametrize("freq", [3.0, 3.025, 3.05, 2.0 + 1 / 3, 1.91])
@pytest.mark.parametrize("offset", [0.0, 7.5])
def test_tone_frequency_and_amplitude_between_bins(freq, offset):
    _, x = tone(freq, 2.87, duration=10.0, offset=offset)  # bins 0.1 Hz apart
    peak = dominant_peak(amplitude_spectrum(x, RATE), band_hz=(1.0, 6.0))
    assert peak.frequency_hz == pytest.approx(freq, abs=0.005)
    assert peak.amplitude == pytest.approx(2.87, rel=0.005)


def test_tone_in_noise_with_offset_and_drift():
    t, x = tone(2.03, 0.051, duration=15.0, offset=-0.3, noise=0.02, seed=3)
    x = x + 0.004 * t  # slow drift, removed by linear detrend
    spectrum = amplitude_spectrum(x, RATE, detrend="linear")
    peak = dominant_peak(spectrum, band_hz=(1.0, 6.0))
    assert peak.frequency_hz == pytest.approx(2.03, abs=0.05)
    assert peak.amplitude == pytest.approx(0.051, rel=0.02)


def test_uninterpolated_bin_reads_low_between_bins():
    """Guards the reason interpolation exists: Hann scalloping at half a bin is ~15 %."""
    _, x = tone(3.05, 1.0, duration=10.0)
    raw = dominant_peak(amplitude_spectrum(x, RATE), (1.0, 6.0), interpolate=False)
    assert 0.8 < raw.amplitude < 0.9


def test_no_taper_scaling_on_bin():
    _, x = tone(3.0, 1.5, duration=10.0, offset=2.0)
    spectrum = amplitude_spectrum(x, RATE, taper="none", detrend="none")
    assert spectrum.amplitude[0] == pytest.approx(2.0, rel=1e-9)  # DC is not doubled
    assert dominant_peak(spectrum, (1.0, 6.0)).amplitude == pytest.approx(1.5, rel=1e-6)


def test_resolution_and_window_in_seconds():
    t, x = tone(3.0, 1.0, duration=30.0)
    spectrum = amplitude_spectrum(x, RATE, window_s=(105.0, 115.0), start_time_s=100.0)
    assert spectrum.n_samples == 2000
    assert spectrum.resolution_hz == pytest.approx(0.1)
    assert spectrum.duration_s == pytest.approx(10.0)
    assert spectrum.window_s == pytest.approx((105.0, 115.0))
    by_slice = amplitude_spectrum(x, RATE, window_s=slice(1000, 3000))
    np.testing.assert_allclose(by_slice.amplitude, spectrum.amplitude)


def test_band_selects_weaker_of_two_tones():
    t = np.arange(round(20 * RATE)) / RATE
    x = 3.0 * np.sin(2 * np.pi * 0.8 * t) + 0.4 * np.sin(2 * np.pi * 3.52 * t)
    spectrum = amplitude_spectrum(x, RATE)
    strong = dominant_peak(spectrum)
    weak = dominant_peak(spectrum, band_hz=(2.0, 6.0))
    assert strong.frequency_hz == pytest.approx(0.8, abs=0.05)
    assert weak.frequency_hz == pytest.approx(3.52, abs=0.05)
    assert weak.amplitude == pytest.approx(0.4, rel=0.02)


def test_band_edge_flagged_when_peak_outside_band():
    _, x = tone(3.0, 1.0)
    peak = dominant_peak(amplitude_spectrum(x, RATE), band_hz=(3.3, 6.0))
    assert peak.at_band_edge
    assert peak.frequency_hz == pytest.approx(3.3, abs=0.06)


def test_nan_in_window_raises_with_count():
    _, x = tone(3.0, 1.0, duration=10.0)
    x[[100, 250, 900]] = np.nan
    with pytest.raises(ValueError, match=r"3 NaN/inf sample\(s\) of 2000"):
        amplitude_spectrum(x, RATE)
    with pytest.raises(AnalysisError):
        amplitude_spectrum(x, RATE, window_s=(0.0, 1.0))
    # NaN outside the window is ignored (e.g. after a crash).
    assert amplitude_spectrum(x, RATE, window_s=(5.0, 10.0)).n_samples == 1000


@pytest.mark.parametrize(
    ("window", "message"),
    [((0.0, 0.02), "at least 8"), ((5.0, 12.0), "outside the signal"), ((3.0, 2.0), "t1 > t0")],
)
def test_bad_windows(window, message):
    _, x = tone(3.0, 1.0, duration=10.0)
    with pytest.raises(AnalysisError, match=message):
        amplitude_spectrum(x, RATE, window_s=window)


def test_bad_arguments():
    with pytest.raises(AnalysisError, match="1-D"):
        amplitude_spectrum(np.zeros((10, 2)), RATE)
    with pytest.raises(AnalysisError, match="taper"):
        amplitude_spectrum(np.zeros(100), RATE, taper="kaiser")
    with pytest.raises(AnalysisError, match="rate_hz"):
        amplitude_spectrum(np.zeros(100), 0.0)
    with pytest.raises(AnalysisError, match="no spectrum bin"):
        dominant_peak(amplitude_spectrum(np.zeros(100), RATE), band_hz=(150.0, 160.0))
