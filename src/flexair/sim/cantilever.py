"""A clamped hinge-chain cantilever with an optional tip body: the chain's test and study rig.

Used by the tests (free-vibration frequencies and static deflection against beam theory) and by
``flexair.bench.integrator_study`` (stability, numerical damping and speed of the integrators).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from flexair.sim.flexchain import FlexChain, FlexChainSpec, add_flex_chain, add_tip_body
from flexair.sim.physics import PhysicsOptions, apply_physics_options


@dataclass
class Cantilever:
    model: mujoco.MjModel
    chain: FlexChain
    tip_site_id: int
    tip_body_id: int

    def joint_qpos_indices(self, direction: str) -> np.ndarray:
        return np.array(
            [self.model.jnt_qposadr[self.model.joint(n).id] for n in self.chain.joints[direction]]
        )

    def joint_dof_indices(self, direction: str) -> np.ndarray:
        return np.array(
            [self.model.jnt_dofadr[self.model.joint(n).id] for n in self.chain.joints[direction]]
        )


def build_cantilever(
    spec: FlexChainSpec,
    tip_mass_kg: float = 0.0,
    tip_inertia_kg_m2: tuple[float, float, float] = (0.0, 0.0, 0.0),
    physics: PhysicsOptions | None = None,
    gravity: bool = False,
) -> Cantilever:
    """Chain clamped to the world at the origin along +x; the tip body (if any) centred at x = L.

    The damping reference of ``spec`` is set to this tip body, so ``spec.damping_ratio`` is the
    first-mode damping ratio of this exact rig.
    """
    physics = physics or PhysicsOptions()
    if not gravity:
        physics = PhysicsOptions(**{**physics.__dict__, "gravity_m_s2": (0.0, 0.0, 0.0)})
    spec = spec.with_(tip_mass_kg=tip_mass_kg, tip_inertia_kg_m2=tuple(tip_inertia_kg_m2))
    mj = mujoco.MjSpec()
    mj.modelname = "cantilever"
    apply_physics_options(mj, physics)
    chain = add_flex_chain(mj.worldbody, "beam", spec, geom_kwargs={"contype": 0, "conaffinity": 0})
    if tip_mass_kg > 0.0:
        add_tip_body(
            chain, "tip", tip_mass_kg, tip_inertia_kg_m2,
            geom_kwargs={"contype": 0, "conaffinity": 0},
        )
    model = mj.compile()
    last = chain.segment_bodies[-1]
    tip_body = model.body("tip").id if tip_mass_kg > 0.0 else model.body(last).id
    return Cantilever(model, chain, model.site(chain.tip_site).id, tip_body)


_SIGN = {"horizontal": 1.0, "vertical": -1.0, "torsion": 1.0}


def tip_response(cantilever: Cantilever, data: mujoco.MjData, direction: str) -> float:
    """Tip displacement along y (horizontal), z (vertical) or tip twist about x (torsion)."""
    if direction == "horizontal":
        return float(data.site_xpos[cantilever.tip_site_id][1])
    if direction == "vertical":
        return float(data.site_xpos[cantilever.tip_site_id][2])
    rot = data.xmat[cantilever.tip_body_id].reshape(3, 3)
    return float(np.arctan2(rot[2, 1], rot[1, 1]))


def set_tip_load_shape(cantilever: Cantilever, data: mujoco.MjData, direction: str,
                       amp: float) -> None:
    """Set the hinge angles of the static shape under a tip force (torque for torsion).

    Bending hinge i turns by M(x_i) l / EI with M proportional to (L - x_i): the shape is scaled so
    the sum of the angles (the tip rotation) is ``amp``. Torsion hinges all turn by amp / n.
    """
    spec = cantilever.chain.spec
    n, seg = spec.n_segments, spec.segment_length_m
    x = (np.arange(n) + 0.5) * seg
    weights = np.ones(n) if direction == "torsion" else (spec.length_m - x)
    angles = amp * weights / weights.sum()
    data.qpos[cantilever.joint_qpos_indices(direction)] = _SIGN[direction] * angles
    mujoco.mj_forward(cantilever.model, data)


def free_vibration(
    cantilever: Cantilever, direction: str, amp_rad: float, duration_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Release from the tip-load shape and record the tip response every step."""
    model = cantilever.model
    data = mujoco.MjData(model)
    set_tip_load_shape(cantilever, data, direction, amp_rad)
    n = int(round(duration_s / model.opt.timestep))
    t = np.empty(n + 1)
    x = np.empty(n + 1)
    t[0], x[0] = 0.0, tip_response(cantilever, data, direction)
    for k in range(1, n + 1):
        mujoco.mj_step(model, data)
        t[k] = data.time
        x[k] = tip_response(cantilever, data, direction)
    return t, x


def static_tip_deflection_m(spec: FlexChainSpec, direction: str, force_n: float,
                            settle_s: float = 8.0) -> float:
    """Tip displacement of the massive chain under a constant tip force, once at rest.

    The chain is given heavy damping (zeta 0.7) so it settles; the force is applied at the tip
    site as a body force plus the moment that moves it from the CoM to the tip.
    """
    rig = build_cantilever(spec.with_(damping_ratio=0.7))
    m = rig.model
    d = mujoco.MjData(m)
    axis = {"horizontal": 1, "vertical": 2}[direction]
    force = np.zeros(3)
    force[axis] = force_n
    for _ in range(int(settle_s / m.opt.timestep)):
        arm = d.site_xpos[rig.tip_site_id] - d.xipos[rig.tip_body_id]
        d.xfrc_applied[rig.tip_body_id, :3] = force
        d.xfrc_applied[rig.tip_body_id, 3:] = np.cross(arm, force)
        mujoco.mj_step(m, d)
    return float(tip_response(rig, d, direction))
