"""The small-vector helpers compute what the numpy calls they replace compute, bit for bit."""

from __future__ import annotations

import itertools

import numpy as np

from flexair.model import small_vectors


def test_clip_is_the_two_ufuncs_bit_for_bit_signed_zeros_nan_and_infinities_included():
    special = (-0.0, 0.0, np.nan, np.inf, -np.inf, 1.0, -1.0, 2.5, -5e-324)
    rng = np.random.default_rng(4)
    for x, lower, upper in itertools.product(special, repeat=3):
        values = np.array([x] * 4 + list(rng.standard_normal(5)))
        low = np.full(9, lower)
        high = np.full(9, upper)
        expected = np.minimum(np.maximum(values, low), high)
        assert small_vectors.clip(values, low, high).tobytes() == expected.tobytes()


def test_clip_writes_into_out():
    values = np.array([-2.0, 0.5, 3.0])
    result = small_vectors.clip(values, np.zeros(3), np.ones(3), out=values)
    assert result is values and values.tolist() == [0.0, 0.5, 1.0]


def test_the_fallback_clip_agrees_with_the_probed_one():
    rng = np.random.default_rng(5)
    values, low, high = rng.standard_normal(9), -np.ones(9), np.ones(9)
    assert (small_vectors._composed_clip(values, low, high).tobytes()
            == small_vectors.clip(values, low, high).tobytes())
