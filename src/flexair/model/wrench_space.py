"""The thrust wrench space: how much force and torque is left while gravity is compensated.

The paper's claim is that thrust5 on the flexible link expands the feasible wrench space. Here
that is measured as margins: for each controllable wrench axis and sign, the largest extra force
(N) or torque (N m) that the thrusters can add to the hover wrench within their bounds, keeping
every other axis at its hover value.

How: the wrenches the thrusters can make, {A lambda : lower <= lambda <= upper} (A the
controllable rows of Q), form a zonotope: centre A (lower + upper) / 2 plus the generators
g_i = A_i (upper_i - lower_i) / 2 scaled by [-1, 1]. In the span of the generators (rank r) its
facets are exactly the hyperplanes spanned by r - 1 linearly independent generators (the
hyperplane shifting method); a facet's normal n is their generalised cross product and its
offset from the centre is the support value sum_i |n . g_i|. A margin is where the ray from the
hover wrench along +-e_k leaves the zonotope: the smallest slack / rate over the facets it
approaches (0 if e_k leaves the generators' span), and hover is feasible iff the hover wrench
lies within every facet pair and in the span.

Why this and not a solver: it is exact (no iterations and no solver tolerance, only determinants
and a minimum, vectorised in numpy), it equals the linear programmes (HiGHS) it replaced to
~1e-13 where HiGHS itself is exact (tests/model/test_wrench_space.py compares them on every
built-in robot, 50 generated robots at, beyond and on the boundary of hover, and rank-deficient
maps), and it needs no LP solver: scipy.optimize's import (~0.4 s) was most of ``flexair
model``'s start-up. DAQP (the allocation's QP solver) can solve LPs too, but only by
proximal-point iterations, and its warm-start pitfalls with rank-deficient Q (see
allocation/backends/daqp_qp.py) are exactly the maps met here. Rank-deficient A (dependent or
zero rows, thrusters with a zero range) is handled by working in the generators' span;
subsets of dependent generators span no facet and are skipped. The price is the facet count,
C(generators, r - 1): 126 for the loop-link's 9 columns in 6 rows (~1 ms), 142,506 for 30
columns (~1 s); beyond ``MAX_FACET_CANDIDATES`` (44 or more columns in 6 rows) the margins are
the linear programmes of ``wrench_lp`` instead (HiGHS, scipy imported then), equal to ~1e-9.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from flexair.errors import FlexairError
from flexair.model.thrust import WRENCH_ROWS

GRAVITY_M_S2 = 9.80665
# A wrench counts as inside the zonotope up to this fraction of its size (the sum of the
# generators' and the centre's entries): the role of an LP solver's feasibility tolerance.
RELATIVE_TOLERANCE = 1e-9
# A subset of generators spans no facet when its normal's length is below this fraction of the
# product of their lengths (the largest it can be): only rounding is left of a dependent subset.
DEGENERATE_SUBSET = 1e-10
MAX_FACET_CANDIDATES = 1_000_000
_CHUNK = 50_000  # subsets per vectorised batch (bounds the memory of the determinants)


class TooManyFacets(FlexairError):
    """More facet candidates than ``MAX_FACET_CANDIDATES``: the margins go to the LP path."""


@dataclass(frozen=True)
class WrenchMargins:
    hover_feasible: bool
    margins: dict  # e.g. {"fz+": 40.1, "fz-": 45.0, "tx+": ...}; None where hover is infeasible
    min_force_n: float | None  # the smallest force margin over the controllable force axes
    min_torque_n_m: float | None
    hover_max_thrust_ratio: float | None  # largest |lambda| / bound of the least-norm hover

    def to_dict(self) -> dict:
        return {
            "hover_feasible": self.hover_feasible,
            "margins": self.margins,
            "min_force_n": self.min_force_n,
            "min_torque_n_m": self.min_torque_n_m,
            "hover_max_thrust_ratio": self.hover_max_thrust_ratio,
        }


def hover_wrench(mass_kg: float, gravity_m_s2: float = GRAVITY_M_S2) -> np.ndarray:
    """The wrench that holds the robot level against gravity, in the (level) CoG frame."""
    return np.array([0.0, 0.0, mass_kg * gravity_m_s2, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class WrenchZonotope:
    """{A lambda : lower <= lambda <= upper} as its centre and facets, in its span's basis."""

    centre: np.ndarray  # (m,)
    basis: np.ndarray  # (m, r) orthonormal basis of the generators' span
    normals: np.ndarray  # (K, r) unit facet normals, one per pair of opposite facets
    offsets: np.ndarray  # (K,) support value of each normal: the facets are |n . x| <= offset
    tolerance: float  # absolute, in the wrench's units

    def contains(self, wrench: np.ndarray) -> bool:
        offset = wrench - self.centre
        inside = self.basis.T @ offset
        if np.linalg.norm(offset - self.basis @ inside) > self.tolerance:
            return False  # off the span: no thrusts make this wrench
        return bool(np.all(np.abs(self.normals @ inside) <= self.offsets + self.tolerance))

    def ray_exit(self, start: np.ndarray, direction: np.ndarray) -> float:
        """The largest t >= 0 with start + t direction in the zonotope (start inside it)."""
        along = self.basis.T @ direction
        unit = np.linalg.norm(direction)
        if np.linalg.norm(direction - self.basis @ along) > RELATIVE_TOLERANCE * unit:
            return 0.0  # the ray leaves the span at once
        rate = self.normals @ along
        position = self.normals @ (self.basis.T @ (start - self.centre))
        approaching = np.abs(rate) > RELATIVE_TOLERANCE * unit  # the others are parallel to it
        if not np.any(approaching):  # not in exact arithmetic: the normals span the span
            return 0.0
        rate, position = rate[approaching], position[approaching]
        slack = np.maximum(self.offsets[approaching] - np.sign(rate) * position, 0.0)
        return float(np.min(slack / np.abs(rate)))


def wrench_zonotope(A: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> WrenchZonotope:
    """The zonotope of the wrenches A lambda for lower <= lambda <= upper (finite bounds)."""
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise FlexairError("wrench margins need finite thrust bounds")
    half = (upper - lower) / 2.0
    centre = A @ ((upper + lower) / 2.0)
    generators = A * half
    tolerance = RELATIVE_TOLERANCE * max(float(np.abs(generators).sum() + np.abs(centre).sum()),
                                         1.0)
    lengths = np.linalg.norm(generators, axis=0)
    rounding = max(generators.shape) * np.finfo(float).eps
    # a thruster with a zero range (or a zero column of Q) generates nothing
    generators = generators[:, lengths > rounding * (lengths.max() if lengths.size else 0.0)]
    U, singular, _ = np.linalg.svd(generators, full_matrices=False)
    rank = int(np.sum(singular > rounding * (singular[0] if singular.size else 0.0)))
    basis = U[:, :rank]
    reduced = basis.T @ generators  # (r, n): the generators in the span's coordinates
    normals = _facet_normals(reduced, rank)
    offsets = np.abs(normals @ reduced).sum(axis=1)
    return WrenchZonotope(centre, basis, normals, offsets, tolerance)


def _facet_normals(generators: np.ndarray, rank: int) -> np.ndarray:
    """Unit normals of the hyperplanes spanned by rank - 1 independent generators (r, n)."""
    if rank <= 1:
        return np.ones((rank, rank))  # a segment (one facet pair, normal 1) or a point (none)
    count = generators.shape[1]
    candidates = math.comb(count, rank - 1)
    if candidates > MAX_FACET_CANDIDATES:
        raise TooManyFacets(
            f"wrench margins: {count} thrust columns in {rank} independent wrench rows make "
            f"{candidates} facet candidates (at most {MAX_FACET_CANDIDATES} are checked)"
        )
    subsets = itertools.combinations(range(count), rank - 1)
    # the generalised cross product: n_j = (-1)^j det(the subset's rows without coordinate j)
    signs = (-1.0) ** np.arange(rank)
    without = np.array([np.delete(np.arange(rank), j) for j in range(rank)])  # (r, r-1)
    lengths = np.linalg.norm(generators, axis=0)
    found = []
    while chunk := list(itertools.islice(subsets, _CHUNK)):
        index = np.array(chunk)
        rows = generators.T[index]  # (K, r-1, r): each subset's generators as rows
        minors = np.moveaxis(rows[..., without], 2, 1)  # (K, r, r-1, r-1)
        normals = np.linalg.det(minors) * signs
        size = np.linalg.norm(normals, axis=1)
        spans = size > DEGENERATE_SUBSET * np.prod(lengths[index], axis=1)
        found.append(normals[spans] / size[spans, None])
    return np.concatenate(found)


def wrench_margins(
    Q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    rows: tuple[int, ...],
    base_wrench: np.ndarray,
) -> WrenchMargins:
    A = Q[list(rows)]
    b = base_wrench[list(rows)]
    margin_of = _zonotope_margins(A, lower, upper, b, rows)
    if margin_of is None:
        margins = {f"{WRENCH_ROWS[r]}{s}": None for r in rows for s in "+-"}
        return WrenchMargins(False, margins, None, None, None)
    # Thrust use at hover: the least-norm solution (bounds aside), as a fraction of each bound.
    least_norm = np.linalg.pinv(A) @ b
    span = np.maximum(np.abs(upper), np.abs(lower))
    ratio = float(np.max(np.abs(least_norm) / np.where(span > 0, span, 1.0)))
    margins = {f"{WRENCH_ROWS[row]}{'+' if sign > 0 else '-'}": value
               for (row, sign), value in margin_of.items()}
    force = [v for key, v in margins.items() if key[0] == "f"]
    torque = [v for key, v in margins.items() if key[0] == "t"]
    return WrenchMargins(
        True, margins, min(force) if force else None, min(torque) if torque else None, ratio
    )


def _zonotope_margins(A: np.ndarray, lower: np.ndarray, upper: np.ndarray, b: np.ndarray,
                      rows: tuple[int, ...]) -> dict[tuple[int, float], float] | None:
    """{(row, sign): margin} from the zonotope, or None where hover is infeasible; a robot too
    large for the facet count gets the linear programmes instead."""
    if np.any(lower > upper):
        return None
    try:
        zonotope = wrench_zonotope(A, lower, upper)
    except TooManyFacets:
        from flexair.model.wrench_lp import lp_margins

        return lp_margins(A, lower, upper, b, rows)
    if not zonotope.contains(b):
        return None
    margins = {}
    for k, row in enumerate(rows):
        for sign in (1.0, -1.0):
            direction = np.zeros(len(rows))
            direction[k] = sign
            margins[(row, sign)] = zonotope.ray_exit(b, direction)
    return margins
