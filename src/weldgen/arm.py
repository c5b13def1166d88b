"""The public arm API (README): FK, IK and singularity measures of the Cybotech WV15.

A thin facade over :mod:`weldgen.planning.arm`, where the functions and their contracts
(frames, units, branch numbering, status bits) are documented.
"""

from __future__ import annotations

from .planning.arm import (
    BRANCH_LABELS,
    EPS_ANG,
    EPS_LEN,
    STATUS_ELBOW_FOLDED,
    STATUS_OUT_OF_REACH,
    STATUS_SHOULDER_SINGULAR,
    STATUS_UNREACHED,
    STATUS_WRIST_SINGULAR,
    PoseIK,
    fk,
    ik,
    ik_status,
    measures,
)

__all__ = [
    "BRANCH_LABELS",
    "EPS_ANG",
    "EPS_LEN",
    "STATUS_ELBOW_FOLDED",
    "STATUS_OUT_OF_REACH",
    "STATUS_SHOULDER_SINGULAR",
    "STATUS_UNREACHED",
    "STATUS_WRIST_SINGULAR",
    "PoseIK",
    "fk",
    "ik",
    "ik_status",
    "measures",
]
