"""The pseudoinverse baseline of the benchmarks (benchmarks/rmrc.py, benchmarks/chain.py).

The Jacobian is judged against central differences of a forward kinematics written here
(tests/support/dh_reference.py for the DH product, the track and tool composed in this file), on a
chain with a skewed track, DH offsets and a rotated tool so that no axis alignment hides an
error. Lengths in mm, angles in rad. No timings.
"""

from __future__ import annotations

import numpy as np
import pytest
import rmrc
from chain import Chain, rotation_vector

from tests.support.dh_reference import WV15_DH, chain


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(4)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _pose(xyz, rx, ry, rz) -> np.ndarray:
    T = _rot(2, rz) @ _rot(1, ry) @ _rot(0, rx)
    T[:3, 3] = xyz
    return T


AXIS = np.array([0.3, 0.9, 0.1]) / np.linalg.norm([0.3, 0.9, 0.1])
ORIGIN = _pose([120.0, -40.0, 30.0], 0.05, -0.1, 0.4)
TOOL = _pose([10.0, -5.0, 300.0], 0.2, -0.3, 0.1)
DH = WV15_DH.copy()
DH[:, 3] = [0.1, -0.2, 0.3, 0.0, 0.15, -0.05]  # offsets exercise Rz(theta + offset)


def _bench_chain() -> Chain:
    return Chain(origin=ORIGIN, axis=AXIS, dh=DH, tool=TOOL, limits=np.array([-2000.0, 2000.0]))


def _fk(q7: np.ndarray) -> np.ndarray:
    """The test's own FK: ``[R_o, o + u d] * prod(DH) * tool``."""
    base = ORIGIN.copy()
    base[:3, 3] += AXIS * q7[0]
    return base @ chain(q7[1:], DH) @ TOOL


def _fd_jacobian(q7: np.ndarray, h: float = 1e-6) -> np.ndarray:
    J = np.zeros((6, 7))
    R0 = _fk(q7)[:3, :3]
    for j in range(7):
        e = np.zeros(7)
        e[j] = h
        Tp, Tm = _fk(q7 + e), _fk(q7 - e)
        J[:3, j] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ R0.T  # dR/dq R^T = [omega]x
        J[3:, j] = [W[2, 1], W[0, 2], W[1, 0]]
    return J


Q_SAMPLES = [
    np.array([250.0, 0.3, -0.8, 0.6, 0.4, -1.1, 0.7]),
    np.array([-900.0, -2.0, 0.2, 1.4, -2.5, 0.9, -3.0]),
    np.array([0.0, 1.0, -1.2, 0.2, 3.0, 0.4, 1.5]),
]


@pytest.mark.parametrize("q7", Q_SAMPLES)
def test_fk_matches_test_fk(q7):
    assert np.abs(_bench_chain().fk(q7) - _fk(q7)).max() < 1e-9


@pytest.mark.parametrize("q7", Q_SAMPLES)
def test_jacobian_matches_finite_differences(q7):
    J = _bench_chain().jacobian(q7)
    J_fd = _fd_jacobian(q7)
    assert np.abs(J[:3] - J_fd[:3]).max() < 1e-5  # mm per rad (per mm for the track)
    assert np.abs(J[3:] - J_fd[3:]).max() < 1e-8  # rad per rad
    assert np.allclose(J[:3, 0], AXIS, atol=1e-15) and not J[3:, 0].any()


def test_jacobian_batches_like_single_calls():
    Q = np.stack(Q_SAMPLES)
    J = _bench_chain().jacobian(Q)
    for k, q in enumerate(Q_SAMPLES):
        assert np.abs(J[k] - _bench_chain().jacobian(q)).max() < 1e-9


def test_manipulability_is_the_product_of_singular_values():
    J = _fd_jacobian(Q_SAMPLES[0])
    sv = np.linalg.svd(J, compute_uv=False)
    assert rmrc.manipulability(J) == pytest.approx(np.prod(sv), rel=1e-9)


def test_rotation_vector_and_exp_are_inverse():
    for omega in ([0.3, -0.2, 0.1], [0.0, 0.0, 1e-14], [3.1, 0.05, -0.02], [0.0, -3.14159, 0.0]):
        omega = np.array(omega)
        R = rmrc.exp_rotation(omega)
        assert np.abs(R @ R.T - np.eye(3)).max() < 1e-14
        assert np.abs(rotation_vector(R) - omega).max() < 1e-9


def _seam_targets(n: int) -> np.ndarray:
    """Tool poses along a smooth joint path (FK of the test): a reachable seam."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    q = Q_SAMPLES[0] + s * np.array([300.0, 0.2, 0.1, -0.1, 0.3, 0.2, -0.2])
    return np.stack([_fk(qi) for qi in q]), q[0]


def _drift(q7s: np.ndarray, targets: np.ndarray) -> float:
    return max(np.linalg.norm(_fk(q)[:3, 3] - T[:3, 3]) for q, T in zip(q7s, targets, strict=True))


def test_open_loop_rmrc_drifts_first_order_and_substeps_reduce_it():
    targets, q0 = _seam_targets(41)
    one = rmrc.run_rmrc(_bench_chain(), targets, q0, substeps=1, gain=0.0)
    ten = rmrc.run_rmrc(_bench_chain(), targets, q0, substeps=10, gain=0.0)
    d1, d10 = _drift(one.q, targets), _drift(ten.q, targets)
    assert 1e-3 < d1 < 5.0  # mm: the Euler integration's error, bounded
    assert 5.0 < d1 / d10 < 20.0  # first order in the step (Euler)
    assert one.steps == 40 and ten.steps == 400


def test_feedback_bounds_the_drift_to_one_steps_linearisation_error():
    targets, q0 = _seam_targets(41)
    fb = rmrc.run_rmrc(_bench_chain(), targets, q0, gain=rmrc.GAIN, feedback=True)
    ol = rmrc.run_rmrc(_bench_chain(), targets, q0, gain=rmrc.GAIN)
    d_fb, d_ol = _drift(fb.q, targets), _drift(ol.q, targets)
    assert d_fb < 0.1  # mm: the steps here are 7.5 mm of track and 0.005 rad per joint
    assert d_fb < d_ol / 10  # no accumulation


def test_null_space_motion_holds_the_pose_and_raises_manipulability():
    targets, q0 = _seam_targets(2)
    hold = np.repeat(targets[:1], 30, axis=0)  # a fixed pose: only null-space motion
    big = rmrc.run_rmrc(_bench_chain(), hold, q0, gain=0.01, feedback=True)
    small = rmrc.run_rmrc(_bench_chain(), hold, q0, gain=0.005, feedback=True)
    d_big, d_small = _drift(big.q, hold), _drift(small.q, hold)
    assert d_big < 0.05  # mm, while the track moves by about 140 mm
    assert 3.0 < d_big / d_small < 5.0  # the leak out of the null space is second order
    assert np.abs(big.q[-1, 0] - big.q[0, 0]) > 50.0  # mm: it did move
    w = rmrc.manipulability(_bench_chain().jacobian(big.q))
    assert w[-1] > w[0] * 1.1  # Yoshikawa's measure ascends (eq. 4)


def test_summary_of_an_exact_path():
    targets, _ = _seam_targets(5)
    s = np.linspace(0.0, 1.0, 5)[:, None]
    q = Q_SAMPLES[0] + s * np.array([300.0, 0.2, 0.1, -0.1, 0.3, 0.2, -0.2])
    out = rmrc.summarise(_bench_chain(), q, targets, q[0] + np.array([0.5, 0, 0, 0.01, 0, 0, 0]))
    assert out["drift_mm_max"] < 1e-9 and out["drift_deg_max"] < 1e-9
    assert out["repeat_track_mm"] == pytest.approx(0.5)
    assert out["repeat_joint_deg"] == pytest.approx(np.degrees(0.01))
    assert out["min_wrist_margin"] == pytest.approx(1 - np.abs(np.cos(q[:, 5])).max())
