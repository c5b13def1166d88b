"""The part as a solid for the clearance check: the surface cut by the extent, or a mesh.

Public names: :class:`ImplicitSolid`, :class:`MeshSolid`, :func:`part_solid`,
:func:`box_signed_distance`, :data:`IMPLICIT_ACCURACY`, :data:`MESH_NODES`. Both classes
implement :class:`~weldgen.clearance.shapes.PartSolid` (Part frame, mm; negative inside).
docs/clearance.md, "The part as a solid", states the accuracy and its limits.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property
from pathlib import Path
from typing import Final

import numpy as np
import sympy

from ..cell import Cell, read_part_mesh
from ..errors import CellError
from ..geometry.arrays import frozen
from .shapes import Mesh

__all__ = [
    "IMPLICIT_ACCURACY",
    "MESH_NODES",
    "ImplicitSolid",
    "MeshSolid",
    "box_signed_distance",
    "clear_solids",
    "part_solid",
]

IMPLICIT_ACCURACY: Final = 0.01
"""mm: the accuracy of :meth:`ImplicitSolid.signed_distance` within ``band`` of the
surface, for a smooth surface whose radii of curvature there exceed twice the band, away
from the edges of the extent box (tests/clearance/test_part_solid.py measures it)."""

MESH_NODES: Final = 2_000_000
"""The most grid nodes the marching cubes of :attr:`ImplicitSolid.mesh` use."""

_NEWTON: Final = 2  # Newton steps onto the surface, along the gradient
_ROUNDS: Final = 2  # tangent steps towards the foot of the perpendicular, each re-projected
_TINY: Final = 1e-300
_SURFACE_SAMPLES: Final = 1_000_000  # surface points of a mesh file's distance query

Kernel = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def box_signed_distance(points: np.ndarray, extent: np.ndarray) -> np.ndarray:
    """Exact signed distance (M,) of ``points`` (M, 3) to the box ``extent`` (3, 2), mm;
    negative inside."""
    e = np.asarray(extent, dtype=float)
    centre, half = e.mean(axis=1), (e[:, 1] - e[:, 0]) / 2
    q = np.abs(np.asarray(points, dtype=float) - centre) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(q.max(axis=-1), 0.0)


class ImplicitSolid:
    """``{surf < 0} ∩ extent``: the material side of ``[part] surface`` within the box.

    Parameters
    ----------
    kernel : callable
        ``kernel(p (M, 3)) -> (F (M,), grad F (M, 3))`` in the Part frame (the derived
        ``surface_solid`` kernel of the cell).
    extent : (3, 2)
        ``[part] extent``, mm.

    The signed distance to the surface is the distance from the point to the foot of its
    perpendicular, found by Newton steps along the gradient (``p <- p - F grad/|grad|^2``,
    exact in one step for a plane and for ``r - R``) and tangent steps that make
    ``p0 - foot`` parallel to the normal there; its sign is that of ``F`` at the point.
    The intersection with the box is the larger of the two signed distances: exact inside
    the solid, and outside wherever the nearest boundary point is not on an edge where
    the surface meets the box (there it is smaller than the true distance: conservative).
    Where ``F`` is not a finite number (outside the surface's domain, e.g.
    ``sqrt(100**2 - z**2) - r`` beyond ``|z| = 100``) the point is taken as outside the
    surface's solid by ``band``.
    """

    source = "[part] surface"
    accuracy = IMPLICIT_ACCURACY

    def __init__(self, kernel: Kernel, extent: np.ndarray) -> None:
        self._kernel = kernel
        self.extent = frozen(np.array(extent, dtype=float).reshape(3, 2))

    def _eval(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with np.errstate(all="ignore"):
            F, g = self._kernel(p)
        return np.asarray(F, dtype=float).reshape(-1), np.asarray(g, dtype=float).reshape(-1, 3)

    def surface_distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance (M,) of ``points`` (M, 3) to the surface alone (no box), mm;
        ``nan`` where ``F`` is not finite or the iteration leaves the surface's domain."""
        p0 = np.asarray(points, dtype=float).reshape(-1, 3)
        F0, g0 = self._eval(p0)
        q = p0.copy()
        with np.errstate(all="ignore"):
            F, g = F0, g0
            for _ in range(_NEWTON):
                q, F, g = self._newton(q, F, g)
            for _ in range(_ROUNDS):
                n = g / np.maximum(np.linalg.norm(g, axis=-1, keepdims=True), _TINY)
                v = p0 - q
                q = q + v - np.sum(v * n, axis=-1, keepdims=True) * n
                F, g = self._eval(q)
                q, F, g = self._newton(q, F, g)
            d = np.linalg.norm(p0 - q, axis=-1)
            ok = np.isfinite(d) & np.isfinite(F)
            first = np.abs(F0) / np.maximum(np.linalg.norm(g0, axis=-1), _TINY)
        d = np.where(ok, d, first)  # the first-order estimate where the iteration failed
        return np.where(np.isfinite(F0) & np.isfinite(d), np.copysign(d, F0), np.nan)

    def _newton(
        self, q: np.ndarray, F: np.ndarray, g: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        g2 = np.sum(g * g, axis=-1)
        step = np.where(g2 > _TINY, F / np.maximum(g2, _TINY), 0.0)
        q = q - step[:, None] * g
        F, g = self._eval(q)
        return q, F, g

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        """See :meth:`weldgen.clearance.shapes.PartSolid.signed_distance`; finite always."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        box = box_signed_distance(p, self.extent)
        out = box.copy()
        near = box < band  # farther outside the box: the box's distance is a lower bound
        if near.any():
            surf = self.surface_distance(p[near])
            surf = np.where(np.isfinite(surf), surf, max(float(band), 0.0))
            out[near] = np.maximum(surf, box[near])
        return out

    @cached_property
    def mesh(self) -> Mesh:
        """The boundary (marching cubes on a grid of at most :data:`MESH_NODES` nodes over
        the extent, one step beyond it so that the box closes the solid)."""
        return _marching_cubes(self._field, self.extent)

    def _field(self, p: np.ndarray) -> np.ndarray:
        F, g = self._eval(p)
        with np.errstate(all="ignore"):
            first = F / np.maximum(np.linalg.norm(g, axis=-1), _TINY)
        first = np.where(np.isfinite(first), first, 1e9)
        return np.maximum(first, box_signed_distance(p, self.extent))


def _grid_step(extent: np.ndarray, nodes: int) -> float:
    size = extent[:, 1] - extent[:, 0]
    step = float(np.prod(size) / nodes) ** (1 / 3)
    while np.prod(np.ceil(size / step) + 3) > nodes:
        step *= 1.02
    return step


def _marching_cubes(field: Callable[[np.ndarray], np.ndarray], extent: np.ndarray) -> Mesh:
    from skimage.measure import marching_cubes

    step = _grid_step(extent, MESH_NODES)
    axes = [np.arange(lo - 0.75 * step, hi + 1.5 * step, step) for lo, hi in extent]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1)
    values = field(grid.reshape(-1, 3)).reshape(grid.shape[:3])
    # a node exactly on the boundary makes zero-area triangles (not a closed mesh)
    values = np.where(values == 0.0, 1e-6 * step, values)
    if not (values.min() < 0 < values.max()):
        return Mesh(frozen(np.empty((0, 3))), frozen(np.empty((0, 3), dtype=np.int64)))
    verts, faces, _, _ = marching_cubes(
        values, level=0.0, spacing=(step, step, step), gradient_direction="ascent"
    )
    verts = verts + np.array([a[0] for a in axes])
    a, b, c = (verts[faces[:, i]] for i in range(3))
    if np.einsum("ij,ij->i", a, np.cross(b, c)).sum() < 0:  # six times the volume
        faces = faces[:, ::-1]
    return Mesh(frozen(verts), frozen(faces.astype(np.int64)))


class MeshSolid:
    """The solid bounded by a closed mesh file (``[part] mesh``), Part frame, mm.

    The distance is to the nearest of :data:`_SURFACE_SAMPLES` points sampled on the
    triangles (seeded, so the same file gives the same answer), the sign from trimesh's
    ray test ``contains``. :attr:`accuracy` is 1.5 times the largest distance from 20,000
    other surface points to their nearest sample (an estimate of how far the samples
    leave the surface uncovered; the distance is never smaller than the true one by more
    than that, and never larger).
    """

    def __init__(self, path: str, vertices: np.ndarray, faces: np.ndarray) -> None:
        import trimesh
        from scipy.spatial import cKDTree

        self.source = path
        self._mesh = trimesh.Trimesh(np.asarray(vertices), np.asarray(faces), process=False)
        self.mesh = Mesh(frozen(np.asarray(vertices, dtype=float)), frozen(np.asarray(faces)))
        low, high = self._mesh.bounds
        self.extent = frozen(np.stack([low, high], -1))
        samples, _ = trimesh.sample.sample_surface(self._mesh, _SURFACE_SAMPLES, seed=0)
        points = np.concatenate([samples, self._mesh.vertices])
        self._tree = cKDTree(points)
        check, _ = trimesh.sample.sample_surface(self._mesh, 20_000, seed=1)
        self.accuracy = 1.5 * float(self._tree.query(check)[0].max())

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        """See :meth:`weldgen.clearance.shapes.PartSolid.signed_distance`."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        box = box_signed_distance(p, self.extent)
        out = box.copy()
        near = box < band
        if near.any():
            d = self._tree.query(p[near])[0]
            inside = self._mesh.contains(p[near])
            out[near] = np.where(inside, -d, d)
        return out


_SOLIDS: dict[tuple[object, ...], ImplicitSolid | MeshSolid] = {}


def clear_solids() -> None:
    """Forget the solids built in this process."""
    _SOLIDS.clear()


def part_solid(cell: Cell, *, backend: str | None = None) -> ImplicitSolid | MeshSolid:
    """The part of ``cell`` as a solid, built once per surface and extent, or per mesh
    file version (size, mtime), for the life of the process.

    Raises
    ------
    CellError
        ``extent-not-derived`` at ``part.extent``: no extent was given and the seam has
        no finite sample; the mesh file's errors (:func:`weldgen.cell.read_part_mesh`).
    SeamKernelError
        The cell's kernels cannot be derived (docs/errors.md).
    """
    part = cell.part
    if part.mesh is not None:
        stat = Path(part.mesh).stat() if Path(part.mesh).exists() else None
        key: tuple[object, ...] = ("mesh", part.mesh, stat and (stat.st_size, stat.st_mtime_ns))
        if key not in _SOLIDS:
            found = read_part_mesh(part.mesh)
            _SOLIDS[key] = MeshSolid(found.path, found.vertices, found.faces)
        return _SOLIDS[key]
    if part.extent is None:
        from ..cell import MESSAGES

        code = "extent-not-derived"
        raise CellError("part.extent", MESSAGES[code], code=code, source=cell.source)
    extent = np.asarray(part.extent, dtype=float)
    key = ("surface", sympy.srepr(part.surface), extent.tobytes(), backend)
    if key not in _SOLIDS:
        from ..kernels.cell_kernels import seam_library

        library = seam_library(cell, backend=backend)
        _SOLIDS[key] = ImplicitSolid(library.surface_solid, extent)
    return _SOLIDS[key]
