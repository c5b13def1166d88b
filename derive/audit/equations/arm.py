"""Audit rows of the arm: eqs. 16-24, 48 and the appendix.

The findings of :mod:`weldgen_derive.derivations.arm`, collected and judged; residuals
over seeded poses of the WV15 (Table 1), angles wrapped to ``(-pi, pi]``.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ...derivations import arm
from ...derivations import track as tr
from ...derivations.verify import wrap_angle
from ...groups.arm import dh_fk_numeric, wv15_rows
from ..evidence import Evidence, Row
from ._common import PAIRS2, PAIRS4, SEED, N, latex_eq, latex_of

__all__ = ["arm_rows"]


@cache
def _arm_poses() -> tuple[np.ndarray, np.ndarray]:
    q = np.random.default_rng(SEED).uniform(-np.pi, np.pi, (N, 6))
    return q, dh_fk_numeric(q, wv15_rows())


def _arm_numbers(sym: arm.ArmSymbols) -> dict[sp.Symbol, int]:
    return {sym.d1: arm.WV15["d1"], sym.a2: arm.WV15["a2"], sym.d4: arm.WV15["d4"]}


def _arm_eval(exprs: list[sp.Expr], s1: int, s3: int, s5: int = 1) -> list[np.ndarray]:
    """Evaluate expressions in the pose entries on the report's poses for one branch."""
    sym, _ = arm.derived_ik()
    _, T = _arm_poses()
    nums = _arm_numbers(sym) | {sym.s1: s1, sym.s3: s3, sym.s5: s5}
    args = [*list(sym.T), sym.eps_len, sym.eps_ang]
    f = sp.lambdify(args, [sp.sympify(e).subs(nums) for e in exprs], modules="numpy", cse=True)
    cols = [T[:, i, j] for i in range(4) for j in range(4)]
    with np.errstate(all="ignore"):
        return [np.broadcast_to(np.asarray(v, float), (N,)) for v in f(*cols, 1e-9, 1e-12)]


def _appendix_symbols() -> dict[str, sp.Symbol]:
    return {k: sp.Symbol(k) for k in ("H_1", "H_2", "xi_1", "xi_D", "eta_D", "xi_23", "eta_23")}


def _eq18_printed(H1: np.ndarray, H2: np.ndarray, root_sign: float) -> np.ndarray:
    a2, d4 = arm.WV15["a2"], arm.WV15["d4"]
    Hs = H1**2 + H2**2
    X = a2**2 - d4**2 - Hs
    return np.arctan2(X, root_sign * np.sqrt(4 * d4**2 * Hs - X**2)) + np.arctan2(H2, H1)


def _arm_geometry() -> dict[str, np.ndarray]:
    """Per pose: H1, H2 with the derived theta1 per shoulder branch, the triangle angle A."""
    q, T = _arm_poses()
    rows = wv15_rows()
    p = T[:, :3, 3]
    shoulder = np.array([0.0, 0.0, arm.WV15["d1"]])
    elbow = dh_fk_numeric(q[:, :2], rows[:2])[:, :3, 3]
    u, v = elbow - p, shoulder - p
    cosA = (u * v).sum(-1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
    H = np.linalg.norm(v, axis=-1)
    a2, d4 = arm.WV15["a2"], arm.WV15["d4"]
    omega = (d4**2 + H**2 - a2**2) / (2 * d4 * H)
    return {"p": p, "cosA": cosA, "omega": omega}


def arm_rows() -> list[Row]:
    """Eqs. 16-24, 48 and the appendix (cos theta5 in Cartesian terms)."""
    sym, ik = arm.derived_ik()
    d1, a2, d4 = sym.d1, sym.a2, sym.d4
    T = sym.T
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    q, Tn = _arm_poses()
    poses = "seeded random poses FK(q) of the WV15"

    # eq. 16
    T06 = arm.forward_kinematics(sym)[-1]
    f_fk = sp.lambdify(sym.q, list(T06.subs(_arm_numbers(sym))), modules="numpy", cse=True)
    fk = np.stack([np.broadcast_to(e, (N,)) for e in f_fk(*q.T)], -1).reshape(N, 4, 4)
    fk_res = (np.abs(fk - Tn) / np.maximum(1.0, np.abs(Tn))).max(axis=(1, 2))

    # eqs. 17-18, 48 and the appendix, per branch
    theta1, theta23, cos5 = {}, {}, {}
    app, app_printed, eq48 = {}, {}, {}
    H1, H2, Hsq = sym.s1 * sp.sqrt(px**2 + py**2), pz - d1, None
    Hsq = H1**2 + H2**2
    xiD = Hsq + d4**2 - a2**2
    etaD = sym.s3 * sp.sqrt(4 * d4**2 * Hsq - xiD**2)
    xi23, eta23 = H1 * etaD + H2 * xiD, H2 * etaD - H1 * xiD
    xi1 = px * T[0, 2] + py * T[1, 2]
    eq48_expr = (xi1 * eta23 - a2 * xi23) / (2 * d4 * Hsq * H1)
    eq48_fixed = (xi1 * eta23 - T[2, 2] * H1 * xi23) / (2 * d4 * Hsq * H1)
    neg48 = {}
    for s1 in (1, -1):
        for s3 in (1, -1):
            vals = _arm_eval(
                [
                    ik.q[0],
                    ik.q[1] + ik.q[2],
                    ik.cos_q5,
                    arm.cos_theta5_appendix(sym),
                    sp.re(arm.cos_theta5_appendix(sym, as_printed=True)),
                    eq48_expr,
                    eq48_fixed,
                    sp.atan2(eta23, xi23),
                ],
                s1,
                s3,
            )
            theta1[s1], theta23[s1, s3], cos5[s1, s3] = vals[0], vals[1], vals[2]
            app[s1, s3], app_printed[s1, s3], eq48[s1, s3] = vals[3], vals[4], vals[5]
            neg48[s1, s3] = vals[6] + vals[2]
            theta23["app", s1, s3] = wrap_angle(vals[7] - vals[1])
    p = Tn[:, :3, 3]
    H1_num = {s: np.cos(theta1[s]) * p[:, 0] + np.sin(theta1[s]) * p[:, 1] for s in (1, -1)}
    H2_num = p[:, 2] - arm.WV15["d1"]
    res18 = [wrap_angle(_eq18_printed(H1_num[s], H2_num, 1.0) - theta23[s, 1]) for s in (1, -1)]
    res18_all = [
        wrap_angle(_eq18_printed(H1_num[s1], H2_num, s3) - theta23[s1, s3])
        for s1 in (1, -1)
        for s3 in (1, -1)
    ]
    branches = [(s1, s3) for s1 in (1, -1) for s3 in (1, -1)]
    # the printed eta_D: a real value only where 4 d4^2 H >= xi_D^2
    Hs_num = np.linalg.norm(p - [0.0, 0.0, arm.WV15["d1"]], axis=-1) ** 2
    xiD_num = Hs_num + arm.WV15["d4"] ** 2 - arm.WV15["a2"] ** 2
    real = 4 * arm.WV15["d4"] ** 2 * np.sqrt(Hs_num) - xiD_num**2 >= 0
    printed_app = np.concatenate(
        [np.where(real, app_printed[b] - cos5[b], np.nan) for b in branches]
    )
    geo = _arm_geometry()

    # eqs. 19-22: H^2 = a2^2 + d4^2 - 2 a2 d4 sin(theta3), derived from the chain
    H_sym = sp.Symbol("H", positive=True)
    sin3 = (a2**2 + d4**2 - H_sym**2) / (2 * a2 * d4)
    p_fk = T06[:3, 3]
    H1_fk = sp.cos(sym.q[0]) * p_fk[0] + sp.sin(sym.q[0]) * p_fk[1]
    Hsq_fk = sp.trigsimp(sp.expand(H1_fk**2 + (p_fk[2] - d1) ** 2))
    cos3_sq = sp.factor(1 - sin3**2)
    omega = (d4**2 + H_sym**2 - a2**2) / (2 * d4 * H_sym)
    omega_m1 = (H_sym - a2 - d4) * (H_sym + a2 - d4) / (2 * d4 * H_sym)
    C = (a2 + d4) / 2
    wv = _arm_numbers(sym)
    s = _appendix_symbols()
    compact23 = sp.atan2(s["eta_23"], s["xi_23"])
    app_display = (-s["xi_1"] * s["eta_23"] + T[2, 2] * s["xi_23"] * s["H_1"]) / (
        2 * d4 * s["H_1"] * (s["H_1"] ** 2 + s["H_2"] ** 2)
    )
    defs = (
        rf"H_1 = s_1\sqrt{{{latex_of(px**2 + py**2)}}},\ H_2 = {latex_of(pz - d1)},\ "
        rf"\xi_1 = {latex_of(xi1)},\ \xi_D = {latex_of(xiD.subs(Hsq, sp.Symbol('H^2')))},\ "
        rf"\eta_D = s_3\sqrt{{4 d_4^2 H^2 - \xi_D^2}},\ "
        r"\xi_{23} = H_1\eta_D + H_2\xi_D,\ \eta_{23} = H_2\eta_D - H_1\xi_D"
    )
    theta5 = sp.Symbol("theta5", real=True)
    rng = np.random.default_rng(SEED)
    th5, dl5 = rng.uniform(-np.pi / 2, np.pi / 2, N), rng.uniform(0.0, np.pi / 2, N)
    wrist_printed = (np.abs(th5) >= dl5) != (np.abs(np.cos(th5)) <= dl5)
    wrist_fixed = (np.abs(th5) >= dl5) != (np.abs(np.cos(th5)) <= np.cos(dl5))
    return [
        Row(
            "16",
            "WV15 forward kinematics",
            "16",
            latex_eq("{}^{B}p_{6}", sp.simplify(p_fk)),
            "agrees",
            "Standard DH with Table 1 (d1 = a2 = d4 = 1000 mm); the flange origin p is the "
            "wrist centre (shown; it depends on θ1..θ3 only, which partitions the IK). The "
            "full 4x4 product is emitted as the kernel arm_fk.",
            Evidence.numeric(
                fk_res, "relative, entries of B_T_6", "seeded q against the DH product"
            ),
            derivations=(arm.forward_kinematics,),
        ),
        Row(
            "17",
            "θ1",
            "17",
            latex_eq(r"\theta_1", ik.q[0]),
            "agrees",
            "On the shoulder branch s1 = +1 the derived θ1 is atan2(p_y, p_x); the other "
            "branch (s1 = -1) is θ1 + π. ρ = sqrt(p_x² + p_y²) < ε is the shoulder "
            "singularity (θ1 free, eq. 23).",
            Evidence.numeric(
                wrap_angle(np.arctan2(Tn[:, 1, 3], Tn[:, 0, 3]) - theta1[1]), "rad", poses
            ),
            derivations=(arm.arm_ik,),
        ),
        Row(
            "18",
            "θ23 = θ2 + θ3",
            "18",
            r"\theta_{23} = " + latex_of(compact23) + r",\quad " + defs,
            "agrees",
            "The printed atan2 arguments are (-ξ_D, +η_D): atan2(-ξ_D, η_D) + atan2(H2, H1) "
            "= atan2(η23, ξ23), the derived θ2 + θ3 (the IK solves cos θ23 = ξ23/(2 d4 H²), "
            "sin θ23 = η23/(2 d4 H²) from a 2x2 linear system). The print is the elbow "
            "branch s3 = +1 (cos θ3 ≥ 0); the other branch takes the root with sgn3, as the "
            "appendix's η_D (corrected evidence). H1 = c1 p_x + s1 p_y as printed.",
            Evidence.numeric(np.concatenate(res18), "rad", PAIRS2),
            Evidence.numeric(np.concatenate(res18_all), "rad", PAIRS4),
            "sgn3 on the square root (both elbow branches)",
            (arm.arm_ik,),
        ),
        Row(
            "19",
            "reach condition",
            "19",
            latex_eq(r"\cos^2\theta_3", cos3_sq),
            "agrees",
            "4 d4² H² - (a2² - d4² - H²)² = 4 a2² d4² cos²θ3 identically, so eq. 19 is "
            "cos²θ3 > 0, i.e. |a2 - d4| < H < a2 + d4 (the IK's status bit 1 tests the "
            "factored form, free of cancellation).",
            Evidence.identity(
                4 * d4**2 * H_sym**2 - (a2**2 - d4**2 - H_sym**2) ** 2 - 4 * a2**2 * d4**2 * cos3_sq
            ),
            derivations=(arm.arm_ik,),
        ),
        Row(
            "20",
            "cos A in the triangle O2 O3 P",
            "20",
            latex_eq(r"\omega", omega),
            "agrees",
            "Law of cosines with O2 the shoulder, O3 the elbow, P the wrist centre: A is the "
            "angle at P. Evidence: the angle measured from the FK frame origins. Derived from "
            "the chain: H² = a2² + d4² - 2 a2 d4 sin θ3.",
            Evidence.numeric(geo["cosA"] - geo["omega"], "absolute", poses),
            Evidence.identity(
                Hsq_fk - (a2**2 + d4**2 - 2 * a2 * d4 * sp.sin(sym.q[2])), "H^2 of theta3"
            ),
            "H² = a2² + d4² - 2 a2 d4 sin θ3 from the DH chain",
            (arm.arm_ik,),
        ),
        Row(
            "21",
            "out of reach",
            "21",
            latex_eq(r"\omega - 1", omega_m1),
            "agrees",
            "ω > 1 ⇔ H > a2 + d4 or H < d4 - a2; the second is empty for a2 ≥ d4 (Table 1: "
            "a2 = d4), so eq. 21 holds for the WV15. In general the inner limit H < |a2 - d4| "
            "(ω < -1 or ω > 1) is out of reach too; H = a2 + d4 is the θ3 singularity "
            "(cos θ3 = 0).",
            Evidence.identity(omega - 1 - omega_m1),
            derivations=(arm.arm_ik,),
        ),
        Row(
            "22",
            "good manoeuvrability H = C",
            "22",
            latex_eq(r"\sin\theta_3\big|_{H = C}", sp.factor(sin3.subs(H_sym, C))),
            "agrees",
            "With Table 1 (a2 = d4) sin θ3 = 1/2: θ3 = 30° on the elbow branch s3 = +1 "
            "(150° on the other), as Section V states. For a2 ≠ d4 it is not 30°.",
            Evidence.identity(sin3.subs(H_sym, C).subs(wv) - sp.Rational(1, 2)),
            derivations=(arm.arm_ik,),
        ),
        Row(
            "23",
            "shoulder singularity bound",
            "23",
            r"\rho^2 = " + latex_of(px**2 + py**2) + r" \geq \delta_1^2",
            "typo",
            "δ1 → δ1²: p_x² + p_y² is an area (mm²) and δ1 a length; eqs. 35, 43 and 46 "
            "write δ1². The kernels compare ρ with δ1.",
            None,
            derivations=(tr.rho_squared,),
        ),
        Row(
            "24",
            "wrist singularity bound",
            "24",
            r"\left|" + latex_of(sp.cos(theta5)) + r"\right| \leq \delta_5' = \cos\delta_5",
            "typo",
            "Two constants ('the constants δ5 and δ5'): the cosine bound is δ5' (eq. 35), "
            "and the two forms agree for θ5 ∈ [-π/2, π/2] when δ5' = cos δ5. |cos θ5| ≤ δ5' "
            "also excludes θ5 near ±π (axes 4 and 6 anti-parallel, equally singular); the "
            "derivation and the cell files use the cosine form (constraints.delta5).",
            Evidence.numeric(wrist_printed, "fraction of configurations that disagree", "θ5, δ5"),
            Evidence.numeric(wrist_fixed, "fraction of configurations that disagree", "θ5, δ5"),
            "δ5' = cos δ5 in the cosine form",
            (tr.cos_theta5_along_track,),
        ),
        Row(
            "48",
            "cos θ5 in Cartesian terms",
            "48",
            r"\cos\theta_5 = " + latex_of(app_display) + r",\quad " + defs,
            "typo",
            "Eq. 48 should read as the appendix: ς is ξ, and 'a_2 ς_23' is a_z ξ23 H1 with "
            "the sign of the whole numerator flipped (the print with a_2 → a_z H1 is exactly "
            "-cos θ5: "
            + Evidence.numeric(
                np.concatenate([neg48[b] for b in branches]), "absolute", ""
            ).text.split(" (")[0]
            + "). The appendix form (η_D corrected) equals the IK's cos θ5 = (³R₆)₃₃ that the "
            "kernels use, on every (shoulder, elbow) branch.",
            Evidence.numeric(
                np.concatenate([eq48[b] - cos5[b] for b in branches]),
                "absolute",
                PAIRS4,
            ),
            Evidence.numeric(
                np.concatenate([app[b] - cos5[b] for b in branches]),
                "absolute",
                PAIRS4,
            ),
            "(-ξ1 η23 + a_z ξ23 H1)/(2 d4 H1 H²) (the appendix), with η_D's H → H²",
            (arm.cos_theta5_appendix, arm.arm_ik),
        ),
        Row(
            "appendix",
            "η_D",
            "appendix-defs",
            r"\eta_D = s_3\sqrt{4 d_4^2 H^2 - \xi_D^2},\quad \theta_{23} = " + latex_of(compact23),
            "typo",
            "η_D prints 4 d4² H where 4 d4² H² is right (then η_D = 2 d4 H |cos θ3| s3, and "
            "ξ23/(2 d4 H²), η23/(2 d4 H²) are cos θ23, sin θ23: corrected evidence). As "
            "printed the radicand is negative for most poses (no real value). H1 = "
            "sgn1 sqrt(p_x² + p_y²) = c1 p_x + s1 p_y and the other definitions agree.",
            Evidence.numeric(printed_app, "absolute, cos θ5 of the appendix", PAIRS4),
            Evidence.numeric(
                np.concatenate([theta23["app", b[0], b[1]] for b in branches]),
                "rad, atan2(η23, ξ23) against the IK's θ2 + θ3",
                PAIRS4,
            ),
            "H → H² in η_D",
            (arm.cos_theta5_appendix,),
        ),
        Row(
            "appendix",
            "cos θ5 in Cartesian terms",
            "appendix-cos",
            r"\cos\theta_5 = " + latex_of(arm.cos_theta5_appendix(sym)),
            "agrees",
            "With η_D corrected (row above) the appendix's cos θ5 is the derived one on every "
            "(shoulder, elbow) branch.",
            Evidence.numeric(
                np.concatenate([app[b] - cos5[b] for b in branches]),
                "absolute",
                PAIRS4,
            ),
            derivations=(arm.cos_theta5_appendix,),
        ),
    ]
