"""Torch (tool) frame relative to the sur frame (Section II, Section V item 8).

Paper: Ahmad & Luo, Section II "Position and Orientation of the Torch" (the spherical
transform ``Sph(beta1, beta2, r_stk)`` of the torch tip with respect to the frame sur)
and Section V item 8 (the tilt is ``Rot(x, -beta1)``).  Lengths in mm, angles in rad.

Convention fixed here
---------------------
* The sur frame is ``[n_sur o_sur a_sur]`` at the weld point (see :mod:`.seam`):
  ``a_sur`` the outward surface normal, ``o_sur`` the travel direction.
* The torch (tool) frame's z axis is the torch axis and points from the torch tip
  TOWARD the weld point; the weld point is ``tip + stickout * z_tool``.
* ``sur_R_tool = Rz(beta2) Rx(-beta1) Rx(pi)``.  With ``beta1 = beta2 = 0`` the torch
  points straight into the surface, ``z_tool = -a_sur``.  ``beta1`` tilts the torch
  axis by ``beta1`` away from the normal in the ``o``-``a`` plane: for ``beta1 > 0``,
  ``beta2 = 0`` the tip lies ahead of the weld point along ``+o_sur``, i.e. the torch
  points back at the pool (a drag angle); ``beta1 < 0`` gives a push angle.
  ``beta2`` then rotates the whole torch about the normal ``a_sur``.
* The tip is at ``-stickout * z_tool`` from the weld point (the sur frame origin), so
  ``sur_T_tool = [[sur_R_tool, -stickout * z_tool], [0, 1]]``.

The printed paper gives no formula for ``Sph``; nothing there to correct.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from numpy.typing import NDArray

from .dh import rot_x, rot_z

__all__ = ["BETA1", "BETA2", "STICKOUT", "check_torch", "sur_R_tool", "sur_T_tool"]

BETA1 = sp.Symbol("beta1", real=True)
BETA2 = sp.Symbol("beta2", real=True)
STICKOUT = sp.Symbol("stickout", real=True)


def sur_R_tool(beta1: sp.Expr = BETA1, beta2: sp.Expr = BETA2) -> sp.ImmutableMatrix:
    """Torch orientation in the sur frame, ``Rz(beta2) Rx(-beta1) Rx(pi)`` (3x3, rad).

    Its third column is the torch axis, in sur coordinates
    ``z_tool = (sin(beta1) sin(beta2), -sin(beta1) cos(beta2), -cos(beta1))``.
    """
    return sp.ImmutableMatrix(rot_z(beta2) * rot_x(-beta1) * rot_x(sp.pi))


def sur_T_tool(
    beta1: sp.Expr = BETA1, beta2: sp.Expr = BETA2, stickout: sp.Expr = STICKOUT
) -> sp.ImmutableMatrix:
    """Torch tip frame in the sur frame, ``Sph(beta1, beta2, r_stk)`` (4x4; rad, mm).

    Parameters
    ----------
    beta1
        Tilt of the torch axis from the surface normal (rad).
    beta2
        Rotation of the torch about the surface normal (rad).
    stickout
        Tip-to-weld-point distance ``r_stk`` along the torch axis (mm).

    Returns
    -------
    sympy.ImmutableMatrix, 4x4
        Rotation :func:`sur_R_tool`; translation ``-stickout * z_tool`` (the tip), so
        that the weld point (sur origin) is ``tip + stickout * z_tool``.
    """
    Rm = sur_R_tool(beta1, beta2)
    T = sp.eye(4)
    T[:3, :3] = Rm
    T[:3, 3] = -stickout * Rm[:, 2]
    return sp.ImmutableMatrix(T)


def _np_rx(t: NDArray[np.float64]) -> NDArray[np.float64]:
    c, s, o, i = np.cos(t), np.sin(t), np.zeros_like(t), np.ones_like(t)
    return np.stack([i, o, o, o, c, -s, o, s, c], -1).reshape(*t.shape, 3, 3)


def _np_rz(t: NDArray[np.float64]) -> NDArray[np.float64]:
    c, s, o, i = np.cos(t), np.sin(t), np.zeros_like(t), np.ones_like(t)
    return np.stack([c, -s, o, s, c, o, o, o, i], -1).reshape(*t.shape, 3, 3)


def check_torch(*, seed: int = 0, n: int = 1000) -> float:
    """Max residual of :func:`sur_T_tool` at random ``beta1 in [0, 90) deg``, any ``beta2``.

    Independent numeric references: the NumPy product ``Rz(b2) Rx(-b1) Rx(pi)``; the
    line angle ``acos(|z_tool . a_sur|) = beta1``; ``z_tool . a_sur < 0`` (points
    into the surface); the weld point ``0 = tip + stickout * z_tool`` and its distance
    to the torch axis line (0) and to the tip (``stickout``); orthonormality and
    ``det = +1``.  Residuals in rad, mm (relative to stickout) and pure numbers.
    """
    rng = np.random.default_rng(seed)
    b1 = rng.uniform(0.0, 0.5 * np.pi * (1 - 1e-6), n)
    b2 = rng.uniform(-np.pi, np.pi, n)
    stk = rng.uniform(1.0, 50.0, n)
    T = sp.lambdify((BETA1, BETA2, STICKOUT), list(sur_T_tool()), modules="numpy")
    Tn = np.stack([np.broadcast_to(e, b1.shape) for e in T(b1, b2, stk)], -1).reshape(n, 4, 4)
    Rm, tip = Tn[:, :3, :3], Tn[:, :3, 3]
    ref = _np_rz(b2) @ _np_rx(-b1) @ _np_rx(np.full(n, np.pi))
    z_tool = Rm[:, :, 2]
    a_sur = np.array([0.0, 0.0, 1.0])
    cosang = np.clip(np.abs(z_tool @ a_sur), 0.0, 1.0)
    # acos is ill-conditioned near 0; compare the angle through atan2 of sin and cos.
    sinang = np.linalg.norm(np.cross(z_tool, a_sur), axis=-1)
    angle = np.arctan2(sinang, cosang)
    weld = tip + stk[:, None] * z_tool
    to_weld = -tip
    off_axis = np.linalg.norm(np.cross(to_weld, z_tool), axis=-1)
    res = [
        np.abs(Rm - ref).max(),
        np.abs(angle - b1).max(),
        float((z_tool @ a_sur >= 0).any()),
        (np.linalg.norm(weld, axis=-1) / stk).max(),
        (off_axis / stk).max(),
        np.abs(np.linalg.norm(to_weld, axis=-1) / stk - 1.0).max(),
        np.abs(np.einsum("nki,nkj->nij", Rm, Rm) - np.eye(3)).max(),
        np.abs(np.linalg.det(Rm) - 1.0).max(),
        np.abs(Tn[:, 3] - np.array([0.0, 0.0, 0.0, 1.0])).max(),
    ]
    return float(max(res))
