"""The generated arm kernels against independent kinematics, on both backends."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import weldgen.arm as arm
from tests.support.dh_reference import WV15_DH, chain, wrap

N = 1500
EPS = (1e-9, 1e-12)


@pytest.fixture(scope="module")
def configs() -> np.ndarray:
    return np.random.default_rng(7).uniform(-np.pi, np.pi, (N, 6))


def test_fk_matches_independent_dh_product(kernels, configs):
    (T,) = kernels.arm_fk(configs)
    assert T.shape == (N, 4, 4)
    np.testing.assert_allclose(T, chain(configs, WV15_DH), rtol=0, atol=1e-9)


def test_ik_round_trip_and_generating_configuration(kernels, configs):
    T = chain(configs, WV15_DH)
    q, status = kernels.arm_ik(T, *EPS)
    valid = (status & arm.STATUS_UNREACHED) == 0
    assert valid.any(axis=1).all()
    (T_back,) = kernels.arm_fk(q)
    dpos = np.abs(T_back[..., :3, 3] - T[:, None, :3, 3]).max(axis=-1)
    drot = np.abs(T_back[..., :3, :3] - T[:, None, :3, :3]).max(axis=(-1, -2))
    assert dpos[valid].max() <= 1e-9  # mm
    assert drot[valid].max() <= 1e-12
    dq = np.abs(wrap(q - configs[:, None, :])).max(axis=-1)
    assert np.where(valid, dq, np.inf).min(axis=1).max() <= 1e-9


def test_branches_are_distinct_sign_patterns(kernels, configs):
    """Branch b has shoulder/elbow/wrist signs as labelled (generic poses)."""
    T = chain(configs, WV15_DH)
    q, status = kernels.arm_ik(T, *EPS)
    assert (status == 0).all()  # random poses are reachable and regular
    p = T[:, :3, 3]
    for b, label in enumerate(arm.BRANCH_LABELS):
        shoulder = np.cos(q[:, b, 0]) * p[:, 0] + np.sin(q[:, b, 0]) * p[:, 1]
        assert (np.sign(shoulder) == (1 if label[0] == "+" else -1)).all()
        assert (np.sign(np.cos(q[:, b, 2])) == (1 if label[1] == "+" else -1)).all()
        assert (np.sign(np.sin(q[:, b, 4])) == (1 if label[2] == "+" else -1)).all()


def test_c_and_numpy_backends_agree():
    from weldgen.kernels import library

    rng = np.random.default_rng(11)
    q = rng.uniform(-np.pi, np.pi, (500, 6))
    c, n = library("c"), library("numpy")
    T_c, T_n = c.arm_fk(q)[0], n.arm_fk(q)[0]
    np.testing.assert_allclose(T_c, T_n, rtol=1e-12, atol=1e-12 * 2000)
    qc, sc = c.arm_ik(T_c, *EPS)
    qn, sn = n.arm_ik(T_c, *EPS)
    assert (sc == sn).all()
    assert np.abs(wrap(qc - qn)).max() <= 1e-12
    mc, mn = (
        c.arm_measures(T_c[:, :3, 3], T_c[:, :3, 2], 1e-9),
        n.arm_measures(T_c[:, :3, 3], T_c[:, :3, 2], 1e-9),
    )
    for a, b in zip(mc, mn, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def test_measures_match_definitions(kernels, configs):
    T = chain(configs, WV15_DH)
    H, rho, cos5 = kernels.arm_measures(T[:, :3, 3], T[:, :3, 2], 1e-9)
    p = T[:, :3, 3]
    np.testing.assert_allclose(H, np.linalg.norm(p - [0, 0, 1000], axis=-1), rtol=1e-12)
    np.testing.assert_allclose(rho, np.hypot(p[:, 0], p[:, 1]), rtol=1e-12)
    q, _ = kernels.arm_ik(T, *EPS)
    # cos theta5 of (shoulder, elbow) pair k is the IK's theta5 on branches 2k, 2k+1.
    np.testing.assert_allclose(cos5, np.cos(q[:, ::2, 4]), atol=1e-11)
    np.testing.assert_allclose(cos5, np.cos(q[:, 1::2, 4]), atol=1e-11)


def test_good_manoeuvrability_gives_30_and_150_degrees(kernels):
    """Eq. 22: H = C = (a2 + d4)/2 puts theta3 at 30 deg (elbow +) or 150 deg (elbow -)."""
    C = 1000.0
    angles = np.linspace(-np.pi, np.pi, 37)
    p = np.stack([C * np.cos(angles), C * np.sin(angles) * 0.3, 1000 + C * np.sin(angles)], -1)
    p = p / np.linalg.norm(p - [0, 0, 1000], axis=-1, keepdims=True) * C + [0, 0, 1000] * (
        1 - C / np.linalg.norm(p - [0, 0, 1000], axis=-1, keepdims=True)
    )
    T = np.broadcast_to(np.eye(4), (len(p), 4, 4)).copy()
    T[:, :3, 3] = p
    q, status = kernels.arm_ik(T, *EPS)
    ok = (status & arm.STATUS_UNREACHED) == 0
    assert ok.all()
    np.testing.assert_allclose(np.degrees(q[:, [0, 1, 4, 5], 2]), 30.0, atol=1e-9)
    np.testing.assert_allclose(np.degrees(q[:, [2, 3, 6, 7], 2]), 150.0, atol=1e-9)


def _pose(q: np.ndarray) -> np.ndarray:
    return chain(np.asarray(q, float), WV15_DH)


def test_wrist_singularity_is_flagged_valid_and_closes(kernels):
    q0 = np.array([0.3, 0.4, -0.2, 0.7, 0.0, -0.5])  # theta5 = 0
    T = _pose(q0)
    q, status = kernels.arm_ik(T, *EPS)
    # The generating (shoulder, elbow) = (+, +) pair is singular on both wrist branches.
    singular = (status & arm.STATUS_WRIST_SINGULAR) != 0
    assert singular[[0, 1]].all()
    valid = (status & arm.STATUS_UNREACHED) == 0
    assert valid.all()
    (T_back,) = kernels.arm_fk(q)
    assert np.abs(T_back - T).max() <= 1e-9
    # Documented choice: theta4 = 0, theta6 carries theta4 + theta6 = 0.2.
    assert np.all(q[singular][:, 3] == 0)
    np.testing.assert_allclose(q[0], [0.3, 0.4, -0.2, 0.0, 0.0, 0.2], atol=1e-12)
    assert np.isfinite(q).all()


def test_shoulder_singularity_is_flagged_valid_and_closes(kernels):
    # Wrist centre on the axis of joint 1 (rho = 0): q3 chosen so that a2 c2 = d4 s23.
    q0 = np.array([0.0, 0.3, 0.0, 0.2, 0.9, 0.1])
    q0[2] = np.pi / 2 - 2 * q0[1]  # s23 = c2 with a2 = d4: cos(q2) = sin(q2 + q3)
    T = _pose(q0)
    assert np.hypot(T[0, 3], T[1, 3]) < 1e-9
    q, status = kernels.arm_ik(T, *EPS)
    assert ((status & arm.STATUS_SHOULDER_SINGULAR) != 0).all()
    valid = (status & arm.STATUS_UNREACHED) == 0
    assert valid.any()
    (T_back,) = kernels.arm_fk(q)
    assert np.abs(T_back[valid] - T).max() <= 1e-9
    assert set(np.round(np.abs(q[:, 0]), 12)) <= {0.0, round(np.pi, 12)}


def test_out_of_reach_is_invalid_and_finite(kernels):
    T = np.eye(4)
    T[:3, 3] = [3000.0, 500.0, 1200.0]  # H > a2 + d4
    q, status = kernels.arm_ik(T, *EPS)
    assert ((status & arm.STATUS_OUT_OF_REACH) != 0).all()
    assert np.isfinite(q).all()
    _, valid = arm.ik(T)
    assert not valid.any()


def _folded_pose() -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, 1000.0]  # the wrist centre at the shoulder O2 (d1 = 1000): H = 0
    return T


def test_wrist_centre_on_the_shoulder_is_flagged_folded_and_invalid(kernels):
    status = kernels.arm_ik(_folded_pose(), *EPS).status
    assert ((status & arm.STATUS_ELBOW_FOLDED) != 0).all()
    _, valid = arm.ik(_folded_pose())
    assert not valid.any()


@pytest.mark.xfail(
    strict=True,
    reason="known: at H = 0 the kernel gives NaN for theta2 and the wrist, although "
    "docs/conventions.md promises finite outputs for every finite pose",
)
def test_wrist_centre_on_the_shoulder_gives_finite_angles(kernels):
    assert np.isfinite(kernels.arm_ik(_folded_pose(), *EPS).q).all()


def test_contract_api_shapes():
    q = np.zeros((2, 3, 6))
    T = arm.fk(q)
    assert T.shape == (2, 3, 4, 4)
    qs, valid = arm.ik(T)
    assert qs.shape == (2, 3, 8, 6) and valid.shape == (2, 3, 8) and valid.dtype == bool
    assert arm.fk(np.zeros(6)).shape == (4, 4)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: arm.fk(np.zeros(5)), r"shape \(\.\.\., 6\)"),
        (lambda: arm.fk(np.zeros((3, 7))), r"shape \(\.\.\., 6\)"),
        (lambda: arm.fk(np.array(["a"] * 6)), "real numeric"),
        (lambda: arm.ik(np.zeros((4, 3))), r"shape \(\.\.\., 4, 4\)"),
        (lambda: arm.ik(np.full((4, 4), np.nan)), "NaN"),
        (lambda: arm.fk(np.zeros(6), model="puma"), "unknown arm model"),
        (lambda: arm.ik(np.eye(4), eps_len=0.0), "positive"),
    ],
)
def test_bad_input_gets_a_clear_error(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


@settings(max_examples=200, deadline=None)
@given(arrays(np.float64, 6, elements=st.floats(-np.pi, np.pi)))
def test_property_ik_contains_the_configuration(q0):
    T = _pose(q0)
    q, valid = arm.ik(T)
    assert valid.any()
    T_back = _pose(q[valid])
    assert np.abs(T_back[..., :3, 3] - T[:3, 3]).max() <= 1e-9
    assert np.abs(T_back[..., :3, :3] - T[:3, :3]).max() <= 1e-11
    # Unless the wrist is (nearly) singular, the generating angles are one branch.
    if abs(np.sin(q0[4])) > 1e-6 and np.hypot(T[0, 3], T[1, 3]) > 1e-6:
        d = np.abs(wrap(q[valid] - q0)).max(axis=-1)
        assert d.min() <= 1e-7
