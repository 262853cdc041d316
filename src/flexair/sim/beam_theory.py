"""Closed-form beam predictions the hinge chain is checked against, and used to set its damping.

Euler-Bernoulli bending and Saint-Venant torsion of a uniform cantilever clamped at x = 0,
optionally with a rigid tip body at x = L (point mass on the axis plus rotary inertia). The
chain's damping coefficients are set from these first-mode frequencies, and the tests compare
the simulated chain's free vibration and static deflection with them.
The frequency equations themselves live in ``flexair.design.dynamics`` (their one home, also
used by the design reports and the regulated-difference reference).
"""

from __future__ import annotations

from flexair.design.dynamics import bending_frequency_hz, torsion_frequency_hz

# The frequencies are the design layer's (one home of the cantilever equations), under the names
# the chain and its tests use.
cantilever_bending_frequency_hz = bending_frequency_hz
cantilever_torsion_frequency_hz = torsion_frequency_hz


def cantilever_tip_deflection_m(tip_force_n: float, ei_n_m2: float, length_m: float) -> float:
    """Static Euler-Bernoulli tip deflection P L^3 / (3 EI) of a massless cantilever."""
    return tip_force_n * length_m**3 / (3.0 * ei_n_m2)


def cantilever_tip_twist_rad(tip_torque_n_m: float, gj_n_m2: float, length_m: float) -> float:
    """Static Saint-Venant tip twist T L / GJ."""
    return tip_torque_n_m * length_m / gj_n_m2
