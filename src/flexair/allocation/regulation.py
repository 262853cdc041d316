"""The regulated-difference objective's one parameter, set from the robot description.

The objective (``Objective.REGULATED_DIFFERENCE``, ``allocator.py``) targets a reference ``r``
that is a first-order low-pass, time constant ``tau``, of the baseline's answer lambda*_k (the
thrust objective's: bounded minimum thrust, the saturated best effort when out of reach)::

    lambda_k = argmin (lambda - r_k)^T W (lambda - r_k)  s.t.  Q_k lambda = w_k, bounds
    r_k = r_{k-1} + beta (lambda*_k - r_{k-1}),   beta = 1 - exp(-dt / tau)

With no bound active lambda*_k = K_k w_k and lambda_k = K_k w_k + P_k r_k (P the null-space
projector). Every lambda* lies in the box, so r does too, and lambda_k is the W-projection of r_k
onto the feasible set F_k, which holds lambda*_k: the projection being non-expansive,
|lambda_k - lambda*_k|_W <= |r_k - lambda*_k|_W, the spread of the baseline's own answers over
the last ~tau, whatever the bounds do. (A reference on the unbounded K w, flexair's first rule,
lies outside the box whenever a bound is active and lost generated robot 44: README.) With the
active set held, the problem reduces to the free columns and the argument below applies to it
unchanged. Linearised about hover,
a change dQ (from the flexible links' motion) gives dlambda = dlambda_min L(s) +
dlambda_least_change (1 - L(s)) with L(s) = 1 / (1 + s tau): below the corner f_c = 1/(2 pi tau)
the allocation is minimum thrust, the baseline's (memoryless) loop; above it the least change,
the thrust-difference answer that suppresses the structural modes, diluted by |L| ~ f_c / f.
There is no integrator in the null space (thrust-difference's ``e_k = P_k lambda_{k-1}`` is one,
fed by every change of Q), so no loop through Q can make it drift.

``tau`` is chosen so the dilution at the lowest structural mode f_1 is MODE_DILUTION:
``tau = 1 / (2 pi MODE_DILUTION f_1)``. f_1 is estimated from the description (each flexible
link as a clamped-free beam carrying everything beyond it: an underestimate for links that close
a loop, which only lengthens tau) or taken from ``flexair modes`` / an identification (pass
``lowest_mode_hz``). A robot without flexible links has no mode to protect: tau is one control
period's worth of pull per Q period (the objective is then minimum thrust in effect).
"""

from __future__ import annotations

import math

from flexair.description import Description
from flexair.description.schema import FlexibleLink
from flexair.design.dynamics import bending_frequency_hz

# Fraction of the minimum-thrust redistribution let through at the lowest structural mode
# (|L(2 pi f_1)| ~ f_c / f_1). 0.1 keeps ~90 % of thrust-difference's answer there.
MODE_DILUTION = 0.1
# Without flexible links: follow minimum thrust within this (s).
RIGID_TIME_CONSTANT_S = 0.05


def lowest_mode_hz(description: Description) -> float | None:
    """The lowest first bending frequency (Hz) of the flexible links, horizontal or vertical,
    each link clamped at its parent and carrying the mass beyond it as a tip mass; None without
    flexible links."""
    frequencies = []
    for link in description.flexible_links:
        tip = _mass_beyond(description, link)
        spring = link.spring
        per_length = link.mass_kg / link.length_m
        for ei in (spring.ei_horizontal_n_m2, spring.ei_vertical_n_m2):
            frequencies.append(bending_frequency_hz(ei, per_length, link.length_m, tip))
    return min(frequencies) if frequencies else None


def null_time_constant_s(description: Description, mode_hz: float | None = None) -> float:
    """tau of the regulated-difference reference: ``1 / (2 pi MODE_DILUTION f_1)``."""
    f_1 = mode_hz if mode_hz is not None else lowest_mode_hz(description)
    if f_1 is None:
        return RIGID_TIME_CONSTANT_S
    if not (math.isfinite(f_1) and f_1 > 0):
        raise ValueError(f"lowest mode must be a positive frequency, got {f_1}")
    return 1.0 / (2.0 * math.pi * MODE_DILUTION * f_1)


def _mass_beyond(description: Description, link: FlexibleLink) -> float:
    """Mass of the links (and point masses on them) reached from ``link`` through its child
    joints, not counting ``link`` itself; a loop's target is not followed (it is the base side)."""
    children: dict[str, list[str]] = {}
    for joint in description.joints:
        children.setdefault(joint.parent, []).append(joint.child)
    seen = {link.name}
    stack = list(children.get(link.name, ()))
    while stack:
        name = stack.pop()
        if name in seen:
            continue
        seen.add(name)
        stack.extend(children.get(name, ()))
    seen.discard(link.name)
    masses = {m.name: m.mass_kg for m in description.links}
    total = sum(masses[name] for name in seen)
    total += sum(m.mass_kg for m in description.masses if m.link in seen)
    return float(total)
