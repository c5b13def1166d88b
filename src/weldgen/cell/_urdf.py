"""The kinematic chain of a plain URDF file, from a base link to a tip link (``[robot] urdf``).

Plain URDF only (XML, no xacro, no ROS package lookups): ``<joint>`` elements with
``<parent link>``, ``<child link>``, ``<origin xyz rpy>`` (metres, rad; default 0),
``<axis xyz>`` (default ``1 0 0``) and ``<limit lower upper velocity>``. A joint maps its
child's frame into its parent's by ``Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll) Rot(axis, q)``
(the URDF specification). The chain from ``base`` to ``tip`` may hold revolute,
continuous and fixed joints. Every problem is a catalogued
:class:`~weldgen.errors.CellError` naming ``robot.urdf`` (or its ``file``, ``base`` or
``tip``); docs/cell-file.md, ``[robot] urdf``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np

from ..errors import did_you_mean
from ._messages import cell_error, show

__all__ = ["MAX_URDF_BYTES", "UrdfChain", "read_urdf_chain"]

MAX_URDF_BYTES: Final = 20_000_000
"""The largest URDF file read (bytes)."""

_MOVING: Final = ("revolute", "continuous")
_KNOWN_TYPES: Final = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


@dataclass(frozen=True)
class UrdfChain:
    """The chain's moving joints at the robot's zero, in the base link's frame, mm and rad.

    ``points`` (6, 3) and ``directions`` (6, 3): each joint's axis as a line (the joint
    turns by ``q`` about ``directions[i]``, right-handed); ``flange`` (4, 4): the tip
    link's frame; ``names``: the joints' names; ``limits`` (6, 2) rad and ``speeds`` (6,)
    rad/s, NaN where the URDF gives none (continuous joints, no ``<limit>``).
    """

    names: tuple[str, ...]
    points: np.ndarray
    directions: np.ndarray
    flange: np.ndarray
    limits: np.ndarray
    speeds: np.ndarray


def _rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` (URDF fixed-axis roll, pitch, yaw)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray  # (4, 4), mm
    axis: np.ndarray  # (3,), unit
    lower: float | None
    upper: float | None
    velocity: float | None


def _floats(text: str | None, count: int, default: float, where: str, path: str) -> list[float]:
    if text is None:
        return [default] * count
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise cell_error(
            "robot.urdf.file", "urdf-invalid", path=path,
            reason=f"{where} must be {count} finite numbers, got {show(text)}",
        )  # fmt: skip
    return values


def _optional_float(element: ET.Element | None, name: str, where: str, path: str) -> float | None:
    if element is None or element.get(name) is None:
        return None
    return _floats(element.get(name), 1, 0.0, f"{where} {name}", path)[0]


def _read_joint(element: ET.Element, path: str) -> _Joint:
    name = element.get("name") or "(unnamed)"
    kind = element.get("type") or ""
    where = f"joint {name}"
    parent, child = element.find("parent"), element.find("child")
    if parent is None or child is None or not parent.get("link") or not child.get("link"):
        raise cell_error(
            "robot.urdf.file", "urdf-invalid", path=path,
            reason=f"{where} needs <parent link=...> and <child link=...>",
        )  # fmt: skip
    if kind not in _KNOWN_TYPES:
        raise cell_error(
            "robot.urdf.file", "urdf-invalid", path=path,
            reason=f"{where} has the unknown type {show(kind)}",
        )  # fmt: skip
    origin = element.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, 3, 0.0,
                  f"{where} origin xyz", path)  # fmt: skip
    rpy = _floats(origin.get("rpy") if origin is not None else None, 3, 0.0,
                  f"{where} origin rpy", path)  # fmt: skip
    T = np.eye(4)
    T[:3, :3] = _rpy(*rpy)
    T[:3, 3] = np.array(xyz) * 1000.0
    axis_el = element.find("axis")
    axis_text = axis_el.get("xyz") if axis_el is not None else None
    axis = np.array(_floats(axis_text, 3, 0.0, f"{where} axis xyz", path))
    if axis_text is None:
        axis = np.array([1.0, 0.0, 0.0])
    norm = float(np.linalg.norm(axis))
    if kind in _MOVING and norm < 1e-12:
        raise cell_error(
            "robot.urdf.file", "urdf-invalid", path=path, reason=f"{where} has a zero axis"
        )
    limit = element.find("limit")
    return _Joint(
        name=name,
        kind=kind,
        parent=str(parent.get("link")),
        child=str(child.get("link")),
        origin=T,
        axis=axis / norm if norm >= 1e-12 else axis,
        lower=_optional_float(limit, "lower", f"{where} limit", path),
        upper=_optional_float(limit, "upper", f"{where} limit", path),
        velocity=_optional_float(limit, "velocity", f"{where} limit", path),
    )


def _parse(path: Path, shown: str) -> tuple[set[str], list[_Joint]]:
    try:
        size = path.stat().st_size
        if size > MAX_URDF_BYTES:
            raise cell_error(
                "robot.urdf.file", "urdf-unreadable", path=shown,
                reason=f"{size} bytes; at most {MAX_URDF_BYTES} are read",
            )  # fmt: skip
        raw = path.read_bytes()
    except OSError as exc:
        raise cell_error(
            "robot.urdf.file", "urdf-unreadable", path=shown, reason=exc.strerror or str(exc)
        ) from None
    if b"<!DOCTYPE" in raw or b"<!ENTITY" in raw:
        raise cell_error(
            "robot.urdf.file", "urdf-invalid", path=shown,
            reason="document type declarations and entities are not allowed",
        )  # fmt: skip
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        raise cell_error("robot.urdf.file", "urdf-syntax", path=shown, reason=str(exc)) from None
    if root.tag != "robot":
        raise cell_error(
            "robot.urdf.file", "urdf-invalid", path=shown,
            reason=f"the root element is <{root.tag}>, not <robot>",
        )  # fmt: skip
    if any(str(el.tag).startswith("{") for el in root.iter()):
        raise cell_error(
            "robot.urdf.file", "urdf-invalid", path=shown,
            reason="it has namespaced (xacro) elements; expand it first (xacro robot.urdf.xacro)",
        )  # fmt: skip
    links = {str(el.get("name")) for el in root.findall("link") if el.get("name")}
    joints = [_read_joint(el, shown) for el in root.findall("joint")]
    return links, joints


def read_urdf_chain(path: Path, base: str, tip: str, shown: str) -> UrdfChain:
    """The chain ``base -> tip`` of the URDF at ``path`` (``shown`` names it in messages).

    Raises
    ------
    CellError
        Codes ``urdf-unreadable``, ``urdf-syntax``, ``urdf-invalid``, ``urdf-no-link``,
        ``urdf-not-chain``, ``urdf-joint-type``, ``urdf-joint-count``.
    """
    links, joints = _parse(path, shown)
    for key, name in (("robot.urdf.base", base), ("robot.urdf.tip", tip)):
        if name not in links:
            raise cell_error(
                key, "urdf-no-link", name=show(name), path=shown,
                hint=did_you_mean(name, sorted(links)), known=", ".join(sorted(links)) or "none",
            )  # fmt: skip
    into: dict[str, _Joint] = {}
    for joint in joints:
        if joint.child in into:
            raise cell_error(
                "robot.urdf.file", "urdf-invalid", path=shown,
                reason=f"link {joint.child} is the child of two joints",
            )  # fmt: skip
        into[joint.child] = joint
    chain: list[_Joint] = []
    link = tip
    while link != base:
        joint = into.get(link)
        if joint is None or len(chain) > len(joints):
            raise cell_error(
                "robot.urdf.tip", "urdf-not-chain", tip=show(tip), base=show(base), path=shown,
                reason=f"link {link} has no parent joint" if joint is None else "a loop",
            )  # fmt: skip
        chain.append(joint)
        link = joint.parent
    chain.reverse()
    for joint in chain:
        if joint.kind not in (*_MOVING, "fixed"):
            raise cell_error("robot.urdf", "urdf-joint-type", name=joint.name, kind=joint.kind)
    moving = [j for j in chain if j.kind in _MOVING]
    if len(moving) != 6:
        raise cell_error(
            "robot.urdf", "urdf-joint-count", count=len(moving), base=base, tip=tip,
            names=", ".join(j.name for j in moving) or "none",
        )  # fmt: skip
    T = np.eye(4)
    points, directions, limits, speeds = [], [], [], []
    for joint in chain:
        T = T @ joint.origin
        if joint.kind in _MOVING:
            points.append(T[:3, 3].copy())
            directions.append(T[:3, :3] @ joint.axis)
            bounded = (
                joint.kind == "revolute"
                and joint.lower is not None
                and joint.upper is not None
                and joint.lower < joint.upper
            )
            limits.append((joint.lower, joint.upper) if bounded else (math.nan, math.nan))
            fast = joint.velocity is not None and joint.velocity > 0
            speeds.append(joint.velocity if fast else math.nan)
    return UrdfChain(
        names=tuple(j.name for j in moving),
        points=np.array(points),
        directions=np.array(directions),
        flange=T,
        limits=np.array(limits, dtype=float),
        speeds=np.array(speeds, dtype=float),
    )
