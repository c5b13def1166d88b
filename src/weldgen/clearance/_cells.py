"""Patches of a primitive's boundary, for the branch and bound against the part solid.

A family covers one shape's boundary (in its body's frame, mm) by patches, each the image
of a parameter rectangle (``dim`` = 1: an interval; 2: a rectangle) with straight edges
between its corners (a capsule's axis, a box face, a mesh triangle) or within ``sagitta``
of the convex hull of its corners (the cylinder's side and caps, whose arcs bulge by at
most ``radius (1 - cos(dtheta / 2))``). The search evaluates the part's signed distance at
the corners and splits patches in two along their wide dimensions.

- :class:`AxisPatches`: a capsule's axis ``a + t (b - a)``, ``t`` in [0, 1]; the capsule's
  radius is subtracted from every value (the capsule is the union of balls on its axis).
- :class:`BoxPatches`: a box's six faces.
- :class:`CylinderPatches`: a cylinder's side ``(theta, z)`` and its two caps
  ``(rho, theta)``, each in :data:`SECTORS` sectors.
- :class:`TrianglePatches`: a mesh's triangles, the unit square mapped onto each by
  ``(1 - u)(1 - v) A + u (1 - v) B + v C``.
"""

from __future__ import annotations

import numpy as np

from .shapes import Box, Capsule, Cylinder, Mesh, Shape

__all__ = [
    "AxisPatches",
    "BoxPatches",
    "CylinderPatches",
    "Patches",
    "TrianglePatches",
    "patches_of",
    "quad_cover",
    "triangle_cover",
]


class Patches:
    """A family of patches (see the module docstring).

    Attributes
    ----------
    dim : int
        1 or 2 parameters per patch.
    point_radius : float
        Subtracted from every value, mm (the capsule's radius; else 0).
    """

    dim: int = 2
    point_radius: float = 0.0

    def roots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(pid (P,), lo (P, dim), hi (P, dim))``: the root patches."""
        raise NotImplementedError

    def point(self, pid: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Points (A, 3) of the body frame at parameters ``u`` (A, dim) of patches ``pid``."""
        raise NotImplementedError

    def sagitta(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """(A,) mm: how far the patch may lie outside the convex hull of its corners."""
        return np.zeros(len(pid))

    def cover(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """(A,) mm: every point of the corners' convex hull is within this of a corner of
        the face of the hull it lies on (``rho`` of :mod:`weldgen.clearance._part`)."""
        raise NotImplementedError

    def widths(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """(A, dim) mm: the patches' extents along each parameter (for choosing splits)."""
        raise NotImplementedError


class AxisPatches(Patches):
    """A capsule's axis (``dim`` 1)."""

    dim = 1

    def __init__(self, capsule: Capsule) -> None:
        self.a = np.asarray(capsule.a, dtype=float)
        self.d = np.asarray(capsule.b, dtype=float) - self.a
        self.length = float(np.linalg.norm(self.d))
        self.point_radius = float(capsule.radius)

    def roots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.zeros(1, dtype=np.intp), np.zeros((1, 1)), np.ones((1, 1))

    def point(self, pid: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.a + u[:, :1] * self.d

    def cover(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        return 0.5 * (hi[:, 0] - lo[:, 0]) * self.length

    def widths(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        return (hi - lo) * self.length


class BoxPatches(Patches):
    """A box's six faces: face ``k`` (0..5) has centre ``O_k`` and in-plane half axes
    ``E1_k``, ``E2_k``; parameters in [-1, 1]^2."""

    def __init__(self, box: Box) -> None:
        pose = np.asarray(box.pose, dtype=float)
        half = np.asarray(box.half, dtype=float)
        R, p = pose[:3, :3], pose[:3, 3]
        origins, e1, e2 = [], [], []
        for axis in range(3):
            i, j = [k for k in range(3) if k != axis]
            for sign in (-1.0, 1.0):
                origins.append(p + sign * half[axis] * R[:, axis])
                e1.append(half[i] * R[:, i])
                e2.append(half[j] * R[:, j])
        self.O, self.E1, self.E2 = np.array(origins), np.array(e1), np.array(e2)
        self.L = np.column_stack([np.linalg.norm(self.E1, axis=1), np.linalg.norm(self.E2, axis=1)])

    def roots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.arange(6), -np.ones((6, 2)), np.ones((6, 2))

    def point(self, pid: np.ndarray, u: np.ndarray) -> np.ndarray:
        return self.O[pid] + u[:, :1] * self.E1[pid] + u[:, 1:2] * self.E2[pid]

    def widths(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        return (hi - lo) * self.L[pid]

    def cover(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """A rectangle: half its diagonal."""
        return 0.5 * np.linalg.norm(self.widths(pid, lo, hi), axis=1)


SECTORS = 4
"""The cylinder's root sectors (quarter turns)."""


class CylinderPatches(Patches):
    """A cylinder's boundary in :data:`SECTORS` sectors: patches ``0 .. S-1`` the side
    ``(theta, z)``; ``S .. 2S-1`` and ``2S .. 3S-1`` the caps at ``z = -h`` and ``+h``,
    ``(rho, theta)``."""

    def __init__(self, cylinder: Cylinder) -> None:
        pose = np.asarray(cylinder.pose, dtype=float)
        self.R, self.p = pose[:3, :3], pose[:3, 3]
        self.r = float(cylinder.radius)
        self.h = float(cylinder.half_length)

    def roots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = SECTORS
        edges = np.linspace(-np.pi, np.pi, k + 1)
        side_lo = np.column_stack([edges[:-1], np.full(k, -self.h)])
        side_hi = np.column_stack([edges[1:], np.full(k, self.h)])
        cap_lo = np.column_stack([np.zeros(k), edges[:-1]])
        cap_hi = np.column_stack([np.full(k, self.r), edges[1:]])
        lo = np.concatenate([side_lo, cap_lo, cap_lo])
        hi = np.concatenate([side_hi, cap_hi, cap_hi])
        return np.arange(3 * k), lo, hi

    def point(self, pid: np.ndarray, u: np.ndarray) -> np.ndarray:
        side = pid < SECTORS
        rho = np.where(side, self.r, u[:, 0])
        theta = np.where(side, u[:, 0], u[:, 1])
        z = np.where(side, u[:, 1], np.where(pid < 2 * SECTORS, -self.h, self.h))
        local = np.column_stack([rho * np.cos(theta), rho * np.sin(theta), z])
        return local @ self.R.T + self.p

    def sagitta(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        side = pid < SECTORS
        dtheta = np.where(side, hi[:, 0] - lo[:, 0], hi[:, 1] - lo[:, 1])
        rho = np.where(side, self.r, hi[:, 0])
        return rho * (1.0 - np.cos(0.5 * dtheta))

    def widths(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        side = pid < SECTORS
        w = hi - lo
        w0 = np.where(side, self.r * w[:, 0], w[:, 0])
        w1 = np.where(side, w[:, 1], hi[:, 0] * w[:, 1])
        return np.column_stack([w0, w1])

    def cover(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The side: a rectangle (chord by height), half its diagonal. A cap: an isosceles
        trapezoid (chords at ``rho_lo`` and ``rho_hi``), inscribed in a circle whose radius
        bounds every covering radius of its triangles."""
        side = pid < SECTORS
        w = hi - lo
        chord = 2.0 * self.r * np.sin(0.5 * w[:, 0])
        side_cover = 0.5 * np.hypot(chord, w[:, 1])
        # the trapezoid's circle: half chords c_lo, c_hi at heights y_lo, y_hi along the
        # sector's bisector; its centre on the bisector at y with equal distances
        half = 0.5 * w[:, 1]
        c_lo, c_hi = lo[:, 0] * np.sin(half), hi[:, 0] * np.sin(half)
        y_lo, y_hi = lo[:, 0] * np.cos(half), hi[:, 0] * np.cos(half)
        dy = np.where(y_hi - y_lo > 0, y_hi - y_lo, 1.0)
        y = 0.5 * (y_lo + y_hi) + (c_hi**2 - c_lo**2) / (2.0 * dy)
        cap_cover = np.hypot(c_hi, y_hi - y)
        return np.where(side, side_cover, cap_cover)


class TrianglePatches(Patches):
    """A mesh's triangles (its surface, not its inside), one patch each."""

    def __init__(self, mesh: Mesh) -> None:
        v = np.asarray(mesh.vertices, dtype=float)
        tri = v[np.asarray(mesh.faces, dtype=np.intp)]
        self.A, self.B, self.C = tri[:, 0], tri[:, 1], tri[:, 2]

    def roots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = len(self.A)
        return np.arange(n), np.zeros((n, 2)), np.ones((n, 2))

    def point(self, pid: np.ndarray, u: np.ndarray) -> np.ndarray:
        s, t = u[:, :1], u[:, 1:2]
        return (1 - s) * (1 - t) * self.A[pid] + s * (1 - t) * self.B[pid] + t * self.C[pid]

    def _corners(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        uv = [lo, np.column_stack([hi[:, 0], lo[:, 1]]), hi, np.column_stack([lo[:, 0], hi[:, 1]])]
        return np.stack([self.point(pid, x) for x in uv], axis=1)

    def cover(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        return quad_cover(self._corners(pid, lo, hi))

    def widths(self, pid: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        c = self._corners(pid, lo, hi)
        w0 = np.maximum(
            np.linalg.norm(c[:, 1] - c[:, 0], axis=1), np.linalg.norm(c[:, 2] - c[:, 3], axis=1)
        )
        w1 = np.maximum(
            np.linalg.norm(c[:, 3] - c[:, 0], axis=1), np.linalg.norm(c[:, 2] - c[:, 1], axis=1)
        )
        return np.column_stack([w0, w1])


def triangle_cover(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """(A,) the covering radius of triangles (A, 3) each: the largest distance from a point
    of the triangle to its nearest vertex; the circumradius of an acute triangle, else at
    most half the longest side (the farthest point is then on a side)."""
    ab, bc, ca = b - a, c - b, a - c
    s2 = np.stack([np.sum(ab * ab, 1), np.sum(bc * bc, 1), np.sum(ca * ca, 1)], axis=1)
    s2.sort(axis=1)
    area2 = np.linalg.norm(np.cross(ab, -ca), axis=1)  # twice the area
    acute = s2[:, 2] < s2[:, 0] + s2[:, 1]
    circum = np.sqrt(s2[:, 0] * s2[:, 1] * s2[:, 2]) / np.where(acute, 2.0 * area2, 1.0)
    return np.where(acute, circum, 0.5 * np.sqrt(s2[:, 2]))


def quad_cover(corners: np.ndarray) -> np.ndarray:
    """(A,) the larger covering radius of the triangles ``v0 v1 v2`` and ``v0 v2 v3`` of
    planar quadrilaterals (A, 4, 3)."""
    t1 = triangle_cover(corners[:, 0], corners[:, 1], corners[:, 2])
    t2 = triangle_cover(corners[:, 0], corners[:, 2], corners[:, 3])
    return np.maximum(t1, t2)


def patches_of(shape: Shape) -> Patches:
    """The patch family of ``shape``."""
    if isinstance(shape, Capsule):
        return AxisPatches(shape)
    if isinstance(shape, Box):
        return BoxPatches(shape)
    if isinstance(shape, Cylinder):
        return CylinderPatches(shape)
    if isinstance(shape, Mesh):
        return TrianglePatches(shape)
    raise TypeError(f"not a shape: {type(shape).__name__}")
