"""Subdivisions of a primitive into cells, for the branch and bound against the part solid.

Each family covers one shape (in its body's frame, mm) by cells: boxes in a parameter
space. A cell has a representative point (a point of the shape), a radius (every point of
the cell is within it of the representative) and children (halves along the dimensions
that are still wide). ``point_radius`` is subtracted from every value (the capsule's
radius: the capsule is the union of balls on its axis).

- :class:`AxisCells`: a capsule's axis, ``t`` in [0, 1] from ``a`` to ``b``.
- :class:`BoxCells`: a box's volume, local coordinates in ``[-half, half]``.
- :class:`CylinderCells`: a cylinder's volume, polar ``(rho, theta, z)``.
- :class:`TriangleCells`: a mesh's surface, triangles split in four at their midpoints.
"""

from __future__ import annotations

import numpy as np

from .shapes import Box, Capsule, Cylinder, Mesh, Shape

__all__ = ["AxisCells", "BoxCells", "CylinderCells", "TriangleCells", "cells_of"]


def _halve(lo: np.ndarray, hi: np.ndarray, dims: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every cell ``[lo, hi]`` (C, k) split in two along each of ``dims``: (C 2^m, k), the
    children of cell ``c`` at rows ``c 2^m .. (c + 1) 2^m - 1``."""
    for j in dims:
        mid = 0.5 * (lo[:, j] + hi[:, j])
        lo2 = np.repeat(lo, 2, axis=0)
        hi2 = np.repeat(hi, 2, axis=0)
        hi2[0::2, j] = mid
        lo2[1::2, j] = mid
        lo, hi = lo2, hi2
    return lo, hi


class _BoxParam:
    """Cells that are boxes ``[lo, hi]`` (C, k) of a parameter space; ``weights`` (k,)
    turn a parameter width into mm (for choosing which dimensions to split)."""

    weights: np.ndarray
    point_radius: float = 0.0

    def roots(self) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def split(self, cells: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """The children of ``cells`` (all of one size, as the search makes them): halves
        along every dimension at least half as wide (in mm) as the widest."""
        lo, hi = cells
        if lo.shape[0] == 0:
            return lo, hi
        width = (hi[0] - lo[0]) * self.weights
        dims = np.flatnonzero(width >= 0.5 * width.max())
        return _halve(lo, hi, dims)


class AxisCells(_BoxParam):
    """A capsule: its axis at ``t`` in [0, 1]; value = distance of the axis point minus the
    radius (exact for a capsule, the union of the balls on its axis)."""

    def __init__(self, capsule: Capsule) -> None:
        self.a = np.asarray(capsule.a, dtype=float)
        self.d = np.asarray(capsule.b, dtype=float) - self.a
        self.length = float(np.linalg.norm(self.d))
        self.point_radius = float(capsule.radius)
        self.weights = np.array([self.length])

    def roots(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros((1, 1)), np.ones((1, 1))

    def rep(self, cells: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        lo, hi = cells
        return self.a + 0.5 * (lo + hi) * self.d

    def radius(self, cells: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        lo, hi = cells
        return 0.5 * (hi[:, 0] - lo[:, 0]) * self.length


class BoxCells(_BoxParam):
    """A box's volume, cells in its local coordinates; radius: the half diagonal."""

    def __init__(self, box: Box) -> None:
        self.pose = np.asarray(box.pose, dtype=float)
        self.half = np.asarray(box.half, dtype=float)
        self.weights = np.ones(3)

    def roots(self) -> tuple[np.ndarray, np.ndarray]:
        return -self.half[None, :].copy(), self.half[None, :].copy()

    def rep(self, cells: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        lo, hi = cells
        return 0.5 * (lo + hi) @ self.pose[:3, :3].T + self.pose[:3, 3]

    def radius(self, cells: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        lo, hi = cells
        return 0.5 * np.linalg.norm(hi - lo, axis=1)


class CylinderCells(_BoxParam):
    """A cylinder's volume, polar cells ``(rho, theta, z)`` about its axis (local z).

    A cell's radius from its centre ``(rho_m, theta_m, z_m)``:
    ``sqrt((drho/2)^2 + (rho_hi dtheta/2)^2 + (dz/2)^2)``, as
    ``|p - p_m|^2 = (rho - rho_m)^2 + 2 rho rho_m (1 - cos(theta - theta_m)) + (z - z_m)^2``
    and ``1 - cos x <= x^2 / 2``.
    """

    def __init__(self, cylinder: Cylinder) -> None:
        self.pose = np.asarray(cylinder.pose, dtype=float)
        self.r = float(cylinder.radius)
        self.h = float(cylinder.half_length)
        self.weights = np.array([1.0, self.r, 1.0])

    def roots(self) -> tuple[np.ndarray, np.ndarray]:
        edges = np.linspace(-np.pi, np.pi, 5)
        lo = np.column_stack([np.zeros(4), edges[:-1], np.full(4, -self.h)])
        hi = np.column_stack([np.full(4, self.r), edges[1:], np.full(4, self.h)])
        return lo, hi

    def rep(self, cells: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        m = 0.5 * (cells[0] + cells[1])
        local = np.column_stack([m[:, 0] * np.cos(m[:, 1]), m[:, 0] * np.sin(m[:, 1]), m[:, 2]])
        return local @ self.pose[:3, :3].T + self.pose[:3, 3]

    def radius(self, cells: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        lo, hi = cells
        w = hi - lo
        return 0.5 * np.sqrt(w[:, 0] ** 2 + (hi[:, 0] * w[:, 1]) ** 2 + w[:, 2] ** 2)


class TriangleCells:
    """A mesh's surface (not its inside): cells are triangles (C, 3, 3), the
    representative their centroid, the radius the centroid's largest vertex distance;
    children: the four triangles of the midpoints."""

    point_radius = 0.0

    def __init__(self, mesh: Mesh) -> None:
        v = np.asarray(mesh.vertices, dtype=float)
        self.tri = v[np.asarray(mesh.faces, dtype=np.intp)]

    def roots(self) -> np.ndarray:
        return self.tri

    def rep(self, cells: np.ndarray) -> np.ndarray:
        return cells.mean(axis=1)

    def radius(self, cells: np.ndarray) -> np.ndarray:
        c = cells.mean(axis=1, keepdims=True)
        return np.linalg.norm(cells - c, axis=2).max(axis=1)

    def split(self, cells: np.ndarray) -> np.ndarray:
        a, b, c = cells[:, 0], cells[:, 1], cells[:, 2]
        ab, bc, ca = 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)
        kids = np.stack(
            [
                np.stack([a, ab, ca], axis=1),
                np.stack([ab, b, bc], axis=1),
                np.stack([ca, bc, c], axis=1),
                np.stack([ab, bc, ca], axis=1),
            ],
            axis=1,
        )
        return kids.reshape(-1, 3, 3)


Cells = AxisCells | BoxCells | CylinderCells | TriangleCells


def cells_of(shape: Shape) -> Cells:
    """The cell family of ``shape``."""
    if isinstance(shape, Capsule):
        return AxisCells(shape)
    if isinstance(shape, Box):
        return BoxCells(shape)
    if isinstance(shape, Cylinder):
        return CylinderCells(shape)
    if isinstance(shape, Mesh):
        return TriangleCells(shape)
    raise TypeError(f"not a shape: {type(shape).__name__}")
