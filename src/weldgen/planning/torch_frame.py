"""The torch (tool) frame relative to the sur frame: ``Sph(beta1, beta2, r_stk)`` (Section II).

Convention (docs/conventions.md, "Torch / tool frame"; derived in
``weldgen_derive.derivations.torch_frame``): the tool frame's z axis is the torch axis,
pointing from the torch tip toward the weld point, and the weld point is
``tip + stickout * z_tool``.  In the sur frame
``[n_sur o_sur a_sur]``:

    ``sur_R_tool = Rz(beta2) Rx(-beta1) Rx(pi)``,  ``tip = -stickout * z_tool``,

so ``beta1 = beta2 = 0`` points the torch straight into the surface (``z_tool = -a_sur``);
``beta1`` is the angle between the torch axis line and the surface normal, positive
``beta1`` puts the tip ahead of the weld point along ``+o_sur`` (a drag angle, Section V
item 8's ``Rot(x, -beta1)``), and ``beta2`` turns the torch about the normal.
NumPy only; lengths in mm, angles in rad.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..cell import Torch
from ..geometry.rigid import rot_x_cs, rot_z_cs

__all__ = ["sur_T_tool", "torch_pose"]

FloatArray = NDArray[np.float64]


def sur_T_tool(beta1: float, beta2: float, stickout: float) -> FloatArray:
    """Torch tip frame in the sur frame, ``Sph(beta1, beta2, r_stk)``, shape (4, 4).

    Parameters
    ----------
    beta1
        Tilt of the torch axis from the surface normal, rad.
    beta2
        Rotation of the torch about the normal, rad.
    stickout
        Tip-to-weld-point distance along the torch axis, mm.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        Rotation ``Rz(beta2) Rx(-beta1) Rx(pi)``, whose third column is
        ``z_tool = (sin b1 sin b2, -sin b1 cos b2, -cos b1)``; translation ``-stickout z_tool``.

    Examples
    --------
    >>> sur_T_tool(0.0, 0.0, 15.0)[:3, 2:]
    array([[ 0.,  0.],
           [ 0.,  0.],
           [-1., 15.]])
    """
    c1, s1, c2, s2 = math.cos(beta1), math.sin(beta1), math.cos(beta2), math.sin(beta2)
    rx_flip = rot_x_cs(-c1, s1)  # Rx(-b1) Rx(pi) = Rx(pi - b1)
    T = np.eye(4)
    T[:3, :3] = rot_z_cs(c2, s2) @ rx_flip + 0.0
    T[:3, 3] = -stickout * T[:3, 2] + 0.0
    return T


def torch_pose(O_T_sur: FloatArray, torch: Torch) -> FloatArray:
    """World pose of the torch tip ``O_T_tool = O_T_sur sur_T_tool``, shape (..., 4, 4), mm.

    Parameters
    ----------
    O_T_sur : (..., 4, 4)
        The sur frame at the weld point in the world O.
    torch
        The cell's torch (``beta1``, ``beta2`` rad, ``stickout`` mm).
    """
    return np.asarray(O_T_sur, dtype=float) @ sur_T_tool(torch.beta1, torch.beta2, torch.stickout)
