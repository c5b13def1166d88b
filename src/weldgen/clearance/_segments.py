"""Closest distance between line segments, vectorised (NumPy): the broad phase of the
clearance check, and the exact capsule-capsule distance."""

from __future__ import annotations

import numpy as np

__all__ = ["segment_distance"]


def _clip01(x: np.ndarray) -> np.ndarray:
    return np.clip(x, 0.0, 1.0)


def segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Distance between the segments ``p1``-``q1`` and ``p2``-``q2``, each (..., 3) mm,
    broadcast together: (...,) mm, >= 0.

    The closest points are ``p1 + s (q1 - p1)`` and ``p2 + t (q2 - p2)`` with ``s, t`` in
    [0, 1]: ``s`` minimises the distance of the infinite lines, clamped; ``t`` is then the
    best for that ``s``, clamped, and ``s`` is recomputed for a clamped ``t`` (the three
    cases of the convex quadratic on the unit square). Parallel segments take ``s = 0``
    first, which reaches the same minimum; a segment of zero length is a point.
    """
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    b = np.einsum("...i,...i->...", d1, d2)
    c = np.einsum("...i,...i->...", d1, r)
    f = np.einsum("...i,...i->...", d2, r)
    tiny = 1e-300
    point1 = a <= 1e-18 * np.maximum(e, 1.0)
    point2 = e <= 1e-18 * np.maximum(a, 1.0)
    denom = a * e - b * b
    general = denom > 1e-12 * a * e
    s = np.where(general, _clip01((b * f - c * e) / np.where(general, denom, 1.0)), 0.0)
    s = np.where(point1, 0.0, s)
    # A point as the second segment: t = -1 takes the clamped branch, t = 0, s for it.
    t = np.where(point2, -1.0, (b * s + f) / np.maximum(e, tiny))
    s_low = np.where(point1, 0.0, _clip01(-c / np.maximum(a, tiny)))
    s_high = np.where(point1, 0.0, _clip01((b - c) / np.maximum(a, tiny)))
    s = np.where(t < 0.0, s_low, np.where(t > 1.0, s_high, s))
    t = _clip01(t)
    gap = r + s[..., None] * d1 - t[..., None] * d2
    return np.sqrt(np.einsum("...i,...i->...", gap, gap))
