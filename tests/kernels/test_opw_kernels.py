"""The generated OPW-class kernels (wg_opw) against independent kinematics, on both backends.

The reference chains are tests/support's: the catalogue arms' own DH rows and joint signs
(tests/support/arm_catalogue.py) and, for random arms, the OPW rows of docs/opw.md typed
here, run through tests/support/dh_reference.chain. The kernels take the robot's joint
values and the joint map ``q = sign (q_opw + offset)``.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from tests.support.arm_catalogue import ARMS, VARIANTS
from tests.support.dh_reference import WV15_DH, chain, random_rotation, wrap

EPS = (1e-9, 1e-12)
OUT_OF_REACH, SHOULDER, WRIST, FOLDED = 1, 2, 4, 8
UNREACHED = OUT_OF_REACH | FOLDED
BRANCHES = [(s1, s3, s5) for s1 in (1, -1) for s3 in (1, -1) for s5 in (1, -1)]
H = np.pi / 2
WV15_OPW = np.array([0.0, 0.0, 0.0, 1000.0, 1000.0, 1000.0, 0.0])
WV15_MAP = np.array([1, -1, -1, 1, 1, 1, 0.0, -H, H, np.pi, 0.0, np.pi])


def opw_dh(prm: np.ndarray, jmap: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Robot DH rows and joint signs of the OPW chain: ``theta_i = sign_i q_i +
    (theta0_i - offset_i)`` (docs/opw.md, catalogue section 0)."""
    a1, a2, b, c1, c2, c3, c4 = prm
    rows = np.array([[-H, a1, c1, 0], [0, c2, b, -H], [-H, -a2, 0, -H], [H, 0, c3, 0],
                     [-H, 0, 0, 0], [0, 0, c4, np.pi]])  # fmt: skip
    rows[:, 3] -= jmap[6:]
    return rows, np.asarray(jmap[:6], float)


def fk_ref(q: np.ndarray, rows: np.ndarray, signs: np.ndarray) -> np.ndarray:
    return chain(np.asarray(q) * signs, rows)


def random_arm(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    prm = np.array([rng.uniform(0, 400), rng.uniform(-250, 250), rng.uniform(-250, 250),
                    rng.uniform(300, 900), rng.uniform(400, 1200), rng.uniform(400, 1200),
                    rng.uniform(0, 200)])  # fmt: skip
    jmap = np.concatenate([rng.choice([-1.0, 1.0], 6), rng.uniform(-2 * np.pi, 2 * np.pi, 6)])
    return prm, jmap


def catalogue_arms() -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """(name, OPW parameters, joint map, DH rows, DH joint signs): the six arms with their
    own DH chains, the six variants and the WV15 with the OPW chain."""
    out = []
    for name, (dh, signs, prm, offs, osigns, _) in ARMS.items():
        jmap = np.concatenate([np.asarray(osigns, float), np.radians(offs)])
        out.append((name, np.asarray(prm, float), jmap, dh, np.asarray(signs, float)))
    for name, (prm, offs, osigns) in VARIANTS.items():
        jmap = np.concatenate([np.asarray(osigns, float), np.radians(offs)])
        out.append((name, np.asarray(prm, float), jmap, *opw_dh(np.asarray(prm, float), jmap)))
    out.append(("WV15", WV15_OPW, WV15_MAP, WV15_DH, np.ones(6)))
    return out


def _round_trip(kernels, prm, jmap, rows, signs, q0, *, recovered_tol=1e-6):
    T = fk_ref(q0, rows, signs)
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    assert np.isfinite(q).all()
    assert (q <= np.pi).all() and (q > -np.pi).all()  # wrapped to (-pi, pi]
    valid = (status & UNREACHED) == 0
    assert valid.any(axis=1).all()
    back = fk_ref(q, rows, signs)
    dpos = np.abs(back[..., :3, 3] - T[:, None, :3, 3]).max(axis=-1)
    drot = np.abs(back[..., :3, :3] - T[:, None, :3, :3]).max(axis=(-1, -2))
    assert dpos[valid].max() <= 1e-9  # mm
    assert drot[valid].max() <= 1e-12
    regular = (status == 0).all(axis=1)
    dq = np.abs(wrap(q - q0[:, None, :])).max(axis=-1)
    assert np.where(valid, dq, np.inf).min(axis=1)[regular].max() <= recovered_tol
    return T, q, status


@pytest.mark.parametrize("arm", catalogue_arms(), ids=lambda a: a[0])
def test_catalogue_arm_fk_and_round_trip(kernels, arm):
    name, prm, jmap, rows, signs = arm
    q0 = np.random.default_rng(zlib.crc32(name.encode())).uniform(-np.pi, np.pi, (300, 6))
    (T,) = kernels.opw_fk(q0, prm, jmap)
    np.testing.assert_allclose(T, fk_ref(q0, rows, signs), rtol=0, atol=1e-9)
    _round_trip(kernels, prm, jmap, rows, signs, q0, recovered_tol=1e-7)


@pytest.mark.parametrize("name", list(ARMS))
def test_catalogue_reference_poses(kernels, name):
    """The catalogue's own tool0 poses (ROS-I URDF), position to 1e-3 mm."""
    _, _, prm, offs, osigns, fk = ARMS[name]
    jmap = np.concatenate([np.asarray(osigns, float), np.radians(offs)])
    for q, pos, quat in fk:
        (T,) = kernels.opw_fk(q, np.asarray(prm, float), jmap)
        np.testing.assert_allclose(T[:3, 3], pos, atol=1e-3)
        w, x, y, z = quat
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x),
                       1 - 2 * (x * x + y * y)]])  # fmt: skip
        np.testing.assert_allclose(T[:3, :3], R, atol=1e-5)


def test_random_arms_round_trip(kernels):
    rng = np.random.default_rng(20261222)
    for _ in range(40):
        prm, jmap = random_arm(rng)
        q0 = rng.uniform(-np.pi, np.pi, (100, 6))
        _round_trip(kernels, prm, jmap, *opw_dh(prm, jmap), q0)


def test_branch_signs_are_as_labelled(kernels):
    """Shoulder sign(X), elbow sign(sin(q3 + psi3)), wrist sign(sin q5), OPW values."""
    rng = np.random.default_rng(5)
    prm, jmap = random_arm(rng)
    rows, signs = opw_dh(prm, jmap)
    T = fk_ref(rng.uniform(-np.pi, np.pi, (300, 6)), rows, signs)
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    ok = (status == 0).all(axis=1)
    q_opw = jmap[:6] * q - jmap[6:]
    W = T[:, :3, 3] - prm[6] * T[:, :3, 2]
    psi3 = np.arctan2(prm[1], prm[5])
    for b, (s1, s3, s5) in enumerate(BRANCHES):
        X = np.cos(q_opw[:, b, 0]) * W[:, 0] + np.sin(q_opw[:, b, 0]) * W[:, 1]
        assert (np.sign(X[ok]) == s1).all()
        assert (np.sign(np.sin(q_opw[ok, b, 2] + psi3)) == s3).all()
        assert (np.sign(np.sin(q_opw[ok, b, 4])) == s5).all()


def test_c_and_numpy_backends_agree():
    from weldgen.kernels import library

    c, n = library("c"), library("numpy")
    rng = np.random.default_rng(11)
    prm, jmap = random_arm(rng)
    q0 = rng.uniform(-np.pi, np.pi, (400, 6))
    T_c, T_n = c.opw_fk(q0, prm, jmap)[0], n.opw_fk(q0, prm, jmap)[0]
    np.testing.assert_allclose(T_c, T_n, rtol=0, atol=1e-9)
    qc, sc = c.opw_ik(T_c, prm, jmap, *EPS)
    qn, sn = n.opw_ik(T_c, prm, jmap, *EPS)
    assert (sc == sn).all()
    assert np.abs(wrap(qc - qn)).max() <= 1e-12
    for a, b in zip(
        c.opw_measures(T_c[:, :3, 3], T_c[:, :3, 2], prm, 1e-9),
        n.opw_measures(T_c[:, :3, 3], T_c[:, :3, 2], prm, 1e-9),
        strict=True,
    ):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    R, o, u, d = random_rotation(rng), rng.uniform(-500, 500, 3), np.array([1.0, 0, 0]), q0[:, 0]
    args = (T_c, d, R, o, u, prm, jmap, *EPS)
    for a, b in zip(c.opw_ik_on_track(*args), n.opw_ik_on_track(*args), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def _axis_distance(W: np.ndarray, T: np.ndarray) -> np.ndarray:
    v = W - T[..., :3, 3]
    along = np.einsum("...i,...i->...", v, T[..., :3, 2])
    return np.sqrt(np.maximum(np.einsum("...i,...i->...", v, v) - along**2, 0))


def test_measures_are_distances_to_the_axes(kernels):
    rng = np.random.default_rng(13)
    prm, jmap = random_arm(rng)
    rows, signs = opw_dh(prm, jmap)
    T = fk_ref(rng.uniform(-np.pi, np.pi, (300, 6)), rows, signs)
    Hm, rho, cos5 = kernels.opw_measures(T[:, :3, 3], T[:, :3, 2], prm, 1e-9)
    W = T[:, :3, 3] - prm[6] * T[:, :3, 2]
    np.testing.assert_allclose(rho, np.hypot(W[:, 0], W[:, 1]), rtol=1e-12)
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    valid = (status & UNREACHED) == 0
    for b, (s1, s3, s5) in enumerate(BRANCHES):
        # joint 2's axis: the z axis of DH frame 1 at the branch's own joint 1
        frame1 = chain(q[:, b, :1] * signs[:1], rows[:1])
        dist = _axis_distance(W, frame1)
        k = 0 if s1 > 0 else 1
        np.testing.assert_allclose(Hm[valid[:, b], k], dist[valid[:, b]], atol=1e-9)
        if s5 > 0:
            pair = 2 * k + (0 if s3 > 0 else 1)
            q5 = jmap[4] * q[:, b, 4] - jmap[10]
            ok = valid[:, b]
            np.testing.assert_allclose(cos5[ok, pair], np.cos(q5[ok]), atol=1e-11)
    H_on, rho_on = kernels.opw_ik_on_track(
        T, np.zeros(len(T)), np.eye(3), np.zeros(3), np.array([1.0, 0, 0]), prm, jmap, *EPS
    )[2:]
    np.testing.assert_allclose(H_on, Hm[:, 0], rtol=1e-12)
    np.testing.assert_allclose(rho_on, rho, rtol=1e-12)


def test_ik_on_track_is_the_ik_of_the_base_pose(kernels):
    rng = np.random.default_rng(17)
    prm, jmap = random_arm(rng)
    rows, signs = opw_dh(prm, jmap)
    q0 = rng.uniform(-np.pi, np.pi, (300, 6))
    B_T_6 = fk_ref(q0, rows, signs)
    R, o = random_rotation(rng), rng.uniform(-500, 500, 3)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    d = rng.uniform(-800, 800, len(q0))
    O_T_B = np.broadcast_to(np.eye(4), (len(q0), 4, 4)).copy()
    O_T_B[:, :3, :3], O_T_B[:, :3, 3] = R, o + u * d[:, None]
    q2, st2, _, _ = kernels.opw_ik_on_track(O_T_B @ B_T_6, d, R, o, u, prm, jmap, *EPS)
    _, st = kernels.opw_ik(B_T_6, prm, jmap, *EPS)
    assert np.array_equal(st2 & UNREACHED, st[:, :2] & UNREACHED)
    ok = (st2 & UNREACHED) == 0
    back = fk_ref(q2, rows, signs)
    assert np.abs(back - B_T_6[:, None])[ok].max() <= 1e-9


def _singular_arm() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    prm = np.array([150.0, -115.0, 60.0, 445.0, 700.0, 795.0, 85.0])
    jmap = np.array([1, -1, 1, -1, 1, -1, 0.3, -H, 0.2, 0.5, -0.4, 2.0])
    return (prm, jmap, *opw_dh(prm, jmap))


def test_wrist_singularity_is_flagged_valid_and_closes(kernels):
    prm, jmap, rows, signs = _singular_arm()
    q0 = np.array([0.3, 0.4, -0.2, 0.7, 0.0, -0.5])
    q0[4] = signs[4] * jmap[10]  # q5_opw = 0: the wrist singularity
    T = fk_ref(q0, rows, signs)
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    singular = (status & WRIST) != 0
    valid = (status & UNREACHED) == 0
    assert (singular & valid).sum() >= 2  # the generating (shoulder, elbow) pair
    back = fk_ref(q[valid], rows, signs)
    assert np.abs(back - T).max() <= 1e-9
    assert np.all(q[singular][:, 3] == 0)  # the robot's joint 4 at 0, joint 6 the rest
    assert np.isfinite(q).all()


@pytest.mark.parametrize("b", [0.0, 60.0])
def test_shoulder_singularity_is_flagged_valid_and_closes(kernels, b):
    prm, jmap, _, _ = _singular_arm()
    prm = prm.copy()
    prm[2] = b
    rows, signs = opw_dh(prm, jmap)
    # The wrist centre at rho = |b| (on joint 1's axis for b = 0): X = 0 on both shoulders.
    p = np.array([0.0, b, 1400.0]) + prm[6] * np.array([0, 0, 1.0])
    T = np.eye(4)
    T[:3, 3] = p
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    assert ((status & SHOULDER) != 0).all()
    valid = (status & UNREACHED) == 0
    assert valid.any()
    back = fk_ref(q[valid], rows, signs)
    assert np.abs(back[..., :3, 3] - p).max() <= 1e-9
    assert np.abs(back[..., :3, :3] - np.eye(3)).max() <= 1e-12
    if b == 0.0:  # q1 free: the robot's joint 1 at 0 on shoulder '+', pi on '-'
        np.testing.assert_array_equal(q[:4, 0], 0.0)
        np.testing.assert_allclose(q[4:, 0], np.pi, atol=0)


def test_out_of_reach_is_flagged_and_finite(kernels):
    prm, jmap, _, _ = _singular_arm()
    T = np.eye(4)
    T[:3, 3] = [3000.0, 500.0, 1200.0]
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    assert ((status & OUT_OF_REACH) != 0).all()
    assert np.isfinite(q).all()
    T[:3, 3] = [10.0, 500.0, 1200.0]  # rho < |b|: no arm plane either
    prm = prm.copy()
    prm[2] = 600.0
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    assert ((status & OUT_OF_REACH) != 0).all()
    assert np.isfinite(q).all()


def test_wrist_centre_on_joint_2_axis_is_folded_and_finite(kernels):
    prm, jmap, _, _ = _singular_arm()
    T = np.eye(4)
    T[:3, 3] = [prm[0], prm[2], prm[3] + prm[6]]  # W = (a1, b, c1): on joint 2's axis at q1 = 0
    q, status = kernels.opw_ik(T, prm, jmap, *EPS)
    assert ((status[:4] & FOLDED) != 0).all()
    assert np.isfinite(q).all()
    Hm, _, cos5 = kernels.opw_measures(T[:3, 3], T[:3, 2], prm, 1e-9)
    assert Hm[0] <= 1e-9 and np.all(cos5[:2] == 1.0)


def test_wv15_map_gives_the_wv15_chain_and_its_ik(kernels):
    """The WV15 as an OPW arm: the same FK as arm_fk, the same eight solutions as arm_ik
    (as sets: the OPW elbow sign is minus the WV15's)."""
    q0 = np.random.default_rng(19).uniform(-np.pi, np.pi, (300, 6))
    (T,) = kernels.opw_fk(q0, WV15_OPW, WV15_MAP)
    np.testing.assert_allclose(T, kernels.arm_fk(q0)[0], rtol=0, atol=1e-9)
    q, st = kernels.opw_ik(T, WV15_OPW, WV15_MAP, *EPS)
    qa, sa = kernels.arm_ik(T, *EPS)
    perm = [2, 3, 0, 1, 6, 7, 4, 5]  # (s1, s3, s5) -> (s1, -s3, s5)
    ok = (st == 0).all(axis=1) & (sa == 0).all(axis=1)
    assert np.abs(wrap(q[ok] - qa[ok][:, perm])).max() <= 1e-9
