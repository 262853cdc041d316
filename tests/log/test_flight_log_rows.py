"""A FlightLog's columns: preallocated rows, growth when not reserved, shapes kept."""

import numpy as np
import pytest

from flexair.log import FlightLog


def test_rows_appended_beyond_the_first_capacity_are_all_kept():
    log = FlightLog()
    for k in range(1000):
        log.append(t=k * 0.005, thrust=np.full(3, float(k)))
    assert len(log) == 1000
    np.testing.assert_array_equal(log.array("thrust")[:, 0], np.arange(1000.0))
    assert log.array("t").shape == (1000,)


def test_reserved_rows_count_only_once_marked_written():
    log = FlightLog()
    buffer = log.reserve("x", (2,), 10)
    buffer[0] = (1.0, 2.0)
    assert len(log.array("x")) == 0
    log.mark_written(["x"], 1)
    np.testing.assert_array_equal(log.array("x"), [[1.0, 2.0]])
    log.append(x=(3.0, 4.0))  # append goes on after the written rows
    np.testing.assert_array_equal(log.array("x"), [[1.0, 2.0], [3.0, 4.0]])


def test_a_row_of_another_shape_is_refused():
    log = FlightLog()
    log.append(x=np.zeros(3))
    with pytest.raises(ValueError, match="shape"):
        log.append(x=0.0)  # would otherwise broadcast into the row silently
    with pytest.raises(ValueError, match="shape"):
        log.reserve("x", (4,), 10)


def test_arrays_are_copies_and_columns_can_be_replaced_or_dropped():
    log = FlightLog({"t": [0.0, 0.1], "y": np.ones((2, 3))}, {"robot": "x"})
    log.array("y")[:] = 5.0
    assert log.array("y").max() == 1.0
    log.set_column("y", np.zeros((2, 3)))
    assert log.array("y").max() == 0.0
    log.drop("y")
    assert "y" not in log and log.names == ["t"]
