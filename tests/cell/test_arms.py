"""``[robot] dh`` + ``joint_sign`` for any arm of the OPW class: random arms of the class
load (their OPW chain is the arm, by the test's own DH product), arms outside it are
refused with ``arm-not-in-class`` naming the property and the amount; the other robot
keys (limits, speeds, C, the exclusive arm keys)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.dh_reference import chain
from weldgen.cell import loads_cell
from weldgen.errors import CellError

H, PI = 90.0, 180.0

CELL = """
[part]
surface = "r - 100"
[seam]
r = "100"
alpha = "lam/100"
z = "lam"
lam = [0, 600]
"""


def toml_rows(rows_deg: np.ndarray) -> str:
    return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in rows_deg) + "]"


def load(robot: str, constraints: str = ""):
    return loads_cell(f"[robot]\n{robot}\n[constraints]\n{constraints}\n{CELL}")


def load_dh(rows_deg: np.ndarray, signs=None, extra: str = ""):
    text = f"dh = {toml_rows(rows_deg)}"
    if signs is not None:
        text += f"\njoint_sign = [{', '.join(str(int(s)) for s in signs)}]"
    return load(text + "\n" + extra)


def refusal(rows_deg, signs=None) -> CellError:
    with pytest.raises(CellError) as err:
        load_dh(rows_deg, signs)
    assert err.value.code == "arm-not-in-class" and err.value.key == "robot.dh"
    return err.value


def random_class_arm(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Random DH rows (deg, mm) of the class in any of its DH spellings, random signs:
    alphas of either sign, a shoulder offset, lateral offsets, an elbow offset, a forearm
    of either sign, a flange distance, random theta offsets."""
    pm = rng.choice([-1.0, 1.0], 6)
    alpha = [pm[0] * H, (PI if pm[1] < 0 else 0.0), pm[2] * H, pm[3] * H, pm[4] * H,
             (PI if pm[5] < 0 else 0.0)]  # fmt: skip
    a = [rng.uniform(-300, 300), rng.choice([-1, 1]) * rng.uniform(200, 900),
         rng.uniform(-300, 300), 0.0, 0.0, 0.0]  # fmt: skip
    d = [rng.uniform(-200, 800), rng.uniform(-200, 200), rng.uniform(-200, 200),
         rng.choice([-1, 1]) * rng.uniform(100, 900), 0.0, rng.uniform(-50, 300)]  # fmt: skip
    off = rng.uniform(-180, 180, 6)
    return np.column_stack([alpha, a, d, off]), rng.choice([-1, 1], 6)


def radians(rows_deg: np.ndarray) -> np.ndarray:
    out = np.array(rows_deg, dtype=float)
    out[:, [0, 3]] = np.radians(out[:, [0, 3]])
    return out


def opw_chain(P) -> np.ndarray:
    """The OPW generic rows (catalogue section 0), written here."""
    a1, a2, b, c1, c2, c3, c4 = P.lengths
    h = np.pi / 2
    return np.array([[-h, a1, c1, 0], [0, c2, b, -h], [-h, -a2, 0, -h], [h, 0, c3, 0],
                     [-h, 0, 0, 0], [0, 0, c4, np.pi]])  # fmt: skip


def test_random_arms_of_the_class_load():
    rng = np.random.default_rng(515)
    for _ in range(40):
        rows_deg, signs = random_class_arm(rng)
        cell = load_dh(rows_deg, signs)
        robot = cell.robot
        assert robot.model is None and not robot.is_wv15
        assert tuple(robot.joint_sign) == tuple(signs)
        np.testing.assert_allclose(robot.dh, radians(rows_deg), atol=1e-12)
        P = robot.opw
        # the OPW chain at q_opw = sign q - offset is the arm at q
        q = rng.uniform(-np.pi, np.pi, (10, 6))
        want = chain(signs * q, radians(rows_deg))
        got = chain(np.asarray(P.signs) * q - np.asarray(P.offsets), opw_chain(P))
        np.testing.assert_allclose(got[..., :3, 3], want[..., :3, 3], atol=1e-9)
        np.testing.assert_allclose(got[..., :3, :3], want[..., :3, :3], atol=1e-12)
        # L2: the distance between the axes of joints 2 and 3; L3: wrist centre to joint 3
        F = [np.eye(4)]
        for i, row in enumerate(radians(rows_deg)):
            F.append(F[-1] @ chain(signs[i : i + 1] * q[0, i : i + 1], row[None]))
        W = F[4][:3, 3]
        L3 = np.linalg.norm(np.cross(W - F[2][:3, 3], F[2][:3, 2]))
        L2 = np.linalg.norm(np.cross(F[2][:3, 3] - F[1][:3, 3], F[1][:3, 2]))
        assert abs(P.L3 - L3) <= 1e-9 and abs(P.L2 - L2) <= 1e-9
        assert abs(robot.reach - (L2 + L3)) <= 1e-9
        assert abs(cell.constraints.C - (L2 + L3) / 2) <= 1e-9


def _kuka() -> tuple[np.ndarray, np.ndarray]:
    rows = np.array([[-90, 260, 675, 0], [0, 680, 0, 0], [-90, -35, 0, -90], [90, 0, 670, 0],
                     [-90, 0, 0, 0], [0, 0, 158, 180]], dtype=float)  # fmt: skip
    return rows, np.array([-1, 1, 1, -1, 1, -1])


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ((3, 1, 12.3), "the axes of joints 4, 5 and 6 do not meet: closest distance 12.3 mm"),
        ((4, 2, 7.5), "the axes of joints 4, 5 and 6 do not meet: closest distance 7.5 mm"),
        ((1, 0, 5.0), "joint 2 is not parallel to joint 3: 5 deg"),
        ((0, 0, -80.0), "joint 1 is not perpendicular to joint 2: 10 deg"),
        ((2, 0, -87.0), "joint 3 is not perpendicular to joint 4: 3 deg"),
    ],
)
def test_out_of_class_arms_refused(edit, message):
    rows, signs = _kuka()
    i, j, value = edit
    rows[i, j] = value
    err = refusal(rows, signs)
    assert message in str(err), str(err)
    assert "[robot] dh: the arm is not in the ortho-parallel spherical-wrist class" in str(err)


def test_random_out_of_class_arms_refused():
    """Random class arms broken in one property by a random amount: the message names the
    property and the amount (to its printed digits)."""
    rng = np.random.default_rng(516)
    for _ in range(15):
        rows, signs = random_class_arm(rng)
        gap = rng.uniform(1, 50)
        broken = rows.copy()
        broken[3, 1] = gap  # a4: joint 4's axis misses joint 5's by |a4|
        err = refusal(broken, signs)
        assert f"closest distance {gap:.4g} mm" in str(err), str(err)
        tilt = rng.uniform(0.5, 20)
        broken = rows.copy()
        broken[1, 0] += tilt  # alpha2: joint 3 tilted from joint 2
        assert f"joint 2 is not parallel to joint 3: {tilt:.3g} deg" in str(refusal(broken, signs))


@pytest.mark.parametrize("n", [5, 7])
def test_wrong_row_count_refused(n):
    rows, _ = _kuka()
    rows = rows[:5] if n == 5 else np.vstack([rows, [[0, 0, 10, 0]]])
    err = refusal(rows)
    assert f"the class needs 6 revolute joints, the DH table has {n}" in str(err)


def test_joint_sign_checked():
    rows, _ = _kuka()
    with pytest.raises(CellError) as err:
        load_dh(rows, [1, 1, 0, 1, 1, 1])
    assert err.value.code == "bad-joint-sign" and err.value.key == "robot.joint_sign[2]"
    with pytest.raises(CellError) as err:
        load('model = "kuka_kr16_2"\njoint_sign = [1, 1, 1, 1, 1, 1]')
    assert err.value.code == "joint-sign-without-dh"


def test_dh_arm_defaults_and_overrides():
    rows, signs = _kuka()
    robot = load_dh(rows, signs).robot
    np.testing.assert_allclose(robot.joint_limits, [[-np.pi, np.pi]] * 6)
    np.testing.assert_allclose(robot.joint_speed, [np.pi] * 6)  # 180 deg/s
    assert robot.joint_names == tuple(f"q{i}" for i in range(1, 7))
    cell = load_dh(rows, signs, "joint_speed_deg_s = [90, 90, 90, 360, 360, 720]")
    np.testing.assert_allclose(np.degrees(cell.robot.joint_speed), [90, 90, 90, 360, 360, 720])
    assert load("", "C = 1234.5").constraints.C == 1234.5
    doc = load_dh(rows, signs).to_json_dict(version="0", backend="numpy")
    assert doc["robot"]["model"] is None
    assert doc["robot"]["joint_sign"] == [-1, 1, 1, -1, 1, -1]
    assert doc["constraints"]["C"] == pytest.approx((680 + np.hypot(35, 670)) / 2, abs=1e-9)


@pytest.mark.parametrize(
    ("keys", "bad"),
    [('model = "wv15"\nurdf = { file = "a.urdf" }', "robot.urdf"),
     ('dh = [[0, 0, 0, 0]]\nurdf = { file = "a.urdf" }', "robot.urdf")],
)  # fmt: skip
def test_one_arm_source_only(keys, bad):
    with pytest.raises(CellError) as err:
        load(keys)
    assert err.value.code == "arm-given-twice" and err.value.key == bad
    first = keys.split(" ", 1)[0]
    assert f"by robot.{first} and by robot.urdf" in str(err.value)


def test_wv15_rows_with_a_flipped_sign_are_not_the_wv15():
    rows = np.array([[90, 0, 1000, 0], [0, 1000, 0, 0], [-90, 0, 0, 0], [90, 0, 1000, 0],
                     [-90, 0, 0, 0], [0, 0, 0, 0]], dtype=float)  # fmt: skip
    assert load_dh(rows).robot.is_wv15
    assert not load_dh(rows, [1, 1, 1, 1, -1, 1]).robot.is_wv15
