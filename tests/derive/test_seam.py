"""Seam and torch derivations (weldgen_derive.derivations.seam, .torch_frame): numeric checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from weldgen_derive.derivations import seam, torch_frame
from weldgen_derive.derivations.seam import LAM, R, Z

FD_TOL = 1e-8  # fourth-order central differences: truncation + round-off


def _bumpy() -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr, tuple[float, float]]:
    """A surface depending on r, alpha and z, with a seam on it (alpha past 2 pi)."""
    surface = R - 100 - 10 * sp.sin(3 * seam.ALPHA) - Z**2 / 2000
    alpha = LAM / 100
    z = 50 * sp.sin(LAM / 50)
    return surface, 100 + 10 * sp.sin(3 * alpha) + z**2 / 2000, alpha, z, (0.0, 900.0)


def _cone() -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr, tuple[float, float]]:
    """A cone whose material lies below ``z = 300 - r`` (the normal has +z)."""
    return Z - 300 + R, 200 + 50 * sp.sin(LAM), 3 * LAM, 100 - 50 * sp.sin(LAM), (0.0, 6.0)


CASES = {"paper": seam.paper_seam, "bumpy": _bumpy, "cone": _cone}


@pytest.fixture(scope="module")
def derived() -> dict[str, tuple[seam.SeamForms, tuple[float, float]]]:
    out = {}
    for name, make in CASES.items():
        surface, r, alpha, z, rng = make()
        out[name] = (seam.derive_seam(surface, r, alpha, z), rng)
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_seam_on_surface(derived, name):
    forms, (lam0, lam1) = derived[name]
    assert forms.surf_on_seam == 0
    assert seam.max_surface_residual(forms, lam0, lam1) <= 1e-9
    lam = np.linspace(lam0, lam1, 1001)
    dot = sp.lambdify(LAM, forms.normal_tangent_dot, modules="numpy")(lam)
    assert np.abs(dot).max() <= 1e-12


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize(
    "check",
    [seam.check_seam_tangent, seam.check_seam_normal, seam.check_seam_frame],
    ids=["tangent", "normal", "frame"],
)
def test_seam_checks(derived, name, check):
    forms, (lam0, lam1) = derived[name]
    assert check(forms, lam0, lam1, seed=1, n=1000) <= FD_TOL


@pytest.mark.parametrize("name", list(CASES))
def test_weave_point(derived, name):
    forms, (lam0, lam1) = derived[name]
    assert seam.check_weave(forms, lam0, lam1, delta_w=3.0, l_w=10.0, seed=2) <= FD_TOL * 3.0


@pytest.mark.parametrize("name", list(CASES))
def test_arc_length_matches_chord_length(derived, name):
    forms, (lam0, lam1) = derived[name]
    assert seam.check_arc_length(forms, lam0, lam1) <= 1e-10


def test_printed_eq54_is_wrong_for_the_spiral(derived):
    forms, (lam0, lam1) = derived["paper"]
    c = seam.arc_length_comparison(forms, lam0, lam1)
    assert c["derived"] == pytest.approx(2186.9501007877, abs=1e-9)
    assert abs(c["derived"] - c["polyline"]) <= 1e-9
    assert c["printed_eq54"] == pytest.approx(2013.2642594048, abs=1e-9)
    assert abs(c["printed_eq54"] - c["polyline"]) > 170.0


def test_speed_closed_form_for_the_spiral(derived):
    forms, _ = derived["paper"]
    k = 2 * sp.pi / 2000
    r = (LAM - 1000) ** 2 / 100**2 + 100
    expected = sp.sqrt(sp.diff(r, LAM) ** 2 + r**2 * k**2 + 1)
    assert sp.simplify(forms.speed - expected) == 0
    assert sp.simplify(forms.tangent_norm2 - expected**2) == 0


@pytest.mark.parametrize("name", ["paper", "bumpy", "cone"])
def test_surface_forms(name):
    surface, *_ = CASES[name]()
    center = np.array([150.0, 60.0, 400.0])
    assert seam.check_surface_forms(surface, center, 40.0, seed=3) <= FD_TOL


def test_normal_points_out_of_the_material(derived):
    forms, (lam0, lam1) = derived["paper"]
    lam = np.random.default_rng(4).uniform(lam0, lam1, 1000)
    f = sp.lambdify(LAM, [*forms.P, *forms.a_sur], modules="numpy")
    v = np.array([np.broadcast_to(e, lam.shape) for e in f(lam)]).T
    p, a = v[:, :3], v[:, 3:]
    radial = np.einsum("ij,ij->i", a[:, :2], p[:, :2])
    assert (radial > 0).all()  # away from the pipe axis: the material is inside
    surf = sp.lambdify((R, seam.ALPHA, Z), forms.surface, modules="numpy")
    for sign in (1.0, -1.0):
        q = p + sign * 0.1 * a
        value = surf(np.hypot(q[:, 0], q[:, 1]), np.arctan2(q[:, 1], q[:, 0]), q[:, 2])
        assert (np.sign(value) == sign).all()


def test_cone_normal_is_up(derived):
    forms, _ = derived["cone"]
    a = sp.lambdify(LAM, list(forms.a_sur), modules="numpy")(np.linspace(0, 6, 101))
    assert np.allclose(a[2], 1 / np.sqrt(2), atol=1e-15)


def test_eq8_relation_on_the_pipe():
    assert seam.check_eq8_pipe(seed=5) <= 1e-12


def test_faults_are_exposed():
    off = seam.derive_seam("r - 100", 100 + LAM / 1000, LAM / 100, LAM)
    assert off.surf_on_seam == LAM / 1000
    assert seam.max_surface_residual(off, 0.0, 10.0) == pytest.approx(0.01, rel=1e-12)
    wavy = seam.derive_seam("2*(r - 100)", 100 + LAM / 1000, LAM / 100, LAM)
    assert seam.max_surface_residual(wavy, 0.0, 10.0) == pytest.approx(0.01, rel=1e-12)
    raw = seam.max_surface_residual(wavy, 0.0, 10.0, as_distance=False)
    assert raw == pytest.approx(0.02, rel=1e-12)

    flat = seam.derive_seam("(r - 100)**2", 100, LAM / 100, LAM)
    assert sp.simplify(flat.grad_norm2) == 0

    stop = seam.derive_seam("r - 100", 100, 0, (LAM - 1) ** 3)
    assert sp.simplify(stop.tangent_norm2 - 9 * (LAM - 1) ** 4) == 0


def test_inputs_validated_and_rebound():
    with pytest.raises(ValueError, match="unknown symbol"):
        seam.derive_seam("r - q", LAM, LAM, LAM)
    with pytest.raises(ValueError, match="unknown symbol"):
        seam.derive_seam("r - 100", "100", "t", "lam")
    plain = seam.derive_seam("r - 100", "100", "lam/100", "lam")  # strings, non-real symbols
    assert plain.speed.free_symbols <= {LAM}
    with pytest.raises(dataclasses.FrozenInstanceError):
        plain.speed = sp.S.One  # type: ignore[misc]


@settings(max_examples=15, deadline=None)
@given(
    r0=st.floats(50.0, 500.0),
    slope=st.floats(-0.5, 0.5),
    turns=st.floats(0.2, 3.0),
    rise=st.floats(-300.0, 300.0),
)
def test_random_cone_seams(r0, slope, turns, rise):
    """Helices on random cones ``r = r0 + slope z``: all closed forms match FD."""
    assume(r0 + slope * rise >= 20.0)  # the seam must stay off the axis r = 0 (the apex)
    z = rise * LAM
    forms = seam.derive_seam(R - r0 - slope * Z, r0 + slope * z, 2 * sp.pi * turns * LAM, z)
    assert forms.surf_on_seam == 0
    for check in (seam.check_seam_tangent, seam.check_seam_normal, seam.check_seam_frame):
        assert check(forms, 0.0, 1.0, seed=6, n=1000) <= FD_TOL


# ------------------------------------------------------------------------- torch


def test_torch_checks():
    assert torch_frame.check_torch(seed=7, n=1000) <= 1e-12


def test_torch_straight_into_the_surface():
    T = torch_frame.sur_T_tool(0, 0, torch_frame.STICKOUT)
    assert T[:3, 2] == sp.Matrix([0, 0, -1])  # z_tool = -a_sur
    assert T[:3, 3] == sp.Matrix([0, 0, torch_frame.STICKOUT])  # tip above the weld point


def test_torch_tilt_is_a_drag_angle():
    b1 = sp.pi / 6
    T = torch_frame.sur_T_tool(b1, 0, 15)
    tip = np.array(T[:3, 3], dtype=float).ravel()
    z_tool = np.array(T[:3, 2], dtype=float).ravel()
    assert tip[1] > 0 and tip[2] > 0  # ahead along +o_sur, above the surface
    assert np.allclose(tip + 15 * z_tool, 0.0, atol=1e-14)
    assert np.arccos(abs(z_tool[2])) == pytest.approx(np.pi / 6, abs=1e-15)


def test_torch_axis_closed_form():
    z_tool = torch_frame.sur_R_tool()[:, 2]
    b1, b2 = torch_frame.BETA1, torch_frame.BETA2
    expected = sp.Matrix([sp.sin(b1) * sp.sin(b2), -sp.sin(b1) * sp.cos(b2), -sp.cos(b1)])
    assert sp.simplify(z_tool - expected) == sp.zeros(3, 1)
