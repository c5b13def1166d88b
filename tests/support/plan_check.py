"""Independent judge of a plan: recompute every CONTRACT row property from cell.json.

Uses only NumPy and the tests' own DH code (tests/support/dh_reference.py), never the
runtime's kinematics, so a bug shared by the derivation and the runtime shows.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from tests.support.dh_reference import chain, part_pose, tool_pose, track_pose

CONTRACT_COLUMNS_HEAD = ["i", "t", "s", "lam"]
CONTRACT_COLUMNS_TAIL = [
    "psi", "track_d", "q1", "q2", "q3", "q4", "q5", "q6", "H", "cos_q5", "rho", "case",
    "branch", "part_x", "part_y", "part_z", "part_nx", "part_ny", "part_nz",
    "world_x", "world_y", "world_z",
]  # fmt: skip


def load(out: Path) -> tuple[dict[str, np.ndarray | list[str]], dict, dict]:
    with open(out / "trajectory.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    cols: dict[str, np.ndarray | list[str]] = {}
    for k, name in enumerate(header):
        values = [r[k] for r in body]
        cols[name] = values if name in ("case", "branch") else np.array(values, dtype=float)
    cell = json.loads((out / "cell.json").read_text())
    report = json.loads((out / "report.json").read_text())
    return cols, cell, report


def check_columns(cols: dict) -> int:
    names = list(cols)
    K = sum(1 for n in names if n.startswith("tbl_q"))
    expected = CONTRACT_COLUMNS_HEAD + [f"tbl_q{k + 1}" for k in range(K)] + CONTRACT_COLUMNS_TAIL
    assert names[: len(expected)] == expected
    for n, v in cols.items():
        if isinstance(v, np.ndarray):
            assert np.isfinite(v).all(), n
    return K


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angle between unit vectors, accurate near 0."""
    return np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.sum(u * v, axis=-1))


def check_plan(out: Path) -> dict[str, float]:
    """Assert CONTRACT properties 1-5 on every row; return the worst residuals."""
    cols, cell, report = load(out)
    K = check_columns(cols)
    assert (cols["reachable"] == 1).all(), "unreachable rows cannot satisfy the contract"
    tbl_q = np.stack([cols[f"tbl_q{k + 1}"] for k in range(K)], -1)
    table = cell["table"]
    O_T_part = part_pose(table["base"], table["dh"], table["part"], tbl_q)
    part_xyz = np.stack([cols["part_x"], cols["part_y"], cols["part_z"]], -1)
    part_n = np.stack([cols["part_nx"], cols["part_ny"], cols["part_nz"]], -1)
    world = np.stack([cols["world_x"], cols["world_y"], cols["world_z"]], -1)
    # 1. Positioner.
    mapped = np.einsum("nij,nj->ni", O_T_part[:, :3, :3], part_xyz) + O_T_part[:, :3, 3]
    pos_err = np.abs(mapped - world).max()
    n_world = np.einsum("nij,nj->ni", O_T_part[:, :3, :3], part_n)
    down = _angle(n_world, np.array([0.0, 0.0, 1.0])).max()
    assert pos_err <= 1e-6, pos_err
    assert down <= 1e-9, down
    # 2. Arm: O_T_B(d) prod(arm DH) tool is the torch tip.
    origin = np.array(cell["track"]["origin"])
    axis = np.array(cell["track"]["axis"])
    d = cols["track_d"]
    O_T_B = track_pose(origin, axis, d)
    q = np.stack([cols[f"q{k + 1}"] for k in range(6)], -1)
    arm_dh = np.array(cell["robot"]["dh"], dtype=float)
    tip = tool_pose(cell, d, q)
    z_tool = tip[:, :3, 2]
    weld = tip[:, :3, 3] + cell["torch"]["stickout"] * z_tool
    weld_err = np.linalg.norm(weld - world, axis=-1).max()
    assert weld_err <= 1e-6, weld_err
    # The torch axis points into the surface: its reverse makes beta1 with the normal.
    tilt = _angle(-z_tool, n_world)
    tilt_err = np.abs(tilt - cell["torch"]["beta1"]).max()
    assert tilt_err <= 1e-9, tilt_err
    # 3. Track within limits.
    lo, hi = cell["track"]["limits"]
    assert (d >= lo - 1e-9).all() and (d <= hi + 1e-9).all()
    # 4. Redundancy: recompute H, rho from the DH chain (frame 1 origin, wrist centre).
    shoulder = chain(q[:, :1], arm_dh[:1])[:, :3, 3]
    wrist = chain(q[:, :5], arm_dh[:5])[:, :3, 3]
    H = np.linalg.norm(wrist - shoulder, axis=-1)
    rho = np.hypot(wrist[:, 0], wrist[:, 1])
    assert np.abs(H - cols["H"]).max() <= 1e-6
    assert np.abs(rho - cols["rho"]).max() <= 1e-6
    assert np.abs(np.cos(q[:, 4]) - cols["cos_q5"]).max() <= 1e-12
    case = np.array(cols["case"])
    C = (arm_dh[1, 1] + arm_dh[3, 2]) / 2
    if (case == "ta").any():
        assert np.abs(H[case == "ta"] - C).max() <= 1e-6
    tb = case == "tb"
    if tb.any():
        # d minimises H over the track: H(d +- h) >= H(d) for the fixed wrist centre.
        P_w = np.einsum("nij,nj->ni", O_T_B[:, :3, :3], wrist) + O_T_B[:, :3, 3]
        R_o, o = origin[:3, :3], origin[:3, 3]

        def H_at(dd):
            p = (P_w - o - axis * dd[:, None]) @ R_o
            return np.linalg.norm(p - [0, 0, arm_dh[0, 2]], axis=-1)

        for h in (1e-3, 1.0, 50.0):
            assert (H_at(d + h)[tb] >= H[tb] - 1e-9).all()
            assert (H_at(d - h)[tb] >= H[tb] - 1e-9).all()
    assert (rho >= cell["constraints"]["delta1"] - 1e-9).all()
    if cell["constraints"]["theta5"] and report["constraints"]["wrist_infeasible_samples"] == 0:
        assert np.abs(np.cos(q[:, 4])).max() <= cell["constraints"]["delta5"] + 1e-9
    # 5. Sampling.
    spacing = cell["process"]["spacing"]
    assert np.abs(np.diff(cols["s"]) - spacing).max(initial=0) <= 1e-9
    assert np.abs(cols["t"] - cols["s"] / cell["process"]["speed"]).max() <= 1e-12
    return {"part_to_world_mm": pos_err, "downhand_rad": down, "weld_point_mm": weld_err,
            "torch_tilt_rad": tilt_err}  # fmt: skip
