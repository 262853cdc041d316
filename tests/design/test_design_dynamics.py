"""Frequency equations and buckling load against closed-form limits and a discretised beam."""

import math

import numpy as np
import pytest
from scipy.linalg import eigh

from flexair.design import (
    DEFAULT_TIP,
    TipBody,
    bending_frequency_hz,
    lateral_torsional_buckling_load_n,
    link_dynamics,
    load_design,
    section_stiffness,
    torsion_frequency_hz,
)

EI, M_PER_L, LENGTH = 0.5, 0.04, 0.35  # a composite-like spring (N m^2, kg/m, m)
GJ, RHO_IP = 0.5, 2.0e-6  # N m^2, kg m


def hermite_cantilever_hz(ei, m, length, tip_mass, elements=24):
    """First bending frequency of a clamped-free beam from cubic Hermite finite elements."""
    n = elements
    h = length / n
    k_e = ei / h**3 * np.array(
        [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
         [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]
    )  # fmt: skip
    m_e = m * h / 420 * np.array(
        [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
         [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]
    )  # fmt: skip
    size = 2 * (n + 1)
    k, mass = np.zeros((size, size)), np.zeros((size, size))
    for e in range(n):
        dofs = slice(2 * e, 2 * e + 4)
        k[dofs, dofs] += k_e
        mass[dofs, dofs] += m_e
    mass[-2, -2] += tip_mass
    omega2 = eigh(k[2:, 2:], mass[2:, 2:], eigvals_only=True)[0]  # clamped root
    return math.sqrt(omega2) / (2 * math.pi)


def linear_shaft_hz(gj, rho_ip, length, tip_inertia, elements=400):
    """First torsion frequency of a clamped-free shaft from linear finite elements."""
    n = elements
    h = length / n
    k, mass = np.zeros((n + 1, n + 1)), np.zeros((n + 1, n + 1))
    for e in range(n):
        k[e : e + 2, e : e + 2] += gj / h * np.array([[1, -1], [-1, 1]])
        mass[e : e + 2, e : e + 2] += rho_ip * h / 6 * np.array([[2, 1], [1, 2]])
    mass[-1, -1] += tip_inertia
    return math.sqrt(eigh(k[1:, 1:], mass[1:, 1:], eigvals_only=True)[0]) / (2 * math.pi)


def test_bending_without_tip_mass_is_the_classical_cantilever():
    expected = 1.875**2 * math.sqrt(EI / (M_PER_L * LENGTH**4)) / (2 * math.pi)
    assert bending_frequency_hz(EI, M_PER_L, LENGTH) == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("mass_ratio", [0.3, 1.0, 5.0, 30.0])
def test_bending_with_tip_mass_matches_a_discretised_beam(mass_ratio):
    tip = mass_ratio * M_PER_L * LENGTH
    solved = bending_frequency_hz(EI, M_PER_L, LENGTH, tip)
    assert solved == pytest.approx(hermite_cantilever_hz(EI, M_PER_L, LENGTH, tip), rel=5e-3)


def test_bending_with_a_heavy_tip_is_the_spring_mass_limit():
    tip = 50 * M_PER_L * LENGTH
    k = 3 * EI / LENGTH**3
    expected = math.sqrt(k / (tip + 33 / 140 * M_PER_L * LENGTH)) / (2 * math.pi)
    assert bending_frequency_hz(EI, M_PER_L, LENGTH, tip) == pytest.approx(expected, rel=1e-3)


def test_a_tip_mass_lowers_the_frequency():
    free = bending_frequency_hz(EI, M_PER_L, LENGTH)
    assert bending_frequency_hz(EI, M_PER_L, LENGTH, DEFAULT_TIP.mass_kg) < 0.5 * free


def test_torsion_without_tip_inertia_is_a_quarter_wave():
    expected = math.pi / (2 * LENGTH) * math.sqrt(GJ / RHO_IP) / (2 * math.pi)
    assert torsion_frequency_hz(GJ, RHO_IP, LENGTH) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("tip_inertia", [RHO_IP * LENGTH, 2.0e-4])
def test_torsion_with_tip_inertia_matches_a_discretised_shaft(tip_inertia):
    solved = torsion_frequency_hz(GJ, RHO_IP, LENGTH, tip_inertia)
    assert solved == pytest.approx(linear_shaft_hz(GJ, RHO_IP, LENGTH, tip_inertia), rel=5e-3)


def test_torsion_with_thrust5_is_nearly_a_torsion_pendulum():
    expected = math.sqrt(GJ / (LENGTH * 2.0e-4)) / (2 * math.pi)
    assert torsion_frequency_hz(GJ, RHO_IP, LENGTH, 2.0e-4) == pytest.approx(expected, rel=0.01)


def test_lateral_torsional_buckling_uses_timoshenkos_cantilever_coefficient():
    # P_cr = 4.013 sqrt(EI_soft GJ) / L^2 (Timoshenko & Gere, cantilever, tip load at centroid)
    load = lateral_torsional_buckling_load_n(0.02, 0.03, 0.35)
    assert load == pytest.approx(4.013 * math.sqrt(0.02 * 0.03) / 0.35**2, rel=1e-3)
    assert lateral_torsional_buckling_load_n(0.02, 0.03, 0.7) == pytest.approx(load / 4)


def test_link_dynamics_uses_each_stiffness_for_its_own_mode():
    design = load_design("flat")
    s = section_stiffness(design)
    d = link_dynamics(design)
    L, m = design.length_m, s.mass_per_length_kg_m
    assert d.horizontal_bending_hz == bending_frequency_hz(s.ei_horizontal_n_m2, m, L, 0.222)
    assert d.vertical_bending_hz == bending_frequency_hz(s.ei_vertical_n_m2, m, L, 0.222)
    assert d.torsion_hz == torsion_frequency_hz(
        s.gj_n_m2, s.rotary_inertia_per_length_kg_m, L, DEFAULT_TIP.rotary_inertia_kg_m2
    )
    lighter = link_dynamics(design, TipBody(mass_kg=0.1, rotary_inertia_kg_m2=1e-4))
    assert lighter.vertical_bending_hz > d.vertical_bending_hz
    assert lighter.torsion_hz > d.torsion_hz


@pytest.mark.parametrize(
    "call",
    [
        lambda: bending_frequency_hz(-1.0, M_PER_L, LENGTH),
        lambda: bending_frequency_hz(EI, M_PER_L, LENGTH, -0.1),
        lambda: torsion_frequency_hz(GJ, 0.0, LENGTH),
        lambda: lateral_torsional_buckling_load_n(0.02, 0.03, 0.0),
        lambda: TipBody(mass_kg=-0.2),
    ],
)
def test_nonsense_inputs_are_refused(call):
    with pytest.raises(ValueError):
        call()
