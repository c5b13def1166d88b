"""`weldgen export urdf`: the URDF loaded by a standard library (yourdfpy) has the cell's
forward kinematics to 1e-9 mm; the reference is the tests' own DH code (dh_reference.py)
on the loader's matrices, not the exporter's transforms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from dh_reference import chain
from plan_check import load

from weldgen.cell import load_cell
from weldgen.cli import main

yourdfpy = pytest.importorskip("yourdfpy")

# An arm that is not the WV15 (offsets, a and d everywhere), a tilted track along a
# skew axis, a tool pitched by 90 deg (roll-pitch-yaw gimbal lock), a table with a
# fixed joint at 12.5 deg and offsets: every term of the export is exercised.
TRICKY = """
[robot]
dh = [[90, 10, 800, 5], [3, 900, 20, -7], [-90, 30, 0, 12], [90, 0, 950, 0],
      [-90, 0, 0, 33], [0, 0, 120, -21]]
tool = { xyz = [10, -20, 280], rpy_deg = [0, 90, 0] }
joint_limits_deg = [[-170, 170], [-100, 120], [-80, 200], [-300, 300], [-125, 125], [-360, 360]]
[track]
origin = { xyz = [100, -50, 300], rpy_deg = [3, -5, 30] }
axis = [0.6, 0.8, 0]
limits = [-1500, 2500]
[table]
base = { xyz = [1500, 200, 600], rpy_deg = [0, 0, 90] }
dh = [[-90, 50, 100, 10], [90, 0, 30, 0], [0, 0, 200, -15]]
fixed = { 1 = 12.5 }
part = { xyz = [10, 0, -500], rpy_deg = [180, 0, 45] }
[part]
surface = "r - 100"
[seam]
r = "100"
alpha = "lam/100"
z = "lam"
lam = [0, 600]
"""

SMALL_PLAN = (Path(__file__).resolve().parents[1] / "examples" / "skewed_pipe.toml").read_text()


@pytest.fixture(scope="module")
def tricky(tmp_path_factory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("urdf")
    (d / "cell.toml").write_text(TRICKY)
    assert main(["export", "urdf", str(d / "cell.toml"), "-o", str(d / "cell.urdf"), "-q"]) == 0
    return d / "cell.toml", d / "cell.urdf"


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("urdf_plan")
    (d / "cell.toml").write_text(SMALL_PLAN.replace("spacing = 2", "spacing = 20"))
    assert main(["plan", str(d / "cell.toml"), "-o", str(d / "plan"), "-q", "--no-figures"]) == 0
    return d / "plan"


def _track_pose(cell, d: np.ndarray) -> np.ndarray:
    T = np.broadcast_to(np.array(cell.track.origin), (len(d), 4, 4)).copy()
    T[:, :3, 3] += np.array(cell.track.axis) * d[:, None]
    return T


def _urdf_pose(robot, link: str) -> np.ndarray:
    """world_T_link of the loaded URDF, translation back in mm."""
    T = np.array(robot.get_transform(link, "world"), dtype=float)
    T[:3, 3] *= 1000.0
    return T


def test_fk_of_the_urdf_equals_the_cells_at_random_joint_values(tricky):
    toml, urdf = tricky
    cell = load_cell(toml)
    robot = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_scene_graph=True)
    assert robot.actuated_joint_names == [
        "track",
        "q1",
        "q2",
        "q3",
        "q4",
        "q5",
        "q6",
        "table_2",
        "table_3",
    ]
    rng = np.random.default_rng(9)
    n = 25
    d = rng.uniform(*cell.track.limits, n)
    q = rng.uniform(cell.robot.joint_limits[:, 0], cell.robot.joint_limits[:, 1], (n, 6))
    tq = rng.uniform(-np.pi, np.pi, (n, 2))
    tool = _track_pose(cell, d) @ chain(q, cell.robot.dh) @ np.array(cell.robot.tool)
    weld = tool[:, :3, 3] + cell.torch.stickout * tool[:, :3, 2]
    table_q = np.column_stack([np.full(n, cell.table.fixed[1]), tq])
    part = np.array(cell.table.base) @ chain(table_q, cell.table.dh) @ np.array(cell.table.part)
    worst_mm = worst_rot = 0.0
    for k in range(n):
        robot.update_cfg(
            {
                "track": d[k] / 1000.0,
                **{f"q{i + 1}": q[k, i] for i in range(6)},
                "table_2": tq[k, 0],
                "table_3": tq[k, 1],
            }
        )
        for link, want in (("torch_tip", tool[k]), ("part", part[k])):
            got = _urdf_pose(robot, link)
            worst_mm = max(worst_mm, float(np.abs(got[:3, 3] - want[:3, 3]).max()))
            worst_rot = max(worst_rot, float(np.abs(got[:3, :3] - want[:3, :3]).max()))
        got_weld = _urdf_pose(robot, "weld_point")[:3, 3]
        worst_mm = max(worst_mm, float(np.abs(got_weld - weld[k]).max()))
    print("URDF FK worst", worst_mm, worst_rot)
    assert worst_mm <= 1e-9, worst_mm
    assert worst_rot <= 1e-12, worst_rot


def test_joints_limits_and_visuals(tricky):
    toml, urdf = tricky
    cell = load_cell(toml)
    robot = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_scene_graph=True)
    joints = robot.joint_map
    assert joints["track"].type == "prismatic"
    assert joints["track"].limit.lower == pytest.approx(-1.5, abs=1e-15)
    assert joints["track"].limit.upper == pytest.approx(2.5, abs=1e-15)
    for i in range(6):
        j = joints[f"q{i + 1}"]
        assert j.type == "revolute"
        assert j.limit.lower == pytest.approx(cell.robot.joint_limits[i, 0], abs=1e-15)
        assert j.limit.upper == pytest.approx(cell.robot.joint_limits[i, 1], abs=1e-15)
    assert joints["table_1"].type == "fixed"
    assert joints["table_2"].type == joints["table_3"].type == "continuous"
    # The seam: thin cylinders in the part link whose end points lie on r = 100 (mm).
    seam = [v for v in robot.link_map["part"].visuals if v.material.name == "seam"]
    assert 20 <= len(seam) <= 200
    for v in seam:
        T = np.array(v.origin, dtype=float)
        half = v.geometry.cylinder.length / 2 * T[:3, 2]
        for end in (T[:3, 3] + half, T[:3, 3] - half):
            assert np.hypot(end[0], end[1]) * 1000 == pytest.approx(100.0, abs=1e-9)


def test_urdf_of_a_plan_folder_puts_the_weld_point_on_the_plans(plan_dir, tmp_path):
    out = tmp_path / "plan.urdf"
    assert main(["export", "urdf", str(plan_dir), "-o", str(out), "-q"]) == 0
    cols, _cell, _ = load(plan_dir)
    robot = yourdfpy.URDF.load(str(out), load_meshes=False, build_scene_graph=True)
    world = np.column_stack([cols["world_x"], cols["world_y"], cols["world_z"]])
    part_xyz = np.column_stack([cols["part_x"], cols["part_y"], cols["part_z"]])
    worst = 0.0
    for k in range(0, len(cols["i"]), 7):
        cfg = {
            "track": cols["track_d"][k] / 1000.0,
            "table_2": cols["tbl_q2"][k],
            "table_3": cols["tbl_q3"][k],
            **{f"q{i}": cols[f"q{i}"][k] for i in range(1, 7)},
        }
        robot.update_cfg(cfg)
        weld = _urdf_pose(robot, "weld_point")[:3, 3]
        part = _urdf_pose(robot, "part")
        mapped = part[:3, :3] @ part_xyz[k] + part[:3, 3]
        worst = max(
            worst, float(np.abs(weld - world[k]).max()), float(np.abs(mapped - world[k]).max())
        )
    assert worst <= 1e-6, worst


def test_the_cell_json_of_a_plan_gives_the_same_kinematics(plan_dir, tmp_path):
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    assert main(["export", "urdf", str(plan_dir / "cell.json"), "-o", str(a), "-q"]) == 0
    assert main(["export", "urdf", str(plan_dir), "-o", str(b), "-q"]) == 0
    ra = yourdfpy.URDF.load(str(a), load_meshes=False, build_scene_graph=True)
    rb = yourdfpy.URDF.load(str(b), load_meshes=False, build_scene_graph=True)
    cfg = np.linspace(-0.7, 0.9, len(ra.actuated_joint_names))
    ra.update_cfg(cfg)
    rb.update_cfg(cfg)
    assert np.abs(_urdf_pose(ra, "weld_point") - _urdf_pose(rb, "weld_point")).max() <= 1e-12


def test_user_errors_exit_2_and_write_nothing(tricky, tmp_path, capsys):
    toml, urdf = tricky
    out = tmp_path / "x.urdf"
    assert main(["export", "urdf", str(tmp_path / "missing.toml"), "-o", str(out)]) == 2
    assert main(["export", "urdf", str(toml)]) == 2  # no -o
    bad = tmp_path / "bad.toml"
    bad.write_text(TRICKY.replace("axis = [0.6, 0.8, 0]", "axis = [0.6, 0.9, 0]"))
    assert main(["export", "urdf", str(bad), "-o", str(out)]) == 2
    assert not out.exists()
    err = capsys.readouterr().err
    assert "[track] axis" in err and "Traceback" not in err
    assert all(line.startswith("weldgen: error: ") for line in err.strip().splitlines())
    before = urdf.read_text()
    assert main(["export", "urdf", str(toml), "-o", str(urdf), "-q"]) == 2  # exists
    assert main(["export", "urdf", str(toml), "-o", str(urdf), "-q", "--force"]) == 0
    assert urdf.read_text() == before  # deterministic
    assert not list(urdf.parent.glob(".*tmp*"))
