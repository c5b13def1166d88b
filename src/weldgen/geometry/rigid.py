"""Elementary rotations and rigid transforms (NumPy): the one home of each.

Conventions (docs/conventions.md): rotations are active; a 4x4 homogeneous matrix
``X_T_Y = [X_R_Y, X_p_Y; 0 0 0 1]`` maps coordinates in frame ``Y`` to frame ``X``;
lengths in whatever unit the caller passes (mm inside weldgen), angles in rad. Every
function broadcasts over leading axes; the cosines and sines are NumPy's (``np.cos``,
``np.sin``), the same numbers as the derivation's NumPy helpers.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .arrays import FloatArray

__all__ = [
    "frame_with_z",
    "homogeneous",
    "rigid_inverse",
    "rot_x",
    "rot_x_cs",
    "rot_y_cs",
    "rot_z",
    "rot_z_cs",
    "translation",
]


# (axis, i, j): the rotation about ``axis`` has ``c`` at (i, i) and (j, j), ``-s`` at
# (i, j) and ``s`` at (j, i).
_PLANES = {"x": (0, 1, 2), "y": (1, 2, 0), "z": (2, 0, 1)}


def _rotation_cs(c: ArrayLike, s: ArrayLike, axis: str) -> FloatArray:
    c, s = np.broadcast_arrays(np.asarray(c, dtype=float), np.asarray(s, dtype=float))
    k, i, j = _PLANES[axis]
    R = np.zeros((*c.shape, 3, 3))
    R[..., k, k] = 1.0
    R[..., i, i], R[..., i, j], R[..., j, i], R[..., j, j] = c, -s, s, c
    return R


def rot_x_cs(c: ArrayLike, s: ArrayLike) -> FloatArray:
    """``Rx`` of the angle with cosine ``c`` and sine ``s``: shape ``(..., 3, 3)``."""
    return _rotation_cs(c, s, "x")


def rot_y_cs(c: ArrayLike, s: ArrayLike) -> FloatArray:
    """``Ry`` of the angle with cosine ``c`` and sine ``s``: shape ``(..., 3, 3)``."""
    return _rotation_cs(c, s, "y")


def rot_z_cs(c: ArrayLike, s: ArrayLike) -> FloatArray:
    """``Rz`` of the angle with cosine ``c`` and sine ``s``: shape ``(..., 3, 3)``."""
    return _rotation_cs(c, s, "z")


def rot_x(theta: ArrayLike) -> FloatArray:
    """``Rx(theta) = [[1, 0, 0], [0, c, -s], [0, s, c]]``, theta (...,) rad: (..., 3, 3)."""
    return rot_x_cs(np.cos(theta), np.sin(theta))


def rot_z(theta: ArrayLike) -> FloatArray:
    """``Rz(theta) = [[c, -s, 0], [s, c, 0], [0, 0, 1]]``, theta (...,) rad: (..., 3, 3)."""
    return rot_z_cs(np.cos(theta), np.sin(theta))


def homogeneous(R: ArrayLike, p: ArrayLike | None = None) -> FloatArray:
    """``[R, p; 0 0 0 1]`` from rotations ``R`` (..., 3, 3) and translations ``p``
    (..., 3) (zero when omitted): shape ``(..., 4, 4)``."""
    R = np.asarray(R, dtype=float)
    shape = R.shape[:-2] if p is None else np.broadcast_shapes(R.shape[:-2], np.shape(p)[:-1])
    T = np.zeros((*shape, 4, 4))
    T[..., :3, :3] = R
    if p is not None:
        T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def frame_with_z(direction: ArrayLike) -> FloatArray:
    """A rotation (3, 3) whose z column is the unit vector along ``direction`` (3,), its x
    column perpendicular to world x (or to world y where ``direction`` is nearly along x);
    a zero ``direction`` gives the identity (z up). Lays a cylinder or a capsule (axis z)
    along a segment."""
    z = np.asarray(direction, dtype=float)
    length = float(np.linalg.norm(z))
    if length == 0.0:
        return np.eye(3)
    z = z / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def translation(xyz: ArrayLike) -> FloatArray:
    """The pure translation by ``xyz`` (..., 3): shape ``(..., 4, 4)``."""
    xyz = np.asarray(xyz, dtype=float)
    return homogeneous(np.broadcast_to(np.eye(3), (*xyz.shape[:-1], 3, 3)), xyz)


def rigid_inverse(T: ArrayLike) -> FloatArray:
    """``inv(T) = [R^T, -R^T p; 0 0 0 1]`` of rigid transforms ``T`` (..., 4, 4), exact up
    to round-off (``R`` is taken as orthonormal; the last row is not read)."""
    T = np.asarray(T, dtype=float)
    R, p = T[..., :3, :3], T[..., :3, 3]
    out = np.zeros(T.shape)
    if T.ndim == 2:
        out[:3, :3] = R.T
        out[:3, 3] = -(R.T @ p)
    else:
        Rt = np.swapaxes(R, -1, -2)
        out[..., :3, :3] = Rt
        out[..., :3, 3] = -(Rt @ p[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out
