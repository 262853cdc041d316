"""Closed-form beam predictions the hinge chain is checked against, and used to set its damping.

Euler-Bernoulli bending and Saint-Venant torsion of a uniform cantilever clamped at x = 0,
optionally with a rigid tip body at x = L (point mass on the axis plus rotary inertia). The
chain's damping coefficients are set from these first-mode frequencies, and the tests compare
the simulated chain's free vibration and static deflection with them.
``flexair.design.dynamics`` solves the same frequency equations for the design reports and the
regulated-difference reference; why the two are not merged is said there.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq

_BETA_L_CLAMPED_FREE = 1.8751040687119611  # first root of 1 + cos(x) cosh(x) = 0


def cantilever_bending_frequency_hz(
    ei_n_m2: float,
    mass_per_length_kg_m: float,
    length_m: float,
    tip_mass_kg: float = 0.0,
    tip_rotary_inertia_kg_m2: float = 0.0,
) -> float:
    """First Euler-Bernoulli bending frequency of a clamped-free beam with a tip body.

    Solves the exact characteristic equation (tip mass M and tip rotary inertia J about the
    bending axis through the tip, beta^4 = mu omega^2 / EI):
    1 + c C + (M b/mu)(c S - s C) - (J b^3/mu)(C s + S c) - (M J b^4/mu^2)(1 - c C) = 0,
    with c, s = cos, sin(bL) and C, S = cosh, sinh(bL).
    """
    mu, length = mass_per_length_kg_m, length_m
    if tip_mass_kg == 0.0 and tip_rotary_inertia_kg_m2 == 0.0:
        beta = _BETA_L_CLAMPED_FREE / length
        return beta**2 * math.sqrt(ei_n_m2 / mu) / (2.0 * math.pi)

    def characteristic(beta_l: float) -> float:
        b = beta_l / length
        c, s = math.cos(beta_l), math.sin(beta_l)
        ch, sh = math.cosh(beta_l), math.sinh(beta_l)
        m_term = tip_mass_kg * b / mu
        j_term = tip_rotary_inertia_kg_m2 * b**3 / mu
        return (
            1.0
            + c * ch
            + m_term * (c * sh - s * ch)
            - j_term * (ch * s + sh * c)
            - m_term * j_term * (1.0 - c * ch)
        )

    # The tip body only lowers the first root below the clamped-free one: bracket it there.
    grid = [_BETA_L_CLAMPED_FREE * (k + 1) / 400.0 for k in range(400)]
    lo = 1e-6
    f_lo = characteristic(lo)
    for hi in grid:
        f_hi = characteristic(hi)
        if f_lo * f_hi <= 0.0:
            beta_l = brentq(characteristic, lo, hi, xtol=1e-14)
            beta = beta_l / length
            return beta**2 * math.sqrt(ei_n_m2 / mu) / (2.0 * math.pi)
        lo, f_lo = hi, f_hi
    raise ValueError("no bending root below the clamped-free one")


def cantilever_torsion_frequency_hz(
    gj_n_m2: float,
    polar_inertia_per_length_kg_m: float,
    length_m: float,
    tip_polar_inertia_kg_m2: float = 0.0,
) -> float:
    """First Saint-Venant torsion frequency of a clamped-free shaft with a tip rotary inertia.

    theta = sin(beta x), beta = omega sqrt(rho Ip / GJ); the tip condition gives
    beta L tan(beta L) = rho Ip L / J_tip (beta L = pi/2 without a tip body).
    """
    rho_ip = polar_inertia_per_length_kg_m
    if tip_polar_inertia_kg_m2 == 0.0:
        beta_l = math.pi / 2.0
    else:
        ratio = rho_ip * length_m / tip_polar_inertia_kg_m2
        beta_l = brentq(lambda x: x * math.tan(x) - ratio, 1e-12, math.pi / 2.0 - 1e-12)
    beta = beta_l / length_m
    return beta * math.sqrt(gj_n_m2 / rho_ip) / (2.0 * math.pi)


def cantilever_tip_deflection_m(tip_force_n: float, ei_n_m2: float, length_m: float) -> float:
    """Static Euler-Bernoulli tip deflection P L^3 / (3 EI) of a massless cantilever."""
    return tip_force_n * length_m**3 / (3.0 * ei_n_m2)


def cantilever_tip_twist_rad(tip_torque_n_m: float, gj_n_m2: float, length_m: float) -> float:
    """Static Saint-Venant tip twist T L / GJ."""
    return tip_torque_n_m * length_m / gj_n_m2
