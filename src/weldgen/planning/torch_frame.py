"""The torch tip frame in the sur frame, ``Sph(beta1, beta2, r_stk)`` (Section II, Fig. 5).

Public name: :func:`sur_T_tool`. NumPy only; lengths in mm, angles in
rad. The frame, the signs of ``beta1`` and ``beta2`` and the torch axis direction are in
docs/conventions.md, "Torch / tool frame".
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.arrays import FloatArray
from ..geometry.rigid import rot_x_cs, rot_z_cs

__all__ = ["sur_T_tool"]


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
