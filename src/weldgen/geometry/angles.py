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
    turns = np.empty_like(x)  # whole turns to add, built in place (no temporaries)
    if len(x) == 0:
        return turns
    turns[0] = 0.0 if ref is None else np.rint((np.asarray(ref, dtype=float) - x[0]) / _TURN)
    if len(x) > 1:
        np.subtract(x[:-1], x[1:], out=turns[1:])
        turns[1:] *= 1.0 / _TURN
        np.rint(turns[1:], out=turns[1:])
    np.cumsum(turns, axis=0, out=turns)
    turns *= _TURN
    turns += x
    return turns
