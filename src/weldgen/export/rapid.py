"""A plan as an ABB RAPID module: ``MoveAbsJ`` through ``jointtarget`` s.

Public names: :func:`rapid_module`, :func:`rapid_program`, :class:`RapidModule`,
:func:`decimate`, :func:`interpolation_error`, ``DECIMALS``, ``PROCEDURE``,
``UNUSED_AXIS``, :func:`torch_points`. Arm joints in degrees, the track (``eax_a``) in
mm, the moving table joints in degrees; each move takes the weld time between its
targets. The module layout and the decimation within ``tolerance`` mm (torch tip and weld
point, part frame) are in docs/export-rapid.md.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import __version__
from ..errors import ExportError
from .kinematics import tool_pose, torch_points_in_part
from .names import moving_joint_names, table_joint_name
from .plan_data import PlanData
from .text import comment_text
from .transforms import quaternion

__all__ = [
    "DECIMALS",
    "PROCEDURE",
    "UNUSED_AXIS",
    "RapidModule",
    "decimate",
    "interpolation_error",
    "rapid_module",
    "rapid_program",
    "torch_points",
]

UNUSED_AXIS = "9E9"
DECIMALS = 6
"""Decimals of every number in the module (deg, mm, s)."""
PROCEDURE = "weldgen_seam"
"""The name of the module's one procedure (docs/export-rapid.md)."""
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,31}")


def _axes(plan: PlanData) -> np.ndarray:
    """All interpolated axes, (N, 1 + 6 + K): track mm, arm rad, every table joint rad."""
    return np.column_stack([plan.track_d, plan.q, plan.table_q])


def torch_points(plan: PlanData) -> np.ndarray:
    """Torch tip and weld point of every sample in the part frame, mm: (N, 2, 3).

    What the decimation keeps within its tolerance; compute it once and pass it to
    :func:`decimate` and :func:`interpolation_error`.
    """
    return _points(plan, _axes(plan))


def interpolation_error(
    plan: PlanData, kept: Sequence[int], points: np.ndarray | None = None
) -> np.ndarray:
    """Per sample: distance (mm) of torch tip / weld point, the larger, between the
    sample and the joint-linear interpolation of the ``kept`` samples at its time.

    ``points`` is :func:`torch_points` of the plan, computed here when not given.
    """
    axes = _axes(plan)
    kept = np.asarray(kept)
    interp = np.column_stack(
        [np.interp(plan.t, plan.t[kept], axes[kept, c]) for c in range(axes.shape[1])]
    )
    if points is None:
        points = _points(plan, axes)
    return np.linalg.norm(_points(plan, interp) - points, axis=-1).max(axis=-1)


def _points(plan: PlanData, axes: np.ndarray) -> np.ndarray:
    """Torch tip and weld point in the part frame (M, 2, 3), mm, of the axis values
    ``axes`` (M, 1 + 6 + K): track mm, arm rad, every table joint rad (:func:`_axes`)."""
    return torch_points_in_part(plan.geometry, axes[:, 0], axes[:, 1:7], axes[:, 7:])


def decimate(plan: PlanData, tolerance: float, *, points: np.ndarray | None = None) -> list[int]:
    """Indices of the samples kept for ``tolerance`` mm (first and last always kept).

    ``points`` is :func:`torch_points` of the plan, computed here when needed and not
    given.
    """
    n = plan.n
    if tolerance <= 0 or n <= 2:
        return list(range(n))
    axes = _axes(plan)
    if points is None:
        points = _points(plan, axes)
    t = plan.t

    def fits(a: int, b: int) -> bool:
        inner = np.arange(a + 1, b)
        f = ((t[inner] - t[a]) / (t[b] - t[a]))[:, None]
        mid = axes[a] + f * (axes[b] - axes[a])
        dev = np.linalg.norm(_points(plan, mid) - points[inner], axis=-1)
        return bool(dev.max() <= tolerance)

    kept = [0]
    a = 0
    while a < n - 1:
        b = a + 1
        while b + 1 < n and fits(a, b + 1):
            b += 1
        kept.append(b)
        a = b
    return kept


def _fmt(x: float) -> str:
    text = f"{float(x):.{DECIMALS}f}"
    return "0" if float(text) == 0 else text.rstrip("0").rstrip(".")


def _jointtarget(arm_deg: np.ndarray, ext: list[str]) -> str:
    return f"[[{','.join(_fmt(v) for v in arm_deg)}],[{','.join(ext)}]]"


def _rates(values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Per column, the largest ``|chord| / dt`` between consecutive rows (0 for one row)."""
    if len(t) < 2:
        return np.zeros(values.shape[1])
    return np.abs(np.diff(values, axis=0) / np.diff(t)[:, None]).max(axis=0)


def _orientation_rate(plan: PlanData) -> float:
    """The largest turning rate of the torch (tool frame) in the world between consecutive
    samples, deg/s: what ``v_ori`` of ``speeddata`` limits."""
    if plan.n < 2:
        return 0.0
    R = tool_pose(plan.geometry, plan.track_d, plan.q)[:, :3, :3]
    turn = np.einsum("nji,njk->nik", R[:-1], R[1:])
    cos = np.clip((np.trace(turn, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    return float(np.degrees(np.arccos(cos) / np.diff(plan.t)).max(initial=0.0))


def _speed(need: float, limit: float) -> float:
    """A ``speeddata`` component: 1.2 times what the plan needs, rounded up, at least 1,
    at most the axis's limit."""
    return min(limit, max(1.0, math.ceil(1.2 * need - 1e-9)))


def _beyond(plan: PlanData, kept: Sequence[int]) -> list[str]:
    """The axes whose joint-linear moves between the targets ``kept`` are faster than their
    limits (cell.json), as ``"name rate > limit unit"``."""
    g = plan.geometry
    free = [j - 1 for j in g.table_free]
    axes = np.column_stack([plan.track_d, np.degrees(plan.q), np.degrees(plan.table_free_q)])
    limit = np.concatenate([[g.track_speed], np.degrees(g.arm_speed),
                            np.degrees(g.table_speed[free])])  # fmt: skip
    rates = _rates(axes[list(kept)], plan.t[list(kept)])
    units = ["mm/s"] + ["deg/s"] * (axes.shape[1] - 1)
    return [
        f"{name} {rate:.4g} > {lim:.4g} {unit}"
        for name, rate, lim, unit in zip(moving_joint_names(g), rates, limit, units, strict=True)
        if rate > lim
    ]


@dataclass(frozen=True, eq=False)
class RapidModule:
    """A plan as RAPID: the module text and the decimation behind it.

    Attributes
    ----------
    text : str
        The module, ``MODULE ... ENDMODULE`` and a final newline.
    kept : tuple[int, ...]
        The samples that are targets (indices ``i`` of trajectory.csv), ascending.
    worst : float
        Largest deviation of the torch tip or weld point (part frame) of any sample from
        the joint-linear moves through the targets, mm.
    """

    text: str
    kept: tuple[int, ...]
    worst: float


def rapid_module(plan: PlanData, *, tolerance: float = 0.0, module: str = "WeldgenSeam") -> str:
    """The RAPID module text of a plan (:attr:`RapidModule.text` of :func:`rapid_program`)."""
    return rapid_program(plan, tolerance=tolerance, module=module).text


def rapid_program(
    plan: PlanData, *, tolerance: float = 0.0, module: str = "WeldgenSeam"
) -> RapidModule:
    """The RAPID module of a plan, with the samples it keeps as targets.

    Parameters
    ----------
    plan : PlanData
        The plan folder read back.
    tolerance : float
        Decimation tolerance, mm (see the module docstring); 0 keeps every sample.
    module : str
        RAPID identifier of the module; its procedure is :data:`PROCEDURE`.

    Raises
    ------
    ExportError
        The module name is not a RAPID identifier, or the table has more than 5 moving
        joints (the track takes one of the 6 external axes).
    """
    if not _IDENTIFIER.fullmatch(module):
        raise ExportError(
            f"the RAPID module name {module!r} is not an identifier "
            "(a letter, then letters, digits or _, at most 32)"
        )
    g = plan.geometry
    free = g.table_free
    if len(free) > 5:
        raise ExportError(
            f"{plan.source}: the table has {len(free)} moving joints; RAPID has "
            "room for 5 beside the track"
        )
    points = torch_points(plan)
    kept = decimate(plan, tolerance, points=points)
    arm_deg = np.degrees(plan.q)
    tbl_deg = np.degrees(plan.table_free_q)
    worst = float(interpolation_error(plan, kept, points=points).max(initial=0.0))
    w, x, y, z = quaternion(g.tool[:3, :3])
    tool = (
        f"[TRUE,[[{','.join(_fmt(v) for v in g.tool[:3, 3])}],"
        f"[{_fmt(w)},{_fmt(x)},{_fmt(y)},{_fmt(z)}]],[1,[0,0,1],[1,0,0,0],0,0,0]]"
    )
    v_ori = _speed(_orientation_rate(plan), math.inf)
    v_leax = _speed(float(_rates(plan.track_d[:, None], plan.t)[0]), g.track_speed)
    table_limit = float(np.degrees(g.table_speed[[j - 1 for j in free]]).min(initial=math.inf))
    v_reax = _speed(float(_rates(tbl_deg, plan.t).max(initial=0.0)), table_limit)
    beyond = _beyond(plan, kept)
    axes_doc = ", ".join(
        f"eax_{'bcdef'[k]} = {table_joint_name(j)} (deg)" for k, j in enumerate(free)
    )
    lines = [
        f"MODULE {module}",
        f"  ! Written by weldgen {__version__} from {comment_text(plan.source)}: {plan.n} samples, "
        f"{len(kept)} targets.",
        "  ! Robot axes: q1..q6 in degrees, the arm's own joint values (its DH offsets and",
        "  ! joint_sign); check them against the controller's axis calibration.",
        f"  ! External axes: eax_a = track (mm, linear){', ' + axes_doc if axes_doc else ''};",
        f"  ! unused axes {UNUSED_AXIS}.",
        f"  ! Decimation tolerance {_fmt(tolerance)} mm on the torch tip and the weld point in",
        f"  ! the part frame (joint-linear moves); largest deviation {worst:.4g} mm.",
        f"  ! Weld speed {_fmt(g.speed)} mm/s: each move takes the weld time between its "
        "targets (\\T, s).",
        "  ! vWeldgen: the weld speed (mm/s), 1.2 x the torch's largest turning rate (deg/s),",
        "  ! and 1.2 x the track's and the table's largest rates, at most their limits.",
        "  ! "
        + (
            "Every axis's moves are within its speed limit (cell.json)."
            if not beyond
            else "BEYOND the speed limits of cell.json (the controller will slow these moves "
            "and not hold \\T): " + "; ".join(beyond) + "."
        ),
        f"  PERS tooldata tWeldgenTorch := {tool};",
        f"  CONST speeddata vWeldgen := [{_fmt(g.speed)},{_fmt(v_ori)},{_fmt(v_leax)},"
        f"{_fmt(v_reax)}];",
    ]
    width = max(4, len(str(plan.n - 1)))
    names = [f"jt_{i:0{width}d}" for i in kept]
    for name, i in zip(names, kept, strict=True):
        ext = [_fmt(plan.track_d[i]), *(_fmt(v) for v in tbl_deg[i])]
        ext += [UNUSED_AXIS] * (6 - len(ext))
        lines.append(f"  CONST jointtarget {name} := {_jointtarget(arm_deg[i], ext)};")
    lines += ["", f"  PROC {PROCEDURE}()"]
    for k, (name, i) in enumerate(zip(names, kept, strict=True)):
        last = k == len(kept) - 1
        zone = "fine" if k == 0 or last else "z0"
        if k == 0:
            lines.append(f"    MoveAbsJ {name}, vWeldgen, {zone}, tWeldgenTorch;")
        else:
            dt = plan.t[i] - plan.t[kept[k - 1]]
            lines.append(f"    MoveAbsJ {name}, vWeldgen\\T:={_fmt(dt)}, {zone}, tWeldgenTorch;")
    lines += ["  ENDPROC", "ENDMODULE"]
    return RapidModule(text="\n".join(lines) + "\n", kept=tuple(kept), worst=worst)
