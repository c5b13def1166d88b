"""The clearance at a spread of samples: a quick first look before (or instead of) the
check at every sample (docs/clearance.md, "In the layout search" and "The check in a
plan").

Public names: :func:`spread`, :func:`screen_clearance`, :data:`SCREEN_SAMPLES`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..cell import Cell
from .check import Clearance, check_clearance
from .frames import body_frames
from .shapes import Bodies

__all__ = ["SCREEN_SAMPLES", "screen_clearance", "spread"]

SCREEN_SAMPLES = 128
"""Samples, evenly along the seam, of a screen."""


def spread(n: int, count: int = SCREEN_SAMPLES) -> NDArray[np.int64]:
    """At most ``count`` sample indices evenly over ``0 .. n - 1``, ends included."""
    return np.unique(np.linspace(0, n - 1, min(n, count)).round().astype(np.int64))


def screen_clearance(
    cell: Cell,
    bodies: Bodies,
    table_q: ArrayLike,
    track_d: ArrayLike,
    q: ArrayLike,
    *,
    band: float,
    count: int = SCREEN_SAMPLES,
) -> Clearance:
    """:func:`~weldgen.clearance.check.check_clearance` at :func:`spread` of the N samples
    given (``table_q`` (N, K), ``track_d`` (N,), ``q`` (N, 6), as
    :func:`~weldgen.clearance.frames.body_frames` takes them), without the pairs' exact
    minima (``pair_min`` is the smallest value screened)."""
    table_q, track_d, q = np.asarray(table_q), np.asarray(track_d), np.asarray(q)
    idx = spread(len(track_d), count)
    frames = body_frames(cell, table_q[idx], track_d[idx], q[idx])
    return check_clearance(bodies, frames, band=band, minima=False)
