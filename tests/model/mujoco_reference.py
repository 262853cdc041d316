"""An independent computation of the model's kinematics and mass properties with MuJoCo.

The MJCF is written here straight from the Description (its own tree walk, not flexair.model's),
with hinge joints at the same places; MuJoCo's forward kinematics then gives body poses and its
``subtree_com`` the CoG, against which the model is checked.
"""

from __future__ import annotations

import mujoco
import numpy as np

from flexair.description import Description, FlexibleLink, RigidLink


def _vec(v) -> str:
    return " ".join(f"{float(x):.12g}" for x in v)


def build_reference(description: Description) -> tuple[mujoco.MjModel, list[str]]:
    children: dict[str, list] = {}
    for joint in description.joints:
        children.setdefault(joint.parent, []).append(joint)
    extra = {}
    for mass in description.masses:
        extra.setdefault(mass.link, []).append(mass)
    joint_order: list[str] = []

    def link_xml(name: str, pos, joint) -> str:
        link = description.link(name)
        joint_xml = ""
        if joint is not None and joint.kind == "revolute":
            joint_xml = f'<joint name="{joint.name}" type="hinge" axis="{_vec(joint.axis)}"/>'
            joint_order.append(joint.name)
        euler = _vec(joint.rpy_rad) if joint is not None else "0 0 0"
        if isinstance(link, RigidLink):
            inner = (
                f'<inertial pos="{_vec(link.com_m)}" mass="{link.mass_kg}" '
                f'diaginertia="{_vec(link.inertia_kg_m2)}"/>'
            )
            for m in extra.get(name, []):
                inner += (
                    f'<body name="{m.name}" pos="{_vec(m.position_m)}">'
                    f'<inertial pos="0 0 0" mass="{m.mass_kg}" diaginertia="1e-12 1e-12 1e-12"/>'
                    "</body>"
                )
            for child in children.get(name, []):
                inner += link_xml(child.child, child.origin_m, child)
            return (
                f'<body name="{name}" pos="{_vec(pos)}" euler="{euler}">{joint_xml}{inner}</body>'
            )
        assert isinstance(link, FlexibleLink)
        n = link.model_segments
        segment = link.length_m / n
        pieces = [segment / 2] + [segment] * (n - 1) + [segment / 2]
        per_length = link.mass_kg / link.length_m
        closing = ""
        tail = ""
        for child in children.get(name, []):
            tail += link_xml(child.child, np.array([pieces[-1], 0, 0]) + child.origin_m, child)
        for k in reversed(range(len(pieces))):
            piece = pieces[k]
            m = per_length * piece
            w, h = link.width_m, link.height_m
            inertia = (
                m * (w * w + h * h) / 12,
                m * (piece**2 + h * h) / 12,
                m * (piece**2 + w * w) / 12,
            )
            hinge = ""
            if k > 0:
                hinge = f'<joint name="{link.joint_names[k - 1]}" type="hinge" axis="0 0 1"/>'
            body_pos = pos if k == 0 else (pieces[k - 1], 0, 0)
            body_euler = euler if k == 0 else "0 0 0"
            body_joint = joint_xml if k == 0 else hinge
            tip_site = (
                f'<site name="tip" pos="{_vec((piece, 0, 0))}"/>'
                if (k == len(pieces) - 1 and description.loop and description.loop.link == name)
                else ""
            )
            closing = (
                f'<body name="{name}_{k}" pos="{_vec(body_pos)}" euler="{body_euler}">'
                f'{body_joint}<inertial pos="{piece / 2} 0 0" mass="{m}" '
                f'diaginertia="{_vec(inertia)}"/>{tip_site}{closing or tail}</body>'
            )
        return closing

    root = link_xml(description.base_link, (0, 0, 0), None)
    xml = f'<mujoco><compiler angle="radian"/><worldbody>{root}</worldbody></mujoco>'
    model = mujoco.MjModel.from_xml_string(xml)
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(model.njnt)]
    return model, names


def reference_mass_properties(description: Description, joint_angles: dict[str, float]):
    """(total mass, CoG, inertia about the CoG, MjData) computed by MuJoCo."""
    model, names = build_reference(description)
    data = mujoco.MjData(model)
    for i, name in enumerate(names):
        data.qpos[model.jnt_qposadr[i]] = joint_angles.get(name, 0.0)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    masses = model.body_mass
    total = float(masses.sum())
    cog = (masses[:, None] * data.xipos).sum(axis=0) / total
    inertia = np.zeros((3, 3))
    for b in range(model.nbody):
        R = data.ximat[b].reshape(3, 3)
        d = data.xipos[b] - cog
        inertia += R @ np.diag(model.body_inertia[b]) @ R.T
        inertia += masses[b] * (d @ d * np.eye(3) - np.outer(d, d))
    return total, cog, inertia, model, data
