"""The track redundancy (:mod:`.track`) generalised to the OPW class (:mod:`.opw`).

As in :mod:`.track`, the wrist centre in the arm base frame moves on the line
``p(d) = alpha + beta d`` (``|beta| = 1``) and the approach ``a_B`` is constant. Here
:class:`.track.LineSymbols`' ``d1`` is the OPW ``c1`` (the height of joint 2's axis) and
``a1``, ``b`` are the shoulder and lateral offsets; ``s1`` the shoulder branch.

What stays, what changes (each derived and asserted below):

* ``rho^2(d) = p_x^2 + p_y^2`` is the quadratic of :func:`.track.solve_t1`, unchanged:
  ``d_t1`` (``rho = delta1``) keeps its closed form for any arm of the class;
* ``H^2(d) = (X(d) - a1)^2 + Z(d)^2`` with ``X = s1 sqrt(rho^2 - b^2)`` and
  ``Z = p_z - c1`` (:func:`h_squared`), not a polynomial in ``d`` once ``a1 != 0``;
* ``a1 = 0`` (any ``b``, any track): ``H^2 = |p - c1 e3|^2 - b^2`` is quadratic:
  ``d_tb = -B/A`` as printed, and ``H = C`` is the paper's ``d_ta`` with ``C^2 -> C^2 + b^2``
  (:func:`no_shoulder_offset`), valid where ``rho(d) >= |b|`` (inside that cylinder the
  pose is out of reach and a root of the squared form is spurious);
* a horizontal track (``beta_z = 0``, any ``a1``, ``b``): ``Z`` is constant, ``H`` a
  function of ``rho`` alone, so every condition becomes a condition on ``rho``, and
  ``rho^2(d)`` is quadratic (:func:`horizontal_track`):
  ``H = C`` iff ``rho^2 = b^2 + (a1 +- sqrt(C^2 - Z^2))^2`` (the root with
  ``s1 X >= 0``); the stationary points of ``H^2`` are ``d_rho_min`` (``rho' = 0``) and
  ``rho^2 = a1^2 + b^2`` (``X = a1``: ``H = |Z|``, the least ``H`` of all, reached on the
  shoulder with ``s1 a1 > 0``), and the edge ``rho = |b|`` where the track crosses
  the unreachable cylinder; each ``d`` then follows from :func:`.track.solve_t1`'s
  closed form with ``delta1`` replaced by that ``rho``;
* a vertical track (``beta_x = beta_y = 0``): ``X`` is constant, ``H^2`` quadratic in ``d``
  (:func:`vertical_track`);
* otherwise (``a1 != 0`` and a track neither horizontal nor vertical): ``H = C`` and
  ``dH^2/dd = 0`` are, after squaring away the root, quartics in ``d``
  (:func:`general_track_quartics`, degree asserted) whose real roots include the other
  shoulder's; **only here does a bracketed root remain** (Brent on ``H(d) - C`` and on
  ``dH^2/dd``, bracketed by the quartic's real roots or by the track limits), as the
  paper already does for the wrist constraint ``cos q5(d)`` (:func:`cos_q5_along_track`,
  numeric for every arm).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from . import opw, track
from .track import LineSymbols

__all__ = [
    "OPWLineSymbols",
    "assert_h_squared_is_the_iks",
    "cos_q5_along_track",
    "general_track_quartics",
    "h_squared",
    "horizontal_track",
    "no_shoulder_offset",
    "vertical_track",
]


@dataclass(frozen=True)
class OPWLineSymbols:
    """:class:`.track.LineSymbols` (``d1`` = ``c1``) plus ``a1``, ``b`` and ``s1``."""

    ls: LineSymbols
    a1: sp.Symbol
    b: sp.Symbol
    s1: sp.Symbol

    @staticmethod
    def make() -> OPWLineSymbols:
        a1, b, s1 = sp.symbols("a1 b s1", real=True)
        return OPWLineSymbols(LineSymbols.make(), a1, b, s1)


def _require(identity: sp.Expr, what: str) -> None:
    e = sp.expand(identity)
    if not (e == 0 or sp.simplify(e) == 0):
        raise AssertionError(f"derivation step failed: {what} is not an identity")


def h_squared(s: OPWLineSymbols, d: sp.Expr | None = None) -> sp.Expr:
    """``H^2(d) = (s1 sqrt(rho^2 - b^2) - a1)^2 + (p_z - c1)^2`` (mm^2).

    :func:`assert_h_squared_is_the_iks` asserts that this is the OPW IK's own ``H^2``
    (:func:`.opw.opw_ik`) as a function of the wrist centre.
    """
    ls = s.ls
    p = ls.p(d)
    X = s.s1 * sp.sqrt(p[0] ** 2 + p[1] ** 2 - s.b**2)
    return (X - s.a1) ** 2 + (p[2] - ls.d1) ** 2


def assert_h_squared_is_the_iks(s: OPWLineSymbols) -> None:
    """:func:`h_squared`'s form is the OPW IK's own ``H^2`` (generic pieces) of ``W``."""
    osym, oik = opw.derived_opw_ik()
    Hsq = oik.flat(oik.H**2).replace(
        lambda e: isinstance(e, sp.Piecewise), lambda e: e.args[-1].expr
    )
    w = sp.symbols("w_x w_y w_z", real=True)
    on = {osym.T[i, 3]: w[i] for i in range(3)} | {osym.c4: 0}
    on |= {osym.a1: s.a1, osym.b: s.b, osym.c1: s.ls.d1, osym.s1: s.s1}
    Hsq_w = Hsq.xreplace(on).replace(
        lambda e: isinstance(e, sp.Max), lambda e: next(a for a in e.args if a != 0)
    )
    # h_squared itself, on the line through W with no direction (p(d) = W)
    at_w = {s.ls.alpha[i]: w[i] for i in range(3)} | {s.ls.beta[i]: 0 for i in range(3)}
    mine = h_squared(s).xreplace(at_w)
    # both in the radical r = sqrt(rho^2 - b^2); compare as polynomials in r
    r = sp.Symbol("r", positive=True)
    rad = sp.sqrt(w[0] ** 2 + w[1] ** 2 - s.b**2)
    diff = sp.together((Hsq_w - mine).xreplace({rad: r}).subs(s.s1**2, 1))
    num = sp.expand(sp.numer(diff)).subs(r**2, w[0] ** 2 + w[1] ** 2 - s.b**2)
    _require(sp.expand(num).subs(s.s1**2, 1), "H^2 of the track = H^2 of the OPW IK")


def no_shoulder_offset(s: OPWLineSymbols) -> dict[str, sp.Expr]:
    """``a1 = 0``: ``H^2(d) = |p - c1 e3|^2 - b^2``, quadratic; the paper's closed forms.

    Returns ``d_tb`` (eq. 39), ``Delta`` and both ``d_ta`` (eq. 40) with ``C^2 -> C^2 + b^2``,
    all asserted: ``H^2(d_ta) = C^2`` and ``dH^2/dd (d_tb) = 0`` (canonical reduction).
    """
    ls = s.ls
    Hsq0 = h_squared(s).subs(s.a1, 0)
    Hsq0 = sp.expand(Hsq0.subs(s.s1**2, 1))
    _require(Hsq0 - (track.h_squared(ls) - s.b**2), "a1 = 0: H^2 = |p - c1 e3|^2 - b^2")
    forms = track.derive_track_forms()
    Ceff = sp.sqrt(ls.C**2 + s.b**2)
    Delta = forms.ta.Delta.xreplace({ls.C: Ceff})
    d_ta = tuple(r.xreplace({ls.C: Ceff}) for r in forms.ta.d_ta)
    for k, r in enumerate(d_ta):
        res = track.reduce_root(Hsq0.subs(ls.d, r) - ls.C**2, sp.sqrt(Delta))
        _require(res, f"a1 = 0: H^2(d_ta[{k}]) = C^2")
    _require(sp.cancel(sp.diff(Hsq0, ls.d).subs(ls.d, forms.d_tb)), "a1 = 0: H^2'(d_tb) = 0")
    return {"d_tb": forms.d_tb, "Delta": Delta, "d_ta-": d_ta[0], "d_ta+": d_ta[1]}


def horizontal_track(s: OPWLineSymbols) -> dict[str, sp.Expr]:
    """``beta_z = 0``: every condition on ``H`` becomes a condition on ``rho``.

    Returns, with ``Z = alpha_z - c1``:

    * ``rho_ta+``, ``rho_ta-``: ``rho`` where ``H = C``, ``sqrt(b^2 + (a1 +- sqrt(C^2 - Z^2))^2)``
      (SymPy's roots of ``(X - a1)^2 + Z^2 = C^2`` in ``X``, then ``rho^2 = X^2 + b^2``);
      valid on shoulder ``s1`` where ``s1 (a1 +- sqrt(C^2 - Z^2)) >= 0``;
    * ``rho_tb``: ``sqrt(a1^2 + b^2)``, where ``X = a1`` and ``H = |Z|`` is least (SymPy's
      root of ``dH^2/d(rho^2) = 0``); the other stationary point is ``d_rho_min``; where
      the track enters the cylinder ``rho < |b|`` (out of reach) the least ``H`` of a
      shoulder may instead be on its edge ``rho_edge = |b|`` (``X = 0``, the shoulders
      meet): the minimum-``H`` candidates are ``d(rho_tb)`` (shoulder ``s1 a1 > 0``),
      ``d_rho_min`` and ``d(rho_edge)``;
    * ``d(rho)``: :func:`.track.solve_t1`'s two closed-form roots with ``delta1 -> rho``.
    """
    ls = s.ls
    Z = ls.alpha[2] - ls.d1
    horiz = {ls.beta[2]: 0}
    Hsq = h_squared(s).xreplace(horiz)
    u, X = sp.symbols("u X", real=True)  # u = rho^2
    p = ls.p()
    _require(sp.diff(p[2].xreplace(horiz), ls.d), "horizontal: p_z constant")
    Hsq_u = (s.s1 * sp.sqrt(u - s.b**2) - s.a1) ** 2 + Z**2
    _require(Hsq - Hsq_u.subs(u, p[0] ** 2 + p[1] ** 2).xreplace(horiz), "H^2 = h(rho^2)")
    roots_X = sp.solve(sp.Eq((X - s.a1) ** 2 + Z**2, ls.C**2), X)
    if len(roots_X) != 2:
        raise AssertionError(f"(X - a1)^2 + Z^2 = C^2 has {len(roots_X)} roots")
    root = sp.sqrt(ls.C**2 - Z**2)
    for sg in (1, -1):
        if not any(sp.simplify(rx - (s.a1 + sg * root)) == 0 for rx in roots_X):
            raise AssertionError("H = C: X = a1 +- sqrt(C^2 - Z^2) not among SymPy's roots")
    # dH^2/du = 0 (the root with s1^2 = 1): u = a1^2 + b^2.
    dh = sp.diff(Hsq_u, u).subs(s.s1**2, 1)
    sols = sp.solve(sp.Eq(sp.simplify(dh), 0), u)
    if not any(sp.simplify(v.subs(s.s1**2, 1) - (s.a1**2 + s.b**2)) == 0 for v in sols):
        raise AssertionError(f"dH^2/d(rho^2) = 0 at {sols}, not a1^2 + b^2")
    t1 = track.derive_track_forms().t1
    rho = sp.Symbol("rho", positive=True)
    d_of_rho = tuple(r.xreplace({ls.delta1: rho}) for r in t1.d_t1)
    return {
        "Z": Z,
        "rho_ta+": sp.sqrt(s.b**2 + (s.a1 + root) ** 2),
        "rho_ta-": sp.sqrt(s.b**2 + (s.a1 - root) ** 2),
        "rho_tb": sp.sqrt(s.a1**2 + s.b**2),
        "rho_edge": sp.sqrt(s.b**2),
        "d_rho_min": t1.d_rho_min,
        "rho": rho,
        "d(rho)-": d_of_rho[0],
        "d(rho)+": d_of_rho[1],
    }


def vertical_track(s: OPWLineSymbols) -> dict[str, sp.Expr]:
    """``beta_x = beta_y = 0``: ``X`` is constant and ``H^2`` quadratic in ``d``.

    ``d_tb = (c1 - alpha_z)/beta_z``, ``d_ta = d_tb +- sqrt(C^2 - (X - a1)^2)/|beta_z|``
    (asserted: ``H^2(d_ta) = C^2``, ``dH^2/dd (d_tb) = 0``).
    """
    ls = s.ls
    vert = {ls.beta[0]: 0, ls.beta[1]: 0}
    Hsq = h_squared(s).xreplace(vert)
    X = s.s1 * sp.sqrt(ls.alpha[0] ** 2 + ls.alpha[1] ** 2 - s.b**2)
    bz = ls.beta[2]
    d_tb = (ls.d1 - ls.alpha[2]) / bz
    root = sp.sqrt(ls.C**2 - (X - s.a1) ** 2)
    _require(sp.diff(Hsq, ls.d).subs(ls.d, d_tb), "vertical: H^2'(d_tb) = 0")
    out = {"d_tb": d_tb}
    for sg, name in ((1, "d_ta+"), (-1, "d_ta-")):
        d_ta = d_tb + sg * root / bz
        _require(sp.expand(Hsq.subs(ls.d, d_ta) - ls.C**2), f"vertical: H^2({name}) = C^2")
        out[name] = d_ta
    return out


def general_track_quartics(s: OPWLineSymbols) -> dict[str, sp.Poly]:
    """``H = C`` and ``dH^2/dd = 0`` with the root squared away: quartics in ``d``.

    With ``u = rho^2(d)`` (quadratic), ``Z = p_z(d) - c1`` (linear):
    ``H = C`` iff ``2 a1 X = u - b^2 + a1^2 + Z^2 - C^2``, squared:
    ``(u - b^2 + a1^2 + Z^2 - C^2)^2 - 4 a1^2 (u - b^2) = 0``;
    ``dH^2/dd = 0`` iff ``X (u' + 2 Z Z') = a1 u'``, squared:
    ``(u - b^2)(u' + 2 Z Z')^2 - a1^2 u'^2 = 0``. Both asserted of degree 4 (generic
    ``a1``, ``beta``), both shoulders' roots together: a bracketed root remains.
    """
    ls = s.ls
    p = ls.p()
    u = p[0] ** 2 + p[1] ** 2
    Z = p[2] - ls.d1
    ta = (u - s.b**2 + s.a1**2 + Z**2 - ls.C**2) ** 2 - 4 * s.a1**2 * (u - s.b**2)
    du, dZ = sp.diff(u, ls.d), sp.diff(Z, ls.d)
    tb = (u - s.b**2) * (du + 2 * Z * dZ) ** 2 - s.a1**2 * du**2
    # Each is the product of the two shoulders' conditions: check against H^2 itself.
    Hp, Hm = (h_squared(s).subs(s.s1, sg) for sg in (1, -1))
    prod = sp.expand((Hp - ls.C**2) * (Hm - ls.C**2))
    _require(prod - sp.expand(ta), "H = C quartic = (H+^2 - C^2)(H-^2 - C^2)")
    out = {"H = C": sp.Poly(sp.expand(ta), ls.d), "dH^2/dd = 0": sp.Poly(sp.expand(tb), ls.d)}
    for name, poly in out.items():
        if poly.degree() != 4:
            raise AssertionError(f"{name}: degree {poly.degree()}, not 4")
    return out


def cos_q5_along_track() -> tuple[
    opw.OPWSymbols, LineSymbols, sp.Matrix, dict[tuple[int, int], sp.Expr]
]:
    """``cos q5(d)`` per ``(s1, s3)``: the OPW IK's ``cos_q5`` at ``W = p(d)`` and a
    symbolic approach ``a_B`` (its flange origin ``p(d) + c4 a_B``), generic pieces.

    Returns the IK symbols, the line symbols, ``a_B`` (3x1 symbols) and the four forms,
    in the IK's parameters and the line's ``alpha, beta, d``. Solved numerically
    (bracketed) as in the paper (eqs. 48-49).
    """
    osym, oik = opw.derived_opw_ik()
    ls = LineSymbols.make()
    aB = sp.Matrix(sp.symbols("a_B_x a_B_y a_B_z", real=True))
    W = ls.p()
    on = {osym.T[i, 3]: W[i] + osym.c4 * aB[i] for i in range(3)}
    on |= {osym.T[i, 2]: aB[i] for i in range(3)}
    base = oik.flat(oik.cos_q5).replace(
        lambda e: isinstance(e, sp.Piecewise), lambda e: e.args[-1].expr
    )
    forms = {
        (s1, s3): base.subs({osym.s1: s1, osym.s3: s3, osym.s5: 1}).xreplace(on)
        for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1))
    }
    return osym, ls, aB, forms
