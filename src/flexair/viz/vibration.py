"""Animations people can see a vibration in: a few seconds at the flight's own pace.

A 3 Hz oscillation needs at least ~25 frames per second to be seen, and a link's twist needs a
camera close to the link. So, per experiment: the simulator's exact state (qpos, kept at
``FPS`` over the analysis window by ``save_qpos_window``) of both arms, over the same
``CLIP_S`` seconds around the baseline's largest oscillation (``largest_oscillation_window``),
side by side, each camera aimed at the first tracked thruster from the side of its link
(perpendicular to the link's axis, slightly above), with the thrust arrows (the tracked ones in
green) scaled by the command.
Rendered by MuJoCo's offscreen renderer in a child process (``flexair.viz.mujoco_render``).
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexair.description import Description
from flexair.errors import FlexairError
from flexair.log import FlightLog
from flexair.viz.scene import THRUST_SCALE_M_PER_N

FPS = 25.0
CLIP_S = 4.0
QPOS_FILE = "vibration-qpos.npz"
CAMERA_DISTANCE_M = 0.7  # frames the tracked thruster's unit and ~0.5 m link, not the robot
CAMERA_ELEVATION_DEG = -20.0


@dataclass(frozen=True)
class VibrationAnimation:
    path: Path
    still: Path
    window_s: tuple[float, float]
    fps: float
    frames: int
    size_px: tuple[int, int]  # of the side-by-side picture
    renderer: str


def save_qpos_window(log: FlightLog, window: tuple[float, float], directory: str | Path
                     ) -> Path | None:
    """Keep the logged qpos (and thrust commands) at ``FPS`` over ``window`` in ``directory``;
    None when the log has no qpos. The log itself is then saved without its qpos (size)."""
    arrays = log.arrays()
    t = arrays.get("t", np.zeros(0))
    qpos = arrays.get("qpos")
    if qpos is None or qpos.ndim != 2 or len(qpos) != len(t) or not len(t):
        return None
    rate = float(log.meta.get("control_rate_hz") or 1.0 / np.median(np.diff(t)))
    stride = max(1, int(round(rate / FPS)))
    inside = np.flatnonzero((t >= window[0]) & (t < window[1]))[::stride]
    path = Path(directory) / QPOS_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, t=t[inside], qpos=qpos[inside].astype(np.float32),
                        thrust_cmd=arrays["thrust_cmd"][inside].astype(np.float32),
                        thrusters=np.array(log.meta.get("thrusters") or []),
                        fps=np.array(rate / stride))
    return path


def largest_oscillation_window(t: np.ndarray, signal: np.ndarray, window: tuple[float, float],
                               length_s: float = CLIP_S) -> tuple[float, float]:
    """The ``length_s`` seconds inside ``window`` where ``signal``'s oscillation (its moving
    RMS about the moving mean, 1 s long) is largest."""
    inside = (t >= window[0]) & (t < window[1])
    if inside.sum() < 4:
        raise FlexairError("no samples in the window to find an oscillation in")
    tt, x = t[inside], signal[inside]
    rate = 1.0 / float(np.median(np.diff(tt)))
    n = max(2, int(round(rate)))
    kernel = np.ones(n)
    count = np.convolve(np.ones_like(x), kernel, mode="same")  # fewer samples at the ends
    x = x - np.mean(x)
    mean = np.convolve(x, kernel, mode="same") / count
    power = np.convolve((x - mean) ** 2, kernel, mode="same") / count
    centre = float(tt[int(np.argmax(power))])
    start = min(max(centre - length_s / 2, float(tt[0])), float(tt[-1]) - length_s)
    start = max(start, float(tt[0]))
    return (start, start + length_s)


def _clip(path: Path, window: tuple[float, float]) -> dict:
    with np.load(path) as data:
        t = data["t"]
        keep = (t >= window[0] - 1e-9) & (t < window[1])
        return {"t": t[keep], "qpos": data["qpos"][keep].astype(float),
                "thrust_cmd": data["thrust_cmd"][keep].astype(float),
                "thrusters": [str(n) for n in data["thrusters"]], "fps": float(data["fps"])}


def _camera_job(description: Description, clip: dict, width: int, height: int,
                model_path: Path) -> dict:
    """A render job whose camera sits beside the first tracked thruster's link (the paper's
    thrust5), aimed at it."""
    import mujoco

    from flexair.sim.builder import SimSettings, build_model
    from flexair.sim.physics import PhysicsOptions

    built = build_model(description, (), PhysicsOptions(), SimSettings.from_description(
        description), None)
    model = built.model
    if clip["qpos"].shape[1] != model.nq:
        raise FlexairError("the kept qpos does not match this robot's simulator model")
    mujoco.mj_saveModel(model, str(model_path), None)
    data = mujoco.MjData(model)
    site = int(built.thruster_site[built.tracked[0] if built.tracked else 0])
    positions, axes = [], []
    for qpos in clip["qpos"]:
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        positions.append(data.site_xpos[site].copy())
        axes.append(data.site_xmat[site].reshape(3, 3)[:, 0].copy())
    lookat = np.mean(positions, axis=0)
    link_axis = np.mean(axes, axis=0)
    azimuth = float(np.degrees(np.arctan2(link_axis[0], -link_axis[1])))
    logged = clip["thrusters"]
    thrust = np.array([[row[logged.index(n)] if n in logged else 0.0 for n in built.thrusters]
                       for row in clip["thrust_cmd"]])
    return {
        "model_path": str(model_path),
        "qpos": clip["qpos"],
        "lookat": np.tile(lookat, (len(clip["qpos"]), 1)),
        "thrust": thrust,
        "site_ids": np.asarray(built.thruster_site, dtype=int),
        "tracked_indices": [int(i) for i in built.tracked],
        "thrust_scale": THRUST_SCALE_M_PER_N,
        "distance": CAMERA_DISTANCE_M,
        "azimuth": azimuth,
        "elevation": CAMERA_ELEVATION_DEG,
        "width": width,
        "height": height,
    }


def render_vibration(description: Description, arms: list[tuple[str, Path]],
                     window: tuple[float, float], out: str | Path, *, width: int = 560,
                     height: int = 420, title: str = "") -> VibrationAnimation:
    """Render each arm's kept qpos over ``window`` side by side into ``out`` (.gif) and one
    still PNG beside it (the frame where the first arm's tracked-thruster
    command is furthest from its mean)."""
    from matplotlib.animation import PillowWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from flexair.viz.mujoco_render import run_render_job

    out = Path(out)
    if out.suffix.lower() != ".gif":
        raise FlexairError(f"{out}: the vibration animation is written as a .gif")
    clips = [(label, _clip(path, window)) for label, path in arms]
    n = min(len(c["t"]) for _, c in clips)
    if n < 2:
        raise FlexairError("fewer than two kept frames in the window")
    images, renderer = [], ""
    with tempfile.TemporaryDirectory(prefix="flexair-vibration-") as tmp:
        for k, (_, clip) in enumerate(clips):
            folder = Path(tmp) / f"arm{k}"
            folder.mkdir()
            job = _camera_job(description, {**clip, "qpos": clip["qpos"][:n],
                                            "thrust_cmd": clip["thrust_cmd"][:n]},
                              width, height, folder / "model.mjb")
            frames, renderer = run_render_job(job, folder)
            images.append(frames)
    fps = clips[0][1]["fps"]
    dpi = 80.0
    figure = Figure(figsize=(len(clips) * width / dpi, height / dpi), dpi=dpi)
    FigureCanvasAgg(figure)
    shown, labels = [], []
    for k in range(len(clips)):
        axes = figure.add_axes((k / len(clips), 0.0, 1.0 / len(clips), 1.0))
        axes.set_axis_off()
        shown.append(axes.imshow(images[k][0], interpolation="nearest"))
        labels.append(figure.text(k / len(clips) + 0.01, 0.97, "", fontsize=10,
                                  family="monospace", va="top", color="white"))
    times = clips[0][1]["t"][:n]

    def draw(i: int) -> None:
        for k, (label, _) in enumerate(clips):
            shown[k].set_data(images[k][i])
            labels[k].set_text(f"{title} {label}\nt = {times[i]:6.2f} s")

    out.parent.mkdir(parents=True, exist_ok=True)
    writer = PillowWriter(fps=fps)
    with writer.saving(figure, str(out), dpi=dpi):
        for i in range(n):
            draw(i)
            writer.grab_frame()
    lam = clips[0][1]["thrust_cmd"][:n]
    tracked = next(iter(description.tracked_thrusters), None)
    names = clips[0][1]["thrusters"]
    series = lam[:, names.index(tracked)] if tracked in names else lam[:, 0]
    draw(int(np.argmax(np.abs(series - np.mean(series)))))
    still = out.with_suffix(".png")
    figure.savefig(still, dpi=dpi)
    return VibrationAnimation(out, still, (float(times[0]), float(times[-1])), fps, n,
                              (len(clips) * width, height), f"mujoco ({renderer})")
