"""Both robots hover and follow a position step under the controller, on a rigid-body plant."""

import numpy as np
import pytest

from flexair.control import Controller, ControllerSettings, Setpoint
from flexair.description import load_robot

from .rigid_body import RigidBodyPlant


def fly(robot: str, objective: str, seconds: float = 6.0, step_m=(0.3, -0.2, 0.5)):
    description = load_robot(robot)
    controller = Controller(
        description, ControllerSettings.from_description(description, objective=objective)
    )
    joints = description.initial_joint_angles()
    controller.update_model(joints)
    plant = RigidBodyPlant(controller.state)
    plant.cog = np.array([0.0, 0.0, 1.0])
    setpoint = Setpoint(position_m=np.array([0.0, 0.0, 1.0]))
    first = controller.step(0.0, plant.estimate(), joints, setpoint)
    plant.lam = first.lambda_full.copy()  # start in trimmed hover, motors spun up
    controller.reset()
    log = []
    for k in range(int(seconds * 1000)):
        t = k / 1000
        if t >= 1.0:
            setpoint.position_m = np.array([0.0, 0.0, 1.0]) + step_m
        if k % 5 == 0:
            command = controller.step(t, plant.estimate(), joints, setpoint)
            assert np.all(np.isfinite(command.thrust_n))
            log.append((t, plant.cog.copy(), command))
        plant.step(command.thrust_n, command.gimbal_rad)
    return log, setpoint


@pytest.mark.parametrize("robot", ["loop-link", "serial-link"])
@pytest.mark.parametrize("objective", ["thrust", "thrust-difference", "regulated-difference"])
def test_hover_and_position_step(robot, objective):
    log, setpoint = fly(robot, objective, seconds=8.0 if robot == "serial-link" else 6.0)
    hover = [cog for t, cog, _ in log if t < 1.0]
    assert np.max(np.abs(np.array(hover) - [0, 0, 1.0])) < 0.02  # holds the point
    final = log[-1][1]
    assert np.linalg.norm(final - setpoint.position_m) < 0.05  # reached the step
    for _, _, command in log:
        layout_ok = np.all(command.thrust_n >= -1e-9)
        assert layout_ok


def test_q_is_rebuilt_at_the_low_rate_only():
    description = load_robot("loop-link")
    controller = Controller(description, ControllerSettings.from_description(description))
    joints = description.initial_joint_angles()
    plant_log = fly("loop-link", "thrust-difference", seconds=1.0)[0]
    assert plant_log  # the flight ran
    from flexair.control import StateEstimate

    estimate = StateEstimate(np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3))
    updates = [
        controller.step(k * 0.005, estimate, joints, Setpoint(np.zeros(3))).q_updated
        for k in range(200)
    ]
    assert sum(updates) == 20  # 200 Hz control, 20 Hz Q: every 10th cycle
    every = Controller(
        description, ControllerSettings.from_description(description, q_rate_hz=None)
    )
    updates = [
        every.step(k * 0.005, estimate, joints, Setpoint(np.zeros(3))).q_updated for k in range(50)
    ]
    assert all(updates)


def test_a_frozen_q_is_never_rebuilt_after_its_freeze_time():
    # the mechanism arm that cuts every path from the measured configuration into Q
    from flexair.control import StateEstimate

    description = load_robot("loop-link")
    controller = Controller(description, ControllerSettings.from_description(
        description, q_frozen_after_s=0.25))
    joints = description.initial_joint_angles()
    estimate = StateEstimate(np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3))
    updates = [(k * 0.005, controller.step(k * 0.005, estimate, joints,
                                           Setpoint(np.zeros(3))).q_updated)
               for k in range(200)]
    assert sum(u for t, u in updates if t < 0.25) == 5  # 20 Hz until the freeze
    assert not any(u for t, u in updates if t >= 0.25)


def test_a_nan_estimate_holds_the_last_command_within_bounds():
    description = load_robot("loop-link")
    controller = Controller(description)
    joints = description.initial_joint_angles()
    from flexair.control import StateEstimate

    good = StateEstimate(np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3))
    first = controller.step(0.0, good, joints, Setpoint(np.zeros(3)))
    bad = StateEstimate(np.array([np.nan, 0, 0]), np.eye(3), np.zeros(3), np.zeros(3))
    held = controller.step(0.005, bad, joints, Setpoint(np.zeros(3)))
    assert not held.estimate_ok
    np.testing.assert_array_equal(held.thrust_n, first.thrust_n)
