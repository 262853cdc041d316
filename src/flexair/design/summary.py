"""Plain-data summary of a design (stiffness, frequencies, buckling) for printing and JSON."""

from __future__ import annotations

from flexair.design.dynamics import DEFAULT_TIP, HOVER_THRUST_N, TipBody, link_dynamics
from flexair.design.spring import LeafSpringDesign
from flexair.design.stiffness import section_stiffness

STIFFNESS_KEYS = (
    "ei_horizontal_n_m2",
    "ei_vertical_n_m2",
    "gj_n_m2",
    "mass_per_length_kg_m",
    "rotary_inertia_per_length_kg_m",
    "area_m2",
    "width_m",
    "height_m",
)


def design_summary(
    design: LeafSpringDesign, tip: TipBody = DEFAULT_TIP, hover_thrust_n: float = HOVER_THRUST_N
) -> dict:
    """Everything the ``design leaf-spring`` command shows about one design; units in the keys."""
    stiffness = section_stiffness(design)
    dynamics = link_dynamics(design, tip, hover_thrust_n)
    return {
        "design": design.name,
        "description": design.description,
        "shape": stiffness.shape,
        "length_m": design.length_m,
        "material": {
            "name": design.material.name,
            "youngs_modulus_pa": design.material.youngs_modulus_pa,
            "shear_modulus_pa": design.material.shear_modulus_pa,
            "density_kg_m3": design.material.density_kg_m3,
        },
        "stiffness": {key: getattr(stiffness, key) for key in STIFFNESS_KEYS},
        "frequencies": {
            "horizontal_bending_hz": dynamics.horizontal_bending_hz,
            "vertical_bending_hz": dynamics.vertical_bending_hz,
            "torsion_hz": dynamics.torsion_hz,
        },
        "buckling": {
            "lateral_torsional_buckling_n": dynamics.lateral_torsional_buckling_n,
            "hover_thrust_n": dynamics.hover_thrust_n,
            "buckling_margin": dynamics.buckling_margin,
        },
        "tip": {"mass_kg": tip.mass_kg, "rotary_inertia_kg_m2": tip.rotary_inertia_kg_m2},
        "method": stiffness.method,
        "notes": list(stiffness.notes),
    }


__all__ = ["STIFFNESS_KEYS", "design_summary"]
