"""The sizes of the cell's bodies for the clearance check, and the rules of their defaults.

Public names: the default constants below, :func:`estimated_link_radii`,
:func:`seam_extent`, :func:`default_top_radius`, :func:`top_face_height`,
:func:`extent_reach`, :func:`default_rail`. Units: mm. The
bodies themselves (shapes fixed to frames) are built in :mod:`weldgen.clearance.bodies`;
docs/clearance.md, "The bodies", lists every body, its size and its key.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from typing import Final

import numpy as np
import sympy

from ._sampling import sample_seam

__all__ = [
    "CLEARANCE",
    "EXTENT_MARGIN",
    "LINK_RADIUS_FACTORS",
    "RAIL_HEIGHT_FACTOR",
    "RAIL_WIDTH_FACTOR",
    "TABLE_LINK_FACTOR",
    "TOP_THICKNESS_FACTOR",
    "TORCH_RADIUS",
    "default_rail",
    "default_top_radius",
    "estimated_link_radii",
    "extent_reach",
    "seam_extent",
    "top_face_height",
]

TORCH_RADIUS: Final = 10.0
"""mm: the default ``[torch] radius``."""

CLEARANCE: Final = 2.0
"""mm: the default ``[constraints] clearance``."""

EXTENT_MARGIN: Final = 100.0
"""mm: the default ``[part] extent`` is the seam's bounding box grown by this (plus the
weave's amplitude) on every side."""

LINK_RADIUS_FACTORS: Final = (0.16, 0.12, 0.08, 0.07, 0.06, 0.045, 0.035)
"""The default ``[robot] link_radii`` (base column, links 1..6) as fractions of the arm's
``L2 + L3`` (upper arm plus forearm): about the proportions of current 6 to 20 kg welding
arms (an IRB 1600-6/1.2, ``L2 + L3`` = 1075 mm, gets 172, 129, 86, 75, 65, 48, 38 mm)."""

RAIL_WIDTH_FACTOR: Final = 2.5
RAIL_HEIGHT_FACTOR: Final = 0.6
"""The default ``[track] body``: width and height as multiples of the base column's
radius (``link_radii[0]``)."""

TOP_THICKNESS_FACTOR: Final = 0.1
TABLE_LINK_FACTOR: Final = 0.25
"""The default ``[table] top.thickness`` and ``[table] link_radius`` as fractions of the
table top's radius."""


def estimated_link_radii(reach: float) -> tuple[float, ...]:
    """The seven default link radii (mm) of an arm whose ``L2 + L3`` is ``reach`` (mm):
    :data:`LINK_RADIUS_FACTORS` times it. No published link radii exist; this is the one
    rule used for the built-in models and for arms given by DH rows or a URDF."""
    return tuple(float(f * reach) for f in LINK_RADIUS_FACTORS)


def seam_extent(
    point: tuple[sympy.Expr, sympy.Expr, sympy.Expr], lam: tuple[float, float], grow: float
) -> np.ndarray | None:
    """The bounding box (3, 2) of the seam ``point(lam)`` (Part frame, mm), sampled at
    ``SEAM_SAMPLES`` values of ``lam`` (:func:`._sampling.sample_seam`, as the load-time
    checks), grown by ``grow`` mm on every side; None if no sample is finite
    (memoised: the layout search loads the same seam for every candidate)."""
    box = _seam_box(tuple(point), tuple(lam))
    return None if box is None else box + np.array([-grow, grow])


@lru_cache(maxsize=256)
def _seam_box(point: tuple[sympy.Expr, ...], lam: tuple[float, ...]) -> np.ndarray | None:
    """The seam's bounding box (3, 2), read-only, or None."""
    _, values = sample_seam(point, (lam[0], lam[1]))
    if not len(values):
        return None
    box = np.stack([values.min(0), values.max(0)], -1)
    box.setflags(write=False)
    return box


def _corners(extent: np.ndarray) -> np.ndarray:
    """The eight corners (8, 3) of a box ``[[xmin, xmax], [ymin, ymax], [zmin, zmax]]``."""
    e = np.asarray(extent, dtype=float)
    return np.array([[e[0, i], e[1, j], e[2, k]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def default_top_radius(extent: np.ndarray, tbl_T_part: np.ndarray) -> float:
    """The default ``[table] top.radius``: the largest ``|x|`` or ``|y|`` (Tbl frame) of a
    corner of the part's extent (Part frame) placed on the top, mm (at least 1 mm): the
    disk inscribed in the extent's footprint about the table's axis, as a faceplate under
    the part (a disk through the footprint's corners would reach far beyond the part)."""
    pose = np.asarray(tbl_T_part, dtype=float)
    corners = _corners(extent) @ pose[:3, :3].T + pose[:3, 3]
    return max(float(np.abs(corners[:, :2]).max()), 1.0)


def top_face_height(extent: np.ndarray, tbl_T_part: np.ndarray) -> float:
    """Where the table top's upper face is, along Tbl's z (mm): at 0, or lower if the
    part's extent reaches below Tbl's xy plane (the top is under the part)."""
    pose = np.asarray(tbl_T_part, dtype=float)
    corners = _corners(extent) @ pose[:3, :3].T + pose[:3, 3]
    return min(0.0, float(corners[:, 2].min()))


def extent_reach(extent: np.ndarray, tbl_T_part: np.ndarray) -> float:
    """The largest distance (mm) of a corner of the part's extent from Tbl's origin."""
    pose = np.asarray(tbl_T_part, dtype=float)
    corners = _corners(extent) @ pose[:3, :3].T + pose[:3, 3]
    return float(np.linalg.norm(corners, axis=1).max())


def default_rail(link_radii: Sequence[float]) -> tuple[float, float]:
    """The default ``[track] body`` ``(width, height)`` (mm) from the arm's link radii."""
    return RAIL_WIDTH_FACTOR * float(link_radii[0]), RAIL_HEIGHT_FACTOR * float(link_radii[0])
