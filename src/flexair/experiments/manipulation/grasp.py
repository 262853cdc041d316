"""Paper Sec. VI-D/E: grasping objects inside the loop-link's O shape, then lifting them.

The robot rests on the ground around the object(s); it takes off to a low hover (the paper:
"after achieving hovering"), closes the rigid joints q1 = q3 upward so the loop tightens on the
object and the flexible link conforms to it, then lifts and holds. The object's mass is added to
the controller's model beforehand (a point mass at the object's expected position in the base
frame), as in the paper; the plant carries the real object as a free body held by contact only.
One deviation, for a reason: the mass enters the model once the grasp is closed,
``MASS_KNOWN_BEFORE_LIFT_S`` before the lift, not at takeoff. With it from takeoff the robot
hovers with the object's weight as surplus thrust until the height integrator has absorbed it,
which lifts the link plane over the top of the object before the grasp closes (seen with
0.68 kg); the paper's robot hovered higher above its objects.

Measured: success (every object's bottom above ``LIFT_OK_M`` at the end of the hold and the
robot still flying), contacts between robot and object (count of contact points and of distinct
robot geoms, flexible-link geoms among them, spread = largest distance between two contact
points), contact normal force, and slip = how far the object moves in the robot's base frame
during the hold. ``grasp-bag`` (the paper's plastic bag with a loose bottle) is approximated by
a rigid thin-walled open-top box with a free capsule inside it; see ``bag_case``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np

from flexair.control import ControllerSettings
from flexair.description import load_robot
from flexair.experiments.manipulation.common import (
    NOT_REPRODUCED,
    PARTIAL,
    REPRODUCED,
    out_path,
    seeds_for,
    status_cell,
    worst_over_seeds,
)
from flexair.experiments.manipulation.flight import (
    FlightPlan,
    Grip,
    fly,
    vertical_profile,
    with_payload,
    without_thruster,
)
from flexair.log import AllocationCode
from flexair.report import Report
from flexair.report.figures import new_figure
from flexair.sim.flexbag import BAG_PHYSICS, PREFIX, FlexBag, bag_vertices
from flexair.sim.physics import PhysicsOptions
from flexair.sim.plant import PlantOptions
from flexair.sim.world import WORLD_CONTACT, WorldObject

LIFT_OK_M = 0.2  # object bottom above the ground at the end of the hold
SLIP_OK_M = 0.05
HOVER_RISE_M = 0.04
TAKEOFF_S = (0.5, 2.0)
CLOSE_AT_S = 3.0
CLOSE_TO_RAD = 1.5  # commanded q1 = q3 (the paper's morphing angle)
LIFT_M = 0.5
LIFT_DURATION_S = 3.0
MASS_KNOWN_BEFORE_LIFT_S = 1.0  # the object's mass enters the model this long before the lift
# The grasp is a *stall* grasp (``flight.Grip`` without a force): q1 = q3 are commanded toward
# ``close_joints`` and stop where the object pushes back with the servos' torque limit (the
# robot file's max_torque_n_m, 31.8 N m CHOSEN there), as the paper's position-controlled
# joints do. The former rule (hold once the summed contact force reaches 2 m g / mu) assumed
# two opposed contacts; the loop touches an object at 3-6 points with non-opposed normals whose
# in-plane balance takes most of each friction cone (683 g, seed 0: 19 N of tangential force at
# the contacts for a 6.7 N weight, link1's contact at mu), so the object slid out at 683 g
# and the L (11 N target) was never lifted. MuJoCo combines the two surfaces' friction by
# their maximum (0.8 box vs 0.6 robot), not the lower.
# MuJoCo's soft friction creeps under a sustained tangential load at the default impratio of 1
# (a held object slides slowly out of a grip that holds it well inside its friction cone);
# a frictional-to-normal impedance ratio > 1 (elliptic cones) makes friction stiff. Grasps fly
# with it (CHOSEN: 10); the other scenarios keep the default.
GRASP_PHYSICS = PhysicsOptions(impratio=10.0)


@dataclass(frozen=True)
class GraspCase:
    name: str
    title: str
    objects: tuple[WorldObject, ...]
    paper_outcome: str
    close_s: float = 6.0  # from CLOSE_AT_S to the lift
    # the joints the grasp closes and how far at most (the grip force stops them before)
    close_joints: tuple[tuple[str, float], ...] = (("q1", CLOSE_TO_RAD), ("q3", CLOSE_TO_RAD))
    # extra box geoms rigidly attached to an object's body, to build compound shapes (an L):
    # (object name, half sizes, offset from the object's centre, mass kg)
    extra_boxes: tuple[tuple[str, tuple[float, float, float], tuple[float, float, float],
                             float], ...] = ()
    # a soft bag (flex film) holding the objects: they must still be inside it at the end of
    # the hold (inside its vertices' bounding box)
    soft_bag: FlexBag | None = None
    # a static block the objects rest on (None: the ground); lifting is measured from its top
    support: WorldObject | None = None

    @property
    def rest_height_m(self) -> float:
        """Height of the surface the objects rest on before the grasp (0: the ground)."""
        if self.support is None:
            return 0.0
        return float(self.support.position_m[2] + self.support.size_m[2])


def box_case(mass_kg: float = 0.3) -> GraspCase:
    """A 0.88 x 0.35 x 0.30 m, 0.3 kg carton inside the O (ground frame = base frame at rest).

    Sized to the loop: closing q1 = q3 from 1.0 to 1.5 rad moves the rigid side about 0.13 m
    inward while the flexible side gives about 0.09 m outward (q2's servo is back-driven, see
    the report), so the box spans the O with 1 cm (flexible side) and 4.5 cm (rigid side) gaps.
    """
    box = WorldObject("box", "box", (0.44, 0.175, 0.15), (0.14, 0.425, 0.15), mass_kg=mass_kg,
                      rgba=(0.8, 0.6, 0.3, 1.0))
    return GraspCase("grasp-box", "Grasping a rectangular box", (box,),
                     "a rectangular box was grasped and held (Fig. hold_various_objects (d))")


def multi_case() -> GraspCase:
    """Three boxes of different sizes, 388 g in total, in a row across the O (2 mm apart)."""
    boxes = (
        WorldObject("box_a", "box", (0.14, 0.12, 0.13), (-0.16, 0.43, 0.13), mass_kg=0.13,
                    rgba=(0.8, 0.5, 0.3, 1.0)),
        WorldObject("box_b", "box", (0.139, 0.16, 0.15), (0.121, 0.42, 0.15), mass_kg=0.15,
                    rgba=(0.5, 0.7, 0.3, 1.0)),
        WorldObject("box_c", "box", (0.159, 0.10, 0.14), (0.421, 0.41, 0.14), mass_kg=0.108,
                    rgba=(0.3, 0.5, 0.8, 1.0)),
    )
    # q1 = q3 commanded to 2.0 rad: the joints stall against the boxes (at 1.5 rad, the grasp
    # case's command, the row of boxes is touched but not squeezed enough to lift)
    return GraspCase("multi-object", "Multi-object grasping (three boxes, 388 g)", boxes,
                     "three boxes of different sizes (388 g) grasped together and lifted",
                     close_joints=(("q1", 2.0), ("q3", 2.0)))


def l_case() -> GraspCase:
    """An L of two boxes (one rigid body, 0.35 kg): a bar across the O and a leg off its end."""
    bar = WorldObject("lshape", "box", (0.44, 0.10, 0.15), (0.14, 0.35, 0.15), mass_kg=0.25,
                      rgba=(0.6, 0.4, 0.7, 1.0))
    leg = ("lshape", (0.10, 0.09, 0.15), (0.20, 0.19, 0.0), 0.10)
    return GraspCase("grasp-l-shape", "Grasping an L-shaped object", (bar,),
                     "L-shaped objects were grasped and held (Fig. hold_various_objects (b)(c))",
                     close_joints=(("q1", 2.0), ("q3", 2.0)),  # stalls against the L at ~1.66
                     extra_boxes=(leg,))


BAG_MASS_KG = 0.05
BOTTLE_MASS_KG = 0.5
BAG_SIZE_M = (0.70, 0.22, 0.12)  # the closed bag's edge lengths (collapsed: about the O's size)
# The bag lies on a block: a film bag collapses to its bottle's height (0.09 m), below the
# link plane (0.10-0.14 m above the ground with the robot on its legs, 0.04 m more in the
# grasp's hover), so on the ground the loop passes over it (seen: a 0.3 N grip at q1 = q3 =
# 1.87 rad). CHOSEN: a 0.10 m block of the bag's footprint under it (inside the O; the links
# pass 3-4 cm over its top in the grasp's hover and close on the bag). A narrower block let
# the film drape over its edges and the bottle roll off. The lift is measured from its top.
SUPPORT_HEIGHT_M = 0.10
BAG_CENTRE_M = (0.14, 0.425, SUPPORT_HEIGHT_M + 0.07)
BAG_COUNT = (8, 3, 3)  # film vertices along each edge
BOTTLE_RADIUS_M = 0.04
BOTTLE_HALF_LENGTH_M = 0.09  # cylindrical part; 0.26 m long in all


def bag_case(seed: int = 0, close_rad: float = 2.0) -> GraspCase:
    """A 0.05 kg plastic bag closed around a loose 0.5 kg bottle lying at a random place in it.

    The bag is a soft film (``flexair.sim.flexbag``: a closed 0.70 x 0.22 x 0.12 m box of flex
    triangles with inextensible edges and no bending stiffness) that settles, drapes over the
    bottle and crumples when the loop closes on it. The bottle is a free capsule (0.08 m across,
    0.26 m long) at a seeded random position and yaw inside it, held only by contact with the
    film, so it can roll and slide inside the bag; its slip in the robot's base frame is
    measured like the bag's (the bag's position: its vertices' centroid). q1 = q3 close toward
    ``close_rad`` until the grip force.
    """
    rng = np.random.default_rng(seed)
    sx, sy, sz = BAG_SIZE_M
    cx, cy, cz = BAG_CENTRE_M
    bag = FlexBag("bag", BAG_SIZE_M, BAG_CENTRE_M, mass_kg=BAG_MASS_KG, count=BAG_COUNT)
    yaw = float(rng.uniform(-0.6, 0.6))
    reach = (BOTTLE_HALF_LENGTH_M + BOTTLE_RADIUS_M) * abs(np.cos(yaw)) + BOTTLE_RADIUS_M
    x = cx + float(rng.uniform(-1.0, 1.0)) * max(sx / 2 - reach - 0.02, 0.0)
    span_y = (BOTTLE_HALF_LENGTH_M + BOTTLE_RADIUS_M) * abs(np.sin(yaw)) + BOTTLE_RADIUS_M
    y = cy + float(rng.uniform(-1.0, 1.0)) * max(sy / 2 - span_y - 0.02, 0.0)
    bottle = WorldObject("bottle", "capsule", (BOTTLE_RADIUS_M, BOTTLE_HALF_LENGTH_M),
                         (float(x), float(y), cz - sz / 2 + bag.radius_m + BOTTLE_RADIUS_M
                          + 0.01),
                         rpy_rad=(0.0, float(np.pi / 2), yaw), mass_kg=BOTTLE_MASS_KG,
                         friction=0.5, rgba=(0.3, 0.6, 0.9, 1.0))
    block = WorldObject("bag_support", "box", (sx / 2, sy / 2, SUPPORT_HEIGHT_M / 2),
                        (cx, cy, SUPPORT_HEIGHT_M / 2), rgba=(0.5, 0.5, 0.5, 1.0))
    return GraspCase("grasp-bag", "Grasping a bag holding a loose bottle", (bottle,),
                     "a plastic bag containing a randomly placed plastic bottle was grasped "
                     "(Fig. hold_various_objects (a))", soft_bag=bag, support=block,
                     close_joints=(("q1", close_rad), ("q3", close_rad)))


def _extra_geoms_hook(case: GraspCase):
    """A spec hook adding the case's extra boxes to their objects' bodies (or None)."""
    if not case.extra_boxes:
        return None
    colours = {o.name: list(o.rgba) for o in case.objects}

    def hook(spec) -> None:
        for k, (name, half, offset, mass) in enumerate(case.extra_boxes):
            spec.body(name).add_geom(name=f"{name}_geom{k + 2}", type=mujoco.mjtGeom.mjGEOM_BOX,
                                     size=list(half), pos=list(offset), mass=float(mass),
                                     friction=[0.8, 0.005, 0.0001], rgba=colours[name],
                                     **WORLD_CONTACT)

    return hook


def _object_of(contact_name: str) -> str:
    """The object a contact's other side belongs to: a geom ``NAME_geom[k]`` or a bag's flex."""
    name = contact_name.split("_geom")[0]
    return name[len(PREFIX):] if name.startswith(PREFIX) else name


def _bottoms(plant, names: Sequence[str]) -> np.ndarray:
    m, d = plant.model, plant.data
    out = []
    for name in names:
        g = m.geom(f"{name}_geom").id
        rot = d.geom_xmat[g].reshape(3, 3)
        size = m.geom_size[g]
        kind = m.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            depth = size[0]
        elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:  # the axis is the geom's z
            depth = size[0] + size[1] * abs(rot[2, 2])
        elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
            depth = size[0] * np.sqrt(max(1.0 - rot[2, 2] ** 2, 0.0)) + size[1] * abs(rot[2, 2])
        else:  # box
            depth = np.abs(rot[2, :]) @ size
        out.append(float(d.geom_xpos[g][2] - depth))
    return np.array(out)


def run_grasp(case: GraspCase, out_dir: str | Path, quick: bool = False, seed: int = 0,
              remove_thrusters: tuple[str, ...] = ()) -> dict:
    """Fly the grasp-and-lift of ``case``; returns measurements and the verdict."""
    out_path(out_dir, case.name)
    full = load_robot("loop-link")
    for name in remove_thrusters:
        full = without_thruster(full, name)
    bag = case.soft_bag
    names = ([bag.name] if bag else []) + [o.name for o in case.objects]
    parts = [(np.array(o.position_m), o.mass_kg or 0.0) for o in case.objects]
    if bag:
        parts.append((np.array(bag.centre_m), bag.mass_kg))
    by_name = {o.name: o for o in case.objects}
    parts += [(np.array(by_name[n].position_m) + np.array(off), mass)
              for n, _, off, mass in case.extra_boxes]
    total = float(sum(mass for _, mass in parts))
    com = np.sum([p * mass for p, mass in parts], axis=0) / max(total, 1e-9)
    model = with_payload(full, full.base_link, (com[0], com[1], com[2] - 0.12), total,
                         name=case.name)
    hold_s = 2.0 if quick else 5.0
    lift_at = CLOSE_AT_S + case.close_s
    duration = lift_at + LIFT_DURATION_S + hold_s
    servo_torque = {j.name: j.max_torque_n_m for j in full.rigid_joints}
    plan = FlightPlan(duration, vertical_profile(((TAKEOFF_S[0], TAKEOFF_S[1], HOVER_RISE_M),
                                                  (lift_at, LIFT_DURATION_S, LIFT_M))),
                      start_on_ground=True,
                      objects=case.objects + ((case.support,) if case.support else ()),
                      model_switch_s=lift_at - MASS_KNOWN_BEFORE_LIFT_S,
                      grip=Grip(CLOSE_AT_S, case.close_joints),
                      grip_names=(PREFIX + bag.name,) if bag else ())
    inside_names = [o.name for o in case.objects] if bag else []

    def positions(plant) -> np.ndarray:
        d = plant.data
        out = [d.xpos[plant.model.body(o.name).id] for o in case.objects]
        if bag:
            out.insert(0, bag_vertices(plant.model, d, bag.name).mean(axis=0))
        return np.array(out)

    def hook(t: float, plant) -> dict:
        d = plant.data
        base = plant.built.base_body
        rot = d.xmat[base].reshape(3, 3)
        where = positions(plant)
        rel = (where - d.xpos[base]) @ rot
        contacts = [c for c in plant.contact_forces() if _object_of(c.other_geom) in names]
        points = np.array([c.position_m for c in contacts]) if contacts else np.zeros((0, 3))
        spread = (float(np.max(np.linalg.norm(points[:, None] - points[None], axis=2)))
                  if len(points) > 1 else 0.0)
        geoms = {c.robot_geom for c in contacts}
        force = float(sum(np.linalg.norm(c.force_on_robot_n) for c in contacts))
        extra = {}
        bottoms = _bottoms(plant, [o.name for o in case.objects])
        if bag:
            film = bag_vertices(plant.model, d, bag.name)
            inside = [bool(np.all((p >= film.min(axis=0)) & (p <= film.max(axis=0))))
                      for p in where[1:]]
            extra["in_container"] = (where[1:] - where[0]).reshape(-1)  # from the bag's centroid
            extra["inside_container"] = np.array(inside, dtype=float)
            bottoms = np.concatenate([[film[:, 2].min() - bag.radius_m], bottoms])
        by_object = [sum(_object_of(c.other_geom) == n for c in contacts) for n in names]
        return {**extra, "object_rel_base": rel.reshape(-1),
                "object_bottom": bottoms,
                "n_contacts_by_object": np.array(by_object, dtype=float),
                "n_contacts": len(contacts), "n_contact_geoms": len(geoms),
                "n_flex_contact_geoms": sum(g.startswith(("flex", "thrust5")) for g in geoms),
                "contact_spread_m": spread, "contact_force_n": force}

    options = (PlantOptions(spec_hook=bag.spec_hook(_extra_geoms_hook(case)),
                            physics=replace(BAG_PHYSICS, impratio=GRASP_PHYSICS.impratio))
               if bag else PlantOptions(spec_hook=_extra_geoms_hook(case), physics=GRASP_PHYSICS))
    result = fly(full, plan, ControllerSettings.from_description(model), seed=seed, hook=hook,
                 plant_options=options, model_after=model)
    log = result.log
    t = log.array("t")
    rel = log.array("object_rel_base").reshape(len(t), len(names), 3)
    bottom = log.array("object_bottom")
    hold = t >= lift_at + LIFT_DURATION_S
    grasped = (t >= lift_at - 0.5) & (t < lift_at)
    rest = case.rest_height_m
    lifted = bool(result.status == "ok" and hold.any()
                  and bottom[hold][-1].min() - rest > LIFT_OK_M)
    slip_by_object = (np.max(np.linalg.norm(rel[hold] - rel[grasped][-1], axis=2), axis=0)
                      if hold.any() and grasped.any() else None)
    slip = float(slip_by_object.max()) if slip_by_object is not None else None
    inside_end = motion_inside = None
    if bag and len(t):
        held = log.array("in_container").reshape(len(t), len(inside_names), 3)
        inside_end = bool(np.all(log.array("inside_container").reshape(
            len(t), len(inside_names))[-1] > 0.5))
        if hold.any() and grasped.any():
            motion_inside = float(np.max(np.linalg.norm(held[hold] - held[grasped][-1], axis=2)))
    during = hold if hold.any() else t >= lift_at
    n_contacts = log.array("n_contacts")
    measurements = {
        "robot_status": result.status,
        "robot_reason": result.reason,
        "grip_force_hold_median_n": float(np.median(log.array("grip_force_n")[during]))
        if during.any() else None,
        "flown_s": result.duration_s,
        "object_mass_kg": total,
        "lifted_and_held": lifted,
        "object_bottom_end_m": bottom[-1].tolist() if len(t) else None,
        "hold_s": hold_s,
        "slip_m": slip,
        "objects": names,
        "slip_by_object_m": slip_by_object.tolist() if slip_by_object is not None else None,
        "contacts_by_object_hold_median": np.median(
            log.array("n_contacts_by_object").reshape(len(t), len(names))[during], axis=0
        ).tolist() if during.any() else None,
        "slip_before_lift_m": (float(np.max(np.linalg.norm(rel[grasped] - rel[0], axis=2)))
                               if grasped.any() else None),
        "contacts_at_grasp": int(n_contacts[grasped][-1]) if grasped.any() else None,
        "contact_force_at_grasp_n": float(np.median(log.array("contact_force_n")[grasped]))
        if grasped.any() else None,
        "contacts_hold_median": float(np.median(n_contacts[during])) if during.any() else None,
        "contact_geoms_hold_median": float(np.median(log.array("n_contact_geoms")[during]))
        if during.any() else None,
        "flex_contact_geoms_hold_median": float(np.median(
            log.array("n_flex_contact_geoms")[during])) if during.any() else None,
        "contact_spread_hold_m": float(np.median(log.array("contact_spread_m")[during]))
        if during.any() else None,
        "contact_force_hold_n": float(np.median(log.array("contact_force_n")[during]))
        if during.any() else None,
        "object_rise_m": float(np.mean(bottom[-1] - bottom[0])) if len(t) else None,
        "object_lift_max_m": float(bottom.min(axis=1).max()) - rest if len(t) else None,
        "rest_height_m": rest,
        "robot_base_rise_m": float(log.array("position_true")[-1, 2]
                                   - log.array("position_true")[grasped][-1, 2])
        if grasped.any() else None,
        "joints_at_grasp_rad": log.array("joints_measured")[grasped][-1].tolist()
        if grasped.any() else None,
        "max_tilt_rad": float(log.array("tilt_true").max()) if len(t) else None,
        "saturated_fraction": (float(np.mean(log.array("alloc_status")
                                             == AllocationCode.SATURATED)) if len(t) else None),
    }
    if bag:
        measurements["contained"] = inside_names
        measurements["inside_container_end"] = inside_end
        measurements["motion_in_container_hold_m"] = motion_inside
    grade, reason = grasp_verdict(measurements)
    series = {"t": t.tolist(), "object_bottom": bottom.min(axis=1).tolist(),
              "cog_z": log.array("cog_true")[:, 2].tolist(),
              "n_contacts": n_contacts.tolist(),
              "contact_force": log.array("contact_force_n").tolist(),
              "slip": (np.linalg.norm(rel - rel[grasped][-1], axis=2).max(axis=1).tolist()
                       if grasped.any() else [])}
    return {"name": case.name, "title": case.title, "status": "ok",
            "criterion": ("grasp: " + ", ".join(f"{n} closed toward {a:g} rad until its "
                                                f"servo stalls ({servo_torque[n]:g} N m)"
                                                for n, a in case.close_joints) + "; "
                          f"lifted: every object's bottom > {LIFT_OK_M} m above the surface it "
                          f"rested on ({rest:g} m) at "
                          f"the end of a {hold_s:g} s hold, robot not failed"
                          + (f", {', '.join(inside_names)} still inside {bag.name}"
                             if bag else "")
                          + f"; held without slip: every object's displacement in the base "
                          f"frame during the hold < {SLIP_OK_M} m"),
            "paper_outcome": case.paper_outcome, "simulation_outcome": reason,
            "verdict": grade, "reason": reason, "measurements": measurements,
            "lift_at_s": lift_at, "series": series, "quick": quick}


def grasp_verdict(m: dict) -> tuple[str, str]:
    """Reproduced: lifted, held and no slip beyond SLIP_OK_M; partial: lifted but slipping."""
    if m["robot_status"] != "ok":
        return NOT_REPRODUCED, f"the robot failed ({m['robot_reason']}) at {m['flown_s']:.1f} s"
    if not m["lifted_and_held"]:
        highest = m.get("object_lift_max_m")
        if highest is not None and highest > LIFT_OK_M:
            return NOT_REPRODUCED, (f"the object was lifted ({highest:.2f} m above its rest) but "
                                    "dropped out of the grasp before the end of the hold")
        text = "the object was not lifted (it stayed where it rested)"
        if m.get("joints_at_grasp_rad") and m.get("contact_force_at_grasp_n") is not None:
            text += (f": the loop had closed to q = "
                     f"{', '.join(f'{q:.2f}' for q in m['joints_at_grasp_rad'])} rad with "
                     f"{m['contact_force_at_grasp_n']:.1f} N of contact force on it before "
                     "the lift")
        return NOT_REPRODUCED, text
    if m.get("inside_container_end") is False:
        return NOT_REPRODUCED, (f"lifted, but {', '.join(m['contained'])} ended outside the "
                                "container")
    if m["slip_m"] is None or m["slip_m"] > SLIP_OK_M:
        return PARTIAL, f"lifted, but the object slipped {m['slip_m']:.3f} m in the grasp"
    return REPRODUCED, (f"lifted and held; slip {m['slip_m'] * 1000:.1f} mm, "
                        f"{m['contacts_hold_median']:.0f} contact points on "
                        f"{m['contact_geoms_hold_median']:.0f} robot geoms "
                        f"({m['flex_contact_geoms_hold_median']:.0f} on the flexible section)")


def run_over_seeds(case: GraspCase, out_dir: str | Path, quick: bool = False) -> dict:
    seeds = seeds_for(quick)
    return worst_over_seeds([run_grasp(case, out_dir, quick, seed=seed) for seed in seeds],
                            seeds)


def run_grasp_box(out_dir: str | Path, quick: bool = False) -> dict:
    return run_over_seeds(box_case(), out_dir, quick)


def run_multi_object(out_dir: str | Path, quick: bool = False) -> dict:
    return run_over_seeds(multi_case(), out_dir, quick)


def run_grasp_l_shape(out_dir: str | Path, quick: bool = False) -> dict:
    return run_over_seeds(l_case(), out_dir, quick)


_RANK = {NOT_REPRODUCED: 0, PARTIAL: 1, REPRODUCED: 2}


def run_grasp_bag(out_dir: str | Path, quick: bool = False,
                  seeds: Sequence[int] | None = None) -> dict:
    """The bag with a loose bottle, for several random bottle placements (seed = placement and
    sensor noise; the scenarios' seeds).

    The first placement's flight is the result's measurements and figure; the verdict is the
    worst over all placements (the paper's bottle was placed at random, so one lucky placement
    is not enough). Quick: the first placement only.
    """
    seeds = tuple(seeds) if seeds is not None else seeds_for(quick)
    if not seeds:
        raise ValueError("at least one bottle placement (seed) is needed")
    runs = []
    for seed in seeds:
        case = bag_case(seed)
        result = run_grasp(case, out_dir, quick, seed=seed)
        m = result["measurements"]
        bottle = case.objects[0]
        runs.append({"seed": seed, "bottle_xy_m": [float(v) for v in bottle.position_m[:2]],
                     "bottle_yaw_rad": float(bottle.rpy_rad[2]), "verdict": result["verdict"],
                     "reason": result["reason"], "lifted_and_held": m["lifted_and_held"],
                     "slip_bag_m": m["slip_by_object_m"][0] if m["slip_by_object_m"] else None,
                     "slip_bottle_m": m["slip_by_object_m"][1] if m["slip_by_object_m"] else None,
                     "bottle_motion_in_bag_m": m["motion_in_container_hold_m"],
                     "bottle_inside_bag_end": m["inside_container_end"],
                     "contacts_hold_median": m["contacts_hold_median"],
                     "max_tilt_rad": m["max_tilt_rad"]})
        if len(runs) == 1:
            first = result
    worst = min(runs, key=lambda r: _RANK[r["verdict"]])
    counts = {v: sum(r["verdict"] == v for r in runs) for v in _RANK}
    tally = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
    reason = (f"{len(runs)} bottle placement(s): {tally}; worst (seed {worst['seed']}): "
              f"{worst['reason']}")
    approximation = ("the bag is a closed film of flex triangles (0.05 kg, inextensible edges, "
                     "no bending stiffness) that drapes and crumples; the bottle is a loose free "
                     "capsule (0.5 kg) inside it")
    return {**first, "verdict": worst["verdict"], "reason": reason,
            "simulation_outcome": reason, "placements": runs, "approximation": approximation,
            "criterion": first["criterion"] + "; for every bottle placement flown (verdict = "
                                              "the worst)"}


def report_grasp_bag(report: Report, result: dict) -> None:
    report_grasp(report, result)
    report.paragraph(f"Approximation: {result['approximation']}. The table and figure above are "
                     f"the first placement's flight.")
    keys = ("seed", "bottle_xy_m", "bottle_yaw_rad", "verdict", "slip_bag_m", "slip_bottle_m",
            "bottle_motion_in_bag_m", "bottle_inside_bag_end", "max_tilt_rad")

    def cell(v):
        if v is None:
            return "-"
        if isinstance(v, list):
            return ", ".join(f"{x:.3g}" for x in v)
        return f"{v:.3g}" if isinstance(v, float) else v

    report.table([k.replace("_", " ") for k in keys],
                 [[cell(r[k]) for k in keys] for r in result["placements"]],
                 caption="Grasping the bag: every bottle placement flown")


def report_grasp(report: Report, result: dict) -> None:
    m = result["measurements"]
    report.heading(f"{result['title']} (paper Sec. VI-D/E)", 2)
    report.paragraph(f"Paper: {result['paper_outcome']}. Criterion: {result['criterion']}.")
    report.status(status_cell(result["verdict"]).state, result["verdict"], result["reason"])
    rows = [[k.replace("_", " "), v if not isinstance(v, list) else
             ", ".join(x if isinstance(x, str) else f"{x:.3g}" for x in v)]
            for k, v in m.items()]
    report.table(["measurement", "value"], [[k, "-" if v is None else v] for k, v in rows],
                 caption=f"{result['title']}: measurements")
    report.figure(_figure(result), result["name"],
                  "Object bottom height and CoG height, contact count and force, slip")


def _figure(result: dict):
    s = result["series"]
    t = np.array(s["t"])
    figure, axes = new_figure(3, 1, figsize=(9.0, 7.0))
    axes[0, 0].plot(t, s["cog_z"], label="robot CoG z")
    axes[0, 0].plot(t, s["object_bottom"], label="object bottom z")
    axes[0, 0].set_ylabel("height (m)")
    axes[0, 0].legend(fontsize=8)
    axes[1, 0].plot(t, s["n_contacts"], color="k", label="contact points")
    twin = axes[1, 0].twinx()
    twin.plot(t, s["contact_force"], color="tab:red", lw=0.8, label="force (N)")
    axes[1, 0].set_ylabel("contact points")
    twin.set_ylabel("total contact force (N)")
    if len(s["slip"]):
        axes[2, 0].plot(t, np.array(s["slip"]) * 1000.0)
    axes[2, 0].set_ylabel("object motion in base frame (mm)")
    axes[2, 0].set_xlabel("time (s)")
    for ax in axes[:, 0]:
        ax.axvline(CLOSE_AT_S, color="0.5", ls="--", lw=0.8)
        ax.axvline(result["lift_at_s"], color="0.5", ls=":", lw=0.8)
        ax.grid(alpha=0.3)
    return figure
