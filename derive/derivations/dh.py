"""Standard (distal) Denavit-Hartenberg transforms, symbolically.

Convention (docs/conventions.md): link ``i`` is
``A_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, and a chain is the
ordered product ``A_1 A_2 ... A_n`` (eq. 16 of the paper for the arm).
Lengths in mm, angles in rad.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

__all__ = [
    "DHRow",
    "dh_chain",
    "dh_frames_numeric",
    "dh_link_numeric",
    "dh_transform",
    "homogeneous",
    "rot_x",
    "rot_z",
]


@dataclass(frozen=True)
class DHRow:
    """One standard DH row; any field may be a SymPy expression or a number."""

    alpha: sp.Expr
    a: sp.Expr
    d: sp.Expr
    offset: sp.Expr = sp.S.Zero


def rot_z(angle: sp.Expr) -> sp.Matrix:
    """3x3 rotation about z by ``angle`` (rad)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_x(angle: sp.Expr) -> sp.Matrix:
    """3x3 rotation about x by ``angle`` (rad)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def homogeneous(R: sp.Matrix, p: sp.Matrix) -> sp.Matrix:
    """4x4 transform with rotation ``R`` (3x3) and translation ``p`` (3x1, mm)."""
    T = sp.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def dh_transform(theta: sp.Expr, row: DHRow) -> sp.Matrix:
    """4x4 link transform ``Rz(theta + offset) Tz(d) Tx(a) Rx(alpha)``.

    Written out (not multiplied) so that exact angles such as ``pi/2`` give exact
    zeros and ones.
    """
    th = theta + row.offset
    ct, st = sp.cos(th), sp.sin(th)
    ca, sa = sp.cos(row.alpha), sp.sin(row.alpha)
    return sp.Matrix(
        [
            [ct, -st * ca, st * sa, row.a * ct],
            [st, ct * ca, -ct * sa, row.a * st],
            [0, sa, ca, row.d],
            [0, 0, 0, 1],
        ]
    )


def dh_chain(thetas: Sequence[sp.Expr], rows: Sequence[DHRow]) -> list[sp.Matrix]:
    """Cumulative transforms ``0_T_i`` for ``i = 1..n`` of a DH chain (eq. 16).

    Returns a list whose last element is the whole chain ``0_T_n``.
    """
    if len(thetas) != len(rows):
        raise ValueError(f"{len(thetas)} joint variables for {len(rows)} DH rows")
    out: list[sp.Matrix] = []
    T = sp.eye(4)
    for theta, row in zip(thetas, rows, strict=True):
        T = (T * dh_transform(theta, row)).applyfunc(sp.expand_trig)
        out.append(T)
    return out


def dh_link_numeric(theta: float, alpha: float, a: float, d: float) -> np.ndarray:
    """The standard DH link ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` in floats (4x4, mm), in
    its textbook closed form: the numeric checks' counterpart of :func:`dh_transform`."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_frames_numeric(rows: Sequence[Sequence[float]], theta: Sequence[float]) -> list[np.ndarray]:
    """``0_T_i`` for ``i = 0..n`` (``0_T_0 = I``) of the numeric DH ``rows``
    ``(alpha, a, d, offset)`` at joint angles ``theta`` (the offsets are added); joint ``i``
    (0-based) turns about the z axis of ``frames[i]``."""
    out = [np.eye(4)]
    for (alpha, a, d, offset), th in zip(rows, theta, strict=True):
        out.append(out[-1] @ dh_link_numeric(th + offset, alpha, a, d))
    return out
