"""The smallest signed distance of a primitive to the part solid, by branch and bound over
its boundary patches (:mod:`weldgen.clearance._cells`), vectorised over configurations.

The bound. Let a patch lie within ``s`` (its sagitta) of the convex hull ``K`` of its
corners ``v_i``, every point of ``K`` within ``rho`` of a corner of the face of ``K`` it
lies on (``rho``: the largest covering radius of the triangles ``v0 v1 v2`` and
``v0 v2 v3``, or half the segment), and let ``D`` be the smallest signed distance at the
corners. If ``D > rho``: for a point ``y`` whose nearest point of ``K`` is ``x`` in a face
with corners ``v_i``, ``y - x`` is orthogonal to every ``v_i - x``, so some corner has
``|y - v_i|^2 <= |y - x|^2 + rho^2``; the balls ``B(v_i, D)`` hold no solid, hence
neither does any point within ``sqrt(D^2 - rho^2)`` of ``K``: the patch is at least
``sqrt(D^2 - rho^2) - s`` from the part. Otherwise the signed distance being 1-Lipschitz
gives ``D - rho - s``. The part solid's ``accuracy`` ``acc`` is taken off ``D`` first. A
patch is dropped once its bound cannot come ``error + acc`` below the best corner value
found, or ``error + acc + DEPTH_SHARE depth`` once it is a penetration (or cannot be
below ``band``), else split in two along each dimension at least half
as wide as its widest. The result (a corner's value) is then within ``[-acc, error + acc]``
of the true smallest value over the boundary.
"""

from __future__ import annotations

import numpy as np

from ._cells import Patches
from .shapes import PartSolid

__all__ = ["BEAM", "DEPTH_SHARE", "search_patches", "signed_distance", "to_part"]

BEAM = 512
"""The most patches a configuration's search keeps splitting (four times as many for a
search shared by all configurations); see :func:`_beam`."""

DEPTH_SHARE = 0.02
"""A penetration's depth is searched to this share of it (plus ``error``): a deep collision
needs no sub-millimetre depth, and its search would otherwise refine the whole body."""

# Corners and new points of a split, as (choice along dim 0, choice along dim 1) with
# 0 = lo, 1 = mid, 2 = hi. Corner order: (lo, lo), (hi, lo), (hi, hi), (lo, hi).
_SLOTS_2D = [(0, 0), (2, 0), (2, 2), (0, 2), (1, 0), (2, 1), (1, 2), (0, 1), (1, 1)]
# mode -> (new slots, children: (corner slots, lo choices, hi choices))
_SPLITS_2D = {
    "both": (
        [4, 5, 6, 7, 8],
        [
            ([0, 4, 8, 7], (0, 0), (1, 1)),
            ([4, 1, 5, 8], (1, 0), (2, 1)),
            ([8, 5, 2, 6], (1, 1), (2, 2)),
            ([7, 8, 6, 3], (0, 1), (1, 2)),
        ],
    ),
    "first": ([4, 6], [([0, 4, 6, 3], (0, 0), (1, 2)), ([4, 1, 2, 6], (1, 0), (2, 2))]),
    "second": ([5, 7], [([0, 1, 5, 7], (0, 0), (2, 1)), ([7, 5, 2, 3], (0, 1), (2, 2))]),
}
_SLOTS_1D = [(0,), (2,), (1,)]
_SPLITS_1D = {"first": ([2], [([0, 2], (0,), (1,)), ([2, 1], (1,), (2,))])}


def signed_distance(part: PartSolid, points: np.ndarray, band: float) -> np.ndarray:
    """The part's signed distance at ``points`` (M, 3), clipped to ``[-band, band]``;
    ValueError when the part solid returns another shape or NaN."""
    if len(points) == 0:
        return np.zeros(0)
    values = np.asarray(part.signed_distance(points, band), dtype=float)
    if values.shape != (points.shape[0],):
        raise ValueError(
            f"the part solid ({part.source}) returned shape {values.shape} for "
            f"{points.shape[0]} points"
        )
    if np.isnan(values).any():
        raise ValueError(f"the part solid ({part.source}) returned NaN")
    return np.clip(values, -band, band)


def to_part(M: np.ndarray, idx: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Points ``local`` (A, 3), body frame, at configurations ``idx`` (A,) in the Part frame
    (``M`` (N, 4, 4) = ``Part_T_body``)."""
    x, y, z = local[:, 0], local[:, 1], local[:, 2]
    out = np.empty_like(local)
    for k in range(3):
        out[:, k] = M[idx, k, 0] * x + M[idx, k, 1] * y + M[idx, k, 2] * z + M[idx, k, 3]
    return out


def search_patches(
    family: Patches,
    part: PartSolid,
    M: np.ndarray,
    idx: np.ndarray,
    ub: np.ndarray,
    *,
    band: float,
    error: float,
    shared: bool = False,
) -> int:
    """Lower ``ub`` (N,) at configurations ``idx`` to the smallest value (signed distance
    minus ``family.point_radius``) over ``family``'s patches, to within ``error`` +
    the part's ``accuracy`` wherever it is below ``band``.

    ``M`` (N, 4, 4): ``Part_T_body``. ``shared``: the target is the smallest value over
    all of ``idx`` (one best for all, for the exact minimum over configurations), not
    each configuration's own. Returns the number of points evaluated.
    """
    r = family.point_radius
    acc = float(getattr(part, "accuracy", 0.0))
    slots, splits = (_SLOTS_1D, _SPLITS_1D) if family.dim == 1 else (_SLOTS_2D, _SPLITS_2D)
    n_corners = 2**family.dim
    pid0, lo0, hi0 = family.roots()
    act = np.repeat(idx, len(pid0))
    pid = np.tile(pid0, len(idx))
    lo = np.tile(lo0, (len(idx), 1))
    hi = np.tile(hi0, (len(idx), 1))

    def params(choice: tuple[int, ...], lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        cols = [(lo[:, d], 0.5 * (lo[:, d] + hi[:, d]), hi[:, d])[c] for d, c in enumerate(choice)]
        return np.column_stack(cols)

    def evaluate(points: np.ndarray, where: np.ndarray, query: float) -> np.ndarray:
        return signed_distance(part, to_part(M, where, points), query)

    # the roots' corners, each distinct point evaluated once per configuration
    local = np.concatenate(
        [family.point(pid0, params(slots[k], lo0, hi0)) for k in range(n_corners)]
    )
    unique, inverse = np.unique(np.round(local, 9), axis=0, return_inverse=True)
    rho = family.cover(pid, lo, hi)
    sag = family.sagitta(pid, lo, hi)
    query = band + float(np.max(rho + sag, initial=0.0)) + r + error + acc
    u_values = evaluate(np.tile(unique, (len(idx), 1)), np.repeat(idx, len(unique)), query).reshape(
        len(idx), len(unique)
    )
    count = u_values.size
    # corner k of root j is local[k * P + j]; values (A, K) in the order of act
    order = inverse.reshape(-1).reshape(n_corners, len(pid0)).T
    values = u_values[:, order].reshape(-1, n_corners)
    while act.size:
        low = values.min(axis=1)
        np.minimum.at(ub, act, low - r)
        dd = low - acc
        bound = np.where(dd > rho, np.sqrt(np.maximum(dd * dd - rho * rho, 0.0)), dd - rho)
        bound = bound - sag - r
        best = np.full(act.shape, ub[idx].min()) if shared else ub[act]
        # a penetration is wanted to DEPTH_SHARE of its depth, not to ``error``
        slack = error + acc + DEPTH_SHARE * np.maximum(-best, 0.0)
        keep = (bound < np.minimum(best - slack, band)) & (best > -band)
        if not keep.any():
            break
        keep = _beam(keep, act, bound, shared)
        act, pid, lo, hi = act[keep], pid[keep], lo[keep], hi[keep]
        values, rho_k, sag_k = values[keep], rho[keep], sag[keep]
        query = band + float(np.max(rho_k + sag_k)) + r + error + acc
        if family.dim == 1:
            modes = {"first": np.ones(act.shape, dtype=bool)}
        else:
            w = family.widths(pid, lo, hi)
            wide = w.max(axis=1)
            s0, s1 = w[:, 0] >= 0.5 * wide, w[:, 1] >= 0.5 * wide
            modes = {"both": s0 & s1, "first": s0 & ~s1, "second": ~s0 & s1}
        parts = []
        for mode, mask in modes.items():
            if not mask.any():
                continue
            new_slots, children = splits[mode]
            g_act, g_pid, g_lo, g_hi = act[mask], pid[mask], lo[mask], hi[mask]
            ext = {k: values[mask][:, k] for k in range(n_corners)}
            for k in new_slots:
                pts = family.point(g_pid, params(slots[k], g_lo, g_hi))
                ext[k] = evaluate(pts, g_act, query)
                count += len(pts)
            for corners, lo_c, hi_c in children:
                parts.append(
                    (
                        g_act,
                        g_pid,
                        params(lo_c, g_lo, g_hi),
                        params(hi_c, g_lo, g_hi),
                        np.stack([ext[k] for k in corners], 1),
                    )
                )
        act, pid, lo, hi, values = (np.concatenate(x) for x in zip(*parts, strict=True))
        rho = family.cover(pid, lo, hi)
        sag = family.sagitta(pid, lo, hi)
    return count


def _beam(keep: np.ndarray, act: np.ndarray, bound: np.ndarray, shared: bool) -> np.ndarray:
    """``keep`` with at most :data:`BEAM` patches per configuration (all configurations
    together when ``shared``), those of the lowest bounds: where a face lies parallel to
    the part's boundary every patch is as close, none can be dropped, and the search
    would split the whole face down to ``error``; the closest patches found so far stand
    for it then (the value is still a point's, so never below the true minimum by more
    than the part's accuracy)."""
    idx = np.flatnonzero(keep)
    groups = np.zeros(idx.size, dtype=np.int64) if shared else act[idx]
    counts = np.bincount(groups)
    if counts.max(initial=0) <= (BEAM * 4 if shared else BEAM):
        return keep
    order = np.lexsort((bound[idx], groups))
    ranked = groups[order]
    starts = np.searchsorted(ranked, ranked, side="left")
    rank = np.arange(ranked.size) - starts
    out = np.zeros_like(keep)
    out[idx[order[rank < (BEAM * 4 if shared else BEAM)]]] = True
    return out
