"""The resolved cell: frozen dataclasses in internal units (mm, rad).

Public names: :class:`Cell` and one class per section (:class:`Robot`, :class:`Track`,
:class:`Table`, :class:`Part`, :class:`Seam`, :class:`Torch`, :class:`Process`,
:class:`Weave`, :class:`Constraints`), ``BACKENDS``. Every matrix is a read-only
``float64`` NumPy array. Frames (O, B, Torg, Tbl, Part, 6): docs/conventions.md; the keys:
docs/cell-file.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from types import MappingProxyType
from typing import Any

import numpy as np
import sympy

from ..errors import CellWarning
from ..geometry.arrays import frozen
from ..geometry.opw_class import OPWParameters
from ._bodies import CLEARANCE, TORCH_RADIUS, estimated_link_radii
from ._limits import TRACK_ACCEL, TRACK_SPEED, default_accel, table_defaults
from .catalogue import CATALOGUE

__all__ = [
    "BACKENDS",
    "COORDINATES",
    "REDUNDANCY_METHODS",
    "REDUNDANCY_TOLERANCE",
    "Cell",
    "Constraints",
    "Part",
    "Process",
    "Redundancy",
    "Robot",
    "Seam",
    "Table",
    "Torch",
    "Track",
    "Weave",
]

BACKENDS = ("c", "numpy")
"""Values accepted for ``weldgen.backend`` in ``cell.json``."""

COORDINATES: Mapping[str, tuple[str, str, str]] = MappingProxyType(
    {"cylindrical": ("r", "alpha", "z"), "cartesian": ("x", "y", "z")}
)
"""The two coordinate forms of ``[part] surface`` and ``[seam]``: form -> variable names
(part frame; ``z`` is the same in both)."""
REDUNDANCY_METHODS = ("smooth", "paper")
"""Values of ``[redundancy] method``, the default first (docs/redundancy.md)."""

REDUNDANCY_TOLERANCE = 1.0
"""mm: the default ``[redundancy] tolerance``, how far ``H`` may leave the paper's optimum
(docs/redundancy.md, "The tolerance")."""

WV15_TOLERANCE = 1e-9
"""rad and mm: how close DH rows must be to the WV15's for :attr:`Robot.is_wv15`."""


def frozen_array(values: Any, shape: tuple[int | None, ...]) -> np.ndarray:
    """A read-only float64 copy of ``values``, checked against ``shape`` (None: any).

    Raises
    ------
    ValueError
        ``values`` does not have that shape.
    """
    array = np.array(values, dtype=float)
    if array.ndim != len(shape) or any(
        want is not None and have != want for have, want in zip(array.shape, shape, strict=True)
    ):
        raise ValueError(f"expected an array of shape {shape}, got {array.shape}")
    return frozen(array)


def dh_radians(rows_deg: Sequence[Sequence[float]]) -> np.ndarray:
    """DH rows ``[alpha_deg, a, d, offset_deg]`` -> read-only ``[alpha, a, d, offset]`` (rad)."""
    rows = np.array(rows_deg, dtype=float).reshape(-1, 4)
    rows[:, [0, 3]] = np.radians(rows[:, [0, 3]])
    return frozen_array(rows, (None, 4))


@cache
def arm_model_dh(name: str) -> np.ndarray:
    """The DH rows ``[alpha, a, d, offset]`` (rad, mm, mm, rad) of built-in arm ``name``
    (:data:`~weldgen.cell.catalogue.CATALOGUE`), read-only (6, 4), built once per model."""
    return dh_radians(CATALOGUE[name].dh_deg)


def _float_or_none(value: float | None) -> float | None:
    return None if value is None else float(value) + 0.0


def _plain(values: np.ndarray) -> list[Any]:
    """Nested lists of plain Python floats (``-0.0`` written as ``0.0``)."""
    return (np.asarray(values, dtype=float) + 0.0).tolist()


@dataclass(frozen=True, eq=False)
class Robot:
    """The six-axis arm, an arm of the ortho-parallel spherical-wrist class (docs/opw.md).

    Attributes
    ----------
    model : str or None
        Built-in model key (``"wv15"``, ``weldgen models``), or None when the cell gave
        its own ``dh`` or ``urdf``.
    dh : numpy.ndarray, shape (6, 4)
        Standard DH rows ``[alpha, a, d, offset]``: rad, mm, mm, rad;
        ``A_i = Rz(joint_sign_i q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` with ``q``
        the robot's own joint values. For a URDF arm, the class's rows
        (:func:`~weldgen.geometry.opw_class.opw_dh_rows`, offsets ``theta0 - offsets``).
    tool : numpy.ndarray, shape (4, 4)
        ``6_T_tip``: flange frame 6 to torch tip, mm.
    joint_limits : numpy.ndarray, shape (6, 2)
        ``[lo, hi]`` per joint, rad.
    joint_sign : numpy.ndarray, shape (6,)
        +1 or -1 per joint (int).
    joint_speed : numpy.ndarray, shape (6,)
        Largest joint speeds, rad/s, > 0.
    joint_accel : numpy.ndarray, shape (6,)
        Largest joint accelerations, rad/s^2, > 0.
    opw : OPWParameters
        The class check's parameters (``a1 .. c4`` mm, offsets rad, signs).
    joint_names : tuple of 6 str
        The joints' names (the URDF's or the model's; ``q1 .. q6`` for DH rows).
    source : str
        Where the arm comes from: the model's sources, the URDF file and chain, or
        ``"[robot] dh"``.
    branch : str
        ``[robot] branch``: ``"auto"`` or three signs shoulder/elbow/wrist, e.g. ``"++-"``
        (docs/conventions.md, "Branches and turns").
    home : numpy.ndarray, shape (6,), or None
        ``[robot] home_deg`` in rad: the first sample takes the branch and the turns
        nearest it.
    link_radii : numpy.ndarray, shape (7,)
        ``[robot] link_radii``, mm: the radii of the base column and of links 1..6 for the
        clearance check (docs/clearance.md); None (not given): the model's, or
        :func:`~weldgen.cell._bodies.estimated_link_radii` of :attr:`reach`.
    """

    model: str | None
    dh: np.ndarray
    tool: np.ndarray
    joint_limits: np.ndarray
    joint_sign: np.ndarray
    joint_speed: np.ndarray
    joint_accel: np.ndarray
    opw: OPWParameters
    joint_names: tuple[str, ...]
    source: str
    branch: str = "auto"
    home: np.ndarray | None = None
    link_radii: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.link_radii is None:
            radii = estimated_link_radii(self.reach)
            object.__setattr__(self, "link_radii", frozen(np.array(radii, dtype=float)))

    @property
    def reach(self) -> float:
        """The arm's reach ``L2 + L3``, mm: the largest distance ``H`` from joint 2's axis
        to the wrist centre (``a2 + d4`` for the WV15, eq. 18)."""
        return float(self.opw.L2 + self.opw.L3)

    @property
    def is_wv15(self) -> bool:
        """Whether the DH rows and joint signs are the built-in WV15's (within 1e-9)."""
        gap = np.abs(np.asarray(self.dh, dtype=float) - arm_model_dh("wv15"))
        return bool(
            np.all(gap <= WV15_TOLERANCE)
            and np.array_equal(np.asarray(self.joint_sign), CATALOGUE["wv15"].joint_sign)
        )

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "dh": _plain(self.dh),
            "tool": _plain(self.tool),
            "joint_limits": _plain(self.joint_limits),
            "joint_sign": [float(s) for s in self.joint_sign],
            "joint_speed": _plain(self.joint_speed),
            "joint_accel": _plain(self.joint_accel),
            "joint_names": list(self.joint_names),
            "branch": self.branch,
            "home": None if self.home is None else _plain(self.home),
            "link_radii": _plain(self.link_radii),
        }


@dataclass(frozen=True, eq=False)
class Track:
    """The linear track carrying the arm base frame B.

    Attributes
    ----------
    origin : numpy.ndarray, shape (4, 4)
        ``O_T_B`` at ``d = 0``, mm.
    axis : numpy.ndarray, shape (3,)
        Unit vector in O along which B translates.
    limits : numpy.ndarray, shape (2,)
        ``[d_min, d_max]``, mm.
    speed : float
        Largest track speed, mm/s, > 0.
    accel : float
        Largest track acceleration, mm/s^2, > 0.
    body_width, body_height : float or None
        ``[track] body``: the rail's width and height, mm, > 0 (docs/clearance.md); None:
        the default of the arm's base column (:func:`~weldgen.cell._bodies.default_rail`).
    """

    origin: np.ndarray
    axis: np.ndarray
    limits: np.ndarray
    speed: float = TRACK_SPEED
    accel: float = TRACK_ACCEL
    body_width: float | None = None
    body_height: float | None = None

    def base_pose(self, d: float | np.ndarray) -> np.ndarray:
        """``O_T_B(d)``: the rotation of ``origin``, its position moved by ``axis * d`` (mm);
        ``d`` a number or an array of shape (...,), the result (..., 4, 4)."""
        d = np.asarray(d, dtype=float)
        pose = np.broadcast_to(np.asarray(self.origin, dtype=float), (*d.shape, 4, 4)).copy()
        pose[..., :3, 3] += d[..., None] * np.asarray(self.axis, dtype=float)
        return pose

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "origin": _plain(self.origin),
            "axis": _plain(self.axis),
            "limits": _plain(self.limits),
            "speed": float(self.speed),
            "accel": float(self.accel),
            "body": {"width": _float_or_none(self.body_width),
                     "height": _float_or_none(self.body_height)},
        }  # fmt: skip


@dataclass(frozen=True, eq=False)
class Table:
    """The part positioner.

    Attributes
    ----------
    base : numpy.ndarray, shape (4, 4)
        ``O_T_Torg``, mm.
    dh : numpy.ndarray, shape (K, 4)
        Standard DH rows ``[alpha, a, d, offset]`` (rad, mm, mm, rad), K >= 1.
    fixed : Mapping[int, float]
        Joints held fixed: 1-based joint number -> joint value, rad. Read-only by
        convention; sorted by joint number.
    part : numpy.ndarray, shape (4, 4)
        ``Tbl_T_Part``: part frame in the table-top frame, mm.
    joint_limits : numpy.ndarray, shape (K, 2)
        ``[lo, hi]`` per joint, rad; None (not given): the defaults of a K-joint table
        (docs/cell-file.md, ``[table]``).
    joint_speed : numpy.ndarray, shape (K,)
        Largest joint speeds, rad/s; None: the defaults.
    joint_accel : numpy.ndarray, shape (K,)
        Largest joint accelerations, rad/s^2; None: the defaults (2.5/s times the speeds).
    branch : str
        ``[table] branch``: ``"auto"``, ``"+"`` or ``"-"``, the sign ``sigma`` of eq. 15
        taken at the first regular sample (docs/table.md).
    home : numpy.ndarray, shape (K,), or None
        ``[table] home_deg`` in rad: the first regular sample takes the branch nearest it,
        and every joint the turns nearest it.
    link_radius : float or None
        ``[table] link_radius``, mm: the capsules of the table's links; None: the default
        (docs/clearance.md).
    top_radius, top_thickness : float or None
        ``[table] top``: the table top, a disc under the part, mm; None: the defaults.
    """

    base: np.ndarray
    dh: np.ndarray
    fixed: Mapping[int, float]
    part: np.ndarray
    joint_limits: np.ndarray | None = None
    joint_speed: np.ndarray | None = None
    joint_accel: np.ndarray | None = None
    branch: str = "auto"
    home: np.ndarray | None = None
    link_radius: float | None = None
    top_radius: float | None = None
    top_thickness: float | None = None

    def __post_init__(self) -> None:
        limits_deg, speeds_deg = table_defaults(self.n_joints)
        if self.joint_limits is None:
            object.__setattr__(self, "joint_limits", frozen(np.radians(limits_deg)))
        if self.joint_speed is None:
            object.__setattr__(self, "joint_speed", frozen(np.radians(speeds_deg)))
        if self.joint_accel is None:
            object.__setattr__(self, "joint_accel", frozen(default_accel(self.joint_speed)))

    @property
    def n_joints(self) -> int:
        """Number of table joints K (fixed ones included)."""
        return int(self.dh.shape[0])

    @property
    def free_joints(self) -> tuple[int, ...]:
        """1-based numbers of the joints that are not fixed, ascending."""
        return tuple(j for j in range(1, self.n_joints + 1) if j not in self.fixed)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "base": _plain(self.base),
            "dh": _plain(self.dh),
            "fixed": {str(joint): float(value) + 0.0 for joint, value in self.fixed.items()},
            "part": _plain(self.part),
            "joint_limits": _plain(self.joint_limits),
            "joint_speed": _plain(self.joint_speed),
            "joint_accel": _plain(self.joint_accel),
            "branch": self.branch,
            "home": None if self.home is None else _plain(self.home),
            "link_radius": _float_or_none(self.link_radius),
            "top": {"radius": _float_or_none(self.top_radius),
                    "thickness": _float_or_none(self.top_thickness)},
        }  # fmt: skip


@dataclass(frozen=True, eq=False)
class Part:
    """The part surface ``surf = 0`` in the part frame, cylindrical ``surf(r, alpha, z)``
    or Cartesian ``surf(x, y, z)``.

    Attributes
    ----------
    surface_text : str
        The expression as written in the cell file.
    surface : sympy.Expr
        The parsed expression in the real symbols of its form: ``r`` (mm), ``alpha``
        (rad), ``z`` (mm), or ``x``, ``y``, ``z`` (mm).
    coords : {"cylindrical", "cartesian"}
        The form (:data:`COORDINATES`): Cartesian if the surface uses ``x`` or ``y``, or
        only ``z``; cylindrical if it uses ``r`` or ``alpha``.
    extent : numpy.ndarray, shape (3, 2), or None
        ``[part] extent``, ``[[xmin, xmax], [ymin, ymax], [zmin, zmax]]`` in the part frame,
        mm: the box that cuts the surface's solid side into the part's solid (or the mesh's
        bounding box); default the seam's bounding box grown by
        :data:`~weldgen.cell._bodies.EXTENT_MARGIN` (plus the weave's amplitude); None only
        where the seam has no finite sample (the clearance check then refuses the cell).
    mesh : str or None
        ``[part] mesh``: the part's closed mesh file (resolved path), which replaces the
        surface's solid for the clearance check; None: the surface within the extent.
    extent_source : str
        Where :attr:`extent` comes from: ``"[part] extent"``, ``"the seam"``, ``"[part] mesh"``.
    """

    surface_text: str
    surface: sympy.Expr
    coords: str
    extent: np.ndarray | None = None
    mesh: str | None = None
    extent_source: str = ""

    def to_json_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "surface": self.surface_text,
            "extent": None if self.extent is None else _plain(self.extent),
        }
        if self.mesh is not None:  # absent, not null: cell.json's part reads back as a cell
            out["mesh"] = self.mesh
        return out


@cache
def seam_point_exprs(
    coords: str, exprs: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
    """The weld point ``(x, y, z)`` in ``lam`` of a seam given in ``coords`` (memoised:
    the layout search loads the same seam for every candidate)."""
    if coords == "cartesian":
        return exprs
    r, alpha, z = exprs
    return r * sympy.cos(alpha), r * sympy.sin(alpha), z


@dataclass(frozen=True, eq=False)
class Seam:
    """The weld contour in the part frame (eq. 9): cylindrical ``(r, alpha, z)(lam)`` or
    Cartesian ``(x, y, z)(lam)``.

    Attributes
    ----------
    coords : {"cylindrical", "cartesian"}
        The form the cell file gave (:data:`COORDINATES`).
    texts : tuple of 3 str
        The expressions as written in the cell file, in the order of :attr:`names`.
    exprs : tuple of 3 sympy.Expr
        Parsed expressions in the real symbol ``lam``: mm, and rad for ``alpha``.
    lam : tuple of 2 float
        ``(lo, hi)`` range of the parameter, lo < hi.

    ``r``, ``alpha``, ``r_text``, ``alpha_text`` exist for a cylindrical seam only
    (AttributeError otherwise); ``z`` and ``z_text`` for both.
    """

    coords: str
    texts: tuple[str, str, str]
    exprs: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    lam: tuple[float, float]

    @property
    def names(self) -> tuple[str, str, str]:
        """The keys of the form: ``("r", "alpha", "z")`` or ``("x", "y", "z")``."""
        return COORDINATES[self.coords]

    @property
    def point_exprs(self) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
        """The weld point ``(x, y, z)`` in ``lam``, mm (eq. 6 for a cylindrical seam:
        ``(r cos alpha, r sin alpha, z)``)."""
        return seam_point_exprs(self.coords, self.exprs)

    def _cylindrical(self, index: int, text: bool) -> Any:
        if self.coords != "cylindrical":
            name = COORDINATES["cylindrical"][index] + ("_text" if text else "")
            raise AttributeError(
                f"Seam.{name}: this seam is {self.coords} (keys {', '.join(self.names)}); "
                "use Seam.exprs, Seam.texts or Seam.point_exprs"
            )
        return (self.texts if text else self.exprs)[index]

    r = property(lambda self: self._cylindrical(0, False), doc="``r(lam)``, mm (cylindrical).")
    alpha = property(lambda self: self._cylindrical(1, False), doc="``alpha(lam)``, rad.")
    r_text = property(lambda self: self._cylindrical(0, True), doc="``r`` as written.")
    alpha_text = property(lambda self: self._cylindrical(1, True), doc="``alpha`` as written.")
    z = property(lambda self: self.exprs[2], doc="``z(lam)``, mm (either form).")
    z_text = property(lambda self: self.texts[2], doc="``z`` as written (either form).")

    def to_json_dict(self) -> dict[str, Any]:
        """The keys as the cell file gave them: ``{r, alpha, z, lam}`` or ``{x, y, z, lam}``."""
        return {
            **dict(zip(self.names, self.texts, strict=True)),
            "lam": [float(self.lam[0]), float(self.lam[1])],
        }


@dataclass(frozen=True, eq=False)
class Torch:
    """Torch orientation and stick-out.

    Attributes
    ----------
    beta1 : float
        Tilt of the torch axis from the surface normal, rad, in [0, pi/2).
    beta2 : float
        Rotation about the normal, rad.
    stickout : float
        Tip-to-weld-point distance along the torch axis, mm, >= 0.
    radius : float
        ``[torch] radius``, mm, > 0: the torch body, a cylinder from the flange to the tip.
    """

    beta1: float
    beta2: float
    stickout: float
    radius: float = TORCH_RADIUS

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "beta1": self.beta1,
            "beta2": self.beta2,
            "stickout": self.stickout,
            "radius": float(self.radius),
        }


@dataclass(frozen=True, eq=False)
class Weave:
    """Weave pattern (eq. 12): ``amplitude`` mm (0: none), ``wavelength`` mm (> 0)."""

    amplitude: float
    wavelength: float

    def to_json_dict(self) -> dict[str, Any]:
        return {"amplitude": self.amplitude, "wavelength": self.wavelength}


@dataclass(frozen=True, eq=False)
class Process:
    """Process parameters: ``speed`` mm/s and ``spacing`` mm (both > 0), the weave, and
    ``speed_min`` mm/s (``0 < speed_min <= speed``): the slowest weld speed the process
    allows where an axis cannot follow ``speed``; None: the weld speed is held constant
    (docs/cell-file.md, ``[process]``)."""

    speed: float
    spacing: float
    weave: Weave
    speed_min: float | None = None

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "speed": self.speed,
            "spacing": self.spacing,
            "weave": self.weave.to_json_dict(),
            "speed_min": self.speed_min,
        }


@dataclass(frozen=True, eq=False)
class Constraints:
    """Redundancy constraints.

    Attributes
    ----------
    delta1 : float
        Shoulder: keep ``sqrt(px^2 + py^2) >= delta1``, mm, >= 0.
    delta5 : float
        Wrist: keep ``|cos q5| <= delta5``, in (0, 1).
    theta5 : bool
        Whether the wrist constraint is enforced.
    C : float
        The target distance ``H`` from joint 2's axis to the wrist centre, mm, > 0;
        default ``(L2 + L3)/2`` of the arm.
    clearance : float
        ``[constraints] clearance``, mm, >= 0: the smallest distance allowed between bodies
        that must not touch (docs/clearance.md).
    """

    delta1: float
    delta5: float
    theta5: bool
    C: float
    clearance: float = CLEARANCE

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "delta1": self.delta1,
            "delta5": self.delta5,
            "theta5": self.theta5,
            "C": float(self.C),
            "clearance": float(self.clearance),
        }


@dataclass(frozen=True, eq=False)
class Redundancy:
    """How the track's redundancy is resolved (docs/redundancy.md).

    Attributes
    ----------
    method : {"smooth", "paper"}
        ``"smooth"``: the smoothest track motion within the corridor and the track's speed
        and acceleration limits; ``"paper"``: the paper's per-sample rule as printed.
    tolerance : float
        The corridor's half-width in ``H``, mm, > 0: ``|H - C| <= tolerance`` where the
        paper keeps ``H = C``, ``H <= H_min + tolerance`` where it takes the minimum.
    """

    method: str = REDUNDANCY_METHODS[0]
    tolerance: float = REDUNDANCY_TOLERANCE

    def to_json_dict(self) -> dict[str, Any]:
        return {"method": self.method, "tolerance": float(self.tolerance)}


@dataclass(frozen=True, eq=False)
class Cell:
    """A validated welding cell, every default filled in; units mm and rad.

    Attributes
    ----------
    robot, track, table, part, seam, torch, process, constraints, redundancy
        One attribute per cell-file section.
    source : str
        Where the cell came from (file name, or ``"<cell>"``).
    warnings : tuple of CellWarning
        The likely mistakes the loader found (``docs/errors.md``, *Warnings*); the cell
        is planned as written, except that a weave that would alias refines the spacing.
    """

    robot: Robot
    track: Track
    table: Table
    part: Part
    seam: Seam
    torch: Torch
    process: Process
    constraints: Constraints
    redundancy: Redundancy = field(default_factory=Redundancy)
    source: str = "<cell>"
    warnings: tuple[CellWarning, ...] = ()

    def to_json_dict(self, *, version: str, backend: str) -> dict[str, Any]:
        """The resolved cell as ``cell.json``, JSON-serialisable.

        Parameters
        ----------
        version : str
            weldgen version, written as ``weldgen.version``.
        backend : {"c", "numpy"}
            Kernel backend in use, written as ``weldgen.backend``.

        Returns
        -------
        dict
            Sections in the cell file's order, then ``weldgen``; angles in rad
            with ``_deg`` dropped from key names, poses as 4x4 row-major nested
            lists, only plain ``float``/``str``/``bool``/``None`` leaves.

        Raises
        ------
        ValueError
            ``backend`` is not one of ``BACKENDS``.
        """
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        return {
            "robot": self.robot.to_json_dict(),
            "track": self.track.to_json_dict(),
            "table": self.table.to_json_dict(),
            "part": self.part.to_json_dict(),
            "seam": self.seam.to_json_dict(),
            "torch": self.torch.to_json_dict(),
            "process": self.process.to_json_dict(),
            "constraints": self.constraints.to_json_dict(),
            "redundancy": self.redundancy.to_json_dict(),
            "weldgen": {"version": str(version), "backend": backend},
        }
