"""The bodies of a cell: primitive shapes on the frames of the arm, track, table and part.

Public names: :func:`cell_bodies`, :func:`link_points`, :data:`ARM_JOINT_REACH`,
:data:`TABLE_JOINT_REACH`, :data:`WRIST_FRAMES`. Units: mm. Every body, its frame, shape,
size and key, and the rule that decides which pairs are checked: docs/clearance.md,
"The bodies".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

from ..cell import Cell
from ..cell._bodies import (
    TABLE_LINK_FACTOR,
    TOP_THICKNESS_FACTOR,
    default_rail,
    default_top_radius,
    extent_reach,
    top_face_height,
)
from ..geometry.arrays import frozen
from ..geometry.rigid import frame_with_z, homogeneous
from .part_solid import part_solid
from .shapes import Bodies, Body, Box, Capsule, Cylinder, PartSolid

__all__ = [
    "ARM_JOINT_REACH",
    "TABLE_JOINT_REACH",
    "WRIST_FRAMES",
    "cell_bodies",
    "link_points",
]

ARM_JOINT_REACH: Final = 2
"""Bodies of the arm's chain (the track rail, the arm base, links 1..6) at most this many
moving joints apart are not checked: their capsules meet at the joints (links 3, 5 and 6
of most arms are short, so links two apart touch there too)."""

TABLE_JOINT_REACH: Final = 1
"""Bodies of the table's chain (its base, links 1..K, the top) at most this many moving
joints apart are not checked."""

WRIST_FRAMES: Final = ("arm4", "arm5", "arm6")
"""The torch is not checked against the bodies on these frames: it is mounted on the
wrist, and its cylinder starts inside their capsules."""

_EPS: Final = 1e-9  # mm: a shorter piece of a link is dropped


@dataclass(frozen=True)
class _Placed:
    """A body and where it sits: its chain (``"arm"``, ``"table"`` or None), its place
    along it, and its rigid node (its frame, or the frame it is fixed to for the whole
    plan through fixed joints)."""

    body: Body
    chain: str | None
    index: int
    node: str


def _pose(z_axis: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """A 4x4 pose with its z along ``z_axis`` (any length > 0) and origin ``centre``."""
    return frozen(homogeneous(frame_with_z(z_axis), centre))


def _segment_cylinder(a: np.ndarray, b: np.ndarray, radius: float) -> Cylinder:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return Cylinder(_pose(b - a, (a + b) / 2), float(radius), float(np.linalg.norm(b - a) / 2))


def link_points(row: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three points of DH link ``row`` = ``[alpha, a, d, offset]`` (rad, mm) in its own
    frame i: frame i-1's origin, the point after ``d`` along ``z_{i-1}``, frame i's origin.

    With ``A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)`` they are ``(-a, -d sin alpha,
    -d cos alpha)``, ``(-a, 0, 0)`` and ``0``, for every joint value: the link is rigid
    with frame i (the piece along ``z_{i-1}`` turns about its own axis).
    """
    alpha, a, d = float(row[0]), float(row[1]), float(row[2])
    return (
        np.array([-a, -d * np.sin(alpha), -d * np.cos(alpha)]),
        np.array([-a, 0.0, 0.0]),
        np.zeros(3),
    )


def _link_capsules(row: np.ndarray, radius: float) -> tuple[Capsule, ...]:
    p0, p1, p2 = link_points(row)
    pieces = [(p0, p1), (p1, p2)]
    return tuple(
        Capsule(frozen(a), frozen(b), float(radius))
        for a, b in pieces
        if np.linalg.norm(b - a) > _EPS
    )


def _arm(cell: Cell, track_node: str) -> list[_Placed]:
    robot = cell.robot
    radii = np.asarray(robot.link_radii, dtype=float)
    dh = np.asarray(robot.dh, dtype=float)
    out = []
    height = float(dh[0, 2])  # joint 2's axis: frame 1's origin is at z = d1 in B
    if abs(height) > _EPS:
        column = _segment_cylinder(np.zeros(3), np.array([0.0, 0.0, height]), radii[0])
        out.append(
            _Placed(
                Body("arm_base", "arm", "track", (column,), "[robot] link_radii[0]"),
                "arm", 0, track_node,
            )
        )  # fmt: skip
    for i in range(1, 7):
        shapes = _link_capsules(dh[i - 1], radii[i])
        if shapes:
            body = Body(f"arm_link{i}", "arm", f"arm{i}", shapes, f"[robot] link_radii[{i}]")
            out.append(_Placed(body, "arm", i, f"arm{i}"))
    tip = np.asarray(robot.tool, dtype=float)[:3, 3]
    if np.linalg.norm(tip) > _EPS:
        torch = _segment_cylinder(np.zeros(3), tip, cell.torch.radius)
        out.append(
            _Placed(Body("torch", "torch", "arm6", (torch,), "[torch] radius"), None, 7, "arm6")
        )
    return out


def _rail(cell: Cell) -> _Placed:
    track = cell.track
    width, height = track.body_width, track.body_height
    if width is None or height is None:
        width, height = default_rail(cell.robot.link_radii)
    origin = np.asarray(track.origin, dtype=float)
    u = np.asarray(track.axis, dtype=float)
    for up in (origin[:3, 2], np.array([0.0, 0.0, 1.0]), origin[:3, 0]):
        w = up - np.dot(up, u) * u
        if np.linalg.norm(w) > 1e-6:
            break
    w /= np.linalg.norm(w)
    lo, hi = (float(v) for v in track.limits)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([u, np.cross(w, u), w])
    pose[:3, 3] = origin[:3, 3] + u * (lo + hi) / 2 - w * height / 2
    half = np.array([(hi - lo) / 2 + width / 2, width / 2, height / 2])
    box = Box(frozen(pose), frozen(half))
    return _Placed(Body("track", "track", "world", (box,), "[track] body"), "arm", -1, "world")


def _table(cell: Cell, solid: PartSolid | None) -> list[_Placed]:
    table = cell.table
    dh = np.asarray(table.dh, dtype=float)
    K = table.n_joints
    extent = cell.part.extent if cell.part.extent is not None else (solid and solid.extent)
    radius, thickness, link = table.top_radius, table.top_thickness, table.link_radius
    if radius is None and extent is not None:
        radius = default_top_radius(np.asarray(extent), table.part)
    if radius is not None:
        thickness = TOP_THICKNESS_FACTOR * radius if thickness is None else thickness
        link = TABLE_LINK_FACTOR * radius if link is None else link
    nodes = ["world"]
    for j in range(1, K + 1):
        nodes.append(nodes[-1] if j in table.fixed else f"table{j}")
    out = []
    face = 0.0 if extent is None else top_face_height(np.asarray(extent), table.part)
    if link is not None and radius is not None and thickness is not None:
        # the pedestal: a vertical cylinder from the floor z = 0 up to just below all that
        # the table moves (its links, the top and the part's extent)
        chain = float(np.abs(dh[:, 1]).sum() + np.abs(dh[:, 2]).sum())
        part = 0.0 if extent is None else extent_reach(np.asarray(extent), table.part)
        moving = chain + max(part, float(np.hypot(radius, abs(face) + thickness))) + link
        base = np.asarray(table.base, dtype=float)
        top_z = float(base[2, 3]) - moving
        if top_z > _EPS:
            foot = np.array([base[0, 3], base[1, 3], 0.0])
            world = _segment_cylinder(foot, foot + np.array([0.0, 0.0, top_z]), link)
            pose = np.linalg.solve(base, np.asarray(world.pose))
            shape = Cylinder(frozen(pose), world.radius, world.half_length)
            body = Body("table_base", "table", "table0", (shape,), "[table] link_radius")
            out.append(_Placed(body, "table", 0, nodes[0]))
        for i in range(1, K + 1):
            shapes = _link_capsules(dh[i - 1], link)
            if shapes:
                body = Body(f"table_link{i}", "table", f"table{i}", shapes, "[table] link_radius")
                out.append(_Placed(body, "table", i, nodes[i]))
        top = Cylinder(_pose(np.array([0.0, 0.0, 1.0]), [0, 0, face - thickness / 2]),
                       float(radius), float(thickness / 2))  # fmt: skip
        out.append(_Placed(Body("table_top", "table", f"table{K}", (top,), "[table] top"),
                           "table", K, nodes[K]))  # fmt: skip
    return out


def _moving_between(a: _Placed, b: _Placed, cell: Cell) -> int:
    """How many moving joints lie between two bodies of one chain."""
    lo, hi = sorted((a.index, b.index))
    count = 0
    for boundary in range(lo + 1, hi + 1):  # the joint between places boundary-1 and boundary
        if a.chain == "arm":
            moving = boundary != 0 or cell.track.limits[1] > cell.track.limits[0]
        else:
            moving = boundary not in cell.table.fixed
        count += moving
    return count


def _reason(a: _Placed, b: _Placed, cell: Cell) -> str | None:
    """Why the pair is not checked, or None if it is."""
    names = {a.body.name, b.body.name}
    if names == {"part", "table_top"}:
        return "the part is clamped on the table top (both fixed to the top's frame)"
    if a.node == b.node:
        return f"fixed to each other for the whole plan (both on frame {a.node})"
    if a.chain is not None and a.chain == b.chain:
        reach = ARM_JOINT_REACH if a.chain == "arm" else TABLE_JOINT_REACH
        apart = _moving_between(a, b, cell)
        if apart <= reach:
            return f"{apart} moving joint(s) apart on the {a.chain}'s chain: they meet at the joint"
    for torch, other in ((a, b), (b, a)):
        if torch.body.name == "torch" and other.body.frame in WRIST_FRAMES:
            return "the torch is mounted on the wrist"
    return None


def cell_bodies(cell: Cell, *, with_part: bool = True, backend: str | None = None) -> Bodies:
    """Every body of ``cell`` and the pairs that must not touch (docs/clearance.md).

    Parameters
    ----------
    cell : Cell
    with_part : bool
        Build the part's solid (:func:`~weldgen.clearance.part_solid.part_solid`, which
        derives the cell's kernels on first use); False: ``Bodies.part`` is None and no
        pair names the part.
    backend : {"c", "numpy"} or None
        The kernels' backend for the part's solid.

    Returns
    -------
    Bodies
        ``bodies`` in a fixed order (arm base, arm links, torch, track rail, table base,
        table links, table top; a body with nothing to it, e.g. a link of zero length, is
        left out), ``pairs`` every pair that is checked, ``allowed`` every other pair with
        its reason, ``margin`` = ``[constraints] clearance``.

    Raises
    ------
    CellError, SeamKernelError
        From :func:`~weldgen.clearance.part_solid.part_solid`.
    """
    solid = part_solid(cell, backend=backend) if with_part else None
    track_node = "track" if cell.track.limits[1] > cell.track.limits[0] else "world"
    placed = [*_arm(cell, track_node), _rail(cell), *_table(cell, solid)]
    K = cell.table.n_joints
    everything = list(placed)
    if solid is not None:
        part_node = next((p.node for p in placed if p.body.frame == f"table{K}"), None)
        if part_node is None:
            nodes = ["world"]
            for j in range(1, K + 1):
                nodes.append(nodes[-1] if j in cell.table.fixed else f"table{j}")
            part_node = nodes[K]
        stand_in = Body("part", "part", "part", (), solid.source)
        everything.append(_Placed(stand_in, None, K, part_node))
    pairs, allowed = [], []
    for i, a in enumerate(everything):
        for b in everything[i + 1 :]:
            reason = _reason(a, b, cell)
            if reason is None:
                pairs.append((a.body.name, b.body.name))
            else:
                allowed.append((a.body.name, b.body.name, reason))
    return Bodies(
        bodies=tuple(p.body for p in placed),
        part=solid,
        pairs=tuple(pairs),
        allowed=tuple(allowed),
        margin=float(cell.constraints.clearance),
    )
