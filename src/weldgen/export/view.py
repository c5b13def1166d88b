"""``weldgen view``: a self-contained HTML page that animates a plan.

Public names: :func:`view_html`, :func:`view_data`, :func:`frame_indices`,
``MAX_FRAMES``. The cell geometry and at most ``MAX_FRAMES`` samples are embedded as JSON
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
from .kinematics import tool_pose
from .names import moving_joint_names
from .plan_data import PlanData
from .sampling import frame_indices

__all__ = ["MAX_FRAMES", "frame_indices", "view_data", "view_html"]

MAX_FRAMES = 400
"""At most this many samples are embedded (:func:`frame_indices`)."""
_DIGITS = 6  # decimals of embedded numbers: 1e-6 mm, 1e-6 rad (drawing only)


def _r(values: Any) -> Any:
    """Rounded nested lists of plain floats (``-0.0`` as ``0.0``)."""
    return np.round(np.asarray(values, dtype=float), _DIGITS).__add__(0.0).tolist()


def view_data(plan: PlanData) -> dict[str, Any]:
    """The JSON document embedded in the page."""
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
        },
        "seam": {"point": _r(plan.part_point[keep]), "normal": _r(plan.part_normal[keep])},
        "torch_path": _r(tip[:, :3, 3]),
        "weld_path": _r(plan.world_point[keep]),
        "plots": [
            {"name": n, "unit": u, "values": _r(v)}
            for n, u, v in zip(names, units, series, strict=True)
        ],
    }


def _package_text(name: str) -> str:
    return (resources.files("weldgen.export") / name).read_text(encoding="utf-8")


def view_html(plan: PlanData) -> str:
    """The complete HTML page (UTF-8 text, no external reference)."""
    data = json.dumps(view_data(plan), separators=(",", ":"), allow_nan=False)
    # Inside <script>, "</" or "<!--" would change how the page is parsed; "<" only
    # occurs inside JSON strings, where the escape \u003c is the same character.
    data = data.replace("<", "\\u003c")
    script = _package_text("view.js").replace("</", "<\\/")
    page = _package_text("view.html")
    title = f"weldgen view: {plan.source}".replace("&", "&amp;").replace("<", "&lt;")
    parts = {"TITLE": title, "DATA": data, "SCRIPT": script}
    return re.sub(r"\{\{(TITLE|DATA|SCRIPT)\}\}", lambda m: parts[m.group(1)], page)
