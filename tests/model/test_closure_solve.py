"""The loop closure's linear solve: numpy's answer bit for bit, least squares when singular."""

from __future__ import annotations

import warnings

import numpy as np

from flexair.model.closure import _solve


def test_the_direct_solve_is_numpys_bit_for_bit():
    rng = np.random.default_rng(5)
    for size in (3, 7, 10):  # the multipliers' 3x3 and the KKT systems of the loop robots
        for _ in range(200):
            matrix = rng.normal(size=(size, size)) + size * np.eye(size)
            rhs = rng.normal(size=size)
            assert np.array_equal(_solve(matrix, rhs), np.linalg.solve(matrix, rhs))


def test_a_singular_system_gets_least_squares_without_a_warning():
    matrix = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]])  # rank 2
    rhs = np.array([1.0, 2.0, 3.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solution = _solve(matrix, rhs)
    np.testing.assert_allclose(solution, np.linalg.lstsq(matrix, rhs, rcond=1e-12)[0])
    np.testing.assert_allclose(matrix @ solution, rhs, atol=1e-12)


def test_a_system_that_is_not_finite_gets_numpys_answer():
    matrix = np.eye(3)
    matrix[1, 1] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        expected = np.linalg.solve(matrix, np.ones(3))
        got = _solve(matrix, np.ones(3))
    assert np.array_equal(np.isnan(got), np.isnan(expected))
