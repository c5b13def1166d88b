"""The welding cell: loading, validating and resolving a cell file.

A cell file (TOML, see ``docs/cell-file.md`` and CONTRACT.md) describes the arm,
the track, the positioner table, the part surface, the seam, the torch, the
process and the redundancy constraints. :func:`load_cell` turns it into a
frozen :class:`Cell` in mm and rad, with every default filled in;
:meth:`Cell.to_json_dict` gives the resolved ``cell.json``.

The built-in arms of ``[robot] model`` are :data:`CATALOGUE` (:mod:`.catalogue`). The
defaults of the motion limits that depend on other keys are :func:`default_accel` and
:func:`table_defaults`.

Expressions (the surface and the seam) are parsed by :func:`parse_expression`,
a whitelist parser that never evaluates Python.
"""

from . import _model
from ._example import EXAMPLE_TOML
from ._expr import CONSTANTS, FUNCTIONS, parse_expression
from ._limits import ACCEL_PER_SPEED, default_accel, table_defaults
from ._mesh import MESH_SUFFIXES, PartMesh, read_part_mesh
from ._messages import MESSAGES
from ._model import *  # noqa: F403 (the frozen records of a cell: _model.__all__)
from ._pose import pose_matrix, rotation_rpy_deg
from ._schema import (
    ARM_MODELS,
    DEFAULTS,
    SEAM_VARIABLES,
    SECTIONS,
    SURFACE_VARIABLES,
    arm_model_dh,
    load_cell,
    loads_cell,
    parse_cell,
)
from ._warnings import BASE_RADIUS, WARNINGS, cell_warning
from .catalogue import CATALOGUE, ArmModel

__all__ = [
    *_model.__all__,
    "ACCEL_PER_SPEED",
    "ARM_MODELS",
    "BASE_RADIUS",
    "CATALOGUE",
    "CONSTANTS",
    "DEFAULTS",
    "EXAMPLE_TOML",
    "FUNCTIONS",
    "MESH_SUFFIXES",
    "MESSAGES",
    "SEAM_VARIABLES",
    "SECTIONS",
    "SURFACE_VARIABLES",
    "WARNINGS",
    "ArmModel",
    "PartMesh",
    "arm_model_dh",
    "cell_warning",
    "default_accel",
    "load_cell",
    "loads_cell",
    "parse_cell",
    "parse_expression",
    "pose_matrix",
    "read_part_mesh",
    "rotation_rpy_deg",
    "table_defaults",
]
