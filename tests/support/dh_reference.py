"""Independent numeric kinematics for tests: plain NumPy, no weldgen imports.

Tests that judge kernels or plans recompute poses with this code so that a bug
shared by the derivation and the runtime cannot hide.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

#: Table 1 of the paper (alpha rad, a mm, d mm, offset rad).
WV15_DH = np.array(
    [
        [np.pi / 2, 0.0, 1000.0, 0.0],
        [0.0, 1000.0, 0.0, 0.0],
        [-np.pi / 2, 0.0, 0.0, 0.0],
        [np.pi / 2, 0.0, 1000.0, 0.0],
        [-np.pi / 2, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
    ]
)


def link(theta: np.ndarray, alpha: float, a: float, d: float, offset: float) -> np.ndarray:
    """``Rz(theta + offset) Tz(d) Tx(a) Rx(alpha)`` as products of elementary matrices."""
    theta = np.asarray(theta, dtype=float)
    th = theta + offset
    Rz = np.zeros((*th.shape, 4, 4))
    Rz[..., 0, 0], Rz[..., 0, 1] = np.cos(th), -np.sin(th)
    Rz[..., 1, 0], Rz[..., 1, 1] = np.sin(th), np.cos(th)
    Rz[..., 2, 2] = Rz[..., 3, 3] = 1.0
    Tz = np.eye(4)
    Tz[2, 3] = d
    Tx = np.eye(4)
    Tx[0, 3] = a
    Rx = np.eye(4)
    Rx[1:3, 1:3] = [[np.cos(alpha), -np.sin(alpha)], [np.sin(alpha), np.cos(alpha)]]
    return Rz @ Tz @ Tx @ Rx


def chain(q: np.ndarray, dh: np.ndarray) -> np.ndarray:
    """Product of the links of ``dh`` at joint values ``q`` of shape (..., n)."""
    q = np.asarray(q, dtype=float)
    T = np.broadcast_to(np.eye(4), (*q.shape[:-1], 4, 4))
    for i, (alpha, a, d, off) in enumerate(dh):
        T = T @ link(q[..., i], alpha, a, d, off)
    return T


def track_pose(origin: np.ndarray, axis: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``O_T_B(d)``: the track origin (4x4, mm) moved by ``axis * d``; d (N,) mm -> (N, 4, 4)."""
    d = np.asarray(d, dtype=float)
    T = np.broadcast_to(np.asarray(origin, dtype=float), (len(d), 4, 4)).copy()
    T[:, :3, 3] += np.asarray(axis, dtype=float) * d[:, None]
    return T


def part_pose(base: np.ndarray, dh: np.ndarray, part: np.ndarray, tbl_q: np.ndarray) -> np.ndarray:
    """``O_T_Part = O_T_Torg chain(tbl_q) Tbl_T_Part`` (mm); tbl_q (N, K) rad -> (N, 4, 4)."""
    T = np.asarray(base, dtype=float) @ chain(tbl_q, np.asarray(dh, dtype=float))
    return T @ np.asarray(part, dtype=float)


def tool_pose(cell: Mapping[str, Any], track_d: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``O_T_tool = O_T_B(d) chain(q) 6_T_tool`` (N, 4, 4), mm, from a cell.json alone.

    ``cell`` is the parsed JSON document (mm, rad); ``track_d`` (N,) mm, ``q`` (N, 6) rad,
    the robot's own joint values (``theta_i = joint_sign_i q_i + offset_i``).
    The weld point is ``stickout`` beyond the tip along the tool z axis (column 2).
    """
    O_T_B = track_pose(cell["track"]["origin"], cell["track"]["axis"], track_d)
    signs = np.asarray(cell["robot"].get("joint_sign", [1] * 6), dtype=float)
    B_T_6 = chain(signs * np.asarray(q, dtype=float), np.array(cell["robot"]["dh"], dtype=float))
    return O_T_B @ B_T_6 @ np.array(cell["robot"]["tool"], dtype=float)


def torch_in_part(
    cell: Mapping[str, Any], track_d: np.ndarray, q: np.ndarray, tbl_q: np.ndarray
) -> np.ndarray:
    """Torch tip and weld point in the part frame (N, 2, 3), mm, from a cell.json alone.

    ``cell`` is the parsed JSON document (mm, rad); ``track_d`` (N,) mm, ``q`` (N, 6) and
    ``tbl_q`` (N, K, every table joint) rad.
    """
    tip = tool_pose(cell, track_d, q)
    weld = tip[:, :3, 3] + cell["torch"]["stickout"] * tip[:, :3, 2]
    table = cell["table"]
    part_T_O = np.linalg.inv(part_pose(table["base"], table["dh"], table["part"], tbl_q))
    pts = np.stack([tip[:, :3, 3], weld], axis=1)
    return np.einsum("nij,nkj->nki", part_T_O[:, :3, :3], pts) + part_T_O[:, None, :3, 3]


def random_rotation(rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    """Random proper rotation matrices, (3, 3), or (n, 3, 3) with ``n``.

    The Q factor of a Gaussian matrix with the signs of R's diagonal taken out (uniform
    over O(3)), negated where its determinant is -1.
    """
    shape = (3, 3) if n is None else (n, 3, 3)
    q, r = np.linalg.qr(rng.normal(size=shape))
    q = q * np.sign(np.diagonal(r, axis1=-2, axis2=-1))[..., None, :]
    return np.where(np.linalg.det(q)[..., None, None] > 0, q, -q)


def wrap(x: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi]."""
    return -((-np.asarray(x) + np.pi) % (2 * np.pi) - np.pi)
