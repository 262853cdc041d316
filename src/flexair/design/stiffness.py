"""Beam stiffness of a leaf-spring design: what the model and the simulator consume.

Every shape goes through the same finite-element path (``flexair.design.fe``), so the numbers a
robot description gets are the numbers the tests check; the flat strip's closed form is kept
beside it only as that check.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the finite-element stack (shapely, sectionproperties) loads only when solving
    from flexair.design.spring import LeafSpringDesign


@dataclass(frozen=True)
class SectionStiffness:
    """Stiffness and inertia of a leaf spring per unit length (other code depends on the first
    four names).

    ``ei_horizontal_n_m2`` resists horizontal (morphing, y) bending and should be soft;
    ``ei_vertical_n_m2`` resists vertical (thrust, z) bending and should be stiff; ``gj_n_m2`` is
    the Saint-Venant torsion stiffness about the link axis.
    """

    ei_horizontal_n_m2: float
    ei_vertical_n_m2: float
    gj_n_m2: float
    mass_per_length_kg_m: float
    rotary_inertia_per_length_kg_m: float  # rho * polar moment: torsional inertia per metre
    area_m2: float
    width_m: float  # section extent along y
    height_m: float  # section extent along z
    shape: str
    method: str
    notes: tuple[str, ...] = ()


@functools.cache
def section_stiffness(design: LeafSpringDesign) -> SectionStiffness:
    """E I, G J and mass per length of ``design``'s section (finite element, cached)."""
    from flexair.design.fe import fe_section_geometry

    geometry = fe_section_geometry(design.section)
    material = design.material
    return SectionStiffness(
        ei_horizontal_n_m2=material.youngs_modulus_pa * geometry.i_horizontal_m4,
        ei_vertical_n_m2=material.youngs_modulus_pa * geometry.i_vertical_m4,
        gj_n_m2=material.shear_modulus_pa * geometry.torsion_constant_m4,
        mass_per_length_kg_m=material.density_kg_m3 * geometry.area_m2,
        rotary_inertia_per_length_kg_m=material.density_kg_m3 * geometry.polar_moment_m4,
        area_m2=geometry.area_m2,
        width_m=geometry.width_m,
        height_m=geometry.height_m,
        shape=design.section.shape,
        method="sectionproperties finite-element section (Saint-Venant torsion by warping)",
        notes=design.section.notes,
    )
