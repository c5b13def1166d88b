"""The content of a plan's files: trajectory columns and report (CONTRACT.md).

``trajectory.csv`` columns, in order: ``i, t, s, lam, tbl_q1..tbl_qK, psi,
track_d, q1..q6, H, cos_q5, rho, case, branch, part_x, part_y, part_z,
part_nx, part_ny, part_nz, world_x, world_y, world_z``, then the extensions
``reachable`` (1/0) and the speed and acceleration of every axis:
``v_tbl_q1..v_tbl_qK, v_track_d, v_q1..v_q6`` (rad/s; the track mm/s), then
``a_tbl_q1..a_tbl_qK, a_track_d, a_q1..a_q6`` (rad/s^2; the track mm/s^2), the
derivatives in ``t`` of the position columns by the finite differences of
:mod:`weldgen.planning.motion` (central inside, second-order one-sided at both ends;
docs/examples.md). Angles are continuous along the seam (unwrapped), each joint moved by
the whole turns that put it inside its position limits (docs/conventions.md, "Branches and
turns"); lengths in mm.
``report.json`` gathers the case counts, the worst margins, the closure errors
found by re-running forward kinematics, each axis's position, peak speed and peak
acceleration against its limits (``limits``), the weld speed (``speed``: held constant, or
slowed where an axis cannot follow; :mod:`weldgen.planning.weld_speed`), the discrete
choices with every alternative (``choices``), the clearance between the bodies
(``clearance``, docs/clearance.md), and the time per stage. ``clearance.csv`` gives the
smallest distance between the bodies per sample. ``t`` is the plan's
(:attr:`Plan.t`): ``s / speed`` unless the speed was reduced.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import __version__
from ..cell import Cell
from ..errors import CellWarning
from ..geometry.masks import runs
from ..planning.clearance_track import too_close_runs
from ..planning.coordinator import Plan
from ..planning.motion import cell_axes, derivatives, limits_report
from ..planning.plan_warnings import WeldedSide, welded_side
from ..planning.smooth import report_section
from ..planning.track import CASES

__all__ = [
    "axis_positions",
    "clearance_columns",
    "clearance_report",
    "closure_errors",
    "report",
    "trajectory_columns",
]


def axis_positions(p: Plan) -> dict[str, np.ndarray]:
    """The position column of every axis, in trajectory.csv order: ``tbl_q1..tbl_qK``
    (unwrapped, rad), ``track_d`` (mm), ``q1..q6`` (rad); each (N,)."""
    table = p.weld.table_q_unwrapped
    cols = {f"tbl_q{k + 1}": table[:, k] for k in range(table.shape[1])}
    cols["track_d"] = p.track_d
    cols.update({f"q{k + 1}": p.q[:, k] for k in range(6)})
    return cols


def trajectory_columns(p: Plan) -> dict[str, Any]:
    """The trajectory.csv columns of a plan, in CONTRACT order."""
    w = p.weld
    n = w.n_samples
    axes = axis_positions(p)
    cols: dict[str, Any] = {"i": np.arange(n), "t": p.t, "s": w.s, "lam": w.lam}
    for k in range(w.table_q_unwrapped.shape[1]):
        cols[f"tbl_q{k + 1}"] = axes[f"tbl_q{k + 1}"]
    cols["psi"] = np.unwrap(w.psi)
    cols["track_d"] = axes["track_d"]
    for k in range(6):
        cols[f"q{k + 1}"] = axes[f"q{k + 1}"]
    cols["H"], cols["cos_q5"], cols["rho"] = p.H, p.cos_q5, p.rho
    cols["case"] = p.case
    cols["branch"] = p.branch
    for k, axis in enumerate("xyz"):
        cols[f"part_{axis}"] = w.part_point[:, k]
    for k, axis in enumerate("xyz"):
        cols[f"part_n{axis}"] = w.part_normal[:, k]
    for k, axis in enumerate("xyz"):
        cols[f"world_{axis}"] = w.world_point[:, k]
    # Extension (after the CONTRACT columns): 0 where the arm cannot reach the
    # weld point (only with --allow-unreachable; such rows hold the stretched arm).
    cols["reachable"] = p.reachable.astype(np.int64)
    # Extension: the speed, then the acceleration, of every axis (module docstring).
    v, a = derivatives(np.column_stack(list(axes.values())), p.t)
    for prefix, rates in (("v", v), ("a", a)):
        for m, name in enumerate(axes):
            cols[f"{prefix}_{name}"] = rates[:, m]
    return cols


def closure_errors(cell: Cell, p: Plan) -> dict[str, float]:
    """Re-run forward kinematics from the joint values and compare with the targets.

    The torch tip from ``O_T_B(d) B_T_6(q) tool`` against Step 1's torch pose
    (mm and rad), the weld point on the torch axis at ``stickout`` (mm), and the
    world normal against +z (rad).
    """
    B_T_6 = p.arm.fk(p.q)
    tip = p.O_T_B @ B_T_6 @ np.asarray(cell.robot.tool, dtype=float)
    target = p.weld.O_T_tool
    pos = np.linalg.norm(tip[:, :3, 3] - target[:, :3, 3], axis=-1)
    R = np.einsum("nji,njk->nik", tip[:, :3, :3], target[:, :3, :3])
    # Rotation angle of R, accurate near zero: atan2(|axis sin|, cos).
    vee = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], -1)
    ang = np.arctan2(np.linalg.norm(vee, axis=-1) / 2, (np.trace(R, axis1=1, axis2=2) - 1) / 2)
    weld = tip[:, :3, 3] + cell.torch.stickout * tip[:, :3, 2]
    return {
        "torch_tip_mm": float(pos.max(initial=0)),
        "torch_rotation_rad": float(ang.max(initial=0)),
        "weld_point_mm": float(np.linalg.norm(weld - p.weld.world_point, axis=-1).max(initial=0)),
        "downhand_rad": float(np.max(p.weld.downhand_error, initial=0)),
    }


def _ranges(mask: np.ndarray, s: np.ndarray) -> list[list[float]]:
    """``[s_first, s_last]`` (mm) of each run of True in ``mask``."""
    return [[float(s[a]), float(s[b - 1])] for a, b in runs(mask)]


def _limits(cell: Cell, p: Plan) -> dict[str, Any]:
    """``report.json``'s ``limits``: every axis against its limits (motion.limits_report)."""
    axes = cell_axes(cell)
    columns = axis_positions(p)
    positions = np.column_stack([columns[axis.column] for axis in axes])
    return limits_report(axes, positions, p.t, p.weld.s)


def clearance_report(p: Plan) -> dict[str, Any] | None:
    """``report.json``'s ``clearance`` (docs/clearance.md): the margin, the smallest
    distance and its pair and sample, every pair's minimum and where, every stretch closer
    than the margin, and where the track was moved for clearance; None without the check."""
    c = p.clearance
    if c is None:
        return None
    s = p.weld.s
    k = int(np.argmin(c.minimum)) if len(c.minimum) else 0
    pairs = [
        {
            "pair": list(pair), "min_distance": float(c.pair_min[j]),
            "sample": int(c.pair_argmin[j]), "s": float(s[int(c.pair_argmin[j])]),
        }
        for j, pair in sorted(enumerate(c.pairs), key=lambda e: float(c.pair_min[e[0]]))
    ]  # fmt: skip
    moves = p.track_moves
    return {
        "margin": float(c.margin),
        "minimum": {
            "distance": float(c.minimum[k]), "pair": list(c.pairs[int(c.closest[k])]),
            "sample": k, "s": float(s[k]),
        } if len(c.minimum) else None,
        "pairs": pairs,
        "too_close": too_close_runs(c, s),
        "moved_track": moves.to_json_dict(s) if moves is not None else [],
        "unfixable_samples": int(moves.unfixable.size) if moves is not None else 0,
    }  # fmt: skip


def clearance_columns(p: Plan) -> dict[str, Any]:
    """``clearance.csv``'s columns: ``s`` (mm), ``clearance`` (mm, the smallest distance
    between any checked pair, within the check's band; beyond it the band's lower bound)
    and ``pair`` (its two bodies, ``a|b``); empty without the check."""
    c = p.clearance
    if c is None:
        return {}
    labels = np.array(["|".join(pair) for pair in c.pairs])
    return {
        "s": p.weld.s,
        "clearance": np.round(np.minimum(c.minimum, c.band), 6),
        "pair": labels[np.asarray(c.closest, dtype=np.int64)].tolist(),
    }


def report(
    cell: Cell,
    p: Plan,
    timings: dict[str, float],
    *,
    warnings: Sequence[CellWarning] = (),
    side: WeldedSide | None = None,
) -> dict[str, Any]:
    """report.json: what set the track, how close each constraint came, closure, the
    welded side and the likely mistakes found (``warnings``), each axis against its motion
    limits (``limits``), time.

    Everything but the last section, ``time_s`` (seconds per stage), depends on the
    cell alone: a rerun gives the same bytes up to ``time_s``.
    """
    side = side if side is not None else welded_side(p.weld.part_point, p.weld.part_normal)
    counts = Counter(p.case)
    case_arr = np.asarray(p.track.case)
    steps = np.abs(np.diff(p.track_d)) if len(p.track_d) > 1 else np.zeros(1)
    k = int(np.argmax(steps))
    dq = np.abs(np.diff(p.q, axis=0)) if len(p.q) > 1 else np.zeros((1, 6))
    return {
        "weldgen": {"version": __version__, "backend": p.backend},
        "samples": p.weld.n_samples,
        "seam_length_mm": p.weld.length,
        "cases": {c: int(counts.get(c, 0)) for c in CASES},
        "case_stretches_s_mm": {
            c: _ranges(case_arr == i, p.weld.s) for i, c in enumerate(CASES) if counts.get(c)
        },
        "margins": {
            "min_rho_mm": float(p.rho.min()),
            "delta1_mm": cell.constraints.delta1,
            "max_abs_cos_q5": float(np.abs(p.cos_q5).max()),
            "delta5": cell.constraints.delta5,
            "max_H_mm": float(p.H.max()),
            "reach_mm": cell.robot.reach,
            "track_range_used_mm": [float(p.track_d.min()), float(p.track_d.max())],
            "track_limits_mm": [float(v) for v in cell.track.limits],
        },
        "constraints": {
            "wrist_infeasible_samples": int(p.track.wrist_infeasible.sum()),
            "shoulder_infeasible_samples": int(p.track.shoulder_infeasible.sum()),
            "wrist_side_kept_for_continuity_samples": int(p.track.wrist_continuity.sum()),
        },
        "motion": {
            "max_track_step_mm": float(steps[k]),
            "max_track_step_at_s_mm": float(p.weld.s[k]) if len(p.weld.s) else 0.0,
            "max_joint_step_rad": [float(v) for v in dq.max(axis=0)],
            "joint_range_rad": [float(v) for v in np.ptp(p.q, axis=0)],
            "table_range_rad": [float(v) for v in np.ptp(p.weld.table_q_unwrapped, axis=0)],
        },
        "unreachable_samples": int((~p.reachable).sum()),
        "closure": closure_errors(cell, p),
        "welded_side": side.to_json_dict(),
        "warnings": [w.to_json_dict() for w in warnings],
        "redundancy": report_section(p.redundancy, p.weld.s, p.track_d, p.track.case)
        if p.redundancy is not None
        else None,
        "choices": p.choices,
        "limits": _limits(cell, p),
        "speed": p.weld_speed.to_json_dict() if p.weld_speed is not None else None,
        "clearance": clearance_report(p),
        "time_s": {k: round(v, 6) for k, v in timings.items()},
    }
