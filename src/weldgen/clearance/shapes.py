"""The bodies of a cell for the clearance check: primitive shapes fixed to named frames.

Public names: :class:`Capsule`, :class:`Box`, :class:`Cylinder`, :class:`Mesh`,
:class:`Body`, :class:`PartSolid`, :class:`Bodies`, :data:`FRAMES`. Units: mm. Every
shape is given in the frame it is fixed to (``Body.frame``); the frames are those of
docs/conventions.md, named as in :data:`FRAMES`. docs/clearance.md explains the bodies,
their defaults and the pairs that are checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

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


class PartSolid(Protocol):
    """The part as a solid for distance queries (Part frame, mm).

    Two implementations (:mod:`weldgen.clearance.part_solid`): the implicit surface of
    ``[part] surface`` cut by ``[part] extent`` (the solid is the side ``surf < 0``, away
    from the torch, inside the extent box), and a closed mesh file (``[part] mesh``).

    Attributes
    ----------
    mesh : Mesh
        The boundary of the solid, Part frame, mm (for the exports and the view).
    extent : (3, 2)
        ``[[xmin, xmax], [ymin, ymax], [zmin, zmax]]``: a box (Part frame, mm) that holds
        the whole solid.
    source : str
        ``"[part] surface"`` or the mesh file's path.
    accuracy : float
        mm: within ``band`` of the boundary, :meth:`signed_distance` is within this of
        the true signed distance.
    """

    mesh: Mesh
    extent: np.ndarray
    source: str
    accuracy: float

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        """Signed distance (M,) of ``points`` (M, 3), Part frame mm, to the solid's boundary:
        negative inside the solid. Within ``band`` mm of the boundary it is the distance to
        :attr:`accuracy`; farther it is any value ``>= band`` (outside) or ``<= -band``
        (inside), so that far points cost little."""
        ...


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
