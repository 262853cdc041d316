"""A structural notch on the desired wrench: the controller's feedback cut at a flexible mode.

A flexible link's bending mode sits a few times above the attitude loop's bandwidth, so the
loop's phase there is whatever the sensors, the motor lag and the D term make it. If the loop
feeds the mode energy (``flexair modes`` then shows a structural mode that is damped in the open
loop and negatively damped in the closed loop), the thrusters and the mode settle into a limit
cycle held by the thrust bounds. A notch on the wrench the pose controller asks for, centred on
the mode's open-loop frequency, removes the controller's answer at that frequency on every
path (base attitude, position, the tracked thrusters' reaction) and passes the slow commands
with little phase: at a tenth of the centre frequency a notch of quality 1 costs about 6 deg.
This is the structural filter of flight control; the same biquad as PX4's and Betaflight's
rate-loop notches, placed on the wrench so that every axis and every thruster is cut at once.

Each section is the RBJ audio-EQ-cookbook notch (unit gain at 0 Hz and at Nyquist, zero gain at
the centre), run in transposed direct form II on Python floats (six rows: numpy's per-call cost
would exceed the arithmetic). The first sample sets the state to the steady state of that
input, so switching the filter on adds no transient.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from flexair.errors import FlexairError


class _Section:
    """One biquad notch over as many channels as its first input has."""

    def __init__(self, centre_hz: float, quality: float, rate_hz: float) -> None:
        w0 = 2.0 * math.pi * centre_hz / rate_hz
        alpha = math.sin(w0) / (2.0 * quality)
        a0 = 1.0 + alpha
        self.b0 = self.b2 = 1.0 / a0
        self.b1 = self.a1 = -2.0 * math.cos(w0) / a0
        self.a2 = (1.0 - alpha) / a0
        self.state: list[list[float]] | None = None  # [s1, s2] per channel

    def step(self, values: list[float]) -> list[float]:
        b0, b1, b2, a1, a2 = self.b0, self.b1, self.b2, self.a1, self.a2
        if self.state is None:  # the steady state of this input: output = input
            self.state = [[x * (1.0 - b0), x * (b2 - a2)] for x in values]
        out = []
        for x, s in zip(values, self.state, strict=True):
            y = b0 * x + s[0]
            s[0] = b1 * x - a1 * y + s[1]
            s[1] = b2 * x - a2 * y
            out.append(y)
        return out


def check_notches(centres_hz: Sequence[float], quality: float, rate_hz: float) -> None:
    """One-line errors for notches a loop at ``rate_hz`` cannot hold."""
    nyquist = 0.5 * rate_hz
    for centre in centres_hz:
        if not 0.0 < centre < nyquist:
            raise FlexairError(f"structural notch at {centre:g} Hz: it must lie between 0 "
                               f"and the control rate's Nyquist frequency {nyquist:g} Hz")
    if not quality > 0.0:
        raise FlexairError(f"structural notch quality must be positive, got {quality:g}")


class WrenchNotch:
    """Notches at ``centres_hz`` (each of quality ``quality``: centre / -3 dB width) on a
    vector (the wrench) sampled at ``rate_hz``."""

    def __init__(self, centres_hz: Sequence[float], quality: float, rate_hz: float) -> None:
        check_notches(centres_hz, quality, rate_hz)
        self.centres_hz = tuple(float(c) for c in centres_hz)
        self.quality = float(quality)
        self.rate_hz = float(rate_hz)
        self._sections = [_Section(c, quality, rate_hz) for c in self.centres_hz]

    def reset(self) -> None:
        for section in self._sections:
            section.state = None

    def filter(self, wrench: np.ndarray) -> np.ndarray:
        values = wrench.tolist()
        for section in self._sections:
            values = section.step(values)
        return np.array(values)

    def gain(self, frequency_hz: float) -> float:
        """The cascade's gain magnitude at ``frequency_hz`` (for reports and tests)."""
        z = np.exp(-1j * 2.0 * math.pi * frequency_hz / self.rate_hz)
        total = 1.0
        for s in self._sections:
            total *= abs((s.b0 + s.b1 * z + s.b2 * z * z) / (1.0 + s.a1 * z + s.a2 * z * z))
        return float(total)
