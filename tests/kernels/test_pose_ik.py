"""arm.PoseIK and KernelLibrary.one: the one-pose-per-call path gives the batch results."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.dh_reference import WV15_DH, chain
from weldgen import arm
from weldgen.kernels import library


def wv15_fk(q: np.ndarray) -> np.ndarray:
    return chain(q, WV15_DH)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_pose_ik_equals_batch_ik(backend: str) -> None:
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (200, 6))
    T = wv15_fk(q)
    q_batch, valid_batch = arm.ik(T)
    solver = arm.PoseIK(backend=backend)
    for i in range(len(q)):
        q_one, valid_one = solver(T[i])
        assert np.array_equal(valid_one, valid_batch[i])
        assert np.abs(q_one - q_batch[i]).max() <= 1e-12
        # the generating configuration is one of the valid branches
        d = np.abs((q_one[valid_one] - q[i] + np.pi) % (2 * np.pi) - np.pi).max(axis=1)
        assert d.min() <= 1e-9


def test_pose_ik_buffers_are_reused() -> None:
    solver = arm.PoseIK()
    T0 = wv15_fk(np.array([[0.1, 0.2, 0.5, 0.3, 0.7, -0.2]]))[0]
    T1 = wv15_fk(np.array([[-0.4, 0.1, 0.2, -0.3, 1.1, 0.6]]))[0]
    q0, _ = solver(T0)
    kept = q0.copy()
    q1, _ = solver(T1)
    assert q1 is q0  # documented: the same buffer, overwritten
    assert np.abs(kept - q1).max() > 0.1


def test_pose_ik_rejects_bad_input() -> None:
    solver = arm.PoseIK()
    with pytest.raises(ValueError, match="NaN or infinity"):
        solver(np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match=r"shape \(4, 4\)"):
        solver(np.eye(3))
    with pytest.raises(ValueError, match="tolerances must be positive"):
        arm.PoseIK(eps_len=0.0)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_one_sample_fk_and_measures(backend: str) -> None:
    lib = library(backend)
    fk1, meas1 = lib.one("arm_fk"), lib.one("arm_measures")
    q = np.array([0.3, -0.2, 0.4, 1.0, -0.6, 0.2])
    (T,) = fk1(q)
    assert np.abs(T - wv15_fk(q[None])[0]).max() <= 1e-9
    H, rho, cos5 = (np.array(x) for x in meas1(T[:3, 3], T[:3, 2], 1e-9))
    Hb, rhob, cos5b = lib.arm_measures(T[:3, 3], T[:3, 2], 1e-9)
    assert abs(H - Hb) <= 1e-12 and abs(rho - rhob) <= 1e-12
    assert np.abs(cos5 - cos5b).max() <= 1e-15
    with pytest.raises(TypeError, match="takes 3 arguments"):
        meas1(T[:3, 3], T[:3, 2])
