"""The reference data of current arc-welding robots (tests/support/arm_catalogue.toml,
transcribed from ../shared/arms/catalogue.md with each value's source), in test-ready form.

``ARMS``: name -> (DH rows (alpha, a, d, theta_off) in mm and rad, joint signs, OPW
parameters (a1, a2, b, c1..c4) mm, OPW offsets deg, OPW signs, [(q rad, tool0 position mm,
quaternion w x y z)]). ``VARIANTS``: name -> (OPW parameters, offsets deg, signs), the arms
the catalogue gives by OPW parameters only. Imports nothing of weldgen.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

__all__ = ["ARMS", "VARIANTS", "robot_wrist"]

_DATA = tomllib.loads((Path(__file__).with_name("arm_catalogue.toml")).read_text())


def _dh_rad(rows: list[list[float]]) -> np.ndarray:
    """``[alpha_deg, a, d, theta_offset_deg]`` rows to ``(alpha, a, d, theta_off)`` in rad."""
    out = np.array(rows, dtype=float)
    out[:, [0, 3]] = np.radians(out[:, [0, 3]])
    return out


ARMS = {
    arm["name"]: (
        _dh_rad(arm["dh"]),
        tuple(arm["joint_sign"]),
        tuple(arm["opw"]),
        tuple(arm["opw_offsets_deg"]),
        tuple(arm["opw_signs"]),
        [
            (np.array(r["q"], float), tuple(r["position"]), tuple(r["quaternion"]))
            for r in arm["fk"]
        ],
    )
    for arm in _DATA["arm"]
}

VARIANTS = {
    v["name"]: (tuple(v["opw"]), tuple(v["opw_offsets_deg"]), tuple(v["opw_signs"]))
    for v in _DATA["variant"]
}


def robot_wrist(
    offsets_deg: tuple[float, ...], signs: tuple[int, ...]
) -> tuple[tuple[float, ...], tuple[int, ...]]:
    """The OPW offsets (deg) and signs as weldgen describes the wrist (docs/opw.md): joint
    5's OPW sign is +1. Where the catalogue's (opw_kinematics') sign is -1, the same arm
    in the wrist-flipped description ``(q4 + pi, -q5, q6 + pi)``: joint 5's sign +1 and
    offsets 4 and 6 turned by 180 deg."""
    if signs[4] == 1:
        return tuple(offsets_deg), tuple(signs)
    off = list(offsets_deg)
    off[3] += 180.0
    off[5] += 180.0
    sg = list(signs)
    sg[4] = 1
    return tuple(off), tuple(sg)
