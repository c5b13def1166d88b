"""Equal arc-length sampling (src/weldgen/planning/arc_length.py) and weave projection."""

from __future__ import annotations

from collections.abc import Callable
from itertools import pairwise

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate
from weldgen_derive.derivations import seam

from weldgen.errors import SeamSpeedError
from weldgen.planning.arc_length import ArcLength, arc_length, sample_equal_arc_length
from weldgen.planning.weave import project_along_normal

K = 2 * np.pi / 2000
QUAD = {"epsabs": 1e-13, "epsrel": 1e-14, "limit": 500}


def spiral_speed(lam: np.ndarray) -> np.ndarray:
    """ds/dlam of the paper's spiral (eqs. 52-53), coded by hand."""
    r = (lam - 1000) ** 2 / 100**2 + 100
    dr = 2 * (lam - 1000) / 100**2
    return np.sqrt(dr**2 + (r * K) ** 2 + 1)


def circle_speed(lam: np.ndarray) -> np.ndarray:
    """r = 100, alpha = lam + sin(lam)/2, z = 0: non-uniform speed, length 200 pi exactly."""
    return 100 * (1 + 0.5 * np.cos(lam))


def _segment_lengths(speed, lam: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        return np.array([integrate.quad(speed, a, b, **QUAD)[0] for a, b in pairwise(lam)])


def test_spiral_total_length_matches_quad():
    total = arc_length(spiral_speed, 0.0, 2000.0).total
    ref = integrate.quad(spiral_speed, 0.0, 2000.0, epsabs=1e-11, epsrel=1e-13, limit=500)[0]
    assert abs(total - ref) <= 1e-9
    assert total == pytest.approx(2186.9501007877, abs=1e-9)


def test_spiral_speed_from_the_derivation_agrees():
    surface, r, alpha, z, (lam0, lam1) = seam.paper_seam()
    forms = seam.derive_seam(surface, r, alpha, z)
    speed = sp.lambdify(seam.LAM, forms.speed, modules="numpy")
    lam = np.linspace(lam0, lam1, 1001)
    assert np.abs(speed(lam) - spiral_speed(lam)).max() <= 1e-14
    assert abs(arc_length(speed, lam0, lam1).total - arc_length(spiral_speed, 0, 2000).total) < 1e-9


def test_circle_exact_length():
    assert abs(arc_length(circle_speed, 0.0, 2 * np.pi).total - 200 * np.pi) <= 1e-9


@pytest.mark.parametrize(
    ("speed", "lam1", "spacing"),
    [(spiral_speed, 2000.0, 2.0), (spiral_speed, 2000.0, 7.3), (circle_speed, 2 * np.pi, 1.7)],
)
def test_samples_are_spacing_apart(speed, lam1, spacing):
    lam, s = sample_equal_arc_length(speed, 0.0, lam1, spacing)
    total = arc_length(speed, 0.0, lam1).total
    assert lam[0] == 0.0 and s[0] == 0.0
    assert np.all(np.diff(lam) > 0)
    assert np.array_equal(s, spacing * np.arange(s.size))
    assert 0.0 <= total - s[-1] < spacing
    assert np.abs(_segment_lengths(speed, lam) - spacing).max() <= 1e-9
    assert np.abs(arc_length(speed, 0.0, lam1).s(lam) - s).max() <= 1e-10


def test_exactly_divisible_length_keeps_the_end_point():
    spacing = 200 * np.pi / 100
    lam, s = sample_equal_arc_length(circle_speed, 0.0, 2 * np.pi, spacing)
    assert lam.size == s.size == 101
    assert lam[-1] == pytest.approx(2 * np.pi, abs=1e-12)


def test_constant_speed_given_as_scalar():
    lam, s = sample_equal_arc_length(lambda lam: 4.0, 1.0, 3.0, 0.5)
    assert np.allclose(lam, 1.0 + s / 4.0, atol=1e-12, rtol=0)
    assert s[-1] == 8.0


@pytest.mark.parametrize(
    ("speed", "lam0", "lam1", "spacing", "match"),
    [
        (circle_speed, 1.0, 1.0, 1.0, "empty"),
        (circle_speed, 2.0, 1.0, 1.0, "empty"),
        (circle_speed, 0.0, np.inf, 1.0, "finite"),
        (circle_speed, 0.0, 1.0, 0.0, "spacing"),
        (circle_speed, 0.0, 1.0, -2.0, "spacing"),
        (circle_speed, 0.0, 1.0, np.nan, "spacing"),
        (lambda lam: lam, 0.0, 1.0, 0.1, "stops"),  # zero at the start
        (lambda lam: np.abs(lam - 0.3), 0.0, 1.0, 0.1, "stops"),  # a cusp inside
        (lambda lam: np.where(lam > 0.7, np.nan, 1.0), 0.0, 1.0, 0.1, "not finite"),
    ],
)
def test_errors(speed, lam0, lam1, spacing, match):
    with pytest.raises(ValueError, match=match):
        sample_equal_arc_length(speed, lam0, lam1, spacing)


#: Hypothesis strategies of a wavy seam (see :func:`_sample_wavy`) on ``lam`` in [0, lam1].
WAVY = {"r": st.floats(10.0, 500.0), "ecc": st.floats(0.0, 0.9), "lam1": st.floats(0.5, 12.0)}


def _sample_wavy(
    r: float, ecc: float, lam1: float, spacing: Callable[[float], float]
) -> tuple[ArcLength, float, np.ndarray, np.ndarray]:
    """The arc length of a wavy seam, speed ``r (1 + ecc cos 3 lam)`` (mm per unit of lam)
    on [0, lam1], sampled at ``spacing(exact length)`` mm.

    Asserts that the samples' arc lengths, recomputed (to 1e-10) and exact
    (``r (lam + ecc sin(3 lam) / 3)``, to 2e-9), are ``s``, both relative to
    ``max(1, length / 1000 mm)``. Returns the arc length, the exact length (mm) and the
    samples ``lam, s``.
    """

    def speed(lam: np.ndarray) -> np.ndarray:
        return r * (1 + ecc * np.cos(3 * lam)) + 0.0 * lam

    def exact_s(lam):
        return r * (lam + ecc * np.sin(3 * lam) / 3)

    exact = exact_s(lam1)
    al = arc_length(speed, 0.0, lam1)
    lam, s = al.sample(spacing(exact))
    scale = max(1.0, exact / 1e3)
    assert np.abs(al.s(lam) - s).max() <= 1e-10 * scale
    assert np.abs(exact_s(lam) - s).max() <= 2e-9 * scale
    return al, exact, lam, s


@settings(max_examples=25, deadline=None)
@given(**WAVY, spacing=st.floats(0.3, 40.0))
def test_random_speeds(r, ecc, lam1, spacing):
    al, exact, _lam, s = _sample_wavy(r, ecc, lam1, lambda _length: spacing)
    assert abs(al.total - exact) <= 1e-9 * max(1.0, exact / 1e3)
    assert s.size == int(np.floor((exact + 1e-10) / spacing)) + 1


def test_weave_projection_on_the_pipe():
    surface, r, alpha, z, (lam0, lam1) = seam.paper_seam()
    forms = seam.derive_seam(surface, r, alpha, z)
    F_sym, grad_sym = seam.surface_forms(surface)
    F_xyz = sp.lambdify((seam.X, seam.Y, seam.Z), F_sym, modules="numpy")
    g_xyz = sp.lambdify((seam.X, seam.Y, seam.Z), list(grad_sym), modules="numpy")

    def F(p):
        return F_xyz(p[:, 0], p[:, 1], p[:, 2])

    def gradF(p):
        return np.stack([np.broadcast_to(v, p.shape[:1]) for v in g_xyz(*p.T)], -1)

    rng = np.random.default_rng(21)
    lam = rng.uniform(lam0, lam1, 1000)
    s = rng.uniform(0, 100, 1000)
    weave = sp.lambdify(
        (seam.LAM, seam.S, seam.DELTA_W, seam.L_W), list(seam.weave_point(forms)), "numpy"
    )
    p_w = np.stack(weave(lam, s, 4.0, 10.0), -1)
    a_fn = sp.lambdify(seam.LAM, list(forms.a_sur), "numpy")
    a = np.stack([np.broadcast_to(v, lam.shape) for v in a_fn(lam)], -1)
    x_w = 4.0 * np.sin(2 * np.pi * s / 10.0)
    p_on, t, g_on = project_along_normal(lambda q: (F(q), gradF(q)), p_w, a)
    np.testing.assert_array_equal(g_on, gradF(p_on))
    g = np.linalg.norm(gradF(p_on), axis=-1)
    assert np.abs(F(p_on) / g).max() <= 1e-10
    # eq. 13 is first order: the correction is second order in x_w (curvature <= 1/100 mm)
    assert np.all(np.abs(t) <= x_w**2 / 100 + 1e-12)
    assert np.abs(t).max() > 1e-3  # ... but not zero: the tangent-plane point is off the pipe


def test_projection_rejects_a_tangent_direction():
    def F(p):
        return p[:, 2]

    def gradF(p):
        return np.tile([0.0, 0.0, 1.0], (p.shape[0], 1))

    with pytest.raises(ValueError, match="tangent"):
        project_along_normal(
            lambda q: (F(q), gradF(q)), np.array([[0.0, 0.0, 1.0]]), np.array([[1.0, 0.0, 0.0]])
        )


# --- The chained inversion of long, finely sampled seams (ArcLength.lam) ----------------


def _count_newton(monkeypatch) -> list[int]:
    """Record how many targets each call of the plain Newton inversion gets."""
    sizes: list[int] = []
    newton = ArcLength._lam_newton

    def counting(self, target, tol, max_iter):
        sizes.append(target.size)
        return newton(self, target, tol, max_iter)

    monkeypatch.setattr(ArcLength, "_lam_newton", counting)
    return sizes


def _quad_s(speed, lam0: float, lam: np.ndarray) -> np.ndarray:
    """s at ascending ``lam`` by scipy's quad, from piece to piece (independent of the
    Gauss-Legendre panels of arc_length); its own error is about 1e-14 mm a piece."""
    edges = np.concatenate([[lam0], lam])
    return np.cumsum(_segment_lengths(speed, edges))


def bump_speed(lam: np.ndarray) -> np.ndarray:
    """A narrow fast stretch (6x the speed over ~0.01 of [0, 1]): the panels refine there."""
    return 1.0 + 5.0 * np.exp(-(((lam - 0.63) / 0.004) ** 2)) + 0.0 * lam


@pytest.mark.parametrize(
    ("speed", "lam1", "spacing"),
    [(spiral_speed, 2000.0, 0.05), (circle_speed, 2 * np.pi, 0.01), (bump_speed, 1.0, 1e-5)],
)
def test_dense_samples_are_spacing_apart_by_quad(speed, lam1, spacing, monkeypatch):
    newton = _count_newton(monkeypatch)
    al = arc_length(speed, 0.0, lam1)
    lam, s = al.sample(spacing)
    assert s.size > 30_000 and np.all(np.diff(lam) > 0)
    # every sample, against the GL-20 s of the panels ...
    assert np.abs(al.s(lam) - s).max() <= 1e-10
    # ... and a subset (every anchor-group boundary and random samples) against quad
    rng = np.random.default_rng(5)
    idx = np.unique(np.concatenate([np.arange(0, s.size, 64), rng.integers(1, s.size, 300)]))
    idx = idx[idx > 0]
    err = np.abs(_quad_s(speed, 0.0, lam[idx]) - s[idx])
    assert err.max() <= 1e-10 + idx.size * 1e-14
    # the chained inversion took them: Newton had the anchors and a few others only
    assert sum(newton) <= s.size / 20


def test_bump_falls_back_to_newton_where_the_sums_are_poor(monkeypatch):
    newton = _count_newton(monkeypatch)
    al = arc_length(bump_speed, 0.0, 1.0)
    lam, s = al.sample(1e-4)  # intervals too long for the error bound in the bump
    assert np.abs(al.s(lam) - s).max() <= 1e-10
    assert s.size / 64 + 2 < sum(newton) < s.size / 2
    assert np.abs(_segment_lengths(bump_speed, lam) - 1e-4).max() <= 2e-10


@pytest.mark.parametrize(
    ("spacing", "chained"), [(0.3, True), (2.0, True), (5.0, True), (7.3, False)]
)
def test_coarser_spacings_agree_with_plain_newton(spacing, chained, monkeypatch):
    """Whichever path a sample takes (chain, its Newton step, plain Newton), s(lam) is
    the target within tol, and lam the plain Newton's to the Newton residual.  At 7.3 mm
    the error bounds reject every chained sample: all of them are Newton's."""
    al = arc_length(spiral_speed, 0.0, 2000.0)
    s = np.minimum(spacing * np.arange(int(al.total // spacing) + 1), al.total)
    newton = _count_newton(monkeypatch)
    lam = al.lam(s)
    assert (sum(newton) < s.size) == chained  # some samples not inverted by Newton
    plain = al._lam_newton(s, 1e-10, 200)[0]
    assert np.abs(al.s(lam) - s).max() <= 1e-10
    assert np.abs(lam - plain).max() <= 2e-10 / spiral_speed(lam).min()


def test_unsorted_targets_are_inverted_by_newton(monkeypatch):
    al = arc_length(circle_speed, 0.0, 2 * np.pi)
    s = np.linspace(0.0, al.total, 5000)
    perm = np.random.default_rng(1).permutation(s.size)
    newton = _count_newton(monkeypatch)
    lam = al.lam(s[perm])
    assert newton == [s.size]
    assert np.abs(al.s(lam) - s[perm]).max() <= 1e-10
    assert np.abs(lam - al.lam(s)[perm]).max() <= 2e-10 / 50


def test_speed_bad_only_at_chain_nodes_falls_back_to_newton(monkeypatch):
    """The chain's node array is the only 3-D one: a speed NaN there (never where the
    plain Newton evaluates) sends every sample to Newton, which does not raise."""

    def picky(lam):
        return np.full(lam.shape, np.nan) if lam.ndim == 3 else circle_speed(lam)

    al = arc_length(picky, 0.0, 2 * np.pi)
    newton = _count_newton(monkeypatch)
    lam, s = al.sample(0.01)
    assert newton[-1] == s.size
    assert np.abs(arc_length(circle_speed, 0.0, 2 * np.pi).s(lam) - s).max() <= 1e-10


def test_speed_error_in_the_chain_names_the_lam_newton_names():
    """A speed that is not finite where Newton evaluates it raises the same error from
    the chained path as from the plain Newton inversion of every target."""
    good = arc_length(circle_speed, 0.0, 2 * np.pi)

    def broken(lam):
        return np.where((lam > 3.0) & (lam < 3.1), np.nan, circle_speed(lam))

    al = ArcLength(speed=broken, edges=good.edges, cum=good.cum)  # panels of the good one
    s = np.linspace(0.0, al.total, 10_000)
    with pytest.raises(SeamSpeedError) as chained:
        al.lam(s)
    with pytest.raises(SeamSpeedError) as plain:
        al._lam_newton(s, 1e-10, 200)
    assert str(chained.value) == str(plain.value) and "not finite" in str(plain.value)


@settings(max_examples=25, deadline=None)
@given(**WAVY, count=st.integers(200, 20_000))
def test_random_speeds_finely_sampled(r, ecc, lam1, count):
    """The chained inversion (ascending targets, more than 128) against the exact s."""
    _al, _exact, lam, _s = _sample_wavy(r, ecc, lam1, lambda length: length / count)
    assert np.all(np.diff(lam) > 0)
