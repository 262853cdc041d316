"""Paper Sec. VI-D/E: grasping objects inside the loop-link's O shape, then lifting them.

The robot rests on the ground around the object(s); it takes off to a low hover (the paper:
"after achieving hovering"), closes the rigid joints q1 = q3 upward so the loop tightens on the
object and the flexible link conforms to it, then lifts and holds. The object's mass is added to
the controller's model beforehand (a point mass at the object's expected position in the base
frame), as in the paper; the plant carries the real object as a free body held by contact only.

Measured: success (every object's bottom above ``LIFT_OK_M`` at the end of the hold and the
robot still flying), contacts between robot and object (count of contact points and of distinct
robot geoms, flexible-link geoms among them, spread = largest distance between two contact
points), contact normal force, and slip = how far the object moves in the robot's base frame
during the hold.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexair.control import ControllerSettings
from flexair.description import load_robot
from flexair.experiments.manipulation.common import (
    NOT_REPRODUCED,
    PARTIAL,
    REPRODUCED,
    out_path,
    status_cell,
)
from flexair.experiments.manipulation.flight import (
    FlightPlan,
    fly,
    vertical_profile,
    with_payload,
)
from flexair.report import Report
from flexair.report.figures import new_figure
from flexair.sim.world import WorldObject

LIFT_OK_M = 0.2  # object bottom above the ground at the end of the hold
SLIP_OK_M = 0.05
HOVER_RISE_M = 0.04
TAKEOFF_S = (0.5, 2.0)
CLOSE_AT_S = 3.0
CLOSE_TO_RAD = 2.0  # commanded q1 = q3; the object stops the joints before
LIFT_M = 0.5
LIFT_DURATION_S = 3.0


@dataclass(frozen=True)
class GraspCase:
    name: str
    title: str
    objects: tuple[WorldObject, ...]
    paper_outcome: str
    close_s: float = 6.0  # from CLOSE_AT_S to the lift
    close_to_rad: float = CLOSE_TO_RAD


def box_case() -> GraspCase:
    """A 0.6 x 0.4 x 0.2 m, 0.3 kg box (a light carton) inside the O."""
    box = WorldObject("box", "box", (0.30, 0.20, 0.10), (0.05, 0.40, 0.10), mass_kg=0.3,
                      rgba=(0.8, 0.6, 0.3, 1.0))
    return GraspCase("grasp-box", "Grasping a rectangular box", (box,),
                     "a rectangular box was grasped and held (Fig. hold_various_objects (d))")


def _bottoms(plant, names: Sequence[str]) -> np.ndarray:
    m, d = plant.model, plant.data
    out = []
    for name in names:
        g = m.geom(f"{name}_geom").id
        rot = d.geom_xmat[g].reshape(3, 3)
        out.append(float(d.geom_xpos[g][2] - np.abs(rot[2, :]) @ m.geom_size[g]))
    return np.array(out)


def run_grasp(case: GraspCase, out_dir: str | Path, quick: bool = False, seed: int = 0) -> dict:
    """Fly the grasp-and-lift of ``case``; returns measurements and the verdict."""
    out_path(out_dir, case.name)
    full = load_robot("loop-link")
    names = [o.name for o in case.objects]
    total = float(sum(o.mass_kg or 0.0 for o in case.objects))
    com = np.sum([np.array(o.position_m) * (o.mass_kg or 0.0) for o in case.objects],
                 axis=0) / max(total, 1e-9)
    model = with_payload(full, full.base_link, (com[0], com[1], com[2] - 0.12), total,
                         name=case.name)
    hold_s = 2.0 if quick else 5.0
    lift_at = CLOSE_AT_S + case.close_s
    duration = lift_at + LIFT_DURATION_S + hold_s
    plan = FlightPlan(duration, vertical_profile(((TAKEOFF_S[0], TAKEOFF_S[1], HOVER_RISE_M),
                                                  (lift_at, LIFT_DURATION_S, LIFT_M))),
                      joint_moves=((CLOSE_AT_S, {"q1": case.close_to_rad,
                                                  "q3": case.close_to_rad}),),
                      start_on_ground=True, objects=case.objects)
    body_ids: list[int] = []

    def hook(t: float, plant) -> dict:
        if not body_ids:
            body_ids.extend(plant.model.body(n).id for n in names)
        d = plant.data
        base = plant.built.base_body
        rot = d.xmat[base].reshape(3, 3)
        rel = np.array([rot.T @ (d.xpos[b] - d.xpos[base]) for b in body_ids])
        contacts = [c for c in plant.contact_forces()
                    if c.other_geom.removesuffix("_geom") in names]
        points = np.array([c.position_m for c in contacts]) if contacts else np.zeros((0, 3))
        spread = (float(np.max(np.linalg.norm(points[:, None] - points[None], axis=2)))
                  if len(points) > 1 else 0.0)
        geoms = {c.robot_geom for c in contacts}
        force = float(sum(np.linalg.norm(c.force_on_robot_n) for c in contacts))
        return {"object_rel_base": rel.reshape(-1), "object_bottom": _bottoms(plant, names),
                "n_contacts": len(contacts), "n_contact_geoms": len(geoms),
                "n_flex_contact_geoms": sum(g.startswith(("flex", "thrust5")) for g in geoms),
                "contact_spread_m": spread, "contact_force_n": force}

    result = fly(full, plan, ControllerSettings.from_description(model),
                 model_description=model, seed=seed, hook=hook)
    log = result.log
    t = log.array("t")
    rel = log.array("object_rel_base").reshape(len(t), len(names), 3)
    bottom = log.array("object_bottom")
    hold = t >= lift_at + LIFT_DURATION_S
    grasped = (t >= lift_at - 0.5) & (t < lift_at)
    lifted = bool(result.status == "ok" and hold.any() and bottom[hold][-1].min() > LIFT_OK_M)
    slip = (float(np.max(np.linalg.norm(rel[hold] - rel[grasped][-1], axis=2)))
            if hold.any() and grasped.any() else None)
    during = hold if hold.any() else t >= lift_at
    n_contacts = log.array("n_contacts")
    measurements = {
        "robot_status": result.status,
        "robot_reason": result.reason,
        "flown_s": result.duration_s,
        "object_mass_kg": total,
        "lifted_and_held": lifted,
        "object_bottom_end_m": bottom[-1].tolist() if len(t) else None,
        "hold_s": hold_s,
        "slip_m": slip,
        "slip_before_lift_m": (float(np.max(np.linalg.norm(rel[grasped] - rel[0], axis=2)))
                               if grasped.any() else None),
        "contacts_at_grasp": int(n_contacts[grasped][-1]) if grasped.any() else None,
        "contacts_hold_median": float(np.median(n_contacts[during])) if during.any() else None,
        "contact_geoms_hold_median": float(np.median(log.array("n_contact_geoms")[during]))
        if during.any() else None,
        "flex_contact_geoms_hold_median": float(np.median(
            log.array("n_flex_contact_geoms")[during])) if during.any() else None,
        "contact_spread_hold_m": float(np.median(log.array("contact_spread_m")[during]))
        if during.any() else None,
        "contact_force_hold_n": float(np.median(log.array("contact_force_n")[during]))
        if during.any() else None,
        "joints_at_grasp_rad": log.array("joints_measured")[grasped][-1].tolist()
        if grasped.any() else None,
        "max_tilt_rad": float(log.array("tilt_true").max()) if len(t) else None,
        "saturated_fraction": float(np.mean(log.array("alloc_status") == 1)) if len(t) else None,
    }
    grade, reason = grasp_verdict(measurements)
    series = {"t": t.tolist(), "object_bottom": bottom.min(axis=1).tolist(),
              "cog_z": log.array("cog_true")[:, 2].tolist(),
              "n_contacts": n_contacts.tolist(),
              "contact_force": log.array("contact_force_n").tolist(),
              "slip": (np.linalg.norm(rel - rel[grasped][-1], axis=2).max(axis=1).tolist()
                       if grasped.any() else [])}
    return {"name": case.name, "title": case.title, "status": "ok",
            "criterion": (f"lifted: every object's bottom > {LIFT_OK_M} m above the ground at "
                          f"the end of a {hold_s:g} s hold, robot not failed; held without slip: "
                          f"object displacement in the base frame during the hold < "
                          f"{SLIP_OK_M} m"),
            "paper_outcome": case.paper_outcome, "simulation_outcome": reason,
            "verdict": grade, "reason": reason, "measurements": measurements,
            "lift_at_s": lift_at, "series": series, "quick": quick}


def grasp_verdict(m: dict) -> tuple[str, str]:
    """Reproduced: lifted, held and no slip beyond SLIP_OK_M; partial: lifted but slipping."""
    if m["robot_status"] != "ok":
        return NOT_REPRODUCED, f"the robot failed ({m['robot_reason']}) at {m['flown_s']:.1f} s"
    if not m["lifted_and_held"]:
        return NOT_REPRODUCED, "the object was not lifted (it stayed on the ground or fell)"
    if m["slip_m"] is None or m["slip_m"] > SLIP_OK_M:
        return PARTIAL, f"lifted, but the object slipped {m['slip_m']:.3f} m in the grasp"
    return REPRODUCED, (f"lifted and held; slip {m['slip_m'] * 1000:.1f} mm, "
                        f"{m['contacts_hold_median']:.0f} contact points on "
                        f"{m['contact_geoms_hold_median']:.0f} robot geoms "
                        f"({m['flex_contact_geoms_hold_median']:.0f} on the flexible section)")


def run_grasp_box(out_dir: str | Path, quick: bool = False) -> dict:
    return run_grasp(box_case(), out_dir, quick)


def report_grasp(report: Report, result: dict) -> None:
    m = result["measurements"]
    report.heading(f"{result['title']} (paper Sec. VI-D/E)", 2)
    report.paragraph(f"Paper: {result['paper_outcome']}. Criterion: {result['criterion']}.")
    report.status(status_cell(result["verdict"]).state, result["verdict"], result["reason"])
    rows = [[k.replace("_", " "), v if not isinstance(v, list) else
             ", ".join(f"{x:.3g}" for x in v)] for k, v in m.items()]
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
