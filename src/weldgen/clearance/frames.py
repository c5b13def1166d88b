"""The frames the cell's bodies are fixed to, at every sample of a plan (or any set of
configurations): :func:`body_frames`.

Frames (docs/conventions.md; names as :data:`weldgen.clearance.shapes.FRAMES`), each an
(N, 4, 4) pose in the world O, mm:

- ``"world"``: the identity;
- ``"track"``: ``O_T_B(d) = cell.track.base_pose(d)``, the arm base on its carriage;
- ``"arm1" .. "arm6"``: the arm's DH frames, ``O_T_B(d) A_1 ... A_i`` with
  ``A_i = Rz(joint_sign_i q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` (``cell.robot.dh``);
- ``"table0"``: ``O_T_Torg = cell.table.base``;
- ``"table1" .. "tableK"``: the table's DH frames ``O_T_Torg A_1 ... A_j`` (no joint signs:
  the table's DH rows take the joint values as they are), fixed joints included;
- ``"part"``: ``O_T_tableK Tbl_T_Part`` (``cell.table.part``).

The N configurations need not be a seam: the same sample at many track positions works
the same way (the clearance check never looks at their order).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..cell import Cell
from ..geometry.dh import dh_link

__all__ = ["body_frames", "table_frame_names"]


def table_frame_names(n_joints: int) -> tuple[str, ...]:
    """``("table0", "table1", ..., "tableK")`` for a table of ``n_joints`` = K joints."""
    return tuple(f"table{j}" for j in range(n_joints + 1))


def _full_table_q(cell: Cell, table_q: np.ndarray, n: int) -> np.ndarray:
    """(N, K) every table joint: ``table_q`` as given when it has K columns; with one column
    per free joint only, the fixed joints take their ``cell.table.fixed`` values."""
    table = cell.table
    k, free = table.n_joints, table.free_joints
    if table_q.ndim != 2 or table_q.shape[0] != n:
        raise ValueError(
            f"table_q must have shape ({n}, {k}) or ({n}, {len(free)}), not {table_q.shape}"
        )
    if table_q.shape[1] == k:
        return table_q
    if table_q.shape[1] == len(free):
        full = np.empty((n, k))
        for j, value in table.fixed.items():
            full[:, j - 1] = value
        full[:, [j - 1 for j in free]] = table_q
        return full
    raise ValueError(
        f"table_q has {table_q.shape[1]} columns; the table has {k} joints "
        f"({len(free)} free): give all {k} (fixed ones included) or the {len(free)} free ones"
    )


def body_frames(
    cell: Cell, table_q: ArrayLike, track_d: ArrayLike, q: ArrayLike
) -> dict[str, np.ndarray]:
    """Every frame a body may be fixed to, at N configurations.

    Parameters
    ----------
    cell : Cell
        The cell (its arm, track and table).
    table_q : (N, K) or (N, F)
        Table joints, rad: every joint (fixed ones included, as
        ``WeldTrajectory.table_q`` / ``table_q_unwrapped`` store them), or only the F free
        ones (``cell.table.free_joints``), the fixed ones then taking their values.
    track_d : (N,)
        Track positions, mm.
    q : (N, 6)
        Arm joints, rad, the robot's own values (``Plan.q``).

    Returns
    -------
    dict of str -> (N, 4, 4)
        ``"world"``, ``"track"``, ``"arm1" .. "arm6"``, ``"table0" .. "tableK"``,
        ``"part"``: poses in the world O, mm (module docstring).

    Raises
    ------
    ValueError
        Shapes that do not agree, or a value that is not finite (naming the input).
    """
    d = np.asarray(track_d, dtype=float)
    if d.ndim != 1:
        raise ValueError(f"track_d must have shape (N,), not {d.shape}")
    n = d.shape[0]
    qa = np.asarray(q, dtype=float)
    if qa.shape != (n, 6):
        raise ValueError(f"q must have shape ({n}, 6), not {qa.shape}")
    tq = _full_table_q(cell, np.asarray(table_q, dtype=float), n)
    for name, values in (("track_d", d), ("q", qa), ("table_q", tq)):
        if not np.all(np.isfinite(values)):
            bad = np.flatnonzero(~np.isfinite(values.reshape(n, -1)).all(axis=1))
            raise ValueError(f"{name} is not finite at samples {bad[:10].tolist()}")

    frames: dict[str, np.ndarray] = {"world": np.broadcast_to(np.eye(4), (n, 4, 4))}
    T = np.asarray(cell.track.base_pose(d), dtype=float)
    frames["track"] = T
    signs = np.asarray(cell.robot.joint_sign, dtype=float)
    for i, (alpha, a, dd, offset) in enumerate(np.asarray(cell.robot.dh, dtype=float)):
        T = T @ dh_link(signs[i] * qa[:, i], alpha, a, dd, offset)
        frames[f"arm{i + 1}"] = T
    T = np.broadcast_to(np.asarray(cell.table.base, dtype=float), (n, 4, 4))
    frames["table0"] = T
    for j, (alpha, a, dd, offset) in enumerate(np.asarray(cell.table.dh, dtype=float)):
        T = T @ dh_link(tq[:, j], alpha, a, dd, offset)
        frames[f"table{j + 1}"] = T
    frames["part"] = T @ np.asarray(cell.table.part, dtype=float)
    return frames
