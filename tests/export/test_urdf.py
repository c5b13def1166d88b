"""`weldgen export urdf`: the URDF loaded by a standard library (yourdfpy) has the cell's
forward kinematics to 1e-9 mm; the reference is the tests' own DH code (dh_reference.py)
on the loader's matrices, not the exporter's transforms."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from tests.support.cells import make_seam, seam_sections
from tests.support.dh_reference import chain, part_pose, track_pose
from tests.support.plan_check import load
from tests.support.plans import MOVING_JOINTS
from weldgen.cell import load_cell
from weldgen.cli import main

yourdfpy = pytest.importorskip("yourdfpy")

# An arm that is not the WV15 (offsets, a and d everywhere), a tilted track along a
# skew axis, a tool pitched by 90 deg (roll-pitch-yaw gimbal lock), a table with a
# fixed joint at 12.5 deg and offsets: every term of the export is exercised.
TRICKY = """
[robot]
dh = [[90, 10, 800, 5], [0, 900, 20, -7], [-90, 30, 0, 12], [90, 0, 950, 0],
      [-90, 0, 0, 33], [0, 0, 120, -21]]
joint_sign = [1, -1, -1, 1, -1, -1]
tool = { xyz = [10, -20, 280], rpy_deg = [0, 90, 0] }
joint_limits_deg = [[-170, 170], [-100, 120], [-80, 200], [-300, 300], [-125, 125], [-360, 360]]
joint_speed_deg_s = [100, 110, 120, 200, 210, 220]
joint_accel_deg_s2 = [300, 310, 320, 500, 510, 520]
[track]
origin = { xyz = [100, -50, 300], rpy_deg = [3, -5, 30] }
axis = [0.6, 0.8, 0]
limits = [-1500, 2500]
speed = 1500
accel = 3000
[table]
base = { xyz = [1500, 200, 600], rpy_deg = [0, 0, 90] }
dh = [[-90, 50, 100, 10], [90, 0, 30, 0], [0, 0, 200, -15]]
fixed = { 1 = 12.5 }
joint_limits_deg = [[-90, 90], [-120, 100], [-400, 500]]
joint_speed_deg_s = [30, 60, 120]
joint_accel_deg_s2 = [80, 150, 300]
part = { xyz = [10, 0, -500], rpy_deg = [180, 0, 45] }
""" + seam_sections(make_seam("r - 100", "100", "lam/100", "lam", "[0, 600]"))


@pytest.fixture(scope="module")
def tricky(tmp_path_factory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("urdf")
    (d / "cell.toml").write_text(TRICKY)
    assert main(["export", "urdf", str(d / "cell.toml"), "-o", str(d / "cell.urdf"), "-q"]) == 0
    return d / "cell.toml", d / "cell.urdf"


@pytest.fixture(scope="module")
def planned(planned_example):
    """The example planned at 20 mm: its cell file and plan folder (shared: read only)."""
    return planned_example(20)


def _urdf_pose(robot, link: str) -> np.ndarray:
    """world_T_link of the loaded URDF, translation back in mm."""
    T = np.array(robot.get_transform(link, "world"), dtype=float)
    T[:3, 3] *= 1000.0
    return T


def _without_seam(path: Path) -> str:
    """The URDF without comments, layout whitespace and the seam's visuals."""
    root = ET.parse(path).getroot()  # the default parser drops comments
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            material = visual.find("material")
            if material is not None and material.get("name") == "seam":
                link.remove(visual)
    for element in root.iter():
        element.text = (element.text or "").strip() or None
        element.tail = None
    return ET.tostring(root, encoding="unicode")


def test_fk_of_the_urdf_equals_the_cells_at_random_joint_values(tricky):
    toml, urdf = tricky
    cell = load_cell(toml)
    robot = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_scene_graph=True)
    assert robot.actuated_joint_names == MOVING_JOINTS
    rng = np.random.default_rng(9)
    n = 25
    d = rng.uniform(*cell.track.limits, n)
    q = rng.uniform(cell.robot.joint_limits[:, 0], cell.robot.joint_limits[:, 1], (n, 6))
    tq = rng.uniform(-np.pi, np.pi, (n, 2))
    O_T_B = track_pose(cell.track.origin, cell.track.axis, d)
    signs = np.asarray(cell.robot.joint_sign, dtype=float)
    tool = O_T_B @ chain(signs * q, cell.robot.dh) @ np.array(cell.robot.tool)
    weld = tool[:, :3, 3] + cell.torch.stickout * tool[:, :3, 2]
    table_q = np.column_stack([np.full(n, cell.table.fixed[1]), tq])
    part = part_pose(cell.table.base, cell.table.dh, cell.table.part, table_q)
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
        assert j.limit.velocity == pytest.approx(cell.robot.joint_speed[i], abs=1e-15)
    assert joints["track"].limit.velocity == pytest.approx(cell.track.speed / 1000, abs=1e-15)
    assert joints["table_1"].type == "fixed"
    for j in (2, 3):  # revolute, with the table's limits
        joint = joints[f"table_{j}"]
        assert joint.type == "revolute"
        assert joint.limit.lower == pytest.approx(cell.table.joint_limits[j - 1, 0], abs=1e-15)
        assert joint.limit.upper == pytest.approx(cell.table.joint_limits[j - 1, 1], abs=1e-15)
        assert joint.limit.velocity == pytest.approx(cell.table.joint_speed[j - 1], abs=1e-15)
    # The seam: thin cylinders in the part link whose end points lie on r = 100 (mm).
    seam = [v for v in robot.link_map["part"].visuals if v.material.name == "seam"]
    assert 20 <= len(seam) <= 200
    for v in seam:
        T = np.array(v.origin, dtype=float)
        half = v.geometry.cylinder.length / 2 * T[:3, 2]
        for end in (T[:3, 3] + half, T[:3, 3] - half):
            assert np.hypot(end[0], end[1]) * 1000 == pytest.approx(100.0, abs=1e-9)


def test_every_moving_joint_states_its_acceleration_limit(tricky):
    """URDF's <limit> has no acceleration: each moving joint carries it as a comment."""
    toml, urdf = tricky
    cell = load_cell(toml)
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    root = ET.parse(urdf, parser=parser).getroot()
    want = {"track": (cell.track.accel / 1000, "m/s^2")}
    want |= {f"q{i + 1}": (cell.robot.joint_accel[i], "rad/s^2") for i in range(6)}
    want |= {f"table_{j}": (cell.table.joint_accel[j - 1], "rad/s^2") for j in (2, 3)}
    found = {}
    for joint in root.iter("joint"):
        notes = [c.text for c in joint if c.tag is ET.Comment]
        if notes:
            words = notes[0].split()
            assert words[:2] == ["acceleration", "limit"]
            found[joint.get("name")] = (float(words[2]), words[3])
    assert set(found) == set(want)
    for name, (value, unit) in want.items():
        assert found[name][0] == pytest.approx(value, rel=1e-15) and found[name][1] == unit
    np.testing.assert_allclose(cell.table.joint_accel, np.radians([80, 150, 300]))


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


def test_the_cell_file_and_the_cell_json_of_its_plan_give_the_same_kinematics(planned, tmp_path):
    """The two loaders (weldgen.cell for TOML, the export's cell.json reader) agree."""
    # one name in two folders: the part's mesh beside each is named after the URDF
    a, b = tmp_path / "toml" / "cell.urdf", tmp_path / "json" / "cell.urdf"
    a.parent.mkdir()
    b.parent.mkdir()
    assert main(["export", "urdf", str(planned.cell), "-o", str(a), "-q"]) == 0
    assert main(["export", "urdf", str(planned.plan / "cell.json"), "-o", str(b), "-q"]) == 0
    ra = yourdfpy.URDF.load(str(a), load_meshes=False, build_scene_graph=True)
    rb = yourdfpy.URDF.load(str(b), load_meshes=False, build_scene_graph=True)
    assert ra.actuated_joint_names == rb.actuated_joint_names
    for name, joint in ra.joint_map.items():
        other = rb.joint_map[name]
        assert (joint.type, joint.parent, joint.child) == (other.type, other.parent, other.child)
        assert np.array_equal(joint.origin, other.origin), name
        assert np.array_equal(joint.axis, other.axis), name
        if joint.limit is not None:
            assert (joint.limit.lower, joint.limit.upper) == (other.limit.lower, other.limit.upper)
    rng = np.random.default_rng(20)
    worst = 0.0
    for _ in range(10):
        cfg = rng.uniform(-np.pi, np.pi, len(ra.actuated_joint_names))
        cfg[0] = rng.uniform(-1.0, 1.0)  # the track, m
        ra.update_cfg(cfg)
        rb.update_cfg(cfg)
        for link in ("torch_tip", "weld_point", "part"):
            diff = np.abs(_urdf_pose(ra, link) - _urdf_pose(rb, link))
            worst = max(worst, float(diff[:3, 3].max()))
            assert diff[:3, :3].max() <= 1e-12, link
    assert worst <= 1e-9, worst
    # Only the seam differs: the cell file draws its seam, a bare cell.json has none.
    seam_a = [v for v in ra.link_map["part"].visuals if v.material.name == "seam"]
    seam_b = [v for v in rb.link_map["part"].visuals if v.material.name == "seam"]
    assert len(seam_a) >= 20 and seam_b == []
    assert _without_seam(a) == _without_seam(b)  # every number written the same
    # A plan folder is read through its cell.json: the same kinematics again.
    c = tmp_path / "plan.urdf"
    assert main(["export", "urdf", str(planned.plan), "-o", str(c), "-q"]) == 0
    rc = yourdfpy.URDF.load(str(c), load_meshes=False, build_scene_graph=True)
    rc.update_cfg(cfg)
    assert np.abs(_urdf_pose(rc, "weld_point") - _urdf_pose(rb, "weld_point")).max() <= 1e-12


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


def test_one_file_output_errors_are_the_documented_messages(tricky, tmp_path, capsys):
    """docs/errors.md, "One-file outputs"; nothing is written or left behind."""
    toml, _urdf = tricky
    a_file = tmp_path / "a_file"
    a_file.write_text("keep")
    missing = tmp_path / "no" / "x.urdf"
    cases = [
        (tmp_path, ["--force"], f"output {tmp_path} is a folder; give a file name"),
        (a_file, [], f"output file {a_file} exists; use --force to replace it"),
        (missing, ["--force"], f"cannot write the output file {missing}: No such file or "),
    ]
    for out, extra, message in cases:
        assert main(["export", "urdf", str(toml), "-o", str(out), *extra]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"weldgen: error: {message}") and len(err.splitlines()) == 1, err
    assert a_file.read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]
