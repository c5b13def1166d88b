"""Use the redundancy for clearance: where bodies come too close, the track positions
within the smooth method's corridor at which they clear (docs/clearance.md, "Moving the
track for clearance").

Public names: :class:`TrackMoves`, :func:`clear_bounds`, :data:`GRID`, :data:`CUSHION`.
The coordinator re-plans the track with these bounds (:func:`~weldgen.planning.smooth.
smooth_track`'s ``bounds``) and checks the clearance again.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..cell import Cell
from ..clearance.check import Clearance, check_clearance
from ..clearance.frames import body_frames
from ..clearance.shapes import Bodies
from ..geometry.arrays import FloatArray
from ..geometry.masks import runs
from .arm import STATUS_UNREACHED
from .kinematics import ArmKinematics, ik_pair_on_track
from .smooth import corridor
from .track import TrackResolution

__all__ = ["CUSHION", "GRID", "TrackMoves", "clear_bounds", "moving_pairs", "too_close_runs"]

GRID = 41
"""Track positions tried per too-close sample, evenly over its corridor."""
CUSHION = 0.5
"""mm: a tried position clears when every pair is at least ``margin + CUSHION`` apart
(the smooth path between the tried positions is checked again afterwards)."""
_SPREAD = 2  # samples on each side of a too-close stretch that are bounded too
_TRIAL_ERROR = 0.5  # mm: the part pairs' sampling error at the tried positions
_REACHABLE_SHORTFALL = 2.0  # a sample is tried where margin - distance <= this x corridor


@dataclass
class TrackMoves:
    """What the clearance asked of the track (``report.json``: ``clearance.moved_track``).

    Attributes
    ----------
    samples : (M,) int
        The samples whose track position was bounded.
    lower, upper : (M,)
        The bounds, mm: the part of the corridor where every pair clears, nearest the
        planned position.
    unfixable : (U,) int
        Too-close samples where no track position of the corridor clears them.
    rounds : int
        The re-plans kept.
    tried : bool
        Whether the track was free to move (the smooth method).
    """

    samples: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    lower: FloatArray = field(default_factory=lambda: np.zeros(0))
    upper: FloatArray = field(default_factory=lambda: np.zeros(0))
    unfixable: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    rounds: int = 0
    tried: bool = False

    def to_json_dict(self, s: FloatArray) -> list[dict[str, Any]]:
        """One entry per stretch of bounded samples: ``first``, ``last``, ``s`` and the
        range of the bounds."""
        out: list[dict[str, Any]] = []
        if self.samples.size == 0:
            return out
        mask = np.zeros(len(s), dtype=bool)
        mask[self.samples] = True
        where = {int(k): i for i, k in enumerate(self.samples.tolist())}
        for a, b in runs(mask):
            rows = [where[k] for k in range(a, b)]
            out.append({
                "first": a, "last": b - 1, "s": [float(s[a]), float(s[b - 1])],
                "track_bounds": [float(self.lower[rows].min()), float(self.upper[rows].max())],
            })  # fmt: skip
        return out


def clear_bounds(
    cell: Cell,
    bodies: Bodies,
    clearance: Clearance,
    *,
    arm: ArmKinematics,
    O_T_6: FloatArray,
    table_q: FloatArray,
    track: TrackResolution,
    d_paper: FloatArray,
    d: FloatArray,
    pair: int,
    wrist: NDArray[np.int8],
) -> tuple[FloatArray, FloatArray, NDArray[np.int64]]:
    """Track bounds (N,) ``(lower, upper)`` that clear the samples where ``clearance`` is
    below the margin and a pair with a body on the track (the arm, the torch) is the
    reason, and the too-close samples no position clears.

    At each such sample (and :data:`_SPREAD` on each side of a stretch), :data:`GRID`
    positions evenly over the smooth method's corridor (``d_paper``, ``track``:
    :func:`~weldgen.planning.smooth.corridor`) are tried with the plan's arm branch
    ``pair`` and ``wrist`` (N,); the bounds are the run of clearing positions nearest the
    planned ``d`` (N,). ``-inf``/``inf`` elsewhere. ``O_T_6`` (N, 4, 4) the flange poses,
    ``table_q`` (N, K) the table joints, as the plan has them.
    """
    n = len(d)
    lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
    margin = float(bodies.margin)
    moving = set(moving_pairs(bodies))
    index = {p: i for i, p in enumerate(clearance.pairs)}
    cols = [index[p] for p in clearance.pairs if p in moving]
    if not cols:
        return lower, upper, np.zeros(0, dtype=np.int64)
    dist = clearance.distance
    close = (dist < margin).any(axis=1)
    fixable = close & (dist[:, cols] < margin).any(axis=1)
    mask = fixable.copy()
    for a, b in runs(fixable):
        mask[max(a - _SPREAD, 0) : min(b + _SPREAD, n)] = True
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return lower, upper, np.flatnonzero(close)
    P_w = np.ascontiguousarray(O_T_6[:, :3, 3])
    a_w = np.ascontiguousarray(O_T_6[:, :3, 2])
    lo, hi = corridor(cell, P_w, a_w, arm, track, d_paper, idx, pair=pair)
    # a shortfall far beyond the corridor's width: no position in it makes that up
    shortfall = margin - dist[idx][:, cols].min(axis=1)
    hopeful = shortfall <= _REACHABLE_SHORTFALL * (hi - lo) + CUSHION
    idx, lo, hi = idx[hopeful], lo[hopeful], hi[hopeful]
    if idx.size == 0:
        return lower, upper, np.flatnonzero(close)
    frac = np.linspace(0.0, 1.0, GRID)
    grid = lo[:, None] + (hi - lo)[:, None] * frac[None, :]  # (m, GRID)
    rep = np.repeat(idx, GRID)
    dd = grid.ravel()
    q2, status, _H, _rho = ik_pair_on_track(
        arm, cell.track, np.ascontiguousarray(O_T_6[rep]), dd, pair
    )
    branch = np.asarray(wrist, dtype=np.int64)[rep]
    rows = np.arange(len(rep))
    q = np.ascontiguousarray(q2[rows, branch])
    reached = (status[rows, branch] & STATUS_UNREACHED) == 0
    frames = body_frames(cell, table_q[rep], dd, q)
    trial = check_clearance(
        bodies, frames, pairs=[clearance.pairs[j] for j in cols], band=margin + CUSHION + 1.0,
        error=_TRIAL_ERROR, minima=False,
    )  # fmt: skip
    ok = (reached & (trial.minimum >= margin + CUSHION)).reshape(len(idx), GRID)
    unfixable = []
    for row, k in enumerate(idx.tolist()):
        spans = runs(ok[row])
        if not spans:
            if close[k]:
                unfixable.append(k)
            continue
        # the clearing run nearest the planned position (inside it: that run)
        gaps = [max(grid[row, a] - d[k], d[k] - grid[row, b - 1], 0.0) for a, b in spans]
        a, b = spans[int(np.argmin(gaps))]
        lower[k], upper[k] = grid[row, a], grid[row, b - 1]
    unfixable += np.flatnonzero(close & ~fixable).tolist()
    return lower, upper, np.unique(np.asarray(unfixable, dtype=np.int64))


def moving_pairs(bodies: Bodies) -> list[tuple[str, str]]:
    """The checked pairs with a body that the track moves (fixed to ``"track"`` or an arm
    frame): the pairs a track position can clear."""
    on_track = {b.name for b in bodies.bodies if b.frame == "track" or b.frame.startswith("arm")}
    return [p for p in bodies.pairs if p[0] in on_track or p[1] in on_track]


def too_close_runs(clearance: Clearance, s: FloatArray) -> list[dict[str, Any]]:
    """Every stretch where a pair is closer than the margin
    (:meth:`~weldgen.clearance.check.Clearance.stretches`): ``pair``, ``first``, ``last``,
    ``s`` (mm, both ends), ``min_distance`` (mm, negative: the penetration depth) and its
    ``sample``; the deepest first (``report.json``'s ``clearance.too_close``)."""
    out = [
        {
            "pair": list(r.pair), "first": r.first, "last": r.last, "s": [r.s_first, r.s_last],
            "min_distance": -r.depth, "sample": r.deepest,
        }
        for r in clearance.stretches(clearance.margin, s)
    ]  # fmt: skip
    return sorted(out, key=lambda r: (r["min_distance"], r["first"]))
