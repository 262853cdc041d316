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


def _composed_clip(x: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                   out: np.ndarray | None = None) -> np.ndarray:
    return np.minimum(np.maximum(x, lower, out=out), upper, out=out)


def _probed_clip() -> Callable[..., np.ndarray]:
    """numpy's ``clip`` ufunc: ``min(max(x, lower), upper)`` in one call (half the cost of the
    two ufuncs on these sizes; ``np.clip``'s wrapper costs more than both). It is private, so it
    is taken only where it gives the two ufuncs' answer bit for bit on every combination of
    signed zeros, NaN, infinities and ordinary values (a gimbal angle is atan2 of the clipped
    components: -0.0 against 0.0 would turn it by pi); else the two ufuncs."""
    for module in ("numpy._core.umath", "numpy.core.umath"):  # numpy 2, numpy 1
        try:
            ufunc = importlib.import_module(module).clip
            break
        except (ImportError, AttributeError):
            continue
    else:
        return _composed_clip
    special = np.array([-0.0, 0.0, np.nan, np.inf, -np.inf, 1.0, -1.0, 0.5, 5e-324])
    x, lower, upper = (grid.ravel() for grid in np.meshgrid(special, special, special))
    # all 729 cases at once (numpy's vector loop) and 9 at a time (its tails, these sizes)
    for start, stop in ((0, x.size), *((k, k + 9) for k in range(0, x.size, 9))):
        cases = (x[start:stop], lower[start:stop], upper[start:stop])
        if ufunc(*cases).tobytes() != _composed_clip(*cases).tobytes():
            return _composed_clip
    return ufunc


clip = _probed_clip()
"""``clip(x, lower, upper[, out])``: ``np.minimum(np.maximum(x, lower), upper)``, bit for bit."""
