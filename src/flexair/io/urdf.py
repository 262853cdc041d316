"""A robot Description as URDF, for ROS tools, Foxglove, PyBullet and other viewers.

The URDF is the controller's model (``flexair.model.kinematics``), body for body: a rigid link is
one URDF link (its point masses combined into its inertial, as the controller does); a flexible
link of n model segments is n+1 rigid pieces (half, n-1 full, half) named ``<link>_piece<k>``,
joined by revolute virtual joints about z at the segment middles, with the model's joint names.
Masses, centres of mass, inertia tensors and joint origins are the model's, written with
round-trip precision, so a URDF tool computes the same total mass and forward kinematics.

What URDF cannot say, and this file therefore only states in comments:

- the loop closure (a URDF is a tree: the loop link's tip welded to its target is not a joint),
  so the virtual joints of a loop are independent here, while in flexair they follow from the
  rigid joints through the closure;
- the virtual joints' stiffness (EI / segment length); the limits written for them (+-pi) are
  placeholders, not physical stops;
- the thrusters (drawn as discs on the links that carry them; the gimbals are not joints);
- the floating base (the root link is the base link).
"""

from __future__ import annotations

import math
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from flexair.description import Description, FlexibleLink, Joint
from flexair.model import RobotModel
from flexair.model.kinematics import Body, KinematicModel

VIRTUAL_LIMIT_RAD = math.pi  # URDF needs limits on a revolute joint; virtual joints have none
ROTOR_RADIUS_M = 0.06  # visual only
ROTOR_THICKNESS_M = 0.01


def _num(value: float) -> str:
    """Shortest text that parses back to the same double (exact masses and origins)."""
    value = float(value)
    return "0" if value == 0.0 else repr(value)


def _vec(values) -> str:
    return " ".join(_num(v) for v in values)


def _comment(text: str) -> str:
    """An XML comment of any text: characters XML 1.0 forbids dropped, no ``--`` inside."""
    text = "".join(c for c in text if c in "\t\n\r" or "\x20" <= c <= "\ud7ff"
                   or "\ue000" <= c <= "\ufffd" or c >= "\U00010000")
    while "--" in text:
        text = text.replace("--", "- -")
    return "<!-- " + text + " -->"


def _parent_joint(description: Description, kin: KinematicModel, index: int) -> Joint | None:
    """The description's joint that carries body ``index`` (None for a flexible piece k >= 1)."""
    body = kin.bodies[index]
    if kin.link_base_body.get(body.link) != index:
        return None
    for joint in description.joints:
        if joint.child == body.link:
            return joint
    return None


def _inertial(body: Body) -> list[str]:
    i = body.inertia_kg_m2
    return [
        "    <inertial>",
        f'      <origin xyz="{_vec(body.com_m)}" rpy="0 0 0"/>',
        f'      <mass value="{_num(body.mass_kg)}"/>',
        f'      <inertia ixx="{_num(i[0, 0])}" ixy="{_num(i[0, 1])}" ixz="{_num(i[0, 2])}" '
        f'iyy="{_num(i[1, 1])}" iyz="{_num(i[1, 2])}" izz="{_num(i[2, 2])}"/>',
        "    </inertial>",
    ]


def _box(name: str, length: float, width: float, height: float, material: str) -> list[str]:
    xml = []
    for tag in ("visual", "collision"):
        xml += [
            f"    <{tag} name={quoteattr(name)}>" if tag == "visual" else f"    <{tag}>",
            f'      <origin xyz="{_num(length / 2)} 0 0" rpy="0 0 0"/>',
            f'      <geometry><box size="{_vec((length, width, height))}"/></geometry>',
        ]
        if tag == "visual":
            xml.append(f'      <material name="{material}"/>')
        xml.append(f"    </{tag}>")
    return xml


def _rotor_visuals(description: Description, link: str) -> list[str]:
    xml = []
    for thruster in description.thrusters:
        if thruster.link != link:
            continue
        axis = np.asarray(thruster.axis, dtype=float)
        axis = axis / np.linalg.norm(axis)
        # a cylinder's axis is its z: tilt z onto the thrust axis (roll about x, pitch about y)
        roll = math.asin(max(-1.0, min(1.0, -axis[1])))
        pitch = math.atan2(axis[0], axis[2])
        xml += [
            f"    <visual name={quoteattr(thruster.name)}>",
            f'      <origin xyz="{_vec(thruster.position_m)}" rpy="{_vec((roll, pitch, 0.0))}"/>',
            f'      <geometry><cylinder radius="{_num(ROTOR_RADIUS_M)}" '
            f'length="{_num(ROTOR_THICKNESS_M)}"/></geometry>',
            '      <material name="rotor"/>',
            "    </visual>",
        ]
    return xml


def urdf_text(description: Description, model: RobotModel | None = None) -> str:
    """The URDF document of ``description`` (see the module docstring for what it leaves out)."""
    model = model or RobotModel(description)
    kin = model.kinematics
    lines = [
        '<?xml version="1.0"?>',
        _comment(f"{description.name}: {description.summary}"),
        _comment("Generated by the flexair export command from "
                 f"{Path(description.source).name}; the controller's model, body for body."),
        _comment("Flexible links are chains of rigid pieces joined by revolute virtual joints "
                 "about z at the segment middles (pseudo-rigid-body model); their limits are "
                 "placeholders, their stiffness is given in comments only."),
    ]
    if description.loop is not None:
        loop = description.loop
        lines.append(_comment(
            f"LOOP CLOSURE NOT EXPRESSED: the tip of {loop.link!r} is welded to {loop.target!r} "
            f"at xyz={_vec(loop.origin_m)} rpy={_vec(loop.rpy_rad)} (target frame). URDF is a "
            "tree and cannot close a loop, so the virtual joints of the loop are independent "
            "here; in flexair they follow from the rigid joints through the closure."))
    lines += [
        f"<robot name={quoteattr(description.name)}>",
        '  <material name="rigid"><color rgba="0.25 0.35 0.6 1"/></material>',
        '  <material name="flexible"><color rgba="0.9 0.55 0.1 1"/></material>',
        '  <material name="rotor"><color rgba="0.2 0.2 0.2 0.6"/></material>',
    ]
    for index, body in enumerate(kin.bodies):
        link = description.link(body.link)
        flexible = isinstance(link, FlexibleLink)
        lines.append(f"  <link name={quoteattr(body.name)}>")
        lines += _inertial(body)
        lines += _box(body.name, body.length_m, link.width_m, link.height_m,
                      "flexible" if flexible else "rigid")
        if kin.link_base_body[body.link] == index:
            lines += _rotor_visuals(description, body.link)
        lines.append("  </link>")
        if body.parent >= 0:
            lines += _joint(description, kin, index)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def _joint(description: Description, kin: KinematicModel, index: int) -> list[str]:
    body = kin.bodies[index]
    parent = kin.bodies[body.parent].name
    joint = _parent_joint(description, kin, index)
    rpy = joint.rpy_rad if joint is not None else (0.0, 0.0, 0.0)
    if body.joint < 0:
        name = joint.name if joint is not None else f"{body.name}_weld"
        kind, limit, extra = "fixed", None, None
    elif joint is not None:  # a rigid, position-controlled joint
        name, kind = joint.name, "revolute"
        limit = (joint.lower_rad, joint.upper_rad, joint.max_torque_n_m, joint.max_speed_rad_s)
        extra = None
    else:  # a virtual joint of a flexible link
        name, kind = kin.joint_names[body.joint], "revolute"
        limit = (-VIRTUAL_LIMIT_RAD, VIRTUAL_LIMIT_RAD, 0.0, 0.0)
        stiffness = kin.virtual_stiffness[body.joint - kin.n_rigid]
        extra = _comment(f"virtual joint of flexible link {body.link!r}: stiffness "
                         f"{_num(stiffness)} N m/rad (EI/l); limits are placeholders")
    xml = [extra] if extra else []
    xml += [
        f"  <joint name={quoteattr(name)} type=\"{kind}\">",
        f"    <parent link={quoteattr(parent)}/>",
        f"    <child link={quoteattr(body.name)}/>",
        f'    <origin xyz="{_vec(body.offset_m)}" rpy="{_vec(rpy)}"/>',
    ]
    if limit is not None:
        lower, upper, effort, velocity = limit
        xml += [
            f'    <axis xyz="{_vec(body.axis)}"/>',
            f'    <limit lower="{_num(lower)}" upper="{_num(upper)}" effort="{_num(effort)}" '
            f'velocity="{_num(velocity)}"/>',
        ]
    xml.append("  </joint>")
    return xml


def write_urdf(description: Description, path: str | Path) -> Path:
    """Write ``urdf_text(description)`` to ``path`` (folders created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(urdf_text(description), encoding="utf-8")
    return path


__all__ = ["urdf_text", "write_urdf"]
