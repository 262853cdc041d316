"""The divergence flags on short seeded flights (docs/divergence-flags.md): silent on a calm
hover, the null-space flag well before the paper's objective tips the tail-link over, the
oscillation flag on a hover whose tracked thruster oscillates."""

import numpy as np
import pytest

from flexair.control import ControllerSettings
from flexair.control.divergence import (
    FLOOR_SHARE,
    GRAVITY,
    NULLSPACE_GROWING,
    OSCILLATION,
    PINNED,
)
from flexair.description import load_robot
from flexair.model import RobotModel
from flexair.sim.runner import RunSettings, run
from flexair.sim.scenario import Scenario, builtin_scenarios

LEAD_S = 2.0  # the protocol's lead time of the null-space flag before the failure


def _fly(robot: str, objective: str, scenario: Scenario, notched: bool = True):
    description = load_robot(robot)
    # notched=False: the robot as it was in issue 14, without its structural notch
    notch = {} if notched else {"structural_notch_hz": ()}
    settings = RunSettings(ControllerSettings.from_description(description, objective=objective,
                                                               **notch), seed=0)
    result = run(description, scenario, settings)
    return result, result.log.array("t"), result.log.array("divergence").astype(int)


def test_a_calm_hover_raises_no_flag():
    scenario = builtin_scenarios("loop-link")["hover"].with_duration(8.0)
    result, _, flags = _fly("loop-link", "regulated-difference", scenario)
    assert result.status == "ok"
    assert not (flags & (NULLSPACE_GROWING | PINNED)).any()
    assert np.mean((flags & OSCILLATION) > 0) < 0.01


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_the_null_space_flag_rises_well_before_thrust_difference_tips_the_tail_link_over():
    """On the tail-link without its structural notch (issue 14's robot): the limit cycle
    drives the paper's objective's null-space drift (with the notch it does not drift)."""
    scenario = Scenario("air-hover", "hover from the air", 20.0, start_on_ground=False,
                        settle_time_s=2.0)
    result, t, flags = _fly("tail-link", "thrust-difference", scenario, notched=False)
    assert result.status == "failed"  # the drift of issue 14: it does tip over
    raised = np.flatnonzero(flags & NULLSPACE_GROWING)
    assert raised.size
    assert t[-1] - t[raised[0]] >= LEAD_S
    # the log carries the distance the flag judges: above its floor where the flag rises,
    # and far larger than in the first seconds
    drift = result.log.array("drift_n")
    description = load_robot("tail-link")
    share = RobotModel(description).total_mass_kg * GRAVITY / len(description.thrusters)
    assert drift[raised[0]] > FLOOR_SHARE * share
    assert drift[raised[0]] > 10 * np.max(drift[t < 3.0])
    # and the default objective holds the same flight without the flag
    held, _, calm = _fly("tail-link", "regulated-difference", scenario.with_duration(12.0),
                         notched=False)
    assert held.status == "ok"
    assert not (calm & NULLSPACE_GROWING).any()


def test_an_oscillating_tracked_thruster_is_flagged():
    """The serial-link's hover: lambda5 oscillates at ~2 Hz by ~1.5 N (the bench's ground truth)."""
    scenario = Scenario("air-hover", "hover from the air", 8.0, start_on_ground=False,
                        settle_time_s=2.0)
    result, t, flags = _fly("serial-link", "thrust", scenario)
    assert result.status == "ok"
    assert np.mean((flags[t >= 4.0] & OSCILLATION) > 0) > 0.5
