"""Finite-element section properties with sectionproperties (3.x).

sectionproperties solves the warping (Saint-Venant torsion) problem on a quadratic triangle mesh
of the outline, which is what closed folds and a strip bonded in a slit need: no closed-form J
covers a two-cell section with a plate standing out of it. The outline is meshed in millimetres
(well-scaled numbers for the mesher) and the results are converted to SI.

A run takes ~0.1-0.5 s, so results are cached per section; the mesh is sized from the thinnest
wall (a few quadratic elements through it), which keeps J within ~1 % of the converged value for
these thin sections (tests/design check the flat strip against the closed form and the folded
loop against Bredt's formula).
"""

from __future__ import annotations

import functools

from shapely.geometry import Polygon

from flexair.design.sections import Section, SectionGeometry

ELEMENT_AREA_PER_WALL_SQUARED = 0.35  # max element area / (thinnest wall)^2


@functools.cache
def fe_section_geometry(section: Section) -> SectionGeometry:
    """Area, second moments about the centroid and torsion constant of ``section`` by FE."""
    return fe_outline_geometry(section.outline_mm(), section.min_wall_m() * 1e3)


def fe_outline_geometry(outline_mm: Polygon, min_wall_mm: float) -> SectionGeometry:
    """The same for any connected outline drawn in millimetres in the (y, z) plane."""
    # Imported here, not at the top: sectionproperties takes ~0.3 s to import, and every
    # ``flexair`` command imports this package to register ``flexair design``.
    from sectionproperties.analysis.section import Section as FeSection
    from sectionproperties.pre.geometry import Geometry

    geometry = Geometry(outline_mm).create_mesh(
        mesh_sizes=ELEMENT_AREA_PER_WALL_SQUARED * min_wall_mm**2
    )
    fe = FeSection(geometry)
    fe.calculate_geometric_properties()
    fe.calculate_warping_properties()
    # sectionproperties' (x, y) are the link's (y, z): ixx_c = integral of z^2 dA (vertical
    # bending), iyy_c = integral of y^2 dA (horizontal bending).
    ixx_c, iyy_c, _ = fe.get_ic()
    min_y, min_z, max_y, max_z = outline_mm.bounds
    mm2, mm4 = 1e-6, 1e-12
    return SectionGeometry(
        area_m2=float(fe.get_area()) * mm2,
        i_horizontal_m4=float(iyy_c) * mm4,
        i_vertical_m4=float(ixx_c) * mm4,
        torsion_constant_m4=float(fe.get_j()) * mm4,
        width_m=(max_y - min_y) * 1e-3,
        height_m=(max_z - min_z) * 1e-3,
    )
