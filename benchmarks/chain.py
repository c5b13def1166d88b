"""The seven-axis chain of a cell (track + six revolute joints + tool), in plain NumPy.

This is the benchmarks' own kinematics, shared by the pseudoinverse baseline
(``rmrc.py``) and the peer libraries' model builders (``peers.py``). It does not use
weldgen's kernels (only the plain NumPy rotations and DH link factors of
:mod:`weldgen.geometry`), so comparing it with them is a check, not a tautology.

Joint vector ``q7 = (d, theta1, ..., theta6)``: the track position ``d`` (mm) and the arm
joints (rad). Frames (docs/conventions.md): ``O`` the world, ``B`` the arm base on the track,
``O_T_B(d) = [R_o, o + u d]`` (CONTRACT.md ``[track]``), then the standard DH links
``A_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` (eq. 16, Table 1), then the
tool (``[robot] tool``, flange to torch tip). Lengths in mm, angles in rad.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from weldgen.cell import Cell, Track
from weldgen.export.cell_geometry import from_cell as geometry_of
from weldgen.geometry.arrays import FloatArray
from weldgen.geometry.dh import dh_fixed
from weldgen.geometry.rigid import homogeneous, rot_z

__all__ = [
    "Chain",
    "FloatArray",
    "pose_error",
    "rotation_vector",
]


def link_constant(alpha: float, a: float, d: float, offset: float) -> FloatArray:
    """``Rz(offset) Tz(d) Tx(a) Rx(alpha)``: the joint-independent part of a DH link (mm, rad)."""
    return homogeneous(rot_z(offset)) @ dh_fixed(alpha, a, d)


def rotation_vector(R: FloatArray) -> FloatArray:
    """The axis-angle vector (rad) of rotations ``R`` (..., 3, 3), accurate near 0 and pi."""
    R = np.asarray(R, dtype=float)
    v = 0.5 * np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    s = np.linalg.norm(v, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    angle = np.arctan2(s, c)
    small = s < 1e-12
    scale = np.where(small, 1.0, angle / np.where(small, 1.0, s))
    out = v * scale[..., None]
    near_pi = (c < -0.99) & ~small
    if np.any(near_pi):  # axis from the symmetric part, sign from v
        Rp = R[near_pi]
        B = 0.5 * (Rp + np.swapaxes(Rp, -1, -2)) - c[near_pi, None, None] * np.eye(3)
        k = np.argmax(np.linalg.norm(B, axis=-1), axis=-1)
        axis = B[np.arange(len(k)), k]
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        sign = np.sign(np.sum(axis * v[near_pi], axis=-1))
        out[near_pi] = axis * (np.where(sign == 0, 1.0, sign) * angle[near_pi])[..., None]
    return out


def pose_error(T: FloatArray, T_target: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Position error (mm) and rotation error (rad) between poses (..., 4, 4)."""
    T, T_target = np.asarray(T, dtype=float), np.asarray(T_target, dtype=float)
    dp = np.linalg.norm(T[..., :3, 3] - T_target[..., :3, 3], axis=-1)
    dR = np.swapaxes(T_target[..., :3, :3], -1, -2) @ T[..., :3, :3]
    return dp, np.linalg.norm(rotation_vector(dR), axis=-1)


@dataclass(frozen=True, eq=False)
class Chain:
    """Track + standard-DH arm + tool of one cell (mm, rad).

    Attributes
    ----------
    origin : (4, 4) ``O_T_B`` at ``d = 0``.
    axis : (3,) unit track axis ``u`` in O.
    dh : (6, 4) rows ``[alpha, a, d, offset]`` (rad, mm, mm, rad).
    tool : (4, 4) flange (frame 6) to torch tip.
    limits : (2,) track limits, mm.
    signs : (6,) joint signs: DH joint ``i`` turns by ``signs[i] * q_i`` (the robot's own
        joint values; all +1 for the WV15).
    """

    origin: FloatArray
    axis: FloatArray
    dh: FloatArray
    tool: FloatArray
    limits: FloatArray
    signs: FloatArray = dataclasses.field(default_factory=lambda: np.ones(6))

    @classmethod
    def from_cell(cls, cell: Cell) -> Chain:
        """The chain of a :class:`weldgen.cell.Cell` (already in mm and rad), read through
        :func:`weldgen.export.cell_geometry.from_cell`."""
        g = geometry_of(cell)
        return cls(
            g.track_origin, g.track_axis, g.arm_dh, g.tool, g.track_limits,
            np.asarray(g.arm_sign, dtype=float),
        )  # fmt: skip

    @property
    def constants(self) -> FloatArray:
        """``C_i = Rz(offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` for the six links, (6, 4, 4)."""
        return np.stack([link_constant(*row) for row in self.dh])

    def base(self, d: FloatArray) -> FloatArray:
        """``O_T_B(d)`` for track positions ``d`` (mm), shape ``d.shape + (4, 4)``."""
        return Track(self.origin, self.axis, self.limits).base_pose(d)

    def arm_frames(self, theta: FloatArray) -> FloatArray:
        """``B_T_i`` for i = 0..6 at the robot's arm joints ``theta`` (..., 6) (DH angle
        ``signs * theta``): shape (..., 7, 4, 4)."""
        theta = np.asarray(theta, dtype=float) * self.signs
        C = self.constants
        T = np.broadcast_to(np.eye(4), (*theta.shape[:-1], 4, 4))
        frames = [T]
        for i in range(6):
            T = T @ homogeneous(rot_z(theta[..., i])) @ C[i]
            frames.append(T)
        return np.stack(frames, axis=-3)

    def flange_in_base(self, theta: FloatArray) -> FloatArray:
        """``B_T_6(theta)`` (eq. 16), mm."""
        return self.arm_frames(theta)[..., 6, :, :]

    def fk(self, q7: FloatArray) -> FloatArray:
        """World pose of the torch tip ``O_T_B(d) B_T_6(theta) tool``, (..., 4, 4), mm."""
        q7 = np.asarray(q7, dtype=float)
        return self.base(q7[..., 0]) @ self.flange_in_base(q7[..., 1:]) @ self.tool

    def jacobian(self, q7: FloatArray) -> FloatArray:
        """Geometric Jacobian of the torch tip in O, (..., 6, 7).

        Rows: linear velocity (mm per unit joint rate) then angular velocity (rad per unit);
        columns: the track (``[u; 0]``) then joint i, ``[z_{i-1} x (p_tip - o_{i-1}); z_{i-1}]``
        with ``z_{i-1}``, ``o_{i-1}`` the axis and origin of frame i-1 in O.
        """
        q7 = np.asarray(q7, dtype=float)
        O_T_B = self.base(q7[..., 0])
        frames = O_T_B[..., None, :, :] @ self.arm_frames(q7[..., 1:])
        tip = (frames[..., 6, :, :] @ self.tool)[..., :3, 3]
        z = frames[..., :6, :3, 2]
        o = frames[..., :6, :3, 3]
        J = np.zeros((*q7.shape[:-1], 6, 7))
        J[..., :3, 0] = self.axis
        z = z * self.signs[:, None]  # joint i turns about signs[i] z_{i-1}
        J[..., :3, 1:] = np.swapaxes(np.cross(z, tip[..., None, :] - o), -1, -2)
        J[..., 3:, 1:] = np.swapaxes(z, -1, -2)
        return J

    def random_q7(self, rng: np.random.Generator, n: int) -> FloatArray:
        """``n`` joint vectors: the track uniform in its limits, the arm uniform in (-pi, pi)."""
        d = rng.uniform(self.limits[0], self.limits[1], n)
        theta = rng.uniform(-np.pi, np.pi, (n, 6))
        return np.column_stack([d, theta])
