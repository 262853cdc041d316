"""The wrench margins: exact zonotope geometry, equal to the linear programmes (HiGHS) it replaced
(still its fallback for very large robots), and thrust5 on the flexible link expands the wrench
space (the paper's claim)."""

import subprocess
import sys

import numpy as np
import pytest

from flexair.description import load_robot
from flexair.description.generate import generate_robot
from flexair.model import ModelState, RobotModel
from flexair.model.report import model_summary
from flexair.model.thrust import WRENCH_ROWS
from flexair.model.wrench_lp import lp_margins
from flexair.model.wrench_space import hover_wrench, wrench_margins

BUILT_IN = ("loop-link", "serial-link", "tail-link", "serial-link-tilted", "fixed-tail")
# HiGHS's own answers wander by ~5e-10 N around an exact zero (e.g. -4e-11 for a margin >= 0)
AGREEMENT = 2e-9


def assert_agrees_with_highs(Q, lower, upper, rows, wrench) -> bool:
    """The margins equal HiGHS's (relative to 1 N or N m); returns whether hover is feasible."""
    reference = lp_margins(Q[list(rows)], lower, upper, wrench[list(rows)], rows)
    margins = wrench_margins(Q, lower, upper, rows, wrench)
    assert margins.hover_feasible == (reference is not None)
    if reference is None:
        assert all(value is None for value in margins.margins.values())
        return False
    for (row, sign), expected in reference.items():
        got = margins.margins[f"{WRENCH_ROWS[row]}{'+' if sign > 0 else '-'}"]
        assert got >= 0.0
        assert got == pytest.approx(expected, rel=AGREEMENT, abs=AGREEMENT)
    return True


def test_margins_of_a_single_rotor_are_its_thrust_headroom():
    Q = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    margins = wrench_margins(Q, np.array([0.0]), np.array([20.0]), (2,), hover_wrench(1.0, 9.81))
    assert margins.margins["fz+"] == pytest.approx(20.0 - 9.81)
    assert margins.margins["fz-"] == pytest.approx(9.81)


def test_hover_beyond_the_bounds_is_reported_infeasible():
    Q = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    margins = wrench_margins(Q, np.array([0.0]), np.array([5.0]), (2,), hover_wrench(1.0, 9.81))
    assert not margins.hover_feasible
    assert margins.margins == {"fz+": None, "fz-": None}


def test_a_wrench_row_no_thruster_reaches_has_zero_margins_and_needs_zero_hover():
    """Rank-deficient Q: the roll row is zero, so roll torque can neither be made nor asked."""
    Q = np.zeros((6, 2))
    Q[2] = 1.0
    Q[4] = (0.2, -0.2)
    rows = (2, 3, 4)
    lower, upper = np.zeros(2), np.full(2, 10.0)
    margins = wrench_margins(Q, lower, upper, rows, hover_wrench(1.0, 9.81))
    assert margins.margins["tx+"] == margins.margins["tx-"] == 0.0
    assert margins.margins["fz+"] == pytest.approx(20.0 - 9.81)
    rolled = hover_wrench(1.0, 9.81) + np.array([0, 0, 0, 0.1, 0, 0])
    assert not wrench_margins(Q, lower, upper, rows, rolled).hover_feasible


@pytest.mark.parametrize("name", BUILT_IN)
def test_the_built_in_robots_margins_equal_highs(name):
    description = load_robot(name)
    model = RobotModel(description)
    state = ModelState(model).update(description.initial_joint_angles())
    layout = model.layout
    hover = hover_wrench(model.total_mass_kg)
    args = (state.Q, layout.lower_n, layout.upper_n, model.controllable_rows)
    assert assert_agrees_with_highs(*args, hover)
    assert not assert_agrees_with_highs(*args, 4.0 * hover)  # beyond every robot's thrust
    for tracked in description.tracked_thrusters:
        keep = np.ones(layout.n_columns, dtype=bool)
        keep[list(layout.columns_of(tracked))] = False
        assert_agrees_with_highs(state.Q[:, keep], layout.lower_n[keep], layout.upper_n[keep],
                                 model.controllable_rows, hover)


def test_fifty_generated_robots_margins_equal_highs_at_hover_beyond_it_and_on_the_boundary():
    rng = np.random.default_rng(13)
    feasible = infeasible = 0
    for seed in range(50):
        description = generate_robot(seed).description
        model = RobotModel(description)
        state = ModelState(model).update(description.initial_joint_angles())
        layout = model.layout
        lower, upper = layout.lower_n, layout.upper_n
        args = (state.Q, lower, upper, model.controllable_rows)
        hover = hover_wrench(model.total_mass_kg)
        # thrusts with several at a bound make a wrench on the boundary: zero margins
        thrusts = rng.uniform(lower - 0.5 * (upper - lower), upper + 0.5 * (upper - lower))
        for wrench in (hover, 2.5 * hover, state.Q @ np.clip(thrusts, lower, upper)):
            ok = assert_agrees_with_highs(*args, wrench)
            feasible += ok
            infeasible += not ok
    assert feasible > 50 and infeasible > 10  # both branches were exercised


@pytest.mark.parametrize("kind", ["zero row", "dependent rows", "parallel columns", "zero range"])
def test_degenerate_thrust_maps_margins_equal_highs(kind):
    rng = np.random.default_rng(len(kind))
    for _ in range(25):
        columns = int(rng.integers(2, 12))
        Q = rng.normal(size=(6, columns))
        rows = tuple(sorted(int(r) for r in rng.choice(6, int(rng.integers(2, 7)), replace=False)))
        lower = rng.uniform(-2.0, 0.0, columns)
        upper = lower + rng.uniform(0.0, 4.0, columns)
        if kind == "zero row":
            Q[rows[0]] = 0.0
        elif kind == "dependent rows":
            Q[rows[1]] = 2.0 * Q[rows[0]]
        elif kind == "parallel columns":
            Q[:, 1] = -3.0 * Q[:, 0]
        else:
            upper[0] = lower[0]
        thrusts = np.clip(rng.uniform(lower - 0.3 * (upper - lower), upper + 0.3 * (upper - lower)),
                          lower, upper)
        for scale in (1.0, rng.uniform(0.5, 2.0)):
            assert_agrees_with_highs(Q, lower, upper, rows, scale * (Q @ thrusts))


def test_a_robot_too_large_for_the_facet_count_gets_the_linear_programmes():
    """80 columns in 6 rows: C(80, 5) = 24 million facet candidates, past MAX_FACET_CANDIDATES;
    the margins come from HiGHS instead, with the same meaning."""
    Q = np.random.default_rng(0).normal(size=(6, 80))
    rows = tuple(range(6))
    margins = wrench_margins(Q, np.zeros(80), np.ones(80), rows, Q @ np.full(80, 0.5))
    assert margins.hover_feasible
    assert all(value > 0 for value in margins.margins.values())
    beyond = wrench_margins(Q, np.zeros(80), np.ones(80), rows, Q @ np.full(80, 5.0))
    assert not beyond.hover_feasible


def test_the_model_command_does_not_import_an_lp_solver():
    """Start-up (issue 13): scipy.optimize alone costs more than the 2x budget of flexair model."""
    code = ("import sys; from flexair.cli import main; main(['model', 'loop-link', '--json']); "
            "print('scipy.optimize' in sys.modules)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.splitlines()[-1] == "False"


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
