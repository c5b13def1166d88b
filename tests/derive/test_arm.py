"""Three-way agreement: SymPy expressions of derive/derivations/arm.py = C kernel = NumPy kernel."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from weldgen_derive.derivations import arm

from tests.support.dh_reference import WV15_DH, chain, wrap

BRANCHES = arm.BRANCHES
EPS = (1e-9, 1e-12)


@pytest.fixture(scope="module")
def derived():
    sym = arm.ArmSymbols.make()
    return sym, arm.arm_ik(sym)


@pytest.fixture(scope="module")
def poses() -> np.ndarray:
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, (300, 6))
    return chain(q, WV15_DH)


def _lambdify(sym, exprs):
    nums = {sym.d1: 1000, sym.a2: 1000, sym.d4: 1000}
    args = [*list(sym.T), sym.s1, sym.s3, sym.s5, sym.eps_len, sym.eps_ang]
    return sp.lambdify(args, [sp.sympify(e).subs(nums) for e in exprs], "math", cse=True)


def test_sympy_ik_equals_both_kernels(derived, poses):
    from weldgen.kernels import library

    sym, ik = derived
    f = _lambdify(sym, [*ik.q, ik.status])
    qc, sc = library("c").arm_ik(poses, *EPS)
    qn, sn = library("numpy").arm_ik(poses, *EPS)
    for b, signs in enumerate(BRANCHES):
        for k, T in enumerate(poses):
            out = f(*T.ravel(), *signs, *EPS)
            q_sym = np.array(out[:6], dtype=float)
            assert int(out[6]) == sc[k, b] == sn[k, b]
            assert np.abs(wrap(q_sym - qc[k, b])).max() <= 1e-12
            assert np.abs(wrap(q_sym - qn[k, b])).max() <= 1e-12


def test_fk_expression_equals_kernel(poses):
    from weldgen.kernels import library

    sym = arm.ArmSymbols.make()
    T06 = arm.forward_kinematics(sym)[-1].subs({sym.d1: 1000, sym.a2: 1000, sym.d4: 1000})
    f = sp.lambdify(sym.q, T06, "numpy", cse=True)
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, (200, 6))
    (Tk,) = library("c").arm_fk(q)
    for i in range(len(q)):
        np.testing.assert_allclose(np.array(f(*q[i]), float), Tk[i], rtol=1e-12, atol=1e-9)


def test_appendix_cos_theta5_equals_derived_form(derived, poses):
    """The appendix's cos(theta5), with eta_D's H corrected to H^2, matches the IK."""
    sym, ik = derived
    f_app = _lambdify(sym, [arm.cos_theta5_appendix(sym)])
    f_ik = _lambdify(sym, [ik.cos_q5])
    worst = 0.0
    for T in poses:
        for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            a = f_app(*T.ravel(), s1, s3, 1, *EPS)[0]
            b = f_ik(*T.ravel(), s1, s3, 1, *EPS)[0]
            worst = max(worst, abs(a - b))
    assert worst <= 1e-9


def test_printed_eta_D_is_a_typo(derived, poses):
    """With the printed eta_D = sqrt(4 d4^2 H - xi_D^2) the appendix is wrong."""
    sym, ik = derived
    f_printed = _lambdify(sym, [sp.re(arm.cos_theta5_appendix(sym, as_printed=True))])
    f_ik = _lambdify(sym, [ik.cos_q5])
    worst = 0.0
    for T in poses[:50]:
        try:
            a = f_printed(*T.ravel(), 1, 1, 1, *EPS)[0]
        except ValueError:  # the printed radicand is negative: no real value at all
            worst = np.inf
            continue
        worst = max(worst, abs(a - f_ik(*T.ravel(), 1, 1, 1, *EPS)[0]))
    assert worst > 0.1
