"""Between the virtual thrusts and what the motors and gimbals are commanded (eq. 1-3).

The one implementation of eqs. (1)-(2); ``flexair.model.thrust`` applies it to a robot's layout
and ``flexair.allocation`` re-exports it for users of the allocator alone.

A vectoring thruster is allocated as two virtual thrusters, vertical (z) then horizontal (y),
adjacent in ``lambda_full``; fixed thrusters follow with one column each (paper eq. 3). The QP
bounds each virtual component separately, so a (z, y) pair inside its box can still ask for more
total thrust than the rotor has: ``to_thruster_commands`` clips the magnitude (keeping the angle)
and says which thrusters it clipped, so that the saturation is visible in the logs.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from flexair.errors import AllocationError


class ThrusterCommands:
    """Per-thruster total thrust, vectoring angle and which totals were clipped to the maximum.

    Unpacks as ``lambda_total, phi = to_thruster_commands(...)``; ``clipped`` is an attribute.
    ``phi`` is 0.0 (never NaN) for fixed thrusters.
    """

    __slots__ = ("lambda_total", "phi", "clipped")

    def __init__(self, lambda_total: np.ndarray, phi: np.ndarray, clipped: np.ndarray) -> None:
        self.lambda_total = lambda_total
        self.phi = phi
        self.clipped = clipped

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.lambda_total, self.phi))

    def __repr__(self) -> str:
        return (
            f"ThrusterCommands(lambda_total={self.lambda_total!r}, phi={self.phi!r}, "
            f"clipped={self.clipped!r})"
        )


def _flags(vectoring: Sequence[bool]) -> np.ndarray:
    flags = np.array([bool(v) for v in vectoring], dtype=bool)
    if flags.ndim != 1 or flags.size == 0:
        raise AllocationError("vectoring must list one flag per thruster")
    if np.any(flags[1:] & ~flags[:-1]):
        raise AllocationError("vectoring thrusters must come before fixed ones (paper eq. 3)")
    return flags


def column_count(vectoring: Sequence[bool]) -> int:
    """N = 2 N_r + N_s, the length of lambda_full for this thruster list."""
    flags = _flags(vectoring)
    return int(flags.size + flags.sum())


def to_thruster_commands(
    lambda_full: Sequence[float] | np.ndarray,
    vectoring: Sequence[bool],
    max_thrust: float | Sequence[float] | np.ndarray | None = None,
) -> ThrusterCommands:
    """Total thrust and vectoring angle per thruster from ``lambda_full`` (paper eq. 1-2).

    ``lambda_total = hypot(lambda_z, lambda_y)`` and ``phi = atan2(lambda_y, lambda_z)`` for a
    vectoring thruster; ``lambda_total = lambda`` and ``phi = 0`` for a fixed one. With
    ``max_thrust`` (scalar or per thruster), totals above it are clipped, the angle is kept and
    ``clipped`` marks them.
    """
    flags = _flags(vectoring)
    values = np.asarray(lambda_full, dtype=float)
    expected = int(flags.size + flags.sum())
    if values.shape != (expected,):
        raise AllocationError(
            f"lambda_full must have shape ({expected},) for {flags.sum()} vectoring and "
            f"{flags.size - flags.sum()} fixed thrusters, got {values.shape}"
        )
    limit = None
    if max_thrust is not None:
        limit = np.broadcast_to(np.asarray(max_thrust, dtype=float), flags.shape)
    return thruster_commands_unchecked(values, int(flags.sum()), limit)


def totals_and_angles(values: np.ndarray, vectoring_count: int
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Per thruster the total thrust (unclipped) and the angle phi, from a checked
    ``lambda_full`` whose first ``2 vectoring_count`` entries are the (z, y) pairs."""
    if vectoring_count == 0:  # fixed thrusters only (every cycle of such a robot): no pairs
        return values.copy(), np.zeros(values.size)
    # (every control cycle: the z and y components as strided views and the ufuncs writing
    # into the outputs, without the pairs' reshape and two concatenations; the same ufunc calls)
    end = 2 * vectoring_count
    z, y = values[0:end:2], values[1:end:2]
    count = values.size - vectoring_count
    total, phi = np.empty(count), np.zeros(count)
    np.hypot(z, y, out=total[:vectoring_count])
    total[vectoring_count:] = values[end:]
    np.arctan2(y, z, out=phi[:vectoring_count])
    return total, phi


def thruster_commands_unchecked(values: np.ndarray, vectoring_count: int,
                                limit: np.ndarray | None) -> ThrusterCommands:
    """The arithmetic of ``to_thruster_commands`` for inputs already checked (the control loop
    calls it every cycle with a layout validated once)."""
    total, phi = totals_and_angles(values, vectoring_count)
    if limit is None:
        return ThrusterCommands(total, phi, np.zeros(total.size, dtype=bool))
    clipped = total > limit
    return ThrusterCommands(np.where(clipped, limit, total), phi, clipped)


def from_thruster_commands(
    lambda_total: Sequence[float] | np.ndarray,
    phi: Sequence[float | None] | np.ndarray | None,
    vectoring: Sequence[bool],
) -> np.ndarray:
    """``lambda_full`` from total thrusts and angles: z = T cos(phi), y = T sin(phi).

    Angles of fixed thrusters are ignored (they may be None); ``phi=None`` means all zero.
    """
    flags = _flags(vectoring)
    totals = np.asarray(lambda_total, dtype=float)
    if totals.shape != flags.shape:
        raise AllocationError(f"lambda_total must have shape {flags.shape}, got {totals.shape}")
    if phi is None:
        angles = np.zeros(flags.size)
    else:
        angle_list = list(phi)
        if len(angle_list) != flags.size:
            raise AllocationError(f"phi must have {flags.size} entries, got {len(angle_list)}")
        angles = np.array([0.0 if (a is None or not v) else float(a)
                           for a, v in zip(angle_list, flags, strict=True)])
    vectoring_count = int(flags.sum())
    pairs = np.stack(
        [totals[:vectoring_count] * np.cos(angles[:vectoring_count]),
         totals[:vectoring_count] * np.sin(angles[:vectoring_count])],
        axis=1,
    )
    return np.concatenate([pairs.ravel(), totals[vectoring_count:]])
