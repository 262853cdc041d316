"""A PID term with a bounded integral and conditional integration (anti-windup)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexair.description import PidGains


class Pid:
    """Vector PID: ``output = -(p e + i integral(e) + d e_dot)`` is left to the caller's sign.

    ``update`` returns ``p e + i integral + d e_rate``. The integral's contribution is clamped to
    ``gains.integral_limit``, and integration pauses while ``hold_integral`` is set (e.g. while
    the allocator is saturated), so a long saturation cannot wind it up.

    The arithmetic runs on Python floats (``update_floats``): for vectors of one to three
    entries numpy's per-call dispatch costs more than the products, and elementwise IEEE
    arithmetic in the same order gives the same numbers either way.
    """

    def __init__(self, gains: PidGains, size: int) -> None:
        self.gains = gains
        self._integral = [0.0] * size
        self._bound = gains.integral_limit / gains.i if gains.i > 0 else 0.0
        self._integrates = gains.i > 0
        self._gains = (gains.p, gains.i, gains.d)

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
        if self._integrates and not hold_integral:
            bound = self._bound
            low = -bound
            for k, e in enumerate(error):
                # max then min, NaN kept: what np.minimum(np.maximum(x, -b), b) gives
                value = max(integral[k] + e * dt_s, low)
                integral[k] = min(value, bound)
        p, i, d = self._gains
        return [p * e + i * s + d * r
                for e, s, r in zip(error, integral, error_rate, strict=True)]
