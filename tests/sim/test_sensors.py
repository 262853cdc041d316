"""Sensor noise is a pure function of (seed, sensor, sample), whatever the order of reads."""

import numpy as np

from flexair.sim.sensors import _CounterNoise


def _one_sample(seed: int, stream: int, sample: int, n_normal: int, n_uniform: int):
    """The documented draw, alone: 32 uniforms per sample from 32 k on, then Box-Muller."""
    bits = np.random.PCG64([seed, stream])
    bits.advance(32 * sample)
    pairs = (n_normal + 1) // 2
    u = np.random.Generator(bits).random(2 * pairs + n_uniform)
    radius = np.sqrt(-2.0 * np.log1p(-u[:pairs]))
    angle = 2.0 * np.pi * u[pairs:2 * pairs]
    normal = np.concatenate([radius * np.cos(angle), radius * np.sin(angle)])[:n_normal]
    return normal, u[2 * pairs:]


def test_block_drawn_noise_is_bit_identical_to_each_sample_drawn_alone():
    noise = _CounterNoise(seed=3, stream=2)
    rng = np.random.default_rng(0)
    forward = list(range(0, 1200, 10))  # the mocap pattern, across block boundaries
    jumps = [int(k) for k in rng.integers(0, 5000, 40)]  # backwards and far ahead too
    for sample in forward + jumps:
        normal, uniform = noise.draw(sample, 15, 1)
        expected_normal, expected_uniform = _one_sample(3, 2, sample, 15, 1)
        assert np.array_equal(normal, expected_normal)
        assert np.array_equal(uniform, expected_uniform)
    normal, uniform = noise.draw(7, 6)  # another layout on the same stream
    assert np.array_equal(normal, _one_sample(3, 2, 7, 6, 0)[0]) and uniform.size == 0
