"""URDF export: an independent parser (yourdfpy) sees flexair's mass, joints and kinematics."""

import io

import numpy as np
import pytest

from flexair.io import urdf as urdf_module
from flexair.io.urdf import urdf_text
from flexair.model import ModelState, RobotModel

yourdfpy = pytest.importorskip("yourdfpy")

ROBOTS = ["loop_description", "serial_description"]


def _parse(text: str):
    return yourdfpy.URDF.load(io.StringIO(text), build_scene_graph=True, load_meshes=False)


@pytest.mark.parametrize("fixture", ROBOTS)
def test_mass_and_joints_match_flexair(fixture, request):
    description = request.getfixturevalue(fixture)
    model = RobotModel(description)
    robot = _parse(urdf_text(description, model))
    mass = sum(link.inertial.mass for link in robot.robot.links if link.inertial is not None)
    assert mass == pytest.approx(model.total_mass_kg, rel=1e-12)
    assert len(robot.actuated_joint_names) == len(model.joint_names)
    assert list(robot.actuated_joint_names) == list(model.joint_names)
    assert robot.base_link == description.base_link


@pytest.mark.parametrize("fixture", ROBOTS)
def test_forward_kinematics_match_the_controller_model(fixture, request):
    """Every body's pose from the URDF equals flexair's at the hover shape (loop closed)."""
    description = request.getfixturevalue(fixture)
    model = RobotModel(description)
    state = ModelState(model).update(description.initial_joint_angles())
    robot = _parse(urdf_text(description, model))
    robot.update_cfg(dict(zip(model.joint_names, state.q, strict=True)))
    for index, body in enumerate(model.kinematics.bodies):
        transform = robot.get_transform(body.name, robot.base_link)
        np.testing.assert_allclose(transform[:3, 3], state.poses.origin[index], atol=1e-12)
        np.testing.assert_allclose(transform[:3, :3], state.poses.rotation[index], atol=1e-12)


def test_loop_closure_is_stated_where_urdf_cannot_express_it(loop_description,
                                                             serial_description):
    text = urdf_text(loop_description)
    assert "LOOP CLOSURE NOT EXPRESSED" in text and "'flex2'" in text
    assert "LOOP CLOSURE" not in urdf_text(serial_description)
    assert "loop closure" in urdf_module.__doc__.lower()
    assert "stiffness" in text  # the virtual joints' EI/l, as comments


def test_export_command_from_a_robot_and_from_a_run(tmp_path, hover_run, capsys, cli):
    assert cli(["export", "serial-link", "--urdf", str(tmp_path / "serial.urdf")]) == 0
    assert cli(["export", str(hover_run), "--urdf", str(tmp_path / "run.urdf")]) == 0
    assert "loop closure" in capsys.readouterr().out
    assert _parse((tmp_path / "serial.urdf").read_text()).robot.name == "serial-link"
    assert _parse((tmp_path / "run.urdf").read_text()).robot.name == "loop-link"
    assert cli(["export", "serial-link"]) == 2  # nothing asked
    assert cli(["export", "serial-link", "--mcap", str(tmp_path / "x.mcap")]) == 2  # no run
