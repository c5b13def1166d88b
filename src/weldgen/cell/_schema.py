"""The cell-file schema: strict validation, defaults, and conversion to a :class:`Cell`.

The cell file is TOML (CONTRACT.md). Angles ending in ``_deg`` are degrees in the
file and radians in the :class:`Cell`; lengths are mm throughout. The first
problem found is raised as a :class:`~weldgen.errors.CellError` naming its key.
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Any, Final

import numpy as np

from ..errors import CellError
from ..geometry.arrays import frozen
from ..geometry.opw_class import (
    NotInClassError,
    OPWParameters,
    opw_dh_rows,
    opw_from_axes,
    opw_from_dh,
)
from . import _bodies as bodies
from . import _choices, _limits
from . import _values as values
from ._expr import parse_expression
from ._mesh import read_part_mesh
from ._messages import cell_error, show
from ._model import (
    COORDINATES,
    REDUNDANCY_METHODS,
    REDUNDANCY_TOLERANCE,
    Cell,
    Constraints,
    Part,
    Process,
    Redundancy,
    Robot,
    Seam,
    Table,
    Torch,
    Track,
    Weave,
    arm_model_dh,
    dh_radians,
    frozen_array,
)
from ._pose import pose_matrix
from ._urdf import read_urdf_chain
from ._values import UNIT_AXIS_TOLERANCE
from ._warnings import load_warnings, looks_like_radians
from .catalogue import CATALOGUE

__all__ = [
    "ARM_MODELS",
    "DEFAULTS",
    "POSE_KEYS",
    "RAIL_KEYS",
    "SEAM_VARIABLES",
    "SECTIONS",
    "SURFACE_VARIABLES",
    "TOP_KEYS",
    "UNIT_AXIS_TOLERANCE",
    "URDF_KEYS",
    "WEAVE_KEYS",
    "arm_model_dh",
    "load_cell",
    "loads_cell",
    "parse_cell",
]

SECTIONS: Final[Mapping[str, tuple[str, ...]]] = {
    "robot": (
        "model",
        "dh",
        "joint_sign",
        "urdf",
        "tool",
        "joint_limits_deg",
        "joint_speed_deg_s",
        "joint_accel_deg_s2",
        "branch",
        "home_deg",
        "link_radii",
    ),
    "track": ("origin", "axis", "limits", "speed", "accel", "body"),
    "table": (
        "base",
        "dh",
        "fixed",
        "part",
        "joint_limits_deg",
        "joint_speed_deg_s",
        "joint_accel_deg_s2",
        "branch",
        "home_deg",
        "link_radius",
        "top",
    ),
    "part": ("surface", "extent", "mesh"),
    "seam": ("r", "alpha", "x", "y", "z", "lam"),
    "torch": ("beta1_deg", "beta2_deg", "stickout", "radius"),
    "process": ("speed", "spacing", "weave", "speed_min"),
    "constraints": ("delta1", "delta5", "theta5", "C", "clearance"),
    "redundancy": ("method", "tolerance"),
}
"""Every section of the cell file and its keys, in the file's order."""

POSE_KEYS: Final = ("xyz", "rpy_deg")
URDF_KEYS: Final = ("file", "base", "tip")
WEAVE_KEYS: Final = ("amplitude", "wavelength")
RAIL_KEYS: Final = ("width", "height")
"""The keys of ``[track] body``."""
TOP_KEYS: Final = ("radius", "thickness")
"""The keys of ``[table] top``."""
SURFACE_VARIABLES: Final = ("r", "alpha", "x", "y", "z")
"""The names ``[part] surface`` may use: one form of :data:`COORDINATES`, not both."""
SEAM_VARIABLES: Final = ("lam",)

ARM_MODELS: Final[Mapping[str, tuple[tuple[float, float, float, float], ...]]] = MappingProxyType(
    {"wv15": CATALOGUE["wv15"].dh_deg}
)
"""The arms the generated arm kernels are for (``weldgen.arm``'s ``model``): model name ->
six standard DH rows ``[alpha_deg, a, d, offset_deg]``. Only the WV15 until the kernels
take any arm of the class; every built-in arm of ``[robot] model`` is in
:data:`~weldgen.cell.catalogue.CATALOGUE`."""


def _freeze(value: Any) -> Any:
    """Read-only view of nested dicts (defaults must not be changed by accident)."""
    if isinstance(value, Mapping):
        return MappingProxyType({key: _freeze(item) for key, item in value.items()})
    return value


_IDENTITY_POSE: Final = {"xyz": (0, 0, 0), "rpy_deg": (0, 0, 0)}

DEFAULTS: Final[Mapping[str, Mapping[str, Any]]] = _freeze(
    {
        "robot": {
            "model": "wv15",
            "joint_sign": (1,) * 6,
            "urdf": {"base": "base_link", "tip": "tool0"},
            "tool": {"xyz": (0, 0, 300), "rpy_deg": (0, 0, 0)},
            # the defaults of a `dh` arm; a model's or a URDF's own limits come first
            "joint_limits_deg": ((-180, 180),) * 6,
            "joint_speed_deg_s": (180,) * 6,
        },
        "track": {
            "origin": _IDENTITY_POSE,
            "axis": (0, 1, 0),
            "limits": (-2000, 2000),
            "speed": _limits.TRACK_SPEED,
            "accel": _limits.TRACK_ACCEL,
        },
        "table": {
            "base": {"xyz": (1500, 0, 0), "rpy_deg": (0, 0, 0)},
            # The pitch-roll table of Section V; joint 1 held at 0.
            "dh": ((-90, 0, 0, 0), (90, 0, 0, 0), (0, 0, 0, 0)),
            "fixed": {"1": 0.0},
            "part": _IDENTITY_POSE,
        },
        "torch": {"beta1_deg": 15, "beta2_deg": 0, "stickout": 15, "radius": bodies.TORCH_RADIUS},
        "process": {"speed": 10, "spacing": 2, "weave": {"amplitude": 0, "wavelength": 10}},
        "constraints": {
            "delta1": 100,
            "delta5": 0.98,
            "theta5": True,
            "clearance": bodies.CLEARANCE,
        },
        "redundancy": {"method": REDUNDANCY_METHODS[0], "tolerance": REDUNDANCY_TOLERANCE},
    }
)
"""Defaults of every optional key, in cell-file form (degrees).

``table.fixed`` defaults to ``{1 = 0.0}`` only with the default ``table.dh``;
a cell that gives its own ``table.dh`` has no fixed joints unless it says so. The robot's
``joint_limits_deg`` and ``joint_speed_deg_s`` are those of a ``dh`` arm: a model or a URDF
brings its own. ``constraints.C`` defaults to ``(L2 + L3)/2`` of the arm. The defaults that
depend on other keys are not listed: every ``joint_accel_deg_s2`` is
``ACCEL_PER_SPEED`` (2.5/s) times the joint's speed, and the table's ``joint_limits_deg`` and
``joint_speed_deg_s`` depend on its number of joints (:mod:`._limits`, docs/cell-file.md).
The bodies' sizes that depend on the cell (``robot.link_radii``, ``track.body``,
``table.link_radius``, ``table.top``, ``part.extent``) follow the rules of :mod:`._bodies`
(docs/clearance.md, "The bodies").
"""

_REQUIRED: Final[Mapping[str, str]] = {
    "part.surface": (
        'the surface surf = 0 as a string in r, alpha, z or in x, y, z, e.g. "r - 100" or "z"'
    ),
    "seam.r": (
        'the seam radius as a string in lam, e.g. "100"; a seam is r, alpha, z '
        "(cylindrical) or x, y, z (Cartesian)"
    ),
    "seam.alpha": (
        'the seam angle (rad) as a string in lam, e.g. "lam/100": the cylindrical seam '
        "needs r, alpha and z"
    ),
    "seam.x": 'the seam x as a string in lam, e.g. "lam": the Cartesian seam needs x, y and z',
    "seam.y": 'the seam y as a string in lam, e.g. "0": the Cartesian seam needs x, y and z',
    "seam.z": 'the seam height as a string in lam, e.g. "lam"',
    "seam.lam": "the parameter range [lo, hi], e.g. [0, 2000]",
    "robot.urdf.file": 'the URDF file, relative to the cell file\'s folder, e.g. "robot.urdf"',
}


# -- entry points -------------------------------------------------------------------


def load_cell(path: str | os.PathLike[str]) -> Cell:
    """Read and validate a cell file.

    Parameters
    ----------
    path : str or path-like
        The TOML cell file; its name prefixes every error message.

    Returns
    -------
    Cell
        The validated cell, defaults filled in, in mm and rad.

    Raises
    ------
    CellError
        The file cannot be read, is not UTF-8 or not TOML, or breaks the schema.
    """
    source = os.fspath(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        err = cell_error("", "file-unreadable", reason=exc.strerror or str(exc))
        err.source = source
        raise err from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        err = cell_error("", "file-encoding", reason=f"bad byte at offset {exc.start}")
        err.source = source
        raise err from None
    return loads_cell(text, source=source, base_dir=Path(path).parent)


def loads_cell(
    text: str, source: str = "<string>", *, base_dir: str | os.PathLike[str] | None = None
) -> Cell:
    """Validate a cell given as TOML text (see :func:`load_cell` and :func:`parse_cell`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        err = cell_error("", "toml-syntax", message=str(exc))
        err.source = source
        raise err from None
    return parse_cell(data, source=source, base_dir=base_dir)


def parse_cell(
    data: Mapping[str, Any],
    source: str = "<cell>",
    *,
    base_dir: str | os.PathLike[str] | None = None,
) -> Cell:
    """Validate a cell given as the dict that :func:`tomllib.loads` returns.

    Parameters
    ----------
    data : Mapping
        Sections -> keys -> plain values (numbers, strings, booleans, lists or
        tuples, dicts), exactly as in the TOML file (angles ``_deg`` in degrees).
    source : str
        Name used in error messages and kept as :attr:`Cell.source`.
    base_dir : path-like, optional
        The folder a relative ``robot.urdf.file`` is read from (the cell file's folder
        for :func:`load_cell`); default the current directory.

    Returns
    -------
    Cell

    Raises
    ------
    CellError
        The first problem found, naming its key; :class:`ExpressionError` for
        a refused expression.
    """
    try:
        cell = _parse_root(data, source, Path(base_dir) if base_dir is not None else Path())
    except CellError as err:
        if err.source is None:
            err.source = source
        raise
    return load_warnings(data, cell)


def _parse_root(data: Mapping[str, Any], source: str, base_dir: Path) -> Cell:
    root = values.mapping(data, "")
    for name in root:
        if name not in SECTIONS:
            raise cell_error(
                str(name),
                "unknown-section",
                hint=values.key_hint(str(name), SECTIONS, section=True),
                allowed=", ".join(SECTIONS),
            )
    sections = {name: _section(root, name) for name in SECTIONS}
    robot = _parse_robot(sections["robot"], base_dir)
    track = _parse_track(sections["track"], robot)
    table = _parse_table(sections["table"])
    surface = _parse_surface(sections["part"])
    seam = _parse_seam(sections["seam"])
    torch = _parse_torch(sections["torch"])
    process = _parse_process(sections["process"])
    part = _parse_part(sections["part"], surface, seam, process, base_dir)
    return Cell(
        robot=robot,
        track=track,
        table=_table_bodies(table, part),
        part=part,
        seam=seam,
        torch=torch,
        process=process,
        constraints=_parse_constraints(sections["constraints"], robot),
        redundancy=_parse_redundancy(sections["redundancy"]),
        source=source,
    )


def _section(root: Mapping[str, Any], name: str) -> Mapping[str, Any]:
    """The section table ``name`` (empty if absent), its keys checked."""
    section = values.mapping(root.get(name, {}), name)
    values.check_keys(section, name, SECTIONS[name])
    return section


# -- sections -----------------------------------------------------------------------


def _parse_robot(section: Mapping[str, Any], base_dir: Path) -> Robot:
    given = [name for name in ("model", "dh", "urdf") if name in section]
    if given[:2] == ["model", "dh"]:
        raise cell_error("robot.dh", "model-and-dh")
    if len(given) > 1:
        raise cell_error(f"robot.{given[1]}", "arm-given-twice", first=given[0], second=given[1])
    if "joint_sign" in section and "dh" not in section:
        raise cell_error("robot.joint_sign", "joint-sign-without-dh")
    if "dh" in section:
        arm = _dh_arm(section)
    elif "urdf" in section:
        arm = _urdf_arm(section["urdf"], base_dir)
    else:
        name = _model_name(section.get("model", DEFAULTS["robot"]["model"]), "robot.model")
        arm = _model_arm(name)
    if "joint_limits_deg" in section:
        limits = np.radians(
            values.intervals(section["joint_limits_deg"], "robot.joint_limits_deg", count=6)
        )
    else:
        limits = arm.limits
    if "joint_speed_deg_s" in section:
        speed_rad = _limits.joint_speeds(section["joint_speed_deg_s"], "robot.joint_speed_deg_s", 6)
    else:
        speed_rad = arm.speeds
    accel_rad = _limits.joint_accels(section, "joint_accel_deg_s2", "robot", speed_rad)
    return Robot(
        model=arm.model,
        dh=frozen_array(arm.dh, (6, 4)),
        tool=_pose(_get(section, "robot", "tool"), "robot.tool"),
        joint_limits=frozen_array(limits, (6, 2)),
        joint_sign=frozen(np.array(arm.opw_signs_robot, dtype=np.int64)),
        joint_speed=frozen_array(speed_rad, (6,)),
        joint_accel=frozen_array(accel_rad, (6,)),
        opw=arm.opw,
        joint_names=arm.names,
        source=arm.source,
        branch=_choices.arm_branch(section),
        home=_choices.home(section, "robot", limits),
        link_radii=frozen_array(_link_radii(section, arm), (7,)),
    )


def _link_radii(section: Mapping[str, Any], arm: _Arm) -> tuple[float, ...]:
    """``[robot] link_radii`` (7 numbers > 0, mm), or the model's, or the estimate."""
    if "link_radii" in section:
        radii = values.numbers(section["link_radii"], "robot.link_radii", count=7)
        for index, radius in enumerate(radii):
            values.require(radius > 0, f"robot.link_radii[{index}]", "> 0 mm", radius)
        return radii
    if arm.model is not None and CATALOGUE[arm.model].link_radii:
        return tuple(float(r) for r in CATALOGUE[arm.model].link_radii)
    return bodies.estimated_link_radii(float(arm.opw.L2 + arm.opw.L3))


@dataclass(frozen=True)
class _Arm:
    """An arm resolved from ``model``, ``dh`` or ``urdf``, before the cell's overrides."""

    model: str | None
    dh: np.ndarray  # (6, 4) rad, mm
    opw_signs_robot: tuple[int, ...]  # the DH rows' joint signs
    opw: OPWParameters
    limits: np.ndarray  # (6, 2) rad
    speeds: np.ndarray  # (6,) rad/s
    names: tuple[str, ...]
    source: str


_DEFAULT_NAMES: Final = tuple(f"q{i}" for i in range(1, 7))


def _dh_defaults() -> tuple[np.ndarray, np.ndarray]:
    robot = DEFAULTS["robot"]
    return np.radians(np.array(robot["joint_limits_deg"], dtype=float)), np.radians(
        np.array(robot["joint_speed_deg_s"], dtype=float)
    )


def _dh_arm(section: Mapping[str, Any]) -> _Arm:
    rows_deg = values.rows(section["dh"], "robot.dh", columns=4)
    dh = dh_radians(rows_deg) if rows_deg else np.zeros((0, 4))
    if len(rows_deg) != 6:
        _class_check(dh, (1,) * 6, "robot.dh")
    signs = _joint_signs(_get(section, "robot", "joint_sign"), "robot.joint_sign")
    limits, speeds = _dh_defaults()
    try:
        opw = _class_check(dh, signs, "robot.dh")
    except CellError as err:
        angles = [v for row in rows_deg for v in (row[0], row[3]) if looks_like_radians(v)]
        if angles:  # the usual cause: alpha_deg and offset_deg typed in radians
            shown = ", ".join(f"{v:g}" for v in angles[:3])
            err.problem += f" (the DH angles {shown} look like radians: the columns are degrees)"
        raise
    return _Arm(
        model=None,
        dh=dh,
        opw_signs_robot=signs,
        opw=opw,
        limits=limits,
        speeds=speeds,
        names=_DEFAULT_NAMES,
        source="[robot] dh",
    )


def _model_arm(name: str) -> _Arm:
    model = CATALOGUE[name]
    dh = arm_model_dh(name)
    return _Arm(
        model=name,
        dh=dh,
        opw_signs_robot=model.joint_sign,
        opw=_class_check(dh, model.joint_sign, "robot.model"),
        limits=np.radians(np.array(model.joint_limits_deg, dtype=float)),
        speeds=np.radians(np.array(model.joint_speed_deg_s, dtype=float)),
        names=model.joint_names,
        source=f"{model.maker} {model.title}: {model.source}",
    )


def _urdf_arm(value: object, base_dir: Path) -> _Arm:
    table = values.mapping(value, "robot.urdf")
    values.check_keys(table, "robot.urdf", URDF_KEYS)
    defaults = DEFAULTS["robot"]["urdf"]
    if "file" not in table:
        raise cell_error("robot.urdf.file", "missing-key", what=_REQUIRED["robot.urdf.file"])
    file = values.string(table["file"], "robot.urdf.file")
    base = values.string(table.get("base", defaults["base"]), "robot.urdf.base")
    tip = values.string(table.get("tip", defaults["tip"]), "robot.urdf.tip")
    path = base_dir / file
    chain = read_urdf_chain(path, base, tip, shown=show(file))
    try:
        params = opw_from_axes(chain.points, chain.directions, chain.flange)
    except NotInClassError as exc:
        raise cell_error("robot.urdf", "arm-not-in-class", reason=str(exc)) from None
    rows = opw_dh_rows(params)
    rows[:, 3] = [_wrap(t0 - off) for t0, off in zip(rows[:, 3], params.offsets, strict=True)]
    limits, speeds = _dh_defaults()
    have = np.isfinite(chain.limits).all(axis=1)
    limits[have] = chain.limits[have]
    fast = np.isfinite(chain.speeds)
    speeds[fast] = chain.speeds[fast]
    return _Arm(
        model=None,
        dh=rows,
        opw_signs_robot=params.signs,
        opw=params,
        limits=limits,
        speeds=speeds,
        names=chain.names,
        source=f"URDF {path} ({base} -> {tip})",
    )


def _wrap(angle: float) -> float:
    """rad to (-pi, pi]."""
    return float(-((-angle + math.pi) % (2 * math.pi) - math.pi))


def _joint_signs(value: object, key: str) -> tuple[int, ...]:
    signs = values.numbers(value, key, count=6)
    for index, sign in enumerate(signs):
        if sign not in (1.0, -1.0):
            raise cell_error(f"{key}[{index}]", "bad-joint-sign", value=show(value))
    return tuple(int(s) for s in signs)


def _class_check(dh: np.ndarray, signs: tuple[int, ...], key: str) -> OPWParameters:
    """The OPW class check of DH rows (rad, mm), as a ``arm-not-in-class`` CellError."""
    try:
        return _class_check_cached(tuple(tuple(float(v) for v in row) for row in dh), tuple(signs))
    except NotInClassError as exc:
        reason = str(exc)
        if exc.prop == "joint_count":
            reason += f" (expected 6 rows, got {len(dh)} element(s))"
        raise cell_error(key, "arm-not-in-class", reason=reason) from None


@lru_cache(maxsize=256)
def _class_check_cached(
    rows: tuple[tuple[float, ...], ...], signs: tuple[int, ...]
) -> OPWParameters:
    return opw_from_dh(np.array(rows, dtype=float).reshape(-1, 4), signs)


def _positive_table(
    value: object, key: str, names: tuple[str, ...], defaults: tuple[float | None, ...]
) -> tuple[float | None, ...]:
    """A table of optional lengths ``> 0`` mm (``[track] body``, ``[table] top``)."""
    table = values.mapping(value, key)
    values.check_keys(table, key, names)
    out = []
    for name, default in zip(names, defaults, strict=True):
        if name in table:
            number = values.number(table[name], f"{key}.{name}")
            values.require(number > 0, f"{key}.{name}", "> 0 mm", number)
            out.append(number)
        else:
            out.append(default)
    return tuple(out)


def _parse_track(section: Mapping[str, Any], robot: Robot) -> Track:
    limits = values.numbers(_get(section, "track", "limits"), "track.limits", count=2)
    if limits[0] > limits[1]:
        raise cell_error("track.limits", "bad-track-limits", value=show(limits))
    width, height = _positive_table(
        section.get("body", {}), "track.body", RAIL_KEYS, bodies.default_rail(robot.link_radii)
    )
    speed, accel = _limits.track_motion(section)
    return Track(
        origin=_pose(_get(section, "track", "origin"), "track.origin"),
        axis=frozen_array(values.unit_vector(_get(section, "track", "axis"), "track.axis"), (3,)),
        limits=frozen_array(limits, (2,)),
        speed=speed,
        accel=accel,
        body_width=width,
        body_height=height,
    )


def _parse_table(section: Mapping[str, Any]) -> Table:
    dh_deg = values.rows(_get(section, "table", "dh"), "table.dh", columns=4)
    if not dh_deg:
        raise cell_error("table.dh", "no-table-joints")
    default_fixed = {} if "dh" in section else DEFAULTS["table"]["fixed"]
    fixed = values.fixed_joints(section.get("fixed", default_fixed), "table.fixed", len(dh_deg))
    joint_limits, speeds, accels = _limits.table_limits(section, len(dh_deg), fixed)
    radius, thickness = _positive_table(section.get("top", {}), "table.top", TOP_KEYS, (None, None))
    link = None
    if "link_radius" in section:
        link = values.number(section["link_radius"], "table.link_radius")
        values.require(link > 0, "table.link_radius", "> 0 mm", link)
    return Table(
        base=_pose(_get(section, "table", "base"), "table.base"),
        dh=dh_radians(dh_deg),
        fixed=fixed,
        part=_pose(_get(section, "table", "part"), "table.part"),
        joint_limits=frozen_array(joint_limits, (len(dh_deg), 2)),
        joint_speed=frozen_array(speeds, (len(dh_deg),)),
        joint_accel=frozen_array(accels, (len(dh_deg),)),
        branch=_choices.table_branch(section),
        home=_choices.home(section, "table", joint_limits),
        link_radius=link,
        top_radius=radius,
        top_thickness=thickness,
    )


def _table_bodies(table: Table, part: Part) -> Table:
    """``table`` with the defaults of ``top`` and ``link_radius`` filled in from the
    part's extent (docs/clearance.md); unchanged where neither is known."""
    radius = table.top_radius
    if radius is None and part.extent is not None:
        radius = bodies.default_top_radius(part.extent, table.part)
    if radius is None:
        return table
    thickness, link = table.top_thickness, table.link_radius
    return replace(
        table,
        top_radius=radius,
        top_thickness=bodies.TOP_THICKNESS_FACTOR * radius if thickness is None else thickness,
        link_radius=bodies.TABLE_LINK_FACTOR * radius if link is None else link,
    )


def _own_variables(names: set[str]) -> tuple[list[str], list[str]]:
    """The cylindrical-only (``r``, ``alpha``) and Cartesian-only (``x``, ``y``) names of
    ``names``, in the cell file's order."""
    cylindrical, cartesian = (COORDINATES[form][:2] for form in ("cylindrical", "cartesian"))
    return [n for n in cylindrical if n in names], [n for n in cartesian if n in names]


def _parse_surface(section: Mapping[str, Any]) -> tuple[str, Any, str]:
    """``[part] surface``: its text, the parsed expression and its form."""
    text = _required(section, "part", "surface")
    surface = parse_expression(text, SURFACE_VARIABLES, "part.surface")
    if not surface.free_symbols:
        raise cell_error("part.surface", "surface-constant", value=str(surface))
    cylindrical, cartesian = _own_variables({s.name for s in surface.free_symbols})
    if cylindrical and cartesian:
        raise cell_error(
            "part.surface",
            "surface-mixed-coordinates",
            cylindrical=", ".join(cylindrical),
            cartesian=", ".join(cartesian),
        )
    coords = "cylindrical" if cylindrical else "cartesian"  # only z: the same either way
    return text, surface, coords


def _parse_part(
    section: Mapping[str, Any],
    surface: tuple[str, Any, str],
    seam: Seam,
    process: Process,
    base_dir: Path,
) -> Part:
    """``[part]``: the surface and the part's solid (``extent`` or ``mesh``)."""
    text, expr, coords = surface
    if "extent" in section and "mesh" in section:
        raise cell_error("part.mesh", "extent-and-mesh")
    mesh = None
    if "mesh" in section:
        file = values.string(section["mesh"], "part.mesh")
        found = read_part_mesh(base_dir / file, "part.mesh")
        mesh = found.path
        vertices = np.asarray(found.vertices)
        extent = np.stack([vertices.min(0), vertices.max(0)], -1)
        source = "[part] mesh"
    elif "extent" in section:
        extent = np.array(values.intervals(section["extent"], "part.extent", count=3))
        source = "[part] extent"
    else:
        grow = bodies.EXTENT_MARGIN + process.weave.amplitude
        extent = bodies.seam_extent(seam.point_exprs, seam.lam, grow)
        source = "the seam"
    return Part(
        surface_text=text,
        surface=expr,
        coords=coords,
        extent=None if extent is None else frozen_array(extent, (3, 2)),
        mesh=mesh,
        extent_source=source,
    )


def _parse_seam(section: Mapping[str, Any]) -> Seam:
    cylindrical, cartesian = _own_variables(set(section))
    if cylindrical and cartesian:
        raise cell_error(
            f"seam.{cartesian[0]}",
            "seam-mixed-coordinates",
            cylindrical=", ".join(cylindrical),
            cartesian=", ".join(cartesian),
        )
    coords = "cartesian" if cartesian else "cylindrical"
    names = COORDINATES[coords]
    texts = tuple(_required(section, "seam", name) for name in names)
    exprs = tuple(
        parse_expression(text, SEAM_VARIABLES, f"seam.{name}")
        for name, text in zip(names, texts, strict=True)
    )
    lo, hi = values.interval(_required(section, "seam", "lam"), "seam.lam")
    return Seam(coords=coords, texts=texts, exprs=exprs, lam=(lo, hi))


def _parse_torch(section: Mapping[str, Any]) -> Torch:
    beta1 = values.number(_get(section, "torch", "beta1_deg"), "torch.beta1_deg")
    values.require(0 <= beta1 < 90, "torch.beta1_deg", "in [0, 90) degrees", beta1)
    stickout = values.number(_get(section, "torch", "stickout"), "torch.stickout")
    values.require(stickout >= 0, "torch.stickout", ">= 0 mm", stickout)
    beta2 = values.number(_get(section, "torch", "beta2_deg"), "torch.beta2_deg")
    radius = values.number(_get(section, "torch", "radius"), "torch.radius")
    values.require(radius > 0, "torch.radius", "> 0 mm", radius)
    return Torch(
        beta1=math.radians(beta1), beta2=math.radians(beta2), stickout=stickout, radius=radius
    )


def _parse_process(section: Mapping[str, Any]) -> Process:
    speed = values.number(_get(section, "process", "speed"), "process.speed")
    values.require(speed > 0, "process.speed", "> 0 mm/s", speed)
    spacing = values.number(_get(section, "process", "spacing"), "process.spacing")
    values.require(spacing > 0, "process.spacing", "> 0 mm", spacing)
    speed_min = None
    if "speed_min" in section:
        speed_min = values.number(section["speed_min"], "process.speed_min")
        rule = f"in (0, {speed:g}] mm/s (at most [process] speed)"
        values.require(0 < speed_min <= speed, "process.speed_min", rule, speed_min)
    weave = _weave(_get(section, "process", "weave"))
    return Process(speed=speed, spacing=spacing, weave=weave, speed_min=speed_min)


def _weave(value: object) -> Weave:
    weave = values.mapping(value, "process.weave")
    values.check_keys(weave, "process.weave", WEAVE_KEYS)
    defaults = DEFAULTS["process"]["weave"]
    amplitude = values.number(
        weave.get("amplitude", defaults["amplitude"]), "process.weave.amplitude"
    )
    values.require(amplitude >= 0, "process.weave.amplitude", ">= 0 mm", amplitude)
    wavelength = values.number(
        weave.get("wavelength", defaults["wavelength"]), "process.weave.wavelength"
    )
    values.require(wavelength > 0, "process.weave.wavelength", "> 0 mm", wavelength)
    return Weave(amplitude=amplitude, wavelength=wavelength)


def _parse_constraints(section: Mapping[str, Any], robot: Robot) -> Constraints:
    delta1 = values.number(_get(section, "constraints", "delta1"), "constraints.delta1")
    values.require(delta1 >= 0, "constraints.delta1", ">= 0 mm", delta1)
    delta5 = values.number(_get(section, "constraints", "delta5"), "constraints.delta5")
    values.require(0 < delta5 < 1, "constraints.delta5", "in the open interval (0, 1)", delta5)
    theta5 = values.boolean(_get(section, "constraints", "theta5"), "constraints.theta5")
    if "C" in section:
        C = values.number(section["C"], "constraints.C")
        values.require(C > 0, "constraints.C", "> 0 mm", C)
    else:
        C = robot.opw.C
    clearance = values.number(_get(section, "constraints", "clearance"), "constraints.clearance")
    values.require(clearance >= 0, "constraints.clearance", ">= 0 mm", clearance)
    return Constraints(delta1=delta1, delta5=delta5, theta5=theta5, C=float(C), clearance=clearance)


def _parse_redundancy(section: Mapping[str, Any]) -> Redundancy:
    method = values.string(_get(section, "redundancy", "method"), "redundancy.method")
    if method not in REDUNDANCY_METHODS:
        raise cell_error(
            "redundancy.method",
            "out-of-range",
            rule="one of " + ", ".join(show(m) for m in REDUNDANCY_METHODS),
            value=show(method),
        )
    tolerance = values.number(_get(section, "redundancy", "tolerance"), "redundancy.tolerance")
    values.require(tolerance > 0, "redundancy.tolerance", "> 0 mm", tolerance)
    return Redundancy(method=method, tolerance=tolerance)


# -- composite values ---------------------------------------------------------------


def _pose(value: object, key: str) -> np.ndarray:
    """A pose table ``{ xyz = [mm x3], rpy_deg = [deg x3] }`` as a read-only 4x4."""
    pose = values.mapping(value, key)
    values.check_keys(pose, key, POSE_KEYS)
    xyz = values.numbers(pose.get("xyz", (0, 0, 0)), f"{key}.xyz", count=3)
    rpy = values.numbers(pose.get("rpy_deg", (0, 0, 0)), f"{key}.rpy_deg", count=3)
    return frozen_array(pose_matrix(xyz, rpy), (4, 4))


def _model_name(value: object, key: str) -> str:
    name = values.string(value, key)
    if name not in CATALOGUE:
        raise cell_error(
            key,
            "unknown-model",
            name=show(name),
            hint=values.key_hint(name, list(CATALOGUE)),
            known=", ".join(CATALOGUE),
        )
    return name


def _get(section: Mapping[str, Any], section_name: str, name: str) -> Any:
    """``section[name]``, or its default from :data:`DEFAULTS`."""
    return section.get(name, DEFAULTS[section_name][name])


def _required(section: Mapping[str, Any], section_name: str, name: str) -> Any:
    key = f"{section_name}.{name}"
    if name not in section:
        raise cell_error(key, "missing-key", what=_REQUIRED[key])
    return section[name]
