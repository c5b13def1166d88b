"""Interoperability: the cell and its plan in other tools' formats.

- :func:`urdf_text`: the whole cell as URDF (metres, radians), joint names ``track``,
  ``q1``..``q6``, ``table_1``..``table_K`` (:mod:`weldgen.export.names`); with the cell's
  bodies, their collision geometry (:func:`urdf_files` adds the mesh files);
- :func:`joint_trajectory_yaml`: a plan as a ROS 2 ``trajectory_msgs/msg/JointTrajectory``;
- :func:`rapid_module`: a plan as an ABB RAPID module (``MoveAbsJ``, external axes);
  :func:`rapid_program` gives it with the samples kept as targets;
- :func:`view_html`: a self-contained HTML page animating a plan.

Inputs: :func:`read_plan` (a plan folder: ``cell.json`` + ``trajectory.csv``) and
:func:`load_geometry` (a cell file, a ``cell.json`` or a plan folder). Command line:
``weldgen export`` and ``weldgen view`` (:mod:`weldgen.export.cli`); docs/export-*.md,
docs/view.md.
"""

from ..errors import ExportError
from .cell_geometry import CellGeometry, load_geometry
from .names import moving_joint_names
from .plan_data import PlanData, read_plan
from .rapid import RapidModule, decimate, rapid_module, rapid_program
from .ros2 import joint_trajectory_yaml
from .urdf import urdf_files, urdf_text
from .view import view_html

__all__ = [
    "CellGeometry",
    "ExportError",
    "PlanData",
    "RapidModule",
    "decimate",
    "joint_trajectory_yaml",
    "load_geometry",
    "moving_joint_names",
    "rapid_module",
    "rapid_program",
    "read_plan",
    "urdf_files",
    "urdf_text",
    "view_html",
]
