"""A PID term with a bounded integral and conditional integration (anti-windup)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexair.description import PidGains


class Pid:
    """Vector PID: ``output = -(p e + i integral(e) + d e_dot)`` is left to the caller's sign.

    ``update`` returns ``p e + i integral + d e_rate``. The integral's contribution is clamped to
    ``gains.integral_limit``, and integration pauses while ``hold_integral`` is set (e.g. while
    the allocator is saturated), so a long saturation cannot wind it up. ``gains`` is one set for
    every entry, or a sequence of one set per entry (``size`` is then its length): the pose
    controller runs x, y, z as one PID and roll, pitch, yaw as another.

    The arithmetic runs on Python floats (``update_floats``): for vectors of one to three
    entries numpy's per-call dispatch costs more than the products, and elementwise IEEE
    arithmetic in the same order gives the same numbers either way.
    """

    def __init__(self, gains: PidGains | Sequence[PidGains], size: int | None = None) -> None:
        per_entry = ([gains] * size if isinstance(gains, PidGains) and size is not None
                     else list(gains) if not isinstance(gains, PidGains) else None)
        if per_entry is None:
            raise ValueError("a PID with one set of gains needs its size")
        self.gains = gains
        self._integral = [0.0] * len(per_entry)
        # the entries that integrate, with the bound of their integral
        self._integrating = [(k, g.integral_limit / g.i) for k, g in enumerate(per_entry)
                             if g.i > 0]
        self._gains = [(g.p, g.i, g.d) for g in per_entry]

    @property
    def integral(self) -> np.ndarray:
        """The integral of the error (a copy)."""
        return np.array(self._integral)

    def reset(self) -> None:
        self._integral = [0.0] * len(self._integral)

    def update(
        self, error: np.ndarray, error_rate: np.ndarray, dt_s: float, hold_integral: bool = False
    ) -> np.ndarray:
        return np.array(self.update_floats(np.asarray(error, dtype=float).tolist(),
                                           np.asarray(error_rate, dtype=float).tolist(),
                                           dt_s, hold_integral))

    def update_floats(self, error: Sequence[float], error_rate: Sequence[float], dt_s: float,
                      hold_integral: bool = False) -> list[float]:
        """``update`` on Python floats (one per entry)."""
        integral = self._integral
        if not hold_integral:
            for k, bound in self._integrating:
                # max then min, NaN kept: what np.minimum(np.maximum(x, -b), b) gives
                value = max(integral[k] + error[k] * dt_s, -bound)
                integral[k] = min(value, bound)
        return [p * e + i * s + d * r for (p, i, d), e, s, r
                in zip(self._gains, error, integral, error_rate, strict=True)]
