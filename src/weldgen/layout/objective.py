"""The layout objective: what makes one placement of table and track better than another.

Public names: :func:`measure` (a plan to :class:`Metrics`), :func:`objective` (the
metrics to ``J``, minimised), :func:`failure_objective`, :class:`Weights`,
:func:`parse_weights`. The terms (reach as a hard term, the inequality activations of
eqs. 43-49, the singularity margins of eqs. 18, 23, 48, the excursions and speeds), their
weights and why they are scaled as they are: docs/layout.md, "The objective". Units mm,
rad, s.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Final

import numpy as np

from ..cell import Cell
from ..clearance.bodies import cell_bodies
from ..clearance.screen import screen_clearance
from ..errors import LayoutError, did_you_mean
from ..planning.coordinator import Plan
from ..planning.track import LIMIT, Q5, T1

__all__ = ["Metrics", "Weights", "failure_objective", "measure", "objective", "parse_weights"]

SPEED_REF_RAD_S: Final = 1.0
"""Joint speed scale of the speed term, rad/s."""
TRACK_SPEED_REF: Final = 10.0
"""Track speed scale of the speed term, in multiples of the weld speed."""
SHOULDER_SCALE_MM: Final = 100.0
"""Shoulder margin scale when ``delta1 = 0`` (otherwise ``delta1``), mm."""
CLEARANCE_SCALE_MM: Final = 50.0
"""Clearance scale of the clearance term, mm beyond ``[constraints] clearance``."""


@dataclass(frozen=True)
class Weights:
    """Weights of the objective's terms (all >= 0); ``docs/layout.md`` explains each."""

    unreachable: float = 100.0
    collision: float = 100.0
    activations: float = 4.0
    shoulder: float = 1.0
    wrist: float = 1.0
    reach: float = 1.0
    track: float = 1.0
    joint_range: float = 0.5
    track_range: float = 0.5
    joint_speed: float = 0.5
    track_speed: float = 0.5
    clearance: float = 0.5


def parse_weights(specs: list[str] | None, base: Weights | None = None) -> Weights:
    """``["wrist=2", "activations=8,track=0.5"]`` -> :class:`Weights` (others default).

    Raises
    ------
    LayoutError
        An unknown name (closest suggested), a value that is not a finite number >= 0.
    """
    weights = base or Weights()
    names = [f.name for f in dataclasses.fields(Weights)]
    for spec in specs or ():
        for item in filter(None, (part.strip() for part in spec.split(","))):
            name, eq, text = item.partition("=")
            name = name.strip()
            if not eq:
                raise LayoutError(f"--weights {item}: expected NAME=VALUE, e.g. wrist=2")
            if name not in names:
                hint = did_you_mean(name, names)
                raise LayoutError(
                    f"--weights {item}: unknown weight{hint}; weights are {', '.join(names)}"
                )
            try:
                value = float(text)
            except ValueError:
                value = math.nan
            if not (math.isfinite(value) and value >= 0):
                raise LayoutError(
                    f"--weights {item}: must be a finite number >= 0, got {text.strip()!r}"
                )
            weights = dataclasses.replace(weights, **{name: value})
    return weights


@dataclass(frozen=True)
class Metrics:
    """What the objective is made of, for one candidate (mm, rad, s).

    ``*_active_samples`` count the samples where an inequality constraint decides the
    track; ``track_limit_samples`` those where the unconstrained choice (Stage 1) lies
    beyond ``[track] limits``. Margins are minima over the seam, excursions ranges.
    ``too_close_share`` is the share of the checked samples
    (:data:`~weldgen.clearance.screen.SCREEN_SAMPLES`) where two bodies are closer than
    ``[constraints] clearance``, ``min_clearance_mm`` the smallest distance there (at most
    the check's band).
    """

    samples: int
    unreachable_samples: int
    reach_deficit_mm: float
    wrist_active_samples: int
    shoulder_active_samples: int
    track_limit_samples: int
    min_rho_mm: float
    max_abs_cos_q5: float
    max_H_mm: float
    min_track_slack_mm: float
    joint_range_rad: float
    track_range_mm: float
    peak_joint_speed_rad_s: float
    peak_track_speed_mm_s: float
    margin_shoulder: float
    margin_wrist: float
    margin_reach: float
    margin_track: float
    too_close_share: float = 0.0
    min_clearance_mm: float = 0.0

    def as_dict(self) -> dict[str, float | int]:
        return dataclasses.asdict(self)


def measure(cell: Cell, p: Plan, *, wrist_screened: bool = False) -> Metrics:
    """Reduce a plan to :class:`Metrics`.

    Parameters
    ----------
    cell
        The candidate cell (limits, constraints, arm lengths).
    p
        Its plan, ``allow_unreachable=True``.
    wrist_screened
        ``p`` was planned with the wrist constraint off although it is on in ``cell``: the
        samples where ``|cos q5| > delta5`` are counted as active, and the wrist margin
        falls below 1 (docs/layout.md, "The wrist screen").

    Returns
    -------
    Metrics
    """
    reach = cell.robot.reach
    lo, hi = (float(v) for v in cell.track.limits)
    c = cell.constraints
    n = p.weld.n_samples
    case = np.asarray(p.track.case)
    if wrist_screened:
        wrist = np.abs(p.cos_q5) > c.delta5 if c.theta5 else np.zeros(n, dtype=bool)
    else:
        wrist = (case == Q5) | np.asarray(p.track.wrist_infeasible)
    shoulder = (case == T1) | np.asarray(p.track.shoulder_infeasible)
    d1 = np.asarray(p.track.d_stage1)
    limit = (case == LIMIT) | (d1 < lo) | (d1 > hi)
    d = np.asarray(p.track_d)
    slack = np.minimum(d - lo, hi - d)
    half = (hi - lo) / 2
    dt = np.diff(p.t)
    if n > 1:
        joint_speed = float((np.abs(np.diff(p.q, axis=0)) / dt[:, None]).max(axis=0).sum())
        track_speed = float((np.abs(np.diff(d)) / dt).max())
    else:
        joint_speed = track_speed = 0.0
    min_rho = float(p.rho.min())
    max_cos = float(np.abs(p.cos_q5).max())
    max_H = float(p.H.max())
    scale1 = c.delta1 if c.delta1 > 0 else SHOULDER_SCALE_MM
    too_close, min_clearance = clearance_screen(cell, p)
    return Metrics(
        samples=n,
        unreachable_samples=int((~p.reachable).sum()),
        reach_deficit_mm=max(0.0, max_H - reach) if not p.reachable.all() else 0.0,
        wrist_active_samples=int(wrist.sum()),
        shoulder_active_samples=int(shoulder.sum()),
        track_limit_samples=int(limit.sum()),
        min_rho_mm=min_rho,
        max_abs_cos_q5=max_cos,
        max_H_mm=max_H,
        min_track_slack_mm=float(slack.min()),
        joint_range_rad=float(np.ptp(p.q, axis=0).sum()),
        track_range_mm=float(np.ptp(d)),
        peak_joint_speed_rad_s=joint_speed,
        peak_track_speed_mm_s=track_speed,
        margin_shoulder=max(0.0, min_rho / scale1),
        margin_wrist=max(0.0, (1 - max_cos) / (1 - c.delta5)),
        margin_reach=max(0.0, (reach - max_H) / (reach / 2)),
        margin_track=max(0.0, float(slack.min()) / half) if half > 0 else 0.0,
        too_close_share=too_close,
        min_clearance_mm=min_clearance,
    )


def clearance_screen(cell: Cell, p: Plan) -> tuple[float, float]:
    """``(share of the checked samples too close, smallest distance)`` (mm) of plan ``p``
    at :data:`~weldgen.clearance.screen.SCREEN_SAMPLES` samples evenly along the seam
    (docs/clearance.md, "In the layout search")."""
    if len(p.track_d) == 0:
        return 0.0, 0.0
    bodies = cell_bodies(cell)
    band = float(bodies.margin) + CLEARANCE_SCALE_MM * 4
    c = screen_clearance(cell, bodies, p.weld.table_q, p.track_d, p.q, band=band)
    return float(c.too_close.mean()), float(min(float(c.minimum.min()), band))


def _saturate(x: float) -> float:
    """``x / (1 + x)`` for ``x >= 0``: 0 at 0, below 1 always."""
    return x / (1.0 + x)


def _activation(count: int, n: int) -> float:
    """0 without activations, else ``(1 + count / n) / 2`` (in (0.5, 1])."""
    return 0.0 if count == 0 else 0.5 * (1.0 + count / n)


def objective(m: Metrics, w: Weights, cell: Cell) -> tuple[float, dict[str, float]]:
    """``J`` (to be minimised) and its terms, each term already weighted.

    The formula is in ``docs/layout.md``; every soft term lies in ``[0, weight]``.
    """
    n = max(m.samples, 1)
    speed = float(cell.process.speed)
    limits = np.asarray(cell.track.limits, dtype=float)
    span = float(limits[1] - limits[0])
    reach = cell.robot.reach
    terms = {
        "unreachable": (
            w.unreachable * (1 + m.unreachable_samples / n + _saturate(m.reach_deficit_mm / reach))
            if m.unreachable_samples
            else 0.0
        ),
        "collision": (
            w.collision * (1 + m.too_close_share + _saturate(max(-m.min_clearance_mm, 0.0) / 10))
            if m.too_close_share
            else 0.0
        ),
        "activations": w.activations
        / 3
        * (
            _activation(m.wrist_active_samples, n)
            + _activation(m.shoulder_active_samples, n)
            + _activation(m.track_limit_samples, n)
        ),
        "shoulder": w.shoulder / (1 + m.margin_shoulder),
        "wrist": w.wrist / (1 + m.margin_wrist),
        "reach": w.reach / (1 + m.margin_reach),
        "track": w.track / (1 + m.margin_track),
        "joint_range": w.joint_range * _saturate(m.joint_range_rad / math.pi),
        "track_range": w.track_range * (m.track_range_mm / span if span > 0 else 0.0),
        "joint_speed": w.joint_speed * _saturate(m.peak_joint_speed_rad_s / SPEED_REF_RAD_S),
        "track_speed": w.track_speed
        * _saturate(m.peak_track_speed_mm_s / (TRACK_SPEED_REF * speed)),
        "clearance": w.clearance
        / (1 + max(m.min_clearance_mm - cell.constraints.clearance, 0.0) / CLEARANCE_SCALE_MM),
    }
    return float(sum(terms.values())), terms


def failure_objective(w: Weights, n: int, bad_samples: int, miss_rad: float) -> float:
    """``J`` of a candidate whose table cannot make ``bad_samples`` of ``n`` samples
    down-hand (the normal misses +z by up to ``miss_rad``): ``10 w_unreachable (1 +
    bad / n + miss / pi)``, above every candidate that can be planned."""
    return 10 * w.unreachable * (1 + bad_samples / max(n, 1) + min(miss_rad, math.pi) / math.pi)
