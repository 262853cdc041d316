"""What the builder hands the plant: the compiled MjModel and every index it needs, by name.

Also ``loop_turning_rad``, the closed loop's in-plane turning, which the builder's and the
plant's first guesses of the loop's shape share.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from flexair.description import Description
from flexair.description.sim_settings import SimSettings
from flexair.sim.flexchain import FlexChain
from flexair.sim.physics import PhysicsOptions


@dataclass
class ChainIndex:
    """Where one flexible link's hinge chain lives in the compiled model."""

    link: str
    chain: FlexChain = field(repr=False)
    qpos: dict[str, np.ndarray] = field(default_factory=dict)  # per direction
    dof: dict[str, np.ndarray] = field(default_factory=dict)
    tip_site: int = -1
    horizontal_sign: float = 1.0  # the link's bend at node i is sign * qpos (reversed chains)
    body_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))


@dataclass
class BuiltModel:
    """The compiled model and every index the plant needs (names resolved once)."""

    model: mujoco.MjModel
    description: Description
    settings: SimSettings
    physics: PhysicsOptions
    chains: dict[str, ChainIndex]
    base_body: int
    base_qpos: int  # first of 7 (x y z qw qx qy qz)
    base_dof: int  # first of 6
    imu_site: int
    gyro_adr: int
    accel_adr: int
    rigid_joints: tuple[str, ...]
    rigid_qpos: np.ndarray
    rigid_dof: np.ndarray
    rigid_act: np.ndarray
    thrusters: tuple[str, ...]
    thruster_act: np.ndarray
    thruster_site: np.ndarray
    vectoring: tuple[str, ...]
    gimbal_qpos: np.ndarray
    gimbal_act: np.ndarray
    tendon_links: tuple[str, ...]
    tendon_act: np.ndarray
    tendon_id: np.ndarray
    loop_eq: int
    loop_sites: tuple[int, int]
    anchor_eq: int  # inactive weld base -> the mocap body ``base_stand``
    anchor_mocap: int
    link_body: dict[str, int]  # rigid link -> body id
    tracked: tuple[int, ...]  # indices into thrusters of the description's tracked thrusters
    ground_geom: int
    robot_geom: np.ndarray  # bool mask over geoms
    leg_geom: np.ndarray  # bool mask over geoms
    loop_links: tuple[str, ...]  # links on the loop path from the target to the loop link
    split_link: str | None  # the rigid link cut in two halves (A, B) to close the loop

    @property
    def total_mass_kg(self) -> float:
        robot = np.zeros(self.model.nbody, dtype=bool)
        robot[self.base_body] = True
        for b in range(self.model.nbody):
            if self.model.body_rootid[b] == self.base_body:
                robot[b] = True
        return float(self.model.body_mass[robot].sum())


def index_model(m: mujoco.MjModel, parts) -> BuiltModel:
    """Resolve the names of the builder's ``parts`` (its chains, links, geoms, sites) to the
    ids of the compiled model ``m``, once."""
    def joint_ids(names: Sequence[str]) -> np.ndarray:
        return np.array([m.joint(n).id for n in names], dtype=int)

    chains = {}
    for name, chain in parts.chains.items():
        idx = ChainIndex(link=name, chain=chain, tip_site=m.site(chain.tip_site).id,
                         body_ids=np.array([m.body(b).id for b in
                                            [chain.root_body, *chain.segment_bodies]]),
                         horizontal_sign=chain.horizontal_sign)
        for direction, names in chain.joints.items():
            ids = joint_ids(names)
            idx.qpos[direction] = m.jnt_qposadr[ids]
            idx.dof[direction] = m.jnt_dofadr[ids]
        chains[name] = idx
    rigid = tuple(j.name for j in parts.d.rigid_joints)
    rigid_ids = joint_ids(rigid)
    vectoring = tuple(t.name for t in parts.d.thrusters if t.kind == "vectoring")
    gimbal_ids = joint_ids([f"{t}_gimbal" for t in vectoring])
    base = m.body(parts.d.base_link).id
    free = m.joint("base_free").id
    robot_mask = np.zeros(m.ngeom, dtype=bool)
    robot_mask[[m.geom(g).id for g in parts.robot_geoms]] = True
    leg_mask = np.zeros(m.ngeom, dtype=bool)
    if parts.leg_geoms:
        leg_mask[[m.geom(g).id for g in parts.leg_geoms]] = True
    thrusters = tuple(t.name for t in parts.d.thrusters)
    loop_sites = ((m.site(parts.loop_site_names[0]).id, m.site(parts.loop_site_names[1]).id)
                  if parts.loop_site_names else (-1, -1))
    return BuiltModel(
        model=m,
        description=parts.d,
        settings=parts.s,
        physics=parts.physics,
        chains=chains,
        base_body=base,
        base_qpos=int(m.jnt_qposadr[free]),
        base_dof=int(m.jnt_dofadr[free]),
        imu_site=m.site("imu").id,
        gyro_adr=int(m.sensor_adr[m.sensor("gyro").id]),
        accel_adr=int(m.sensor_adr[m.sensor("accel").id]),
        rigid_joints=rigid,
        rigid_qpos=m.jnt_qposadr[rigid_ids],
        rigid_dof=m.jnt_dofadr[rigid_ids],
        rigid_act=np.array([m.actuator(f"{j}_servo").id for j in rigid], dtype=int),
        thrusters=thrusters,
        thruster_act=np.array([m.actuator(f"{t}_thrust").id for t in thrusters], dtype=int),
        thruster_site=np.array([m.site(t).id for t in thrusters], dtype=int),
        vectoring=vectoring,
        gimbal_qpos=m.jnt_qposadr[gimbal_ids],
        gimbal_act=np.array([m.actuator(f"{t}_gimbal_servo").id for t in vectoring],
                            dtype=int),
        tendon_links=parts.tendon_links,
        tendon_act=np.array([m.actuator(f"{n}_tendon").id for n in parts.tendon_links],
                            dtype=int),
        tendon_id=np.array([m.tendon(f"{n}_bend").id for n in parts.tendon_links], dtype=int),
        loop_eq=m.equality("loop_weld").id if parts.d.loop is not None else -1,
        anchor_eq=m.equality("base_anchor").id,
        anchor_mocap=int(m.body_mocapid[m.body("base_stand").id]),
        loop_sites=loop_sites,
        link_body={n: m.body(n).id for n in parts.bodies},
        tracked=tuple(thrusters.index(name) for name in parts.d.tracked_thrusters),
        ground_geom=m.geom("ground").id,
        robot_geom=robot_mask,
        leg_geom=leg_mask,
        loop_links=parts.loop_links,
        split_link=parts.split.link if parts.split else None,
    )


def loop_turning_rad(description: Description, joint_angles: dict[str, float]) -> float:
    """In-plane turning the flexible links of the loop must make to close it (rad).

    Heading change along the loop from the target frame to the loop link's tip is 2 pi winding
    plus the weld's yaw; the rigid joints (z-axis hinges, fixed yaw offsets) provide part of it.
    Used for the constant-curvature first guess of the closed shape.
    """
    loop = description.loop
    if loop is None:
        return 0.0
    parent_joint = {j.child: j for j in description.joints}

    def rigid_turning(link: str) -> float:
        total = 0.0
        while link != description.base_link:
            joint = parent_joint[link]
            total += joint.rpy_rad[2]
            if joint.kind == "revolute":
                total += joint.axis[2] * joint_angles.get(joint.name, joint.initial_rad)
            link = joint.parent
        return total

    return (2.0 * math.pi * loop.winding + loop.rpy_rad[2]
            + rigid_turning(loop.target) - rigid_turning(loop.link))
