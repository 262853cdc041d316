"""The no-GL renderer: a matplotlib 3-D drawing of each frame (Agg, works on any headless box).

It draws what ``flexair.viz.scene`` computes: rigid links as thick bars, flexible links as the
model's chain of pieces (dots at the virtual joints), their shadows on the ground, and thrust
vectors along each rotor axis with a length proportional to the commanded thrust (the tracked
thrusters in green), plus a cross where the simulator says each truly is.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from flexair.viz.scene import THRUST_SCALE_M_PER_N, Frame

RIGID_COLOR = "#3a5a9a"
FLEXIBLE_COLOR = "#e08a1a"
THRUST_COLOR = "#d62020"
TRACKED_COLOR = "#1f9e3a"


def _bounds(frames: list[Frame]) -> tuple[np.ndarray, float]:
    """A cube holding every frame (links and thrust vectors), so the view never jumps."""
    points = []
    for f in frames:
        points += [s.points for s in f.links]
        points.append(f.thruster_position + f.thruster_direction
                      * (f.thrust_n[:, None] * THRUST_SCALE_M_PER_N))
    cloud = np.concatenate(points)
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    low[2] = min(low[2], 0.0)  # keep the ground in view
    center = (low + high) / 2
    half = float(np.max(high - low)) / 2 * 1.08 + 0.05
    return center, half


class MatplotlibScene:
    """One figure, redrawn per frame (``draw(frame)``); fixed view and limits for the flight."""

    def __init__(self, frames: list[Frame], width_px: int, height_px: int, dpi: float,
                 title: str, tracked_thrusters: tuple[str, ...]) -> None:
        self.figure = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(self.figure)
        self.axes = self.figure.add_axes((0.0, 0.0, 1.0, 0.92), projection="3d")
        self.title = title
        self.tracked_thrusters = tracked_thrusters
        center, half = _bounds(frames)
        ax = self.axes
        ax.set_xlim(center[0] - half, center[0] + half)
        ax.set_ylim(center[1] - half, center[1] + half)
        ax.set_zlim(max(center[2] - half, -0.05), max(center[2] - half, -0.05) + 2 * half)
        ax.set_box_aspect((1.0, 1.0, 1.0))
        ax.view_init(elev=28.0, azim=-55.0)
        ax.set_xlabel("x (m)", fontsize=6, labelpad=-8)
        ax.set_ylabel("y (m)", fontsize=6, labelpad=-8)
        ax.set_zlabel("z (m)", fontsize=6, labelpad=-8)
        ax.tick_params(labelsize=5, pad=-3)
        self.ground = float(max(center[2] - half, -0.05))
        self.label = self.figure.text(0.02, 0.98, "", fontsize=7, family="monospace", va="top")
        self.artists: list = []

    def draw(self, frame: Frame) -> None:
        for artist in self.artists:
            artist.remove()
        ax, artists = self.axes, []
        for shape in frame.links:
            p = shape.points
            artists += ax.plot(p[:, 0], p[:, 1], np.full(len(p), max(self.ground, 0.0)),
                               color="0.75", lw=1.2)  # shadow
            if shape.flexible:
                artists += ax.plot(p[:, 0], p[:, 1], p[:, 2], color=FLEXIBLE_COLOR, lw=2.2,
                                   marker="o", ms=2.5)
            else:
                artists += ax.plot(p[:, 0], p[:, 1], p[:, 2], color=RIGID_COLOR, lw=4.0,
                                   solid_capstyle="round")
        tips = frame.thruster_position + frame.thruster_direction * (
            frame.thrust_n[:, None] * THRUST_SCALE_M_PER_N)
        for name, start, end in zip(frame.thruster_names, frame.thruster_position, tips,
                                    strict=True):
            color = TRACKED_COLOR if name in self.tracked_thrusters else THRUST_COLOR
            artists += ax.plot(*np.column_stack([start, end]), color=color, lw=1.6)
            artists += ax.plot(*end[:, None], color=color, marker="^", ms=3)
        for position in frame.tracked_true:
            artists += ax.plot(*position[:, None], color="k", marker="x", ms=4)
        self.artists = artists
        thrust = " ".join(f"{v:4.1f}" for v in frame.thrust_n)
        self.label.set_text(f"{self.title}  t = {frame.t:6.2f} s\nthrust (N): {thrust}")


__all__ = ["MatplotlibScene"]
