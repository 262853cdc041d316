"""The controller node on its own: one bounded command and one status per state."""

import numpy as np
import pytest

pytest.importorskip("zenoh")
pytest.importorskip("rosbags")

from flexair.control import ControllerSettings  # noqa: E402
from flexair.ros import messages as msg  # noqa: E402
from flexair.ros.node import ControllerNode  # noqa: E402
from flexair.ros.zenoh_link import open_session  # noqa: E402


def test_each_state_gives_a_bounded_command_and_a_status_even_a_nan_one(loop_description):
    session = open_session()  # no endpoints: nothing listens, nothing connects
    node = ControllerNode(loop_description, ControllerSettings.from_description(loop_description),
                          session)
    sent = []
    node._command_pub.put = lambda m: sent.append(("command", m))
    node._status_pub.put = lambda m: sent.append(("status", m))
    try:
        layout = node.controller.model.layout
        by_name = {t.name: t for t in loop_description.thrusters}
        low = np.array([by_name[n].thrust_min_n for n in layout.names])
        high = np.array([by_name[n].thrust_max_n for n in layout.names])
        for k in range(30):
            position = [np.nan, 0.0, 1.0] if k == 20 else [0.0, 0.0, 1.0]
            node._on_odometry(msg.odometry(0.005 * k, position, np.eye(3), np.zeros(3),
                                           np.zeros(3)), b"")
        assert node.error is None
        assert [kind for kind, _ in sent] == ["status", "command"] * 30
        for kind, m in sent:
            if kind == "command":
                thrust = np.asarray(m.effort)
                assert list(m.name) == list(layout.names)
                assert np.all(np.isfinite(thrust)) and np.all(np.isfinite(m.position))
                assert np.all(thrust >= low - 1e-9) and np.all(thrust <= high + 1e-9)
        t, status, values = msg.read_diagnostics(sent[2 * 20][1])
        assert t == pytest.approx(0.1) and status == "invalid-input"  # the NaN state: held
        assert values["estimate_ok"] == "0"
        assert node.timing.cycles == 30 and "compute_ms" in values
    finally:
        node.close()
        session.close()
