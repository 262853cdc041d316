"""The regulated-difference objective's time constant comes from the robot description."""

import math

import pytest

from flexair.allocation.regulation import (
    MODE_DILUTION,
    RIGID_TIME_CONSTANT_S,
    lowest_mode_hz,
    null_time_constant_s,
)
from flexair.control import Controller, ControllerSettings
from flexair.description import load_robot, with_spring_scale


@pytest.mark.parametrize("robot", ["loop-link", "serial-link"])
def test_tau_puts_the_corner_a_decade_below_the_lowest_bending_mode(robot):
    description = load_robot(robot)
    mode = lowest_mode_hz(description)
    assert 0.3 < mode < 10.0  # the composite springs' first bending modes: about 1 Hz
    tau = null_time_constant_s(description)
    assert 1.0 / (2 * math.pi * tau) == pytest.approx(MODE_DILUTION * mode)


def test_a_softer_link_gets_a_longer_time_constant():
    description = load_robot("serial-link")
    softer = with_spring_scale(description, horizontal=0.25, vertical=0.25)
    assert null_time_constant_s(softer) == pytest.approx(2 * null_time_constant_s(description))


def test_a_measured_mode_overrides_the_estimate():
    description = load_robot("serial-link")
    assert null_time_constant_s(description, mode_hz=2.0) == pytest.approx(
        1 / (2 * math.pi * MODE_DILUTION * 2.0))
    with pytest.raises(ValueError, match="positive"):
        null_time_constant_s(description, mode_hz=0.0)


def test_a_robot_without_flexible_links_follows_minimum_thrust_quickly():
    from dataclasses import replace

    description = load_robot("serial-link")
    rigid = replace(description, links=tuple(
        link for link in description.links if link not in description.flexible_links))
    assert lowest_mode_hz(rigid) is None
    assert null_time_constant_s(rigid) == RIGID_TIME_CONSTANT_S


def test_the_controller_defaults_to_regulated_difference_with_the_model_tau():
    description = load_robot("loop-link")
    assert ControllerSettings().objective == "regulated-difference"
    assert description.control.objective == "regulated-difference"
    controller = Controller(description)
    tau = null_time_constant_s(description)
    assert controller.allocator.reference_gain == pytest.approx(1 - math.exp(-1 / (200 * tau)))
    chosen = Controller(description, ControllerSettings.from_description(
        description, null_time_constant_s=0.5))
    assert chosen.allocator.reference_gain == pytest.approx(1 - math.exp(-1 / (200 * 0.5)))
