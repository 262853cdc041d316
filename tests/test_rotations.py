"""Rotations in plain numpy: quaternions both ways, and a thrust axis as an orientation."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from flexair.rotations import axis_rotation, quaternion_to_rotation, rotation_to_quaternion


@pytest.mark.parametrize("seed", range(5))
def test_quaternions_match_scipy(seed):
    rotation = Rotation.random(random_state=seed)
    q = rotation_to_quaternion(rotation.as_matrix())
    assert np.allclose(np.abs(np.dot(q, rotation.as_quat())), 1.0)
    np.testing.assert_allclose(quaternion_to_rotation(*q), rotation.as_matrix(), atol=1e-12)


@pytest.mark.parametrize("axis", [(0, 0, 1), (0, 0, -1), (0.01, -0.02, 1.0), (1, 0, 0),
                                  (0.3, 0.4, -0.5)])
def test_axis_rotation_takes_z_to_the_axis_and_is_a_rotation(axis):
    r = axis_rotation(axis)
    np.testing.assert_allclose(r[:, 2], np.asarray(axis) / np.linalg.norm(axis), atol=1e-12)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
