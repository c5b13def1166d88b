"""The track derivation (derive/derivations/track.py) and its kernels (derive/groups/track.py).

Symbolic: the KKT identities and second-order classification of eqs. 36-42, the shoulder
quadratic of eqs. 43-47, and the reduction to the paper's printed forms (eqs. 29-58).
Numeric: both generated kernels on both backends against an independent computation,
plus hypothesis properties over random tracks and wrist centres.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from weldgen_derive.derivations import track as tr
from weldgen_derive.derivations.dh import rot_z
from weldgen_derive.groups import track as kt

D1 = 1000.0
EPS_LEN = 1e-9


@pytest.fixture(scope="module")
def forms() -> tr.TrackForms:
    return tr.derive_track_forms()


@pytest.fixture(scope="module")
def findings() -> dict[str, tr.PaperFinding]:
    return tr.paper_track_special_case()


@pytest.fixture(scope="module")
def findings_sigma_minus() -> dict[str, tr.PaperFinding]:
    return tr.paper_track_special_case(sigma=-1, n=500)


# ------------------------------------------------------------------------- symbolic


def test_kkt_identities_vanish(forms):
    identities = tr.kkt_identities(forms)
    assert {"phi(d_ta[0])", "phi(d_ta[1])", "dH2/dd(d_tb)", "rho^2(d_t1[1]) - delta1^2"} <= set(
        identities
    )
    assert all(v == 0 for v in identities.values()), identities


def test_second_order_closed_forms(forms):
    root = sp.sqrt(forms.ta.Delta)
    for name, (value, closed) in tr.second_order(forms).items():
        assert tr.reduce_root(value - closed, root) == 0, name


def test_lagrange_multiplier_and_factors(forms):
    ls = forms.ls
    lam, _, (phi_d, stationary) = forms.fonc
    assert sp.expand(phi_d - tr.phi(ls)) == 0
    assert sp.expand(stationary - sp.diff(tr.h_squared(ls), ls.d) / 2) == 0
    assert lam.shape == (3, 1)


def test_quadratic_coefficients_and_discriminants(forms):
    ls = forms.ls
    A, B, G = forms.quad
    assert sp.expand(tr.h_squared(ls) - (A * ls.d**2 + 2 * B * ls.d + G)) == 0
    t1 = forms.t1
    (ax, ay, _) = ls.alpha
    G_xy = ax**2 + ay**2
    assert sp.expand(t1.disc1 - (t1.B_xy**2 - t1.A_xy * (G_xy - ls.delta1**2))) == 0
    assert sp.cancel(forms.ta.Delta - (forms.d_tb**2 - (G - ls.C**2) / A)) == 0


def _line_samples(rng: np.random.Generator, n: int) -> np.ndarray:
    alpha = rng.uniform(-2500, 2500, (n, 3))
    beta = rng.normal(size=(n, 3))
    beta /= np.linalg.norm(beta, axis=1, keepdims=True)
    return np.column_stack([alpha, beta, np.full(n, D1), rng.uniform(300, 1500, n)])


def test_minima_of_f_on_a_grid(forms):
    """f = phi^2/2 is smallest at d_ta when Delta >= 0 and at d_tb when Delta < 0."""
    ls = forms.ls
    args = [*ls.alpha, *ls.beta, ls.d1, ls.C]
    d_tb = sp.lambdify(args, forms.d_tb)
    Delta = sp.lambdify(args, forms.ta.Delta)
    f = sp.lambdify([*args, ls.d], tr.objective(ls))
    rng = np.random.default_rng(7)
    seen = set()
    for row in _line_samples(rng, 300):
        tb, De = d_tb(*row), Delta(*row)
        half = np.sqrt(abs(De)) + 500
        grid = np.linspace(tb - 3 * half, tb + 3 * half, 20001)
        best = grid[np.argmin(f(*row, grid))]
        want = tb + np.sign(best - tb) * np.sqrt(De) if De >= 0 else tb
        assert abs(best - want) <= 2 * (grid[1] - grid[0]), (row, De)
        seen.add(De >= 0)
    assert seen == {True, False}


# ------------------------------------------------------------- the paper's special case


def test_paper_reading_is_upright_and_horizontal():
    ps = tr.PaperSymbols.make()
    c, s = sp.cos(ps.theta_z), sp.sin(ps.theta_z)
    R_o, o, u = tr.track_of_transform(sp.Mul(*tr.paper_frames(ps)), ps.d_t)
    assert sp.simplify(R_o - rot_z(ps.theta_z)) == sp.zeros(3, 3)
    assert sp.simplify(u - sp.Matrix([-s, c, 0])) == sp.zeros(3, 1)
    assert sp.simplify(o - ps.a_q * sp.Matrix([c, s, 0])) == sp.zeros(3, 1)
    _, _, u_lit = tr.track_of_transform(sp.Mul(*tr.paper_frames_literal(ps)), ps.d_t)
    assert u_lit == sp.Matrix([0, 0, 1])


AGREE = ["eq29", "eq30", "eq38b", "eq39", "eq40", "eq42", "eq44-45", "eq47", "eq56"]
CORRECTED = ["eq57 corrected", "eq58 radicand corrected"]
DIFFER = [
    "eq37",
    "eq40[x'<0]",
    "eq57",
    "eq58 centre",
    "eq58 radicand",
    "eq58 radicand [a_q = 0]",
    "eq28 literal",
]


@pytest.mark.parametrize("key", AGREE + CORRECTED)
def test_paper_equations_that_agree(findings, key):
    assert findings[key].residual <= 1e-9, findings[key]


@pytest.mark.parametrize("key", DIFFER)
def test_paper_equations_with_typos(findings, key):
    f = findings[key]
    assert f.residual >= 1e-3, f
    assert not f.verdict.startswith("agrees"), f


def test_paper_exact_reductions(findings):
    """The general d_tb, Delta, d_t1 reduce *symbolically* to the (corrected) print."""
    for key in ("eq56", "eq57 corrected", "eq58 radicand corrected", "eq47", "eq30", "eq29"):
        assert findings[key].residual == 0.0, key


def test_paper_sigma_minus_flips_eq56_and_fixes_eq58_centre(findings_sigma_minus):
    f = findings_sigma_minus
    assert f["eq56"].residual == pytest.approx(2.0, abs=1e-9)  # printed = -derived
    assert f["eq58 centre"].residual == 0.0
    assert f["eq57 corrected"].residual == 0.0
    assert f["eq58 radicand"].residual >= 1e-3


# ------------------------------------------------------------------------- kernels


def test_kernel_check_on_each_backend(kernels):
    """The derive-time check (independent NumPy reference), run on the shipped kernels."""
    residuals = kt.check(kernels)
    assert max(residuals.values()) <= kt.TOLERANCE, residuals


def test_backends_agree():
    from weldgen.kernels import library

    c, n = library("c"), library("numpy")
    rng = np.random.default_rng(3)
    tk = kt._random_track(rng, kind=0)
    args = (tk.P_w, tk.a_w, tk.R_o, tk.o, tk.u, tk.C, tk.delta1)
    for x, y in zip(c.track_solve(*args), n.track_solve(*args), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-9)
    args = (tk.P_w, tk.a_w, tk.d0, tk.R_o, tk.o, tk.u, EPS_LEN)
    for x, y in zip(c.track_eval(*args), n.track_eval(*args), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)


def _rot(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_status_flags(kernels):
    R, o = np.eye(3), np.zeros(3)
    P = np.array([[500.0, 300.0, 1200.0]])
    a = np.array([[0.0, 0.0, 1.0]])
    cases = {  # axis -> bits that must be set / clear
        (0.0, 0.0, 1.0): (4, 8),  # along z_B: rho constant
        (0.0, 0.0, 0.0): (8, 0),  # degenerate axis
        (1.0, 0.0, 0.0): (0, 12),
    }
    for u, (on, off) in cases.items():
        *_, status = kernels.track_solve(P, a, R, o, np.array(u), 1000.0, 100.0)
        assert status[0] & on == on and status[0] & off == 0, (u, status)
    far = np.array([[0.0, 5000.0, 1000.0]])  # H_min = 5000 > C along an x track
    *_, status = kernels.track_solve(far, a, R, o, np.array([1.0, 0, 0]), 1000.0, 100.0)
    assert status[0] & 1  # Delta < 0: H = C out of reach


finite = st.floats(-1.0, 1.0, allow_nan=False)
coords = st.floats(-3000.0, 3000.0, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(
    q=st.lists(finite, min_size=4, max_size=4),
    uv=st.lists(finite, min_size=3, max_size=3),
    o=st.lists(coords, min_size=3, max_size=3),
    P=st.lists(coords, min_size=3, max_size=3),
    av=st.lists(finite, min_size=3, max_size=3),
    C=st.floats(300.0, 1500.0),
    delta1=st.floats(10.0, 500.0),
    d=st.floats(-4000.0, 4000.0),
)
def test_track_properties(kernels, q, uv, o, P, av, C, delta1, d):
    q, uv, av = np.array(q), np.array(uv), np.array(av)
    assume(np.linalg.norm(q) > 0.1 and np.linalg.norm(uv) > 0.1 and np.linalg.norm(av) > 0.1)
    R, u, a = _rot(q), uv / np.linalg.norm(uv), av / np.linalg.norm(av)
    o, P = np.array(o), np.array([P])
    alpha, beta, d_tb, _, d_ta, H_min, _, d_t1, a_B, status = kernels.track_solve(
        P, a[None], R, o, u, C, delta1
    )
    scale = 1.0 + np.abs(P - o).sum() + abs(d) + D1 + C

    def at(dd: float) -> tuple[np.ndarray, float, float, np.ndarray]:
        p, H, rho, cos5 = kernels.track_eval(P, a[None], np.array([dd]), R, o, u, EPS_LEN)
        return p[0], float(H[0]), float(rho[0]), cos5[0]

    p, H, _, cos5 = at(d)
    assert np.abs(p - (alpha[0] + beta[0] * d)).max() <= 1e-12 * scale  # eq. 44
    assert H_min[0] - 1e-12 * scale <= H  # d_tb minimises H
    assert at(float(d_tb[0]))[1] == pytest.approx(H_min[0], abs=1e-12 * scale)
    if status[0] & 1:
        assert H_min[0] >= C - 1e-9 * scale
    else:
        for k in range(2):
            assert at(float(d_ta[0, k]))[1] == pytest.approx(C, abs=1e-11 * scale)
    if not status[0] & 6:
        for k in range(2):
            assert at(float(d_t1[0, k]))[2] == pytest.approx(delta1, abs=1e-11 * scale)
    elif status[0] & 2:
        assert at(d)[2] >= delta1 - 1e-9 * scale
    # cos theta5 along the track is the arm's own measure at (p(d), a_B).
    if H > 1.0:
        _, _, cos5_arm = kernels.arm_measures(p[None], a_B, EPS_LEN)
        np.testing.assert_allclose(cos5, cos5_arm[0], atol=1e-12)
