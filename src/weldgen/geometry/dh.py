"""Standard Denavit-Hartenberg transforms (NumPy): the one DH link and chain of weldgen.

Public names: :func:`dh_link`, :func:`dh_fixed`, :func:`dh_chain`. A DH row is
``[alpha, a, d, offset]`` (rad, mm, mm, rad) and ``A_i(q_i) = Rz(q_i + offset_i) Tz(d_i)
Tx(a_i) Rx(alpha_i)`` maps DH frame ``i`` to DH frame ``i - 1``; the form is in
docs/conventions.md, "DH form".
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .arrays import FloatArray

__all__ = ["dh_chain", "dh_fixed", "dh_link"]


def dh_link(theta: ArrayLike, alpha: float, a: float, d: float, offset: float) -> FloatArray:
    """``A(theta) = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha)``, shape ``(..., 4, 4)``.

    Parameters
    ----------
    theta : (...,)
        Joint values, rad.
    alpha, offset : float
        Twist and joint offset, rad.
    a, d : float
        Link length and link offset, mm.

    Returns
    -------
    numpy.ndarray, shape (..., 4, 4)
        DH frame ``i`` in DH frame ``i - 1``, mm.
    """
    th = np.asarray(theta, dtype=float) + offset
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(alpha), np.sin(alpha)
    A = np.zeros((*th.shape, 4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
    A[..., 3, 3] = 1.0
    return A


def dh_fixed(alpha: float, a: float, d: float) -> FloatArray:
    """The joint-independent part ``Tz(d) Tx(a) Rx(alpha)`` of a DH row, shape (4, 4).

    ``a``, ``d`` in mm, ``alpha`` in rad; ``A_i(q) = Rz(q + offset) dh_fixed(alpha, a, d)``.
    """
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[1.0, 0.0, 0.0, a], [0.0, c, -s, 0.0], [0.0, s, c, d], [0.0, 0.0, 0.0, 1.0]])


def dh_chain(q: ArrayLike, dh: ArrayLike, *, base: ArrayLike | None = None) -> FloatArray:
    """``base A_1(q_1) A_2(q_2) ... A_n(q_n)``, multiplied left to right: ``(..., 4, 4)``.

    Parameters
    ----------
    q : (..., n)
        Joint values, rad, one per DH row.
    dh : (n, 4)
        DH rows ``[alpha, a, d, offset]`` (rad, mm, mm, rad).
    base : (4, 4), optional
        The pose the chain starts from, mm (``O_T_Torg`` for the table); the identity
        when omitted, so that the result is DH frame ``n`` in DH frame ``0``.

    Returns
    -------
    (..., 4, 4)
        Homogeneous transforms, mm. With no rows, ``base`` broadcast (read-only view).
    """
    q = np.asarray(q, dtype=float)
    start = np.eye(4) if base is None else np.asarray(base, dtype=float)
    T = np.broadcast_to(start, (*q.shape[:-1], 4, 4))
    for i, (alpha, a, d, offset) in enumerate(np.asarray(dh, dtype=float)):
        T = T @ dh_link(q[..., i], alpha, a, d, offset)
    return T
