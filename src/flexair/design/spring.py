"""A leaf-spring design: material, cross-section and length, as one immutable value.

It is hashable, so the stiffness and frequency computations can be cached on it.
"""

from __future__ import annotations

from dataclasses import dataclass

from flexair.design.material import PLA, Material
from flexair.design.sections import Section

MAX_LENGTH_M = 5.0  # longer than any link of these robots: probably a unit mistake


@dataclass(frozen=True)
class LeafSpringDesign:
    """One flexible-link spring. ``length_m`` is the free length of the cantilever used for the
    frequencies and the buckling load; a robot description may use the same section at another
    length, which is why the section stiffness does not depend on it."""

    name: str
    section: Section
    length_m: float
    material: Material = PLA
    description: str = ""

    def __post_init__(self) -> None:
        if not 0 < self.length_m <= MAX_LENGTH_M:
            raise ValueError(f"length_m: must be in (0, {MAX_LENGTH_M}] m, got {self.length_m}")
