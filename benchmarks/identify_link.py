"""Identify the composite leaf spring's cross-section from the paper's two frequencies.

The protocol (parameters, box, targets, method, held-out figures) is docs/identification.md,
landed before this script existed. Run from the repository root:

    nice -n 10 .venv/bin/python benchmarks/identify_link.py [--stiff-joints 40] [--out DIR]
    nice -n 10 .venv/bin/python benchmarks/identify_link.py --evaluate H_S_MM W_MM

It prints every measured point (section stiffness, T1 and T2 with their mode's motion) of the
secant search and the result, and writes them to OUT/identify.json. ``--evaluate`` measures
one point only (e.g. the frozen design, or the CHOSEN one before the fit: ``--evaluate 24 7``).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

from flexair.description import load_robot
from flexair.description.schema import Description, FlexibleLink
from flexair.design.loader import load_design
from flexair.design.material import Material
from flexair.design.sections import CompositeStrip, FlatStrip, FoldedStrip
from flexair.design.stiffness import section_stiffness
from flexair.errors import FlexairError
from flexair.sim.modes import modes_settings, robot_modes

TARGETS = {  # docs/identification.md: calibration targets (Hz) and tolerance
    "T1": {"robot": "loop-link", "joints": {"q1": 1.5, "q3": 1.5}, "bends": {}, "hz": 3.0},
    "T2": {"robot": "serial-link", "joints": {}, "bends": {"flex": 1.0}, "hz": 2.0},
}
TOLERANCE_HZ = 0.25
STIFF_JOINT_KP_N_M_RAD = 3000.0  # with --stiff-joints: 30 N m at 0.01 rad
START_POINTS = ((24.0, 7.0), (16.0, 7.0), (24.0, 4.5))  # CHOSEN, then scaled in h_s and in w
MAX_POINTS = 6
BOX_STRIP_HEIGHT_MM = (9.0, 30.0)
MIN_LOOP_WIDTH_MM = 3.0
LOOP_HEIGHT_RATIO = 2.0 / 3.0  # folded.height_m = (2/3) flat.height_m (CHOSEN proportion, tied)


def composite(strip_height_mm: float, loop_width_mm: float, youngs_gpa: float | None = None):
    """The composite design with the two identified dimensions (and, in stage 2, PLA's E)
    replaced; the rest as CHOSEN."""
    chosen = load_design("composite")
    if youngs_gpa is not None:
        material = chosen.material
        nu = material.youngs_modulus_pa / (2.0 * material.shear_modulus_pa) - 1.0
        chosen = replace(chosen, material=Material.isotropic(youngs_gpa * 1e9, nu,
                                                             material.density_kg_m3, "PLA"))
    flat, folded = chosen.section.flat, chosen.section.folded
    section = CompositeStrip(
        FlatStrip(flat.thickness_m, strip_height_mm * 1e-3),
        FoldedStrip(loop_width_mm * 1e-3, LOOP_HEIGHT_RATIO * strip_height_mm * 1e-3,
                    folded.wall_thickness_m))
    return replace(chosen, section=section)


def in_box(strip_height_mm: float, loop_width_mm: float) -> bool:
    low, high = BOX_STRIP_HEIGHT_MM
    return (low <= strip_height_mm <= high and MIN_LOOP_WIDTH_MM <= loop_width_mm
            <= LOOP_HEIGHT_RATIO * strip_height_mm)


def with_section(description: Description, stiffness, stiff_joints_n_m: float | None,
                 damping_ratio: float | None = None):
    """The robot with every composite-spring link given ``stiffness`` (and ``damping_ratio``
    if given; and, until issue 19 step 1 lands, joint servos of ``stiff_joints_n_m``)."""
    links = []
    for link in description.links:
        if isinstance(link, FlexibleLink) and link.spring.design == "composite":
            damping = link.spring.damping_ratio if damping_ratio is None else damping_ratio
            link = replace(link, spring=replace(
                link.spring, ei_horizontal_n_m2=stiffness.ei_horizontal_n_m2,
                ei_vertical_n_m2=stiffness.ei_vertical_n_m2, gj_n_m2=stiffness.gj_n_m2,
                damping_ratio=damping))
        links.append(link)
    joints, sim = description.joints, description.sim
    if stiff_joints_n_m is not None:
        joints = tuple(replace(j, max_torque_n_m=max(j.max_torque_n_m, stiff_joints_n_m))
                       if j.kind == "revolute" else j for j in joints)
        sim = {**sim, "joint_kp_n_m_rad": STIFF_JOINT_KP_N_M_RAD}
    return replace(description, links=tuple(links), joints=joints, sim=sim)


FAST = {"trim_s": 14.0, "record_s": 3.0, "check_linearity": False}  # protocol: search runs


def measure_target(name: str, strip_height_mm: float, loop_width_mm: float,
                   stiff_joints: float | None, damping_ratio: float | None, fast: bool,
                   youngs_gpa: float | None = None) -> dict:
    """T1 or T2 at one point: the least-damped structural closed-loop mode of the paper's
    baseline arm (thrust minimisation, Q at 20 Hz, thrust5 from motion capture)."""
    target = TARGETS[name]
    stiffness = section_stiffness(composite(strip_height_mm, loop_width_mm, youngs_gpa))
    robot = with_section(load_robot(target["robot"]), stiffness, stiff_joints, damping_ratio)
    settings = modes_settings(robot, objective="thrust", q_rate_hz=20.0, **(FAST if fast else {}))
    try:
        result = robot_modes(robot, settings, target["joints"], target["bends"], open_loop=False)
    except FlexairError as error:  # the trim or kicked flight crashed: no mode to measure
        return {"frequency_hz": 0.0, "damping_ratio": -1.0, "motion": f"failed: {error}",
                "divergence_per_s": float("nan"),
                "structural_share": 0.0, "shape_reached": False,
                "shape_error_rad": float("nan"), "record_used_s": 0.0}
    mode = result.least_damped()
    divergences = [m.growth_rate_per_s for m in result.divergences() if m.kind == "structural"]
    return {
        "divergence_per_s": max(divergences, default=0.0),
        "frequency_hz": mode.frequency_hz if mode else float("nan"),
        "damping_ratio": mode.damping_ratio if mode else float("nan"),
        "motion": mode.motion if mode else "none",
        "structural_share": mode.structural_share if mode else 0.0,
        "shape_reached": result.trim.shape_reached,
        "shape_error_rad": result.trim.shape_error_rad,
        "record_used_s": result.record_used_s,
    }


def measure(strip_height_mm: float, loop_width_mm: float, stiff_joints: float | None,
            damping_ratio: float | None = None, fast: bool = False,
            pool: ProcessPoolExecutor | None = None, youngs_gpa: float | None = None) -> dict:
    stiffness = section_stiffness(composite(strip_height_mm, loop_width_mm, youngs_gpa))
    point = {"strip_height_mm": strip_height_mm, "loop_width_mm": loop_width_mm,
             "ei_horizontal_n_m2": stiffness.ei_horizontal_n_m2,
             "ei_vertical_n_m2": stiffness.ei_vertical_n_m2, "gj_n_m2": stiffness.gj_n_m2,
             "section_mass_per_length_kg_m": stiffness.mass_per_length_kg_m,
             "damping_ratio": damping_ratio, "fast": fast, "youngs_gpa": youngs_gpa}
    args = [(n, strip_height_mm, loop_width_mm, stiff_joints, damping_ratio, fast, youngs_gpa)
            for n in TARGETS]
    results = (pool.map(measure_target, *zip(*args, strict=True)) if pool
               else [measure_target(*a) for a in args])
    point.update(zip(TARGETS, results, strict=True))
    point["cost"] = sum(((point[n]["frequency_hz"] - t["hz"]) / t["hz"]) ** 2
                        for n, t in TARGETS.items())
    return point


def print_point(point: dict) -> None:
    parts = [f"h_s {point['strip_height_mm']:5.1f} mm  w {point['loop_width_mm']:4.1f} mm  "
             f"EIh {point['ei_horizontal_n_m2']:.3f} EIv {point['ei_vertical_n_m2']:.3f} "
             f"GJ {point['gj_n_m2']:.3f}"]
    for name in TARGETS:
        t = point[name]
        flag = "" if t["shape_reached"] else " SHAPE NOT REACHED"
        creep = (f", structural divergence {t['divergence_per_s']:.2f}/s"
                 if t.get("divergence_per_s", 0.0) > 0 else "")
        parts.append(f"{name} {t['frequency_hz']:.2f} Hz zeta {t['damping_ratio']:+.3f} "
                     f"({t['motion']}, share {t['structural_share']:.2f}{creep}){flag}")
    parts.append(f"cost {point['cost']:.4f}")
    print("  |  ".join(parts), flush=True)


def usable(point: dict, name: str) -> bool:
    """A point whose target mode oscillates (a divergence, 0 Hz, has no frequency to fit)."""
    return math.isfinite(point[name]["frequency_hz"]) and point[name]["frequency_hz"] > 0.05


def power_law(points: list[dict], name: str, x0: np.ndarray) -> np.ndarray | None:
    """(a, b, c) of log f = a + b (log h_s - x0) + c (log w - x0) through the three usable points
    nearest to x0; None with fewer than three."""
    near = sorted((p for p in points if usable(p, name)), key=lambda p: np.linalg.norm(
        np.log([p["strip_height_mm"], p["loop_width_mm"]]) - x0))[:3]
    if len(near) < 3:
        return None
    x = np.array([np.log([p["strip_height_mm"], p["loop_width_mm"]]) for p in near])
    design = np.column_stack([np.ones(len(x)), x - x0])
    return np.linalg.lstsq(design, np.log([p[name]["frequency_hz"] for p in near]),
                           rcond=None)[0]


def clamp(hs: float, w: float) -> tuple[float, float]:
    hs = float(np.clip(hs, *BOX_STRIP_HEIGHT_MM))
    return round(hs, 1), round(float(np.clip(w, MIN_LOOP_WIDTH_MM, LOOP_HEIGHT_RATIO * hs)), 1)


def secant_candidates(points: list[dict]) -> list[tuple[float, float]]:
    """Next points: where both local power laws meet their targets; when T2's cannot be fitted
    (its mode diverged at some points), points on the T1 = 3.0 Hz line of T1's power law at the
    loop widths of the start points, so that T2 is measured along it."""
    best = min(points, key=lambda p: p["cost"])
    x0 = np.log([best["strip_height_mm"], best["loop_width_mm"]])
    laws = {name: power_law(points, name, x0) for name in TARGETS}
    if laws["T1"] is None:
        return []
    if laws["T2"] is not None:
        rows = np.array([laws[n][1:] for n in TARGETS])
        rhs = np.array([math.log(t["hz"]) - laws[n][0] for n, t in TARGETS.items()])
        step = np.clip(np.linalg.lstsq(rows, rhs, rcond=None)[0], -0.7, 0.7)
        return [clamp(*np.exp(x0 + step))]
    a, b, c = laws["T1"]
    out = []
    for w in sorted({p["loop_width_mm"] for p in points}, reverse=True):
        hs = math.exp(x0[0] + (math.log(TARGETS["T1"]["hz"]) - a - c * (math.log(w) - x0[1])) / b)
        out.append(clamp(hs, w))
    return out


def within_tolerance(point: dict) -> bool:
    return all(usable(point, n) and abs(point[n]["frequency_hz"] - t["hz"]) <= TOLERANCE_HZ
               for n, t in TARGETS.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stiff-joints", type=float, default=None, metavar="N_M",
                        help="hold the rigid joints with servos of at least this torque")
    parser.add_argument("--evaluate", type=float, nargs=2, metavar=("H_S_MM", "W_MM"))
    parser.add_argument("--out", default="flexair-out/identify")
    parser.add_argument("--jobs", type=int, default=2, help="targets measured in parallel")
    parser.add_argument("--resume", default=None, metavar="JSON",
                        help="points already measured (an identify.json), searched on from")
    parser.add_argument("--youngs-gpa", type=float, default=None,
                        help="with --evaluate: PLA's E in GPa (protocol stage 2; 2.0-3.5)")
    parser.add_argument("--damping", type=float, default=None,
                        help="with --evaluate: the links' damping ratio (default: the robot's)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    joints = (f"joint servos >= {args.stiff_joints} N m (stiff, until issue 19 step 1)"
              if args.stiff_joints else "joint servos as in the robot files")
    print(f"targets: T1 loop-link q1 = q3 = 1.5 rad, 3.0 Hz; T2 serial-link bend 1.0 rad, 2.0 Hz"
          f" (+-{TOLERANCE_HZ} Hz); baseline arm; {joints}", flush=True)
    with ProcessPoolExecutor(args.jobs) as pool:
        if args.evaluate:
            points = [measure(*args.evaluate, args.stiff_joints, args.damping, pool=pool,
                              youngs_gpa=args.youngs_gpa)]
            print_point(points[0])
            result = points[0]
        else:
            points = json.loads(Path(args.resume).read_text())["points"] if args.resume else []
            for point in points:
                print_point(point)
            for hs, w in START_POINTS[len(points):]:
                points.append(measure(hs, w, args.stiff_joints, fast=True, pool=pool))
                print_point(points[-1])
            while len(points) < MAX_POINTS and not within_tolerance(points[-1]):
                seen = {(p["strip_height_mm"], p["loop_width_mm"]) for p in points}
                todo = [c for c in secant_candidates(points) if c not in seen]
                if not todo:
                    break
                for candidate in todo[:MAX_POINTS - len(points)]:
                    print(f"measuring {candidate} ...", flush=True)
                    points.append(measure(*candidate, args.stiff_joints, fast=True, pool=pool))
                    print_point(points[-1])
            best = min(points, key=lambda p: p["cost"])
            print("best point, measured again with the full settings:", flush=True)
            result = measure(best["strip_height_mm"], best["loop_width_mm"], args.stiff_joints,
                             pool=pool)
            print_point(result)
    within = within_tolerance(result)
    residuals = {n: result[n]["frequency_hz"] - t["hz"] for n, t in TARGETS.items()}
    print(f"residuals (Hz): {residuals}; within tolerance: {within}; "
          f"{time.perf_counter() - start:.0f} s", flush=True)
    (out / "identify.json").write_text(json.dumps(
        {"points": points, "result": result, "residuals_hz": residuals, "within": within,
         "stiff_joints_n_m": args.stiff_joints}, indent=2))


if __name__ == "__main__":
    main()
