"""What a frame of a flight shows, in world coordinates, from the log and the controller's model.

No renderer here: both the matplotlib and the MuJoCo renderer take their frames, times and thrust
vectors from this module, so the two draw the same flight. The links' shape is the controller's
model (``flexair.model``) at the logged rigid-joint angles (``joints_measured``), the loop closed
by the model's closure, tendon bends from the scenario's commands; it is placed at the logged true
base pose (``position_true``, ``rotation_true``). The flexible links' true bent shape is not
logged; where each tracked thruster truly is (``tracked_position_true_base``), it is marked, so
the model's error
shows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexair.description import Description, FlexibleLink
from flexair.errors import FlexairError, LoopClosureError
from flexair.log import FlightLog
from flexair.model import ModelState, RobotModel

THRUST_SCALE_M_PER_N = 0.02  # arrow length per newton of thrust command (lambda)


@dataclass(frozen=True)
class LinkShape:
    name: str
    flexible: bool
    points: np.ndarray  # (k, 3) world: the link's axis from its start to its tip


@dataclass(frozen=True)
class Frame:
    """One drawn instant."""

    index: int  # row of the log
    t: float
    links: tuple[LinkShape, ...]
    thruster_names: tuple[str, ...]
    thruster_position: np.ndarray  # (n, 3) world
    thruster_direction: np.ndarray  # (n, 3) unit, world (gimbal applied)
    thrust_n: np.ndarray  # (n,) commanded thrust
    tracked_true: np.ndarray  # (n, 3) world positions of the tracked thrusters (truth; finite)
    base_position: np.ndarray
    center: np.ndarray  # what the camera looks at (the CoG when logged)


def frame_indices(n_samples: int, max_frames: int) -> np.ndarray:
    """At most ``max_frames`` rows spread evenly over the log, first and last included."""
    if n_samples <= 0:
        raise FlexairError("the log has no samples to draw")
    if max_frames < 1:
        raise FlexairError("max_frames must be at least 1")
    count = min(n_samples, max_frames)
    return np.unique(np.round(np.linspace(0, n_samples - 1, count)).astype(int))


def _column(arrays: dict, name: str, k: int, default: np.ndarray) -> np.ndarray:
    values = arrays.get(name)
    if values is None or len(values) <= k or not np.all(np.isfinite(values[k])):
        return default
    return np.asarray(values[k], dtype=float)


def commanded_bends(description: Description, log: FlightLog, t: float) -> dict[str, float]:
    """Tendon bends (a flexible link's total, rad) the scenario had commanded by time ``t``."""
    scenario = log.meta.get("scenario") or {}
    bends: dict[str, float] = {}
    links = {link.name for link in description.flexible_links}
    for move in sorted(scenario.get("bend_moves") or [], key=lambda m: m["t_s"]):
        if move["t_s"] <= t + 1e-9 and move["link"] in links:
            bends[move["link"]] = float(move["total_rad"])
    return bends


class SceneBuilder:
    """Frames of one flight; the model state is warm-started frame to frame (loop closure)."""

    def __init__(self, description: Description, log: FlightLog) -> None:
        self.description = description
        self.log = log
        self.model = RobotModel(description)
        self.state = ModelState(self.model)
        self.arrays = log.arrays()
        if "t" not in self.arrays or not len(self.arrays["t"]):
            raise FlexairError("the log has no samples (no 't' column)")
        self.rigid_names = list(log.meta.get("rigid_joints") or self.model.rigid_joint_names)
        logged = list(log.meta.get("thrusters") or [])
        self.thrusters = self.model.layout.names
        self.thrust_columns = [logged.index(n) if n in logged else -1 for n in self.thrusters]

    def __len__(self) -> int:
        return len(self.arrays["t"])

    def joint_angles(self, k: int) -> dict[str, float]:
        """Rigid joints as measured (the hover shape where not logged), tendon bends commanded."""
        angles = self.description.initial_joint_angles()
        measured = self.arrays.get("joints_measured")
        if measured is not None and measured.ndim == 2 and measured.shape[1] == len(
                self.rigid_names):
            for name, value in zip(self.rigid_names, measured[k], strict=True):
                if name in angles and np.isfinite(value):
                    angles[name] = float(value)
        t = float(self.arrays["t"][k])
        for link, total in commanded_bends(self.description, self.log, t).items():
            if any(owner == link for owner in self.model.kinematics.virtual_link):
                try:
                    angles.update(self.model.bend_shares(link, total))
                except FlexairError:
                    pass  # a loop link: its joints come from the closure
        return angles

    def base_pose(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        position = _column(self.arrays, "position_true", k, np.zeros(3))
        rotation = _column(self.arrays, "rotation_true", k, np.eye(3).reshape(9)).reshape(3, 3)
        return position, rotation

    def _per_thruster(self, name: str, k: int) -> np.ndarray:
        values = _column(self.arrays, name, k, np.zeros(max(len(self.thrust_columns), 1)))
        return np.array([values[c] if 0 <= c < len(values) else 0.0
                         for c in self.thrust_columns])

    def frame(self, k: int) -> Frame:
        try:
            self.state.update(self.joint_angles(k))
        except LoopClosureError:
            pass  # keep the previous shape: the state keeps its last valid pose
        position, rotation = self.base_pose(k)
        poses, kin = self.state.poses, self.model.kinematics

        def world(points: np.ndarray) -> np.ndarray:
            return position + points @ rotation.T

        links = []
        for link in self.description.links:
            bodies = [b for b, body in enumerate(kin.bodies) if body.link == link.name]
            points = [poses.origin[b] for b in bodies]
            last = bodies[-1]
            points.append(poses.origin[last] + poses.rotation[last][:, 0] * kin.bodies[
                last].length_m)
            links.append(LinkShape(link.name, isinstance(link, FlexibleLink),
                                   world(np.array(points))))
        gimbal = self._per_thruster("gimbal_cmd", k)
        axes = (np.cos(gimbal)[:, None] * self.state.axes_z
                + np.sin(gimbal)[:, None] * self.state.axes_y)
        axes /= np.linalg.norm(axes, axis=1, keepdims=True)
        mounts = self.state.positions_m + self.state.cog_base_m
        tracked = _column(self.arrays, "tracked_position_true_base", k, np.zeros((0, 3)))
        center = _column(self.arrays, "cog_true", k, world(self.state.cog_base_m[None])[0])
        return Frame(
            index=int(k),
            t=float(self.arrays["t"][k]),
            links=tuple(links),
            thruster_names=self.thrusters,
            thruster_position=world(mounts),
            thruster_direction=axes @ rotation.T,
            thrust_n=np.maximum(self._per_thruster("thrust_cmd", k), 0.0),
            tracked_true=world(tracked.reshape(-1, 3)),
            base_position=position,
            center=center,
        )

    def frames(self, indices: np.ndarray) -> list[Frame]:
        return [self.frame(int(k)) for k in indices]


def flight_description(log: FlightLog) -> Description:
    """The robot a log flew, from the description text saved with it (run.json / MCAP)."""
    from flexair.description import parse_robot

    text = log.meta.get("description_text")
    if not text:
        raise FlexairError("the log holds no robot description text (meta 'description_text'); "
                           "it is saved by flexair sim and in flexair's MCAP as robot.toml")
    return parse_robot(text, source=f"{log.meta.get('robot', 'robot')}.toml")


__all__ = [
    "THRUST_SCALE_M_PER_N",
    "Frame",
    "LinkShape",
    "SceneBuilder",
    "commanded_bends",
    "flight_description",
    "frame_indices",
]
