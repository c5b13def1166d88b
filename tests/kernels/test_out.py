"""Kernel calls with out=: the outputs land in the caller's arrays, checked first."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.dh_reference import WV15_DH, chain
from weldgen.kernels import library


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_out_arrays_receive_the_results(backend: str) -> None:
    lib = library(backend)
    q = np.random.default_rng(11).uniform(-np.pi, np.pi, (500, 6))
    T = chain(q, WV15_DH)
    ref_q, ref_status = lib.arm_ik(T, 1e-9, 1e-12)
    out = (np.full((500, 8, 6), np.nan), np.full((500, 8), -1, dtype=np.int32))
    got = lib.arm_ik(T, 1e-9, 1e-12, out=out)
    assert got[0] is out[0] and got[1] is out[1]
    assert np.array_equal(out[0], ref_q) and np.array_equal(out[1], ref_status)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_out_arrays_are_checked(backend: str) -> None:
    lib = library(backend)
    T = np.broadcast_to(np.eye(4), (3, 4, 4))
    good_q, good_s = np.empty((3, 8, 6)), np.empty((3, 8), dtype=np.int32)
    with pytest.raises(TypeError, match="needs 2 arrays"):
        lib.arm_ik(T, 1e-9, 1e-12, out=(good_q,))
    with pytest.raises(ValueError, match=r"out q must be .* shape \(3, 8, 6\)"):
        lib.arm_ik(T, 1e-9, 1e-12, out=(np.empty((2, 8, 6)), good_s))
    with pytest.raises(ValueError, match=r"out status must be .*int32"):
        lib.arm_ik(T, 1e-9, 1e-12, out=(good_q, np.empty((3, 8))))
    with pytest.raises(ValueError, match="C-contiguous"):
        lib.arm_ik(T, 1e-9, 1e-12, out=(np.empty((3, 6, 8)).transpose(0, 2, 1), good_s))
