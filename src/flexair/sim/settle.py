"""The plant's rest states: the robot relaxed in a shape, in the air or settled on the ground.

``settle`` closes the loop and relaxes the flexible links from a constant-curvature first guess
(``initial_qpos``), then puts the robot where ``Plant.reset`` asked; the plant caches the result
per shape, so resetting to a shape already settled costs nothing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from flexair.errors import SimulationError
from flexair.sim.built_model import loop_turning_rad
from flexair.sim.world import rpy_quat

if TYPE_CHECKING:
    from flexair.sim.plant import Plant


def initial_qpos(plant: Plant, angles: np.ndarray, bend: np.ndarray,
                 position_m: tuple[float, float, float], yaw_rad: float) -> np.ndarray:
    """The first guess: base at ``position_m``, joints at ``angles``, the loop's flexible links
    bent at constant curvature by the turning that closes it, tendon links at ``bend``."""
    b, m = plant.built, plant.model
    qpos = m.qpos0.copy()
    qpos[b.base_qpos:b.base_qpos + 3] = position_m
    qpos[b.base_qpos + 3:b.base_qpos + 7] = rpy_quat((0.0, 0.0, yaw_rad))
    qpos[b.rigid_qpos] = angles
    loop_chains = [c for name, c in b.chains.items() if name in b.loop_links]
    if loop_chains:
        turning = loop_turning_rad(plant.description, dict(zip(
            [j.name for j in plant.built.description.rigid_joints], angles, strict=True)))
        length = sum(c.chain.spec.length_m for c in loop_chains)
        for c in loop_chains:
            per_hinge = turning * c.chain.spec.segment_length_m / length
            qpos[c.qpos["horizontal"]] = c.horizontal_sign * per_hinge
    for name, value in zip(b.tendon_links, bend, strict=True):
        c = b.chains[name]
        qpos[c.qpos["horizontal"]] = c.horizontal_sign * value / len(c.qpos["horizontal"])
    return qpos


def settle(plant: Plant, angles: np.ndarray, bend: np.ndarray, on_ground: bool,
           position_m: tuple[float, float, float], yaw_rad: float
           ) -> tuple[np.ndarray, np.ndarray]:
    """Relax the shape in free fall-less space, then place it (and settle it on the ground).

    Relaxation: gravity and thrust off, the flexible hinges' damping raised (c += 0.05 s * k)
    so the loop's elastic transient dies in well under a second; the servos hold the joints.
    With no external force the robot only moves internally, so its base pose is simply put
    back to the requested one afterwards.
    """
    m, b = plant.model, plant.built
    d = mujoco.MjData(m)
    saved_damping = m.dof_damping.copy()
    saved_gravity = m.opt.gravity.copy()
    saved_gain = m.actuator_gainprm[b.thruster_act, 0].copy()
    chunk = 50
    chunks = max(1, int(round(plant.options.settle_time_s / plant.dt / chunk)))
    flex = [dof for c in b.chains.values() for dof in c.dof.values()]
    flex_dofs = np.concatenate(flex) if flex else np.zeros(0, dtype=int)
    m.dof_damping[flex_dofs] += 0.05 * m.jnt_stiffness[m.dof_jntid[flex_dofs]]
    try:
        d.qpos[:] = initial_qpos(plant, angles, bend, (position_m[0], position_m[1], 1.0),
                                       yaw_rad)
        base_q = d.qpos[b.base_qpos:b.base_qpos + 7].copy()
        _servo_hold(plant, d, angles, bend)
        m.opt.gravity[:] = 0.0
        m.actuator_gainprm[b.thruster_act, 0] = 0.0
        for k in range(chunks):
            _step(plant, d, chunk)
            if k >= 4 and np.all(np.abs(d.qvel[b.base_dof + 6:]) < 1e-4):  # 0 dofs: settled
                break
        if not np.all(np.isfinite(d.qpos)):
            raise SimulationError("the plant diverged while closing the loop")
        m.opt.gravity[:] = saved_gravity
        m.actuator_gainprm[b.thruster_act, 0] = saved_gain
        d.qpos[b.base_qpos:b.base_qpos + 7] = base_q
        d.qvel[:] = 0.0
        d.act[:] = 0.0
        if on_ground:
            d.qpos[b.base_qpos + 2] -= _lowest_point(plant, d) - 1e-4
            for k in range(chunks):
                _step(plant, d, chunk)
                if k >= 10 and np.abs(d.qvel).max() < 1e-3:
                    break
            if not np.all(np.isfinite(d.qpos)):
                raise SimulationError("the plant diverged while settling on the ground")
        else:
            d.qpos[b.base_qpos + 2] = position_m[2]
    finally:
        m.dof_damping[:] = saved_damping
        m.opt.gravity[:] = saved_gravity
        m.actuator_gainprm[b.thruster_act, 0] = saved_gain
    return d.qpos.copy(), d.act.copy()


def _step(plant: Plant, d: mujoco.MjData, n: int) -> None:
    """n physics steps, with the plant's per-step forces (a bag's air) if it has them."""
    forces = plant.options.step_forces
    if forces is None:
        mujoco.mj_step(plant.model, d, n)
        return
    for _ in range(n):
        forces(plant.model, d)
        mujoco.mj_step(plant.model, d)


def _servo_hold(plant: Plant, d: mujoco.MjData, angles: np.ndarray, bend: np.ndarray) -> None:
    b = plant.built
    d.ctrl[b.rigid_act] = angles
    d.ctrl[b.gimbal_act] = 0.0
    d.ctrl[b.tendon_act] = bend
    d.ctrl[b.thruster_act] = 0.0


def _lowest_point(plant: Plant, d: mujoco.MjData) -> float:
    """Lowest z of the robot's geoms (exact for spheres/capsules/boxes)."""
    m = plant.model
    mujoco.mj_kinematics(m, d)
    lowest = np.inf
    for g in np.nonzero(plant.built.robot_geom)[0]:
        z = d.geom_xpos[g][2]
        size = m.geom_size[g]
        rot = d.geom_xmat[g].reshape(3, 3)
        kind = m.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            low = z - size[0]
        elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            low = z - abs(rot[2, 2]) * size[1] - size[0]
        else:
            low = z - np.abs(rot[2, :]) @ size
        lowest = min(lowest, low)
    return float(lowest)
