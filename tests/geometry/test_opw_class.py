"""The OPW class check (weldgen.geometry.opw_class) judged by the test's own kinematics.

The catalogue arms (tests/support/arm_catalogue.toml) are accepted with their listed OPW
parameters, offsets and signs; random arms of the class, given as DH rows or as joint
axes, give parameters whose OPW chain is the arm (the test's own DH product and screw
product); every out-of-class property is refused with its name and amount.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.arm_catalogue import ARMS as CATALOGUE
from tests.support.arm_catalogue import VARIANTS, robot_wrist
from weldgen.geometry.opw_class import (
    NotInClassError,
    OPWParameters,
    opw_dh_rows,
    opw_from_axes,
    opw_from_dh,
)

H, PI = np.pi / 2, np.pi


def dh_link(theta: np.ndarray, alpha: float, a: float, d: float) -> np.ndarray:
    """``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` as a product of elementary matrices, (..., 4, 4)."""
    theta = np.asarray(theta, dtype=float)
    Rz = np.zeros((*theta.shape, 4, 4))
    Rz[..., 0, 0], Rz[..., 0, 1] = np.cos(theta), -np.sin(theta)
    Rz[..., 1, 0], Rz[..., 1, 1] = np.sin(theta), np.cos(theta)
    Rz[..., 2, 2] = Rz[..., 3, 3] = 1.0
    Tz, Tx, Rx = np.eye(4), np.eye(4), np.eye(4)
    Tz[2, 3], Tx[0, 3] = d, a
    Rx[1:3, 1:3] = [[np.cos(alpha), -np.sin(alpha)], [np.sin(alpha), np.cos(alpha)]]
    return Rz @ Tz @ Tx @ Rx


def frames(rows: np.ndarray, signs, q) -> list[np.ndarray]:
    """DH frames 0..6 of the chain at robot joint values ``q`` (6,)."""
    out = [np.eye(4)]
    for i, (alpha, a, d, off) in enumerate(np.asarray(rows, float)):
        out.append(out[-1] @ dh_link(signs[i] * q[i] + off, alpha, a, d))
    return out


def fk(rows, signs, q) -> np.ndarray:
    return frames(rows, signs, q)[-1]


def catalogue_rows(p, offsets_deg) -> np.ndarray:
    """Section 0 of the catalogue: the generic rows, ``theta_off = theta0 - offsets``."""
    a1, a2, b, c1, c2, c3, c4 = p
    t = np.array([0, -H, -H, 0, 0, PI]) - np.radians(offsets_deg)
    return np.array(
        [[-H, a1, c1, t[0]], [0, c2, b, t[1]], [-H, -a2, 0, t[2]], [H, 0, c3, t[3]],
         [-H, 0, 0, t[4]], [0, 0, c4, t[5]]]
    )  # fmt: skip


def wrap(x):
    return -((-np.asarray(x) + np.pi) % (2 * np.pi) - np.pi)


def random_class_arm(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Random DH rows of the class in any of its DH spellings, random signs and offsets."""
    pm = rng.choice([-1.0, 1.0], 6)
    alpha = [pm[0] * H, (PI if pm[1] < 0 else 0.0), pm[2] * H, pm[3] * H, pm[4] * H,
             (PI if pm[5] < 0 else 0.0)]  # fmt: skip
    a = [rng.uniform(-300, 300), rng.choice([-1, 1]) * rng.uniform(200, 900),
         rng.uniform(-300, 300), 0.0, 0.0, 0.0]  # fmt: skip
    d = [rng.uniform(-200, 800), rng.uniform(-200, 200), rng.uniform(-200, 200),
         rng.choice([-1, 1]) * rng.uniform(100, 900), 0.0, rng.uniform(-50, 300)]  # fmt: skip
    off = rng.uniform(-np.pi, np.pi, 6)
    return np.column_stack([alpha, a, d, off]), rng.choice([-1, 1], 6)


def assert_opw_is_the_arm(P: OPWParameters, rows, signs, rng, n: int = 20) -> None:
    """The OPW chain of ``P`` at ``to_opw(q)`` equals the arm at ``q`` (random q)."""
    rows_opw = opw_dh_rows(P)
    for q in rng.uniform(-np.pi, np.pi, (n, 6)):
        want = fk(rows, signs, q)
        got = fk(rows_opw, np.ones(6), P.to_opw(q))
        assert np.abs(got[:3, 3] - want[:3, 3]).max() <= 1e-9
        assert np.abs(got[:3, :3] - want[:3, :3]).max() <= 1e-12
        np.testing.assert_allclose(P.to_robot(P.to_opw(q)), q, atol=1e-12)


# ---------------------------------------------------------------- the catalogue


@pytest.mark.parametrize("name", list(CATALOGUE))
def test_catalogue_arm_accepted_with_its_parameters(name):
    rows, signs, params, offsets_deg, opw_signs, _ = CATALOGUE[name]
    offsets_deg, opw_signs = robot_wrist(offsets_deg, opw_signs)
    P = opw_from_dh(rows, signs)
    np.testing.assert_allclose(P.lengths, params, atol=1e-9)
    assert np.abs(wrap(np.array(P.offsets) - np.radians(offsets_deg))).max() <= 1e-12
    assert P.signs == tuple(opw_signs)
    assert abs(P.L2 - params[4]) <= 1e-9
    assert abs(P.L3 - np.hypot(params[1], params[5])) <= 1e-9
    assert abs(P.C - (params[4] + np.hypot(params[1], params[5])) / 2) <= 1e-9


@pytest.mark.parametrize("name", list(VARIANTS))
def test_catalogue_variant_accepted_with_its_parameters(name):
    params, offsets_deg, signs = VARIANTS[name]
    rows = catalogue_rows(params, offsets_deg)
    P = opw_from_dh(rows, signs)
    offsets_deg, signs = robot_wrist(offsets_deg, signs)
    np.testing.assert_allclose(P.lengths, params, atol=1e-9)
    assert np.abs(wrap(np.array(P.offsets) - np.radians(offsets_deg))).max() <= 1e-12
    assert P.signs == tuple(signs)


def test_opw_rows_are_the_catalogue_rows():
    p = (150.0, -115.0, 30.0, 445.0, 700.0, 795.0, 85.0)
    np.testing.assert_allclose(opw_dh_rows(p), catalogue_rows(p, (0,) * 6), atol=1e-15)


def test_wv15_accepted():
    rows = [[H, 0, 1000, 0], [0, 1000, 0, 0], [-H, 0, 0, 0], [H, 0, 1000, 0], [-H, 0, 0, 0],
            [0, 0, 0, 0]]  # fmt: skip
    P = opw_from_dh(rows)
    np.testing.assert_allclose(P.lengths, (0, 0, 0, 1000, 1000, 1000, 0), atol=1e-9)
    assert P.signs == (1, -1, -1, 1, 1, 1)
    want = np.radians([0, -90, 90, 180, 0, 180])
    assert np.abs(wrap(np.array(P.offsets) - want)).max() <= 1e-12
    assert abs(P.C - 1000.0) <= 1e-9


# ------------------------------------------------------------- random arms of the class


def test_random_dh_arms_accepted():
    rng = np.random.default_rng(2027)
    for _ in range(80):
        rows, signs = random_class_arm(rng)
        P = opw_from_dh(rows, signs)
        assert P.c2 > 0 and P.c3 >= 0 and P.a1 >= 0
        assert_opw_is_the_arm(P, rows, signs, rng, n=5)


def _axes_of(rows, signs):
    """The test's own joint axes and flange at q = 0, directions signed (URDF-like)."""
    F = frames(rows, np.ones(6), np.zeros(6))
    return ([T[:3, 3] for T in F[:6]], [s * T[:3, 2] for s, T in zip(signs, F[:6], strict=True)],
            F[6])  # fmt: skip


def test_random_axes_arms_accepted():
    """The same arms given as signed axes lines + flange: the same chain, L2, L3 and C."""
    rng = np.random.default_rng(2028)
    for _ in range(60):
        rows, signs = random_class_arm(rng)
        pts, dirs, F = _axes_of(rows, signs)
        shift = rng.uniform(-500, 500, (6, 1))  # any point on each axis will do
        pts = [p + k * u for p, k, u in zip(pts, shift[:, 0], dirs, strict=True)]
        P = opw_from_axes(pts, dirs, F)
        ref = opw_from_dh(rows, signs)
        assert_opw_is_the_arm(P, rows, signs, rng, n=5)
        np.testing.assert_allclose(P.lengths, ref.lengths, atol=1e-9)
        assert abs(P.C - ref.C) <= 1e-9


def test_axes_with_signs_equal_signed_axes():
    rng = np.random.default_rng(2029)
    rows, signs = random_class_arm(rng)
    pts, dirs, F = _axes_of(rows, signs)
    unsigned = [s * u for s, u in zip(signs, dirs, strict=True)]
    P = opw_from_axes(pts, unsigned, F, signs=signs)
    assert_opw_is_the_arm(P, rows, signs, rng)


# ----------------------------------------------------------------- refusals


NOT_MEET = "the axes of joints 4, 5 and 6 do not meet"
PERP = "joint %d is not perpendicular to joint %d"


def _base_rows() -> np.ndarray:
    return np.array(CATALOGUE["ABB IRB 2600-12/1.65"][0], float)


@pytest.mark.parametrize(
    ("edit", "prop", "message"),
    [
        ((4, 2, 12.3), "wrist_meets", f"{NOT_MEET}: closest distance 12.3 mm"),
        ((3, 1, 7.5), "wrist_meets", f"{NOT_MEET}: closest distance 7.5 mm"),
        ((1, 0, np.radians(4.2)), "j2_par_j3", "joint 2 is not parallel to joint 3: 4.2 deg"),
        ((0, 0, -H + np.radians(10)), "j1_perp_j2", f"{PERP % (1, 2)}: 10 deg"),
        ((2, 0, -H + np.radians(3)), "j3_perp_j4", f"{PERP % (3, 4)}: 3 deg"),
        ((3, 0, H - np.radians(2)), "j4_perp_j5", f"{PERP % (4, 5)}: 2 deg"),
        ((4, 0, -H + np.radians(2)), "j5_perp_j6", f"{PERP % (5, 6)}: 2 deg"),
        ((1, 1, 0.0), "j2_j3_distinct", "joints 2 and 3 are on one line: their axes are 0 mm"),
        ((5, 1, 5.0), "flange_on_j6", "the flange origin is not on joint 6's axis: 5 mm"),
        ((5, 0, np.radians(1)), "flange_z_along_j6",
         "flange z axis is not along joint 6's axis: 1 deg"),
    ],
)  # fmt: skip
def test_out_of_class_refused(edit, prop, message):
    rows = _base_rows()
    i, j, value = edit
    rows[i, j] = value
    with pytest.raises(NotInClassError) as err:
        opw_from_dh(rows)
    assert err.value.prop == prop
    assert message in str(err.value)


def test_zero_forearm_refused():
    p = (150.0, 0.0, 0.0, 450.0, 600.0, 0.0, 100.0)
    with pytest.raises(NotInClassError) as err:
        opw_from_dh(catalogue_rows(p, (0,) * 6))
    assert err.value.prop in ("forearm_length", "wrist_meets")


@pytest.mark.parametrize("n", [5, 7])
def test_wrong_joint_count_refused(n):
    rows = _base_rows()
    rows = rows[:5] if n == 5 else np.vstack([rows, [[0, 0, 10, 0]]])
    with pytest.raises(NotInClassError, match=f"needs 6 revolute joints, the DH table has {n}"):
        opw_from_dh(rows)


def test_base_refusals_from_axes():
    rows, signs = CATALOGUE["KUKA KR 16-2"][:2]
    pts, dirs, F = _axes_of(np.array(rows, float), signs)
    c, s = np.cos(np.radians(3)), np.sin(np.radians(3))
    tilt = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    with pytest.raises(NotInClassError, match="base z axis is not along joint 1's axis: 3 deg"):
        opw_from_axes(
            [tilt @ p for p in pts],
            [tilt @ u for u in dirs],
            np.block([[tilt @ F[:3, :3], (tilt @ F[:3, 3])[:, None]], [F[3:]]]),
        )
    moved = [p + np.array([0, 12.5, 0]) for p in pts]
    F2 = F.copy()
    F2[:3, 3] += [0, 12.5, 0]
    with pytest.raises(NotInClassError) as err:
        opw_from_axes(moved, dirs, F2)
    assert err.value.prop == "base_on_j1" and abs(err.value.amount - 12.5) <= 1e-9
    assert "the base origin is not on joint 1's axis: 12.5 mm" in str(err.value)


def test_bad_signs_rejected():
    with pytest.raises(ValueError, match="joint signs"):
        opw_from_dh(_base_rows(), [1, 1, 0, 1, 1, 1])
