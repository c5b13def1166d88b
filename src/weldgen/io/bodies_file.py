"""The cell's bodies in a plan folder: ``bodies.json`` and ``part.stl``.

Public names: :func:`write_bodies`, :func:`read_bodies`, :func:`stl_bytes`,
:func:`read_stl`, :class:`StoredPart`, ``BODIES_FILE``, ``PART_FILE``. ``weldgen plan``
writes the bodies its clearance check used (:class:`weldgen.clearance.shapes.Bodies`), so
that the exports (URDF collision geometry, the view) show exactly those without meshing
the part again: ``bodies.json`` holds every primitive in the frame it is fixed to, the
pairs and the margin, and names the mesh files; ``part.stl`` is the part's boundary
(binary STL, Part frame, **mm**, as ``[part] mesh`` takes it). docs/export-urdf.md,
*Collision geometry*, gives the format.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..clearance.shapes import Bodies, Body, Box, Capsule, Cylinder, Mesh, Shape
from ..errors import ExportError

__all__ = [
    "BODIES_FILE",
    "FORMAT",
    "PART_FILE",
    "StoredPart",
    "primitive_json",
    "read_bodies",
    "read_stl",
    "stl_bytes",
    "write_bodies",
]

BODIES_FILE = "bodies.json"
PART_FILE = "part.stl"
FORMAT = "weldgen bodies 1"
"""The ``format`` of ``bodies.json``; a reader refuses any other."""

_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
_SAFE_NAME = re.compile(r"[^A-Za-z0-9_.-]")


def stl_bytes(vertices: np.ndarray, faces: np.ndarray, header: str = "weldgen mesh") -> bytes:
    """A binary STL of the triangles ``faces`` (F, 3) of ``vertices`` (V, 3), in the
    vertices' unit (STL has none). Normals from the right-hand rule; float32, as STL is."""
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    tri = v[f]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    records = np.zeros(len(f), dtype=_STL_RECORD)
    records["normal"], records["vertices"] = n, tri
    # An ASCII STL starts with "solid": a binary header must not.
    head = header.encode("ascii", "replace")[:80].ljust(80, b" ")
    if head.lower().startswith(b"solid"):
        head = (b"mesh " + head)[:80]
    return head + np.uint32(len(f)).tobytes() + records.tobytes()


def read_stl(data: bytes, source: str = "<stl>") -> Mesh:
    """The mesh of a binary STL (vertices shared where they coincide exactly).

    Raises
    ------
    ExportError
        The data is not a binary STL (too short, or its length is not its triangle count's).
    """
    if len(data) < 84:
        raise ExportError(f"{source}: not a binary STL (only {len(data)} bytes)")
    count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    if len(data) != 84 + count * _STL_RECORD.itemsize:
        raise ExportError(f"{source}: not a binary STL ({len(data)} bytes for {count} triangles)")
    records = np.frombuffer(data, dtype=_STL_RECORD, count=count, offset=84)
    corners = records["vertices"].reshape(-1, 3).astype(float)
    if not np.isfinite(corners).all():
        raise ExportError(f"{source}: a vertex is not a finite number")
    vertices, index = np.unique(corners, axis=0, return_inverse=True)
    return Mesh(vertices=vertices, faces=index.reshape(-1, 3).astype(np.int64))


@dataclass(frozen=True, eq=False)
class StoredPart:
    """The part as a plan folder keeps it: its boundary, for export and drawing.

    It has the attributes of :class:`weldgen.clearance.shapes.PartSolid`; distances need
    the cell itself (``weldgen plan``), so :meth:`signed_distance` is refused.
    """

    mesh: Mesh
    extent: np.ndarray
    source: str
    accuracy: float

    def signed_distance(self, points: np.ndarray, band: float) -> np.ndarray:
        """Refused: a stored part is for export and drawing only."""
        raise NotImplementedError(
            f"{self.source}: the part read from a plan folder is for export and drawing; "
            "plan the cell to measure distances"
        )


def _mesh_file(body: Body, k: int, n_meshes: int) -> str:
    stem = _SAFE_NAME.sub("_", body.name)
    return f"{stem}.stl" if n_meshes == 1 else f"{stem}_{k}.stl"


def _plain(a: Any) -> Any:
    return (np.asarray(a, dtype=float) + 0.0).tolist()


def primitive_json(shape: Shape, number: Callable[[Any], Any] = _plain) -> dict[str, Any] | None:
    """The JSON fields of a capsule, box or cylinder (``bodies.json``'s, the view's), each
    number written by ``number``; None for a mesh (each writer has its own form)."""
    if isinstance(shape, Capsule):
        return {
            "type": "capsule", "a": number(shape.a), "b": number(shape.b),
            "radius": number(shape.radius),
        }  # fmt: skip
    if isinstance(shape, Box):
        return {"type": "box", "pose": number(shape.pose), "half": number(shape.half)}
    if isinstance(shape, Cylinder):
        return {
            "type": "cylinder", "pose": number(shape.pose), "radius": number(shape.radius),
            "half_length": number(shape.half_length),
        }  # fmt: skip
    return None


def _shape_json(shape: Shape, file: str | None) -> dict[str, Any]:
    return primitive_json(shape) or {"type": "mesh", "file": file}


def write_bodies(folder: Path, bodies: Bodies) -> list[str]:
    """Write ``bodies.json``, ``part.stl`` (if the cell has a part) and one STL per mesh
    shape of another body into ``folder`` (mm); return the file names written.

    ``weldgen plan`` calls it on its temporary folder (``write_plan_dir``'s ``extra``).
    """
    folder = Path(folder)
    written: list[str] = []
    entries = []
    for body in bodies.bodies:
        n_meshes = sum(isinstance(s, Mesh) for s in body.shapes)
        shapes = []
        k = 0
        for shape in body.shapes:
            file = None
            if isinstance(shape, Mesh):
                file = _mesh_file(body, k, n_meshes)
                header = f"weldgen body {body.name}, frame {body.frame}, mm"
                (folder / file).write_bytes(stl_bytes(shape.vertices, shape.faces, header))
                written.append(file)
                k += 1
            shapes.append(_shape_json(shape, file))
        entries.append(
            {
                "name": body.name,
                "group": body.group,
                "frame": body.frame,
                "source": body.source,
                "shapes": shapes,
            }
        )
    part = None
    if bodies.part is not None:
        mesh = bodies.part.mesh
        (folder / PART_FILE).write_bytes(stl_bytes(mesh.vertices, mesh.faces, "weldgen part, mm"))
        written.append(PART_FILE)
        part = {
            "mesh": PART_FILE,
            "source": bodies.part.source,
            "extent": (np.asarray(bodies.part.extent, dtype=float) + 0.0).tolist(),
            "accuracy": float(bodies.part.accuracy),
        }
    document = {
        "format": FORMAT,
        "units": "mm",
        "margin": float(bodies.margin),
        "pairs": [list(p) for p in bodies.pairs],
        "allowed": [list(a) for a in bodies.allowed],
        "bodies": entries,
        "part": part,
    }
    text = json.dumps(document, indent=1, allow_nan=False) + "\n"
    (folder / BODIES_FILE).write_text(text, encoding="utf-8", newline="\n")
    written.append(BODIES_FILE)
    return written


def _array(value: Any, shape: tuple[int, ...], where: str) -> np.ndarray:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ExportError(f"{where}: expected numbers") from None
    if a.shape != shape or not np.isfinite(a).all():
        raise ExportError(f"{where}: expected finite numbers of shape {shape}, got {a.shape}")
    return a


def _shape(entry: Any, folder: Path, where: str) -> Shape:
    if not isinstance(entry, dict):
        raise ExportError(f"{where}: expected an object")
    kind = entry.get("type")
    try:
        if kind == "capsule":
            return Capsule(
                a=_array(entry["a"], (3,), f"{where}.a"),
                b=_array(entry["b"], (3,), f"{where}.b"),
                radius=float(_array(entry["radius"], (), f"{where}.radius")),
            )
        if kind == "box":
            return Box(
                pose=_array(entry["pose"], (4, 4), f"{where}.pose"),
                half=_array(entry["half"], (3,), f"{where}.half"),
            )
        if kind == "cylinder":
            return Cylinder(
                pose=_array(entry["pose"], (4, 4), f"{where}.pose"),
                radius=float(_array(entry["radius"], (), f"{where}.radius")),
                half_length=float(_array(entry["half_length"], (), f"{where}.half_length")),
            )
        if kind == "mesh":
            return _read_mesh_file(folder, entry["file"], where)
    except KeyError as exc:
        raise ExportError(f"{where}: missing {exc.args[0]!r}") from None
    raise ExportError(f"{where}: unknown shape type {kind!r}")


def _read_mesh_file(folder: Path, name: Any, where: str) -> Mesh:
    if not (isinstance(name, str) and name and Path(name).name == name):
        raise ExportError(f"{where}: expected a file name in the plan folder, got {name!r}")
    path = folder / name
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ExportError(f"cannot read {path} ({exc.strerror or exc})") from None
    return read_stl(data, str(path))


def read_bodies(folder: Path) -> Bodies | None:
    """The bodies a plan folder holds (:func:`write_bodies`), or None if it has no
    ``bodies.json`` (a plan written before the clearance check).

    Raises
    ------
    ExportError
        ``bodies.json`` or a mesh file it names is unreadable or malformed.
    """
    folder = Path(folder)
    path = folder / BODIES_FILE
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ExportError(f"cannot read {path} ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else None
        raise ExportError(f"{path}: format {got!r}; this weldgen reads {FORMAT!r}")
    try:
        entries = list(data["bodies"])
        bodies = []
        for m, e in enumerate(entries):
            where = f"{path}: bodies[{m}]"
            shapes = tuple(
                _shape(s, folder, f"{where}.shapes[{k}]") for k, s in enumerate(e["shapes"])
            )
            bodies.append(
                Body(
                    name=str(e["name"]),
                    group=str(e["group"]),
                    frame=str(e["frame"]),
                    shapes=shapes,
                    source=str(e.get("source", "")),
                )
            )
        part = None
        if data["part"] is not None:
            p = data["part"]
            part = StoredPart(
                mesh=_read_mesh_file(folder, p["mesh"], f"{path}: part.mesh"),
                extent=_array(p["extent"], (3, 2), f"{path}: part.extent"),
                source=str(p["source"]),
                accuracy=float(_array(p["accuracy"], (), f"{path}: part.accuracy")),
            )
        pairs = tuple((str(a), str(b)) for a, b in data["pairs"])
        allowed = tuple((str(a), str(b), str(why)) for a, b, why in data["allowed"])
        margin = float(_array(data["margin"], (), f"{path}: margin"))
    except (KeyError, TypeError, ValueError) as exc:
        raise ExportError(f"{path}: malformed ({type(exc).__name__}: {exc})") from None
    return Bodies(bodies=tuple(bodies), part=part, pairs=pairs, allowed=allowed, margin=margin)
