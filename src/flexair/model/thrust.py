"""The thrust model and the wrench-allocation matrix Q(q), built here and nowhere else.

A vectoring thruster is two virtual thrusters at the same point (paper Fig. 3b): a vertical one
along the rotor axis at zero gimbal angle (u_iz) and a horizontal one along
u_iy = gimbal_axis x u_iz, so a positive gimbal angle phi tilts the rotor by a positive rotation
about the gimbal axis and lambda_iz u_iz + lambda_iy u_iy = lambda_total * u(phi).
lambda_full orders them as eq. (3): (z, y) pairs of the vectoring thrusters, then the fixed ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flexair.description import Description
from flexair.model.thrust_conversion import from_thruster_commands, totals_and_angles

WRENCH_ROWS = ("fx", "fy", "fz", "tx", "ty", "tz")
_NEXT = np.array([1, 2, 0])  # y, z, x
_AFTER = np.array([2, 0, 1])  # z, x, y


@dataclass(frozen=True)
class ThrustLayout:
    """Which thruster owns which columns of Q and entries of lambda_full, and their bounds.

    The index arrays derived from ``columns`` are computed once (``cached_property``): Q is
    rebuilt from them at the Q rate and thrust commands every control cycle.
    """

    names: tuple[str, ...]  # physical thrusters in lambda_full order
    vectoring: tuple[bool, ...]
    columns: tuple[tuple[int, ...], ...]  # per thruster: (z, y) or (single,)
    sigma_m: np.ndarray  # per physical thruster
    lower_n: np.ndarray  # per column of Q
    upper_n: np.ndarray
    weights: np.ndarray  # diag of W (eq. 10)
    total_max_n: np.ndarray  # per physical thruster
    total_min_n: np.ndarray

    @property
    def n_columns(self) -> int:
        return len(self.lower_n)

    @cached_property
    def n_vectoring(self) -> int:
        return sum(self.vectoring)

    @cached_property
    def column_owner(self) -> np.ndarray:
        """The physical thruster of each column of Q."""
        return np.array([i for i, cols in enumerate(self.columns) for _ in cols])

    @cached_property
    def column_sigma(self) -> np.ndarray:
        """The reaction-torque ratio of each column's thruster, as a column (N x 1)."""
        return self.sigma_m[self.column_owner][:, None]

    @cached_property
    def column_is_y(self) -> np.ndarray:
        """True for the horizontal virtual thruster of a vectoring pair."""
        return np.array([k == 1 for cols in self.columns for k in range(len(cols))])

    @property
    def n_thrusters(self) -> int:
        return len(self.names)

    def columns_of(self, name: str) -> tuple[int, ...]:
        """The columns of Q (and of lambda_full) that thruster ``name`` owns."""
        return self.columns[self.names.index(name)]

    def column_labels(self) -> list[str]:
        labels = []
        for name, cols in zip(self.names, self.columns, strict=True):
            labels += [f"{name}.z", f"{name}.y"] if len(cols) == 2 else [name]
        return labels


def thrust_layout(
    description: Description, weight_z: float | None = None, weight_y: float | None = None
) -> ThrustLayout:
    """Order the thrusters as eq. (3) and build bounds and the weights of eq. (10).

    A vectoring thruster's vertical virtual thrust is bounded by [thrust_min, thrust_max] and its
    horizontal one by +-thrust_max (as the authors' allocator); the total is clipped afterwards.
    """
    wz = description.control.weight_z if weight_z is None else weight_z
    wy = description.control.weight_y if weight_y is None else weight_y
    ordered = [t for t in description.thrusters if t.kind == "vectoring"]
    ordered += [t for t in description.thrusters if t.kind == "fixed"]
    columns, lower, upper, weights = [], [], [], []
    for thruster in ordered:
        start = len(lower)
        if thruster.kind == "vectoring":
            columns.append((start, start + 1))
            lower += [thruster.thrust_min_n, -thruster.thrust_max_n]
            upper += [thruster.thrust_max_n, thruster.thrust_max_n]
            weights += [wz, wy]
        else:
            columns.append((start,))
            lower.append(thruster.thrust_min_n)
            upper.append(thruster.thrust_max_n)
            weights.append(wz)
    return ThrustLayout(
        names=tuple(t.name for t in ordered),
        vectoring=tuple(t.kind == "vectoring" for t in ordered),
        columns=tuple(columns),
        sigma_m=np.array([t.sigma_m for t in ordered]),
        lower_n=np.array(lower),
        upper_n=np.array(upper),
        weights=np.array(weights),
        total_max_n=np.array([t.thrust_max_n for t in ordered]),
        total_min_n=np.array([t.thrust_min_n for t in ordered]),
    )


def unit_wrench(u: np.ndarray, p: np.ndarray, sigma: float) -> np.ndarray:
    """Eq. (5): the wrench of a unit thrust along u at p, with reaction torque sigma * u."""
    return np.concatenate([u, np.cross(p, u) + sigma * u])


def allocation_matrix(
    layout: ThrustLayout,
    positions: np.ndarray,
    axes_z: np.ndarray,
    axes_y: np.ndarray,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. (6): Q (6 x N) from thruster positions p_i (CoG frame) and virtual axes u_iz, u_iy.

    ``positions``, ``axes_z`` and ``axes_y`` have one row per physical thruster (``axes_y`` rows
    of fixed thrusters are ignored). Column k is ``unit_wrench`` of its virtual thruster,
    computed for all columns at once.
    """
    owner = layout.column_owner
    # (ndarray.take: the same gather as fancy indexing at a third of its cost on these sizes)
    u = np.where(layout.column_is_y[:, None], axes_y.take(owner, axis=0),
                 axes_z.take(owner, axis=0))
    p = positions.take(owner, axis=0)
    Q = np.empty((6, layout.n_columns)) if out is None else out
    Q[:3] = u.T
    # p x u + sigma u, its three components at once through the cyclic permutations of (x, y, z)
    # (row tx is p_y u_z - p_z u_y + sigma u_x, and so on: the same operations, a third the calls)
    Q[3:] = (p.take(_NEXT, axis=1) * u.take(_AFTER, axis=1)
             - p.take(_AFTER, axis=1) * u.take(_NEXT, axis=1) + layout.column_sigma * u).T
    return Q


def thrust_commands(layout: ThrustLayout, lambda_full: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (1)-(2): per physical thruster the total thrust and the gimbal angle phi.

    phi is 0 for a fixed thruster. The total of a vectoring thruster is clipped to its bounds
    (the QP bounds the two components as a box, whose corners exceed thrust_max); NaN never
    leaves this function (it becomes the lower bound).
    """
    values = np.asarray(lambda_full, dtype=float)
    # every cycle: the entries' sum is finite iff every entry is, unless finite entries overflow
    # it (then the exact test below changes nothing)
    if not math.isfinite(sum(values.tolist())):
        values = np.where(np.isfinite(values), values, 0.0)
    total, phi = totals_and_angles(values, layout.n_vectoring)
    # one clip (min <= max): what clipping to thrust_max and then to [min, max] would give; in
    # place, total being this call's own array
    np.maximum(total, layout.total_min_n, out=total)
    return np.minimum(total, layout.total_max_n, out=total), phi


def virtual_thrusts(layout: ThrustLayout, total: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """The inverse of ``thrust_commands``: lambda_full from totals and gimbal angles."""
    return from_thruster_commands(total, phi, layout.vectoring)
