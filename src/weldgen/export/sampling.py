"""Thinning a sequence of samples for drawing: the view's frames, the URDF's seam strip."""

from __future__ import annotations

import math

__all__ = ["frame_indices"]


def frame_indices(n: int, max_frames: int) -> list[int]:
    """Indices of at most ``max_frames`` of ``n`` samples, first and last always included.

    All ``n`` when ``n <= max_frames``; else every ``k``-th sample with
    ``k = ceil((n - 1) / (max_frames - 1))``, plus the last one if the step misses it.
    ``max_frames`` must be at least 2 when ``n > max_frames``.
    """
    if n <= max_frames:
        return list(range(n))
    step = math.ceil((n - 1) / (max_frames - 1))
    keep = list(range(0, n, step))
    if keep[-1] != n - 1:
        keep.append(n - 1)
    return keep
