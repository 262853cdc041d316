"""Animations are produced headless, with the asked frame count and size, by either renderer."""

import numpy as np
import pytest
from PIL import Image

from flexair.errors import FlexairError
from flexair.log import FlightLog
from flexair.viz import animate as animate_module
from flexair.viz.animate import animate_flight, still_positions
from flexair.viz.mujoco_render import RendererUnavailable
from flexair.viz.scene import SceneBuilder, frame_indices

SIZE = (160, 120)


def _gif(path):
    with Image.open(path) as image:
        return image.n_frames, image.size


def test_matplotlib_renderer_writes_the_frames_and_stills(tmp_path, hover_run):
    log = FlightLog.load(hover_run)
    result = animate_flight(log, tmp_path / "hover.gif", renderer="matplotlib", max_frames=20,
                            width=SIZE[0], height=SIZE[1], stills=3)
    assert result.renderer == "matplotlib" and result.frames == 20
    assert _gif(result.path) == (20, SIZE)
    assert [p.name for p in result.stills] == [
        "hover_frame000.png", "hover_frame010.png", "hover_frame019.png"]
    for still in result.stills:
        with Image.open(still) as image:
            assert image.size == SIZE


def test_mujoco_renderer_when_offscreen_gl_works(tmp_path, hover_run):
    log = FlightLog.load(hover_run)
    try:
        result = animate_flight(log, tmp_path / "mj.gif", renderer="mujoco", max_frames=8,
                                width=SIZE[0], height=SIZE[1], stills=1)
    except RendererUnavailable as error:
        pytest.skip(f"no offscreen GL here: {error}")
    assert result.renderer.startswith("mujoco (")
    assert _gif(result.path) == (8, SIZE)
    with Image.open(result.stills[0]) as image:
        pixels = np.asarray(image.convert("RGB"), dtype=float)
    assert pixels.std() > 5.0  # not a blank frame


def test_auto_falls_back_to_matplotlib_and_says_why(tmp_path, synthetic_log, monkeypatch):
    import flexair.viz.mujoco_render as mujoco_render

    def unavailable(*args, **kwargs):
        raise RendererUnavailable("MuJoCo offscreen rendering unavailable (egl: no display)")

    monkeypatch.setattr(mujoco_render, "render_mujoco", unavailable)
    result = animate_flight(synthetic_log, tmp_path / "fallback.gif", max_frames=5,
                            width=SIZE[0], height=SIZE[1], stills=0)
    assert result.renderer == "matplotlib" and "fell back to matplotlib" in result.note
    assert _gif(result.path) == (5, SIZE) and result.stills == ()
    with pytest.raises(RendererUnavailable):
        animate_flight(synthetic_log, tmp_path / "forced.gif", renderer="mujoco", max_frames=2,
                       width=SIZE[0], height=SIZE[1])


def test_animate_command_on_an_mcap(tmp_path, synthetic_log, cli, capsys):
    from flexair.io.mcap_log import write_mcap

    path = write_mcap(synthetic_log, tmp_path / "flight.mcap")
    assert cli(["animate", str(path), "--max-frames", "4", "--size", "96", "72",
                "--renderer", "matplotlib", "--stills", "2"]) == 0
    out = capsys.readouterr().out
    assert "renderer matplotlib" in out
    assert _gif(tmp_path / "flight-animation.gif") == (4, (96, 72))
    assert cli(["animate", str(path), "--out", str(tmp_path / "a.avi")]) == 2


def test_mp4_needs_ffmpeg(tmp_path, synthetic_log, monkeypatch):
    monkeypatch.setattr(animate_module.shutil, "which", lambda name: None)
    with pytest.raises(FlexairError, match="ffmpeg"):
        animate_flight(synthetic_log, tmp_path / "a.mp4", renderer="matplotlib")


def test_scene_follows_the_log(loop_description, synthetic_log, hover_run):
    """Thrust vectors scale with the command, the modelled loop closes, the base pose is used."""
    scene = SceneBuilder(loop_description, synthetic_log)
    frame = scene.frame(10)
    five = list(frame.thruster_names).index("thrust5")
    assert frame.thrust_n[five] == pytest.approx(synthetic_log.arrays()["thrust_cmd"][10, 4])
    np.testing.assert_allclose(np.linalg.norm(frame.thruster_direction, axis=1), 1.0)
    links = {shape.name: shape.points for shape in frame.links}
    np.testing.assert_allclose(links["flex2"][-1], links["link1"][0], atol=1e-3)  # closed loop
    np.testing.assert_allclose(links["link1"][0], synthetic_log.arrays()["position_true"][10])
    real = SceneBuilder(loop_description, FlightLog.load(hover_run))
    assert len(real.frames(frame_indices(len(real), 5))) == 5
    assert list(frame_indices(100, 3)) == [0, 50, 99] and still_positions(10, 0) == []


def test_commanded_tendon_bend_is_drawn(serial_description):
    from flexair.io.synthetic import synthetic_flight

    log = synthetic_flight(serial_description, duration_s=1.0)
    log.meta["scenario"]["bend_moves"] = [{"t_s": 0.5, "link": "flex", "total_rad": 1.0}]
    scene = SceneBuilder(serial_description, log)
    before, after = scene.joint_angles(0), scene.joint_angles(150)
    assert "q4" not in before
    assert after["q4"] + after["q5"] == pytest.approx(1.0)
