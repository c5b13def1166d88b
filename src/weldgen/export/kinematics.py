"""Forward kinematics of a whole cell for the exports (NumPy, any DH rows).

Frames and formulas (CONTRACT.md, docs/conventions.md):
``O_T_tool = O_T_B(d) * prod(arm DH)(sign q) * 6_T_tool`` and
``O_T_Part = O_T_Torg * prod(table DH)(tbl_q) * Tbl_T_Part``; mm and rad. The weld point
lies on the tool z axis at ``stickout`` beyond the tip. Both DH products are the runtime's
:func:`weldgen.geometry.dh.dh_chain`; the table's is taken from ``O_T_Torg`` as
:func:`weldgen.planning.table.table_fk` takes it, so ``part_pose`` is the plan's ``O_T_Part``.
"""

from __future__ import annotations

import numpy as np

from ..geometry.dh import dh_chain
from .cell_geometry import CellGeometry

__all__ = ["part_pose", "tool_pose", "torch_points_in_part"]


def tool_pose(g: CellGeometry, track_d: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``O_T_tool`` for track positions ``(N,)`` mm and the robot's arm joint values
    ``(N, 6)`` rad (``joint_sign`` applied): (N, 4, 4)."""
    return g.track_pose(track_d) @ dh_chain(np.asarray(q) * g.arm_sign, g.arm_dh) @ g.tool


def part_pose(g: CellGeometry, table_q: np.ndarray) -> np.ndarray:
    """``O_T_Part`` for every table joint ``(N, K)`` rad (fixed ones included): (N, 4, 4)."""
    return dh_chain(table_q, g.table_dh, base=g.table_base) @ g.table_part


def torch_points_in_part(
    g: CellGeometry, track_d: np.ndarray, q: np.ndarray, table_q: np.ndarray
) -> np.ndarray:
    """Torch tip and weld point in the part frame, mm: shape (N, 2, 3).

    What a weld depends on is where the torch is relative to the part, so this is what
    the RAPID decimation keeps within its tolerance.
    """
    tip = tool_pose(g, track_d, q)
    weld = tip[:, :3, 3] + g.stickout * tip[:, :3, 2]
    P = part_pose(g, table_q)
    R, o = P[:, :3, :3], P[:, :3, 3]
    pts = np.stack([tip[:, :3, 3], weld], axis=1) - o[:, None, :]
    return np.einsum("nji,nkj->nki", R, pts)
