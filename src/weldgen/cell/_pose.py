"""Cell-file poses (``xyz`` mm + roll-pitch-yaw in degrees) as 4x4 homogeneous matrices.

Public names: :func:`pose_matrix`, :func:`rotation_rpy_deg`; the convention is in
docs/conventions.md, "Rotation and pose convention".
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..geometry.rigid import rot_x_cs, rot_y_cs, rot_z_cs

__all__ = ["pose_matrix", "rotation_rpy_deg"]


def _cos_sin_deg(angle_deg: float) -> tuple[float, float]:
    """``(cos, sin)`` of an angle in degrees, exactly 0 or ±1 at multiples of 90 degrees."""
    quarter, remainder = divmod(angle_deg, 90.0)
    if remainder == 0.0:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(quarter) % 4]
    angle = math.radians(angle_deg)
    return math.cos(angle), math.sin(angle)


def rotation_rpy_deg(roll_deg: float, pitch_deg: float, yaw_deg: float) -> np.ndarray:
    """Rotation matrix ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``.

    Parameters
    ----------
    roll_deg, pitch_deg, yaw_deg : float
        Angles about the fixed axes x, y and z, degrees; active rotations
        (docs/conventions.md, "Rotation and pose convention").

    Returns
    -------
    numpy.ndarray, shape (3, 3)

    Examples
    --------
    >>> rotation_rpy_deg(0, 0, 90)
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    cr, sr = _cos_sin_deg(roll_deg)
    cp, sp = _cos_sin_deg(pitch_deg)
    cy, sy = _cos_sin_deg(yaw_deg)
    return rot_z_cs(cy, sy) @ rot_y_cs(cp, sp) @ rot_x_cs(cr, sr) + 0.0  # no -0.0


def pose_matrix(xyz: Sequence[float], rpy_deg: Sequence[float]) -> np.ndarray:
    """Homogeneous transform of a cell-file pose.

    Parameters
    ----------
    xyz : sequence of 3 float
        Translation, mm, in the parent frame.
    rpy_deg : sequence of 3 float
        ``[roll, pitch, yaw]``, degrees; see :func:`rotation_rpy_deg`.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``[[R, xyz], [0, 0, 0, 1]]``: maps child-frame coordinates to the parent frame.
    """
    matrix = np.eye(4)
    matrix[:3, :3] = rotation_rpy_deg(*rpy_deg)
    matrix[:3, 3] = np.asarray(xyz, dtype=float) + 0.0
    return matrix
