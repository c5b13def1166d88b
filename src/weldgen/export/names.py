"""The joint and frame names of an exported cell: the contract shared by every export.

The URDF (``weldgen export urdf``), the ROS 2 trajectory and the RAPID program use the
same names (docs/export-urdf.md):

- ``track``: the prismatic track joint (URDF metres; trajectory.csv ``track_d`` in mm);
- ``q1`` .. ``q6``: the arm joints (standard DH, rad), trajectory.csv ``q1..q6``;
- ``table_1`` .. ``table_K``: the table joints, trajectory.csv ``tbl_q1..tbl_qK``; a joint
  held by ``[table] fixed`` is a URDF *fixed* joint and is not part of a trajectory.
"""

from __future__ import annotations

from .cell_geometry import CellGeometry

__all__ = ["ARM_JOINTS", "TRACK_JOINT", "moving_joint_names", "table_joint_name"]

TRACK_JOINT = "track"
ARM_JOINTS = ("q1", "q2", "q3", "q4", "q5", "q6")


def table_joint_name(j: int) -> str:
    """URDF name of table joint ``j`` (1-based, as ``tbl_q{j}`` in trajectory.csv)."""
    return f"table_{j}"


def moving_joint_names(geometry: CellGeometry) -> list[str]:
    """Every moving joint, in trajectory order: track, q1..q6, the free table joints."""
    return [TRACK_JOINT, *ARM_JOINTS, *(table_joint_name(j) for j in geometry.table_free)]
