"""The controller's kinematic model: a tree of rigid bodies compiled from a Description.

A flexible link of n model segments becomes n+1 rigid pieces joined by n virtual revolute
joints about the link's z axis, each at the middle of a segment (pseudo-rigid-body model):
a half piece, n-1 full pieces, a half piece. Rigid links are one body each.

``KinematicModel`` is immutable; forward kinematics writes into a small ``Poses`` workspace.
All poses are in the base link's frame (the base sits at the origin with identity rotation).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexair.description import Description, FlexibleLink, RigidLink, rpy_matrix
from flexair.model.mass import combine_parts


@dataclass(frozen=True)
class Body:
    name: str
    link: str  # the description link it belongs to
    parent: int  # index of the parent body, -1 for the base
    offset_m: np.ndarray  # joint position in the parent body's frame
    rotation: np.ndarray  # fixed rotation parent -> joint frame at zero angle
    joint: int  # index into KinematicModel.joint_names, -1 for a weld
    axis: np.ndarray  # joint axis in the body frame
    mass_kg: float
    com_m: np.ndarray  # in the body frame
    inertia_kg_m2: np.ndarray  # 3x3 about the body's CoM, body axes
    length_m: float  # where the body ends along x (flexible pieces; children attach there)


@dataclass(frozen=True)
class PlanarTree:
    """Precomputed structure of a tree whose joints all turn about the base z axis.

    Then a body's heading is a sum over its ancestors, and its origin a sum of the ancestors'
    offsets rotated by their parents' headings: two matrix products instead of a Python loop.
    """

    ancestry: np.ndarray  # (bodies x bodies): 1 where column k is body b or one of its ancestors
    parent: np.ndarray  # parent body index (the root points at itself, with a zero offset)
    fixed_yaw: np.ndarray  # fixed rotation of each body about z
    joint: np.ndarray  # joint index per body, -1 for a weld
    joint_sign: np.ndarray  # +1 for axis +z, -1 for -z
    offset_m: np.ndarray  # (bodies x 3)
    joint_body: np.ndarray  # body carrying each joint
    # derived from the fields above, once (forward kinematics reads them every call)
    has_joint: np.ndarray = field(init=False, repr=False)  # joint >= 0
    offset_columns: tuple[np.ndarray, ...] = field(init=False, repr=False)  # x, y, z, contiguous
    joint_axis_z: np.ndarray = field(init=False, repr=False)  # of each joint, +-1

    def __post_init__(self) -> None:
        object.__setattr__(self, "has_joint", self.joint >= 0)
        object.__setattr__(self, "offset_columns",
                           tuple(np.ascontiguousarray(self.offset_m[:, k]) for k in range(3)))
        object.__setattr__(self, "joint_axis_z", self.joint_sign[self.joint_body])


@dataclass(frozen=True)
class KinematicModel:
    bodies: tuple[Body, ...]
    joint_names: tuple[str, ...]  # rigid joints first, then virtual joints
    n_rigid: int
    link_tip: dict  # link name -> (body index, tip offset in that body's frame)
    link_base_body: dict  # link name -> its first body
    virtual_stiffness: np.ndarray  # N m/rad per virtual joint (EI_horizontal / segment length)
    virtual_link: tuple[str, ...]  # the flexible link each virtual joint belongs to
    planar: PlanarTree | None  # set when every joint turns about z: a vectorised fast path

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def virtual_names(self) -> tuple[str, ...]:
        return self.joint_names[self.n_rigid :]

    def joint_index(self, name: str) -> int:
        return self.joint_names.index(name)


def _box_inertia(mass: float, length: float, width: float, height: float) -> np.ndarray:
    return np.diag(
        [
            mass * (width**2 + height**2) / 12,
            mass * (length**2 + height**2) / 12,
            mass * (length**2 + width**2) / 12,
        ]
    )


def compile_kinematics(description: Description, planar_fast_path: bool = True) -> KinematicModel:
    """Build the body tree in topological order (parents before children).

    ``planar_fast_path=False`` keeps a planar tree on the general 3-D path (its baseline).
    """
    rigid_names = [j.name for j in description.rigid_joints]
    virtual_names: list[str] = []
    virtual_stiffness: list[float] = []
    virtual_link: list[str] = []
    children: dict[str, list] = {}
    for joint in description.joints:
        children.setdefault(joint.parent, []).append(joint)
    point_masses: dict[str, list] = {}
    for mass in description.masses:
        point_masses.setdefault(mass.link, []).append(mass)

    bodies: list[Body] = []
    link_tip: dict = {}
    link_base_body: dict = {}

    def rigid_body_props(link: RigidLink) -> tuple[float, np.ndarray, np.ndarray]:
        """Link mass plus its point masses, combined about their common CoM."""
        parts = [(link.mass_kg, np.array(link.com_m), np.diag(link.inertia_kg_m2))]
        parts += [
            (m.mass_kg, np.array(m.position_m), np.zeros((3, 3)))
            for m in point_masses.get(link.name, [])
        ]
        return combine_parts(parts)

    def add_link(
        name: str,
        parent_body: int,
        offset: np.ndarray,
        rotation: np.ndarray,
        joint: int,
        axis: np.ndarray,
    ) -> list[tuple]:
        """Add one link's bodies; returns its children's arguments (a stack, not recursion:
        a chain of thousands of links must not exhaust Python's stack)."""
        link = description.link(name)
        if isinstance(link, RigidLink):
            mass, com, inertia = rigid_body_props(link)
            bodies.append(
                Body(
                    name,
                    name,
                    parent_body,
                    offset,
                    rotation,
                    joint,
                    axis,
                    mass,
                    com,
                    inertia,
                    link.length_m,
                )
            )
            link_base_body[name] = len(bodies) - 1
            link_tip[name] = (len(bodies) - 1, np.array([link.length_m, 0.0, 0.0]))
        else:
            add_flexible(link, parent_body, offset, rotation, joint, axis)
        pending = []
        for child_joint in children.get(name, []):
            tip_body, tip_offset = link_tip[name]
            if isinstance(link, FlexibleLink):
                child_offset = tip_offset + np.array(child_joint.origin_m)
                child_parent = tip_body
            else:
                child_offset = np.array(child_joint.origin_m)
                child_parent = link_base_body[name]
            index = rigid_names.index(child_joint.name) if child_joint.kind == "revolute" else -1
            pending.append((
                child_joint.child,
                child_parent,
                child_offset,
                rpy_matrix(child_joint.rpy_rad),
                index,
                np.array(child_joint.axis),
            ))
        return pending

    def add_tree(*root: object) -> None:
        """Depth first, children in file order: the bodies' order of the recursive walk."""
        stack = [root]
        while stack:
            stack.extend(reversed(add_link(*stack.pop())))

    def add_flexible(
        link: FlexibleLink,
        parent_body: int,
        offset: np.ndarray,
        rotation: np.ndarray,
        joint: int,
        axis: np.ndarray,
    ) -> None:
        n = link.model_segments
        segment = link.length_m / n
        per_length = link.mass_kg / link.length_m
        pieces = [segment / 2] + [segment] * (n - 1) + [segment / 2]
        z_axis = np.array([0.0, 0.0, 1.0])
        for k, piece in enumerate(pieces):
            mass = per_length * piece
            inertia = _box_inertia(mass, piece, link.width_m, link.height_m)
            if k == 0:
                parent, body_offset, body_rotation, body_joint, body_axis = (
                    parent_body,
                    offset,
                    rotation,
                    joint,
                    axis,
                )
            else:
                virtual_names.append(link.joint_names[k - 1])
                virtual_stiffness.append(link.spring.ei_horizontal_n_m2 / segment)
                virtual_link.append(link.name)
                parent = len(bodies) - 1
                body_offset = np.array([pieces[k - 1], 0.0, 0.0])
                body_rotation = np.eye(3)
                body_joint = len(rigid_names) + len(virtual_names) - 1
                body_axis = z_axis
            bodies.append(
                Body(
                    f"{link.name}_piece{k}",
                    link.name,
                    parent,
                    body_offset,
                    body_rotation,
                    body_joint,
                    body_axis,
                    mass,
                    np.array([piece / 2, 0.0, 0.0]),
                    inertia,
                    piece,
                )
            )
            if k == 0:
                link_base_body[link.name] = len(bodies) - 1
        link_tip[link.name] = (len(bodies) - 1, np.array([pieces[-1], 0.0, 0.0]))

    add_tree(description.base_link, -1, np.zeros(3), np.eye(3), -1, np.zeros(3))
    return KinematicModel(
        planar=(_planar_tree(bodies, len(rigid_names) + len(virtual_names))
                if planar_fast_path else None),
        bodies=tuple(bodies),
        joint_names=tuple(rigid_names + virtual_names),
        n_rigid=len(rigid_names),
        link_tip=link_tip,
        link_base_body=link_base_body,
        virtual_stiffness=np.array(virtual_stiffness),
        virtual_link=tuple(virtual_link),
    )


def _planar_tree(bodies: list[Body], n_joints: int) -> PlanarTree | None:
    for body in bodies:
        yaw_only = np.allclose(body.rotation[2], [0, 0, 1]) and np.allclose(
            body.rotation[:, 2], [0, 0, 1]
        )
        axis_z = body.joint < 0 or np.allclose(np.abs(body.axis), [0, 0, 1])
        if not (yaw_only and axis_z):
            return None
    n = len(bodies)
    ancestry = np.zeros((n, n))
    for b in range(n):
        k = b
        while k >= 0:
            ancestry[b, k] = 1.0
            k = bodies[k].parent
    joint_body = np.zeros(n_joints, dtype=int)
    for b, body in enumerate(bodies):
        if body.joint >= 0:
            joint_body[body.joint] = b
    return PlanarTree(
        ancestry=ancestry,
        parent=np.array([max(body.parent, 0) for body in bodies]),
        fixed_yaw=np.array(
            [np.arctan2(body.rotation[1, 0], body.rotation[0, 0]) for body in bodies]
        ),
        joint=np.array([body.joint for body in bodies]),
        joint_sign=np.array([np.sign(body.axis[2]) if body.joint >= 0 else 0.0 for body in bodies]),
        offset_m=np.array([body.offset_m if body.parent >= 0 else np.zeros(3) for body in bodies]),
        joint_body=joint_body,
    )


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula (a fast path for the common z axis)."""
    c, s = np.cos(angle), np.sin(angle)
    if axis[2] == 1.0:
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    x, y, z = axis
    C = 1.0 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


class Poses:
    """Workspace of forward kinematics: each body's rotation and origin in the base frame."""

    def __init__(self, model: KinematicModel) -> None:
        n = len(model.bodies)
        self.rotation = np.zeros((n, 3, 3))
        self.origin = np.zeros((n, 3))
        self.joint_axis_world = np.zeros((model.n_joints, 3))
        self.joint_origin_world = np.zeros((model.n_joints, 3))
        self.heading = np.zeros(n)  # planar trees: each body's rotation about z (unwrapped)


def _planar_forward_kinematics(tree: PlanarTree, q: np.ndarray, poses: Poses) -> Poses:
    angle = q.take(tree.joint) if q.size else np.zeros(tree.joint.shape)  # a robot without joints
    turn = tree.fixed_yaw + tree.joint_sign * np.where(tree.has_joint, angle, 0.0)
    heading = tree.ancestry @ turn
    parent_heading = heading.take(tree.parent)
    c, s = np.cos(parent_heading), np.sin(parent_heading)
    offset_x, offset_y, offset_z = tree.offset_columns
    rotated = np.empty(tree.offset_m.shape)  # columns filled in place (column_stack: 3x the cost)
    rotated[:, 0] = c * offset_x - s * offset_y
    rotated[:, 1] = s * offset_x + c * offset_y
    rotated[:, 2] = offset_z
    poses.origin[:] = tree.ancestry @ rotated
    c, s = np.cos(heading), np.sin(heading)
    rotation = poses.rotation
    rotation[:, 0, 0] = c
    rotation[:, 0, 1] = -s
    rotation[:, 1, 0] = s
    rotation[:, 1, 1] = c
    rotation[:, 2, 2] = 1.0
    poses.heading[:] = heading
    poses.joint_origin_world[:] = poses.origin.take(tree.joint_body, axis=0)
    poses.joint_axis_world[:, 2] = tree.joint_axis_z
    return poses


def forward_kinematics(model: KinematicModel, q: np.ndarray, poses: Poses) -> Poses:
    """Fill ``poses`` for joint vector ``q`` (ordered as ``model.joint_names``)."""
    if model.planar is not None:
        return _planar_forward_kinematics(model.planar, q, poses)
    for index, body in enumerate(model.bodies):
        if body.parent < 0:
            poses.rotation[index] = np.eye(3)
            poses.origin[index] = 0.0
            continue
        parent_rotation = poses.rotation[body.parent]
        origin = poses.origin[body.parent] + parent_rotation @ body.offset_m
        rotation = parent_rotation @ body.rotation
        if body.joint >= 0:
            poses.joint_axis_world[body.joint] = rotation @ body.axis
            poses.joint_origin_world[body.joint] = origin
            rotation = rotation @ _axis_rotation(body.axis, q[body.joint])
        poses.rotation[index] = rotation
        poses.origin[index] = origin
    return poses


def ancestors(model: KinematicModel, body: int) -> list[int]:
    """Bodies from ``body`` up to the base (inclusive)."""
    chain = []
    while body >= 0:
        chain.append(body)
        body = model.bodies[body].parent
    return chain
