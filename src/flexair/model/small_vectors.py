"""Arithmetic on 3- to 10-element vectors without numpy's per-call dispatch.

The control cycle and the loop closure call these thousands of times a second on tiny arrays,
where numpy's Python-level wrappers cost more than the arithmetic. Each computes exactly what
the numpy function it replaces computes (the same operations in the same order), so results
stay bit-identical.
"""

from __future__ import annotations

import math

import numpy as np


def norm(v: np.ndarray) -> float:
    """|v| of a 1-D float vector: ``np.linalg.norm(v)`` is ``sqrt(v.dot(v))`` too."""
    return math.sqrt(v.dot(v))
