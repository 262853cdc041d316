"""Cross-sections of the three leaf-spring designs (paper, section III) and their outlines.

Link axes: x along the link, y horizontal (the morphing direction: the spring must be soft in
bending towards y), z vertical (thrust: it must be stiff in bending towards z), torsion about x.
A section is drawn in the (y, z) plane, centred on the origin, doubly symmetric, so its principal
axes are y and z and its shear centre is the centroid.

The shapes only hold dimensions and check them; the finite-element properties are in
``flexair.design.fe`` and the stiffness (with the material) in ``flexair.design.stiffness``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from shapely.geometry import LineString, Point, Polygon, box

MAX_DIMENSION_M = 0.1  # larger than any leaf spring: almost certainly millimetres typed as metres
ARC_SEGMENTS_PER_QUARTER = 8  # polygon resolution of the folds; the area error is < 1 %


class SectionError(ValueError):
    """A dimension that makes no physical sense; ``field`` names it (``flat.height_m``)."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(f"{field}: {problem}")
        self.field = field
        self.problem = problem


def _check_dimensions(section: object) -> None:
    for item in fields(section):
        value = getattr(section, item.name)
        where = item.name
        if not value > 0:
            raise SectionError(where, f"must be positive, got {value}")
        if value > MAX_DIMENSION_M:
            raise SectionError(
                where, f"{value} m is implausible for a leaf spring (dimensions are in metres)"
            )


@dataclass(frozen=True)
class FlatStrip:
    """A solid strip standing on edge (paper Fig. 2(a)): thin in y, tall in z.

    It is stiff vertically and soft horizontally, as wanted, but a thin solid strip has only
    Saint-Venant torsion, J ~ b t^3 / 3, which is of the order of its soft bending stiffness: it
    twists easily and, with a thrust load at the tip, buckles laterally-torsionally ("twists and
    sags" in the paper).
    """

    thickness_m: float  # along y (horizontal)
    height_m: float  # along z (vertical)

    shape = "flat"
    notes = (
        "solid strip on edge: Saint-Venant torsion only (J ~ b t^3 / 3), about as soft in torsion "
        "as in horizontal bending; prone to lateral-torsional buckling under a tip thrust",
    )

    def __post_init__(self) -> None:
        _check_dimensions(self)
        if self.thickness_m >= self.height_m:
            raise SectionError(
                "thickness_m",
                f"must be less than height_m ({self.height_m}): the strip stands on edge "
                "so that it is soft horizontally",
            )

    def outline_mm(self) -> Polygon:
        t, h = self.thickness_m * 1e3, self.height_m * 1e3
        return box(-t / 2, -h / 2, t / 2, h / 2)

    def min_wall_m(self) -> float:
        return self.thickness_m


@dataclass(frozen=True)
class FoldedStrip:
    """A strip folded into a closed hollow loop (paper Fig. 2(b), "hollow folded (U-shaped)").

    Model: two vertical walls joined at the top and at the bottom by semicircular folds (a
    "stadium" of outer width ``width_m`` in y and outer height ``height_m`` in z), wall thickness
    ``wall_thickness_m``, the seam bonded, so the section is closed. That is why it is good in
    torsion: a closed section carries torque by a shear flow round the enclosed area (Bredt,
    J ~ 4 A^2 t / perimeter), not by the wall's own thickness. The price is horizontal stiffness:
    the same gap between the walls that gives the enclosed area also moves material away from the
    vertical axis, so GJ and EI_horizontal come out about equal (1.0-1.1 for these loops with
    semicircular folds; 4 G / E ~ 1.5 for a tall thin rectangle). The gap must stay small, and
    the lateral-torsional buckling load, ~4 sqrt(EI_h GJ) / L^2, is then ~4 GJ / L^2.

    Vertical stiffness. The paper explains the folded spring's vertical compliance by its "upper
    and lower parts" extending and contracting. For this closed prismatic loop that *is* its
    vertical bending: the top and bottom folds are the only material far from the neutral axis,
    they are thin, and the loop is lower than a strip of the same mass, so EI_vertical is low; the
    finite-element section captures it. We looked for a mechanism in series with it and found none
    worth adding for these proportions (estimates for the built-in folded design):
    - distortion of the loop (its folds opening, the walls bending): a doubly symmetric closed
      section bent about its axis is not distorted along the span; only where a fitting
      introduces the load, over about one section height, about 1 % of the tip compliance;
    - shear deformation of the walls (Timoshenko, shear area from the FE): about 0.2 % of the
      tip compliance at 0.35 m;
    - ovalisation (Brazier): second order in the curvature, negligible at hover loads.
    So ``ei_vertical_n_m2`` of a folded design is the section value, not a fitted one. A folded
    spring that is much softer than this in a test points at its fittings or at a seam that is not
    bonded, and an unbonded seam would also open the section and lose the torsion stiffness.
    """

    width_m: float  # outer, along y
    height_m: float  # outer, along z
    wall_thickness_m: float

    shape = "folded"
    notes = (
        "closed thin-walled loop (strip folded into a hollow U-loop, seam bonded): Bredt torsion "
        "from the enclosed area",
        "ei_vertical is the section's own value: the loop's thin upper and lower folds are what "
        "extends and contracts in vertical bending (see FoldedStrip for what was checked)",
    )

    def __post_init__(self) -> None:
        _check_dimensions(self)
        if 2 * self.wall_thickness_m >= self.width_m:
            raise SectionError(
                "wall_thickness_m",
                f"must be less than half of width_m ({self.width_m}), else the loop has no hollow",
            )
        if self.height_m < self.width_m:
            raise SectionError(
                "height_m",
                f"must be at least width_m ({self.width_m}): the loop stands upright, so "
                "that it is softer horizontally than vertically",
            )

    @property
    def inner_width_m(self) -> float:
        return self.width_m - 2 * self.wall_thickness_m

    def outline_mm(self) -> Polygon:
        w, h, t = self.width_m * 1e3, self.height_m * 1e3, self.wall_thickness_m * 1e3
        half_straight = (h - w) / 2
        spine = (
            LineString([(0.0, -half_straight), (0.0, half_straight)])
            if half_straight > 0
            else Point(0.0, 0.0)
        )
        outer = spine.buffer(w / 2, quad_segs=ARC_SEGMENTS_PER_QUARTER)
        inner = spine.buffer(w / 2 - t, quad_segs=ARC_SEGMENTS_PER_QUARTER)
        return outer.difference(inner)

    def min_wall_m(self) -> float:
        return self.wall_thickness_m


@dataclass(frozen=True)
class CompositeStrip:
    """A flat strip inserted through a slit along the centre of a folded loop (paper Fig. 2(c)).

    Model: the slit runs along the centre of the loop's top and bottom folds, and the flat strip
    passes through both, through the hollow, and stands out above and below the loop. The strip
    carries the vertical bending (it is the tall solid part); the loop, closed again by the strip
    bonded in the slit, carries the torsion as a two-cell closed section. The section is the union
    of the two outlines, so it assumes the strip is tied to the loop in the slits (glued or a tight
    fit): if the strip could slide in the slit, the loop would be an open section there and GJ
    would fall towards the open-section value (tests/design show by how much).
    """

    flat: FlatStrip
    folded: FoldedStrip

    shape = "composite"
    notes = (
        "flat strip bonded in slits through the top and bottom of the folded loop: the strip "
        "gives the vertical stiffness, the tied loop the torsion (two-cell closed section)",
        "assumes the strip is tied to the loop in the slits; a strip free to slide there leaves "
        "the loop open and GJ near the open-section value",
    )

    def __post_init__(self) -> None:
        """The parts check themselves when built; this checks that they fit together."""
        if self.flat.thickness_m >= self.folded.inner_width_m:
            raise SectionError(
                "flat.thickness_m",
                f"must be less than the folded loop's inner width ({self.folded.inner_width_m:.6g}"
                " m), so that the strip passes through the hollow",
            )
        if self.flat.height_m <= self.folded.height_m:
            raise SectionError(
                "flat.height_m",
                f"must exceed folded.height_m ({self.folded.height_m}): the strip goes "
                "through the slits in the top and the bottom of the loop",
            )

    def outline_mm(self) -> Polygon:
        return self.folded.outline_mm().union(self.flat.outline_mm())

    def min_wall_m(self) -> float:
        return min(self.flat.min_wall_m(), self.folded.min_wall_m())


Section = FlatStrip | FoldedStrip | CompositeStrip


@dataclass(frozen=True)
class SectionGeometry:
    """Geometric (material-free) properties of a section, SI units, about its centroid.

    ``i_horizontal_m4`` = integral of y^2 dA resists bending towards y (horizontal, the soft one);
    ``i_vertical_m4`` = integral of z^2 dA resists bending towards z (vertical).
    """

    area_m2: float
    i_horizontal_m4: float
    i_vertical_m4: float
    torsion_constant_m4: float
    width_m: float  # extent along y
    height_m: float  # extent along z

    @property
    def polar_moment_m4(self) -> float:
        return self.i_horizontal_m4 + self.i_vertical_m4


def flat_strip_closed_form(strip: FlatStrip) -> SectionGeometry:
    """Textbook values for a solid rectangle: I = b t^3 / 12 and t b^3 / 12, and Saint-Venant's
    J ~ (b t^3 / 3)(1 - 0.63 t / b), used to check the finite-element path."""
    t, b = strip.thickness_m, strip.height_m
    return SectionGeometry(
        area_m2=b * t,
        i_horizontal_m4=b * t**3 / 12,
        i_vertical_m4=t * b**3 / 12,
        torsion_constant_m4=(b * t**3 / 3) * (1 - 0.63 * t / b),
        width_m=t,
        height_m=b,
    )
