"""``weldgen view``: a self-contained HTML page that animates a plan.

Public names: :func:`view_html`, :func:`view_data`, :func:`frame_indices`,
:func:`decimate_mesh`, ``MAX_FRAMES``, ``MAX_PART_FACES``, ``MESH_STEP``. The cell
geometry, at most ``MAX_FRAMES`` samples, the cell's bodies and the part mesh (at most
``MAX_PART_FACES`` triangles) and the clearance found by the plan are embedded as JSON
beside ``view.js`` (package data), which computes the forward kinematics and draws the
cell. Lengths mm, angles rad. The page, the frame selection and the drawing are in
docs/view.md.
"""

from __future__ import annotations

import json
import re
from importlib import resources
from typing import Any

import numpy as np

from .. import __version__
from ..clearance.shapes import Bodies, Mesh, Shape
from ..io.bodies_file import primitive_json
from .kinematics import tool_pose
from .names import moving_joint_names
from .plan_data import PlanData
from .sampling import frame_indices

__all__ = [
    "MAX_FRAMES",
    "MAX_PART_FACES",
    "MESH_STEP",
    "decimate_mesh",
    "frame_indices",
    "view_data",
    "view_html",
]

MAX_FRAMES = 400
"""At most this many samples are embedded (:func:`frame_indices`)."""
MAX_PART_FACES = 4000
"""A mesh is drawn with at most this many triangles (:func:`decimate_mesh`)."""
MESH_STEP = 0.1
"""mm: mesh vertices are embedded rounded to this (as integers of it)."""
_DIGITS = 6  # decimals of embedded numbers: 1e-6 mm, 1e-6 rad (drawing only)


def _r(values: Any) -> Any:
    """Rounded nested lists of plain floats (``-0.0`` as ``0.0``)."""
    return np.round(np.asarray(values, dtype=float), _DIGITS).__add__(0.0).tolist()


def decimate_mesh(mesh: Mesh, max_faces: int = MAX_PART_FACES) -> Mesh:
    """The mesh with at most ``max_faces`` triangles, for drawing: vertex clustering.

    Vertices are merged per cube of a grid (each cluster becomes its mean vertex) and the
    triangles that collapse or repeat are dropped; the cube side starts where about
    ``max_faces`` would remain (from the mean edge length) and grows by 1.25 until they
    fit. A mesh that fits is returned as it is.
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    if len(faces) <= max_faces:
        return mesh
    size = float(np.ptp(vertices, axis=0).max()) or 1.0
    edge = float(np.linalg.norm(vertices[faces[:, 1]] - vertices[faces[:, 0]], axis=1).mean())
    # a grid of cube side h keeps about (edge / h)^2 of the triangles: start just below
    step = max(size / 400, 0.7 * edge * np.sqrt(len(faces) / max_faces))
    while True:
        cell = np.floor((vertices - vertices.min(axis=0)) / step).astype(np.int64)
        _keys, cluster = np.unique(cell, axis=0, return_inverse=True)
        cluster = cluster.reshape(-1)
        n = int(cluster.max()) + 1
        merged = np.zeros((n, 3))
        np.add.at(merged, cluster, vertices)
        merged /= np.bincount(cluster, minlength=n)[:, None]
        f = cluster[faces]
        f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
        # the same triangle twice (any rotation of its corners) is drawn once
        turn = (np.argmin(f, axis=1)[:, None] + np.arange(3)) % 3
        rolled = np.take_along_axis(f, turn, axis=1)
        _u, first = np.unique(rolled, axis=0, return_index=True)
        f = f[np.sort(first)]
        if len(f) <= max_faces:
            used, index = np.unique(f, return_inverse=True)
            return Mesh(vertices=merged[used], faces=index.reshape(-1, 3))
        step *= 1.25


def _mesh_json(mesh: Mesh) -> dict[str, Any]:
    """A mesh for the page: ``v`` flat integers of :data:`MESH_STEP` mm, ``f`` flat indices."""
    m = decimate_mesh(mesh)
    v = np.round(np.asarray(m.vertices, dtype=float) / MESH_STEP).astype(np.int64)
    return {"v": v.reshape(-1).tolist(), "f": np.asarray(m.faces).reshape(-1).tolist()}


def _shape_json(shape: Shape) -> dict[str, Any]:
    return primitive_json(shape, _r) or {"type": "mesh", **_mesh_json(shape)}


def _bodies_json(bodies: Bodies) -> dict[str, Any]:
    """The bodies in their frames (names of :data:`weldgen.clearance.shapes.FRAMES`)."""
    return {
        "margin": float(bodies.margin),
        "mesh_step": MESH_STEP,
        "bodies": [
            {
                "name": b.name,
                "group": b.group,
                "frame": b.frame,
                "shapes": [_shape_json(s) for s in b.shapes],
            }
            for b in bodies.bodies
        ],
        "part": None if bodies.part is None else _mesh_json(bodies.part.mesh),
    }


def view_data(
    plan: PlanData,
    bodies: Bodies | None = None,
    clearance: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON document embedded in the page.

    ``bodies`` (a plan folder's, :func:`weldgen.io.bodies_file.read_bodies`) adds the
    bodies and the part surface; ``clearance`` (:func:`weldgen.export.plan_data.read_clearance`)
    the stretches with too little clearance. Either may be None (an older plan folder).
    """
    g = plan.geometry
    keep = frame_indices(plan.n, MAX_FRAMES)
    tip = tool_pose(g, plan.track_d[keep], plan.q[keep])
    names = moving_joint_names(g)
    series = [
        plan.track_d[keep],
        *np.degrees(plan.q[keep]).T,
        *np.degrees(plan.table_free_q[keep]).T,
    ]
    units = ["mm"] + ["deg"] * (len(names) - 1)
    return {
        "title": f"weldgen {__version__}: {plan.source}",
        "samples": plan.n,
        "arm": {
            "dh": _r(g.arm_dh),
            "sign": _r(g.arm_sign),
            "tool": _r(g.tool),
            "stickout": g.stickout,
        },
        "track": {
            "origin": _r(g.track_origin),
            "axis": _r(g.track_axis),
            "limits": _r(g.track_limits),
        },
        "table": {
            "base": _r(g.table_base),
            "dh": _r(g.table_dh),
            "part": _r(g.table_part),
            "free": list(g.table_free),
        },
        "frames": {
            "s": _r(plan.s[keep]),
            "t": _r(plan.t[keep]),
            "track_d": _r(plan.track_d[keep]),
            "q": _r(plan.q[keep]),
            "table_q": _r(plan.table_q[keep]),
            "reachable": [bool(v) for v in plan.reachable[keep]],
            "clearance": None if plan.clearance is None else _r(plan.clearance[keep]),
        },
        "bodies": None if bodies is None else _bodies_json(bodies),
        "clearance": _clearance_json(plan, clearance),
        "seam": {"point": _r(plan.part_point[keep]), "normal": _r(plan.part_normal[keep])},
        "torch_path": _r(tip[:, :3, 3]),
        "weld_path": _r(plan.world_point[keep]),
        "plots": [
            {"name": n, "unit": u, "values": _r(v)}
            for n, u, v in zip(names, units, series, strict=True)
        ],
    }


def _clearance_json(plan: PlanData, clearance: dict[str, Any] | None) -> dict[str, Any] | None:
    """``report.json``'s clearance as the page uses it: the margin, the smallest distance,
    and each stretch that is too close as ``{pair, s: [s0, s1], min_distance, s_min}``
    (from its first and last sample, so that no decimation of the frames hides it)."""
    if clearance is None:
        return None
    runs = []
    for run in clearance["too_close"]:
        first, last, at = (
            min(max(int(run[k]), 0), plan.n - 1) for k in ("first", "last", "sample")
        )
        runs.append(
            {
                "pair": run["pair"],
                "s": _r([plan.s[first], plan.s[last]]),
                "min_distance": _r(run["min_distance"]),
                "s_min": _r(plan.s[at]),
            }
        )
    return {"margin": clearance["margin"], "minimum": clearance["minimum"], "too_close": runs}


def _package_text(name: str) -> str:
    return (resources.files("weldgen.export") / name).read_text(encoding="utf-8")


def view_html(
    plan: PlanData,
    bodies: Bodies | None = None,
    clearance: dict[str, Any] | None = None,
) -> str:
    """The complete HTML page (UTF-8 text, no external reference); ``bodies`` and
    ``clearance`` as :func:`view_data` takes them."""
    data = json.dumps(view_data(plan, bodies, clearance), separators=(",", ":"), allow_nan=False)
    # Inside <script>, "</" or "<!--" would change how the page is parsed; "<" only
    # occurs inside JSON strings, where the escape \u003c is the same character.
    data = data.replace("<", "\\u003c")
    script = _package_text("view.js").replace("</", "<\\/")
    page = _package_text("view.html")
    title = f"weldgen view: {plan.source}".replace("&", "&amp;").replace("<", "&lt;")
    parts = {"TITLE": title, "DATA": data, "SCRIPT": script}
    return re.sub(r"\{\{(TITLE|DATA|SCRIPT)\}\}", lambda m: parts[m.group(1)], page)
