"""The force-controlled (admittance) press: it holds its force, and the wrench space's margin
left while in contact is reported."""

import pytest

from flexair.experiments.manipulation.flight import Press
from flexair.experiments.manipulation.painting import PRESS_BAND, _run_painting


@pytest.fixture(scope="module")
def pressed():
    return _run_painting(quick=True, friction=0.3, seed=0)["measurements"]


def test_press_holds_its_force_within_the_band(pressed):
    target = pressed["press_force_target_n"]
    assert 5.0 < target < pressed["hover_margin_press_direction_n"]
    assert pressed["press_force_in_band_fraction"] >= 0.8  # within +-25 % of the target
    assert pressed["press_force_median_n"] == pytest.approx(target, rel=PRESS_BAND)
    assert pressed["robot_status"] == "ok" and pressed["contact_fraction_press"] > 0.9


def test_press_reports_the_margin_left_in_contact(pressed):
    left = pressed["margin_press_direction_min_in_contact_n"]
    # pressing uses part of the force margin, and the margin is what the wrench space leaves
    assert 0.0 < left < pressed["hover_margin_press_direction_n"] - 0.5 * pressed[
        "press_force_target_n"]
    assert pressed["margin_min_torque_in_contact_n_m"] > 0.0


def test_press_settings_are_checked():
    with pytest.raises(ValueError):
        Press(1.0, 0.5, (1.0, 0.0, 0.0), 10.0, "wall")
    with pytest.raises(ValueError):
        Press(1.0, 2.0, (1.0, 1.0, 0.0), 10.0, "wall")
