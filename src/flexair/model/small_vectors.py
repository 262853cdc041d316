"""Arithmetic on 3- to 10-element vectors without numpy's per-call dispatch.

The control cycle and the loop closure call these thousands of times a second on tiny arrays,
where numpy's Python-level wrappers cost more than the arithmetic. Each computes exactly what
the numpy function it replaces computes (the same operations in the same order), so results
stay bit-identical.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable

import numpy as np


def norm(v: np.ndarray) -> float:
    """|v| of a 1-D float vector: ``np.linalg.norm(v)`` is ``sqrt(v.dot(v))`` too."""
    return math.sqrt(v.dot(v))


def _plain_einsum() -> Callable[..., np.ndarray]:
    """numpy's C einsum: what ``np.einsum(..., optimize=False)`` (the default) hands its
    operands to after the array-function dispatch, which costs ~0.7 us a call here."""
    for module in ("numpy._core.multiarray", "numpy.core.multiarray"):  # numpy 2, numpy 1
        try:
            return importlib.import_module(module).c_einsum
        except (ImportError, AttributeError):
            continue
    return np.einsum


einsum = _plain_einsum()
