"""Growth of an oscillation envelope, the reduction percentage and the JSON-ready summary."""

import json

import numpy as np
import pytest

from flexair.analysis import (
    AnalysisError,
    growth,
    growth_ratio,
    jsonable,
    reduction_percent,
    summarize_signal,
)

RATE = 100.0
T = np.arange(round(40 * RATE)) / RATE


def test_growth_detects_growing_envelope():
    growing = np.exp(T / 15.0) * np.sin(2 * np.pi * 2.0 * T)
    steady = np.sin(2 * np.pi * 2.0 * T) + 4.0
    for measure in ("rms", "peak", "spectral"):
        t_g, amp_g = growth(growing, RATE, 4.0, 1.0, measure=measure, band_hz=(1.0, 4.0))
        _, amp_s = growth(steady, RATE, 4.0, 1.0, measure=measure, band_hz=(1.0, 4.0))
        assert t_g[0] == pytest.approx(2.0) and t_g[-1] == pytest.approx(38.0)
        assert np.all(np.diff(amp_g) > 0)
        assert growth_ratio(amp_g) > 5.0  # e^(27/15) ~ 6 between early and late quarters
        assert growth_ratio(amp_s) == pytest.approx(1.0, rel=0.02)


def test_growth_rms_of_sinusoid_and_span():
    t, amp = growth(3.0 * np.sin(2 * np.pi * 2.0 * T), RATE, 2.0, 2.0, span_s=(10.0, 20.0))
    assert t.tolist() == pytest.approx([11.0, 13.0, 15.0, 17.0, 19.0])
    np.testing.assert_allclose(amp, 3.0 / np.sqrt(2.0), rtol=1e-9)


def test_growth_errors():
    x = np.sin(T)
    x[3000] = np.nan
    with pytest.raises(AnalysisError, match="1 NaN/inf"):
        growth(x, RATE, 2.0, 1.0)
    with pytest.raises(AnalysisError, match="band_hz"):
        growth(x, RATE, 2.0, 1.0, measure="spectral")
    with pytest.raises(AnalysisError, match="shorter than one growth window"):
        growth(x, RATE, 2.0, 1.0, span_s=(0.0, 1.0))
    with pytest.raises(AnalysisError, match="at least 2"):
        growth_ratio([1.0])
    assert growth_ratio([0.0, 0.0, 1.0, 2.0]) == float("inf")


def test_reduction_percent_matches_paper():
    assert reduction_percent(0.321, 0.042) == pytest.approx(86.9, abs=0.05)
    assert reduction_percent(1.0, 1.5) == pytest.approx(-50.0)
    with pytest.raises(AnalysisError):
        reduction_percent(0.0, 1.0)


def test_summary_is_plain_json():
    t = 5.0 + T
    x = 9.0 + 2.87 * np.sin(2 * np.pi * 3.07 * t) * np.exp(T / 20.0)
    summary = summarize_signal(t, x, window_s=(15.0, 35.0), band_hz=(1.0, 6.0))
    data = summary.to_dict()
    assert set(data) >= {"peak_frequency_hz", "peak_amplitude", "rms", "mean", "growth_ratio"}
    assert data["peak_frequency_hz"] == pytest.approx(3.07, abs=0.01)
    assert data["mean"] == pytest.approx(9.0, abs=0.05)
    assert data["growth_ratio"] > 1.5
    assert data["window_s"] == pytest.approx([15.0, 35.0])
    assert all(type(v) in (float, int, bool, list) for v in data.values())
    json.dumps(data, allow_nan=False)


def test_summary_short_window_has_null_growth_and_bad_time_raises():
    t = T[:200]
    x = np.sin(2 * np.pi * 3.0 * t)
    data = summarize_signal(t, x, window_s=(0.0, 0.5), band_hz=(1.0, 6.0)).to_dict()
    assert data["growth_ratio"] is None
    jittered = t.copy()
    jittered[50] += 0.005
    with pytest.raises(AnalysisError, match="not uniformly sampled"):
        summarize_signal(jittered, x, window_s=None, band_hz=(1.0, 6.0))


def test_jsonable_converts_numpy():
    data = jsonable({"a": np.float32(1.5), "b": np.arange(3), "c": (np.nan, np.True_), "d": "x"})
    assert data == {"a": 1.5, "b": [0, 1, 2], "c": [None, True], "d": "x"}
    assert type(data["b"][0]) is int
