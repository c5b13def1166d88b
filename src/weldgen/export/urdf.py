"""The whole cell as URDF: track + arm + torch, and table + part + seam; with the cell's
bodies (:class:`weldgen.clearance.shapes.Bodies`), their collision geometry.

Public names: :func:`urdf_text`, :func:`urdf_files`, :func:`frame_link`,
:class:`UrdfFiles`, ``MM_TO_M``, ``SEAM_SEGMENTS_MAX``. URDF is in metres and radians;
numbers are written with ``repr``, so forward kinematics of the URDF equals weldgen's to
rounding. The kinematic tree, the link and joint names, how a standard DH row becomes a
URDF joint and how each body becomes ``<collision>`` elements (a capsule as a cylinder and
two spheres, a mesh as a binary STL in metres beside the URDF) are in docs/export-urdf.md.
"""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .. import __version__
from ..clearance.shapes import Bodies, Body, Box, Capsule, Cylinder, Mesh
from ..errors import ExportError
from ..geometry.dh import dh_fixed
from ..geometry.rigid import frame_with_z, homogeneous, rot_z, translation
from ..io.bodies_file import stl_bytes
from .cell_geometry import CellGeometry
from .names import TRACK_JOINT, table_joint_name
from .sampling import frame_indices
from .text import comment_text
from .transforms import rpy

__all__ = ["MM_TO_M", "SEAM_SEGMENTS_MAX", "UrdfFiles", "frame_link", "urdf_files", "urdf_text"]

MM_TO_M = 1e-3
"""URDF lengths are metres: every cell length (mm) is multiplied by this."""
SEAM_SEGMENTS_MAX = 200
"""The seam's visual line strip has at most this many cylinders (every k-th point)."""

_COLOURS = {
    "arm": (0.95, 0.55, 0.1, 1.0),
    "joint": (0.25, 0.25, 0.25, 1.0),
    "track": (0.55, 0.55, 0.6, 1.0),
    "table": (0.3, 0.45, 0.7, 1.0),
    "part": (0.75, 0.75, 0.72, 1.0),
    "seam": (0.85, 0.1, 0.1, 1.0),
    "torch": (0.2, 0.6, 0.3, 1.0),
}
# A placeholder: weldgen knows no dynamics. Documented in docs/export-urdf.md.
_EFFORT = "1000"


def _num(x: float) -> str:
    return repr(float(x) + 0.0)


def _origin(parent: ET.Element, T: np.ndarray) -> None:
    """``<origin xyz rpy>`` of the 4x4 ``T`` given in mm (written in m)."""
    xyz = " ".join(_num(v * MM_TO_M) for v in T[:3, 3])
    ET.SubElement(parent, "origin", xyz=xyz, rpy=" ".join(_num(v) for v in rpy(T[:3, :3])))


class _Builder:
    """Accumulates links and joints of one ``<robot>``."""

    def __init__(self, name: str) -> None:
        self.robot = ET.Element("robot", name=name)
        self.links: dict[str, ET.Element] = {}
        for colour, rgba in _COLOURS.items():
            material = ET.SubElement(self.robot, "material", name=colour)
            ET.SubElement(material, "color", rgba=" ".join(_num(c) for c in rgba))

    def comment(self, text: str) -> None:
        self.robot.append(ET.Comment(f" {text} "))

    def link(self, name: str) -> ET.Element:
        self.links[name] = ET.SubElement(self.robot, "link", name=name)
        return self.links[name]

    def joint(
        self,
        name: str,
        kind: str,
        parent: str,
        child: str,
        T: np.ndarray,
        axis: Sequence[float] | None = None,
        limits: tuple[float, float, float, float] | None = None,
    ) -> None:
        """A joint; ``T`` its origin (mm); ``limits`` ``(lower, upper, velocity, acceleration)``
        in SI units (m or rad). URDF's ``<limit>`` has no acceleration: it is written as a
        comment in the joint (docs/export-urdf.md)."""
        joint = ET.SubElement(self.robot, "joint", name=name, type=kind)
        _origin(joint, T)
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=child)
        if axis is not None:
            ET.SubElement(joint, "axis", xyz=" ".join(_num(v) for v in axis))
        if limits is not None:
            lo, hi, velocity, accel = limits
            ET.SubElement(
                joint, "limit", lower=_num(lo), upper=_num(hi), effort=_EFFORT,
                velocity=_num(velocity),
            )  # fmt: skip
            unit = "m/s^2" if kind == "prismatic" else "rad/s^2"
            joint.append(ET.Comment(f" acceleration limit {_num(accel)} {unit} "))

    def box(self, link: str, T: np.ndarray, size_mm: Sequence[float], material: str) -> None:
        visual = ET.SubElement(self.links[link], "visual")
        _origin(visual, T)
        geometry = ET.SubElement(visual, "geometry")
        ET.SubElement(geometry, "box", size=" ".join(_num(v * MM_TO_M) for v in size_mm))
        ET.SubElement(visual, "material", name=material)

    def cylinder(
        self, link: str, T: np.ndarray, radius_mm: float, length_mm: float, material: str
    ) -> None:
        """A cylinder about the local z of ``T`` (mm), centred at ``T``'s origin."""
        visual = ET.SubElement(self.links[link], "visual")
        _origin(visual, T)
        geometry = ET.SubElement(visual, "geometry")
        ET.SubElement(
            geometry, "cylinder", radius=_num(radius_mm * MM_TO_M), length=_num(length_mm * MM_TO_M)
        )
        ET.SubElement(visual, "material", name=material)

    def segment(
        self, link: str, p: np.ndarray, q: np.ndarray, radius_mm: float, material: str
    ) -> None:
        """A cylinder from point ``p`` to ``q`` (mm, link frame); nothing if they coincide."""
        p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
        length = float(np.linalg.norm(q - p))
        if length < 1e-9:
            return
        T = translation((p + q) / 2)
        T[:3, :3] = frame_with_z(q - p)
        self.cylinder(link, T, radius_mm, length, material)

    def collision(self, link: str, name: str, T: np.ndarray, tag: str, **attributes: str) -> None:
        """``<collision name>`` in ``link`` at ``T`` (mm) holding ``<tag attributes/>``."""
        collision = ET.SubElement(self.links[link], "collision", name=name)
        _origin(collision, T)
        ET.SubElement(ET.SubElement(collision, "geometry"), tag, **attributes)

    def text(self) -> str:
        ET.indent(self.robot, space="  ")
        return '<?xml version="1.0"?>\n' + ET.tostring(self.robot, encoding="unicode") + "\n"


def _scale(g: CellGeometry) -> float:
    """A characteristic length of the arm (mm) that sizes the visual geometry."""
    return max(float(np.abs(g.arm_dh[:, 1:3]).sum()) / 2, 200.0)


def _add_track_and_arm(b: _Builder, g: CellGeometry) -> None:
    L = _scale(g)
    r = 0.05 * L
    b.comment("track: prismatic joint along [track] axis; position = track_d / 1000 m")
    b.link("track_rail")
    b.joint("track_mount", "fixed", "world", "track_rail", g.track_origin)
    axis_local = g.track_origin[:3, :3].T @ g.track_axis
    lo, hi = (float(v) for v in g.track_limits)
    rail = translation(axis_local * (lo + hi) / 2 + [0.0, 0.0, -1.5 * r])
    rail[:3, :3] = frame_with_z(axis_local)
    b.box("track_rail", rail, (2 * r, 2 * r, max(hi - lo, 1.0) + 6 * r), "track")
    b.link("arm_base")
    b.joint(
        TRACK_JOINT,
        "prismatic",
        "track_rail",
        "arm_base",
        np.eye(4),
        axis=axis_local,
        limits=(lo * 1e-3, hi * 1e-3, g.track_speed * 1e-3, g.track_accel * 1e-3),
    )
    b.box("arm_base", translation([0.0, 0.0, -0.5 * r]), (6 * r, 6 * r, r), "track")
    b.comment("arm: standard DH rows; link_i = DH frame i-1 turned by sign_i q_i + offset_i")
    previous_fixed = np.eye(4)
    parent = "arm_base"
    for i, (alpha, a, d, offset) in enumerate(g.arm_dh, start=1):
        child = f"link_{i}"
        b.link(child)
        lo_q, hi_q = (float(v) for v in g.arm_limits[i - 1])
        b.joint(
            g.arm_joint_names[i - 1],
            "revolute",
            parent,
            child,
            previous_fixed @ homogeneous(rot_z(offset)),
            axis=(0.0, 0.0, float(g.arm_sign[i - 1])),
            limits=(lo_q, hi_q, float(g.arm_speed[i - 1]), float(g.arm_accel[i - 1])),
        )
        b.cylinder(child, np.eye(4), 1.2 * r, 2.4 * r, "joint")
        elbow = np.array([0.0, 0.0, d])
        b.segment(child, np.zeros(3), elbow, r, "arm")
        b.segment(child, elbow, elbow + np.array([a, 0.0, 0.0]), r, "arm")
        previous_fixed = dh_fixed(alpha, a, d)
        parent = child
    b.link("flange")
    b.joint("flange_mount", "fixed", parent, "flange", previous_fixed)
    b.cylinder("flange", translation([0.0, 0.0, 0.1 * r]), 0.8 * r, 0.2 * r, "joint")
    b.segment("flange", np.zeros(3), g.tool[:3, 3], 0.35 * r, "torch")
    b.link("torch_tip")
    b.joint("torch_mount", "fixed", "flange", "torch_tip", g.tool)
    b.link("weld_point")
    b.joint("weld_point_mount", "fixed", "torch_tip", "weld_point", translation([0, 0, g.stickout]))


def _add_table_and_part(b: _Builder, g: CellGeometry, seam: np.ndarray | None) -> None:
    L = _scale(g)
    r = 0.05 * L
    b.comment(
        "table: standard DH rows, revolute joints with [table] joint_limits_deg and "
        "joint_speed_deg_s; joints held by [table] fixed are fixed joints"
    )
    b.link("table_origin")
    b.joint("table_mount", "fixed", "world", "table_origin", g.table_base)
    b.box("table_origin", translation([0.0, 0.0, -1.5 * r]), (5 * r, 5 * r, 3 * r), "table")
    previous_fixed = np.eye(4)
    parent = "table_origin"
    for j, (alpha, a, d, offset) in enumerate(g.table_dh, start=1):
        child = f"table_link_{j}"
        b.link(child)
        name = table_joint_name(j)
        if j in g.table_fixed:
            held = previous_fixed @ homogeneous(rot_z(offset + g.table_fixed[j]))
            b.joint(name, "fixed", parent, child, held)
        else:
            lo_j, hi_j = (float(v) for v in g.table_limits[j - 1])
            b.joint(
                name,
                "revolute",
                parent,
                child,
                previous_fixed @ homogeneous(rot_z(offset)),
                axis=(0.0, 0.0, 1.0),
                limits=(lo_j, hi_j, float(g.table_speed[j - 1]), float(g.table_accel[j - 1])),
            )
            b.cylinder(child, np.eye(4), 1.4 * r, 2.0 * r, "table")
        elbow = np.array([0.0, 0.0, d])
        b.segment(child, np.zeros(3), elbow, 0.8 * r, "table")
        b.segment(child, elbow, elbow + np.array([a, 0.0, 0.0]), 0.8 * r, "table")
        previous_fixed = dh_fixed(alpha, a, d)
        parent = child
    b.link("table_top")
    b.joint("table_top_mount", "fixed", parent, "table_top", previous_fixed)
    b.cylinder("table_top", translation([0.0, 0.0, -0.25 * r]), 4 * r, 0.5 * r, "table")
    b.link("part")
    b.joint("part_mount", "fixed", "table_top", "part", g.table_part)
    if seam is not None and len(seam) > 1:
        b.comment("the seam, part frame: a line strip of thin cylinders")
        keep = frame_indices(len(seam), SEAM_SEGMENTS_MAX + 1)
        for k0, k1 in itertools.pairwise(keep):
            b.segment("part", seam[k0], seam[k1], 0.08 * r, "seam")


def frame_link(g: CellGeometry, frame: str) -> tuple[str, np.ndarray]:
    """The URDF link that a body's ``frame`` (:data:`weldgen.clearance.shapes.FRAMES`) is
    fixed to, and the frame's pose in that link, ``link_T_frame`` (4, 4), mm.

    DH frame ``i`` of the arm is ``link_i`` times the constant part of row ``i``
    (``dh_fixed``), frame 6 is ``flange``; the table's likewise, its last frame is
    ``table_top``.

    Raises
    ------
    ExportError
        ``frame`` names no frame of this cell.
    """
    fixed = {"world": "world", "track": "arm_base", "table0": "table_origin", "part": "part"}
    if frame in fixed:
        return fixed[frame], np.eye(4)
    for prefix, link, last, dh in (
        ("arm", "link_", "flange", g.arm_dh),
        ("table", "table_link_", "table_top", g.table_dh),
    ):
        number = frame.removeprefix(prefix)
        if frame.startswith(prefix) and number.isdigit() and 1 <= int(number) <= len(dh):
            i = int(number)
            if i == len(dh):
                return last, np.eye(4)
            alpha, a, d, _offset = dh[i - 1]
            return f"{link}{i}", dh_fixed(alpha, a, d)
    raise ExportError(f"a body is fixed to frame {frame!r}, which this cell does not have")


def _mesh_name(stem: str, body: str, k: int, n_meshes: int) -> str:
    return f"{stem}.{body}.stl" if n_meshes == 1 else f"{stem}.{body}_{k}.stl"


def _add_body(
    b: _Builder, g: CellGeometry, body: Body, stem: str, meshes: dict[str, bytes]
) -> None:
    """The ``<collision>`` elements of ``body`` in its frame's link; a mesh's STL (metres)
    is added to ``meshes``."""
    link, T_frame = frame_link(g, body.frame)
    if link not in b.links:
        raise ExportError(f"body {body.name}: its frame {body.frame!r} has no link")
    n_meshes = sum(isinstance(s, Mesh) for s in body.shapes)
    k_mesh = 0
    for k, shape in enumerate(body.shapes):
        name = body.name if len(body.shapes) == 1 else f"{body.name}_{k}"
        if isinstance(shape, Capsule):
            a, c = np.asarray(shape.a, dtype=float), np.asarray(shape.b, dtype=float)
            radius = {"radius": _num(shape.radius * MM_TO_M)}
            length = float(np.linalg.norm(c - a))
            if length > 1e-9:
                T = translation((a + c) / 2)
                T[:3, :3] = frame_with_z(c - a)
                b.collision(
                    link, name, T_frame @ T, "cylinder", **radius, length=_num(length * MM_TO_M)
                )
            b.collision(link, f"{name}_a", T_frame @ translation(a), "sphere", **radius)
            b.collision(link, f"{name}_b", T_frame @ translation(c), "sphere", **radius)
        elif isinstance(shape, Box):
            size = " ".join(_num(2 * h * MM_TO_M) for h in shape.half)
            b.collision(link, name, T_frame @ shape.pose, "box", size=size)
        elif isinstance(shape, Cylinder):
            b.collision(
                link,
                name,
                T_frame @ shape.pose,
                "cylinder",
                radius=_num(shape.radius * MM_TO_M),
                length=_num(2 * shape.half_length * MM_TO_M),
            )
        else:
            file = _mesh_name(stem, body.name, k_mesh, n_meshes)
            k_mesh += 1
            header = f"weldgen body {body.name}, frame {body.frame}, metres"
            meshes[file] = stl_bytes(shape.vertices * MM_TO_M, shape.faces, header)
            b.collision(link, name, T_frame, "mesh", filename=file)


def _add_bodies(b: _Builder, g: CellGeometry, bodies: Bodies, stem: str) -> dict[str, bytes]:
    """Every body's collision geometry, the part's as a mesh (also its visual)."""
    meshes: dict[str, bytes] = {}
    b.comment(
        f"collision geometry: the bodies of the clearance check (margin {_num(bodies.margin)} "
        "mm); a capsule is a cylinder and two spheres"
    )
    for body in bodies.bodies:
        _add_body(b, g, body, stem, meshes)
    if bodies.part is not None:
        file = f"{stem}.part.stl"
        mesh = bodies.part.mesh
        meshes[file] = stl_bytes(mesh.vertices * MM_TO_M, mesh.faces, "weldgen part, metres")
        visual = ET.SubElement(b.links["part"], "visual", name="part")
        _origin(visual, np.eye(4))
        ET.SubElement(ET.SubElement(visual, "geometry"), "mesh", filename=file)
        ET.SubElement(visual, "material", name="part")
        b.collision("part", "part", np.eye(4), "mesh", filename=file)
    return meshes


class UrdfFiles(NamedTuple):
    """The URDF and the mesh files it names (beside it): ``{file name: binary STL}``."""

    text: str
    meshes: dict[str, bytes]


def urdf_files(
    geometry: CellGeometry,
    *,
    seam: np.ndarray | None = None,
    bodies: Bodies | None = None,
    stem: str = "cell",
    name: str = "weldgen_cell",
) -> UrdfFiles:
    """The URDF document of a cell and its mesh files.

    Parameters
    ----------
    geometry : CellGeometry
        The cell, mm and rad.
    seam : (M, 3) array, optional
        Seam points in the part frame, mm, drawn as a line strip of thin cylinders
        (at most :data:`SEAM_SEGMENTS_MAX`).
    bodies : Bodies, optional
        The cell's bodies: each gets ``<collision>`` elements in the link of its frame
        (:func:`frame_link`); the part mesh is also the part's ``<visual>``.
    stem : str
        Mesh files are named ``{stem}.part.stl`` and ``{stem}.{body}.stl``, and referred
        to by that relative name: write them beside the URDF (``weldgen export urdf``
        takes the URDF file's stem).
    name : str
        The ``<robot name>``.

    Returns
    -------
    UrdfFiles
        URDF XML (metres and radians) and the binary STL files (metres) it names.
    """
    b = _Builder(name)
    b.comment(
        f"written by weldgen {__version__} from {comment_text(geometry.source)}; lengths in metres "
        "(cell mm / 1000), angles in radians"
    )
    b.link("world")
    _add_track_and_arm(b, geometry)
    _add_table_and_part(b, geometry, seam)
    meshes = _add_bodies(b, geometry, bodies, stem) if bodies is not None else {}
    return UrdfFiles(b.text(), meshes)


def urdf_text(
    geometry: CellGeometry,
    *,
    seam: np.ndarray | None = None,
    bodies: Bodies | None = None,
    stem: str = "cell",
    name: str = "weldgen_cell",
) -> str:
    """The URDF document of a cell (:func:`urdf_files` without the mesh files)."""
    return urdf_files(geometry, seam=seam, bodies=bodies, stem=stem, name=name).text
