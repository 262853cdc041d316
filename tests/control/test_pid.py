"""The PID term: per-entry gains, bounded integral, integration held on request."""

import numpy as np
import pytest

from flexair.control.pid import Pid
from flexair.description import PidGains

XY = PidGains(p=4.0, i=1.5, d=3.0, integral_limit=0.3)
Z = PidGains(p=9.0, i=0.0, d=5.0, integral_limit=1.0)  # no integral term


def test_one_pid_with_gains_per_entry_is_the_separate_pids_exactly():
    joint, xy, z = Pid((XY, XY, Z)), Pid(XY, 2), Pid(Z, 1)
    rng = np.random.default_rng(0)
    for k in range(500):
        error, rate = rng.standard_normal(3), rng.standard_normal(3)
        hold = k % 7 == 0
        together = joint.update_floats(error.tolist(), rate.tolist(), 0.005, hold)
        apart = (xy.update_floats(error[:2].tolist(), rate[:2].tolist(), 0.005, hold)
                 + z.update_floats(error[2:].tolist(), rate[2:].tolist(), 0.005, hold))
        assert together == apart  # the same floats, bit for bit


def test_the_integral_is_bounded_per_entry_and_held_on_request():
    pid = Pid((XY, XY, Z))
    for _ in range(2000):
        pid.update(np.array([1.0, -1.0, 1.0]), np.zeros(3), 0.01)
    bound = XY.integral_limit / XY.i
    np.testing.assert_allclose(pid.integral, [bound, -bound, 0.0])
    before = pid.integral
    pid.update(np.array([-5.0, 5.0, 5.0]), np.zeros(3), 0.01, hold_integral=True)
    np.testing.assert_array_equal(pid.integral, before)
    pid.reset()
    np.testing.assert_array_equal(pid.integral, np.zeros(3))


def test_one_set_of_gains_needs_a_size():
    with pytest.raises(ValueError, match="size"):
        Pid(XY)
