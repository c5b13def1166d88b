"""The WV15 (:mod:`.arm`) as the special case of the OPW class (:mod:`.opw`).

The WV15's DH table (Table 1: ``d1, a2, d4``, offsets 0, signs +1) is in the class with
``a1 = a2_opw = b = c4 = 0``, ``c1 = d1``, ``c2 = a2``, ``c3 = d4`` and the joint map
``q_opw = sign q - offset`` with ``sign = (1, -1, -1, 1, 1, 1)`` and
``offset = (0, -pi/2, pi/2, pi, 0, pi)`` (:data:`WV15_JOINT_MAP`): the WV15's joint 2 axis
points along ``-y_b`` of the OPW base (``alpha1 = +pi/2``), and at the WV15's zero the
upper arm is horizontal where the OPW zero has it vertical. :func:`wv15_chain_identity`
asserts it: the OPW chain with these parameters and this map is the WV15's chain
(:mod:`.arm`), as a matrix identity in the joint symbols.

Branches: the OPW shoulder sign is the WV15's (``X = s1 rho`` in both); the OPW elbow
sign ``sign(sin(q3_opw + psi3))`` is minus the WV15's ``sign(cos theta3)``
(``q3_opw = -theta3 - pi/2``, ``psi3 = 0``); the wrist signs agree (``theta5 = q5_opw``).

:func:`wv15_reduction_residuals` judges the reduction: ``H^2``, ``rho^2``, ``cos theta5``
(per shoulder/elbow branch), ``C = (a2 + d4)/2`` and ``sin theta3 = 1/2`` at ``H = C`` as
symbolic identities in the WV15's own symbols ``d1, a2, d4`` and the pose entries (each
residual exactly 0 when SymPy proves the identity), and ``theta1..theta6`` of all eight
branches numerically (the largest wrapped angle difference over seeded random poses and
random ``d1, a2, d4``; the singular pieces excluded).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

import numpy as np
import sympy as sp

from . import arm, opw
from .dh import dh_frames_numeric

__all__ = [
    "WV15_BRANCH_OF_OPW",
    "WV15_JOINT_MAP",
    "wv15_chain_identity",
    "wv15_opw_substitution",
    "wv15_reduction_residuals",
]

#: OPW branch ``(s1, s3, s5)`` -> the WV15 branch with the same joint values.
WV15_BRANCH_OF_OPW: dict[tuple[int, int, int], tuple[int, int, int]] = {
    (s1, s3, s5): (s1, -s3, s5) for s1, s3, s5 in opw.BRANCHES
}

#: ``(signs, offsets)`` of the WV15 in the OPW class: ``theta = sign (q_opw + offset)``.
WV15_JOINT_MAP: tuple[tuple[int, ...], tuple[sp.Expr, ...]] = (
    (1, -1, -1, 1, 1, 1),
    (sp.S.Zero, -sp.pi / 2, sp.pi / 2, sp.pi, sp.S.Zero, sp.pi),
)


def wv15_opw_substitution(osym: opw.OPWSymbols, asym: arm.ArmSymbols) -> dict[sp.Symbol, sp.Expr]:
    """The OPW parameters of the WV15 in the WV15's symbols (and the same pose entries)."""
    sub: dict[sp.Symbol, sp.Expr] = {
        osym.a1: 0, osym.a2: 0, osym.b: 0, osym.c4: 0,
        osym.c1: asym.d1, osym.c2: asym.a2, osym.c3: asym.d4, osym.L3: asym.d4,
    }  # fmt: skip
    sub |= {osym.T[i, j]: asym.T[i, j] for i in range(4) for j in range(4)}
    sub |= {osym.eps_len: asym.eps_len, osym.eps_ang: asym.eps_ang}
    return sub


def wv15_chain_identity() -> sp.Matrix:
    """``0_T_6`` of the OPW chain at ``q_opw = sign theta - offset`` (:data:`WV15_JOINT_MAP`)
    with the WV15's parameters, minus the WV15's own ``0_T_6(theta)``; asserted to be the
    zero matrix (returned, for a report row).

    Raises
    ------
    AssertionError
        An entry is not identically zero (the map or the parameters are wrong).
    """
    osym, asym = opw.OPWSymbols.make(), arm.ArmSymbols.make()
    signs, offsets = WV15_JOINT_MAP
    q_opw = [s * t - o for s, t, o in zip(signs, asym.q, offsets, strict=True)]
    sub = {k: v for k, v in wv15_opw_substitution(osym, asym).items() if k in osym.params}
    T_opw = opw.forward_kinematics(osym)[-1].xreplace(sub)
    T_opw = T_opw.xreplace(dict(zip(osym.q, q_opw, strict=True)))
    diff = (T_opw - arm.forward_kinematics(asym)[-1]).applyfunc(
        lambda e: sp.simplify(sp.expand_trig(sp.expand(e)))
    )
    if diff != sp.zeros(4, 4):
        raise AssertionError(f"the WV15's joint map does not give the WV15's chain: {diff}")
    return diff


def _generic(expr: sp.Expr) -> sp.Expr:
    """``expr`` with every ``Piecewise`` replaced by its last (non-singular) piece."""
    return sp.sympify(expr).replace(
        lambda e: isinstance(e, sp.Piecewise), lambda e: e.args[-1].expr
    )


def _identity_residual(expr: sp.Expr) -> float:
    """0.0 when SymPy proves ``expr = 0``, else NaN (the numeric rows then judge it)."""
    e = sp.simplify(sp.radsimp(sp.expand(expr)))
    return 0.0 if e == 0 else float("nan")


def _radicals(e: sp.Expr) -> set[sp.Pow]:
    return {p for p in e.atoms(sp.Pow) if p.exp.is_Rational and p.exp.q == 2}


def _radical_identity_residual(e_opw: sp.Expr, e_arm: sp.Expr, asym: arm.ArmSymbols) -> float:
    """0.0 when ``e_opw = e_arm`` is an identity in the generic (reachable) region.

    Each form has two radicals: ``rho = sqrt(px^2 + py^2)`` and its elbow root (``sqrt(D)``
    or ``sqrt(cos^2 theta3)``, ``D = 4 a2^2 d4^2 cos^2 theta3``). They become symbols ``r``
    and ``k`` (after ``Max(0, x) -> x``: the reachable region), the
    difference's numerator a polynomial in ``r, k``, reduced by ``r^2 = px^2 + py^2`` and
    ``k^2 = cos^2 theta3``: every coefficient must cancel.
    """
    T, d1, a2, d4 = asym.T, asym.d1, asym.a2, asym.d4
    rho_sq = T[0, 3] ** 2 + T[1, 3] ** 2
    Hsq = rho_sq + (T[2, 3] - d1) ** 2
    k_sq = ((a2 + d4) ** 2 - Hsq) * (Hsq - (a2 - d4) ** 2) / (4 * a2**2 * d4**2)
    r, k = sp.symbols("r k", positive=True)

    def demax(e: sp.Expr) -> sp.Expr:
        return e.replace(
            lambda x: isinstance(x, sp.Max), lambda x: next(a for a in x.args if a != 0)
        )

    D = sp.expand(4 * a2**2 * d4**2 * k_sq)

    def to_symbols(e: sp.Expr) -> sp.Expr:
        m = {}
        for p in _radicals(e):
            n = int(p.exp * 2)
            base = sp.expand(p.base)  # inner radicals squared away
            if sp.factor(base / rho_sq) == 1:
                m[p] = r**n
            elif sp.factor(base / D) == 1:
                m[p] = (2 * a2 * d4 * k) ** n
            elif sp.factor(base / k_sq) == 1:
                m[p] = k**n
            else:
                return sp.nan
        return e.xreplace(m)

    diff = to_symbols(demax(e_opw)) - to_symbols(demax(e_arm))
    if diff.has(sp.nan):
        return float("nan")
    num = sp.expand(sp.numer(sp.together(diff)))
    reduced = sum(
        c * rho_sq ** (i // 2) * r ** (i % 2) * k_sq ** (j // 2) * k ** (j % 2)
        for (i, j), c in sp.Poly(num, r, k).terms()
    )
    coeffs = sp.Poly(sp.expand(reduced), r, k).coeffs()
    return 0.0 if all(sp.cancel(sp.together(c)) == 0 for c in coeffs) else float("nan")


def _sign_sub(
    osym: opw.OPWSymbols, asym: arm.ArmSymbols, s1: int, s3: int
) -> tuple[dict[sp.Symbol, int], dict[sp.Symbol, int]]:
    """The OPW branch ``(s1, s3, +)`` and the WV15's of the same joint values (two
    dicts: the two derivations name their signs alike)."""
    wb = WV15_BRANCH_OF_OPW[(s1, s3, 1)]
    return (
        dict(zip((osym.s1, osym.s3, osym.s5), (s1, s3, 1), strict=True)),
        dict(zip((asym.s1, asym.s3, asym.s5), wb, strict=True)),
    )


@cache
def _derived() -> tuple[opw.OPWSymbols, opw.OPWIK, arm.ArmSymbols, arm.ArmIK]:
    osym, oik = opw.derived_opw_ik()
    asym, aik = arm.derived_ik()
    return osym, oik, asym, aik


def _symbolic_rows(osym, oik, asym, aik) -> dict[str, float]:
    sub = wv15_opw_substitution(osym, asym)
    out: dict[str, float] = {}
    Hsq_opw = _generic(oik.flat(oik.H**2)).xreplace(sub)
    Hsq_arm = _generic(aik.H**2)
    for s1 in (1, -1):
        so, sa = _sign_sub(osym, asym, s1, 1)
        out[f"H^2 [s1={s1:+d}]"] = _identity_residual(Hsq_opw.subs(so) - Hsq_arm.subs(sa))
    rho_opw = _generic(oik.flat(oik.rho**2)).xreplace(sub)
    out["rho^2"] = _identity_residual(rho_opw - _generic(aik.rho**2))
    c5_opw = _generic(oik.flat(oik.cos_q5)).xreplace(sub)
    c5_arm = _generic(aik.cos_q5)
    for s1 in (1, -1):
        for s3 in (1, -1):
            so, sa = _sign_sub(osym, asym, s1, s3)
            out[f"cos theta5 [opw s1={s1:+d} s3={s3:+d}]"] = _radical_identity_residual(
                c5_opw.subs(so), c5_arm.subs(sa), asym
            )
    C_opw = opw.class_lengths(osym)["C"].xreplace(sub)
    out["C = (a2 + d4)/2"] = _identity_residual(C_opw - (asym.a2 + asym.d4) / 2)
    # H = C with a2 = d4: the OPW elbow solution's own (cos q3, sin q3) (the bindings
    # cos3n, sin3n at H^2 = C^2), through the WV15's joint map, gives sin theta3 = 1/2 on
    # both elbows (eq. 22: 30 and 150 deg).
    named = {sym.name.removeprefix("ik_"): (sym, e) for sym, e in oik.bindings}
    def at_C(e: sp.Expr) -> sp.Expr:  # the WV15's parameters, then a2 = d4
        return e.xreplace(sub).xreplace({asym.d4: asym.a2})

    Hsq_C = at_C(C_opw**2)
    reach_C = sp.simplify(at_C(named["reach"][1].xreplace({named["Hsq"][0]: Hsq_C})))
    known = {named["Hsq"][0]: Hsq_C, named["rootD"][0]: sp.sqrt(reach_C)}
    cq = at_C(named["cos3n"][1].xreplace(known))
    sq = at_C(named["sin3n"][1].xreplace(known))
    sign3, off3 = WV15_JOINT_MAP[0][2], WV15_JOINT_MAP[1][2]
    norm = sp.sqrt(cq**2 + sq**2)
    sin_theta3 = sign3 * (sq * sp.cos(off3) + cq * sp.sin(off3)) / norm
    for s3 in (1, -1):
        out[f"H = C: sin theta3 = 1/2 (a2 = d4) [opw s3={s3:+d}]"] = _identity_residual(
            sin_theta3.subs(osym.s3, s3) - sp.Rational(1, 2)
        )
    return out


def _lambdify_staged(bindings, inputs: Sequence[sp.Symbol], outputs):
    steps, known = [], list(inputs)
    for s, e in bindings:
        steps.append(sp.lambdify(known, e, "math"))
        known.append(s)
    final = sp.lambdify(known, outputs, "math")

    def run(*vals):
        vals = list(vals)
        with np.errstate(divide="ignore", invalid="ignore"):
            for f in steps:
                vals.append(f(*vals))
            return final(*vals)

    return run


def _numeric_rows(osym, oik, asym, aik, seed: int, n: int) -> dict[str, float]:
    """Largest wrapped |theta_i(WV15) - sign_i (q_opw_i + offset_i)| per joint."""
    rng = np.random.default_rng(seed)
    br = opw.opw_ik_branches(osym, oik)
    signs, offsets = WV15_JOINT_MAP
    offs = [float(o) for o in offsets]
    o_in = [*list(osym.T[:3, :]), *osym.params, osym.L3, osym.eps_len, osym.eps_ang]
    o_in += [osym.q1_free, osym.q4_free]
    f_opw = _lambdify_staged(br.bindings, o_in, [list(q) for q in br.q] + [list(br.status)])
    a_in = [*list(asym.T[:3, :]), asym.d1, asym.a2, asym.d4, asym.s1, asym.s3, asym.s5]
    a_in += [asym.eps_len, asym.eps_ang]
    f_arm = sp.lambdify(a_in, [*aik.q, aik.status], "math", cse=True)
    worst = np.zeros(6)
    compared = 0
    wrap = lambda x: -((-x + np.pi) % (2 * np.pi) - np.pi)  # noqa: E731
    for _ in range(n):
        d1, a2, d4 = rng.uniform(300, 1500, 3)
        # A random reachable pose, from the WV15's own chain; the OPW parameters
        # a1 = a2 = b = c4 = 0, c1 = d1, c2 = a2, c3 = d4 (L3 = d4), the WV15's joint map.
        q = rng.uniform(-np.pi, np.pi, 6)
        T = _wv15_fk(q, d1, a2, d4)
        vals = [*T[:3, :].ravel(), 0.0, 0.0, 0.0, d1, a2, d4, 0.0, d4, 1e-9, 1e-12]
        out = f_opw(*vals, -offs[0], -offs[3])
        for b, (s1, s3, s5) in enumerate(opw.BRANCHES):
            if int(out[8][b]) & dict(opw.IK_STATUS_BITS)["OUT_OF_REACH"]:
                continue
            q_opw = np.array([float(v) for v in out[b]])
            theta = np.array(signs) * (q_opw + np.array(offs))
            wb = WV15_BRANCH_OF_OPW[(s1, s3, s5)]
            ref = f_arm(*T[:3, :].ravel(), d1, a2, d4, *wb, 1e-9, 1e-12)
            worst = np.maximum(worst, np.abs(wrap(theta - np.array(ref[:6], dtype=float))))
            compared += 1
    rows = {f"theta{i + 1} (numeric)": float(worst[i]) for i in range(6)}
    return rows | {"branches compared (numeric)": float(compared)}


def _wv15_fk(q: np.ndarray, d1: float, a2: float, d4: float) -> np.ndarray:
    """The WV15's chain (Table 1), numerically, for the residual samples."""
    h = np.pi / 2
    rows = np.array(
        [[h, 0, d1, 0], [0, a2, 0, 0], [-h, 0, 0, 0], [h, 0, d4, 0], [-h, 0, 0, 0], [0, 0, 0, 0]]
    )
    return dh_frames_numeric(rows, q)[-1]


def wv15_reduction_residuals(seed: int = 20261220, n: int = 200) -> dict[str, float]:
    """Residuals of the OPW forms against the WV15's (:mod:`.arm`), for a REPORT row.

    Symbolic rows are 0.0 when SymPy proves the identity (NaN if it cannot); the
    ``theta_i`` rows are the largest wrapped angle differences (rad) over ``n`` seeded
    random poses and random ``d1, a2, d4`` on every reachable branch, and
    ``branches compared`` counts those branches (at most ``8 n``).
    """
    osym, oik, asym, aik = _derived()
    chain = float(max(abs(e) for e in wv15_chain_identity()))  # raises unless all are 0
    return (
        {"0_T_6 (OPW chain, WV15 map) - 0_T_6 (WV15)": chain}
        | _symbolic_rows(osym, oik, asym, aik)
        | _numeric_rows(osym, oik, asym, aik, seed, n)
    )
