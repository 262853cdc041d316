"""The estimator: an alpha-beta filter on the motion-capture position, outliers rejected."""

import numpy as np

from flexair.control import Estimator, EstimatorSettings

ZERO = np.zeros(3)


def _estimator() -> Estimator:
    estimator = Estimator(EstimatorSettings(position_gain=0.5, velocity_gain_hz=8.0,
                                            outlier_m=0.25, use_accelerometer=False))
    estimator.update(0.0, ZERO, ZERO, 0.0, np.array([1.0, 2.0, 3.0]), np.eye(3))
    return estimator


def test_a_new_sample_moves_the_position_by_alpha_and_the_velocity_by_beta_of_the_innovation():
    estimator = _estimator()
    estimate = estimator.update(0.01, ZERO, ZERO, 0.01, np.array([1.1, 2.0, 2.9]), np.eye(3))
    np.testing.assert_allclose(estimate.position_m, [1.05, 2.0, 2.95], rtol=0, atol=1e-12)
    np.testing.assert_allclose(estimate.velocity_m_s, [0.8, 0.0, -0.8], rtol=0, atol=1e-12)
    assert estimator.rejected == 0


def test_a_sample_too_far_from_the_prediction_is_rejected_and_counted():
    estimator = _estimator()
    estimate = estimator.update(0.01, ZERO, ZERO, 0.01, np.array([1.5, 2.0, 3.0]), np.eye(3))
    np.testing.assert_array_equal(estimate.position_m, [1.0, 2.0, 3.0])
    assert estimator.rejected == 1


def test_the_estimate_holds_copies_the_next_update_leaves_alone():
    estimator = _estimator()
    first = estimator.update(0.01, ZERO, ZERO, 0.01, np.array([1.1, 2.0, 3.0]), np.eye(3))
    kept = first.position_m.copy(), first.velocity_m_s.copy()
    estimator.update(0.02, ZERO, ZERO, 0.02, np.array([1.2, 2.0, 3.0]), np.eye(3))
    np.testing.assert_array_equal(first.position_m, kept[0])
    np.testing.assert_array_equal(first.velocity_m_s, kept[1])
