"""The ortho-parallel spherical-wrist (OPW) class: membership and parameters (NumPy).

Public names: :class:`OPWParameters`, :class:`NotInClassError`, :func:`opw_from_dh`,
:func:`opw_from_axes`, :func:`opw_dh_rows`, :data:`ANGLE_TOL`, :data:`LENGTH_TOL`,
:data:`OPW_THETA0`. The class, the conventions and how the parameters are read off the
joint axes are in docs/opw.md ("The class", "Parameters and conventions").

In short: the robot's joint values ``q`` map to the OPW chain's by
``q_opw_i = signs[i] * q_i - offsets[i]``; the OPW chain is the generic DH chain of
:func:`opw_dh_rows`; its base frame is the frame the axes are given in (DH frame 0, z
along joint 1's axis, origin on it) and its flange frame is the given flange frame (DH
frame 6). Lengths in mm, angles in rad.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .dh import dh_chain, dh_link

__all__ = [
    "ANGLE_TOL",
    "LENGTH_TOL",
    "OPW_THETA0",
    "NotInClassError",
    "OPWParameters",
    "opw_dh_rows",
    "opw_from_axes",
    "opw_from_dh",
]

#: rad: the largest departure from perpendicular or parallel that is accepted.
ANGLE_TOL = 1e-6
#: mm: the largest distance accepted for axes that must meet and points that must be on
#: an axis; lengths below it count as zero.
LENGTH_TOL = 1e-6

#: The OPW chain's DH angle offsets: ``theta_i = q_opw_i + OPW_THETA0[i]``.
OPW_THETA0 = (0.0, -np.pi / 2, -np.pi / 2, 0.0, 0.0, np.pi)


class NotInClassError(ValueError):
    """The arm is not ortho-parallel with a spherical wrist.

    ``prop`` names the failing property (``"joint_count"``, ``"base_z_along_j1"``,
    ``"base_on_j1"``, ``"j1_perp_j2"``, ``"j2_par_j3"``, ``"j2_j3_distinct"``,
    ``"j3_perp_j4"``, ``"j4_perp_j5"``, ``"j5_perp_j6"``, ``"wrist_meets"``,
    ``"flange_on_j6"``, ``"flange_z_along_j6"``, ``"forearm_length"``); ``amount`` is by
    how much, in ``unit`` (``"deg"``, ``"mm"`` or ``"joints"``). The message says both.
    """

    def __init__(self, prop: str, amount: float, unit: str, message: str) -> None:
        super().__init__(message)
        self.prop = prop
        self.amount = amount
        self.unit = unit


@dataclass(frozen=True)
class OPWParameters:
    """The OPW description of an arm: lengths ``a1 .. c4`` in mm, ``offsets`` in rad,
    ``signs`` +-1; ``q_opw_i = signs[i] * q_i - offsets[i]``."""

    a1: float
    a2: float
    b: float
    c1: float
    c2: float
    c3: float
    c4: float
    offsets: tuple[float, ...]
    signs: tuple[int, ...]

    @property
    def L2(self) -> float:
        """mm: distance between the axes of joints 2 and 3 (``c2``)."""
        return self.c2

    @property
    def L3(self) -> float:
        """mm: distance from the wrist centre to joint 3's axis, ``sqrt(a2^2 + c3^2)``."""
        return float(np.hypot(self.a2, self.c3))

    @property
    def C(self) -> float:
        """mm: the default ``C = (L2 + L3)/2`` of the redundancy resolution."""
        return (self.L2 + self.L3) / 2

    @property
    def lengths(self) -> tuple[float, ...]:
        """``(a1, a2, b, c1, c2, c3, c4)``, mm."""
        return (self.a1, self.a2, self.b, self.c1, self.c2, self.c3, self.c4)

    def to_opw(self, q: ArrayLike) -> np.ndarray:
        """Robot joint values (..., 6) -> OPW joint values, rad."""
        return np.asarray(self.signs) * np.asarray(q, dtype=float) - np.asarray(self.offsets)

    def to_robot(self, q_opw: ArrayLike) -> np.ndarray:
        """OPW joint values (..., 6) -> robot joint values (not wrapped), rad."""
        return np.asarray(self.signs) * (np.asarray(q_opw, dtype=float) + np.asarray(self.offsets))


def opw_dh_rows(p: OPWParameters | Sequence[float]) -> np.ndarray:
    """The generic OPW chain as DH rows ``(alpha, a, d, theta0)`` (6, 4), in ``q_opw``.

    ``p`` is an :class:`OPWParameters` or ``(a1, a2, b, c1, c2, c3, c4)`` (mm). The
    robot's own rows are these with ``theta0 - offsets`` in the last column and signs
    ``p.signs``.
    """
    lengths = p.lengths if isinstance(p, OPWParameters) else tuple(p)
    a1, a2, b, c1, c2, c3, c4 = (float(v) for v in lengths)
    h = np.pi / 2
    t0 = OPW_THETA0
    return np.array(
        [
            [-h, a1, c1, t0[0]],
            [0.0, c2, b, t0[1]],
            [-h, -a2, 0.0, t0[2]],
            [h, 0.0, c3, t0[3]],
            [-h, 0.0, 0.0, t0[4]],
            [0.0, 0.0, c4, t0[5]],
        ]
    )


# -- line geometry --------------------------------------------------------------------


def _angle_between_lines(u: np.ndarray, v: np.ndarray) -> float:
    """rad in [0, pi/2]: the angle between two lines of directions ``u``, ``v``."""
    return float(np.arctan2(np.linalg.norm(np.cross(u, v)), abs(np.dot(u, v))))


def _line_distance(p: np.ndarray, u: np.ndarray, q: np.ndarray, v: np.ndarray) -> float:
    """mm: the distance between the lines ``p + t u`` and ``q + s v`` (unit u, v)."""
    n = np.cross(u, v)
    if np.linalg.norm(n) < 1e-12:
        return float(np.linalg.norm(np.cross(q - p, u)))
    return float(abs(np.dot(q - p, n)) / np.linalg.norm(n))


def _closest_points(
    p: np.ndarray, u: np.ndarray, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The feet of the common normal of two non-parallel lines (unit u, v)."""
    w = p - q
    uv = np.dot(u, v)
    den = 1.0 - uv**2
    t = (uv * np.dot(v, w) - np.dot(u, w)) / den
    s = (np.dot(v, w) - uv * np.dot(u, w)) / den
    return p + t * u, q + s * v


def _project(x: np.ndarray, p: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The projection of the point ``x`` on the line ``p + t u`` (unit u)."""
    return p + np.dot(x - p, u) * u


def _nearest_point(points: Sequence[np.ndarray], dirs: Sequence[np.ndarray]) -> np.ndarray:
    """The point with the least sum of squared distances to the lines (least squares)."""
    M = sum(np.eye(3) - np.outer(u, u) for u in dirs)
    r = sum((np.eye(3) - np.outer(u, u)) @ p for p, u in zip(points, dirs, strict=True))
    return np.linalg.solve(M, r)


def _refuse(prop: str, amount: float, unit: str, what: str) -> NotInClassError:
    fmt = f"{amount:.3g}" if unit == "deg" else f"{amount:.4g}"
    return NotInClassError(prop, amount, unit, f"{what}: {fmt} {unit}")


def _wrap(x: float) -> float:
    """rad to (-pi, pi]."""
    return float(-((-x + np.pi) % (2 * np.pi) - np.pi))


def _rz(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _ry(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def _signs(signs: Sequence[int] | ArrayLike | None) -> tuple[int, ...]:
    s = tuple(int(v) for v in np.asarray(signs if signs is not None else (1,) * 6).ravel())
    if len(s) != 6 or any(v not in (1, -1) for v in s):
        raise ValueError(f"joint signs must be six values of +1 or -1, got {list(s)}")
    return s


# -- the check ------------------------------------------------------------------------


def opw_from_dh(
    rows: ArrayLike,
    signs: Sequence[int] | ArrayLike | None = None,
    *,
    angle_tol: float = ANGLE_TOL,
    length_tol: float = LENGTH_TOL,
) -> OPWParameters:
    """Check that the DH chain is in the OPW class and return its OPW parameters.

    Parameters
    ----------
    rows : (n, 4)
        Standard DH rows ``(alpha rad, a mm, d mm, theta_off rad)``,
        ``A_i = Rz(s_i q_i + theta_off_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``.
    signs : (6,) of +-1, optional
        ``s_i``; default all +1.
    angle_tol, length_tol
        rad and mm: the limits of "perpendicular"/"parallel" and "meet"/"on the axis".

    Raises
    ------
    NotInClassError
        The first property that fails and by how much (``n != 6`` included).
    ValueError
        ``rows`` is not (n, 4), or ``signs`` are not six values of +-1.
    """
    rows_a = np.asarray(rows, dtype=float)
    if rows_a.ndim != 2 or rows_a.shape[1] != 4:
        raise ValueError(
            f"DH rows must be (alpha, a, d, offset) quadruples, got shape {rows_a.shape}"
        )
    n = rows_a.shape[0]
    if n != 6:
        raise NotInClassError(
            "joint_count", n, "joints", f"the class needs 6 revolute joints, the DH table has {n}"
        )
    s = _signs(signs)
    frames = [np.eye(4)]
    for alpha, a, d, offset in rows_a:
        frames.append(frames[-1] @ dh_link(0.0, alpha, a, d, offset))
    params = opw_from_axes(
        [T[:3, 3] for T in frames[:6]],
        [T[:3, 2] for T in frames[:6]],
        frames[6],
        signs=s,
        x1=frames[1][:3, 0],
        angle_tol=angle_tol,
        length_tol=length_tol,
    )
    _verify_dh(params, rows_a, s, angle_tol, length_tol)
    return params


def _front(
    j2: np.ndarray,
    z_b: np.ndarray,
    points: Sequence[np.ndarray],
    x1: ArrayLike | None,
    length_tol: float,
) -> np.ndarray:
    """The base x axis where joints 1 and 2 meet: ``+-(j2 x z_b)``, the sign putting the
    first of ``points`` off joint 1's axis in front (positive x), else ``x1``'s."""
    x_b = np.cross(j2, z_b)
    x_b = x_b / np.linalg.norm(x_b)
    for p in points:
        ahead = float(np.dot(p, x_b))
        if abs(ahead) > length_tol:
            return x_b if ahead > 0 else -x_b
    if x1 is not None and float(np.dot(np.asarray(x1, dtype=float), x_b)) < 0:
        return -x_b
    return x_b


def opw_from_axes(
    points: ArrayLike,
    directions: ArrayLike,
    flange: ArrayLike,
    *,
    signs: Sequence[int] | ArrayLike | None = None,
    x1: ArrayLike | None = None,
    angle_tol: float = ANGLE_TOL,
    length_tol: float = LENGTH_TOL,
) -> OPWParameters:
    """Check that six joint axes and a flange frame make an OPW arm; return its parameters.

    Everything is at the robot's zero (``q = 0``) and in the base frame, which becomes the
    OPW base frame: its z axis must be along joint 1's axis and its origin on it.

    Parameters
    ----------
    points : (6, 3)
        A point on each joint's axis, mm.
    directions : (6, 3)
        Each axis's direction (normalised here); the robot's joint ``i`` turns by
        ``signs[i] * q_i`` about it, right-handed.
    flange : (4, 4)
        The flange frame at the robot's zero, mm.
    signs : (6,) of +-1, optional
        Default all +1 (a URDF chain: the axes are the URDF's).
    x1 : (3,), optional
        When joints 1 and 2 meet (``a1 = 0``) the base x axis is the normal of joints 1
        and 2 on the side of the wrist centre at the robot's zero (else of the foot of the
        wrist centre on joint 3's axis): the arm's front, the same in every spelling of
        the arm. ``x1`` (:func:`opw_from_dh` passes DH ``x1``) decides only where both
        are on joint 1's axis; default the sign that makes joint 2's direction ``+y_b``.
    angle_tol, length_tol
        rad and mm (as :func:`opw_from_dh`).

    Raises
    ------
    NotInClassError
        The first property that fails and by how much.
    ValueError
        Wrong shapes, a zero direction, or bad signs.
    """
    pt = [np.asarray(p, dtype=float) for p in np.asarray(points, dtype=float)]
    raw = np.asarray(directions, dtype=float)
    F = np.asarray(flange, dtype=float)
    if len(pt) != 6 or raw.shape != (6, 3) or F.shape != (4, 4) or pt[0].shape != (3,):
        raise ValueError("opw_from_axes needs six points, six directions (3,) and a 4x4 flange")
    norms = np.linalg.norm(raw, axis=1)
    if not (norms > 1e-12).all():
        raise ValueError("joint axis directions must not be zero")
    ax = list(raw / norms[:, None])
    s = _signs(signs)
    deg = np.degrees
    z_b = np.array([0.0, 0.0, 1.0])
    o6, z6 = F[:3, 3], F[:3, 2]

    dev = _angle_between_lines(ax[0], z_b)
    if dev > angle_tol:
        raise _refuse(
            "base_z_along_j1", deg(dev), "deg", "the base z axis is not along joint 1's axis"
        )
    off = float(np.linalg.norm(np.cross(-pt[0], ax[0])))
    if off > length_tol:
        raise _refuse("base_on_j1", off, "mm", "the base origin is not on joint 1's axis")

    def perp(i: int, j: int, prop: str) -> None:
        dev = abs(np.pi / 2 - _angle_between_lines(ax[i - 1], ax[j - 1]))
        if dev > angle_tol:
            raise _refuse(prop, deg(dev), "deg", f"joint {i} is not perpendicular to joint {j}")

    perp(1, 2, "j1_perp_j2")
    dev = _angle_between_lines(ax[1], ax[2])
    if dev > angle_tol:
        raise _refuse("j2_par_j3", deg(dev), "deg", "joint 2 is not parallel to joint 3")
    c2 = _line_distance(pt[1], ax[1], pt[2], ax[2])
    if c2 <= length_tol:
        raise NotInClassError(
            "j2_j3_distinct",
            c2,
            "mm",
            f"joints 2 and 3 are on one line: their axes are {c2:.4g} mm apart",
        )
    perp(4, 5, "j4_perp_j5")
    perp(5, 6, "j5_perp_j6")
    pairs = ((4, 5), (5, 6), (4, 6))
    gaps = [_line_distance(pt[i - 1], ax[i - 1], pt[j - 1], ax[j - 1]) for i, j in pairs]
    worst = int(np.argmax(gaps))
    if gaps[worst] > length_tol:
        i, j = pairs[worst]
        raise NotInClassError(
            "wrist_meets",
            gaps[worst],
            "mm",
            "the axes of joints 4, 5 and 6 do not meet: closest distance "
            f"{gaps[worst]:.4g} mm (between the axes of joints {i} and {j})",
        )
    perp(3, 4, "j3_perp_j4")
    W = _nearest_point(pt[3:6], ax[3:6])
    dev = _angle_between_lines(z6, ax[5])
    if dev > angle_tol:
        raise _refuse(
            "flange_z_along_j6", deg(dev), "deg", "the flange z axis is not along joint 6's axis"
        )
    off_axis = float(np.linalg.norm(np.cross(o6 - W, ax[5])))
    if off_axis > length_tol:
        raise _refuse("flange_on_j6", off_axis, "mm", "the flange origin is not on joint 6's axis")

    # Base: x_b along the common normal from joint 1 to joint 2.
    O1, O2 = _closest_points(pt[0], ax[0], pt[1], ax[1])
    a1 = float(np.linalg.norm(O2 - O1))
    if a1 > length_tol:
        x_b = (O2 - O1) / a1
    else:
        a1 = 0.0
        x_b = _front(ax[1], z_b, (W, _project(W, pt[2], ax[2])), x1, length_tol)
    y_b = np.cross(z_b, x_b)
    c1 = float(np.dot(O1, z_b))
    b = float(np.dot(W - O2, y_b))
    # Upper arm: from joint 2's axis to joint 3's, in the plane normal to y_b.
    n23 = _project(O2, pt[2], ax[2]) - O2
    c2 = float(np.linalg.norm(n23))
    # Forearm: W - P = a2 e + c3 f with P the projection of W on joint 3's axis.
    P = _project(W, pt[2], ax[2])
    along = float(np.dot(W - P, ax[3]))
    sigma4 = -1.0 if along < -length_tol else 1.0
    f = sigma4 * ax[3]
    e = np.cross(y_b, f)
    c3 = float(np.dot(W - P, f))
    a2 = float(np.dot(W - P, e))
    forearm = float(np.hypot(a2, c3))
    if forearm <= length_tol:
        raise NotInClassError(
            "forearm_length",
            forearm,
            "mm",
            f"the wrist centre is on joint 3's axis: L3 = {forearm:.4g} mm",
        )
    c4 = float(np.dot(o6 - W, z6))

    # The OPW joint values of the robot's zero pose. Joint 5's OPW axis is the direction
    # about which the robot's own q5 turns positive: of the two OPW descriptions of one
    # wrist ((q4, q5, q6) and (q4 + pi, -q5, q6 + pi)) the one that depends on the robot
    # alone, not on how its DH rows or URDF spell the axis (joint 5's OPW sign is +1).
    g = s[4] * ax[4]
    sigma5 = float(s[4])
    q0 = np.zeros(6)
    q0[0] = np.arctan2(x_b[1], x_b[0])
    q0[1] = np.arctan2(np.dot(n23, x_b), np.dot(n23, z_b))
    q23 = np.arctan2(np.dot(f, x_b), np.dot(f, z_b))
    q0[2] = q23 - q0[1]
    q0[3] = np.arctan2(-np.dot(g, e), np.dot(g, y_b))
    # Joint 5 from the flange origin's direction (exact positions when the flange z axis
    # is tilted within angle_tol, as in a URDF with rounded angles), else from z6.
    reach6 = o6 - W
    a6 = np.sign(c4) * reach6 / abs(c4) if abs(c4) > length_tol else z6
    q0[4] = np.arctan2(np.dot(a6, np.cross(g, f)), np.dot(a6, f))
    R05 = _rz(q0[0]) @ _ry(q23) @ _rz(q0[3]) @ _ry(q0[4])
    M = R05.T @ F[:3, :3]
    q0[5] = np.arctan2(M[1, 0], M[0, 0])
    sigma = (
        np.sign(np.dot(ax[0], z_b)),
        np.sign(np.dot(ax[1], y_b)),
        np.sign(np.dot(ax[2], y_b)),
        sigma4,
        sigma5,
        np.sign(np.dot(ax[5], z6)),
    )
    a1, a2, b, c1, c2, c3, c4 = (
        0.0 if abs(v) <= length_tol else v for v in (a1, a2, b, c1, c2, c3, c4)
    )
    params = OPWParameters(
        a1, a2, b, c1, c2, c3, c4,
        offsets=tuple(_wrap(-v) for v in q0),
        signs=tuple(int(sg * si) for sg, si in zip(sigma, s, strict=True)),
    )  # fmt: skip
    _verify_axes(params, pt, ax, s, F, angle_tol, length_tol)
    return params


def _tolerance(params: OPWParameters, angle_tol: float, length_tol: float) -> tuple[float, float]:
    scale = float(np.abs(params.lengths).sum()) + 1.0
    return scale, 10 * (length_tol + angle_tol * scale) + 1e-9 * scale


def _pose_error(A: np.ndarray, B: np.ndarray, scale: float) -> float:
    """The largest position difference plus ``scale`` times the largest rotation one."""
    dp = np.abs(A[..., :3, 3] - B[..., :3, 3]).max()
    return float(dp + scale * np.abs(A[..., :3, :3] - B[..., :3, :3]).max())


#: Seeded random joint values (rad) at which the result is verified.
_CHECK_Q = np.random.default_rng(0).uniform(-np.pi, np.pi, (8, 6))


def _verify_dh(
    p: OPWParameters, rows: np.ndarray, s: tuple[int, ...], angle_tol: float, length_tol: float
) -> None:
    """The OPW chain of ``p`` equals the DH chain at seeded random joint values."""
    scale, tol = _tolerance(p, angle_tol, length_tol)
    T_dh = dh_chain(np.asarray(s) * _CHECK_Q, rows)
    err = _pose_error(T_dh, dh_chain(p.to_opw(_CHECK_Q), opw_dh_rows(p)), scale)
    if err > tol:
        raise AssertionError(f"OPW parameters do not reproduce the DH chain: {err:.3g} mm")


def _axis_rotation(point: np.ndarray, u: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """The rigid motions (..., 4, 4) turning by ``angle`` (...,) about the line
    ``point + t u`` (unit u)."""
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    angle = np.asarray(angle, dtype=float)[..., None, None]
    R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)
    T = np.zeros((*R.shape[:-2], 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = point - R @ point
    T[..., 3, 3] = 1.0
    return T


def _verify_axes(
    p: OPWParameters,
    pt: list[np.ndarray],
    ax: list[np.ndarray],
    s: tuple[int, ...],
    F: np.ndarray,
    angle_tol: float,
    length_tol: float,
) -> None:
    """The OPW chain of ``p`` equals the screw product of the axes at random joint values
    (``T(q) = M_1(q_1) ... M_6(q_6) F``, each ``M_i`` the turn about axis ``i`` at zero)."""
    scale, tol = _tolerance(p, angle_tol, length_tol)
    T = np.broadcast_to(np.eye(4), (len(_CHECK_Q), 4, 4))
    for i in range(6):
        T = T @ _axis_rotation(pt[i], ax[i], s[i] * _CHECK_Q[:, i])
    err = _pose_error(T @ F, dh_chain(p.to_opw(_CHECK_Q), opw_dh_rows(p)), scale)
    if err > tol:
        raise AssertionError(f"OPW parameters do not reproduce the joint axes: {err:.3g} mm")
