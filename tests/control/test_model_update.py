"""The model update's two schedules: inline (the simulation) and a worker thread (real time)."""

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
