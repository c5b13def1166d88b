"""The paper's per-sample algorithm (Steps 1-8) over a whole seam: :func:`plan`.

Public names: :class:`Plan`, :func:`plan`. Step 1 is
:mod:`weldgen.planning.weld_trajectory`, Steps 2-6 :mod:`weldgen.planning.track`, Step 7
the closed-form IK on the track (kernel ``arm_ik_on_track`` for the WV15, ``opw_ik_on_track``
for any other arm of the class: :mod:`weldgen.planning.kinematics`; eqs. 17-24). The steps and
the branch rules are in docs/architecture.md, "The plan, step by step", and
docs/conventions.md, "Arm".
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..cell import Cell, Track
from ..clearance.bodies import cell_bodies
from ..clearance.check import Clearance, check_clearance
from ..clearance.frames import body_frames
from ..clearance.screen import screen_clearance
from ..clearance.shapes import Bodies
from ..errors import (
    CollisionError,
    GeometryError,
    JointLimitError,
    UnreachableError,
    WeldSpeedError,
)
from ..geometry.angles import TURN, place_turns, unwrap, wrapped_step
from ..geometry.arrays import FloatArray
from ..geometry.masks import runs
from ..kernels import library
from .arm import BRANCH_LABELS, STATUS_UNREACHED, STATUS_WRIST_SINGULAR
from .choices import Candidate, choices_report, evaluate, select
from .clearance_track import TrackMoves, clear_bounds, too_close_runs
from .kinematics import ArmKinematics, arm_kinematics, ik_pair_on_track
from .smooth import Smoothing, smooth_track
from .table import TableStart
from .track import CASES, Q5, TrackResolution, resolve_track
from .weld_speed import WeldSpeed, axis_columns, weld_speed, with_speed_that_works
from .weld_trajectory import WeldTrajectory, weld_trajectory

__all__ = ["Plan", "plan"]

PAIR = 0  # (shoulder, elbow) = (+, +): the pair arm_ik_on_track computes
PAIR_LABELS = ("++", "+-", "-+", "--")  # the (shoulder, elbow) pairs, kernel order
_REACH_TOL = 1e-9  # mm
_SPEED_ROUNDS = 6  # plans that verify the weld speed a WeldSpeedError proposes (smooth)
_SPEED_STEP = 0.999  # each further round lowers it by at least this factor
_CLEAR_ROUNDS = 3  # re-plans of the track that try to clear the bodies (smooth)


@dataclass(frozen=True, eq=False)
class Plan:
    """Every axis's motion for a seam (N samples; mm, rad, s).

    Attributes
    ----------
    weld : WeldTrajectory
        Step 1 (seam, table, psi, torch).
    track : TrackResolution
        Steps 2-6 (track position and case per sample).
    track_d : (N,) track position, mm.
    q : (N, 6) arm joints, rad, continuous along the seam.
    wrist : (N,) int8, the wrist branch followed: 0 ``+``, 1 ``-``.
    H, rho, cos_q5 : (N,) singularity measures of the final pose (eqs. 18, 23, 48).
    reachable : (N,) bool.
    redundancy : what the redundancy method did (:mod:`weldgen.planning.smooth`).
    timings : seconds per stage.
    track_model : the cell's track (for :attr:`O_T_B`).
    arm : the arm's kernels (:mod:`weldgen.planning.kinematics`), e.g. for ``arm.fk(q)``.
    weld_speed : the weld speed along the seam and the samples' times
        (:mod:`weldgen.planning.weld_speed`); None only for a plan made without that stage.
    t : (N,) the samples' times, s: ``weld_speed.t``, which is ``weld.t`` (``s / speed``)
        unless the weld speed was reduced.
    pair : the (shoulder, elbow) pair followed, 0..3 for ``++ +- -+ --``.
    choices : report.json's ``choices`` (what was chosen, why, and the alternatives).
    clearance : the distance between every pair of bodies per sample
        (:class:`~weldgen.clearance.check.Clearance`); None for a plan made without it.
    track_moves : where the track was moved for clearance
        (:class:`~weldgen.planning.clearance_track.TrackMoves`), or None.
    clearance_bodies : the bodies checked (:class:`~weldgen.clearance.shapes.Bodies`), or
        None.

    ``branch`` (labels) and ``O_T_B`` are computed on first use.
    """

    weld: WeldTrajectory
    track: TrackResolution
    track_d: FloatArray
    q: FloatArray
    wrist: NDArray[np.int8]
    H: FloatArray
    rho: FloatArray
    cos_q5: FloatArray
    reachable: NDArray[np.bool_]
    backend: str
    track_model: Track
    arm: ArmKinematics
    redundancy: Smoothing | None = None
    timings: dict[str, float] = field(default_factory=dict)
    pair: int = PAIR
    choices: dict[str, Any] = field(default_factory=dict)
    weld_speed: WeldSpeed | None = None
    clearance: Clearance | None = None
    track_moves: TrackMoves | None = None
    clearance_bodies: Bodies | None = None

    @property
    def t(self) -> FloatArray:
        """(N,) times of the samples, s (the weld speed's; ``weld.t`` at constant speed)."""
        return self.weld.t if self.weld_speed is None else self.weld_speed.t

    @property
    def case(self) -> list[str]:
        return [CASES[c] for c in self.track.case]

    @cached_property
    def branch(self) -> list[str]:
        """(N,) labels like ``"+-+"`` (shoulder, elbow, wrist)."""
        labels = np.array(BRANCH_LABELS[2 * self.pair : 2 * self.pair + 2])
        return labels[self.wrist].tolist()

    @cached_property
    def O_T_B(self) -> FloatArray:
        """(N, 4, 4) arm base frame in the world, ``O_T_B(d)``, mm (docs/conventions.md)."""
        return self.track_model.base_pose(self.track_d)


def _wrist_continuity(
    q_pair: FloatArray, wrist_singular: NDArray[np.bool_], first: int | None = None
) -> NDArray[np.int8]:
    """Wrist branch index (0 = ``+``, 1 = ``-``) per sample, the one nearer the previous.

    ``q_pair`` (N, 2, 6): the ``+`` and ``-`` wrist branches, rad; ``wrist_singular``
    (N,); ``first``: the branch of the first sample (default: the smaller ``|q4|``). The
    rule is in docs/architecture.md, "The plan, step by step" (Step 7).
    """
    plus, minus = q_pair[:, 0, 3:], q_pair[:, 1, 3:]
    n = len(plus)
    if n == 0:
        return np.zeros(0, dtype=np.int8)
    flips = np.empty(n, dtype=np.int8)
    flips[0] = abs(minus[0, 0]) < abs(plus[0, 0]) if first is None else first
    step = np.abs(wrapped_step(np.diff(plus, axis=0)))
    q5 = plus[:, 1]
    same = step[:, 0] + step[:, 1] + step[:, 2]
    other = (np.pi - step[:, 0]) + np.abs(wrapped_step(q5[1:] + q5[:-1])) + (np.pi - step[:, 2])
    flips[1:] = other < same
    chosen = np.bitwise_xor.accumulate(flips)
    near = np.flatnonzero(wrist_singular[1:] | wrist_singular[:-1]) + 1
    if near.size == 0:
        return chosen
    toggles = np.zeros(n, dtype=np.int8)
    fix = 0  # the correction of ``chosen`` from the last corrected sample on
    for i in near.tolist():
        before = int(chosen[i - 1]) ^ fix
        prev = q_pair[i - 1, before, 3:]
        cost = np.abs(wrapped_step(q_pair[i, :, 3:] - prev)).sum(axis=-1)
        now = before if cost[before] <= cost[1 - before] else 1 - before
        if now != int(chosen[i]) ^ fix:
            toggles[i] = 1
            fix ^= 1
    return chosen ^ np.bitwise_xor.accumulate(toggles)


def _diagnose_reach(
    arm: ArmKinematics, weld: WeldTrajectory, res: TrackResolution, H: FloatArray
) -> None:
    reach = arm.reach
    never = res.H_min > reach + _REACH_TOL
    limited = (~never) & (reach + _REACH_TOL < H)
    parts = []
    for mask, why, deficit in (
        (never, "no track position reaches them", res.H_min - reach),
        (limited, "the track limits keep the arm out of reach", H - reach),
    ):
        for a, end in runs(mask):
            b = end - 1
            worst = float(deficit[a:end].max())
            parts.append(
                f"samples {a}-{b} (s = {weld.s[a]:.1f}..{weld.s[b]:.1f} mm): {why}; "
                f"short by up to {worst:.3f} mm beyond {arm.reach_name} = {reach:g} mm"
            )
    if parts:
        raise UnreachableError("weld points out of reach: " + "; ".join(parts[:5]))


@dataclass(frozen=True, eq=False)
class _PairSolution:
    """Steps 2-7 of one (shoulder, elbow) pair on one Step 1: the track and both wrist
    branches of the IK there (``q2`` (N, 2, 6), ``status`` (N, 2), ``H``, ``rho`` (N,))."""

    track: TrackResolution
    q2: FloatArray
    status: NDArray[np.int32]
    H: FloatArray
    rho: FloatArray
    redundancy: Smoothing | None = None


def _pair_solutions(
    cell: Cell,
    weld: WeldTrajectory,
    arm: ArmKinematics,
    pairs: tuple[int, ...],
    *,
    screen: bool,
    bounds: tuple[FloatArray, FloatArray] | None = None,
) -> tuple[dict[int, _PairSolution | str], float, float]:
    """Steps 2-7 of every pair in ``pairs`` on ``weld`` (docs/conventions.md, "Branches and
    turns", the cost): ``++`` by the paper's steps as before; another pair reuses the track
    of Steps 2-5 where its wrist constraint does not act anywhere, and otherwise runs Steps
    2-6 with its own ``cos q5``. With ``screen``, a pair with an unreachable sample where its
    wrist constraint does not move the track is not solved further (a reason string).
    ``bounds``: further track bounds for the smooth method (the clearance's). Returns the
    solutions and the seconds spent in the IK and in the redundancy method
    (:func:`~weldgen.planning.smooth.smooth_track`)."""
    O_T_6 = weld.O_T_flange
    P_w = np.ascontiguousarray(O_T_6[:, :3, 3])
    a_w = np.ascontiguousarray(O_T_6[:, :3, 2])
    origin = np.asarray(cell.track.origin, dtype=float)
    on_track = (origin[:3, :3], origin[:3, 3], cell.track.axis)
    ik: dict[str, Any] = {"seconds": 0.0}
    smoothing = 0.0

    def measures_at(d: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Step 7 at the Stage 2 track positions; its rho and cos q5 serve Steps 3-6."""
        t_ik = time.perf_counter()
        out = arm.ik_on_track(O_T_6, d, *on_track)
        ik.update(d=d, out=out, seconds=time.perf_counter() - t_ik)
        return out.rho, arm.cos_q5(out.q[:, 0])

    out: dict[int, _PairSolution | str] = {}
    pre: TrackResolution | None = None
    for pair in pairs:
        if pair == PAIR:
            paper = resolve_track(cell, P_w, a_w, arm, pair=PAIR, measures_at=measures_at)
            t = time.perf_counter()
            res, redundancy = smooth_track(
                cell, P_w, a_w, arm, paper, weld.t, pair=PAIR, bounds=bounds
            )
            smoothing += time.perf_counter() - t
            t = time.perf_counter()
            sol = ik["out"]
            moved = np.flatnonzero(res.d != ik["d"])  # Steps 3-6 moved the track: again there
            if moved.size:
                again = arm.ik_on_track(O_T_6[moved], res.d[moved], *on_track)
                for whole, part in zip(sol, again, strict=True):
                    whole[moved] = part
            ik["seconds"] += time.perf_counter() - t
            out[pair] = _PairSolution(res, sol.q, sol.status, sol.H, sol.rho, redundancy)
            acted = (paper.case == Q5).any() or paper.wrist_infeasible.any()
            pre = paper if not acted else pre
            continue
        if pre is None:  # Steps 2-5 alone: the same for every pair
            free = dataclasses.replace(
                cell, constraints=dataclasses.replace(cell.constraints, theta5=False)
            )
            pre = resolve_track(free, P_w, a_w, arm, pair=PAIR)
        c5 = arm.track_eval(P_w, a_w, pre.d, *on_track)[2][:, pair]
        acts = cell.constraints.theta5 and bool((np.abs(c5) > cell.constraints.delta5).any())
        t = time.perf_counter()
        if acts and screen:
            _q, status, _H, _rho = ik_pair_on_track(arm, cell.track, O_T_6, pre.d, pair)
            kept = np.abs(c5) <= cell.constraints.delta5
            lost = np.flatnonzero(kept & ((status[:, 0] & STATUS_UNREACHED) != 0))
            if lost.size:
                ik["seconds"] += time.perf_counter() - t
                out[pair] = (
                    f"out of reach at {lost.size} samples where the wrist constraint does not "
                    f"move the track (first s = {weld.s[lost[0]]:.1f} mm)"
                )
                continue
        paper = resolve_track(cell, P_w, a_w, arm, pair=pair) if acts else pre
        t = time.perf_counter()
        res, redundancy = smooth_track(cell, P_w, a_w, arm, paper, weld.t, pair=pair, bounds=bounds)
        smoothing += time.perf_counter() - t
        t = time.perf_counter()
        q2, status, H, rho = ik_pair_on_track(arm, cell.track, O_T_6, res.d, pair)
        ik["seconds"] += time.perf_counter() - t
        out[pair] = _PairSolution(res, q2, status, H, rho, redundancy)
    return out, float(ik["seconds"]), smoothing


def _free_wrist(arm: ArmKinematics, q: FloatArray, singular: NDArray[np.bool_]) -> FloatArray:
    """``q`` (N, 6) with ``q4`` at wrist-singular samples (only ``q4 + q6`` or ``q4 - q6``
    determined) taken from the nearest regular sample before the stretch (after it, for a
    stretch that starts the seam), and ``q6`` changed to keep the pose (of the two signs,
    the one whose forward kinematics is the kernel's pose)."""
    if not singular.any() or singular.all():
        return q
    q = q.copy()
    n = len(q)
    for a, b in runs(singular):
        ref = q[a - 1, 3] if a > 0 else q[b, 3]
        idx = np.arange(a, b)
        target = arm.fk(q[idx])
        delta = wrapped_step(q[idx, 3] - ref)
        best = None
        for sign in (1.0, -1.0):
            trial = q[idx].copy()
            trial[:, 3] = ref
            trial[:, 5] += sign * delta
            err = float(np.abs(arm.fk(trial) - target).max())
            if best is None or err < best[0]:
                best = (err, trial)
        assert best is not None
        q[idx] = best[1]
        if b == n and a == 0:
            break
    return q


def _arm_candidate(
    cand: Candidate,
    cell: Cell,
    weld: WeldTrajectory,
    sol: _PairSolution,
    arm: ArmKinematics,
    first: int,
) -> Candidate:
    """Step 7's wrist branches and turns for one candidate, measured (:mod:`.choices`)."""
    n = len(sol.q2)
    singular = (sol.status[:, 1] & STATUS_WRIST_SINGULAR) != 0
    wrist = _wrist_continuity(sol.q2, singular, first)
    idx = np.arange(n)
    chosen_singular = (sol.status[idx, wrist] & STATUS_WRIST_SINGULAR) != 0
    q = unwrap(_free_wrist(arm, sol.q2[idx, wrist], chosen_singular))
    home = cell.robot.home
    axes = []
    for j in range(6):
        lo, hi = (float(v) for v in cell.robot.joint_limits[j])
        k, _fits = place_turns(q[:, j], lo, hi, None if home is None else float(home[j]))
        if k:
            q[:, j] += k * TURN
        cand.turns[f"q{j + 1}"] = int(k)
        axes.append((f"q{j + 1}", q[:, j], lo, hi, float(np.degrees(1.0))))
    for j in cell.table.free_joints:
        lo, hi = (float(v) for v in cell.table.joint_limits[j - 1])
        path = weld.table_q_unwrapped[:, j - 1]
        axes.append((f"tbl_q{j}", path, lo, hi, float(np.degrees(1.0))))
        if weld.table_turns:
            cand.turns[f"tbl_q{j}"] = int(weld.table_turns[j - 1])
    lo, hi = (float(v) for v in cell.track.limits)
    axes.append(("track_d", sol.track.d, lo, hi, 1.0))
    reachable = (sol.status[:, 0] & STATUS_UNREACHED) == 0
    evaluate(
        cand, axes, reachable=reachable, s=weld.s, rho=sol.rho, cos_q5=arm.cos_q5(q),
        delta1=float(cell.constraints.delta1), delta5=float(cell.constraints.delta5),
        reach=arm.reach,
    )  # fmt: skip
    if home is not None and n:
        cand.home_distance = float(np.sqrt(np.sum((q[0] - home) ** 2)))
    cand.data = (weld, sol, q, wrist, reachable)
    return cand


def _table_options(
    cell: Cell, backend: str | None, weld: WeldTrajectory | None
) -> list[tuple[str, WeldTrajectory | str]]:
    """Step 1 for every table branch to consider: ``(label, weld or why not)``; label
    ``"+"``/``"-"``, or ``""`` when the table takes no branch. One Step 1 when it is given,
    when ``[table] branch`` or ``home_deg`` fixes it, or when no sample takes a branch."""

    def label(w: WeldTrajectory) -> str:
        return "+-"[w.table_start_branch] if w.table_start_branch >= 0 else ""

    if weld is not None:
        return [(label(weld), weld)]
    first = weld_trajectory(cell, backend=backend)
    table = cell.table
    if table.branch != "auto" or table.home is not None or first.table_start_branch < 0:
        return [(label(first), first)]
    other_branch = 1 - first.table_start_branch
    try:
        other: WeldTrajectory | str = weld_trajectory(
            cell, backend=backend, table_start=TableStart(other_branch)
        )
    except GeometryError as exc:
        other = f"Step 1 fails: {exc}"
    options = [(label(first), first), ("+-"[other_branch], other)]
    return sorted(options, key=lambda o: o[0])


def _raise_if_not_allowed(
    chosen: Candidate,
    cands: list[Candidate],
    arm: ArmKinematics,
    *,
    auto: bool,
    allow_unreachable: bool,
    allow_outside_limits: bool,
) -> None:
    """The chosen candidate's reach or limit error, unless the user allowed it."""
    weld, sol, _q, _wrist, reachable = chosen.data
    others = [c for c in cands if c is not chosen]
    tail = ""
    if auto and others:
        tail = f" (branch {chosen.label}; no other of the {len(cands)} candidates is feasible)"
    if chosen.unreachable and not allow_unreachable:
        try:
            _diagnose_reach(arm, weld, sol.track, sol.H)
        except UnreachableError as exc:
            raise UnreachableError(str(exc) + tail) from None
        bad = np.flatnonzero(~reachable)
        raise UnreachableError(
            f"weld points out of reach: {bad.size} samples on arm branch {chosen.arm} "
            f"(s = {weld.s[bad[0]]:.1f}..{weld.s[bad[-1]]:.1f} mm){tail}"
        )
    if chosen.outside and not allow_outside_limits:
        parts = []
        for o in chosen.outside[:3]:
            section = "[track] limits" if o["axis"] == "track_d" else (
                "[table] joint_limits_deg" if o["axis"].startswith("tbl_") else
                "[robot] joint_limits_deg"
            )  # fmt: skip
            unit = "mm" if o["axis"] == "track_d" else "deg"
            parts.append(
                f"{o['axis']} needs [{o['needed'][0]:.1f}, {o['needed'][1]:.1f}] {unit} "
                f"along the seam and leaves the limits [{o['limits'][0]:g}, "
                f"{o['limits'][1]:g}] {unit} ({section}) at samples {o['samples'][0]}-"
                f"{o['samples'][1]} (s = {o['s_mm'][0]:.1f}..{o['s_mm'][1]:.1f} mm) at every "
                "whole number of turns"
            )
        raise JointLimitError(
            f"joint limits: on {chosen.label}, "
            + "; ".join(parts)
            + tail
            + "; widen the limits, choose another [robot] branch, move the part or the "
            "table, or plan anyway with --allow-outside-limits"
        )


def plan(
    cell: Cell,
    *,
    backend: str | None = None,
    allow_unreachable: bool = False,
    allow_outside_limits: bool = False,
    progress: Callable[[str], None] | None = None,
    weld: WeldTrajectory | None = None,
    arm_branch: str | None = None,
    allow_over_limits: bool = False,
    clearance: bool = True,
    allow_collisions: bool = False,
) -> Plan:
    """Run Steps 1-8 for every sample of ``cell``'s seam, on the branches the cell asks for
    or, with ``"auto"``, on the best feasible ones (docs/conventions.md, "Branches and
    turns").

    Parameters
    ----------
    cell
        A validated cell.
    backend
        ``"c"``, ``"numpy"`` or None (the default backend).
    allow_unreachable
        Plan anyway when some weld points are out of reach (``Plan.reachable`` False there).
    allow_outside_limits
        Plan anyway when a joint fits its position limits at no whole number of turns.
    progress
        Called with a one-line message at the start of each step.
    weld
        A Step 1 result of the same cell to reuse (constraint settings do not change it);
        it fixes the table's branch.
    arm_branch
        Overrides ``[robot] branch`` (``"auto"`` or three signs).
    allow_over_limits
        Do not stop where an axis cannot follow the weld speed within its speed and
        acceleration limits (``Plan.weld_speed.over_limits`` names it).
    clearance
        Check the clearance between the cell's bodies along the plan
        (:mod:`weldgen.clearance`) and, with the smooth method, move the track within its
        corridor where they come too close.
    allow_collisions
        Do not stop where bodies stay closer than ``[constraints] clearance``
        (``Plan.clearance`` shows where).

    Returns
    -------
    Plan

    Raises
    ------
    weldgen.errors.GeometryError
        From Step 1 (seam off the surface, table cannot make it down-hand, ...).
    UnreachableError
        Some weld points cannot be reached from any track position within the
        limits (unless ``allow_unreachable``): the message names the samples and
        the reach deficit in mm.
    JointLimitError
        A joint leaves its position limits at every whole number of turns, on the asked
        branch or on every candidate (unless ``allow_outside_limits``).
    weldgen.errors.WeldSpeedError
        An axis cannot follow the weld speed within its limits (without ``[process]
        speed_min``, or even at it), unless ``allow_over_limits``: the message names the axis,
        the samples, what is needed and allowed, and the speed that would work.
    CollisionError
        Two bodies stay closer than ``[constraints] clearance`` (unless
        ``allow_collisions``): the message names them, the samples and the depth.
    """
    say = progress or (lambda _msg: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if weld is None:
        say("step 1: seam, table and torch")
    options = _table_options(cell, backend, weld)
    timings["step1_seam_table_torch"] = time.perf_counter() - t0
    lib = library(backend)
    arm = arm_kinematics(cell.robot, lib)
    branch = arm_branch or cell.robot.branch
    auto = branch == "auto"
    # The track's H is the shoulder +'s: the same for both shoulders where a1 = 0 (docs/
    # conventions.md, "Branches and turns"); with a shoulder offset, auto keeps to it.
    shoulders = 2 if abs(float(arm.opw[0])) <= 1e-9 else 1
    pairs = tuple(range(2 * shoulders)) if auto else (PAIR_LABELS.index(branch[:2]),)
    starts = (0, 1) if auto else ("+-".index(branch[2]),)

    t = time.perf_counter()
    ik_seconds = smooth_seconds = 0.0
    cands: list[Candidate] = []
    for ti, (tlabel, w) in enumerate(options):
        if isinstance(w, str):
            for p in pairs:
                for first in starts:
                    c = Candidate(tlabel, PAIR_LABELS[p] + "+-"[first], (ti, p, first))
                    c.skipped = w
                    cands.append(c)
            continue
        say(f"steps 2-7: track and arm for {w.n_samples} samples"
            + (f", table branch {tlabel}" if len(options) > 1 else ""))  # fmt: skip
        sols, seconds, smoothing = _pair_solutions(cell, w, arm, pairs, screen=auto)
        ik_seconds += seconds
        smooth_seconds += smoothing
        for p in pairs:
            sol = sols[p]
            # ties go to the wrist start of the smaller |q4| (the rule of the plan before
            # these choices, independent of the wrist's sign convention)
            legacy = 0
            if not isinstance(sol, str) and len(sol.q2):
                legacy = int(_wrist_continuity(sol.q2[:1], np.zeros(1, dtype=bool))[0])
            for first in starts:
                c = Candidate(tlabel, PAIR_LABELS[p] + "+-"[first], (ti, p, int(first != legacy)))
                if isinstance(sol, str):
                    c.skipped = sol
                else:
                    _arm_candidate(c, cell, w, sol, arm, first)
                cands.append(c)
    timings["steps2_6_track"] = time.perf_counter() - t - ik_seconds - smooth_seconds
    timings["redundancy"] = smooth_seconds
    t = time.perf_counter()
    chosen, rule = select(cands, home=cell.robot.home is not None)
    _raise_if_not_allowed(
        chosen, cands, arm, auto=auto, allow_unreachable=allow_unreachable,
        allow_outside_limits=allow_outside_limits,
    )  # fmt: skip
    requested = {
        "robot.branch": branch,
        "robot.home": None if cell.robot.home is None else [float(v) for v in cell.robot.home],
        "table.branch": cell.table.branch,
        "table.home": None if cell.table.home is None else [float(v) for v in cell.table.home],
    }
    timings["step7_ik"] = time.perf_counter() - t + ik_seconds

    def plan_of(c: Candidate, why: str) -> Plan:
        w, sol, q, wrist, reachable = c.data
        return Plan(
            weld=w, track=sol.track, track_d=sol.track.d, q=q, wrist=wrist, H=sol.H,
            rho=sol.rho, cos_q5=arm.cos_q5(q), reachable=reachable, backend=lib.backend,
            track_model=cell.track, arm=arm, redundancy=sol.redundancy, timings=timings,
            pair=PAIR_LABELS.index(c.arm[:2]), choices=choices_report(c, cands, why, requested),
        )  # fmt: skip

    result = plan_of(chosen, rule)
    if clearance:
        bodies = cell_bodies(cell)
        result = _with_clearance(cell, bodies, result, chosen, say)
        if auto and result.clearance is not None and result.clearance.too_close.any():
            result = _clearing_candidate(cell, bodies, result, chosen, cands, plan_of, say)
        too_close = result.clearance is not None and result.clearance.too_close.any()
        if too_close and not allow_collisions:
            assert result.clearance is not None
            raise _collision_error(result.clearance, result.weld.s, result.track_moves)
    try:
        return _with_weld_speed(cell, result, allow_over_limits)
    except WeldSpeedError as err:
        if cell.redundancy.method != "smooth" or cell.process.speed_min is not None:
            raise
        raise _verified_speed(
            cell,
            err,
            backend=backend,
            allow_unreachable=allow_unreachable,
            allow_outside_limits=allow_outside_limits,
            arm_branch=result.choices["chosen"]["arm_branch"],
            clearance=clearance,
            allow_collisions=True,
        ) from None


def _verified_speed(cell: Cell, err: WeldSpeedError, **options: Any) -> WeldSpeedError:
    """``err`` with a weld speed that works on the plan made at that speed: the smooth
    track's profile depends on the weld speed (its bounds are per second), so the speed
    found on the plan at ``[process] speed`` is re-planned, and lowered to what that plan
    allows, until every axis is within its limits (at most ``_SPEED_ROUNDS`` plans)."""
    works = err.speed_that_works
    for _ in range(_SPEED_ROUNDS):
        process = dataclasses.replace(cell.process, speed=works)
        trial = plan(dataclasses.replace(cell, process=process), allow_over_limits=True, **options)
        speed = trial.weld_speed
        if speed is None or not speed.over_limits:
            break
        works = min(speed.max_constant_speed, works * _SPEED_STEP)
    return with_speed_that_works(err, works)


def _with_weld_speed(cell: Cell, p: Plan, allow_over_limits: bool) -> Plan:
    """The last stage, on the plan's final joint values: the weld speed against every
    axis's limits and the samples' times (:mod:`weldgen.planning.weld_speed`)."""
    t = time.perf_counter()
    columns = axis_columns(p.weld.table_q_unwrapped, p.track_d, p.q)
    speed = weld_speed(cell, p.weld.s, p.weld.t, columns, allow_over_limits=allow_over_limits)
    p.timings["weld_speed"] = time.perf_counter() - t
    return dataclasses.replace(p, weld_speed=speed)


def _with_clearance(
    cell: Cell, bodies: Bodies, p: Plan, chosen: Candidate, say: Callable[[str], None]
) -> Plan:
    """The clearance stage (docs/clearance.md): every pair's distance along ``p``; with the
    smooth method, where a pair on the track is too close, the track re-planned within
    the positions that clear it (:func:`~weldgen.planning.clearance_track.clear_bounds`,
    at most ``_CLEAR_ROUNDS`` times, each kept only if it leaves fewer samples too close
    and the plan feasible). The caller decides what a plan still too close means."""
    t = time.perf_counter()
    clr = check_clearance(bodies, body_frames(cell, p.weld.table_q, p.track_d, p.q))
    moves = TrackMoves()
    smooth = cell.redundancy.method == "smooth" and p.redundancy is not None
    lower, upper = np.full(len(p.track_d), -np.inf), np.full(len(p.track_d), np.inf)
    for _ in range(_CLEAR_ROUNDS if smooth and clr.too_close.any() else 0):
        say(f"clearance: moving the track at {int(clr.too_close.sum())} samples")
        assert p.redundancy is not None
        lo, hi, unfixable = clear_bounds(
            cell, bodies, clr, arm=p.arm, O_T_6=p.weld.O_T_flange, table_q=p.weld.table_q,
            track=p.track, d_paper=p.redundancy.d_paper, d=p.track_d, pair=p.pair,
            wrist=p.wrist,
        )  # fmt: skip
        moves.unfixable = unfixable
        new = np.isfinite(lo)
        if not new.any():
            break
        lower, upper = np.where(new, lo, lower), np.where(new, hi, upper)
        trial = _replanned_track(cell, p, chosen, (lower, upper))
        if trial is None:
            break
        trial_clr = check_clearance(
            bodies, body_frames(cell, trial.weld.table_q, trial.track_d, trial.q)
        )
        if trial_clr.too_close.sum() >= clr.too_close.sum():
            break
        p, clr = trial, trial_clr
        moves.rounds += 1
        bounded = np.flatnonzero(np.isfinite(lower))
        moves.samples, moves.lower, moves.upper = bounded, lower[bounded], upper[bounded]
        if not clr.too_close.any():
            break
    p.timings["clearance"] = p.timings.get("clearance", 0.0) + time.perf_counter() - t
    moves.tried = smooth
    return dataclasses.replace(p, clearance=clr, track_moves=moves, clearance_bodies=bodies)


def _clearing_candidate(
    cell: Cell,
    bodies: Bodies,
    p: Plan,
    chosen: Candidate,
    cands: list[Candidate],
    plan_of: Callable[[Candidate, str], Plan],
    say: Callable[[str], None],
) -> Plan:
    """With ``branch = "auto"``: where the chosen candidate's bodies stay too close, the
    next feasible candidate (in the order of :func:`~weldgen.planning.choices.select`)
    whose bodies clear, each screened first (:func:`~weldgen.clearance.screen.
    screen_clearance`); ``p`` itself if none does (docs/clearance.md, "The check in a
    plan")."""
    why = (
        "the first feasible candidate, in the order of the margins, whose bodies clear: "
        f"{chosen.label} comes closer than [constraints] clearance"
    )
    band = float(bodies.margin) + 1.0
    pool = [c for c in cands if c is not chosen and c.skipped is None and c.feasible]
    while pool:
        c, _rule = select(pool, home=cell.robot.home is not None)
        pool.remove(c)
        candidate = plan_of(c, why)
        screen = screen_clearance(
            cell, bodies, candidate.weld.table_q, candidate.track_d, candidate.q, band=band
        )
        if screen.too_close.any():
            continue
        say(f"clearance: trying {c.label}")
        trial = _with_clearance(cell, bodies, candidate, c, say)
        assert trial.clearance is not None
        if not trial.clearance.too_close.any():
            return trial
    return p


def _replanned_track(
    cell: Cell, p: Plan, chosen: Candidate, bounds: tuple[FloatArray, FloatArray]
) -> Plan | None:
    """``p`` with Steps 2-7 again on its branches, the track held within ``bounds``; None
    where that plan is not feasible (out of reach or of the position limits)."""
    sols, _, _ = _pair_solutions(cell, p.weld, p.arm, (p.pair,), screen=False, bounds=bounds)
    sol = sols[p.pair]
    if isinstance(sol, str):
        return None
    c = _arm_candidate(
        Candidate(chosen.table, chosen.arm, chosen.order), cell, p.weld, sol, p.arm,
        "+-".index(chosen.arm[2]),
    )  # fmt: skip
    if not c.feasible:
        return None
    _w, sol, q, wrist, reachable = c.data
    return dataclasses.replace(
        p, track=sol.track, track_d=sol.track.d, q=q, wrist=wrist, H=sol.H, rho=sol.rho,
        cos_q5=p.arm.cos_q5(q), reachable=reachable, redundancy=sol.redundancy,
    )  # fmt: skip


def _collision_error(clr: Clearance, s: FloatArray, moves: TrackMoves | None) -> CollisionError:
    """The error of the deepest stretch too close, naming the others' count."""
    found = too_close_runs(clr, s)
    worst = found[0]
    a, b = worst["pair"]
    dist = worst["min_distance"]
    what = (
        f"{a} and {b} collide: penetration {-dist:.1f} mm" if dist < 0 else
        f"{a} and {b} come within {dist:.1f} mm, less than [constraints] clearance = "
        f"{clr.margin:g} mm"
    )  # fmt: skip
    where = (
        f" at samples {worst['first']}-{worst['last']} (s = {worst['s'][0]:.1f}.."
        f"{worst['s'][1]:.1f} mm), deepest at sample {worst['sample']}"
    )
    more = ""
    if len(found) > 1:
        others = sorted({" and ".join(r["pair"]) for r in found[1:]})
        more = f"; and {len(found) - 1} more stretches ({', '.join(others[:4])})"
    tried = (
        "; moving the track within its corridor does not clear it"
        if moves is not None and moves.tried
        else ""
    )
    return CollisionError(
        f"clearance: {what}{where}{more}{tried}; move the part or the table, change the "
        "torch angles or [torch] radius, or plan anyway with --allow-collisions",
        pair=(a, b), samples=(worst["first"], worst["last"]),
        s_range=(worst["s"][0], worst["s"][1]), distance=dist, sample=worst["sample"],
        margin=clr.margin,
    )  # fmt: skip
