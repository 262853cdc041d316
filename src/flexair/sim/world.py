"""World objects the scenarios put around the robot: the ground, boxes, cylinders, spheres.

Contact classes (MuJoCo's contype/conaffinity bit test): robot geoms have contype 2 and
conaffinity 1, world geoms contype 1 and conaffinity 3. So the robot touches the world, world
objects touch each other, and the robot never collides with itself (its links overlap at the
joints by construction, and the chain's segments would otherwise jam the hinges).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

ROBOT_CONTACT = {"contype": 2, "conaffinity": 1}
WORLD_CONTACT = {"contype": 1, "conaffinity": 3}
VISUAL_ONLY = {"contype": 0, "conaffinity": 0, "group": 1}

_SHAPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
}


@dataclass(frozen=True)
class WorldObject:
    """A rigid object in the world frame.

    ``size_m`` uses MuJoCo's geom size convention (box: half-sizes x, y, z; cylinder/capsule:
    radius, half-length; sphere: radius). ``mass_kg`` None makes the object static (part of the
    world); a mass makes it a free body with a uniform-density inertia. ``rpy_rad`` orients it
    (x, then y, then z, as the description's ``rpy_matrix``).
    """

    name: str
    shape: str
    size_m: tuple[float, ...]
    position_m: tuple[float, float, float]
    rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mass_kg: float | None = None
    friction: float = 0.8
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.65, 1.0)

    def __post_init__(self) -> None:
        if self.shape not in _SHAPES:
            raise ValueError(f"shape must be one of {sorted(_SHAPES)}, got {self.shape!r}")
        if self.mass_kg is not None and not self.mass_kg > 0.0:
            raise ValueError("mass_kg must be positive (or None for a static object)")

    @property
    def is_free(self) -> bool:
        return self.mass_kg is not None


def rpy_quat(rpy_rad: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    roll, pitch, yaw = (float(a) for a in rpy_rad)
    qx = np.array([np.cos(roll / 2), np.sin(roll / 2), 0.0, 0.0])
    qy = np.array([np.cos(pitch / 2), 0.0, np.sin(pitch / 2), 0.0])
    qz = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    out = np.zeros(4)
    tmp = np.zeros(4)
    mujoco.mju_mulQuat(tmp, qz, qy)
    mujoco.mju_mulQuat(out, tmp, qx)
    return out


def add_ground(spec: mujoco.MjSpec, friction: float = 0.8) -> None:
    spec.worldbody.add_geom(
        name="ground",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.0, 0.0, 0.05],
        friction=[friction, 0.005, 0.0001],
        rgba=[0.35, 0.4, 0.35, 1.0],
        **WORLD_CONTACT,
    )


def add_world_object(spec: mujoco.MjSpec, obj: WorldObject) -> None:
    """Add ``obj`` to the spec: a geom of the world body, or a free body carrying it."""
    geom_kwargs = dict(
        name=f"{obj.name}_geom",
        type=_SHAPES[obj.shape],
        size=list(obj.size_m) + [0.0] * (3 - len(obj.size_m)),
        friction=[obj.friction, 0.005, 0.0001],
        rgba=list(obj.rgba),
        **WORLD_CONTACT,
    )
    quat = rpy_quat(obj.rpy_rad).tolist()
    if not obj.is_free:
        spec.worldbody.add_geom(pos=list(obj.position_m), quat=quat, **geom_kwargs)
        return
    body = spec.worldbody.add_body(name=obj.name, pos=list(obj.position_m), quat=quat)
    body.add_freejoint(name=f"{obj.name}_free")
    body.add_geom(mass=float(obj.mass_kg), **geom_kwargs)
