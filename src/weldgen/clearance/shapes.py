"""The bodies of a cell for the clearance check: primitive shapes fixed to named frames.

Public names: :class:`Capsule`, :class:`Box`, :class:`Cylinder`, :class:`Mesh`,
:class:`Body`, :class:`PartSolid`, :class:`Bodies`, :data:`FRAMES`. Units: mm. Every
shape is given in the frame it is fixed to (``Body.frame``); the frames are those of
docs/conventions.md, named as in :data:`FRAMES`. docs/clearance.md explains the bodies,
their defaults and the pairs that are checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["FRAMES", "Bodies", "Body", "Box", "Capsule", "Cylinder", "Mesh", "PartSolid"]

FRAMES = (
    "world",  # O
    "track",  # B, the arm base on its carriage: O_T_B(d)
    "arm1", "arm2", "arm3", "arm4", "arm5", "arm6",  # DH frames 1..6 of the arm (arm6: flange)
    "table0",  # Torg, the table base
    # "table1" .. "tableK": the table's DH frames (tableK: the top, Tbl)
    "part",  # Part: O_T_Tbl Tbl_T_Part
)  # fmt: skip
"""The frame names a :class:`Body` may be fixed to (``"table1" .. "tableK"`` as well)."""


@dataclass(frozen=True, eq=False)
class Capsule:
    """The points within ``radius`` of the segment ``a``-``b`` (3,), mm, in the body's frame."""

    a: np.ndarray
    b: np.ndarray
    radius: float


@dataclass(frozen=True, eq=False)
class Box:
    """A box: ``pose`` (4, 4) places its centre and axes in the body's frame; ``half`` (3,)
    its half sizes along those axes, mm."""

    pose: np.ndarray
    half: np.ndarray


@dataclass(frozen=True, eq=False)
class Cylinder:
    """A solid cylinder: ``pose`` (4, 4) places its centre and axis (the pose's z) in the
    body's frame; ``radius`` and ``half_length`` (along z), mm."""

    pose: np.ndarray
    radius: float
    half_length: float


@dataclass(frozen=True, eq=False)
class Mesh:
    """A closed triangle mesh: ``vertices`` (V, 3) mm in the body's frame, ``faces`` (F, 3)
    int indices, counter-clockwise seen from outside."""

    vertices: np.ndarray
    faces: np.ndarray


Shape = Capsule | Box | Cylinder | Mesh


@dataclass(frozen=True, eq=False)
class Body:
    """One rigid body of the cell.

    Attributes
    ----------
    name : str
        Stable name used in messages and ``report.json``: ``"torch"``, ``"arm_base"``,
        ``"arm_link1"`` .. ``"arm_link6"``, ``"track"``, ``"table_base"``,
        ``"table_link1"`` .. ``"table_linkK"``, ``"table_top"``, ``"part"``.
    group : str
        ``"arm"``, ``"torch"``, ``"track"``, ``"table"`` or ``"part"``.
    frame : str
        The frame the shapes are fixed to (:data:`FRAMES`).
    shapes : tuple of Capsule, Box, Cylinder or Mesh
        The body is their union.
    source : str
        Where the geometry comes from (a key, a default, a mesh file), for messages.
    """

    name: str
    group: str
    frame: str
    shapes: tuple[Shape, ...]
    source: str = ""


@dataclass(frozen=True, eq=False)
class PartSolid:
    """The part as a solid for distance queries: a signed distance grid in the Part frame
    and the closed mesh of its boundary.

    Attributes
    ----------
    mesh : Mesh
        The boundary of the solid, Part frame, mm (for the exports, the view and the
        library's narrow phase).
    origin : (3,)
        Part-frame position of grid node ``[0, 0, 0]``, mm.
    spacing : float
        Grid step, mm (the same along x, y, z).
    sdf : (nx, ny, nz)
        Signed distance to the solid's boundary at the grid nodes, mm: negative inside
        the solid, positive outside; beyond the grid a query is bounded below by the
        distance to the grid's box.
    extent : (3, 2)
        ``[[xmin, xmax], [ymin, ymax], [zmin, zmax]]``: the region (Part frame, mm) the
        solid was built in.
    source : str
        ``"[part] surface"`` (meshed within ``extent``) or the mesh file's path.
    """

    mesh: Mesh
    origin: np.ndarray
    spacing: float
    sdf: np.ndarray
    extent: np.ndarray
    source: str


@dataclass(frozen=True, eq=False)
class Bodies:
    """Every body of a cell and the pairs that must not touch.

    Attributes
    ----------
    bodies : tuple of Body
        Every body but the part.
    part : PartSolid or None
        The part (frame ``"part"``); None when the cell has no part to check.
    pairs : tuple of (str, str)
        The pairs of body names that are checked (``"part"`` for the part), each once.
    allowed : tuple of (str, str, str)
        The pairs that are not checked and why (adjacent links, the torch on the
        flange, the part on the table top, ...), docs/clearance.md.
    margin : float
        ``[constraints] clearance``: the smallest distance allowed, mm.
    """

    bodies: tuple[Body, ...]
    part: PartSolid | None
    pairs: tuple[tuple[str, str], ...]
    allowed: tuple[tuple[str, str, str], ...] = field(default_factory=tuple)
    margin: float = 0.0

    def body(self, name: str) -> Body:
        """The body called ``name``; raises KeyError naming it if there is none."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(f"no body called {name!r}")
