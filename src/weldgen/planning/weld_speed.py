"""The weld speed along the seam: held at ``[process] speed`` where every axis can follow it,
slowed only where one cannot, down to no less than ``[process] speed_min``.

Public names: :func:`weld_speed`, :class:`WeldSpeed`, :class:`SlowStretch`,
:func:`axis_columns`, ``SPEED_TOL``. NumPy only: the positions of every axis come in as
arrays, after every stage that sets them, so that the check sees the plan's final motion.
The method is in docs/examples.md, *The weld speed against the limits*.

On a fixed geometric path sampled at arc lengths ``s``, an axis ``x(s)`` driven at the weld
speed ``V(s) = ds/dt`` moves at ``dx/dt = x' V`` and accelerates at
``d2x/dt2 = x'' V^2 + x' V dV/ds`` (``x' = dx/ds``, ``x'' = d2x/ds2``, by the finite
differences of :mod:`weldgen.planning.motion` in ``s``). At a constant ``V`` the speeds
scale with ``V`` and the accelerations with ``V^2``, so the largest constant weld speed
within every limit is ``min over axes and samples of min(v_lim / |x'|, sqrt(a_lim / |x''|))``.

Where ``[process] speed`` exceeds a limit and ``speed_min`` is given, the speed profile is
that of time-optimal path parameterisation, in ``u = V^2`` (``V dV/ds = u' / 2``):

1. per sample, the largest ``u`` (the velocity limit curve): ``u <= speed^2``,
   ``u <= (v_lim / |x'|)^2`` and ``u <= a_lim / |x''|`` for every axis: no faster than the
   constant weld speed that would work at that sample. The last bound is conservative (a
   change of speed could cancel part of ``x'' V^2``), but on a path sampled from a track
   that switches case (a kink, or a step between two samples, where ``x'`` and ``x''`` are
   finite differences of a non-smooth motion) that cancellation is an artefact of the
   differences: with it, constant speed is always allowed (``u' = 0`` keeps every
   acceleration within its limit), so the passes below never have to brake to rest;
2. a backward pass from the last sample: the largest ``u`` at each sample from which the
   next can still be reached within the limits (``u_{i+1} = u_i + u'/2 * 2 ds``, ``u'/2``
   within the bounds of every axis at sample ``i``: the controllable set of TOPP-RA, Pham
   and Pham 2018, with the constraints taken at the left end of each interval), then a
   forward pass from the first, as fast as that set and the limits allow:
   ``V = sqrt(u)``, never above the weld speed;
3. the times ``t_{i+1} = t_i + 2 ds / (V_i + V_{i+1})``, and every axis's speed and
   acceleration by the finite differences of the outputs on those times. The passes take
   ``u'`` constant over each interval and the limits at one of its ends: an approximation
   of order ``ds``. Where the outputs' differences still exceed a limit, the limits of those
   samples and their neighbours are lowered by the excess (times 0.999) and the passes run
   again (at most :data:`_MAX_ROUNDS` times), so that the profile is checked by the same
   numbers as ``trajectory.csv``.

``speed_min`` is never used to raise the speed: the profile is the fastest the limits
allow; where it falls below ``speed_min`` the window is too narrow, an error naming the axis
and the largest ``speed_min`` that would work.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from ..cell import Cell
from ..errors import WeldSpeedError
from ..geometry.arrays import FloatArray
from ..geometry.masks import runs
from .motion import Axis, cell_axes, derivatives

__all__ = ["SPEED_TOL", "SlowStretch", "WeldSpeed", "axis_columns", "weld_speed"]

SPEED_TOL: Final = 1e-6
"""Relative tolerance of the check: an axis is within a limit when ``peak <= limit * (1 +
SPEED_TOL)`` (the finite differences of trajectory.csv are exact for quadratic motion)."""

_MAX_ROUNDS: Final = 60
_ROUND_MARGIN: Final = 0.999
_SIGNIFICANT: Final = 4  # digits of the weld speeds an error proposes, rounded down


@dataclass(frozen=True)
class SlowStretch:
    """One stretch of samples welded below the weld speed.

    Attributes
    ----------
    first, last : int
        Its first and last sample.
    s_first, s_last : float
        Their arc lengths, mm.
    min_speed, min_speed_at_s : float
        The slowest weld speed on it (mm/s) and the ``s`` where it is (mm).
    limiting_axis : str
        The axis nearest one of its limits there (the largest ratio of its speed or
        acceleration to the limit over the stretch).
    """

    first: int
    last: int
    s_first: float
    s_last: float
    min_speed: float
    min_speed_at_s: float
    limiting_axis: str

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "samples": [self.first, self.last],
            "s_mm": [self.s_first, self.s_last],
            "min_speed_mm_s": self.min_speed,
            "min_speed_at_s_mm": self.min_speed_at_s,
            "limiting_axis": self.limiting_axis,
        }


@dataclass(frozen=True, eq=False)
class WeldSpeed:
    """The weld speed and the times of a plan's samples (N samples).

    Attributes
    ----------
    t : (N,)
        Times of the samples, s: ``s / speed`` unless the speed was reduced.
    speed : (N,)
        The weld speed ``ds/dt`` at each sample, mm/s.
    weld_speed : float
        ``[process] speed``, mm/s.
    max_constant_speed : float
        The largest constant weld speed at which every axis is within its speed and
        acceleration limits, mm/s (``inf`` if no axis moves).
    limiting_axis : str or None
        The axis that sets :attr:`max_constant_speed`.
    reduced : bool
        Whether the speed was reduced somewhere (``[process] speed_min`` given and needed).
    stretches : tuple of SlowStretch
        Where it was reduced.
    over_limits : tuple of str
        The axes still beyond a speed or acceleration limit (only with
        ``allow_over_limits``; else empty).
    time_at_weld_speed : float
        How long the seam takes at the constant weld speed, s.
    """

    t: FloatArray
    speed: FloatArray
    weld_speed: float
    max_constant_speed: float
    limiting_axis: str | None
    reduced: bool
    stretches: tuple[SlowStretch, ...]
    over_limits: tuple[str, ...]
    time_at_weld_speed: float

    def to_json_dict(self) -> dict[str, Any]:
        """``report.json``'s ``speed`` section (docs/examples.md)."""
        finite = math.isfinite(self.max_constant_speed)
        n = len(self.t)
        return {
            "weld_speed_mm_s": self.weld_speed,
            "reduced": self.reduced,
            "min_speed_mm_s": float(self.speed.min()) if n else self.weld_speed,
            "slowed": [stretch.to_json_dict() for stretch in self.stretches],
            "time_s": float(self.t[-1] - self.t[0]) if n else 0.0,
            "time_at_weld_speed_s": self.time_at_weld_speed,
            "max_constant_speed_mm_s": self.max_constant_speed if finite else None,
            "max_constant_speed_axis": self.limiting_axis,
            "axes_over_limits": list(self.over_limits),
            "tolerance": SPEED_TOL,
        }


def axis_columns(table_q: np.ndarray, track_d: np.ndarray, q: np.ndarray) -> dict[str, np.ndarray]:
    """The position of every axis by its trajectory.csv column: ``tbl_q1..tbl_qK`` (the
    table's joints, unwrapped, rad), ``track_d`` (mm), ``q1..q6`` (rad); each (N,)."""
    columns = {f"tbl_q{k + 1}": table_q[:, k] for k in range(table_q.shape[1])}
    columns["track_d"] = track_d
    columns.update({f"q{k + 1}": q[:, k] for k in range(q.shape[1])})
    return columns


def weld_speed(
    cell: Cell,
    s: np.ndarray,
    t: np.ndarray,
    columns: Mapping[str, np.ndarray],
    *,
    allow_over_limits: bool = False,
) -> WeldSpeed:
    """Check every moving axis against its speed and acceleration limits at the weld speed,
    and slow down where needed within ``[speed_min, speed]`` (the module's method).

    Parameters
    ----------
    cell
        The cell: its axes' limits (:func:`weldgen.planning.motion.cell_axes`) and
        ``[process] speed``, ``speed_min``.
    s, t : (N,)
        The samples' arc lengths (mm, increasing) and their times at the weld speed (s).
    columns
        Every axis's positions by column (:func:`axis_columns`).
    allow_over_limits
        Do not raise: an axis that cannot follow stays beyond its limits (at the weld speed,
        or at ``speed_min`` where even that is too fast) and :attr:`WeldSpeed.over_limits`
        names it.

    Returns
    -------
    WeldSpeed
        ``t`` is the given ``t`` itself when every axis is within its limits.

    Raises
    ------
    WeldSpeedError
        An axis exceeds a limit at the weld speed and ``[process] speed_min`` is not given,
        or it exceeds one even at ``speed_min``: the message names the axis, the samples,
        what is needed and allowed, and the speed that would work.
    """
    axes = [axis for axis in cell_axes(cell) if not axis.fixed]
    s = np.asarray(s, dtype=float)
    t = np.asarray(t, dtype=float)
    n = len(s)
    x = np.column_stack([np.asarray(columns[a.column], dtype=float) for a in axes])
    v_lim = np.array([a.speed for a in axes])
    a_lim = np.array([a.accel for a in axes])
    top = float(cell.process.speed)
    d1, d2 = derivatives(x, s) if n > 1 else (np.zeros_like(x), np.zeros_like(x))
    by_speed, by_accel = _constant_bounds(d1, d2, v_lim, a_lim)
    bound = np.minimum(by_speed, by_accel)
    k, m = np.unravel_index(int(np.argmin(bound)), bound.shape) if bound.size else (0, 0)
    v_max = float(bound[k, m]) if bound.size else math.inf
    constant = WeldSpeed(
        t=t,
        speed=np.full(n, top),
        weld_speed=top,
        max_constant_speed=v_max,
        limiting_axis=axes[m].name if math.isfinite(v_max) else None,
        reduced=False,
        stretches=(),
        over_limits=(),
        time_at_weld_speed=float(t[-1] - t[0]) if n else 0.0,
    )
    over = _ratios(x, t, v_lim, a_lim) > 1 + SPEED_TOL
    if not over.any():
        return constant
    speed_min = cell.process.speed_min
    if speed_min is None:
        if not allow_over_limits:
            raise _constant_speed_error(axes, s, top, over, by_speed, by_accel, d1, d2)
        return _replace(constant, over_limits=_names(axes, over))
    speed, t_slow = _profile(x, s, t, d1, d2, v_lim, a_lim, top)
    if speed.min() < speed_min * (1 - SPEED_TOL):
        if not allow_over_limits:
            raise _speed_min_error(axes, s, speed_min, speed, x, t_slow, d1, d2, v_lim, a_lim)
        speed = np.maximum(speed, speed_min)
        t_slow = _times(s, speed, t, top)
    ratio = _ratios(x, t_slow, v_lim, a_lim)
    stretches = tuple(_stretch(axes, s, speed, ratio, a, b) for a, b in runs(speed < top))
    return WeldSpeed(
        t=t_slow,
        speed=speed,
        weld_speed=top,
        max_constant_speed=v_max,
        limiting_axis=constant.limiting_axis,
        reduced=bool(stretches),
        stretches=stretches,
        over_limits=_names(axes, ratio > 1 + SPEED_TOL) if allow_over_limits else (),
        time_at_weld_speed=constant.time_at_weld_speed,
    )


def _replace(speed: WeldSpeed, **changes: Any) -> WeldSpeed:
    return dataclasses.replace(speed, **changes)


def _names(axes: Sequence[Axis], over: np.ndarray) -> tuple[str, ...]:
    return tuple(axis.name for axis, out in zip(axes, over.any(axis=0), strict=True) if out)


def _constant_bounds(
    d1: np.ndarray, d2: np.ndarray, v_lim: np.ndarray, a_lim: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(N, M) the largest constant weld speed at each sample and axis that keeps its speed
    (``v_lim / |x'|``) and its acceleration (``sqrt(a_lim / |x''|)``) within the limits;
    ``inf`` where the axis does not move."""
    with np.errstate(divide="ignore"):
        return v_lim / np.abs(d1), np.sqrt(a_lim / np.abs(d2))


def _ratios(x: np.ndarray, t: np.ndarray, v_lim: np.ndarray, a_lim: np.ndarray) -> np.ndarray:
    """(N, M) each axis's ``max(|v| / v_lim, |a| / a_lim)`` on the times ``t``, by the
    finite differences of the outputs (:func:`weldgen.planning.motion.derivatives`)."""
    v, a = derivatives(x, t)
    return np.maximum(np.abs(v) / v_lim, np.abs(a) / a_lim)


def _times(s: np.ndarray, speed: np.ndarray, t: np.ndarray, top: float) -> FloatArray:
    """``t_{i+1} = t_i + 2 (s_{i+1} - s_i) / (V_i + V_{i+1})``, s, from ``t_0``: written as
    the constant-speed times ``t`` plus the time lost so far, so that up to the first slowed
    sample the times are ``t``'s, bit for bit (``2 ds / (2 top) == ds / top``)."""
    ds = np.diff(s)
    lost = 2 * ds / (speed[:-1] + speed[1:]) - ds / top
    return t + np.concatenate([[0.0], np.cumsum(lost)])


def _limit_curve(
    d1: np.ndarray, d2: np.ndarray, v_lim: np.ndarray, a_lim: np.ndarray, top: float
) -> FloatArray:
    """(N,) the largest ``u = V^2`` at each sample (step 1 of the module's method):
    ``min(top^2, (v_lim / |x'|)^2, a_lim / |x''|)`` over the axes; ``v_lim``, ``a_lim``
    (N, M)."""
    with np.errstate(divide="ignore"):
        by_speed = ((v_lim / np.abs(d1)) ** 2).min(axis=1, initial=np.inf)
        by_accel = (a_lim / np.abs(d2)).min(axis=1, initial=np.inf)
    return np.minimum(top * top, np.minimum(by_speed, by_accel))


def _passes(
    d1: np.ndarray, d2: np.ndarray, a_lim: np.ndarray, u_lim: np.ndarray, ds: np.ndarray
) -> FloatArray:
    """(N,) ``u = V^2`` by the backward and the forward pass (step 2 of the module's
    method) under the limit curve ``u_lim``; ``a_lim`` (N, M).

    On the interval from sample ``i`` to ``i + 1``, ``u_{i+1} = u_i + 2 ds b`` with ``b``
    (``= u'/2``) in ``[lo_i(u_i), hi_i(u_i)]``, the bounds of every axis at sample ``i``.
    The backward pass gives the largest ``u_i`` from which ``u_{i+1}`` can stay at most
    its own largest value and at least 0 (each axis ``m`` bounds ``u_i`` linearly:
    ``u (1 - 2 ds e_m) <= u_max_{i+1} + 2 ds w_m`` and ``u (1 - 2 ds e_m) + 2 ds w_m >= 0``);
    the forward pass then starts as fast as that allows and accelerates as fast as the
    limits allow, ``u_{i+1} = min(u_max_{i+1}, u_i + 2 ds hi_i(u_i))``.
    """
    moving = d1 != 0
    with np.errstate(divide="ignore", invalid="ignore"):
        half_width = np.where(moving, a_lim / np.abs(d1), np.inf).tolist()
        slope = np.where(moving, d2 / d1, 0.0).tolist()
    top = u_lim.tolist()
    n = len(top)
    steps = (2 * ds).tolist()
    for i in range(n - 2, -1, -1):
        step, after, most = steps[i], top[i + 1], top[i]
        for w, e in zip(half_width[i], slope[i], strict=True):
            c = 1.0 - step * e
            if c > 0:
                most = min(most, (after + step * w) / c)
            elif c < 0:
                most = min(most, step * w / -c)
        top[i] = most
    floor = float(u_lim.max(initial=0.0)) * 1e-18
    u = [max(top[0], floor)] if n else []
    for i in range(n - 1):
        here = u[i]
        rise = min(
            (w - e * here for w, e in zip(half_width[i], slope[i], strict=True)),
            default=math.inf,
        )
        u.append(max(min(top[i + 1], here + steps[i] * rise), floor))
    return np.array(u)


def _profile(
    x: np.ndarray,
    s: np.ndarray,
    t_top: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
    v_lim: np.ndarray,
    a_lim: np.ndarray,
    top: float,
) -> tuple[FloatArray, FloatArray]:
    """The fastest weld speed profile (N,) within every limit and ``top``, and its times
    (steps 1-3 of the module's method); ``t_top`` the times at the constant speed ``top``."""
    n = len(s)
    scale = np.ones((n, 1))
    ds = np.diff(s)
    for _ in range(_MAX_ROUNDS):
        u_lim = _limit_curve(d1, d2, v_lim * scale, a_lim * scale, top)
        u = _passes(d1, d2, a_lim * scale, u_lim, ds)
        speed = np.where(u >= top * top, top, np.sqrt(u))
        t = _times(s, speed, t_top, top)
        worst = _ratios(x, t, v_lim, a_lim).max(axis=1)
        over = worst > 1
        if not over.any():
            return speed, t
        cut = np.ones(n)
        cut[over] = _ROUND_MARGIN / worst[over]
        own = cut.copy()  # the differences at i use i - 1 and i + 1: lower those too
        cut[1:] = np.minimum(cut[1:], own[:-1])
        cut[:-1] = np.minimum(cut[:-1], own[1:])
        scale *= cut[:, None]
    k = int(np.argmax(worst))
    raise WeldSpeedError(
        f"no weld speed profile within the limits found near sample {k} "
        f"(s = {s[k]:.1f} mm) after {_MAX_ROUNDS} rounds; lower [process] speed"
    )


def _stretch(
    axes: Sequence[Axis], s: np.ndarray, speed: np.ndarray, ratio: np.ndarray, a: int, b: int
) -> SlowStretch:
    """The :class:`SlowStretch` of samples ``a .. b - 1``."""
    k = a + int(np.argmin(speed[a:b]))
    m = int(np.argmax(ratio[a:b].max(axis=0)))
    return SlowStretch(
        first=a,
        last=b - 1,
        s_first=float(s[a]),
        s_last=float(s[b - 1]),
        min_speed=float(speed[k]),
        min_speed_at_s=float(s[k]),
        limiting_axis=axes[m].name,
    )


def _round_down(value: float) -> float:
    """``value`` > 0 rounded down to :data:`_SIGNIFICANT` significant digits (a speed that
    is proposed must work as printed)."""
    if not math.isfinite(value) or value <= 0:
        return value
    step = 10.0 ** (math.floor(math.log10(value)) - _SIGNIFICANT + 1)
    return math.floor(value / step) * step


def _speed(value: float) -> str:
    return f"{_round_down(value):.{_SIGNIFICANT}g}"


def _limit_key(axis: Axis, quantity: str) -> str:
    """The cell-file key of ``axis``'s speed or acceleration limit."""
    if axis.column == "track_d":
        return "[track] speed" if quantity == "speed" else "[track] accel"
    key = "joint_speed_deg_s" if quantity == "speed" else "joint_accel_deg_s2"
    if axis.column.startswith("tbl_q"):
        return f"[table] {key}[{int(axis.column[5:]) - 1}]"
    return f"[robot] {key}[{int(axis.column[1:]) - 1}]"


def _amount(axis: Axis, value: float, quantity: str) -> str:
    """A speed or acceleration of ``axis`` in the cell file's unit (deg for joints)."""
    per = "/s" if quantity == "speed" else "/s^2"
    if axis.unit == "rad":
        return f"{math.degrees(value):.4g} deg{per}"
    return f"{value:.4g} {axis.unit}{per}"


def _run_at(mask: np.ndarray, k: int) -> tuple[int, int]:
    """The run ``(a, b)`` (samples ``a .. b - 1``) of True in ``mask`` that holds ``k``, or
    else the longest one."""
    found = runs(mask)
    for a, b in found:
        if a <= k < b:
            return a, b
    return max(found, key=lambda ab: ab[1] - ab[0])


def _where(s: np.ndarray, a: int, b: int) -> str:
    return f"samples {a}-{b - 1} (s = {s[a]:.1f}..{s[b - 1]:.1f} mm)"


def _constant_speed_error(
    axes: Sequence[Axis],
    s: np.ndarray,
    top: float,
    over: np.ndarray,
    by_speed: np.ndarray,
    by_accel: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
) -> WeldSpeedError:
    """The error for an axis beyond its limits at the constant weld speed ``top``: the axis
    that sets the largest constant speed that works, where, what it needs and may use."""
    bound = np.minimum(by_speed, by_accel)
    out = over.any(axis=0)
    m = int(np.argmin(np.where(out, bound.min(axis=0), np.inf)))
    k = int(np.argmin(bound[:, m]))
    a, b = _run_at(over[:, m], k)
    axis = axes[m]
    quantity = "speed" if by_speed[k, m] <= by_accel[k, m] else "acceleration"
    need = (
        float(np.abs(d1[a:b, m]).max()) * top
        if quantity == "speed"
        else float(np.abs(d2[a:b, m]).max()) * top**2
    )
    allowed = axis.speed if quantity == "speed" else axis.accel
    others = [ax.name for ax, o in zip(axes, out, strict=True) if o and ax is not axis]
    also = f" (also beyond its limits: {', '.join(others)})" if others else ""
    cause = (
        f"{axis.name} cannot follow the weld speed of {top:g} mm/s ([process] speed): "
        f"{_where(s, a, b)} need {_amount(axis, need, quantity)} of {quantity}, allowed "
        f"{_amount(axis, allowed, quantity)} ({_limit_key(axis, quantity)}){also}"
    )
    error = WeldSpeedError(
        "", axis=axis.name, samples=(a, b - 1), s_range=(float(s[a]), float(s[b - 1])),
        quantity=quantity, need=need, allowed=allowed, cause=cause,
    )  # fmt: skip
    return with_speed_that_works(error, float(bound.min()))


def with_speed_that_works(err: WeldSpeedError, works: float) -> WeldSpeedError:
    """The constant-speed form of ``err`` (its :attr:`~WeldSpeedError.cause`) proposing
    the weld speed ``works`` (mm/s, rounded down as the message prints it)."""
    return WeldSpeedError(
        f"{err.cause}; every axis is within its limits at a constant weld speed of "
        f"{_speed(works)} mm/s, or give [process] speed_min to slow down only where needed",
        axis=err.axis, samples=err.samples, s_range=err.s_range, quantity=err.quantity,
        need=err.need, allowed=err.allowed, speed_that_works=_round_down(works),
        cause=err.cause,
    )  # fmt: skip


def _speed_min_error(
    axes: Sequence[Axis],
    s: np.ndarray,
    speed_min: float,
    speed: np.ndarray,
    x: np.ndarray,
    t: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
    v_lim: np.ndarray,
    a_lim: np.ndarray,
) -> WeldSpeedError:
    """The error for a profile that falls below ``speed_min``: the axis nearest its limits
    on the slowest stretch, what it needs there at ``speed_min``, and the largest
    ``speed_min`` that works (the profile's slowest speed)."""
    k = int(np.argmin(speed))
    a, b = _run_at(speed < speed_min * (1 - SPEED_TOL), k)
    m = int(np.argmax(_ratios(x, t, v_lim, a_lim)[a:b].max(axis=0)))
    axis = axes[m]
    need_v = float(np.abs(d1[a:b, m]).max()) * speed_min
    need_a = float(np.abs(d2[a:b, m]).max()) * speed_min**2
    if need_v / axis.speed >= need_a / axis.accel:
        quantity, need, allowed = "speed", need_v, axis.speed
    else:
        quantity, need, allowed = "acceleration", need_a, axis.accel
    if need > allowed:
        what = (
            f"need {_amount(axis, need, quantity)} of {quantity} at that speed, allowed "
            f"{_amount(axis, allowed, quantity)} ({_limit_key(axis, quantity)})"
        )
    else:  # the limit is met at speed_min itself, not while reaching it
        quantity, allowed = "acceleration", axis.accel
        what = (
            f"cannot change the weld speed there within "
            f"{_amount(axis, allowed, quantity)} of acceleration ({_limit_key(axis, quantity)})"
        )
    works = float(speed.min())
    return WeldSpeedError(
        f"{axis.name} cannot follow even at [process] speed_min = {speed_min:g} mm/s: "
        f"{_where(s, a, b)} {what}; speed_min is too high there: every axis is within its "
        f"limits with speed_min <= {_speed(works)} mm/s",
        axis=axis.name,
        samples=(a, b - 1),
        s_range=(float(s[a]), float(s[b - 1])),
        quantity=quantity,
        need=need,
        allowed=allowed,
        speed_that_works=_round_down(works),
    )
