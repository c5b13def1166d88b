"""Bodies of a cell built by hand for the export tests, independent of the clearance
layer's builder: one of every shape in every kind of frame, and the part meshed from its
surface by scikit-image's marching cubes (the solid is ``surf < 0`` inside a box)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from weldgen.clearance.shapes import Bodies, Body, Box, Capsule, Cylinder, Mesh
from weldgen.export.cell_geometry import CellGeometry


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _pose(z_axis: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """A 4x4 pose with its z along ``z_axis`` and its origin at ``centre``."""
    z = np.asarray(z_axis, dtype=float) / np.linalg.norm(z_axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = centre
    return T


def box_mesh(half: np.ndarray) -> Mesh:
    """A closed box of half sizes ``half`` about the origin, faces counter-clockwise."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return Mesh(vertices=corners.astype(float), faces=np.array(faces))


def surface_mesh(
    surf: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    extent: np.ndarray,
    step: float,
) -> Mesh:
    """The boundary of ``{surf(x, y, z) < 0} & extent`` (Part frame, mm) by marching cubes
    on a grid of ``step`` mm, closed at the extent's faces."""
    from skimage.measure import marching_cubes

    axes = [np.arange(lo - step, hi + 1.5 * step, step) for lo, hi in extent]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    inside = np.ones_like(X, dtype=bool)
    for k, (lo, hi) in enumerate(extent):
        c = (X, Y, Z)[k]
        inside &= (c >= lo) & (c <= hi)
    field = np.where(inside, surf(X, Y, Z), np.abs(surf(X, Y, Z)) + step)
    verts, faces, _normals, _values = marching_cubes(field, 0.0, spacing=(step, step, step))
    verts += [a[0] for a in axes]
    return Mesh(vertices=verts, faces=faces[:, ::-1].astype(np.int64))


def skewed_pipe_mesh(step: float = 20.0) -> Mesh:
    """The example's part, ``r - (z - 1000)^2 / 100^2 - 100 = 0`` for z in [0, 2000]."""

    def surf(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        return np.hypot(x, y) - (z - 1000) ** 2 / 100**2 - 100

    return surface_mesh(surf, np.array([[-210.0, 210.0], [-210.0, 210.0], [0.0, 2000.0]]), step)


class _Part:
    """A part for drawing: its mesh and extent (no distances)."""

    def __init__(self, mesh: Mesh) -> None:
        self.mesh = mesh
        self.extent = np.column_stack([mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)])
        self.source = "tests.support.bodies"
        self.accuracy = 1.0

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        raise NotImplementedError


def hand_bodies(g: CellGeometry, part: Mesh | None, margin: float = 2.0) -> Bodies:
    """Bodies for the cell ``g``: a capsule per arm link (DH frame ``i``, from frame
    ``i - 1``'s origin to its own), the torch (a cylinder, flange to tip), the arm base (a
    cylinder), the rail (a box in the world), the table's base (a box), a capsule per table
    link, the table top as a mesh box, and the part mesh."""
    bodies = [
        Body("arm_base", "arm", "track", (Cylinder(_pose([0, 0, 1], [0, 0, -60]), 150, 60),)),
    ]
    for i, (alpha, a, d, _offset) in enumerate(g.arm_dh, start=1):
        previous = _rx(-alpha) @ np.array([-a, 0.0, -d])  # frame i-1's origin in frame i
        capsule = Capsule(a=previous, b=np.zeros(3), radius=60.0 - 5 * i)
        bodies.append(Body(f"arm_link{i}", "arm", f"arm{i}", (capsule,)))
    tip = g.tool[:3, 3]
    torch = Cylinder(_pose(tip, tip / 2), 15.0, float(np.linalg.norm(tip)) / 2)
    bodies.append(Body("torch", "torch", "arm6", (torch,)))
    lo, hi = g.track_limits
    rail_centre = g.track_origin[:3, 3] + g.track_axis * (lo + hi) / 2 - [0, 0, 100]
    rail = Box(_pose(g.track_axis, rail_centre), np.array([80.0, 60.0, (hi - lo) / 2]))
    bodies.append(Body("track", "track", "world", (rail,)))
    bodies.append(
        Body(
            "table_base",
            "table",
            "table0",
            (Box(_pose([0, 0, 1], [0, 0, -150]), np.array([150.0, 150.0, 150.0])),),
        )
    )
    K = len(g.table_dh)
    for j, (alpha, a, d, _offset) in enumerate(g.table_dh, start=1):
        previous = _rx(-alpha) @ np.array([-a, 0.0, -d])
        capsule = Capsule(a=previous, b=np.zeros(3), radius=40.0)
        bodies.append(Body(f"table_link{j}", "table", f"table{j}", (capsule,)))
    top = box_mesh(np.array([200.0, 200.0, 10.0]))
    top = Mesh(vertices=top.vertices - [0, 0, 10], faces=top.faces)
    bodies.append(Body("table_top", "table", f"table{K}", (top,)))
    names = [b.name for b in bodies]
    pairs = tuple(("torch", n) for n in names if n != "torch")
    if part is not None:
        pairs += (("torch", "part"), ("arm_link3", "part"))
    return Bodies(
        bodies=tuple(bodies),
        part=_Part(part) if part is not None else None,
        pairs=pairs,
        allowed=(("torch", "arm_link6", "the torch is on the flange"),),
        margin=margin,
    )
