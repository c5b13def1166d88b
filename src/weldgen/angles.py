"""Angles along a seam: wrapping and unwrapping joint values (rad).

The planners choose branches by the wrapped difference between samples and report every
joint continuous along the seam. Both are here once: :func:`wrap_angle` for values
reported in ``(-pi, pi]``, :func:`wrapped_step` for comparing steps, :func:`unwrap` for
the continuous joints (whole turns added as integers, so no rounding accumulates over
many samples, unlike summing wrapped steps).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["unwrap", "wrap_angle", "wrapped_step"]

FloatArray = NDArray[np.float64]

_TURN = 2 * np.pi


def wrap_angle(x: FloatArray) -> FloatArray:
    """Angles to ``(-pi, pi]``, rad."""
    return -((-np.asarray(x, dtype=float) + np.pi) % _TURN - np.pi)


def wrapped_step(x: FloatArray) -> FloatArray:
    """``x`` less the nearest whole turns, in ``[-pi, pi]``: cheaper than
    :func:`wrap_angle`, for comparing steps (at exactly +-pi either sign may come out)."""
    return x - _TURN * np.rint(x / _TURN)


def unwrap(x: FloatArray, ref: FloatArray | float | None = None) -> FloatArray:
    """``x`` (samples along axis 0) plus whole turns, each step then within ``[-pi, pi]``.

    ``ref``: the (unwrapped) value before the first sample; the first sample is then
    the one nearest it. Without ``ref`` the first sample is kept as it is.
    """
    x = np.asarray(x, dtype=float)
    turns = np.zeros_like(x)
    if ref is not None and len(x):
        turns[0] = np.rint((np.asarray(ref, dtype=float) - x[0]) / _TURN)
    if len(x) > 1:
        turns[1:] = -np.rint(np.diff(x, axis=0) / _TURN)
    return x + _TURN * np.cumsum(turns, axis=0)
