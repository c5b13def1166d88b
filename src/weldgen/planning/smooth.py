"""The smooth redundancy resolution: the paper's track profile made smooth where it is not.

Public names: :func:`smooth_track`, :class:`Smoothing`, ``SMOOTH`` (the ``case`` index of a
row moved off its corridor). The method is in docs/redundancy.md: the paper's objective
becomes a corridor of track positions per sample (``H`` within ``tolerance`` of ``C`` where
the paper keeps ``H = C``, of ``H_min`` where it takes the minimum, of the paper's own value
where a constraint or a limit set the track; the shoulder and wrist constraints excluded,
the track limits kept); the paper's profile is kept where it is within the track's speed and
acceleration limits and has no kink, and each window around a place where it does is
replaced by the solution of a banded convex QP (Clarabel): the least squared acceleration,
plus a small weight on the departure from the paper's profile, with the corridor as a soft
bound (an L1 penalty: the wrist constraint's side switch becomes a crossing of the forbidden
interval, as short as the limits allow), the speed and acceleration limits as hard bounds,
and the paper's value and slope at both ends. Lengths in mm, times in s.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Final

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.interpolate import BSpline

from ..cell import Cell
from ..geometry.arrays import FloatArray
from ..geometry.masks import runs
from .kinematics import ArmKinematics
from .track import CASES, Q5, T1, TrackResolution

__all__ = ["SMOOTH", "Smoothing", "corridor", "smooth_track"]

SMOOTH: Final = CASES.index("smooth")

SETTLE_S: Final = 2.0
"""s: the time over which the smooth profile returns to the paper's: the departure weight
is ``SETTLE_S**-4`` (1/s^4), so that the least-acceleration term and the departure term
balance for a departure that decays over this time."""
KNOT_S: Final = 0.1
"""s: the knot spacing of the smooth profile's cubic B-spline in a window: a fixed step in
time, whatever the sampling, so that the profile does not depend on the spacing."""
WINDOW_SETTLE: Final = 6
"""Each window reaches this many ``SETTLE_S`` beyond the last place that needs it; the
departure has decayed to ``exp(-6/sqrt(2))``, about 1.4 %, at the window's ends."""
PENALTY: Final = 1e3
"""The corridor's L1 penalty per mm of violation and per second, in units of
``(accel limit)^2 / tolerance``: a violation only where the limits leave no way round it."""
LIMIT_MARGIN: Final = 1e-6
"""The QP's speed and acceleration bounds are the limits times ``1 - LIMIT_MARGIN``, so that
the solver's tolerance does not take a row over the limit."""
OFF_CORRIDOR: Final = 1e-6
"""mm: a row further outside its corridor than this is ``case = smooth``; closer rows are
clamped into it."""
_ROWS_PER_KNOT = 4  # the QP sees the corridor at about this many samples per knot step
_REFINE = 4  # QP solves per window: again with every sample found off its corridor
_REACH_MARGIN = 1e-6  # mm (planning/track.py's)
_KEPT = 1e-9  # mm and -: a constraint holds up to this (the judge's tolerance)
_ROOT_STEPS = 8  # iterations of the root of H(d) = T (exact in one for quadratic H^2)
_ROOT_TOL = 1e-9  # mm
_QP_TOL = 1e-8  # the interior-point tolerances (gap, feasibility)
_EXCLUDE_STEPS = 60  # bisection steps of a constraint's boundary inside a corridor


@dataclass(frozen=True)
class Smoothing:
    """What the redundancy stage did (``report.json``'s ``redundancy`` section).

    Attributes
    ----------
    method : ``"smooth"`` or ``"paper"``.
    tolerance : the corridor's tolerance in ``H``, mm.
    d_paper : (N,) the paper's track positions, mm.
    H_departure : (N,) ``|H(d) - H(d_paper)|``, mm (0 for the paper method).
    windows : (W, 2) int: the ``[first, end)`` sample indices of every QP window.
    lower, upper : (N,) the corridor, mm (``d_paper`` outside the windows).
    wrist_violated, shoulder_violated : (N,) bool: the constraint does not hold on the
        smooth path, though the paper's rule kept it.
    iterations : total interior-point iterations of the windows' QPs.
    """

    method: str
    tolerance: float
    d_paper: FloatArray
    H_departure: FloatArray
    windows: NDArray[np.int64]
    lower: FloatArray
    upper: FloatArray
    wrist_violated: NDArray[np.bool_]
    shoulder_violated: NDArray[np.bool_]
    iterations: int = 0


@dataclass(frozen=True)
class _Frame:
    R_o: FloatArray
    o: FloatArray
    u: FloatArray
    pair: int

    @classmethod
    def of(cls, cell: Cell, pair: int) -> _Frame:
        """The track's frame at ``d = 0`` and axis, with the arm's branch ``pair``."""
        origin = np.asarray(cell.track.origin, dtype=float)
        return cls(origin[:3, :3].copy(), origin[:3, 3].copy(), np.asarray(cell.track.axis), pair)


def _measures(arm: ArmKinematics, P_w, a_w, d, fr: _Frame):
    H, rho, c5 = arm.track_eval(P_w, a_w, np.asarray(d, dtype=float), fr.R_o, fr.o, fr.u)
    return H, rho, c5[..., fr.pair]


def _root_offsets(arm, P_w, a_w, d_tb, H_min, target, side, fr: _Frame) -> FloatArray:
    """``w >= 0`` with ``H(d_tb + side w) = target`` per sample (M,), mm.

    ``H^2`` is a quadratic in ``d`` with its minimum ``H_min^2`` at ``d_tb`` for the WV15 and
    for the arms with a closed-form Stage 1 (docs/conventions.md, "Track"): ``w`` solves
    ``H_min^2 + k w^2 = target^2``, ``k`` read off one evaluation. Each step re-reads ``k``
    at the last ``w``: exact after one step for a quadratic, a secant-like iteration
    otherwise. Where it does not converge, 0 (the corridor shrinks to ``d_tb``'s side).
    """
    need = np.maximum(target * target - H_min * H_min, 0.0)
    w = np.full(len(d_tb), 100.0)
    for _ in range(_ROOT_STEPS):
        H = _measures(arm, P_w, a_w, d_tb + side * w, fr)[0]
        with np.errstate(invalid="ignore", divide="ignore"):
            k = (H * H - H_min * H_min) / (w * w)
        with np.errstate(invalid="ignore", divide="ignore"):
            w_new = np.sqrt(need / np.where(k > 0, k, np.nan))
        done = np.isfinite(w_new) & (np.abs(w_new - w) <= _ROOT_TOL)
        w = np.where(np.isfinite(w_new), w_new, w)
        if done.all():
            break
    H = _measures(arm, P_w, a_w, d_tb + side * w, fr)[0]
    ok = np.isfinite(w) & (np.abs(H - target) <= 1e-7)
    return np.where(ok, w, 0.0)


def _corridor(cell: Cell, arm, P_w, a_w, res: TrackResolution, d_p, idx, fr: _Frame):
    """The corridor ``[lower, upper]`` (mm) of the samples ``idx``: the component of
    ``e(d) <= e(d_paper) + tolerance`` holding the paper's position, where ``e = |H - C|``
    if ``H_min <= C``, else ``H - H_min``; cut at the constraint the paper's position
    bounds (t1, q5 rows), at any other place a constraint is lost, and at the track
    limits."""
    tol = float(cell.redundancy.tolerance)
    C = float(cell.constraints.C)
    lo, hi = (float(v) for v in cell.track.limits)
    P, a = P_w[idx], a_w[idx]
    d0, H_min, d_tb = d_p[idx], res.H_min[idx], res.d_tb[idx]
    H0 = _measures(arm, P, a, d0, fr)[0]
    below = H_min <= C
    E = np.where(below, np.abs(H0 - C), H0 - H_min) + tol
    outer = np.where(below, C + E, H_min + E)
    # Never beyond the arm's reach (kept _REACH_MARGIN inside it, as Step 6 does).
    outer = np.minimum(outer, np.maximum(H0, arm.reach - _REACH_MARGIN))
    inner = np.where(below, C - E, -np.inf)
    two_sided = inner <= H_min
    side = np.where(d0 >= d_tb, 1.0, -1.0)
    w_minus = _root_offsets(arm, P, a, d_tb, H_min, outer, -1.0, fr)
    w_plus = _root_offsets(arm, P, a, d_tb, H_min, outer, 1.0, fr)
    w_out = np.where(side > 0, w_plus, w_minus)
    w_in = _root_offsets(arm, P, a, d_tb, H_min, np.where(two_sided, H_min, inner), side, fr)
    lower = np.where(two_sided, d_tb - w_minus, np.where(side > 0, d_tb + w_in, d_tb - w_out))
    upper = np.where(two_sided, d_tb + w_plus, np.where(side > 0, d_tb + w_out, d_tb - w_in))
    # A constrained row keeps the side of its constraint: the paper moved it from the
    # unconstrained position (within the limits) to the boundary.
    case = res.case[idx]
    free = np.clip(res.d_stage1[idx], lo, hi)
    bounded = (case == T1) | (case == Q5)
    upper = np.where(bounded & (free > d0), np.minimum(upper, d0), upper)
    lower = np.where(bounded & (free < d0), np.maximum(lower, d0), lower)
    lower = np.minimum(np.maximum(lower, lo), d0)
    upper = np.maximum(np.minimum(upper, hi), d0)
    lower = _exclude(cell, arm, P, a, d0, lower, fr)
    upper = _exclude(cell, arm, P, a, d0, upper, fr)
    return lower, upper


def corridor(
    cell: Cell, P_w: FloatArray, a_w: FloatArray, arm: ArmKinematics, res: TrackResolution,
    d_paper: FloatArray, idx: NDArray[np.int64], *, pair: int = 0,
) -> tuple[FloatArray, FloatArray]:  # fmt: skip
    """The smooth method's corridor ``(lower, upper)`` (mm, each (len(idx),)) at the samples
    ``idx``, around the paper's positions ``d_paper`` (N,) of the resolution ``res``
    (docs/redundancy.md, "The corridor")."""
    fr = _Frame.of(cell, pair)
    return _corridor(cell, arm, P_w, a_w, res, np.asarray(d_paper, dtype=float), idx, fr)


def _cut(
    lower: FloatArray, upper: FloatArray, lo: FloatArray, hi: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The corridor ``[lower, upper]`` cut by ``[lo, hi]``; where they do not meet, ``[lo,
    hi]`` itself (a finite bound wins: it is where the bodies clear)."""
    new_lo, new_hi = np.maximum(lower, lo), np.minimum(upper, hi)
    empty = new_lo > new_hi
    new_lo = np.where(empty, np.where(np.isfinite(lo), lo, new_lo), new_lo)
    new_hi = np.where(empty, np.where(np.isfinite(hi), hi, new_hi), new_hi)
    return new_lo, np.maximum(new_hi, new_lo)


def _violates(cell: Cell, rho, c5) -> NDArray[np.bool_]:
    bad = rho < cell.constraints.delta1 - _KEPT
    if cell.constraints.theta5:
        bad |= np.abs(c5) > cell.constraints.delta5 + _KEPT
    return bad


def _exclude(cell: Cell, arm, P, a, d0, bound, fr: _Frame) -> FloatArray:
    """Move each ``bound`` towards ``d0`` to the nearest boundary of the shoulder and wrist
    constraints where the bound breaks one that ``d0`` keeps (bisection)."""
    _H, rho0, c0 = _measures(arm, P, a, d0, fr)
    _H, rho1, c1 = _measures(arm, P, a, bound, fr)
    cut = np.flatnonzero(_violates(cell, rho1, c1) & ~_violates(cell, rho0, c0))
    if cut.size == 0:
        return bound
    good, bad = d0[cut].copy(), bound[cut].copy()
    for _ in range(_EXCLUDE_STEPS):
        mid = 0.5 * (good + bad)
        _H, rho, c5 = _measures(arm, P[cut], a[cut], mid, fr)
        worse = _violates(cell, rho, c5)
        bad = np.where(worse, mid, bad)
        good = np.where(worse, good, mid)
    out = bound.copy()
    out[cut] = good
    return out


def _events(d_p: FloatArray, case, h: float, v_max: float, a_max: float) -> NDArray[np.int64]:
    """Samples where the paper's profile needs smoothing: every change of case (a switch
    ta/tb is a vertical tangent, a constraint's entry a kink), every step faster than the
    speed limit and every second difference beyond the acceleration limit."""
    n = len(d_p)
    marks = np.zeros(n, dtype=bool)
    if n < 2:
        return np.flatnonzero(marks)
    change = np.flatnonzero(case[1:] != case[:-1])
    marks[change] = marks[change + 1] = True
    fast = np.flatnonzero(np.abs(np.diff(d_p)) > v_max * h)
    marks[fast] = marks[fast + 1] = True
    if n >= 3:
        sharp = np.flatnonzero(np.abs(np.diff(d_p, 2)) > a_max * h * h) + 1
        marks[sharp] = True
    return np.flatnonzero(marks)


def _windows(events: NDArray[np.int64], n: int, reach: int) -> list[tuple[int, int]]:
    """``[first, end)`` of the merged windows ``event -+ reach`` within ``[0, n)``."""
    mask = np.zeros(n, dtype=bool)
    for e in events.tolist():
        mask[max(e - reach, 0) : min(e + reach + 1, n)] = True
    return runs(mask)


def _diff_matrix(n: int, order: int) -> sp.csc_matrix:
    """``(n - order, n)``: first or second differences."""
    rows = n - order
    if order == 1:
        data, offsets = [-np.ones(rows), np.ones(rows)], [0, 1]
    else:
        data, offsets = [np.ones(rows), -2 * np.ones(rows), np.ones(rows)], [0, 1, 2]
    return sp.diags(data, offsets, shape=(rows, n), format="csc")


def _hat_gram(count: int, step: float) -> sp.csc_matrix:
    """The Gram matrix of ``count`` hat functions a ``step`` apart on their span."""
    main = np.full(count, 2 / 3)
    main[[0, -1]] = 1 / 3
    off = np.full(count - 1, 1 / 6)
    return sp.diags([off, main, off], [-1, 0, 1], format="csc") * step


def _solve_window(
    t: FloatArray, d_p: FloatArray, lower: FloatArray, upper: FloatArray,
    ends: tuple[tuple[float, float] | None, tuple[float, float] | None],
    v_max: float, a_max: float, tol: float, track_limits: tuple[float, float],
) -> tuple[FloatArray, int]:  # fmt: skip
    """The window's QP (docs/redundancy.md, "The QP"): the track as a cubic B-spline on
    knots :data:`KNOT_S` apart from the window's first sample, ``d(t) = sum_j c_j B_j(t)``.

    ``t``, ``d_p``, ``lower``, ``upper`` (n,): the window's samples, the paper's positions
    and the corridor; ``ends``: the paper's ``(value, slope)`` (mm, mm/s) to match at the
    first and last sample, None at an end of the seam. Minimises
    ``int d''^2 dt + w h sum (d_i - d_paper_i)^2 + m h sum s_i`` (mm^2/s^3) over ``c`` and
    the corridor slack ``s >= 0`` with ``lower - s <= d_i <= upper + s``; the speed and
    acceleration bounds are on the control polygon (``|D1 c| / k <= v``,
    ``|D2 c| / k^2 <= a``), which bound ``d'`` and ``d''`` everywhere (the convex hull
    property; ``d''`` is piecewise linear through the polygon's values), so also every
    finite difference of the samples. The control points lie within ``track_limits`` (so
    does the spline, by the same property), unless no such spline meets the window's ends:
    then only the corridor's soft bound holds them. Returns ``(d at t, iterations)``.
    """
    k = KNOT_S
    count = max(int(np.ceil((t[-1] - t[0]) / k)), 1)
    if t[0] + k * count < t[-1]:  # rounding
        count += 1
    knots = t[0] + k * np.arange(-3, count + 4)
    stride = max(int(k / (_ROWS_PER_KNOT * float(t[1] - t[0]))), 1)
    rows = np.unique(np.r_[np.arange(0, len(t), stride), len(t) - 1])
    B_all = BSpline.design_matrix(np.clip(t, knots[3], knots[-4]), knots, 3).tocsr()
    iterations = 0
    for _ in range(_REFINE):
        args = (t, rows, B_all[rows].tocsc(), knots, d_p, lower, upper, ends, v_max, a_max, tol)
        try:
            c, its = _spline_qp(*args, stride, track_limits)
        except RuntimeError:  # the limits and the window's ends admit no spline
            c, its = _spline_qp(*args, stride, None)
        iterations += its
        d = B_all @ c
        out = np.flatnonzero((d < lower - OFF_CORRIDOR) | (d > upper + OFF_CORRIDOR))
        new = np.setdiff1d(out, rows)
        if new.size == 0:
            break
        rows = np.union1d(rows, new)
    return d, iterations


def _spline_qp(t, rows, B, knots, d_p, lower, upper, ends, v_max, a_max, tol, stride, limits):
    """The QP of :func:`_solve_window` with the corridor and the departure at the samples
    ``rows`` only (each standing for ``stride`` samples); returns ``(c, iterations)``."""
    k = KNOT_S
    count = len(knots) - 7
    m = count + 3  # coefficients
    n = len(rows)
    h = float(t[1] - t[0]) * stride
    c0 = float(d_p.mean())
    y_p, lo, up = d_p[rows] - c0, lower[rows] - c0, upper[rows] - c0
    D1, D2 = _diff_matrix(m, 1), _diff_matrix(m, 2)
    w = 1.0 / SETTLE_S**4
    pen = PENALTY * a_max**2 / tol
    G = D2.T @ _hat_gram(count + 1, k) @ D2 / k**4
    P = sp.block_diag([2 * (G + w * h * (B.T @ B)), sp.csc_matrix((n, n))], format="csc")
    q = np.concatenate([-2 * w * h * (B.T @ y_p), np.full(n, pen * h)])
    eq_rows, eq_b = [], []
    span = (knots[3], knots[-4])
    for end, x in zip(ends, np.clip((t[0], t[-1]), *span), strict=True):
        if end is None:
            continue
        value, slope = end
        eq_rows.append(BSpline.design_matrix([x], knots, 3).tocsc())
        eq_rows.append(BSpline.design_matrix([x], knots[1:-1], 2).tocsc() @ D1 / k)
        eq_b += [value - c0, slope]
    eye = sp.identity(n, format="csc")
    none = sp.csc_matrix
    blocks = [
        [B, -eye], [-B, -eye], [none((n, m)), -eye],
        [D1, none((m - 1, n))], [-D1, none((m - 1, n))],
        [D2, none((m - 2, n))], [-D2, none((m - 2, n))],
    ]  # fmt: skip
    vk, ak = v_max * k * (1 - LIMIT_MARGIN), a_max * k * k * (1 - LIMIT_MARGIN)
    b_in = [up, -lo, np.zeros(n), np.full(2 * (m - 1), vk), np.full(2 * (m - 2), ak)]
    if limits is not None:  # the track's own limits, hard, on the control points
        cm = sp.identity(m, format="csc")
        blocks += [[cm, none((m, n))], [-cm, none((m, n))]]
        b_in += [np.full(m, limits[1] - c0), np.full(m, c0 - limits[0])]
    rows = [sp.hstack([r, none((1, n))]) for r in eq_rows] + [sp.hstack(bl) for bl in blocks]
    A = sp.vstack(rows, format="csc")
    b = np.concatenate([np.asarray(eq_b, dtype=float), *b_in])
    cones = [clarabel.ZeroConeT(len(eq_b)), clarabel.NonnegativeConeT(len(b) - len(eq_b))]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solver = clarabel.DefaultSolver(sp.triu(P, format="csc"), q, A, b, cones, settings)
    sol = solver.solve()
    x = np.asarray(sol.x, dtype=float)
    if limits is not None and "Solved" not in str(sol.status):
        raise RuntimeError(f"the smooth track's QP within the track limits: {sol.status}")
    if not np.isfinite(x).all() or x.size != m + n:
        raise RuntimeError(f"the smooth track's QP failed: {sol.status}")
    return c0 + x[:m], int(sol.iterations)


def _paper(cell: Cell, res: TrackResolution) -> Smoothing:
    n = len(res.d)
    none = np.zeros(n, dtype=bool)
    return Smoothing(
        "paper", float(cell.redundancy.tolerance), res.d, np.zeros(n),
        np.zeros((0, 2), dtype=np.int64), res.d, res.d, none, none,
    )  # fmt: skip


def smooth_track(
    cell: Cell,
    P_w: FloatArray,
    a_w: FloatArray,
    arm: ArmKinematics,
    res: TrackResolution,
    t: FloatArray,
    *,
    pair: int = 0,
    bounds: tuple[FloatArray, FloatArray] | None = None,
) -> tuple[TrackResolution, Smoothing]:
    """The redundancy method of ``cell`` (``[redundancy] method``) applied to the paper's
    resolution ``res``.

    Parameters
    ----------
    cell
        The cell (track limits, speed and acceleration; constraints; ``[redundancy]``).
    P_w, a_w : (N, 3)
        Flange origin and approach of every sample, world O (as for
        :func:`~weldgen.planning.track.resolve_track`).
    arm
        The cell's arm on its kernels (``track_eval``).
    res
        The paper's resolution (Steps 2-6).
    t : (N,)
        The samples' times, s (uniform).
    pair
        The arm's (shoulder, elbow) branch pair, which ``cos q5`` depends on.
    bounds : ((N,), (N,)) or None
        Further bounds on the corridor, mm (``-inf``/``inf`` where none): each sample with
        a finite bound is smoothed (in a window) within the corridor cut by it, or within
        the bound alone where the two do not meet (the clearance's track positions,
        :mod:`weldgen.planning.clearance_track`). Not used by the paper's method.

    Returns
    -------
    (TrackResolution, Smoothing)
        ``res`` itself with ``method = "paper"``; else a copy with the smooth ``d`` and the
        case ``smooth`` on rows outside their corridor, and what was done.
    """
    n = len(res.d)
    if cell.redundancy.method == "paper" or n < 3:
        return res, _paper(cell, res)
    fr = _Frame.of(cell, pair)
    h = float(t[1] - t[0])
    v_max, a_max = float(cell.track.speed), float(cell.track.accel)
    tol = float(cell.redundancy.tolerance)
    track_limits = (float(cell.track.limits[0]), float(cell.track.limits[1]))
    d_p = np.asarray(res.d, dtype=float)
    reach = int(np.ceil(WINDOW_SETTLE * SETTLE_S / h))
    events = _events(d_p, res.case, h, v_max, a_max)
    if bounds is not None:
        bounded = np.isfinite(bounds[0]) | np.isfinite(bounds[1])
        events = np.union1d(events, np.flatnonzero(bounded))
    windows = _windows(events, n, reach)
    d = d_p.copy()
    lower, upper = d_p.copy(), d_p.copy()
    case = res.case.copy()
    iterations = 0
    if windows:
        idx = np.concatenate([np.arange(a, b) for a, b in windows])
        lower[idx], upper[idx] = _corridor(cell, arm, P_w, a_w, res, d_p, idx, fr)
        if bounds is not None:
            lower, upper = _cut(lower, upper, *bounds)
    slope = np.gradient(d_p, t)
    for a, b in windows:
        ends = (
            (float(d_p[a]), float(slope[a])) if a > 0 else None,
            (float(d_p[b - 1]), float(slope[b - 1])) if b < n else None,
        )
        sl = slice(a, b)
        d[sl], its = _solve_window(
            t[sl], d_p[sl], lower[sl], upper[sl], ends, v_max, a_max, tol, track_limits
        )
        iterations += its
    off = (d < lower - OFF_CORRIDOR) | (d > upper + OFF_CORRIDOR)
    d = np.where(off, d, np.clip(d, lower, upper))
    case[off] = SMOOTH
    H, rho, c5 = _measures(arm, P_w, a_w, d, fr)
    H_p = _measures(arm, P_w, a_w, d_p, fr)[0]
    moved = d != d_p
    wrist_bad = np.zeros(n, dtype=bool)
    if cell.constraints.theta5:
        wrist_bad = moved & (np.abs(c5) > cell.constraints.delta5 + _KEPT) & ~res.wrist_infeasible
    shoulder_bad = moved & (rho < cell.constraints.delta1 - _KEPT) & ~res.shoulder_infeasible
    smoothed = replace(
        res, d=d, case=case, wrist_infeasible=res.wrist_infeasible | wrist_bad,
        shoulder_infeasible=res.shoulder_infeasible | shoulder_bad,
    )  # fmt: skip
    info = Smoothing(
        "smooth", tol, d_p, np.abs(H - H_p), np.asarray(windows, dtype=np.int64).reshape(-1, 2),
        lower, upper, wrist_bad, shoulder_bad, iterations,
    )  # fmt: skip
    return smoothed, info


def report_section(info: Smoothing, s: FloatArray, d: FloatArray, case) -> dict[str, Any]:
    """``report.json``'s ``redundancy`` section (docs/redundancy.md, "In report.json")."""
    move = np.abs(d - info.d_paper)
    kH, kd = int(np.argmax(info.H_departure)), int(np.argmax(move))

    def ranges(mask):
        return [[float(s[a]), float(s[b - 1])] for a, b in runs(mask)]

    return {
        "method": info.method,
        "tolerance_mm": info.tolerance,
        "max_H_departure_mm": float(info.H_departure[kH]),
        "max_H_departure_at_s_mm": float(s[kH]),
        "max_track_departure_mm": float(move[kd]),
        "max_track_departure_at_s_mm": float(s[kd]),
        "smooth_samples": int(np.sum(np.asarray(case) == SMOOTH)),
        "windows": len(info.windows),
        "windows_s_mm": [[float(s[a]), float(s[b - 1])] for a, b in info.windows.tolist()],
        "qp_iterations": info.iterations,
        "wrist_not_kept_samples": int(info.wrist_violated.sum()),
        "wrist_not_kept_s_mm": ranges(info.wrist_violated),
        "shoulder_not_kept_samples": int(info.shoulder_violated.sum()),
        "shoulder_not_kept_s_mm": ranges(info.shoulder_violated),
    }
