"""flexair writes nothing outside the output folder it was given (MuJoCo's log file included)."""

import os

import mujoco
import numpy as np
import pytest

import flexair.sim.physics  # noqa: F401  (installs the warning handler)


def test_a_mujoco_warning_does_not_write_mujoco_log_txt(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>')
    data = mujoco.MjData(model)
    data.qvel[:] = np.nan  # MuJoCo warns about a bad state and resets it
    with pytest.warns(RuntimeWarning, match="MuJoCo"):
        mujoco.mj_step(model, data)
    assert os.listdir(tmp_path) == []
