"""The shape check: a flight counts only in the shape it was commanded to fly."""

import numpy as np
import pytest

from flexair.description import load_robot
from flexair.experiments.definitions import EXPERIMENTS
from flexair.experiments.execute import run_arm
from flexair.experiments.shape import JOINT_TOLERANCE_RAD, check_shape
from flexair.experiments.vibration_summary import summarise_rows

MORPH = np.array([1.5, 1.3, 1.5])


def _log(measured: np.ndarray, target: np.ndarray, n: int = 200) -> dict:
    return {"t": np.arange(n) * 0.005,
            "joints_measured": np.tile(measured, (n, 1)),
            "joints_target": np.tile(target, (n, 1)),
            "bend_true": np.zeros((n, 0)), "bend_target": np.zeros((n, 0))}


META = {"rigid_joints": ["q1", "q2", "q3"], "tendon_links": []}


def test_joints_at_their_targets_reach_the_shape_and_its_chord():
    check = check_shape(load_robot("loop-link"), _log(MORPH, MORPH), META, (0.0, 1.0))
    assert check.reached and check.reason == ""
    # the morph pulls the flexible section's ends together: a strongly deformed section
    assert check.chord_m == pytest.approx(check.chord_target_m, abs=1e-9)
    assert check.chord_target_m < 0.5 * check.chord_hover_m


def test_a_back_driven_joint_is_not_the_commanded_shape():
    # the former 6 N m servos: q2 pushed from 1.3 to 0.67 rad by the flexible section
    check = check_shape(load_robot("loop-link"), _log(np.array([1.485, 0.669, 1.486]), MORPH),
                        META, (0.0, 1.0))
    assert not check.reached
    assert "q2" in check.reason and check.joint_error_max_rad["q2"] > JOINT_TOLERANCE_RAD
    assert check.chord_m > check.chord_target_m + 0.2  # close to the hover chord


def test_an_experiment_with_a_run_off_its_shape_is_invalid_not_unreproduced():
    experiment = EXPERIMENTS["loop-objective"]
    runs = []
    for arm in experiment.arms:
        reached = arm.role != "baseline"
        runs.append({"arm": arm.label, "role": arm.role, "seed": 0, "status": "ok",
                     "reason": "", "signals": {}, "diagnostics": {},
                     "shape": {"reached": reached,
                               "reason": "" if reached else "q2 off its target"}})
    summary = summarise_rows(experiment, runs, first_seed=0)
    assert summary.verdict == "invalid"
    assert "q2 off its target" in summary.verdict_explanation


@pytest.mark.slow
def test_the_loop_link_servos_hold_the_papers_morph_in_flight():
    experiment = EXPERIMENTS["loop-objective"]
    result = run_arm(experiment, experiment.arms[0], seed=0, duration_s=18.0, out_dir=None)
    assert result["status"] == "ok"
    assert result["shape"]["reached"], result["shape"]["reason"]
    assert result["shape"]["chord_m"] < 0.4  # hover: 0.76 m
