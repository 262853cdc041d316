"""Leaf-spring designs for the flexible continuum links (paper, section III).

A design (material, a flat / folded / composite cross-section, length) gives the link's beam
stiffness from its cross-section, so that robot descriptions can name a design instead of
guessing stiffness numbers, and the first natural frequencies and buckling load with thrust5 at
the tip, which is what decides whether the link twists, sags or oscillates in flight.

    >>> from flexair.design import builtin_stiffness, load_design, link_dynamics
    >>> builtin_stiffness("composite").gj_n_m2            # doctest: +SKIP
    >>> link_dynamics(load_design("flat")).buckling_margin  # doctest: +SKIP
"""

from flexair.design.dynamics import (
    HOVER_THRUST_N,
    THRUST5,
    LinkDynamics,
    TipBody,
    bending_frequency_hz,
    lateral_torsional_buckling_load_n,
    link_dynamics,
    torsion_frequency_hz,
)
from flexair.design.fe import fe_section_geometry
from flexair.design.loader import BUILTIN_DESIGNS, builtin_stiffness, load_design, parse_design
from flexair.design.material import PLA, Material
from flexair.design.sections import (
    CompositeStrip,
    FlatStrip,
    FoldedStrip,
    Section,
    SectionError,
    SectionGeometry,
    flat_strip_closed_form,
)
from flexair.design.spring import LeafSpringDesign
from flexair.design.stiffness import SectionStiffness, section_stiffness
from flexair.design.summary import design_summary

__all__ = [
    "BUILTIN_DESIGNS",
    "HOVER_THRUST_N",
    "PLA",
    "THRUST5",
    "CompositeStrip",
    "FlatStrip",
    "FoldedStrip",
    "LeafSpringDesign",
    "LinkDynamics",
    "Material",
    "Section",
    "SectionError",
    "SectionGeometry",
    "SectionStiffness",
    "TipBody",
    "bending_frequency_hz",
    "builtin_stiffness",
    "design_summary",
    "fe_section_geometry",
    "flat_strip_closed_form",
    "lateral_torsional_buckling_load_n",
    "link_dynamics",
    "load_design",
    "parse_design",
    "section_stiffness",
    "torsion_frequency_hz",
]
