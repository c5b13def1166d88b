"""Down-hand table IK (derive/derivations/table.py): closed forms verified against
numeric DH products."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from weldgen_derive.audit.equations.table import section_v_forms
from weldgen_derive.derivations import table as tb

from tests.support.dh_reference import random_rotation

SECTION_V_DH = [(-np.pi / 2, 0.0, 0.0, 0.0), (np.pi / 2, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)]
SECTION_V_FIXED: list[float | None] = [0.0, None, None]


@pytest.fixture(scope="module")
def forms() -> tb.DownhandForms:
    return tb.derive_downhand()


@pytest.fixture(scope="module")
def kernel(forms):
    """NumPy evaluator of the general closed forms: (qa, qb, psi, ab2, disc, axis)."""
    outs = [forms.qa, forms.qb, forms.psi, forms.ab2, forms.disc, forms.axis_a_norm2]
    f = sp.lambdify(forms.inputs.symbols(), outs, modules="numpy", cse=True)

    def call(O_R_Torg, consts, Tbl_R_Part, S, sigma):
        mats = (O_R_Torg, consts.C0, consts.C1, consts.C2, Tbl_R_Part, S)
        flat = [M[..., i, j] for M in mats for i in range(3) for j in range(3)]
        return [np.asarray(v, float) for v in f(*flat, sigma)]

    return call


def _sur_frame(a_part: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    n = np.cross(a_part, rng.normal(size=3))
    n /= np.linalg.norm(n)
    return np.column_stack([n, np.cross(a_part, n), a_part])


def _downhand_residual(dh, q_fixed, O_R_Torg, Tbl_R_Part, S, qa, qb, psi) -> float:
    R_tbl = tb._chain(dh, tb.full_joint_vector(q_fixed, qa, qb))[:3, :3]
    R_F = O_R_Torg @ R_tbl @ Tbl_R_Part @ S
    return max(np.abs(R_F[:, 2] - [0, 0, 1]).max(), np.abs(R_F - tb._rz(psi)).max())


def test_random_tables_both_branches_downhand():
    assert tb.check_downhand(seed=11, n=1000) <= 1e-12


def test_random_tables_branches_contain_the_generating_joints():
    assert tb.check_downhand_branches(seed=12, n=1000).max() <= 1e-9


def test_constants_reproduce_the_dh_rotation():
    rng = np.random.default_rng(13)
    worst = 0.0
    for _ in range(1000):
        k = int(rng.integers(2, 6))
        free = sorted(rng.choice(k, 2, replace=False))
        dh = [
            (
                *rng.uniform(-np.pi, np.pi, 1),
                *rng.uniform(-500, 500, 2),
                *rng.uniform(-np.pi, np.pi, 1),
            )
            for _ in range(k)
        ]
        q_fixed = [None if i in free else float(rng.uniform(-np.pi, np.pi)) for i in range(k)]
        qa, qb = rng.uniform(-np.pi, np.pi, 2)
        c = tb.table_constants(dh, q_fixed)
        assert (c.a, c.b) == tuple(free)
        R = c.C0 @ tb._rz(qa) @ c.C1 @ tb._rz(qb) @ c.C2
        ref = tb._chain(dh, tb.full_joint_vector(q_fixed, qa, qb))[:3, :3]
        worst = max(worst, float(np.abs(R - ref).max()))
    assert worst <= 1e-13


def test_table_constants_rejects_bad_tables():
    with pytest.raises(ValueError, match="exactly two"):
        tb.table_constants(SECTION_V_DH, [None, None, None])
    with pytest.raises(ValueError, match="exactly two"):
        tb.table_constants(SECTION_V_DH, [0.0, 0.0, None])
    with pytest.raises(ValueError, match="DH rows"):
        tb.table_constants(SECTION_V_DH, [None, None])


def test_section_v_constants():
    c = tb.table_constants(SECTION_V_DH, SECTION_V_FIXED)
    assert (c.a, c.b) == (1, 2)
    assert np.allclose(c.C0, tb._rx(-np.pi / 2), atol=1e-16)
    assert np.allclose(c.C1, tb._rx(np.pi / 2), atol=1e-16)
    assert np.allclose(c.C2, np.eye(3), atol=0)


def test_section_v_reduction_symbolic():
    """With O_R_Torg = Tbl_R_Part = I: A = m_y, B = m_x, D = 0, q3 = atan2(m_x, m_y) + s pi/2,
    q2 = atan2(s sqrt(m_x^2 + m_y^2), m_z)."""
    f, (mx, my, mz) = section_v_forms()
    s = f.inputs.sigma
    assert sp.simplify(f.A - my) == 0
    assert sp.simplify(f.B - mx) == 0
    assert f.D == 0
    assert sp.simplify(f.disc + mx**2 + my**2) == 0  # every normal reachable
    assert sp.simplify(f.qb - (sp.atan2(mx, my) + s * sp.pi / 2)) == 0
    rho = sp.sqrt(mx**2 + my**2)
    for sign in (1, -1):
        assert sp.simplify(f.qa.subs(s, sign) - sp.atan2(sign * rho, mz)) == 0


def test_section_v_numeric(kernel):
    """General kernel on the Section V table = the reduced formulas, and down-hand holds."""
    rng = np.random.default_rng(14)
    c = tb.table_constants(SECTION_V_DH, SECTION_V_FIXED)
    n = 1000
    a_part = rng.normal(size=(n, 3))
    a_part /= np.linalg.norm(a_part, axis=1, keepdims=True)
    S = np.array([_sur_frame(a, rng) for a in a_part])
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    for sigma in (1.0, -1.0):
        qa, qb, psi, ab2, disc, _axis = kernel(eye, c, eye, S, np.full(n, sigma))
        mx, my, mz = a_part.T
        wrap = np.angle(np.exp(1j * (qb - np.arctan2(mx, my) - sigma * np.pi / 2)))
        assert np.abs(wrap).max() <= 1e-12
        assert np.abs(qa - np.arctan2(sigma * np.hypot(mx, my), mz)).max() <= 1e-12
        assert np.abs(ab2 - (mx**2 + my**2)).max() <= 1e-14
        assert (disc <= 1e-15).all()
        res = max(
            _downhand_residual(
                SECTION_V_DH, SECTION_V_FIXED, np.eye(3), np.eye(3), S[i], qa[i], qb[i], psi[i]
            )
            for i in range(n)
        )
        assert res <= 1e-12


def test_free_roll_when_normal_along_roll_axis(forms):
    """m = +e_z of Tbl: ab2 = 0, and any kept q_b still gives down-hand via qa_of_qb."""
    rng = np.random.default_rng(15)
    c = tb.table_constants(SECTION_V_DH, SECTION_V_FIXED)
    S = _sur_frame(np.array([0.0, 0.0, 1.0]), rng)
    subs = dict(
        zip(
            forms.inputs.symbols()[:-1],
            [
                *np.eye(3).ravel(),
                *c.C0.ravel(),
                *c.C1.ravel(),
                *c.C2.ravel(),
                *np.eye(3).ravel(),
                *S.ravel(),
            ],
            strict=True,
        )
    )
    assert abs(float(forms.ab2.xreplace(subs))) <= 1e-30
    qa_of = sp.lambdify(forms.qb_sym, forms.qa_of_qb.xreplace(subs), modules="numpy")
    psi_of = sp.lambdify((forms.qa_sym, forms.qb_sym), forms.psi_of_q.xreplace(subs), "numpy")
    for qb in rng.uniform(-np.pi, np.pi, 50):
        qa = float(qa_of(qb))
        res = _downhand_residual(
            SECTION_V_DH, SECTION_V_FIXED, np.eye(3), np.eye(3), S, qa, qb, float(psi_of(qa, qb))
        )
        assert res <= 1e-12


def test_unreachable_flag_matches_brute_force(kernel):
    """Tilted base: disc > 0 exactly when no joint values make the normal vertical."""
    rng = np.random.default_rng(16)
    c = tb.table_constants(SECTION_V_DH, SECTION_V_FIXED)
    O_R_Torg = tb._rx(np.deg2rad(70.0))  # the pitch axis is far from horizontal
    grid = np.deg2rad(np.arange(-180.0, 180.0, 2.0))
    # world z of Tbl's axes over the whole joint grid (numeric DH, independent of C0..C2)
    up = np.array(
        [O_R_Torg[2] @ tb._chain(SECTION_V_DH, [0.0, a, b])[:3, :3] for a in grid for b in grid]
    )
    n = 400
    a_part = rng.normal(size=(n, 3))
    a_part /= np.linalg.norm(a_part, axis=1, keepdims=True)
    S = np.array([_sur_frame(a, rng) for a in a_part])
    O = np.broadcast_to(O_R_Torg, (n, 3, 3))
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    qa, qb, psi, _ab2, disc, _axis = kernel(O, c, eye, S, np.ones(n))
    best = (up @ a_part.T).max(axis=0)  # highest world z the normal reaches on the grid
    unreachable = disc > 1e-3
    reachable = disc < -1e-3
    assert unreachable.sum() >= 20 and reachable.sum() >= 20
    assert (best[unreachable] < 1.0 - 1e-6).all()
    assert (best[reachable] > 1.0 - 1e-3).all()
    res = max(
        _downhand_residual(
            SECTION_V_DH, SECTION_V_FIXED, O_R_Torg, np.eye(3), S[i], qa[i], qb[i], psi[i]
        )
        for i in np.flatnonzero(reachable)
    )
    assert res <= 1e-12


def test_input_order(forms):
    syms = forms.inputs.symbols()
    assert len(syms) == 55
    assert [s.name for s in syms[:2]] == ["O_R_Torg_00", "O_R_Torg_01"]
    assert syms[9].name == "C0_00"
    assert syms[-2].name == "Part_R_sur_22"
    assert syms[-1].name == "sigma"
    for e in (forms.qa, forms.qb, forms.psi, forms.ab2, forms.disc, forms.axis_a_norm2):
        assert e.free_symbols <= set(syms)


def test_paper_route_psi_equation_holds_for_section_v(kernel):
    """Eq. 15 for Section V: Torg_R_Tbl[1, 2] = 0 for all joints, so the derived psi solves
    the paper's triangular equation (O_R_Torg^T Rz(psi) (Tbl_R_Part Part_R_sur)^T)[1, 2] = 0."""
    rng = np.random.default_rng(17)
    c = tb.table_constants(SECTION_V_DH, SECTION_V_FIXED)
    n = 1000
    O_R_Torg = random_rotation(rng, n)
    Tbl_R_Part = random_rotation(rng, n)
    a_part = rng.normal(size=(n, 3))
    a_part /= np.linalg.norm(a_part, axis=1, keepdims=True)
    S = np.array([_sur_frame(a, rng) for a in a_part])
    for sigma in (1.0, -1.0):
        _qa, _qb, psi, _ab2, disc, _axis = kernel(O_R_Torg, c, Tbl_R_Part, S, np.full(n, sigma))
        ok = disc < -1e-6
        assert ok.sum() > 100
        Rz = np.array([tb._rz(p) for p in psi])
        M = np.einsum("nji,njk,nlk->nil", O_R_Torg, Rz, Tbl_R_Part @ S)
        assert np.abs(M[ok, 1, 2]).max() <= 1e-12
