"""The paper's per-sample algorithm (Steps 1-8) over a whole seam: ``plan(cell)``.

Step 1 (:func:`weldgen.weld_trajectory.weld_trajectory`): weld point, down-hand
table, torch pose. Then the flange pose ``O_T_6 = O_T_tool tool^-1``; the WV15's
wrist centre is the flange origin. Steps 2-6 (:func:`weldgen.track.resolve_track`):
the track. Step 7: ``B_T_6 = O_T_B(d)^-1 O_T_6`` and the closed-form IK, all eight
branches at once, of which one is followed along the seam:

* shoulder and elbow: ``+`` and ``+`` (the arm faces its wrist centre; at
  ``H = C`` theta3 = 30 deg, the paper's good manoeuvrability posture);
* wrist: the branch continuing the previous sample (the two wrist branches are
  ``(q4, q5, q6)`` and ``(q4 + pi, -q5, q6 + pi)``; the one nearer the previous
  sample's angles is kept), starting with the smaller ``|q4|``.

Joint angles are returned continuous along the seam (unwrapped), starting in
``(-pi, pi]``. Every stage is vectorised over the samples; only the wrist
constraint's root finding runs per sample, on the samples where it is active.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .angles import unwrap, wrapped_step
from .arm import BRANCH_LABELS
from .cell import ARM_MODELS, Cell
from .cell._messages import cell_error, show
from .errors import WeldgenError
from .kernels import library
from .track import CASES, TrackResolution, resolve_track
from .weld_trajectory import WeldTrajectory, weld_trajectory

__all__ = ["Plan", "UnreachableError", "check_arm", "plan"]

FloatArray = NDArray[np.float64]
PAIR = 0  # (shoulder, elbow) = (+, +): the pair arm_ik_on_track computes
_REACH_TOL = 1e-9  # mm


class UnreachableError(WeldgenError):
    """No track position within the limits reaches some weld points."""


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
    branch : (N,) labels like ``"+-+"`` (shoulder, elbow, wrist).
    H, rho, cos_q5 : (N,) singularity measures of the final pose (eqs. 18, 23, 48).
    O_T_B : (N, 4, 4) arm base frame in the world.
    reachable : (N,) bool.
    timings : seconds per stage.
    """

    weld: WeldTrajectory
    track: TrackResolution
    track_d: FloatArray
    q: FloatArray
    branch: list[str]
    H: FloatArray
    rho: FloatArray
    cos_q5: FloatArray
    O_T_B: FloatArray
    reachable: NDArray[np.bool_]
    backend: str
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def case(self) -> list[str]:
        return [CASES[c] for c in self.track.case]


def _inverse(T: FloatArray) -> FloatArray:
    R, p = T[..., :3, :3], T[..., :3, 3]
    out = np.zeros_like(T)
    out[..., :3, :3] = np.swapaxes(R, -1, -2)
    out[..., :3, 3] = -np.einsum("...ji,...j->...i", R, p)
    out[..., 3, 3] = 1.0
    return out


def _ranges(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    idx = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(int(a), int(b) - 1) for a, b in zip(idx[::2], idx[1::2], strict=True)]


def _wrist_continuity(q_pair: FloatArray) -> NDArray[np.int64]:
    """Wrist branch index (0 = ``+``, 1 = ``-``) per sample by parity of flips."""

    def dist(a: FloatArray, b: FloatArray) -> FloatArray:
        return np.abs(wrapped_step(a - b)).sum(axis=-1)

    plus, minus = q_pair[:, 0], q_pair[:, 1]
    same = dist(plus[1:], plus[:-1])
    flip = dist(plus[1:], minus[:-1])
    flips = (flip < same).astype(np.int64)
    first = int(abs(minus[0, 3]) < abs(plus[0, 3]))
    return (first + np.concatenate([[0], np.cumsum(flips)])) % 2


def _diagnose_reach(cell: Cell, weld: WeldTrajectory, res: TrackResolution, H: FloatArray) -> None:
    reach = cell.robot.reach
    never = res.H_min > reach + _REACH_TOL
    limited = (~never) & (reach + _REACH_TOL < H)
    parts = []
    for mask, why, deficit in (
        (never, "no track position reaches them", res.H_min - reach),
        (limited, "the track limits keep the arm out of reach", H - reach),
    ):
        for a, b in _ranges(mask):
            worst = float(deficit[a : b + 1].max())
            parts.append(
                f"samples {a}-{b} (s = {weld.s[a]:.1f}..{weld.s[b]:.1f} mm): {why}; "
                f"short by up to {worst:.3f} mm beyond a2 + d4 = {reach:g} mm"
            )
    if parts:
        raise UnreachableError("weld points out of reach: " + "; ".join(parts[:5]))


_DH_NAMES = ("alpha_deg", "a", "d", "offset_deg")
_ARM_TOL = 1e-9  # rad and mm


def check_arm(cell: Cell) -> None:
    """Refuse a ``[robot] dh`` other than the WV15's: the generated arm kernels (closed-form
    IK, FK, measures) are those of the built-in WV15 (Table 1) alone.

    Raises
    ------
    CellError
        Code ``unsupported-arm``, naming the first differing entry, e.g. ``[robot] dh[1][1]``.
    """
    wv15 = np.asarray(ARM_MODELS["wv15"], dtype=float)
    wv15[:, [0, 3]] = np.radians(wv15[:, [0, 3]])
    dh = np.asarray(cell.robot.dh, dtype=float)
    bad = np.argwhere(~(np.abs(dh - wv15) <= _ARM_TOL))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        to_file = np.degrees if j in (0, 3) else float
        err = cell_error(
            f"robot.dh[{i}][{j}]",
            "unsupported-arm",
            what=f"{_DH_NAMES[j]} of joint {i + 1}",
            expected=show(float(to_file(wv15[i, j]))),
            value=show(float(to_file(dh[i, j]))),
        )
        err.source = cell.source
        raise err


def plan(
    cell: Cell,
    *,
    backend: str | None = None,
    allow_unreachable: bool = False,
    progress: Callable[[str], None] | None = None,
    weld: WeldTrajectory | None = None,
) -> Plan:
    """Run Steps 1-8 for every sample of ``cell``'s seam.

    Raises
    ------
    weldgen.geometry_errors.GeometryError
        From Step 1 (seam off the surface, table cannot make it down-hand, ...).
    UnreachableError
        Some weld points cannot be reached from any track position within the
        limits (unless ``allow_unreachable``): the message names the samples and
        the reach deficit in mm.
    CellError
        ``[robot] dh`` is not the WV15's (:func:`check_arm`).

    ``weld`` reuses a Step 1 result of the same cell (e.g. to compare constraint
    settings, which do not change Step 1).
    """
    check_arm(cell)
    say = progress or (lambda _msg: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if weld is None:
        say("step 1: seam, table and torch")
        weld = weld_trajectory(cell, backend=backend)
    timings["step1_seam_table_torch"] = time.perf_counter() - t0
    lib = library(backend)

    t = time.perf_counter()
    O_T_6 = weld.O_T_tool @ _inverse(np.asarray(cell.robot.tool, dtype=float))
    P_w, a_w = O_T_6[:, :3, 3], O_T_6[:, :3, 2]
    say(f"steps 2-6: track for {len(P_w)} samples")
    res = resolve_track(cell, np.ascontiguousarray(P_w), np.ascontiguousarray(a_w), lib, pair=PAIR)
    timings["steps2_6_track"] = time.perf_counter() - t

    t = time.perf_counter()
    origin = np.asarray(cell.track.origin, dtype=float)
    O_T_B = np.broadcast_to(origin, (len(res.d), 4, 4)).copy()
    O_T_B[:, :3, 3] += np.asarray(cell.track.axis, dtype=float)[None] * res.d[:, None]
    pair, status, H, rho = lib.arm_ik_on_track(
        O_T_6, res.d, origin[:3, :3], origin[:3, 3], cell.track.axis, 1e-9, 1e-12
    )
    reachable = (status[:, 0] & 9) == 0
    if not allow_unreachable:
        _diagnose_reach(cell, weld, res, H)
    wrist = _wrist_continuity(pair)
    q = unwrap(pair[np.arange(len(wrist)), wrist])
    branch = [BRANCH_LABELS[2 * PAIR + w] for w in wrist.tolist()]
    timings["step7_ik"] = time.perf_counter() - t
    return Plan(
        weld=weld,
        track=res,
        track_d=res.d,
        q=q,
        branch=branch,
        H=H,
        rho=rho,
        cos_q5=np.cos(q[:, 4]),
        O_T_B=O_T_B,
        reachable=reachable,
        backend=lib.backend,
        timings=timings,
    )
