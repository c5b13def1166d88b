"""The part's own mesh file (``[part] mesh``): read once per file version, checked closed.

Public names: :data:`MESH_SUFFIXES`, :class:`PartMesh`, :func:`read_part_mesh`. Units: mm,
Part frame, as the file holds them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Final

import numpy as np

from ..geometry.arrays import frozen
from ._messages import cell_error

__all__ = ["MESH_SUFFIXES", "PartMesh", "read_part_mesh"]

MESH_SUFFIXES: Final = (".stl", ".obj", ".ply")
"""The file types ``[part] mesh`` accepts (read with trimesh)."""


@dataclass(frozen=True, eq=False)
class PartMesh:
    """A closed triangle mesh read from a file: ``vertices`` (V, 3) mm, ``faces`` (F, 3)
    int, oriented outwards (read-only arrays); ``path`` the file."""

    path: str
    vertices: np.ndarray
    faces: np.ndarray


def read_part_mesh(path: str | os.PathLike[str], key: str = "part.mesh") -> PartMesh:
    """Read and check the mesh file ``path`` (memoised per path, size and mtime).

    Raises
    ------
    CellError
        At ``key``: ``mesh-unreadable`` (missing, not a file, not a mesh trimesh reads, or
        not STL/OBJ/PLY), ``mesh-empty`` (no triangles), ``mesh-not-watertight`` (not a
        closed surface, so it bounds no solid).
    """
    file = Path(path)
    try:
        stat = file.stat()
    except OSError as exc:
        raise cell_error(
            key, "mesh-unreadable", path=str(file), reason=exc.strerror or str(exc)
        ) from None
    return _read(str(file), stat.st_size, stat.st_mtime_ns, key)


@lru_cache(maxsize=16)
def _read(path: str, size: int, mtime_ns: int, key: str) -> PartMesh:
    import trimesh

    if Path(path).suffix.lower() not in MESH_SUFFIXES:
        raise cell_error(key, "mesh-unreadable", path=path, reason="not an .stl, .obj or .ply file")
    if not Path(path).is_file():
        raise cell_error(key, "mesh-unreadable", path=path, reason="not a file")
    try:
        mesh = trimesh.load(path, force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for bad files
        raise cell_error(
            key, "mesh-unreadable", path=path, reason=f"{type(exc).__name__}: {exc}"[:200]
        ) from None
    faces = np.asarray(getattr(mesh, "faces", np.empty((0, 3))))
    vertices = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))), dtype=float)
    if faces.ndim != 2 or len(faces) == 0 or not np.isfinite(vertices).all():
        raise cell_error(key, "mesh-empty", path=path)
    if not mesh.is_watertight:
        raise cell_error(key, "mesh-not-watertight", path=path)
    if mesh.volume < 0:  # inside out: turn it
        mesh.invert()
        faces = np.asarray(mesh.faces)
    return PartMesh(
        path=path,
        vertices=frozen(np.array(mesh.vertices, dtype=float)),
        faces=frozen(np.array(faces, dtype=np.int64)),
    )
