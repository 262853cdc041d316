"""A PID term with a bounded integral and conditional integration (anti-windup)."""

from __future__ import annotations

import numpy as np

from flexair.description import PidGains


class Pid:
    """Vector PID: ``output = -(p e + i integral(e) + d e_dot)`` is left to the caller's sign.

    ``update`` returns ``p e + i integral + d e_rate``. The integral's contribution is clamped to
    ``gains.integral_limit``, and integration pauses while ``hold_integral`` is set (e.g. while
    the allocator is saturated), so a long saturation cannot wind it up.
    """

    def __init__(self, gains: PidGains, size: int) -> None:
        self.gains = gains
        self.integral = np.zeros(size)

    def reset(self) -> None:
        self.integral[:] = 0.0

    def update(
        self, error: np.ndarray, error_rate: np.ndarray, dt_s: float, hold_integral: bool = False
    ) -> np.ndarray:
        g = self.gains
        if g.i > 0 and not hold_integral:
            self.integral += error * dt_s
            bound = g.integral_limit / g.i
            # clip in place (ndarray.clip's Python wrapper costs 3x these two ufunc calls)
            np.minimum(np.maximum(self.integral, -bound, out=self.integral), bound,
                       out=self.integral)
        return g.p * error + g.i * self.integral + g.d * error_rate
