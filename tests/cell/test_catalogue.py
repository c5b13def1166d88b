"""The built-in arms (weldgen.cell.catalogue) and ``[robot] urdf``, judged by the tests' own
kinematics: the catalogue's reference poses (tests/support/arm_catalogue.toml), a URDF
chain product written here (plain XML, origin then rotation about the axis), and a DH
product (tests/support/dh_reference.py). Also ``weldgen models``.
"""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from tests.support.arm_catalogue import ARMS, VARIANTS, robot_wrist
from tests.support.dh_reference import chain
from weldgen.cell import CATALOGUE, loads_cell
from weldgen.cli import main
from weldgen.errors import CellError

URDF_DIR = Path(__file__).resolve().parents[1] / "support" / "urdf"

#: catalogue model -> its arm in tests/support/arm_catalogue.toml (reference poses)
REFERENCE = {
    "abb_irb1600_6_12": "ABB IRB 1600-6/1.2",
    "abb_irb2600_12_165": "ABB IRB 2600-12/1.65",
    "kuka_kr16_2": "KUKA KR 16-2",
    "fanuc_m10ia": "FANUC M-10iA (ARC Mate 100iC)",
    "fanuc_m20ia": "FANUC M-20iA (ARC Mate 120iC)",
    "yaskawa_ma1440": "Yaskawa MH12 / MA1440",
    "staubli_tx2_90": "Staubli TX2-90",
}
#: catalogue model -> its OPW-only variant entry in the same file
VARIANT = {"abb_irb1600_8_145": "ABB IRB 1600-8/1.45", "kuka_kr16_r1610_2": "KUKA KR 16 R1610-2"}
#: URDF fixture -> (the model with the same geometry, rotation tolerance). The MH12 URDF
#: writes its tool0 rpy rounded to 7 digits (catalogue section 0): 3.3e-7 rad off.
URDFS = {
    "abb_irb1600_6_12": ("abb_irb1600_6_12", 1e-12),
    "kuka_kr16_2": ("kuka_kr16_2", 1e-12),
    "kuka_kr16_r1610_2": ("kuka_kr16_r1610_2", 1e-12),
    "fanuc_m10ia": ("fanuc_m10ia", 1e-12),
    "motoman_mh12": ("yaskawa_ma1440", 1e-6),
    "staubli_tx2_90": ("staubli_tx2_90", 1e-12),
}

CELL = """
[part]
surface = "r - 100"
[seam]
r = "100"
alpha = "lam/100"
z = "lam"
lam = [0, 600]
"""


def cell_with(robot: str, constraints: str = "") -> str:
    return f"[robot]\n{robot}\n[constraints]\n{constraints}\n{CELL}"


def load_model(name: str):
    return loads_cell(cell_with(f'model = "{name}"')).robot


def load_urdf(file: str, extra: str = "", base_dir: Path = URDF_DIR):
    return loads_cell(cell_with(f'urdf = {{ file = "{file}"{extra} }}'), base_dir=base_dir).robot


def flange(robot, q: np.ndarray) -> np.ndarray:
    """The test's DH product of the resolved rows at robot joint values ``q`` (..., 6)."""
    return chain(np.asarray(robot.joint_sign) * q, np.asarray(robot.dh))


def quaternion(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix."""
    w = np.sqrt(max(0.0, 1 + np.trace(R))) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return np.array([w, x, y, z])


def assert_pose(T: np.ndarray, position, quat) -> None:
    np.testing.assert_allclose(T[:3, 3], position, atol=1e-3)
    got = quaternion(T[:3, :3])
    assert min(np.abs(got - quat).max(), np.abs(got + np.array(quat)).max()) <= 1e-6


def wrap(x):
    return -((-np.asarray(x) + np.pi) % (2 * np.pi) - np.pi)


# -------------------------------------------------------- the test's own URDF product


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation by ``angle`` about the unit ``axis``, 4x4."""
    x, y, z = axis
    c, s, v = np.cos(angle), np.sin(angle), 1 - np.cos(angle)
    T = np.eye(4)
    T[:3, :3] = [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
    return T


def urdf_fk(path: Path, q: np.ndarray, base: str = "base_link", tip: str = "tool0") -> np.ndarray:
    """``base_T_tip`` (mm) of the URDF at joint values ``q`` (6,), walking from the tip up."""
    joints = {j.find("child").get("link"): j for j in ET.parse(path).getroot().iter("joint")}
    path_up, link = [], tip
    while link != base:
        joint = joints[link]
        path_up.append(joint)
        link = joint.find("parent").get("link")
    T, k = np.eye(4), 0
    for joint in reversed(path_up):
        origin = joint.find("origin")
        xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
        A = np.eye(4)
        A[:3, :3], A[:3, 3] = _rpy(*rpy), np.array(xyz) * 1000
        T = T @ A
        if joint.get("type") in ("revolute", "continuous"):
            axis = np.array([float(v) for v in joint.find("axis").get("xyz").split()])
            T = T @ _about(axis / np.linalg.norm(axis), q[k])
            k += 1
    assert k == 6
    return T


# ----------------------------------------------------------------------- the models


def test_catalogue_has_current_robots_of_four_makers():
    current = [m for m in CATALOGUE.values() if m.name != "wv15"]
    assert len(current) >= 6
    assert len({m.maker for m in current}) >= 4
    assert next(iter(CATALOGUE)) == "wv15"
    assert set(REFERENCE) | set(VARIANT) == {m.name for m in current}


@pytest.mark.parametrize("name", list(CATALOGUE))
def test_every_model_loads_with_sane_data(name):
    model = CATALOGUE[name]
    robot = load_model(name)
    assert name == name.lower() and robot.model == name
    assert model.source and model.maker and model.title
    limits = np.asarray(robot.joint_limits)
    assert limits.shape == (6, 2) and (limits[:, 0] < limits[:, 1]).all()
    np.testing.assert_allclose(np.degrees(limits), model.joint_limits_deg, atol=1e-9)
    np.testing.assert_allclose(np.degrees(robot.joint_speed), model.joint_speed_deg_s, atol=1e-9)
    assert (np.asarray(robot.joint_speed) > 0).all()
    assert len(set(robot.joint_names)) == 6 and robot.joint_names == model.joint_names
    assert robot.is_wv15 == (name == "wv15")
    assert abs(robot.reach - (robot.opw.L2 + robot.opw.L3)) <= 1e-12


@pytest.mark.parametrize("name", list(REFERENCE))
def test_model_reproduces_the_sources_reference_poses(name):
    robot = load_model(name)
    rows, signs, params, offsets_deg, opw_signs, refs = ARMS[REFERENCE[name]]
    offsets_deg, opw_signs = robot_wrist(offsets_deg, opw_signs)
    for q, position, quat in refs:
        assert_pose(flange(robot, q), position, quat)
    np.testing.assert_allclose(robot.opw.lengths, params, atol=1e-9)
    assert np.abs(wrap(np.array(robot.opw.offsets) - np.radians(offsets_deg))).max() <= 1e-12
    assert robot.opw.signs == opw_signs
    assert tuple(robot.joint_sign) == signs
    np.testing.assert_allclose(robot.dh, rows, atol=1e-12)


@pytest.mark.parametrize("name", list(VARIANT))
def test_variant_model_has_the_catalogues_parameters(name):
    robot = load_model(name)
    params, offsets_deg, signs = VARIANTS[VARIANT[name]]
    offsets_deg, signs = robot_wrist(offsets_deg, signs)
    np.testing.assert_allclose(robot.opw.lengths, params, atol=1e-9)
    assert np.abs(wrap(np.array(robot.opw.offsets) - np.radians(offsets_deg))).max() <= 1e-12
    assert robot.opw.signs == signs


def test_wv15_model_is_the_paper_arm():
    robot = load_model("wv15")
    assert robot.is_wv15 and robot.reach == 2000.0
    assert loads_cell(cell_with('model = "wv15"')).constraints.C == 1000.0
    assert robot.opw.lengths == (0.0, 0.0, 0.0, 1000.0, 1000.0, 1000.0, 0.0)


# ---------------------------------------------------------------------- URDF chains


@pytest.mark.parametrize("file", [f for f, (m, _) in URDFS.items() if m in REFERENCE])
def test_urdf_fixture_is_the_sources_robot(file):
    """The fixtures themselves: the test's URDF product gives the catalogue's poses (the
    KR 16 R1610-2 has none; it is judged against its model's OPW parameters below)."""
    model = URDFS[file][0]
    for q, position, quat in ARMS[REFERENCE[model]][5]:
        assert_pose(urdf_fk(URDF_DIR / f"{file}.urdf", q), position, quat)


@pytest.mark.parametrize("file", list(URDFS))
def test_urdf_arm_is_the_urdf_chain_and_the_model(file):
    model_name, rot_tol = URDFS[file]
    robot = load_urdf(f"{file}.urdf")
    model = load_model(model_name)
    rng = np.random.default_rng(sum(map(ord, file)))
    worst_p = worst_R = 0.0
    for q in rng.uniform(-np.pi, np.pi, (40, 6)):
        want = urdf_fk(URDF_DIR / f"{file}.urdf", q)
        got = flange(robot, q)
        worst_p = max(worst_p, float(np.abs(got[:3, 3] - want[:3, 3]).max()))
        worst_R = max(worst_R, float(np.abs(got[:3, :3] - want[:3, :3]).max()))
        np.testing.assert_allclose(flange(model, q), got, atol=1e-9)
    assert worst_p <= 1e-9, worst_p
    assert worst_R <= rot_tol, worst_R
    np.testing.assert_allclose(robot.opw.lengths, model.opw.lengths, atol=1e-9)
    # the same joints; joint 5's sign may be the other of the two equivalent choices
    # (q4 + pi, -q5, q6 + pi), which the flange poses above show to be the same arm
    assert [robot.opw.signs[i] for i in (0, 1, 2, 3, 5)] == [
        model.opw.signs[i] for i in (0, 1, 2, 3, 5)
    ]
    assert robot.model is None and "URDF" in robot.source


def test_urdf_limits_speeds_and_names_are_the_urdfs():
    robot = load_urdf("kuka_kr16_2.urdf")
    np.testing.assert_allclose(np.degrees(robot.joint_limits),
                               [[-185, 185], [-155, 35], [-130, 154], [-350, 350], [-130, 130],
                                [-350, 350]], atol=1e-9)  # fmt: skip
    np.testing.assert_allclose(np.degrees(robot.joint_speed), [156, 156, 156, 330, 330, 615])
    assert robot.joint_names == tuple(f"joint_a{i}" for i in range(1, 7))
    mh12 = load_urdf("motoman_mh12.urdf")
    assert mh12.joint_names[2] == "joint_3_u"
    np.testing.assert_allclose(mh12.joint_limits[2], [-1.4835, 2.6179])


def test_urdf_defaults_can_be_overridden():
    limits = [[-90, 90]] * 6
    robot = load_urdf("fanuc_m10ia.urdf")
    text = cell_with(
        'urdf = { file = "fanuc_m10ia.urdf" }\n'
        f"joint_limits_deg = {limits}\njoint_speed_deg_s = [10, 20, 30, 40, 50, 60]",
        "C = 700",
    )
    cell = loads_cell(text, base_dir=URDF_DIR)
    np.testing.assert_allclose(np.degrees(cell.robot.joint_limits), limits)
    np.testing.assert_allclose(np.degrees(cell.robot.joint_speed), [10, 20, 30, 40, 50, 60])
    assert cell.constraints.C == 700.0
    default_C = loads_cell(cell_with('urdf = { file = "fanuc_m10ia.urdf" }'), base_dir=URDF_DIR)
    assert abs(default_C.constraints.C - (600 + np.hypot(200, 640)) / 2) <= 1e-9
    assert abs(robot.reach - (600 + np.hypot(200, 640))) <= 1e-9


def test_urdf_path_is_relative_to_the_cell_file(tmp_path):
    from weldgen.cell import load_cell

    (tmp_path / "robots").mkdir()
    shutil.copy(URDF_DIR / "kuka_kr16_2.urdf", tmp_path / "robots" / "arm.urdf")
    cell_file = tmp_path / "cell.toml"
    cell_file.write_text(cell_with('urdf = { file = "robots/arm.urdf" }'))
    assert load_cell(cell_file).robot.joint_names[0] == "joint_a1"


# ------------------------------------------------------------------- URDF refusals


def _urdf_error(tmp_path: Path, text: str | None, extra: str = "") -> CellError:
    if text is not None:
        (tmp_path / "arm.urdf").write_text(text)
    with pytest.raises(CellError) as err:
        load_urdf("arm.urdf", extra, base_dir=tmp_path)
    return err.value


def _fanuc() -> str:
    return (URDF_DIR / "fanuc_m10ia.urdf").read_text()


def test_urdf_missing_file(tmp_path):
    err = _urdf_error(tmp_path, None)
    assert err.code == "urdf-unreadable" and err.key == "robot.urdf.file"
    assert "arm.urdf" in str(err)


def test_urdf_not_xml_and_xacro(tmp_path):
    assert _urdf_error(tmp_path, "<robot><link name='a'></robot>").code == "urdf-syntax"
    xacro = '<robot xmlns:xacro="http://ros.org/wiki/xacro"><xacro:macro name="m"/></robot>'
    err = _urdf_error(tmp_path, xacro)
    assert err.code == "urdf-invalid" and "xacro" in str(err)
    entity = '<!DOCTYPE r [<!ENTITY a "aaaa">]><robot>&a;</robot>'
    assert _urdf_error(tmp_path, entity).code == "urdf-invalid"
    bad = _fanuc().replace('xyz="0.640 0 0"', 'xyz="0.640 zero 0"')
    err = _urdf_error(tmp_path, bad)
    assert err.code == "urdf-invalid" and "joint_5 origin xyz" in str(err)


def test_urdf_link_not_found(tmp_path):
    err = _urdf_error(tmp_path, _fanuc(), ', tip = "tool_0"')
    assert err.code == "urdf-no-link" and err.key == "robot.urdf.tip"
    assert "did you mean `tool0`?" in str(err)


def test_urdf_not_a_chain(tmp_path):
    err = _urdf_error(tmp_path, _fanuc(), ', base = "link_3", tip = "link_1"')
    assert err.code == "urdf-not-chain" and err.key == "robot.urdf.tip"
    err = _urdf_error(tmp_path, _fanuc(), ', base = "base", tip = "tool0"')
    assert err.code == "urdf-not-chain"


def test_urdf_wrong_joint_count(tmp_path):
    err = _urdf_error(tmp_path, _fanuc(), ', tip = "link_5"')
    assert err.code == "urdf-joint-count"
    assert "has 5 moving joint(s) (joint_1, joint_2, joint_3, joint_4, joint_5)" in str(err)


def test_urdf_prismatic_joint(tmp_path):
    text = _fanuc().replace('<joint name="joint_4" type="revolute">',
                            '<joint name="joint_4" type="prismatic">')  # fmt: skip
    err = _urdf_error(tmp_path, text)
    assert err.code == "urdf-joint-type" and "joint_4 is prismatic" in str(err)


def test_urdf_not_in_class(tmp_path):
    text = _fanuc().replace('<origin xyz="0.640 0 0" rpy="0 0 0"/>',
                            '<origin xyz="0.640 0 0.0123" rpy="0 0 0"/>')  # fmt: skip
    err = _urdf_error(tmp_path, text)
    assert err.code == "arm-not-in-class" and err.key == "robot.urdf"
    assert "the axes of joints 4, 5 and 6 do not meet: closest distance 12.3 mm" in str(err)


def test_urdf_base_not_along_joint_1(tmp_path):
    tilted = _fanuc().replace(
        '<link name="base_link"/>',
        '<link name="stand"/>\n  <link name="base_link"/>\n'
        '  <joint name="stand-base_link" type="fixed"><parent link="stand"/>'
        '<child link="base_link"/><origin xyz="0 0 0" rpy="0.0523598775598 0 0"/></joint>',
    )
    err = _urdf_error(tmp_path, tilted, ', base = "stand"')
    assert err.code == "arm-not-in-class"
    assert "the base z axis is not along joint 1's axis: 3 deg" in str(err)
    moved = tilted.replace('<origin xyz="0 0 0" rpy="0.0523598775598 0 0"/>',
                           '<origin xyz="0.02 0 0" rpy="0 0 0"/>')  # fmt: skip
    err = _urdf_error(tmp_path, moved, ', base = "stand"')
    assert "the base origin is not on joint 1's axis: 20 mm" in str(err)


# -------------------------------------------------------------------- weldgen models


def test_models_command_lists_the_catalogue(capsys):
    assert main(["models"]) == 0
    out = capsys.readouterr().out
    for name, model in CATALOGUE.items():
        assert name in out and model.maker in out
    assert "1503.3" in out  # the IRB 2600's reach L2 + L3, mm


def test_models_command_json(capsys):
    assert main(["models", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == list(CATALOGUE)
    by_name = {r["name"]: r for r in rows}
    kuka = by_name["kuka_kr16_2"]
    assert kuka["maker"] == "KUKA" and kuka["source"] == CATALOGUE["kuka_kr16_2"].source
    assert [kuka[k] for k in ("a1", "a2", "b", "c1", "c2", "c3", "c4")] == pytest.approx(
        [260, 35, 0, 675, 680, 670, 158], abs=1e-9
    )
    assert kuka["reach"] == pytest.approx(680 + np.hypot(35, 670), abs=1e-9)
    assert by_name["wv15"]["reach"] == 2000.0
