"""The vibration animation's window: the few seconds around the largest oscillation."""

import numpy as np
import pytest

from flexair.viz.vibration import largest_oscillation_window


def test_the_window_is_centred_on_the_largest_oscillation():
    t = np.arange(0, 30, 0.005)
    envelope = np.exp(-((t - 21.0) ** 2) / 4.0)
    x = 5.0 + envelope * np.sin(2 * np.pi * 3.0 * t)
    t0, t1 = largest_oscillation_window(t, x, (10.0, 30.0), length_s=4.0)
    assert t1 - t0 == pytest.approx(4.0)
    assert t0 < 21.0 < t1


def test_the_window_stays_inside_the_analysis_window():
    t = np.arange(0, 30, 0.005)
    x = np.where(t > 29.0, np.sin(2 * np.pi * 3.0 * t), 0.0)
    t0, t1 = largest_oscillation_window(t, x, (10.0, 30.0), length_s=4.0)
    assert t0 >= 10.0 and t1 <= 30.0 + 1e-9
