"""Tiny symbolic rotation helpers shared by the seam, torch and table derivations.

All matrices are active rotations (they rotate vectors, columns are the rotated
frame's axes expressed in the fixed frame); angles are in radians.  Homogeneous
transforms are 4x4 with the translation in the last column.  The DH form is the
project's standard (distal) one, ``A = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha)``.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["dh_rotation", "dh_transform", "homogeneous", "rot_x", "rot_y", "rot_z"]


def rot_x(angle: sp.Expr | float) -> sp.Matrix:
    """Rotation about x by ``angle`` (rad), 3x3."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(angle: sp.Expr | float) -> sp.Matrix:
    """Rotation about y by ``angle`` (rad), 3x3."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(angle: sp.Expr | float) -> sp.Matrix:
    """Rotation about z by ``angle`` (rad), 3x3."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def homogeneous(R: sp.Matrix, p: sp.Matrix) -> sp.Matrix:
    """4x4 transform with rotation ``R`` (3x3) and translation ``p`` (3x1)."""
    T = sp.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def dh_rotation(
    theta: sp.Expr | float, alpha: sp.Expr | float, offset: sp.Expr | float = 0
) -> sp.Matrix:
    """Rotation part of a standard DH link, ``Rz(theta + offset) Rx(alpha)`` (3x3)."""
    return rot_z(theta + offset) * rot_x(alpha)


def dh_transform(
    theta: sp.Expr | float,
    d: sp.Expr | float,
    a: sp.Expr | float,
    alpha: sp.Expr | float,
    offset: sp.Expr | float = 0,
) -> sp.Matrix:
    """Standard DH link ``Rz(theta + offset) Tz(d) Tx(a) Rx(alpha)`` (4x4; mm, rad)."""
    ct, st = sp.cos(theta + offset), sp.sin(theta + offset)
    p = sp.Matrix([a * ct, a * st, d])
    return homogeneous(dh_rotation(theta, alpha, offset), p)
