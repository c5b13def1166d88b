"""Independent numeric kinematics for tests: plain NumPy, no weldgen imports.

Tests that judge kernels or plans recompute poses with this code so that a bug
shared by the derivation and the runtime cannot hide.
"""

from __future__ import annotations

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


def wrap(x: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi]."""
    return -((-np.asarray(x) + np.pi) % (2 * np.pi) - np.pi)
