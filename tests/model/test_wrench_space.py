"""thrust5 on the flexible link expands the wrench space (the paper's claim), measured by LP."""

import numpy as np
import pytest

from flexair.model.report import model_summary
from flexair.model.wrench_space import hover_wrench, wrench_margins


def test_margins_of_a_single_rotor_are_its_thrust_headroom():
    Q = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    margins = wrench_margins(Q, np.array([0.0]), np.array([20.0]), (2,), hover_wrench(1.0, 9.81))
    assert margins.margins["fz+"] == pytest.approx(20.0 - 9.81)
    assert margins.margins["fz-"] == pytest.approx(9.81)


def test_hover_beyond_the_bounds_is_reported_infeasible():
    Q = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    margins = wrench_margins(Q, np.array([0.0]), np.array([5.0]), (2,), hover_wrench(1.0, 9.81))
    assert not margins.hover_feasible


@pytest.mark.parametrize("robot", ["loop-link", "serial-link"])
def test_thrust5_expands_the_wrench_space(robot):
    summary = model_summary(robot)
    with_t5 = summary["wrench_margins"]["margins"]
    without = summary["wrench_margins_without"]["thrust5"]["margins"]
    assert all(with_t5[k] >= without[k] - 1e-6 for k in with_t5)  # never smaller
    assert with_t5["fz+"] > without["fz+"] + 1.0  # more thrust to spare at hover


def test_without_thrust5_the_loop_link_has_little_upward_margin():
    """The paper: without thrust5 the loop-link robot flies near thrust saturation."""
    summary = model_summary("loop-link")
    with_t5 = summary["wrench_margins"]["margins"]["fz+"]
    without = summary["wrench_margins_without"]["thrust5"]["margins"]["fz+"]
    assert with_t5 > 1.5 * without
