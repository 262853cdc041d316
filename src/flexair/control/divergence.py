"""Early signs that the allocation is leaving its operating point, flagged every control cycle.

Three flags (bits of ``Command.divergence``), each cheap enough for the 200 Hz cycle (scalar
filters; the bound check runs at the Q rate):

- NULLSPACE_GROWING: the thrust distribution inside Q's null space (``nullspace_norm``, measured
  from the minimum-norm thrust) is growing, its 0.5 s average above 1.5 x its 5 s average, or
  is large, above half a thruster's share of the hover thrust; both only above a floor of a
  tenth of that share. The paper's thrust-difference objective drifts this way (issue 14).
- PINNED: a thrust column has sat on one of its bounds for PINNED_S: the allocator has lost
  that freedom; with a bound held long the next demand may be out of reach.
- OSCILLATION: the flexible link's thruster (thrust5) commands an oscillation above the control
  band: its command high-passed at twice the attitude loop's natural frequency
  (sqrt(kp_roll_pitch) / 2 pi) has an RMS (1 s) above OSCILLATION_FRACTION of its maximum.
"""

from __future__ import annotations

import math

import numpy as np

from flexair.description import Description
from flexair.model.thrust import ThrustLayout

NULLSPACE_GROWING = 1
PINNED = 2
OSCILLATION = 4
FLAGS = {NULLSPACE_GROWING: "nullspace-growing", PINNED: "pinned", OSCILLATION: "oscillation"}

FAST_S, SLOW_S = 0.5, 5.0
GROWTH_RATIO = 1.5
LARGE_SHARE = 0.5  # of a thruster's hover share
FLOOR_SHARE = 0.1
PINNED_S = 0.5
CHECK_HZ = 20.0  # bound checks per second
OSCILLATION_FRACTION = 0.0125  # of thrust5's maximum (0.25 N of 20 N)
RMS_S = 1.0
BOUND_TOLERANCE = 1e-6


def flag_names(mask: int) -> tuple[str, ...]:
    """The names of the flags set in ``mask``."""
    return tuple(name for bit, name in FLAGS.items() if mask & bit)


def _smoothing(rate_hz: float, time_constant_s: float) -> float:
    return -math.expm1(-1.0 / (rate_hz * time_constant_s))


class DivergenceMonitor:
    """Per-cycle flags for one flight; ``update`` returns the bit mask of this cycle."""

    def __init__(self, description: Description, layout: ThrustLayout, mass_kg: float,
                 rate_hz: float) -> None:
        share = mass_kg * 9.80665 / max(layout.n_thrusters, 1)
        self._floor = FLOOR_SHARE * share
        self._large = LARGE_SHARE * share
        self._fast_gain = _smoothing(rate_hz, FAST_S)
        self._slow_gain = _smoothing(rate_hz, SLOW_S)
        self._fast = self._slow = 0.0
        self._lower = layout.lower_n
        self._upper = layout.upper_n
        self._stride = max(1, round(rate_hz / CHECK_HZ))
        self._pinned_checks = max(1, math.ceil(PINNED_S * rate_hz / self._stride))
        self._pinned_run = np.zeros(layout.n_columns, dtype=int)
        self._pinned = False
        self._cycle = 0
        tracked = description.flexible_thruster
        self._column = -1
        self._oscillation_limit = math.inf
        if tracked is not None and tracked in layout.names:
            index = layout.names.index(tracked)
            self._column = layout.columns[index][0]
            self._oscillation_limit = OSCILLATION_FRACTION * float(layout.total_max_n[index])
        band_hz = 2.0 * math.sqrt(description.control.roll_pitch.p) / (2.0 * math.pi)
        self._band_gain = _smoothing(rate_hz, 1.0 / (2.0 * math.pi * band_hz))
        self._rms_gain = _smoothing(rate_hz, RMS_S)
        self._low: float | None = None
        self._power = 0.0

    def update(self, lambda_full: np.ndarray, nullspace_norm: float) -> int:
        mask = 0
        if math.isfinite(nullspace_norm):
            self._fast += self._fast_gain * (nullspace_norm - self._fast)
            self._slow += self._slow_gain * (nullspace_norm - self._slow)
        fast = self._fast
        if fast > self._floor and (fast > GROWTH_RATIO * self._slow or fast > self._large):
            mask |= NULLSPACE_GROWING
        if self._cycle % self._stride == 0:
            lam = lambda_full
            at_bound = ((lam <= self._lower + BOUND_TOLERANCE)
                        | (lam >= self._upper - BOUND_TOLERANCE))
            self._pinned_run = np.where(at_bound, self._pinned_run + 1, 0)
            self._pinned = bool(self._pinned_run.max() >= self._pinned_checks)
        self._cycle += 1
        if self._pinned:
            mask |= PINNED
        if self._column >= 0:
            value = float(lambda_full[self._column])
            if self._low is None:
                self._low = value
            self._low += self._band_gain * (value - self._low)
            high = value - self._low
            self._power += self._rms_gain * (high * high - self._power)
            if self._power > self._oscillation_limit * self._oscillation_limit:
                mask |= OSCILLATION
        return mask
