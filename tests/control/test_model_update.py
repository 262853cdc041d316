"""The model update's schedules: inline (the simulation), and for real time the cycle's slack
(after the command) or a worker thread."""

import numpy as np
import pytest

from flexair.control import Controller, ControllerSettings, Setpoint, StateEstimate
from flexair.errors import FlexairError


def _estimate() -> StateEstimate:
    return StateEstimate(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(3), np.zeros(3))


def _angles(description, k: int) -> dict:
    angles = description.initial_joint_angles()
    angles["q1"] += 0.002 * k  # a slow morph, so every Q differs
    return angles


def _controller(description, schedule: str) -> Controller:
    return Controller(description, ControllerSettings.from_description(
        description, q_rate_hz=20.0, model_update=schedule))


def test_the_thread_schedule_hands_over_exactly_the_inline_model(loop_description):
    inline = _controller(loop_description, "inline")
    threaded = _controller(loop_description, "thread")
    setpoint = Setpoint(np.array([0.0, 0.0, 1.0]))
    try:
        for k in range(11):
            t = k * 0.005
            a = inline.step(t, _estimate(), _angles(loop_description, k), setpoint)
            b = threaded.step(t, _estimate(), _angles(loop_description, k), setpoint)
            if k == 0:  # nothing to fly with before the first Q: the first one is waited for
                assert a.q_updated and b.q_updated
                np.testing.assert_array_equal(a.thrust_n, b.thrust_n)
            elif k == 10:  # Q due: inline rebuilds now, the thread only starts computing
                assert a.q_updated and not b.q_updated
                threaded.updater.wait(timeout_s=5.0)
        # the next cycle takes the thread's update: the same numbers as inline computed
        b = threaded.step(11 * 0.005, _estimate(), _angles(loop_description, 11), setpoint)
        assert b.q_updated
        np.testing.assert_array_equal(threaded.allocator._q, inline.allocator._q)
        np.testing.assert_array_equal(threaded.mass.inertia_kg_m2, inline.mass.inertia_kg_m2)
        handover = threaded.updater.handovers[-1]
        assert handover.sample_time_s == pytest.approx(10 * 0.005)
        assert handover.handover_s >= handover.compute_s > 0
    finally:
        threaded.close()


def test_the_slack_schedule_installs_the_inline_model_after_the_command(loop_description):
    inline = _controller(loop_description, "inline")
    slack = _controller(loop_description, "slack")
    setpoint = Setpoint(np.array([0.0, 0.0, 1.0]))
    for k in range(11):
        t = k * 0.005
        a = inline.step(t, _estimate(), _angles(loop_description, k), setpoint)
        b = slack.step(t, _estimate(), _angles(loop_description, k), setpoint)
        if k == 0:  # the first Q is computed in the first step: nothing to fly with before it
            assert a.q_updated and b.q_updated
        else:  # Q due at cycle 10: inline rebuilds it now, slack after the command
            assert a.q_updated == (k == 10) and not b.q_updated
        if k < 10:  # the same Q so far, so the same commands
            np.testing.assert_array_equal(a.thrust_n, b.thrust_n)
        slack.after_command()
    # after cycle 10's command: the model inline computed in that cycle, from the same angles
    np.testing.assert_array_equal(slack.allocator._q, inline.allocator._q)
    np.testing.assert_array_equal(slack.mass.inertia_kg_m2, inline.mass.inertia_kg_m2)
    b = slack.step(11 * 0.005, _estimate(), _angles(loop_description, 11), setpoint)
    assert b.q_updated  # the first command flown with it says so
    handover = slack.updater.handovers[-1]
    assert handover.sample_time_s == pytest.approx(10 * 0.005)
    assert handover.handover_s >= handover.compute_s > 0


def test_a_slack_loop_that_never_gives_its_slack_still_gets_each_model(serial_description):
    controller = _controller(serial_description, "slack")
    setpoint = Setpoint(np.array([0.0, 0.0, 1.0]))
    updated = [controller.step(k * 0.005, _estimate(), _angles(serial_description, k),
                               setpoint).q_updated for k in range(22)]
    # asked for at cycles 0, 10, 20; the step after the asking one computes it
    assert [k for k, u in enumerate(updated) if u] == [0, 11, 21]


def test_a_busy_worker_accepts_no_second_update(serial_description):
    controller = _controller(serial_description, "thread")
    try:
        updater = controller.updater
        assert updater.submit(0.0, serial_description.initial_joint_angles())
        assert not updater.submit(0.05, serial_description.initial_joint_angles())
        assert updater.wait(timeout_s=5.0)
        update = updater.take()
        assert update.ok and update.sample_time_s == 0.0
        assert updater.take() is None and not updater.busy
    finally:
        controller.close()


def test_an_unknown_schedule_is_refused(serial_description):
    with pytest.raises(FlexairError, match="schedule"):
        _controller(serial_description, "later")


def test_on_the_slack_schedule_each_commands_diagnostics_are_written_in_its_slack(
        loop_description):
    # the null-space norm and the divergence monitor run in after_command on the inputs their
    # cycle captured: the command's values are those computed in step, a step catching up on a
    # missed after_command included
    from flexair.control.divergence import DivergenceMonitor

    slack = _controller(loop_description, "slack")
    reference = DivergenceMonitor(loop_description, slack.model.layout,
                                  slack.model.total_mass_kg, slack.settings.rate_hz,
                                  slack.structure, slack.allocator.objective)
    commands, expected, norms = [], [], []
    for k in range(400):
        far = 3.0 if 100 < k < 250 else 0.0  # far enough to pin thrusts at their bounds
        setpoint = Setpoint(np.array([far, 0.0, 1.0]))
        command = slack.step(k * 0.005, _estimate(), _angles(loop_description, k), setpoint)
        operator = slack.allocator.operator
        expected.append(reference.update(command.lambda_full, command.wrench,
                                         slack.allocator.least_thrust, operator))
        null = operator.null_projector.dot(command.lambda_full)
        norms.append(float(np.sqrt(null.dot(null))))
        commands.append(command)
        if k % 7:
            slack.after_command()
    slack.after_command()
    flags = [c.divergence for c in commands]
    assert flags == expected and any(flags)
    assert [c.nullspace_norm for c in commands] == norms
