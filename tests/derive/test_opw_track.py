"""The OPW track forms (derive/derivations/opw_track.py) judged by the test's own geometry.

``H`` is recomputed here as the distance from the wrist centre to joint 2's axis, with
joint 1's angle from the arm-plane condition solved in ``tan(q1/2)`` (never the
derivation's closed form).
"""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
import sympy as sp
from weldgen_derive.derivations import opw_track as ot


@pytest.fixture(scope="module")
def syms() -> ot.OPWLineSymbols:
    return ot.OPWLineSymbols.make()


def H_geometric(W: np.ndarray, a1: float, b: float, c1: float, s1: int) -> float:
    """Distance from ``W`` to joint 2's axis on shoulder ``s1``; NaN where out of reach.

    Joint 1's angle solves ``-sin q wx + cos q wy = b`` (the wrist centre in the arm
    plane, b along joint 2's axis) with ``s1 (cos q wx + sin q wy) > 0``, found as the
    real roots of a quadratic in ``tan(q/2)``.
    """

    # tan(q/2) = t: (-wy - b) t^2 - 2 wx t + (wy - b) = 0 (Weierstrass substitution)
    for t in np.roots([-W[1] - b, -2 * W[0], W[1] - b]):
        if abs(t.imag) > 1e-12:
            continue
        q = 2 * np.arctan(t.real)
        X = np.cos(q) * W[0] + np.sin(q) * W[1]
        if s1 * X > 0:
            o = np.array([a1 * np.cos(q), a1 * np.sin(q), c1])
            axis = np.array([-np.sin(q), np.cos(q), 0.0])
            return float(np.linalg.norm(np.cross(W - o, axis)))
    return float("nan")


def _f(s: ot.OPWLineSymbols, expr: sp.Expr, extra=()):
    ls = s.ls
    args = [*ls.alpha, *ls.beta, ls.d1, ls.C, s.a1, s.b, s.s1, *extra]
    return sp.lambdify(args, expr, "math")


def test_h_squared_is_the_iks(syms):
    ot.assert_h_squared_is_the_iks(syms)


def test_h_squared_is_the_distance_to_joint_2s_axis(syms):
    """h_squared along random lines equals the test's own distance to joint 2's axis."""
    f = _f(syms, ot.h_squared(syms), extra=(syms.ls.d,))
    rng = np.random.default_rng(4)
    checked = 0
    for _ in range(200):
        alpha, beta = rng.uniform(-900, 900, 3), rng.uniform(-1, 1, 3)
        d1, C = rng.uniform(200, 700), 1000.0
        a1, b, s1 = rng.uniform(-250, 250), rng.uniform(-120, 120), int(rng.choice((1, -1)))
        d = rng.uniform(-500, 500)
        W = alpha + beta * d
        if W[0] ** 2 + W[1] ** 2 <= b**2 + 1.0:
            continue
        want = H_geometric(W, a1, b, d1, s1) ** 2
        assert abs(f(*alpha, *beta, d1, C, a1, b, s1, d) - want) <= 1e-7 * max(1.0, want)
        checked += 1
    assert checked >= 150


def test_no_shoulder_offset_closed_forms(syms):
    forms = ot.no_shoulder_offset(syms)
    f_ta = [_f(syms, forms[k]) for k in ("d_ta-", "d_ta+")]
    f_tb = _f(syms, forms["d_tb"])
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(200):
        alpha = rng.uniform(-1500, 1500, 3)
        beta = rng.normal(size=3)
        beta /= np.linalg.norm(beta)
        c1, C, b = rng.uniform(300, 700), rng.uniform(500, 1200), rng.uniform(-150, 150)
        args = (*alpha, *beta, c1, C, 0.0, b, 1)
        d_tb = f_tb(*args)
        ds = np.linspace(d_tb - 3000, d_tb + 3000, 201)
        Hs = [H_geometric(alpha + beta * d, 0.0, b, c1, 1) for d in ds]
        if np.isfinite(Hs[len(ds) // 2]):  # d_tb reachable: the least H is there
            assert np.nanmin(Hs) >= Hs[len(ds) // 2] - 1e-9
        try:
            d_ta = [f(*args) for f in f_ta]
        except ValueError:  # H = C out of the track's reach
            continue
        for d in d_ta:
            W = alpha + beta * d
            if W[0] ** 2 + W[1] ** 2 < b**2:  # rho < |b|: a root of the squared form only
                continue
            for s1 in (1, -1):
                assert abs(H_geometric(alpha + beta * d, 0.0, b, c1, s1) - C) <= 1e-6
        checked += 1
    assert checked >= 50


def test_horizontal_track_conditions_on_rho(syms):
    forms = ot.horizontal_track(syms)
    rho = forms["rho"]
    d_of = [_f(syms, forms[k], (rho,)) for k in ("d(rho)-", "d(rho)+")]
    r_ta = [_f(syms, forms[k]) for k in ("rho_ta+", "rho_ta-")]
    r_tb = _f(syms, forms["rho_tb"])
    r_edge = _f(syms, forms["rho_edge"])
    d_min = _f(syms, forms["d_rho_min"])
    rng = np.random.default_rng(2)
    hits = 0
    for _ in range(80):
        a1, b = rng.uniform(-300, 300), rng.uniform(-150, 150)
        c1, C = rng.uniform(300, 700), rng.uniform(500, 1200)
        alpha = np.append(rng.uniform(-1500, 1500, 2), rng.uniform(0, 1500))
        th = rng.uniform(-np.pi, np.pi)
        beta = np.array([np.cos(th), np.sin(th), 0.0])
        args = (*alpha, *beta, c1, C, a1, b)
        for s1 in (1, -1):
            for f in r_ta:
                try:
                    R = f(*args, s1)
                    ds = [g(*args, s1, R) for g in d_of]
                except ValueError:
                    continue
                Z = alpha[2] - c1
                root = np.sqrt(max(C**2 - Z**2, 0.0))
                X_star = a1 + (root if f is r_ta[0] else -root)
                if s1 * X_star < 0:
                    continue  # this root belongs to the other shoulder
                for d in ds:
                    assert abs(H_geometric(alpha + beta * d, a1, b, c1, s1) - C) <= 1e-6
                    hits += 1
            # minimum H along the track
            grid = np.linspace(-4000, 4000, 401) + d_min(*args, s1)
            Hs = np.array([H_geometric(alpha + beta * d, a1, b, c1, s1) for d in grid])
            if np.all(np.isnan(Hs)):
                continue
            try:
                cands = [g(*args, s1, r_tb(*args, s1)) for g in d_of] if s1 * a1 > 0 else []
            except ValueError:
                cands = []
            cands.append(d_min(*args, s1))
            with contextlib.suppress(ValueError):
                cands += [g(*args, s1, r_edge(*args, s1)) for g in d_of]
            Hc = [H_geometric(alpha + beta * d, a1, b, c1, s1) for d in cands]
            assert np.nanmin(Hc) <= np.nanmin(Hs) + 1e-6
    assert hits >= 100


def test_vertical_track(syms):
    forms = ot.vertical_track(syms)
    f = {k: _f(syms, v) for k, v in forms.items()}
    rng = np.random.default_rng(3)
    for _ in range(100):
        a1, b = rng.uniform(-300, 300), rng.uniform(-150, 150)
        c1, C = rng.uniform(300, 700), rng.uniform(500, 1200)
        alpha = rng.uniform(-1200, 1200, 3)
        beta = np.array([0.0, 0.0, rng.choice([-1.0, 1.0])])
        for s1 in (1, -1):
            args = (*alpha, *beta, c1, C, a1, b, s1)
            try:
                ds = [f["d_ta+"](*args), f["d_ta-"](*args)]
            except ValueError:
                continue
            for d in ds:
                assert abs(H_geometric(alpha + beta * d, a1, b, c1, s1) - C) <= 1e-6


def test_general_track_quartic_holds_both_shoulders(syms):
    quartics = ot.general_track_quartics(syms)
    ls = syms.ls
    coeffs = [sp.lambdify([*ls.alpha, *ls.beta, ls.d1, ls.C, syms.a1, syms.b], c, "math")
              for c in quartics["H = C"].all_coeffs()]  # fmt: skip
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(100):
        a1, b = rng.uniform(50, 300) * rng.choice([-1, 1]), rng.uniform(-150, 150)
        c1, C = rng.uniform(300, 700), rng.uniform(500, 1200)
        alpha = rng.uniform(-1200, 1200, 3)
        beta = rng.normal(size=3)
        beta /= np.linalg.norm(beta)
        args = (*alpha, *beta, c1, C, a1, b)
        roots = np.roots([c(*args) for c in coeffs])
        for d in roots[np.abs(roots.imag) < 1e-9].real:
            W = alpha + beta * d
            if W[0] ** 2 + W[1] ** 2 < b**2:
                continue
            gaps = [abs(H_geometric(W, a1, b, c1, s1) - C) for s1 in (1, -1)]
            assert np.nanmin(gaps) <= 1e-5
            found += 1
    assert found >= 50


def test_cos_q5_along_track_forms():
    osym, ls, aB, forms = ot.cos_q5_along_track()
    assert len(forms) == 4
    allowed = {*ls.alpha, *ls.beta, ls.d, *aB, *osym.params, osym.L3, osym.eps_len}
    allowed |= {osym.eps_ang, osym.q1_free, osym.q4_free}
    for f in forms.values():
        assert f.free_symbols <= allowed
