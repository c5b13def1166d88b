"""The seam sampled on a uniform grid of ``lam``, once per expression and range.

Public names: :func:`sample_seam`, :data:`SEAM_SAMPLES`. The load-time checks
(:mod:`._warnings`) and the default ``[part] extent`` (:mod:`._bodies`) read the same
samples; the planner samples the seam itself (its own kernels, its own spacing).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Final

import numpy as np
import sympy

__all__ = ["SEAM_SAMPLES", "sample_seam"]

SEAM_SAMPLES: Final = 1025
"""Values of ``lam`` the load-time checks sample, evenly over its interval."""


@lru_cache(maxsize=256)
def sample_seam(
    exprs: tuple[sympy.Expr, ...], lam: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """``(lam (M,), values (M, len(exprs)))`` at the finite points of a uniform grid of
    :data:`SEAM_SAMPLES` values; empty where NumPy cannot evaluate an expression or it is
    complex (the planner reports such a seam with its own errors). Memoised: the layout
    search loads the same seam for every candidate."""
    symbol = sympy.Symbol("lam", real=True)
    grid = np.linspace(lam[0], lam[1], SEAM_SAMPLES)
    f = sympy.lambdify(symbol, list(exprs), modules="numpy")
    with np.errstate(all="ignore"):
        try:
            raw = f(grid)
        except Exception:  # advisory: an expression that cannot be sampled is left
            return grid[:0], np.empty((0, len(exprs)))  # to the planner's own errors
    cols = [np.broadcast_to(np.asarray(v), grid.shape) for v in raw]
    if any(np.iscomplexobj(c) for c in cols):
        return grid[:0], np.empty((0, len(exprs)))
    values = np.stack([c.astype(float) for c in cols], -1)
    ok = np.isfinite(values).all(-1)
    return grid[ok], values[ok]
