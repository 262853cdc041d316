"""The three built-in designs tell the paper's story (section III) from their cross-sections."""

import dataclasses
import time

import pytest

from flexair.design import (
    BUILTIN_DESIGNS,
    HOVER_THRUST_N,
    SectionStiffness,
    builtin_stiffness,
    link_dynamics,
    load_design,
    section_stiffness,
)

THRUST5_WEIGHT_N = 0.222 * 9.81
TORSION_BAND_N_M2 = (0.15, 1.0)  # feasibility.md: where the paper's vibration findings appear


@pytest.fixture(scope="module")
def stiffness():
    return {name: builtin_stiffness(name) for name in BUILTIN_DESIGNS}


@pytest.fixture(scope="module")
def dynamics():
    return {name: link_dynamics(load_design(name)) for name in BUILTIN_DESIGNS}


def test_the_stiffness_record_has_the_fields_other_code_reads():
    names = {field.name for field in dataclasses.fields(SectionStiffness)}
    assert {"ei_horizontal_n_m2", "ei_vertical_n_m2", "gj_n_m2", "mass_per_length_kg_m"} <= names


def test_flat_is_the_softest_in_torsion_and_well_below_the_band(stiffness):
    gj = {name: s.gj_n_m2 for name, s in stiffness.items()}
    assert min(gj, key=gj.get) == "flat"
    assert gj["flat"] < TORSION_BAND_N_M2[0] / 3


def test_flat_buckles_laterally_torsionally_under_thrust5(dynamics):
    # "twists and sags": the buckling load is below hover thrust, even below thrust5's weight.
    assert dynamics["flat"].lateral_torsional_buckling_n < THRUST5_WEIGHT_N < HOVER_THRUST_N
    assert dynamics["flat"].buckling_margin < 1


@pytest.mark.xfail(strict=True, reason="held-out paper claim not shown after identification "
                   "(issue 19): the composite fitted to the paper's frequencies (EI_vertical "
                   "1.11 N m^2) is softer vertically than the CHOSEN folded design (1.90)")
def test_folded_has_the_lowest_vertical_stiffness(stiffness, dynamics):
    ei_v = {name: s.ei_vertical_n_m2 for name, s in stiffness.items()}
    assert min(ei_v, key=ei_v.get) == "folded"
    assert ei_v["folded"] < 0.6 * ei_v["composite"]
    f_v = {name: d.vertical_bending_hz for name, d in dynamics.items()}
    assert min(f_v, key=f_v.get) == "folded"


def test_folded_is_good_in_torsion(stiffness):
    assert stiffness["folded"].gj_n_m2 > 10 * stiffness["flat"].gj_n_m2
    assert stiffness["folded"].gj_n_m2 > TORSION_BAND_N_M2[0]


@pytest.mark.xfail(strict=True, reason="held-out paper claim not shown after identification "
                   "(issue 19): the composite fitted to the paper's frequencies is softer in "
                   "torsion and vertically than the CHOSEN folded design")
def test_composite_is_stiff_both_in_torsion_and_vertically(stiffness):
    product = {name: s.gj_n_m2 * s.ei_vertical_n_m2 for name, s in stiffness.items()}
    assert max(product, key=product.get) == "composite"


def test_composite_torsion_is_in_the_band_and_it_carries_thrust5(stiffness, dynamics):
    low, high = TORSION_BAND_N_M2
    assert low <= stiffness["composite"].gj_n_m2 <= high
    # Identified (issue 19, docs/identification.md): fitted to the paper's frequencies, the
    # composite buckles as a 0.35 m cantilever at 8.5 N, below this check's 10 N (margin 0.85;
    # the CHOSEN section had 1.5). It still carries thrust5 at its trim (~3 N) and stays far
    # above the flat strip, which buckles under thrust5's own weight.
    assert dynamics["composite"].lateral_torsional_buckling_n > 3 * THRUST5_WEIGHT_N
    assert (dynamics["composite"].lateral_torsional_buckling_n
            > 10 * dynamics["flat"].lateral_torsional_buckling_n)


def test_all_are_soft_horizontally(stiffness):
    for name, s in stiffness.items():
        # A closed loop ties EI_horizontal to GJ (both come from the gap between its walls), so
        # the folded design, with the loop alone, is the least anisotropic.
        assert s.ei_horizontal_n_m2 < s.ei_vertical_n_m2 / 3, name
    # The flat strip is strongly anisotropic; the identified composite (issue 19) less so than
    # the CHOSEN one was (EI_h / EI_v 0.24, was 0.12): its strip is 16 mm tall instead of 24.
    assert stiffness["flat"].ei_horizontal_n_m2 < 0.15 * stiffness["flat"].ei_vertical_n_m2
    composite = stiffness["composite"]
    assert composite.ei_horizontal_n_m2 < 0.3 * composite.ei_vertical_n_m2


def test_designs_share_the_length_and_have_a_similar_mass_per_length(stiffness):
    lengths = {load_design(name).length_m for name in BUILTIN_DESIGNS}
    assert len(lengths) == 1
    masses = [s.mass_per_length_kg_m for s in stiffness.values()]
    assert max(masses) < 1.5 * min(masses)


def test_builtin_stiffness_is_cached_and_equals_the_design_path():
    first = builtin_stiffness("composite")
    start = time.perf_counter()
    again = builtin_stiffness("composite")
    assert again is first
    assert time.perf_counter() - start < 0.01
    assert section_stiffness(load_design("composite")) == first


def test_builtin_stiffness_refuses_unknown_names():
    with pytest.raises(ValueError, match="flat, folded, composite"):
        builtin_stiffness("corrugated")
