"""The finite-element section path against closed forms, and what the loop's closure is worth."""

import pytest
from shapely.geometry import box

from flexair.design import (
    CompositeStrip,
    FlatStrip,
    FoldedStrip,
    SectionError,
    fe_section_geometry,
    flat_strip_closed_form,
)
from flexair.design.fe import fe_outline_geometry


@pytest.mark.parametrize(
    ("thickness_m", "height_m"),
    [(0.0014, 0.024), (0.001, 0.02), (0.002, 0.01)],  # t/b = 0.06, 0.05, 0.2
)
def test_flat_strip_fe_matches_the_closed_form_within_5_percent(thickness_m, height_m):
    strip = FlatStrip(thickness_m, height_m)
    fe = fe_section_geometry(strip)
    closed = flat_strip_closed_form(strip)
    assert fe.i_horizontal_m4 == pytest.approx(closed.i_horizontal_m4, rel=0.05)  # b t^3 / 12
    assert fe.i_vertical_m4 == pytest.approx(closed.i_vertical_m4, rel=0.05)  # t b^3 / 12
    assert fe.torsion_constant_m4 == pytest.approx(closed.torsion_constant_m4, rel=0.05)
    assert fe.area_m2 == pytest.approx(closed.area_m2, rel=1e-6)


def test_axes_follow_the_link_convention_y_horizontal_z_vertical():
    # A strip on edge (thin in y, tall in z) must be the soft one horizontally.
    fe = fe_section_geometry(FlatStrip(0.001, 0.02))
    assert fe.i_horizontal_m4 < fe.i_vertical_m4 / 100
    assert fe.width_m == pytest.approx(0.001)
    assert fe.height_m == pytest.approx(0.02)


def test_folded_loop_torsion_is_bredts_closed_section_torsion():
    loop = FoldedStrip(width_m=0.007, height_m=0.016, wall_thickness_m=0.0008)
    t = loop.wall_thickness_m
    r = (loop.width_m - t) / 2  # centreline radius of the folds
    straight = loop.height_m - loop.width_m
    enclosed = straight * 2 * r + 3.141592653589793 * r**2
    perimeter = 2 * straight + 2 * 3.141592653589793 * r
    bredt = 4 * enclosed**2 * t / perimeter
    assert fe_section_geometry(loop).torsion_constant_m4 == pytest.approx(bredt, rel=0.05)


def test_an_open_slit_loses_the_torsion_stiffness_and_the_tied_strip_restores_it():
    loop = FoldedStrip(width_m=0.007, height_m=0.016, wall_thickness_m=0.0006)
    strip = FlatStrip(thickness_m=0.0008, height_m=0.024)
    slit = box(-0.4, 7.0, 0.4, 8.1)  # 0.8 mm slit through the top fold (mm)
    open_loop = fe_outline_geometry(loop.outline_mm().difference(slit), 0.6)
    closed_loop = fe_section_geometry(loop)
    composite = fe_section_geometry(CompositeStrip(strip, loop))
    assert open_loop.torsion_constant_m4 < 0.02 * closed_loop.torsion_constant_m4
    assert composite.torsion_constant_m4 >= closed_loop.torsion_constant_m4
    # ... and the strip, not the loop, gives the composite its vertical bending stiffness.
    assert composite.i_vertical_m4 > 2 * closed_loop.i_vertical_m4


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: FlatStrip(-0.001, 0.02), "thickness_m"),
        (lambda: FlatStrip(0.02, 0.001), "thickness_m"),  # lying flat: stiff horizontally
        (lambda: FlatStrip(0.001, 20.0), "height_m"),  # millimetres typed as metres
        (lambda: FoldedStrip(0.007, 0.016, 0.004), "wall_thickness_m"),  # no hollow
        (lambda: FoldedStrip(0.016, 0.007, 0.001), "height_m"),  # lying on its side
        (
            lambda: CompositeStrip(FlatStrip(0.006, 0.024), FoldedStrip(0.007, 0.016, 0.0006)),
            "flat.thickness_m",
        ),
        (
            lambda: CompositeStrip(FlatStrip(0.0008, 0.012), FoldedStrip(0.007, 0.016, 0.0006)),
            "flat.height_m",
        ),
    ],
)
def test_sections_refuse_dimensions_without_physical_sense(build, field):
    with pytest.raises(SectionError) as caught:
        build()
    assert caught.value.field == field
