"""Thrust model helpers (paper eq. 1-3): virtual (z, y) thrusts <-> total thrust and angle."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexair.allocation import column_count, from_thruster_commands, to_thruster_commands
from flexair.errors import AllocationError

LOOP_VECTORING = (True, True, True, True, False)


def test_total_and_angle_follow_eq_1_2():
    lam = np.array([3.0, 4.0, 5.0, 0.0, 0.0, -2.0, 1.0, -1.0, 7.5])
    total, phi = to_thruster_commands(lam, LOOP_VECTORING)
    assert np.allclose(total, [5.0, 5.0, 2.0, np.sqrt(2.0), 7.5])
    assert np.allclose(phi, [np.arctan2(4, 3), 0.0, np.pi / 2 * -1, -np.pi / 4, 0.0])


def test_fixed_thrusters_get_a_zero_angle_never_nan():
    commands = to_thruster_commands(np.zeros(9), LOOP_VECTORING)
    assert np.all(np.isfinite(commands.phi)) and np.all(commands.phi == 0.0)
    serial = to_thruster_commands(np.array([1.0, 2.0, 3.0, 4.0, 5.0]), (False,) * 5)
    assert np.array_equal(serial.lambda_total, [1, 2, 3, 4, 5])
    assert np.array_equal(serial.phi, np.zeros(5))


def test_totals_above_the_rotor_maximum_are_clipped_and_reported():
    lam = np.array([23.0, 23.0, 10.0, 1.0, 0.0, 0.0, 0.0, 0.0, 20.0])  # box corner: 32.5 N
    commands = to_thruster_commands(lam, LOOP_VECTORING, max_thrust=(23.0,) * 4 + (20.0,))
    assert commands.lambda_total[0] == 23.0
    assert commands.phi[0] == pytest.approx(np.pi / 4)  # the angle is kept
    assert list(commands.clipped) == [True, False, False, False, False]
    assert commands.lambda_total[1] == pytest.approx(np.hypot(10.0, 1.0))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-23.0, 23.0), min_size=9, max_size=9))
def test_round_trip_recovers_lambda_full(values):
    lam = np.array(values)
    lam[[0, 2, 4, 6]] = np.abs(lam[[0, 2, 4, 6]])  # vertical components are >= 0 in flight
    total, phi = to_thruster_commands(lam, LOOP_VECTORING)
    assert np.allclose(from_thruster_commands(total, phi, LOOP_VECTORING), lam, atol=1e-9)


def test_inverse_ignores_angles_of_fixed_thrusters():
    lam = from_thruster_commands([2.0, 3.0], [np.pi / 2, None], (True, False))
    assert np.allclose(lam, [0.0, 2.0, 3.0])
    assert np.allclose(from_thruster_commands([2.0, 3.0], None, (True, False)), [2.0, 0.0, 3.0])


def test_layout_errors_raise_allocation_error():
    assert column_count(LOOP_VECTORING) == 9
    with pytest.raises(AllocationError, match=r"shape \(9,\)"):
        to_thruster_commands(np.zeros(8), LOOP_VECTORING)
    with pytest.raises(AllocationError, match="before fixed"):
        to_thruster_commands(np.zeros(3), (False, True))
    with pytest.raises(AllocationError, match="phi must have"):
        from_thruster_commands([1.0, 2.0], [0.0], (True, False))
