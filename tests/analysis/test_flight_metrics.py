"""One metrics module: the paper's FFT peak, a paper-like window and time-domain amplitudes."""

import numpy as np
import pytest

from flexair.analysis.flight import flight_metrics, signal_metrics, time_domain_amplitudes

RATE = 200.0


def test_time_domain_amplitudes_of_a_sinusoid():
    t = np.arange(0, 10, 1 / RATE)
    half_p2p, high = time_domain_amplitudes(3.0 + 0.5 * np.sin(2 * np.pi * 2.0 * t))
    assert half_p2p == pytest.approx(0.5, rel=1e-3)
    assert high == pytest.approx(0.5, rel=0.01)  # the 99th percentile of |sin| is ~1


def test_a_wandering_oscillation_is_under_reported_by_the_long_window_peak_only():
    # 2 Hz for the first 10 s, then 3 Hz: the long window splits the energy between two bins
    t = np.arange(0, 30, 1 / RATE)
    x = np.where(t < 12, 0.8 * np.sin(2 * np.pi * 2.0 * t), 0.8 * np.sin(2 * np.pi * 3.0 * t))
    m = signal_metrics(t, x, RATE, (2.0, 30.0), (1.0, 8.0), paper_window=(2.0, 12.0))
    assert m.paper_window_peak_amplitude == pytest.approx(0.8, rel=0.05)
    assert m.paper_window_peak_frequency_hz == pytest.approx(2.0, abs=0.1)
    assert m.peak_amplitude < 0.8 * m.paper_window_peak_amplitude
    assert m.half_peak_to_peak == pytest.approx(0.8, rel=0.01)


def test_flight_metrics_from_log_columns():
    t = np.arange(0, 20, 1 / RATE)
    n = len(t)
    thrust = np.column_stack([np.full(n, 10.0), 4.0 + 0.3 * np.sin(2 * np.pi * 3 * t)])
    arrays = {"t": t, "thrust_cmd": thrust, "psi_roll_true": 0.01 * np.sin(2 * np.pi * 3 * t),
              "nullspace_norm": np.full(n, 2.0),
              "alloc_status": (np.arange(n) % 4 == 0).astype(float)}
    m = flight_metrics(arrays, ["rotor1", "thrust5"], "thrust5", RATE, (5.0, 20.0), (1.0, 8.0),
                       paper_window=(5.0, 15.0))
    assert m.lambda5_mean_n == pytest.approx(4.0, abs=0.01)
    assert m.mean_total_thrust_n == pytest.approx(14.0, abs=0.01)
    assert m.saturated_fraction == pytest.approx(0.25, abs=0.01)
    assert m.signals["lambda5"].peak_frequency_hz == pytest.approx(3.0, abs=0.1)
    assert m.signals["psi_roll"].peak_amplitude == pytest.approx(0.01, rel=0.05)
    assert m.to_dict()["signals"]["lambda5"]["paper_window_s"] == [5.0, 15.0]
