"""Animations people can see a vibration in: a few seconds at the flight's own pace.

A 3 Hz oscillation needs at least ~25 frames per second to be seen, and a link's twist needs a
camera close to the link. So, per experiment: the simulator's exact state (qpos, kept at
``FPS`` over the analysis window by ``save_qpos_window``) of both arms, over the same
``CLIP_S`` seconds around the baseline's largest oscillation (``largest_oscillation_window``),
side by side, each camera aimed at the first tracked thruster from the side of its link
(perpendicular to the link's axis, slightly above), with the thrust arrows (the tracked ones in
green) scaled by the command.
Rendered by MuJoCo's offscreen renderer in one child process for all arms (the simulator's model
built once; ``flexair.viz.mujoco_render``), composed and labelled with Pillow and written as a GIF
with one palette for the whole clip. ``flexair reproduce --quick`` renders the same frames at the
same size and rate without anti-aliasing (``QUICK_SAMPLES``); the full run with MuJoCo's default.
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
FULL_SAMPLES = 4  # multisample anti-aliasing of the offscreen buffer (MuJoCo's default)
QUICK_SAMPLES = 0  # --quick: none, ~3x cheaper per frame on a software (llvmpipe) renderer
LABEL_PX = 12  # the labels' text height (~10 pt at 80 dpi)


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


def _camera(built, clip: dict) -> dict:
    """The per-frame camera of one arm: beside the first tracked thruster's link, aimed at it,
    and its thrust arrows (in the built model's thruster order)."""
    import mujoco

    model = built.model
    if clip["qpos"].shape[1] != model.nq:
        raise FlexairError("the kept qpos does not match this robot's simulator model")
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
    frames = len(clip["qpos"])
    return {"qpos": clip["qpos"], "lookat": np.tile(lookat, (frames, 1)), "thrust": thrust,
            "azimuth": np.full(frames, azimuth)}


def _render_job(description: Description, clips: list[dict], width: int, height: int,
                samples: int, model_path: Path) -> dict:
    """One render job for every arm (their frames one after the other, each with its own
    camera): the simulator's model is built once and one child process renders them all."""
    import mujoco

    from flexair.sim.builder import SimSettings, build_model
    from flexair.sim.physics import PhysicsOptions

    built = build_model(description, (), PhysicsOptions(), SimSettings.from_description(
        description), None)
    mujoco.mj_saveModel(built.model, str(model_path), None)
    cameras = [_camera(built, clip) for clip in clips]
    return {
        "model_path": str(model_path),
        **{key: np.concatenate([c[key] for c in cameras]) for key in cameras[0]},
        "site_ids": np.asarray(built.thruster_site, dtype=int),
        "tracked_indices": [int(i) for i in built.tracked],
        "thrust_scale": THRUST_SCALE_M_PER_N,
        "distance": CAMERA_DISTANCE_M,
        "elevation": CAMERA_ELEVATION_DEG,
        "width": width,
        "height": height,
        "samples": samples,
    }


def _label_font(pixels: int):
    """A monospace font for the labels (matplotlib's DejaVu Sans Mono, always installed with
    it), else Pillow's own."""
    from matplotlib import font_manager
    from PIL import ImageFont

    try:
        path = font_manager.findfont(font_manager.FontProperties(family="monospace"))
        return ImageFont.truetype(path, pixels)
    except (OSError, ValueError):
        return ImageFont.load_default()


def _gif_frames(images: list[np.ndarray], labels: list[list[str]], width: int) -> list:
    """The arms' images side by side, each labelled at its top left, as Pillow images."""
    from PIL import Image, ImageDraw

    font = _label_font(LABEL_PX)
    frames = []
    for i in range(len(labels)):
        frame = Image.fromarray(np.concatenate([arm[i] for arm in images], axis=1))
        draw = ImageDraw.Draw(frame)
        for k, text in enumerate(labels[i]):
            draw.multiline_text((k * width + 0.01 * len(images) * width, 10), text, font=font,
                                fill=(255, 255, 255), spacing=2)
        frames.append(frame)
    return frames


def _save_gif(frames: list, path: Path, fps: float) -> None:
    """One palette for the whole clip (a rendered scene keeps its colours, so a palette from a
    few frames spread over it fits every frame; quantising each frame on its own costs ~10x)."""
    from PIL import Image

    spread = [frames[i] for i in sorted({0, len(frames) // 2, len(frames) - 1})]
    sample = Image.new("RGB", (spread[0].width, spread[0].height * len(spread)))
    for k, frame in enumerate(spread):
        sample.paste(frame, (0, k * frame.height))
    palette = sample.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    paletted = [frame.quantize(palette=palette, dither=Image.Dither.NONE) for frame in frames]
    paletted[0].save(path, save_all=True, append_images=paletted[1:],
                     duration=int(round(1000.0 / fps)), loop=0, optimize=False)


def render_vibration(description: Description, arms: list[tuple[str, Path]],
                     window: tuple[float, float], out: str | Path, *, width: int = 560,
                     height: int = 420, title: str = "",
                     samples: int = FULL_SAMPLES) -> VibrationAnimation:
    """Render each arm's kept qpos over ``window`` side by side into ``out`` (.gif) and one
    still PNG beside it (the frame where the first arm's tracked-thruster command is furthest
    from its mean). ``samples``: the renderer's multisample anti-aliasing (``QUICK_SAMPLES`` in
    ``flexair reproduce --quick``: the same frames, size and rate, jagged edges)."""
    from flexair.viz.mujoco_render import run_render_job

    out = Path(out)
    if out.suffix.lower() != ".gif":
        raise FlexairError(f"{out}: the vibration animation is written as a .gif")
    if samples < 0:
        raise FlexairError("samples (anti-aliasing) must be 0 or more")
    clips = [(label, _clip(path, window)) for label, path in arms]
    n = min(len(c["t"]) for _, c in clips)
    if n < 2:
        raise FlexairError("fewer than two kept frames in the window")
    trimmed = [{**clip, "qpos": clip["qpos"][:n], "thrust_cmd": clip["thrust_cmd"][:n]}
               for _, clip in clips]
    with tempfile.TemporaryDirectory(prefix="flexair-vibration-") as tmp:
        job = _render_job(description, trimmed, width, height, samples,
                          Path(tmp) / "model.mjb")
        rendered, renderer = run_render_job(job, Path(tmp))
    images = [rendered[k * n:(k + 1) * n] for k in range(len(clips))]
    fps = clips[0][1]["fps"]
    times = clips[0][1]["t"][:n]
    labels = [[f"{title} {label}\nt = {times[i]:6.2f} s" for label, _ in clips]
              for i in range(n)]
    frames = _gif_frames(images, labels, width)
    out.parent.mkdir(parents=True, exist_ok=True)
    _save_gif(frames, out, fps)
    lam = clips[0][1]["thrust_cmd"][:n]
    tracked = next(iter(description.tracked_thrusters), None)
    names = clips[0][1]["thrusters"]
    series = lam[:, names.index(tracked)] if tracked in names else lam[:, 0]
    still = out.with_suffix(".png")
    frames[int(np.argmax(np.abs(series - np.mean(series))))].save(still)
    return VibrationAnimation(out, still, (float(times[0]), float(times[-1])), fps, n,
                              (len(clips) * width, height), f"mujoco ({renderer})")
