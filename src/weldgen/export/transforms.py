"""Rotation conversions for the exports (NumPy, no weldgen kernels); the rotations,
translations and DH links themselves are :mod:`weldgen.geometry`'s.

Conventions (docs/conventions.md): 4x4 homogeneous matrices ``X_T_Y`` map coordinates in
``Y`` to ``X``; standard DH ``A_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``
with rows ``[alpha, a, d, offset]`` (rad, mm, mm, rad), whose whole chain is
:func:`weldgen.geometry.dh.dh_chain` (the URDF splits each row into its ``Rz`` and the
constant :func:`weldgen.geometry.dh.dh_fixed`); roll-pitch-yaw means
``R = Rz(yaw) Ry(pitch) Rx(roll)``, the cell file's and URDF's convention alike.
Lengths are whatever the caller passes (mm inside weldgen); angles are radians.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["quaternion", "rpy"]


def rpy(R: np.ndarray) -> tuple[float, float, float]:
    """``(roll, pitch, yaw)`` rad with ``Rz(yaw) Ry(pitch) Rx(roll) = R`` (3x3 rotation).

    Yaw is taken from the first column, then roll and pitch from ``Rz(-yaw) R``, so the
    angles recompose ``R`` to rounding error even at pitch = +-90 deg (gimbal lock, where
    yaw is set to 0 and roll carries the whole turn about the vertical).
    """
    R = np.asarray(R, dtype=float)[:3, :3]
    gimbal_lock = math.hypot(R[0, 0], R[1, 0]) < 1e-12
    yaw = 0.0 if gimbal_lock else math.atan2(R[1, 0], R[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    Rp = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]) @ R  # = Ry(pitch) Rx(roll)
    pitch = math.atan2(-Rp[2, 0], Rp[0, 0])
    roll = math.atan2(-Rp[1, 2], Rp[1, 1])
    return roll + 0.0, pitch + 0.0, yaw + 0.0


def quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion ``(w, x, y, z)`` of a 3x3 rotation, ``w >= 0`` (Shepperd's method)."""
    R = np.asarray(R, dtype=float)[:3, :3]
    tr = float(np.trace(R))
    candidates = [tr, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        w = math.sqrt(max(1.0 + tr, 0.0)) / 2
        x = (R[2, 1] - R[1, 2]) / (4 * w)
        y = (R[0, 2] - R[2, 0]) / (4 * w)
        z = (R[1, 0] - R[0, 1]) / (4 * w)
    else:
        i, j, m = (k - 1), k % 3, (k + 1) % 3
        v = [0.0, 0.0, 0.0]
        v[i] = math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[m, m], 0.0)) / 2
        v[j] = (R[j, i] + R[i, j]) / (4 * v[i])
        v[m] = (R[m, i] + R[i, m]) / (4 * v[i])
        w = (R[m, j] - R[j, m]) / (4 * v[i])
        x, y, z = v
    if w < 0:
        w, x, y, z = -w, -x, -y, -z
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return w / n + 0.0, x / n + 0.0, y / n + 0.0, z / n + 0.0
