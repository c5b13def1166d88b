"""Audit rows of the track: eqs. 25-49 and 56-58 (Section V item 9).

The findings of :mod:`weldgen_derive.derivations.track`, collected and judged; the
special case of the paper's track under the adopted reading of eq. 28.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ...derivations import track as tr
from ...derivations.verify import random_rotation
from ...groups.arm import dh_fk_numeric, wv15_rows
from ..evidence import Evidence, Row, is_identity
from ._common import SEED, N, latex_eq, latex_of

__all__ = ["TRACK_N", "TRACK_SEED", "track_findings", "track_rows"]

#: The seed and sample count of :func:`weldgen_derive.derivations.track.paper_track_special_case`.
TRACK_SEED, TRACK_N = 20261213, 2000
_TRACK_OVER = "seeded samples of θz, a_q, x_w, y_w, z_w, d1, C, δ1"


@cache
def track_findings(sigma: int = 1) -> dict[str, tr.PaperFinding]:
    """The findings of :func:`~weldgen_derive.derivations.track.paper_track_special_case`,
    cached per reading."""
    return tr.paper_track_special_case(TRACK_SEED, TRACK_N, sigma)


@cache
def _paper_samples() -> tuple[tr.PaperSymbols, list[sp.Symbol], np.ndarray]:
    """The very samples of
    :func:`~weldgen_derive.derivations.track.paper_track_special_case` (same seed)."""
    ps = tr.PaperSymbols.make()
    symbols, samples = tr._paper_samples(ps, np.random.default_rng(TRACK_SEED), TRACK_N)
    return ps, symbols, samples


def _x_prime_positive() -> np.ndarray:
    ps, symbols, samples = _paper_samples()
    x, y, _ = ps.P_w
    xp = x * sp.cos(ps.theta_z) + y * sp.sin(ps.theta_z)
    return np.asarray(sp.lambdify(symbols, xp, modules="numpy")(*samples.T)) >= 0


def _finding_ev(fd: tr.PaperFinding, n: int = TRACK_N, over: str = _TRACK_OVER) -> Evidence:
    """Evidence of a finding: its residual is 0.0 exactly when SymPy proved the identity."""
    if fd.residual == 0.0:
        return Evidence.identity(sp.S.Zero)
    return Evidence.max_of(fd.residual, n, "relative", over)


def _track_roundtrip(n: int) -> dict[str, np.ndarray]:
    """Eqs. 25-27 on random tracks: B_T_6 recovered from the world pose of FK(q)."""
    rng = np.random.default_rng(SEED)
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    B = dh_fk_numeric(q, wv15_rows())
    R_o = np.array([random_rotation(rng) for _ in range(n)])
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    o, d = rng.uniform(-2000, 2000, (n, 3)), rng.uniform(-2000, 2000, n)
    O_T_B = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    O_T_B[:, :3, :3], O_T_B[:, :3, 3] = R_o, o + u * d[:, None]
    O_T_w = O_T_B @ B
    ts = tr.TrackSymbols.make()
    p = tr.wrist_in_base(ts.R_o, ts.o, ts.u, ts.P_w, ts.d)
    args = [*ts.R_o, *ts.o, *ts.u, *ts.P_w, ts.d]
    f = sp.lambdify(args, list(p), modules="numpy")
    cols = [R_o[:, i, j] for i in range(3) for j in range(3)]
    p_derived = np.stack(f(*cols, *o.T, *u.T, *O_T_w[:, :3, 3].T, d), -1)
    R_derived = np.swapaxes(R_o, -1, -2) @ O_T_w[:, :3, :3]
    back = np.linalg.inv(O_T_B) @ O_T_w
    scale = np.maximum(1.0, np.abs(B[:, :3, 3]))
    cos5 = _cos5_along_track(ts, R_o, o, u, O_T_w, d, q)
    return {
        "25": (np.abs(back - B) / np.maximum(1.0, np.abs(B))).max(axis=(1, 2)),
        "26": np.abs(R_derived - B[:, :3, :3]).max(axis=(1, 2)),
        "27": (np.abs(p_derived - B[:, :3, 3]) / scale).max(axis=1),
        "49": cos5,
    }


def _cos5_along_track(ts, R_o, o, u, O_T_w, d, q) -> np.ndarray:
    """``cos theta5(d)`` of :func:`~weldgen_derive.derivations.track.cos_theta5_along_track`
    on the branch of the generating configuration, minus ``cos q5`` of that configuration."""
    forms = tr.cos_theta5_along_track(ts)
    args = [*ts.R_o, *ts.o, *ts.u, *ts.P_w, *ts.a_w, ts.d, ts.eps_len]
    cols = [R_o[:, i, j] for i in range(3) for j in range(3)]
    vals = (*cols, *o.T, *u.T, *O_T_w[:, :3, 3].T, *O_T_w[:, :3, 2].T, d, 1e-9)
    B = dh_fk_numeric(q, wv15_rows())
    p = B[:, :3, 3]
    s1 = np.where(np.cos(q[:, 0]) * p[:, 0] + np.sin(q[:, 0]) * p[:, 1] >= 0, 1, -1)
    s3 = np.where(np.cos(q[:, 2]) >= 0, 1, -1)
    out = np.full(len(d), np.nan)
    with np.errstate(all="ignore"):
        for (b1, b3), expr in forms.items():
            c = np.broadcast_to(sp.lambdify(args, expr, modules="numpy", cse=True)(*vals), d.shape)
            mask = (s1 == b1) & (s3 == b3)
            out[mask] = c[mask] - np.cos(q[mask, 4])
    return out


def track_rows() -> list[Row]:
    """Eqs. 25-49 and 56-58: the track, the first-order conditions and Section V's forms."""
    f = track_findings(1)
    forms = tr.derive_track_forms()
    ls = forms.ls
    ps, _, _ = _paper_samples()
    rt = _track_roundtrip(N)
    Z, A0 = tr.paper_frames(ps, 1)
    R_o, P_w, a_w = (sp.MatrixSymbol(n, 3, 3 if n == "R_o" else 1) for n in ("R_o", "P_w", "a_w"))
    o_m, u_m = sp.MatrixSymbol("o", 3, 1), sp.MatrixSymbol("u", 3, 1)
    d = ls.d
    R_w = sp.MatrixSymbol("R_w", 3, 3)
    p_vec = sp.Matrix(sp.symbols("p_x p_y p_z", real=True))
    on_line = dict(zip(p_vec, ls.p(), strict=True))
    phi_printed = p_vec[0] ** 2 + p_vec[1] ** 2 + (p_vec[2] - ls.d1) ** 2 - ls.C**2
    kkt = tr.kkt_identities(forms)
    second = tr.second_order(forms)
    root_ta = sp.sqrt(forms.ta.Delta)
    lam = forms.fonc.lam
    p_sym = sp.Matrix([sp.Symbol(f"p_{i}", real=True) for i in range(3)])  # lagrange_fonc's p
    H2_p = ((p_sym - ls.d1 * tr.E3).T * (p_sym - ls.d1 * tr.E3))[0, 0]
    adopted = _adopted()
    alpha_b, beta_b = tr.affine_wrist(*_track_matrices())
    line_identity = Evidence.identity(
        sp.Matrix(tr.wrist_in_base(*_track_matrices(), d)) - (alpha_b + beta_b * d)
    )
    phi_d = tr.phi(ls)
    g1 = ls.delta1**2 - tr.rho_squared(ls)
    xpos = _x_prime_positive()
    eq40_all = max(f["eq40"].residual, f["eq40[x'<0]"].residual)
    pose_sym = sp.Matrix([[sp.Symbol("R_o"), sp.Symbol("o") + sp.Symbol("u") * d], [0, 1]])
    tracks = "random tracks (R_o, o, u, d) and configurations q"
    return [
        Row(
            "25",
            "equality constraint (track × arm)",
            "25",
            r"{}^{O}T_{B}(d) = " + sp.latex(pose_sym),
            "agrees",
            "The track moves the base along a line: O_T_B(d) = [R_o, o + u d] (the general "
            "track of the cell file); the paper's Z A0 is a special case (eqs. 28-30).",
            Evidence.numeric(rt["25"], "relative, O_T_B(d)^-1 O_T_w - B_T_6", tracks),
            derivations=(tr.track_pose,),
        ),
        Row(
            "26",
            "orientation of the arm",
            "26",
            "{}^{B}R_{6} = " + sp.latex(R_o.T * R_w),
            "agrees",
            "The track only translates: the orientation is the arm's.",
            Evidence.numeric(rt["26"], "absolute, rotation entries", tracks),
            derivations=(tr.approach_in_base,),
        ),
        Row(
            "27",
            "wrist centre in the base",
            "27",
            "p = " + sp.latex(tr.wrist_in_base(R_o, o_m, u_m, P_w, d)),
            "agrees",
            "The file's subscripts are garbled ({\\underset{\\sim}{B}}_{B}^{P}); it reads "
            "B_p = (O_R_track)^t (O_P_w - O_P_track).",
            Evidence.numeric(rt["27"], "relative", tracks),
            derivations=(tr.wrist_in_base,),
        ),
        Row(
            "28",
            "track model O_T_track = Z A0",
            "28",
            latex_eq("Z", Z) + r",\quad " + latex_eq("A_0", A0),
            "convention",
            "Taken literally (R_z = rot(z, θz), R_0 = rot(x', -π/2)) the track is vertical "
            "and the arm lies on its side; then d_tb = z_w, not eq. 56 (printed evidence). "
            "The reading that makes eqs. 29-30, 38-42 and 56-58 consistent puts the x'-twist "
            "in Z (R_z = rot(z, θz) rot(x', -π/2), R_0 = rot(x', π/2)): the arm upright, the "
            "track horizontal along (-sin θz, cos θz, 0). See 'The track model as printed'.",
            _finding_ev(f["eq28 literal"]),
            _finding_ev(f["eq56"]),
            "the x'-twist in Z (adopted reading, σ = +1), judged by eq. 56",
            (tr.paper_frames, tr.paper_frames_literal),
        ),
        Row(
            "29",
            "track position",
            "29",
            latex_eq(r"{}^{O}P_{track}", (Z * A0)[:3, 3]),
            "agrees",
            "P_track = P_z + R_z e3 d_t is the translation of the product Z A0.",
            _finding_ev(f["eq29"]),
            derivations=(tr.paper_frames,),
        ),
        Row(
            "30",
            "wrist centre in B on the paper's track",
            "30",
            latex_eq("p", adopted.alpha + adopted.beta * ps.d_t),
            "agrees",
            "p = (R_z R_0)^t (P_w - P_z - R_z e3 d_t) under the adopted reading.",
            _finding_ev(f["eq30"]),
            derivations=(tr.affine_wrist,),
        ),
        Row(
            "31",
            "φ = H² - C²",
            "31",
            latex_eq(r"\phi(d)", phi_d),
            "agrees",
            "H² is a quadratic in d along the track: A d² + 2 B d + G with A = β·β, "
            "B = β·(α - d1 e3), G = |α - d1 e3|².",
            Evidence.identity(phi_printed.xreplace(on_line) - phi_d),
            derivations=(tr.phi, tr.h_squared_coefficients),
        ),
        Row(
            "32",
            "objective f = φ²/2",
            "32",
            latex_eq("f(d)", tr.objective(ls)),
            "agrees",
            "The paper's 'minimize f(x) = ½ φ(x)²' (after eq. 31, untagged).",
            Evidence.identity((phi_printed**2 / 2).xreplace(on_line) - tr.objective(ls)),
            derivations=(tr.objective,),
        ),
        Row(
            "33",
            "h(x) = 0",
            "33",
            latex_eq("h", p_vec - ls.alpha - ls.beta * d),
            "agrees",
            "The orientation part of h is the arm's (text after eq. 35), so h reduces to the "
            "position: the wrist centre on the line p = α + β d.",
            line_identity,
            derivations=(tr.affine_wrist,),
        ),
        Row(
            "34",
            "h(x) simplified",
            "34",
            "",
            "not reproducible",
            "'In our case this simplifies to:' is followed by nothing in the paper file. The "
            "derivation uses h = p - α - β d = 0 (eqs. 33, 44).",
            None,
        ),
        Row(
            "35",
            "inequality constraints",
            "35",
            latex_eq("g_1", g1)
            + r",\ g_2 = |\cos\theta_5(d)| - \delta_5',\ g_3: d_{min} \le d \le d_{max}",
            "agrees",
            "δ5' is the cosine bound of eq. 24; |d_t| ≤ δ_t is the symmetric case of the "
            "limits [d_min, d_max] used (Step 2, Stage 2).",
            Evidence.identity(
                (ls.delta1**2 - (p_vec[0] ** 2 + p_vec[1] ** 2)).xreplace(on_line) - g1
            ),
            derivations=(tr.rho_squared,),
        ),
        Row(
            "36",
            "first-order condition",
            "36",
            r"\frac{\partial L}{\partial d}\Big|_{h=0} = "
            + sp.latex(2 * phi_d * forms.fonc.factors[1]),
            "agrees",
            "L = f + λ·h with x = (p, d): dL/dp = 0 gives λ, and dL/dd on h = 0 is f'(d).",
            Evidence.identity(forms.fonc.dL_dd - sp.diff(tr.objective(ls), d)),
            derivations=(tr.lagrange_fonc,),
        ),
        Row(
            "37",
            "Lagrange multiplier",
            "37",
            latex_eq(r"\lambda", lam),
            "typo",
            "λ = -2 φ (p - d1 e3) for f = φ²/2 (eq. 32); the printed 4 belongs to f = φ². "
            "Immaterial: only λ·β = 0 (λ^T R_0^T e3 = 0, which agrees) is used.",
            Evidence.differs("printed = 2 × derived (symbolic)"),
            Evidence.identity(lam + 2 * (H2_p - ls.C**2) * (p_sym - ls.d1 * tr.E3)),
            "-4 → -2",
            (tr.lagrange_fonc,),
        ),
        Row(
            "38",
            "stationary points (a), (b)",
            "38",
            r"(a)\ \phi(d_{ta}) = 0,\quad (b)\ " + sp.latex(forms.fonc.factors[1]) + " = 0",
            "agrees",
            "(b) is e3^T R_0 (p - d1 e3) = -β·(p - d1 e3); on the paper's track it is p_y = 0: "
            "the wrist centre in the arm's x-z plane, θ1 = 0 or 180° at d_tb (Section V).",
            _finding_ev(f["eq38b"]),
            Evidence.identity(sp.Matrix([kkt["phi(d_ta[0])"], kkt["phi(d_ta[1])"]])),
            "(a): φ(d_ta) = 0 for both roots",
            (tr.lagrange_fonc, tr.kkt_identities),
        ),
        Row(
            "39",
            "d_tb (H smallest)",
            "39",
            latex_eq("d_{tb}", forms.d_tb),
            "agrees",
            "-B/A with A = |u|² = 1: for any constant R_z, R_0 (the paper: 'can be any "
            "constant matrices'), checked over random rotation pairs.",
            Evidence.max_of(f["eq39"].residual, 500, "relative", "random rotation pairs R_z, R_0"),
            derivations=(tr.solve_tb,),
        ),
        Row(
            "40",
            "d_ta (H = C)",
            "40",
            r"d_{ta} = d_{tb} \mp \sqrt{\Delta},\quad " + latex_eq(r"\Delta", forms.ta.Delta),
            "typo",
            "The inner root sqrt(x_w² + y_w² - d_tb²) is |x'_w|, x'_w = x_w cos θz + y_w sin θz "
            "(the coordinate of P_w across the track): it must be x'_w itself, sign included. "
            "The print agrees where x'_w ≥ 0 ("
            + Evidence.max_of(f["eq40"].residual, int(xpos.sum()), "relative", "").text.split(" (")[
                0
            ]
            + f" over those {int(xpos.sum())} samples).",
            Evidence.max_of(eq40_all, TRACK_N, "relative", _TRACK_OVER),
            _finding_ev(f["eq57 corrected"]),
            "sqrt(x_w² + y_w² - d_tb²) → x_w cos θz + y_w sin θz (= eq. 57 corrected)",
            (tr.solve_ta,),
        ),
        Row(
            "41",
            "second-order conditions",
            "41",
            _second_order_display(forms, second),
            "agrees",
            "φ(d) = A (d - d_tb)² - A Δ: for Δ < 0 (H > C) d_tb is the only stationary point "
            "and the minimum, for Δ > 0 the two d_ta are the minima (f = 0) and d_tb a "
            "maximum — the paper's conclusion.",
            Evidence.identity(
                sp.Matrix([tr.reduce_root(v - c, root_ta) for v, c in second.values()])
            ),
            derivations=(tr.second_order,),
        ),
        Row(
            "42",
            "tangent plane M",
            "42",
            latex_eq(r"\frac{dp}{dd_t} = \beta", adopted.beta),
            "agrees",
            "On M, dp = -R_0(3, :)^T dd_t = β dd_t, and |β| = 1.",
            _finding_ev(f["eq42"]),
            derivations=(tr.affine_wrist,),
        ),
        Row(
            "43",
            "shoulder-constrained problem",
            "43",
            latex_eq("g_1", g1),
            "agrees",
            "ρ² along the track is a quadratic A_xy d² + 2 B_xy d + G_xy.",
            Evidence.identity(
                (ls.delta1**2 - (p_vec[0] ** 2 + p_vec[1] ** 2)).xreplace(on_line) - g1
            ),
            derivations=(tr.rho_squared,),
        ),
        Row(
            "44",
            "the line p = α + β d",
            "44",
            latex_eq("p", ls.p()),
            "agrees",
            "α = R_o^T (P_w - o), β = -R_o^T u.",
            line_identity,
            derivations=(tr.affine_wrist,),
        ),
        Row(
            "45",
            "α and β",
            "45",
            latex_eq(r"\alpha", alpha_b) + r",\quad " + latex_eq(r"\beta", beta_b),
            "convention",
            "Both printed with the opposite sign: the print's α + β d is -p(d), against eqs. 30 "
            "and 42. Harmless for eqs. 46-47, which are even in (α, β).",
            Evidence.differs("printed α + β d = -p(d) (symbolic)"),
            _finding_ev(f["eq44-45"]),
            "both signs flipped: the print equals -p(d)",
            (tr.affine_wrist,),
        ),
        Row(
            "46",
            "ρ = δ1",
            "46",
            latex_eq(r"\rho^2(d) - \delta_1^2", sp.expand(tr.rho_squared(ls) - ls.delta1**2)),
            "agrees",
            "At most two track positions (a line meets a cylinder).",
            Evidence.identity(
                sp.Matrix([kkt["rho^2(d_t1[0]) - delta1^2"], kkt["rho^2(d_t1[1]) - delta1^2"]])
            ),
            derivations=(tr.solve_t1,),
        ),
        Row(
            "47",
            "d_t1 (ρ = δ1)",
            "47",
            r"d_{t1} = "
            + latex_of(forms.t1.d_rho_min)
            + r" \mp \frac{\sqrt{"
            + sp.latex(forms.t1.disc1)
            + "}}{"
            + sp.latex(forms.t1.A_xy)
            + "}",
            "agrees",
            "The derivation writes the discriminant by Lagrange's identity, A_xy δ1² - "
            "(α_x β_y - α_y β_x)², free of cancellation; the same roots.",
            _finding_ev(f["eq47"]),
            derivations=(tr.solve_t1,),
        ),
        Row(
            "49",
            "wrist-constrained problem",
            "49",
            r"g_2(d) = |\cos\theta_5(p(d), a_B)| - \delta_5,\quad a_B = " + sp.latex(R_o.T * a_w),
            "agrees",
            "cos θ5(d) is the arm's closed form at p(d) and a_B, one per (shoulder, elbow) "
            "branch; δ5 here is eq. 35's δ5'. Solved by Brent's method (scipy brentq) after "
            "bracketing on a grid. Evidence: cos θ5(d) on the branch of the generating "
            "configuration equals its cos q5.",
            Evidence.numeric(rt["49"], "absolute", tracks),
            derivations=(tr.cos_theta5_along_track,),
        ),
        Row(
            "55",
            "(absent)",
            "55",
            "",
            "not reproducible",
            "No equation 55 appears in the paper file: Section V's list goes from eq. 54 "
            "(item 6) to eq. 56 (item 9), and its items 5 and 7 are missing too.",
            None,
        ),
        Row(
            "56",
            "d_tb on the paper's track",
            "56",
            latex_eq("d_{tb}", f["eq56"].derived),
            "agrees",
            "Independent of a_q, as the paper notes.",
            _finding_ev(f["eq56"]),
            derivations=(tr.paper_track_special_case,),
        ),
        Row(
            "57",
            "d_ta on the paper's track",
            "57",
            r"d_{ta} = d_{tb} \mp \sqrt{\Delta},\quad " + latex_eq(r"\Delta", f["eq57"].derived),
            "typo",
            "2 a_q (y_w cos θz + y_w sin θz) → 2 a_q (x_w cos θz + y_w sin θz).",
            _finding_ev(f["eq57"]),
            _finding_ev(f["eq57 corrected"]),
            "the first y_w → x_w",
            (tr.paper_track_special_case,),
        ),
        Row(
            "58",
            "d_t1 on the paper's track: centre",
            "58",
            r"d_{t1} = "
            + sp.latex(f["eq58 centre"].derived)
            + r" \mp \sqrt{"
            + sp.latex(f["eq58 radicand corrected"].derived)
            + "}",
            "typo",
            "The centre is d_tb = -x_w sin θz + y_w cos θz (eq. 56), not its negative: for an "
            "upright arm the point of the track nearest P_w in plan minimises both H and ρ, "
            "so eqs. 56 and 58 share their centre.",
            _finding_ev(f["eq58 centre"]),
            Evidence.identity(f["eq58 centre"].derived - f["eq56"].printed),
            "centre x_w sin θz - y_w cos θz → -x_w sin θz + y_w cos θz",
            (tr.paper_track_special_case,),
        ),
        Row(
            "58",
            "d_t1 on the paper's track: radicand",
            "58",
            latex_eq(r"\left(\frac{\text{gap}}{2}\right)^2", f["eq58 radicand corrected"].derived),
            "typo",
            "(x_w cos θz - y_w sin θz)² → (x_w cos θz + y_w sin θz - a_q)², the squared "
            "distance in plan from the track line to P_w; the print is wrong even for a "
            "track through O, a_q = 0 ("
            + _finding_ev(f["eq58 radicand [a_q = 0]"]).text.split(" (")[0]
            + ").",
            _finding_ev(f["eq58 radicand"]),
            _finding_ev(f["eq58 radicand corrected"]),
            "(x_w cos θz - y_w sin θz)² → (x_w cos θz + y_w sin θz - a_q)²",
            (tr.paper_track_special_case,),
        ),
    ]


@cache
def _adopted() -> tr._Specialised:
    """The general closed forms on the paper's track under the adopted reading."""
    ps, _, _ = _paper_samples()
    return tr._specialise(ps, tr.paper_frames(ps, 1))


def _second_order_display(forms: tr.TrackForms, second: dict) -> str:
    """``f''`` at the stationary points in ``A = beta.beta`` and ``Delta`` (eq. 40)."""
    A, De = sp.Symbol("A"), sp.Symbol("Delta")
    shown = {"f''(d_{tb})": -2 * A**2 * De, "f''(d_{ta})": 4 * A**2 * De}
    real = {"f''(d_{tb})": second["f''(d_tb)"][1], "f''(d_{ta})": second["f''(d_ta[0])"][1]}
    for k, e in shown.items():
        if not is_identity(e.subs({A: forms.quad.A, De: forms.ta.Delta}) - real[k]):
            raise AssertionError(f"report: {k} is not {e}")
    return r",\quad ".join(f"{k} = {sp.latex(e)}" for k, e in shown.items()) + (
        r",\quad A = " + sp.latex(forms.quad.A)
    )


def _track_matrices() -> tuple[sp.Matrix, sp.Matrix, sp.Matrix, sp.Matrix]:
    ts = tr.TrackSymbols.make()
    return ts.R_o, ts.o, ts.u, ts.P_w
