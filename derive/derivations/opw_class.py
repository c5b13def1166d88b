"""The ortho-parallel spherical-wrist (OPW) class, decided from a numeric DH chain.

An arm is in the class when it has six revolute joints, joint 1 is perpendicular to
joint 2, joint 2 is parallel to joint 3 (and not on the same line), joint 3 is
perpendicular to joint 4, and the wrist is spherical and orthogonal: the axes of
joints 4, 5 and 6 meet in one point (the wrist centre), joint 4 perpendicular to 5
and 5 perpendicular to 6; the flange frame (DH frame 6) has its origin on joint 6's
axis and its z axis along it. Such an arm is described exactly by the seven OPW
parameters ``a1, a2, b, c1, c2, c3, c4`` of Brandstoetter, Angerer and Hofbaur (2014)
plus one sign and one offset per joint (docs/opw.md).

Input convention (the catalogue's, ``../shared/arms/catalogue.md`` section 0): six
standard DH rows ``(alpha, a, d, theta_off)`` (rad, mm, mm, rad) and signs ``s_i``,
``T = prod_i Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` with ``theta_i = s_i q_i +
theta_off_i`` and ``q_i`` the robot's own joint value.

Output convention (``opw_kinematics``): the OPW joint value is
``q_opw_i = sign_i q_i - offset_i``, and the OPW chain is the generic DH chain of
:func:`weldgen_derive.derivations.opw.opw_rows` (at ``q_opw = 0`` the arm points
straight up, the flange frame parallel to the base). The OPW base frame is DH frame 0
(z along joint 1's axis); the OPW flange frame is DH frame 6.

How the parameters are read off the chain (all at the robot's zero, ``q = 0``; joint
``i``'s axis is the z axis of DH frame ``i - 1`` through that frame's origin):

* ``x_b``: the common normal from joint 1's axis to joint 2's, or DH frame 1's x axis
  when the two axes meet (``a1 = 0``); ``y_b = z_b x x_b``. ``a1 >= 0`` is the length
  of that normal, ``c1`` the height of its foot on joint 1's axis;
* the wrist centre ``W``: the point nearest the axes of joints 4, 5 and 6 (least
  squares); ``b = (W - O2).y_b`` with ``O2`` the foot of the normal on joint 2's axis;
* ``c2 > 0``: the distance between the axes of joints 2 and 3 (``L2``);
* the forearm direction ``f``: joint 4's axis, pointed from joint 3's axis towards
  ``W``; ``c3 = (W - P).f >= 0`` and ``a2 = (W - P).(y_b x f)`` with ``P`` the
  projection of ``W`` on joint 3's axis (so ``L3 = sqrt(a2^2 + c3^2)``);
* ``c4 = (o6 - W).z6`` along the flange z axis;
* each joint's sign is ``s_i`` times +-1 as its DH axis agrees with the OPW axis
  (``z_b``, ``y_b``, ``y_b``, ``f``, joint 5's DH axis, ``z6``), and each offset is minus
  the OPW joint value of the robot's zero pose.

Tolerances (keyword arguments): :data:`ANGLE_TOL` rad for "perpendicular" and
"parallel", :data:`LENGTH_TOL` mm for "meet", "on the axis" and for the zero-length
tie breaks; a returned length shorter than :data:`LENGTH_TOL` is exactly 0 (so that a
``b = 0`` arm has ``rho^2 - b^2 = rho^2`` exactly). The result is verified: the OPW
chain with the returned parameters reproduces the DH chain at random joint values (else
``AssertionError``: a bug here, not the user's arm).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .dh import dh_frames_numeric

__all__ = [
    "ANGLE_TOL",
    "LENGTH_TOL",
    "OPW_THETA0",
    "NotInClassError",
    "OPWParameters",
    "opw_dh_rows",
    "opw_from_dh",
]

#: rad: the largest departure from perpendicular or parallel that is accepted.
ANGLE_TOL = 1e-6
#: mm: the largest distance accepted for axes that must meet and points that must be on
#: an axis; lengths below it count as zero in the direction tie breaks.
LENGTH_TOL = 1e-6

#: The OPW chain's DH angle offsets: ``theta_i = q_opw_i + OPW_THETA0[i]`` (catalogue section 0).
OPW_THETA0 = (0.0, -np.pi / 2, -np.pi / 2, 0.0, 0.0, np.pi)


class NotInClassError(ValueError):
    """The arm is not ortho-parallel with a spherical wrist.

    ``prop`` names the failing property (``"joint_count"``, ``"j1_perp_j2"``,
    ``"j2_par_j3"``, ``"j2_j3_distinct"``, ``"j3_perp_j4"``, ``"j4_perp_j5"``,
    ``"j5_perp_j6"``, ``"wrist_meets"``, ``"flange_on_j6"``, ``"flange_z_along_j6"``,
    ``"forearm_length"``); ``amount`` is by how much (deg, mm or a count) and ``unit``
    its unit. The message says both.
    """

    def __init__(self, prop: str, amount: float, unit: str, message: str) -> None:
        super().__init__(message)
        self.prop = prop
        self.amount = amount
        self.unit = unit


@dataclass(frozen=True)
class OPWParameters:
    """The OPW description of an arm: lengths in mm, offsets in rad.

    ``q_opw_i = signs[i] * q_i - offsets[i]`` maps the robot's joint values ``q`` to
    the OPW chain's (:func:`opw_dh_rows`); its inverse is
    ``q_i = signs[i] * (q_opw_i + offsets[i])``.
    """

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

    def to_opw(self, q: np.ndarray) -> np.ndarray:
        """Robot joint values (..., 6) -> OPW joint values."""
        return np.asarray(self.signs) * np.asarray(q, dtype=float) - np.asarray(self.offsets)

    def to_robot(self, q_opw: np.ndarray) -> np.ndarray:
        """OPW joint values (..., 6) -> robot joint values (not wrapped)."""
        return np.asarray(self.signs) * (np.asarray(q_opw, dtype=float) + np.asarray(self.offsets))


def opw_dh_rows(p: OPWParameters | Sequence[float]) -> np.ndarray:
    """The generic OPW chain as DH rows ``(alpha, a, d, theta0)`` (6, 4), in q_opw.

    ``p`` is an :class:`OPWParameters` or ``(a1, a2, b, c1, c2, c3, c4)``. The same
    rows as :func:`weldgen_derive.derivations.opw.opw_rows` (section 0 of the catalogue).
    """
    if isinstance(p, OPWParameters):
        p = (p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4)
    a1, a2, b, c1, c2, c3, c4 = (float(v) for v in p)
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


def opw_from_dh(
    rows: Sequence[Sequence[float]],
    signs: Sequence[int] | None = None,
    *,
    angle_tol: float = ANGLE_TOL,
    length_tol: float = LENGTH_TOL,
) -> OPWParameters:
    """Check that the DH chain is in the OPW class and return its OPW parameters.

    Parameters
    ----------
    rows : (6, 4)
        Standard DH rows ``(alpha rad, a mm, d mm, theta_off rad)``.
    signs : (6,) of +-1, optional
        ``theta_i = s_i q_i + theta_off_i``; default all +1.
    angle_tol, length_tol
        rad and mm (module docstring).

    Raises
    ------
    NotInClassError
        Naming the first property that fails and by how much, for example
        ``"the axes of joints 4, 5 and 6 do not meet: closest distance 12.3 mm"``.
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
    s = tuple(int(v) for v in (signs if signs is not None else (1,) * 6))
    if len(s) != 6 or any(v not in (1, -1) for v in s):
        raise ValueError(f"joint signs must be six values of +1 or -1, got {list(signs or [])}")

    frames = dh_frames_numeric(rows_a, np.zeros(6))
    pt = [T[:3, 3] for T in frames]  # pt[i]: a point on joint i+1's axis
    ax = [T[:3, 2] for T in frames]  # ax[i]: joint i+1's DH axis direction
    deg = np.degrees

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
    o6, z6 = frames[6][:3, 3], frames[6][:3, 2]
    dev = _angle_between_lines(z6, ax[5])
    if dev > angle_tol:
        raise _refuse(
            "flange_z_along_j6", deg(dev), "deg", "the flange z axis is not along joint 6's axis"
        )
    off_axis = float(np.linalg.norm(np.cross(o6 - W, ax[5])))
    if off_axis > length_tol:
        raise _refuse("flange_on_j6", off_axis, "mm", "the flange origin is not on joint 6's axis")

    # Base: z_b along joint 1, x_b along the normal from joint 1 to joint 2.
    z_b = ax[0]
    O1, O2 = _closest_points(pt[0], ax[0], pt[1], ax[1])
    a1 = float(np.linalg.norm(O2 - O1))
    x_b = (O2 - O1) / a1 if a1 > length_tol else frames[1][:3, 0]
    if a1 <= length_tol:
        a1 = 0.0
    y_b = np.cross(z_b, x_b)
    c1 = float(np.dot(O1 - pt[0], z_b))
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

    # The OPW joint values of the robot's zero pose.
    g = ax[4]
    q0 = np.zeros(6)
    q0[0] = np.arctan2(x_b[1], x_b[0])
    q0[1] = np.arctan2(np.dot(n23, x_b), np.dot(n23, z_b))
    q23 = np.arctan2(np.dot(f, x_b), np.dot(f, z_b))
    q0[2] = q23 - q0[1]
    q0[3] = np.arctan2(-np.dot(g, e), np.dot(g, y_b))
    q0[4] = np.arctan2(np.dot(z6, np.cross(g, f)), np.dot(z6, f))
    R05 = _rz(q0[0]) @ _ry(q23) @ _rz(q0[3]) @ _ry(q0[4])
    M = R05.T @ frames[6][:3, :3]
    q0[5] = np.arctan2(M[1, 0], M[0, 0])
    sigma = (
        1.0,
        np.sign(np.dot(ax[1], y_b)),
        np.sign(np.dot(ax[2], y_b)),
        sigma4,
        1.0,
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
    _verify(params, rows_a, s, angle_tol, length_tol)
    return params


def _verify(
    p: OPWParameters, rows: np.ndarray, s: tuple[int, ...], angle_tol: float, length_tol: float
) -> None:
    """The OPW chain of ``p`` equals the DH chain at seeded random joint values."""
    scale = float(np.abs(rows[:, 1:3]).sum()) + 1.0
    tol = 10 * (length_tol + angle_tol * scale) + 1e-9 * scale
    rng = np.random.default_rng(0)
    opw_rows = opw_dh_rows(p)
    for q in rng.uniform(-np.pi, np.pi, (8, 6)):
        T_dh = dh_frames_numeric(rows, np.asarray(s) * q)[-1]
        T_opw = dh_frames_numeric(opw_rows, p.to_opw(q))[-1]
        err = np.abs(T_dh[:3, 3] - T_opw[:3, 3]).max() + scale * np.abs(T_dh - T_opw)[:3, :3].max()
        if err > tol:
            raise AssertionError(f"OPW parameters do not reproduce the DH chain: {err:.3g} mm")
