"""A plan as a ROS 2 ``trajectory_msgs/msg/JointTrajectory`` message in YAML.

The document has the layout ``ros2 topic echo`` prints and ``ros2 topic pub`` accepts
(docs/export-ros2.md)::

    header: {stamp: {sec, nanosec}, frame_id}
    joint_names: [track, q1, ..., q6, table_a, table_b]   # the URDF's moving joints
    points:
    - positions: [...]        # m for the track (track_d / 1000), rad for the others
      velocities: [...]       # d(position)/dt, second-order finite differences in t
      accelerations: []
      effort: []
      time_from_start: {sec, nanosec}   # trajectory.csv t = s / speed, to the nanosecond

Numbers are written with ``repr`` (shortest round trip), so they read back exactly.
"""

from __future__ import annotations

import math

import numpy as np

from .. import __version__
from .names import moving_joint_names
from .plan_data import PlanData
from .text import comment_text

__all__ = ["FRAME_ID", "joint_positions", "joint_trajectory_yaml", "split_time"]

FRAME_ID = "world"
"""``header.frame_id`` of the message: the root link of the URDF (docs/export-ros2.md)."""


def joint_positions(plan: PlanData) -> np.ndarray:
    """``(N, 7 + F)`` positions in ROS units, in :func:`moving_joint_names` order."""
    return np.column_stack([plan.track_d * 1e-3, plan.q, plan.table_free_q])


def split_time(t: float) -> tuple[int, int]:
    """``(sec, nanosec)`` of ``t >= 0`` seconds, rounded to the nearest nanosecond."""
    total = round(t * 1e9)
    return int(total // 1_000_000_000), int(total % 1_000_000_000)


def _velocities(positions: np.ndarray, t: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros_like(positions)
    return np.gradient(positions, t, axis=0, edge_order=2 if len(t) > 2 else 1)


def _list(values: np.ndarray, indent: str) -> list[str]:
    return [f"{indent}- {float(v) + 0.0!r}" for v in values]


def joint_trajectory_yaml(plan: PlanData) -> str:
    """The YAML text of the plan's ``JointTrajectory`` (one point per sample).

    ``header.frame_id`` is :data:`FRAME_ID`, the URDF's root link; ``velocities`` are
    finite differences of the positions in ``t`` (m/s for the track, rad/s otherwise).

    Parameters
    ----------
    plan : PlanData
        The plan folder read back.
    """
    pos = joint_positions(plan)
    vel = _velocities(pos, plan.t)
    lines = [
        f"# trajectory_msgs/msg/JointTrajectory written by weldgen {__version__} from "
        f"{comment_text(plan.source)}",
        "# positions: track in m (track_d / 1000), other joints in rad; "
        "time_from_start = t = s / speed",
        "header:",
        "  stamp:",
        "    sec: 0",
        "    nanosec: 0",
        f"  frame_id: {FRAME_ID}",
        "joint_names:",
        *(f"- {name}" for name in moving_joint_names(plan.geometry)),
        "points:",
    ]
    for k in range(plan.n):
        if not math.isfinite(plan.t[k]) or plan.t[k] < 0:
            raise ValueError(f"time {plan.t[k]} at sample {k}")
        sec, nanosec = split_time(float(plan.t[k]))
        lines.append("- positions:")
        lines.extend(_list(pos[k], "  "))
        lines.append("  velocities:")
        lines.extend(_list(vel[k], "  "))
        lines += [
            "  accelerations: []",
            "  effort: []",
            "  time_from_start:",
            f"    sec: {sec}",
            f"    nanosec: {nanosec}",
        ]
    return "\n".join(lines) + "\n"
