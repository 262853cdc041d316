"""The vibration animation's window: the few seconds around the largest oscillation."""

import numpy as np
import pytest

from flexair.viz.vibration import largest_oscillation_window


def test_the_window_is_centred_on_the_largest_oscillation():
    t = np.arange(0, 30, 0.005)
    envelope = np.exp(-((t - 21.0) ** 2) / 4.0)
    x = 5.0 + envelope * np.sin(2 * np.pi * 3.0 * t)
    t0, t1 = largest_oscillation_window(t, x, (10.0, 30.0), length_s=4.0)
    assert t1 - t0 == pytest.approx(4.0)
    assert t0 < 21.0 < t1


def test_the_window_stays_inside_the_analysis_window():
    t = np.arange(0, 30, 0.005)
    x = np.where(t > 29.0, np.sin(2 * np.pi * 3.0 * t), 0.0)
    t0, t1 = largest_oscillation_window(t, x, (10.0, 30.0), length_s=4.0)
    assert t0 >= 10.0 and t1 <= 30.0 + 1e-9


def test_the_arms_are_side_by_side_in_a_gif_at_the_clip_rate(tmp_path):
    from PIL import Image

    from flexair.viz.vibration import _gif_frames, _save_gif

    rng = np.random.default_rng(0)
    n, width, height = 6, 64, 48
    arms = [np.full((n, height, width, 3), 40, dtype=np.uint8),
            np.full((n, height, width, 3), 200, dtype=np.uint8)]
    arms[1][:, :8, :8] = rng.integers(0, 255, (n, 8, 8, 3), dtype=np.uint8)
    frames = _gif_frames(arms, [["a", "b"]] * n, width)
    path = tmp_path / "clip.gif"
    _save_gif(frames, path, fps=25.0)
    with Image.open(path) as gif:
        assert gif.n_frames == n and gif.size == (2 * width, height)
        assert gif.info["duration"] == 40
        picture = np.asarray(gif.convert("RGB"))
    # each arm's own picture in its half (the labels drawn on top of its corner)
    assert np.all(picture[-10:, 10:width - 10] == 40)
    assert np.all(picture[-10:, width + 10:-10] == 200)


def test_one_render_job_holds_every_arm_with_its_own_camera(tmp_path):
    from flexair.description import load_robot
    from flexair.sim.builder import SimSettings, build_model
    from flexair.sim.physics import PhysicsOptions
    from flexair.viz.vibration import _render_job

    description = load_robot("serial-link")
    model = build_model(description, (), PhysicsOptions(),
                        SimSettings.from_description(description), None).model
    qpos = np.tile(model.qpos0, (3, 1))
    clip = {"qpos": qpos, "thrust_cmd": np.ones((3, 2)), "thrusters": ["thrust5", "nowhere"]}
    job = _render_job(description, [clip, clip], 64, 48, 0, tmp_path / "model.mjb")
    assert job["qpos"].shape == (6, model.nq)
    assert job["azimuth"].shape == (6,) and job["lookat"].shape == (6, 3)
    assert job["thrust"].shape[0] == 6 and job["samples"] == 0
    assert (tmp_path / "model.mjb").is_file()
