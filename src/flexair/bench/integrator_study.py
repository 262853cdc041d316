"""Integrator study: stability, numerical damping, frequency accuracy and speed of the plant.

Run ``python -m flexair.bench.integrator_study`` (about a minute; ``--quick`` skips the robots).
It prints markdown tables: which MuJoCo integrators survive stiff PLA hinge chains at 1 ms and
0.5 ms, the damping ratio the chosen ``discrete`` integrator adds to undamped first modes against
its backward-Euler prediction, the cantilever frequency check, and real-time factors of the
built-in robots (physics alone, with sensors read at 200 Hz, with a Python hover controller).
"""

from __future__ import annotations

import argparse
import math
import time

import mujoco
import numpy as np

from flexair.sim.beam_theory import cantilever_tip_deflection_m
from flexair.sim.cantilever import (
    build_cantilever,
    free_vibration,
    static_tip_deflection_m,
)
from flexair.sim.flexchain import FlexChainSpec
from flexair.sim.physics import PhysicsOptions, numerical_damping_ratio
from flexair.sim.signals import peak_decay_damping_ratio, zero_crossing_frequency_hz

#: A PLA composite leaf spring of the size the paper's robots carry (stiff end of the range).
PLA_STRIP = FlexChainSpec(length_m=0.4, ei_horizontal_n_m2=0.03, ei_vertical_n_m2=3.0,
                          gj_n_m2=0.5, mass_per_length_kg_m=0.5, n_segments=8,
                          width_m=0.012, height_m=0.02, damping_ratio=0.0)
TIP_MASS_KG = 0.222
TIP_INERTIA_KG_M2 = (4e-4, 3e-4, 3e-4)
DIRECTIONS = ("horizontal", "vertical", "torsion")


def stability_table(timesteps: tuple[float, ...] = (1e-3, 5e-4, 2.5e-4)) -> list[str]:
    """Free vibration from 2 mrad on every hinge; 'diverged' = any hinge beyond 50 mrad or NaN."""
    rows = ["| integrator | step | tip body | result (2 s free vibration from 2 mrad) |",
            "|---|---|---|---|"]
    for integrator in ("euler", "implicitfast", "rk4", "discrete"):
        for h in timesteps:
            for tip in (0.0, TIP_MASS_KG):
                rig = build_cantilever(PLA_STRIP, tip, TIP_INERTIA_KG_M2,
                                       PhysicsOptions(integrator=integrator, timestep_s=h))
                m = rig.model
                d = mujoco.MjData(m)
                for direction in DIRECTIONS:
                    d.qpos[rig.joint_qpos_indices(direction)] = 0.002
                result = "stable"
                for k in range(int(2.0 / h)):
                    mujoco.mj_step(m, d)
                    if not np.all(np.isfinite(d.qpos)) or np.abs(d.qpos).max() > 0.05:
                        result = f"diverged after {k + 1} steps"
                        break
                rows.append(f"| {integrator} | {h * 1e3:g} ms | {tip:g} kg | {result} |")
    return rows


def damping_table(timesteps: tuple[float, ...] = (1e-3, 5e-4)) -> list[str]:
    """Measured damping of undamped (zeta = 0) first modes under ``discrete`` vs pi f h."""
    rows = ["| mode | f (Hz) | step | zeta measured | ln(1+(wh)^2)/(2wh) | pi f h |",
            "|---|---|---|---|---|---|"]
    for gj in (0.5, 0.15):
        spec = PLA_STRIP.with_(gj_n_m2=gj)
        for direction in ("vertical", "torsion"):
            if direction == "vertical" and gj != 0.5:
                continue
            for h in timesteps:
                rig = build_cantilever(spec, TIP_MASS_KG, TIP_INERTIA_KG_M2,
                                       PhysicsOptions(timestep_s=h))
                f_ref = rig.chain.spec.reference_frequency_hz(direction)
                t, x = free_vibration(rig, direction, 0.01, min(8.0 / f_ref, 10.0))
                f = zero_crossing_frequency_hz(t, x)
                zeta = peak_decay_damping_ratio(x, rest=0.0)
                label = f"{direction} (GJ {gj:g})" if direction == "torsion" else direction
                rows.append(
                    f"| {label} | {f:.2f} | {h * 1e3:g} ms | {zeta:.4f} | "
                    f"{numerical_damping_ratio(f, h):.4f} | {math.pi * f * h:.4f} |"
                )
    return rows


def frequency_table(timestep_s: float = 1e-3) -> list[str]:
    rows = ["| direction | tip body | Euler-Bernoulli / Saint-Venant (Hz) | chain (Hz) | error |",
            "|---|---|---|---|---|"]
    for tip in (0.0, TIP_MASS_KG):
        inertia = TIP_INERTIA_KG_M2 if tip else (0.0, 0.0, 0.0)
        for direction in DIRECTIONS:
            ref = PLA_STRIP.with_(tip_mass_kg=tip, tip_inertia_kg_m2=inertia)
            f_ref = ref.reference_frequency_hz(direction)
            h = min(timestep_s, 0.005 / f_ref)  # >= 200 steps a period: the chain, not the step
            rig = build_cantilever(PLA_STRIP, tip, inertia, PhysicsOptions(timestep_s=h))
            t, x = free_vibration(rig, direction, 0.01, min(6.0 / f_ref, 20.0))
            f = zero_crossing_frequency_hz(t, x)
            rows.append(f"| {direction} | {tip:g} kg | {f_ref:.3f} | {f:.3f} (h = {h * 1e3:.3g}"
                        f" ms) | {100 * (f / f_ref - 1):+.2f} % |")
    return rows


def static_table() -> list[str]:
    rows = ["| direction | P L^3 / 3 EI (mm) | chain (mm) | error |", "|---|---|---|---|"]
    for direction, force, ei in (("vertical", 1.0, PLA_STRIP.ei_vertical_n_m2),
                                 ("horizontal", 0.02, PLA_STRIP.ei_horizontal_n_m2)):
        delta = static_tip_deflection_m(PLA_STRIP, direction, force)
        ref = cantilever_tip_deflection_m(force, ei, PLA_STRIP.length_m)
        rows.append(f"| {direction} | {ref * 1e3:.3f} | {delta * 1e3:.3f} | "
                    f"{100 * (delta / ref - 1):+.2f} % |")
    return rows


def speed_table(duration_s: float = 5.0) -> list[str]:
    from flexair.description import load_robot
    from flexair.sim.plant import Plant
    from flexair.sim.reference_hover import ReferenceHover

    rows = ["| model | nv | physics only | + sensors at 200 Hz | + Python hover controller "
            "at 200 Hz |", "|---|---|---|---|---|"]
    rig = build_cantilever(PLA_STRIP, TIP_MASS_KG, TIP_INERTIA_KG_M2)
    d = mujoco.MjData(rig.model)
    start = time.perf_counter()
    mujoco.mj_step(rig.model, d, int(duration_s / rig.model.opt.timestep))
    rows.append(f"| 8-segment cantilever | {rig.model.nv} | "
                f"{duration_s / (time.perf_counter() - start):.0f}x | | |")
    for name in ("loop-link", "serial-link"):
        plant = Plant(load_robot(name))
        plant.reset(on_ground=False, position_m=(0.0, 0.0, 1.0))
        hover = ReferenceHover(plant)
        command = hover.command()
        steps = int(duration_s / plant.dt)
        m = plant.model
        d = mujoco.MjData(m)
        d.qpos[:], d.act[:], d.ctrl[:] = plant.data.qpos, plant.data.act, plant.data.ctrl
        d.ctrl[plant.built.thruster_act] = command.thrust_n
        start = time.perf_counter()
        mujoco.mj_step(m, d, steps)
        raw = duration_s / (time.perf_counter() - start)
        start = time.perf_counter()
        for _ in range(steps // 5):
            plant.apply(command)
            plant.step(5)
            plant.sensors()
        sensed = duration_s / (time.perf_counter() - start)
        plant.reset(on_ground=False, position_m=(0.0, 0.0, 1.0))
        start = time.perf_counter()
        for _ in range(steps // 5):
            plant.apply(hover.command())
            plant.step(5)
            plant.sensors()
        controlled = duration_s / (time.perf_counter() - start)
        rows.append(f"| {name} (in air) | {m.nv} | {raw:.1f}x | {sensed:.1f}x | "
                    f"{controlled:.1f}x |")
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip the robot speed table")
    args = parser.parse_args(argv)
    for title, table in (
        ("Stability (8-segment PLA strip, EI 0.03/3.0, GJ 0.5 N m^2, 0.4 m)", stability_table),
        ("Numerical damping of `discrete` (undamped chain, 0.222 kg tip)", damping_table),
        ("First-mode frequencies, undamped chain vs beam theory", frequency_table),
        ("Static tip deflection under a tip force", static_table),
    ):
        print(f"\n### {title}\n")
        print("\n".join(table()))
    if not args.quick:
        print("\n### Speed (real-time factor, 1 ms step, this machine)\n")
        print("\n".join(speed_table()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
