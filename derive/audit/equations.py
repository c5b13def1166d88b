"""Every numbered equation the method uses (eqs. 6-58, appendix), re-derived and judged.

The findings were worked out in the derivation modules and are collected here, not
redone, from :mod:`weldgen_derive.derivations`: ``seam`` (eqs. 6-13, 51-54), ``table``
(eqs. 14-15, Section V), ``arm`` (eqs. 16-24, 48, appendix), ``track`` (eqs. 25-49,
56-58). Each section function returns :class:`~weldgen_derive.audit.evidence.Row`
objects: the printed form (a key of :data:`weldgen_derive.audit.paper_text.PRINTED`), the
derived form
(``sympy.latex`` of the expression used), a verdict and the evidence (the residual of
the print as it reads against the derivation and, for a typo or a convention, of the
corrected print; bucketed by :class:`~weldgen_derive.audit.evidence.Evidence`).

Residuals are relative (``|printed - derived| / max(1, |derived|)``) unless the row
states a unit; angles are compared wrapped to ``(-pi, pi]``.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ..derivations import arm, seam, table
from ..derivations import track as tr
from ..derivations.dh import homogeneous, rot_x, rot_z
from ..derivations.verify import random_rotation, wrap_angle
from ..groups.arm import dh_fk_numeric, wv15_rows
from .evidence import Evidence, Row, is_identity

__all__ = ["SEED", "all_rows", "arm_rows", "seam_rows", "table_rows", "track_rows"]

#: Seed of the report's own samples (the collected checks keep their own seeds).
SEED = 20261215
#: Configurations per numeric comparison made here.
N = 2000

_LAMBDA = sp.Symbol("lambda", real=True)
_PAIRS4 = f"(pose, branch) pairs: {N} poses × 4 (shoulder, elbow) branches"
_PAIRS2 = f"(pose, branch) pairs: {N} poses × 2 shoulder branches, s3 = +1"


def _tex(expr: sp.Basic | sp.MatrixBase) -> str:
    """``sympy.latex`` with the seam parameter shown as ``lambda`` and the arm's pose
    entries ``T_i_j`` as ``n, o, a, p`` components (display only)."""
    return sp.latex(sp.sympify(expr).xreplace({seam.LAM: _LAMBDA, **_pose_names()}))


@cache
def _pose_names() -> dict[sp.Symbol, sp.Symbol]:
    sym = arm.ArmSymbols.make()  # the same T_i_j symbols as the derivation's
    return {
        sym.T[i, j]: sp.Symbol(f"{'noap'[j]}_{'xyz'[i]}", real=True)
        for i in range(3)
        for j in range(4)
    }


def _eq(lhs: str, expr: sp.Basic | sp.MatrixBase) -> str:
    return f"{lhs} = {_tex(expr)}"


# ------------------------------------------------------------------------ the seam


@cache
def _paper_forms() -> seam.SeamForms:
    return seam.derive_seam(*seam.paper_seam()[:4])


def _general_seam() -> tuple[sp.Expr, tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """``surf(r, alpha, z)`` and ``rcv, alphacv, zcv`` as undefined functions."""
    surf = sp.Function("surf")(seam.R, seam.ALPHA, seam.Z)
    curve = tuple(sp.Function(n)(seam.LAM) for n in ("rcv", "alphacv", "zcv"))
    return surf, curve


def _seam_eval(exprs: list[sp.Expr], lam: np.ndarray) -> np.ndarray:
    f = sp.lambdify(seam.LAM, exprs, modules="numpy")
    return np.stack([np.broadcast_to(np.asarray(v, float), lam.shape) for v in f(lam)], -1)


def _eq8_residuals(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``|eq8 - a_sur|`` and ``|eq8 - sign a_sur|`` on the pipe (both graph branches),
    as :func:`weldgen_derive.derivations.seam.check_eq8_pipe` samples them."""
    forms = _paper_forms()
    rng = np.random.default_rng(SEED)
    lam = rng.uniform(0.0, 2000.0, 4 * n)
    lam = lam[np.abs(lam - 1000.0) >= 20.0][:n]
    a_sur = _seam_eval(list(forms.a_sur), lam)
    cyl = _seam_eval([forms.r, forms.alpha], lam)
    raw, signed = np.zeros(n), np.zeros(n)
    for sign, mask in ((1.0, lam > 1000.0), (-1.0, lam < 1000.0)):
        eq8 = sp.lambdify(
            (seam.R, seam.ALPHA),
            list(seam.eq8_normal(1000 + sign * 100 * sp.sqrt(seam.R - 100))),
            modules="numpy",
        )
        e = np.stack([np.broadcast_to(v, (mask.sum(),)) for v in eq8(*cyl[mask].T)], -1)
        raw[mask] = np.linalg.norm(e - a_sur[mask], axis=-1)
        signed[mask] = np.linalg.norm(e - sign * a_sur[mask], axis=-1)
    return raw, signed


def _printed_b0_residual(n: int) -> np.ndarray:
    """Eq. 10 with ``b0`` read as printed, ``{sum of squares}^2``, against ``o_sur``."""
    forms = _paper_forms()
    lam = np.random.default_rng(SEED).uniform(0.0, 2000.0, n)
    dP = _seam_eval(list(forms.dP), lam)
    o = _seam_eval(list(forms.o_sur), lam)
    b0 = (dP**2).sum(axis=-1) ** 2
    return np.linalg.norm(dP / b0[:, None] - o, axis=-1)


def _printed_weave_residual(n: int) -> np.ndarray:
    """Eq. 13 as printed (``P_weld = [n o a][x_w, 0, 0]^t``, no ``P_sur``) against
    the derived ``P_sur + x_w n_sur``, mm."""
    forms = _paper_forms()
    rng = np.random.default_rng(SEED)
    lam, s = rng.uniform(0.0, 2000.0, n), rng.uniform(0.0, 100.0, n)
    args = (seam.LAM, seam.S, seam.DELTA_W, seam.L_W)
    x_w = seam.weave_offset()
    printed = sp.lambdify(args, list(x_w * forms.n_sur), modules="numpy")(lam, s, 3.0, 10.0)
    derived = sp.lambdify(args, list(seam.weave_point(forms)), modules="numpy")(lam, s, 3.0, 10.0)
    return np.linalg.norm(np.stack(printed, -1) - np.stack(derived, -1), axis=-1)


def seam_rows() -> list[Row]:
    """Eqs. 6-13 and 51-54: weld point, sur frame, weave, the paper's pipe and spiral."""
    forms = _paper_forms()
    surf, (rcv, acv, zcv) = _general_seam()
    r, al, z = seam.R, seam.ALPHA, seam.Z
    grad = seam.surface_gradient_cylindrical(surf)
    dP = seam.weld_point_derivative(rcv, acv, zcv)
    speed = seam.arc_length_speed(rcv, acv, zcv)
    d_cyl = seam._cyl_derivative(rcv, acv, zcv)
    g_cyl = seam._cyl_partials(surf)
    n_cyl = sp.Matrix(seam._cross(d_cyl, g_cyl)) / (
        sp.sqrt(sum(e**2 for e in d_cyl)) * sp.sqrt(sum(e**2 for e in g_cyl))
    )
    raw8, signed8 = _eq8_residuals(1000)
    V_p, t = sp.symbols("V_p t", positive=True)
    x_w = seam.DELTA_W * sp.sin(2 * sp.pi * V_p * t / seam.L_W)
    P_sur, n_sur = sp.MatrixSymbol("P_sur", 3, 1), sp.MatrixSymbol("n_sur", 3, 1)
    lengths = seam.arc_length_comparison(forms, 0.0, 2000.0)
    k = 2 * sp.pi / 2000
    r52 = (seam.LAM - 1000) ** 2 / 100**2 + 100
    printed54 = sp.sqrt(sp.diff(r52, seam.LAM) ** 2 + k**2 + 1)
    rel54 = abs(lengths["printed_eq54"] - lengths["derived"]) / lengths["derived"]
    spiral = "seeded seam points of the paper's spiral"
    return [
        Row(
            "6",
            "weld point on the part",
            "6",
            _eq("{}^{Part}P_{sur}", seam.weld_point(r, al, z)),
            "agrees",
            "Cylindrical part coordinates, used as printed.",
            Evidence.identity(
                sp.Matrix([r * sp.cos(al), r * sp.sin(al), z]) - seam.weld_point(r, al, z)
            ),
            derivations=(seam.weld_point,),
        ),
        Row(
            "7",
            "part surface",
            "7",
            _eq(r"\operatorname{surf}_{\text{eq. 51}}", forms.surface),
            "convention",
            "The sign of surf is left open by the paper; here surf < 0 inside the material, "
            "which orients the normal a_sur outwards (eq. 8). The paper's spiral (eqs. "
            "52-53) lies on its pipe (eq. 51): surf(r(λ), α(λ), z(λ)) = 0 identically.",
            None,
            Evidence.identity(forms.surf_on_seam),
            "surf(r(λ), α(λ), z(λ)) of eqs. 51-53",
            (seam.derive_seam,),
        ),
        Row(
            "8",
            "surface normal a_sur",
            "8",
            r"a_{sur} = \frac{1}{\lVert\nabla\operatorname{surf}\rVert}" + _tex(grad),
            "convention",
            "Eq. 8 is the normalised gradient of z(r, α) - z for a surface written as a graph "
            "z = z(r, α): it points out of a material lying above the graph. The derivation "
            "uses the outward normal ∇surf/|∇surf| of any surf(r, α, z) = 0 (sign convention "
            "of eq. 7). On the skewed pipe (upper branch z > 1000: material above) eq. 8 = "
            "+a_sur, on the lower branch eq. 8 = -a_sur. The normalisation a_0 agrees.",
            Evidence.numeric(raw8, "absolute, unit vectors", spiral),
            Evidence.numeric(signed8, "absolute, unit vectors", spiral),
            "eq. 8 times the branch's orientation sign (+1 upper, -1 lower)",
            (seam.eq8_normal, seam.check_eq8_pipe),
        ),
        Row(
            "9",
            "seam parametrisation",
            "9",
            _eq(r"(r, \alpha, z)_{\text{eqs. 52-53}}", sp.Matrix([forms.r, forms.alpha, forms.z])),
            "convention",
            "The curve parameter λ replaces the time t of the print; constant weld speed "
            "(Section V item 6) comes from sampling λ at equal arc length (eq. 54), t = s/V.",
            None,
            derivations=(seam.derive_seam,),
        ),
        Row(
            "10",
            "seam tangent o_sur",
            "10",
            r"o_{sur} = \frac{1}{b_0}" + _tex(dP) + r",\quad " + _eq("b_0", speed),
            "typo",
            "The numerator agrees. The normalisation b_0 is garbled ({...}^{2/1/2}}^2): "
            "b_0 = {ż² + (d(r cos α)/dt)² + (d(r sin α)/dt)²}^{1/2} = |dP/dt|, which is "
            "sqrt(r'² + r² α'² + z'²) (the integrand of eq. 54).",
            Evidence.numeric(_printed_b0_residual(1000), "absolute, unit vectors", spiral),
            Evidence.max_of(
                seam.check_seam_tangent(forms, 0.0, 2000.0, seed=SEED, n=1000),
                1000,
                "relative, against 4th-order finite differences of eq. 6",
                spiral,
            ),
            "b_0 = |dP/dt| (exponent 1/2)",
            (seam.weld_point_derivative, seam.arc_length_speed),
        ),
        Row(
            "11",
            "n_sur = o_sur × a_sur",
            "11",
            _eq(r"n_{sur}\ (\text{basis } e_r, e_\alpha, e_z)", n_cyl),
            "agrees",
            "The file's `\\operatorname{sur} \\times` is o_sur × a_sur with the o lost in "
            "OCR. The cross product is taken in the cylindrical basis (right-handed); "
            "[n o a] is a proper rotation.",
            Evidence.max_of(
                seam.check_seam_frame(forms, 0.0, 2000.0, seed=SEED, n=1000),
                1000,
                "max of |RᵀR - I|, |det R - 1|, |n - o_fd × a_fd|",
                spiral,
            ),
            derivations=(seam.derive_seam,),
        ),
        Row(
            "12",
            "weave amplitude",
            "12",
            _eq("x_w", seam.weave_offset()),
            "agrees",
            "With the travelled arc length s = V_p t.",
            Evidence.identity(x_w - seam.weave_offset().subs(seam.S, V_p * t)),
            derivations=(seam.weave_offset,),
        ),
        Row(
            "13",
            "weaved weld point",
            "13",
            _eq("{}^{Part}P_{weld}", P_sur + seam.weave_offset() * n_sur),
            "typo",
            "The second '=' is a '+': P_weld = P_sur + [n o a][x_w, 0, 0]^t = P_sur + x_w "
            "n_sur. This is the tangent-plane form; the runtime projects the point back onto "
            "a curved surface along a_sur (Newton on surf).",
            Evidence.numeric(
                _printed_weave_residual(1000), "mm", "seeded points, δ_w = 3 mm, l_w = 10 mm"
            ),
            Evidence.max_of(
                seam.check_weave(forms, 0.0, 2000.0, delta_w=3.0, l_w=10.0, seed=SEED),
                1000,
                "mm, against finite-difference o × a",
                "seeded points, δ_w = 3 mm, l_w = 10 mm",
            ),
            "P_weld = P_sur + x_w n_sur",
            (seam.weave_point,),
        ),
        Row(
            "51",
            "skewed pipe",
            "51",
            _eq(r"\operatorname{surf}", forms.surface),
            "agrees",
            "Used as printed (example cell examples/skewed_pipe.toml).",
            Evidence.identity(forms.surface - (r - (z - 1000) ** 2 / 100**2 - 100)),
            derivations=(seam.paper_seam,),
        ),
        Row(
            "52-53",
            "spiral seam",
            "52-53",
            _eq(r"(r, \alpha, z)", sp.Matrix([forms.r, forms.alpha, forms.z])),
            "agrees",
            "k = 2π/2000, λ ∈ [0, 2000]: one turn, α ∈ [0, 2π]. The spiral lies on the pipe "
            "of eq. 51 identically (evidence).",
            Evidence.identity(forms.surf_on_seam),
            derivations=(seam.paper_seam,),
        ),
        Row(
            "54",
            "seam length",
            "54",
            _eq(r"\frac{ds}{d\lambda}", forms.speed),
            "typo",
            "The middle member is right; the right-hand integrand sqrt(r'² + k² + 1) drops "
            "the factor r² on k² = α'². Seam length of the spiral: printed integrand "
            f"{lengths['printed_eq54']:.3f} mm, derived {lengths['derived']:.3f} mm, chords "
            f"of eq. 6 {lengths['polyline']:.3f} mm.",
            Evidence.max_of(
                rel54, 1, "relative, seam length", "quadrature of the printed integrand"
            ),
            Evidence.max_of(
                seam.check_arc_length(forms, 0.0, 2000.0),
                1,
                "relative, seam length",
                "quadrature against the 4e5-chord length of eq. 6",
            ),
            "k² → r² k² in the integrand: $" + _tex(printed54) + r" \to " + _tex(forms.speed) + "$",
            (seam.arc_length_speed, seam.arc_length_comparison),
        ),
    ]


# ------------------------------------------------------------------------ the table

_SECTION_V_DH = [(-np.pi / 2, 0.0, 0.0, 0.0), (np.pi / 2, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)]
_SECTION_V_FIXED: list[float | None] = [0.0, None, None]


def _sur_frames(a_part: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    n = np.cross(a_part, rng.normal(size=a_part.shape))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return np.stack([n, np.cross(a_part, n), a_part], axis=-1)


def _section_v_psi_equation(n: int) -> np.ndarray:
    """``|([u] Rz(psi) [q])[1, 2]|`` with the derived ``psi`` on the Section V table
    (``Torg_R_Tbl[1, 2] = 0`` for every joint value: the paper's triangular equation)."""
    forms = table.derive_downhand()
    f = sp.lambdify(forms.inputs.symbols(), [forms.psi], modules="numpy", cse=True)
    rng = np.random.default_rng(SEED)
    c = table.table_constants(_SECTION_V_DH, _SECTION_V_FIXED)
    Tbl_R_Part = np.array([random_rotation(rng) for _ in range(n)])
    a_part = rng.normal(size=(n, 3))
    S = _sur_frames(a_part / np.linalg.norm(a_part, axis=-1, keepdims=True), rng)
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    mats = (eye, *(np.broadcast_to(m, (n, 3, 3)) for m in (c.C0, c.C1, c.C2)), Tbl_R_Part, S)
    flat = [M[:, i, j] for M in mats for i in range(3) for j in range(3)]
    out = []
    for sigma in (1.0, -1.0):
        (psi,) = f(*flat, np.full(n, sigma))
        Rz = np.zeros((n, 3, 3))
        Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1] = (
            np.cos(psi),
            -np.sin(psi),
            np.sin(psi),
            np.cos(psi),
        )
        Rz[:, 2, 2] = 1.0
        q = np.swapaxes(Tbl_R_Part @ S, -1, -2)
        out.append(np.abs((Rz @ q)[:, 1, 2]))
    return np.concatenate(out)


def _section_v_forms() -> tuple[table.DownhandForms, sp.Matrix]:
    eye = sp.ImmutableMatrix(sp.eye(3))
    inp = table.TableInputs(
        O_R_Torg=eye,
        C0=sp.ImmutableMatrix(rot_x(-sp.pi / 2)),
        C1=sp.ImmutableMatrix(rot_x(sp.pi / 2)),
        C2=eye,
        Tbl_R_Part=eye,
    )
    return table.derive_downhand(inp), inp.Part_R_sur[:, 2]


def table_rows() -> list[Row]:
    """Eqs. 14-15 and the Section V table (the missing eq. 50)."""
    psi = sp.Symbol("psi", real=True)
    C1 = table.matrix_symbols("C1")
    w, h = sp.Matrix(sp.symbols("w_x w_y w_z")), sp.Matrix(sp.symbols("h_x h_y h_z"))
    qb = sp.Symbol("q_b", real=True)
    A, B, D = table.triangular_coefficients(C1, w, h)
    c_row = dict(zip(C1[2, :], sp.symbols("c_x c_y c_z"), strict=True))  # c = C1^T e_z
    trig = sp.Eq(A * sp.cos(qb) + B * sp.sin(qb) + D, 0).xreplace(c_row)
    f5, m = _section_v_forms()
    sigma = f5.inputs.sigma
    mx, my, mz = m
    th3 = sp.atan2(mx, my) + sigma * sp.pi / 2
    th2 = sp.atan2(sigma * sp.sqrt(mx**2 + my**2), mz)
    ident50 = [f5.qb - th3] + [(f5.qa - th2).subs(sigma, s) for s in (1, -1)]
    m_names = dict(zip(m, sp.symbols("m_x m_y m_z"), strict=True))
    n = 300
    product = (
        r"R_F = {}^{O}R_{Torg}\,{}^{Torg}R_{Tbl}(q_a, q_b)\,{}^{Tbl}R_{Part}\,{}^{Part}R_{sur}"
    )
    return [
        Row(
            "14",
            "down-hand condition",
            "14",
            product + r",\quad " + _eq("R_F", rot_z(psi)) + r",\quad \psi = "
            r"\operatorname{atan_{2}}\left(R_{F,21}, R_{F,11}\right)",
            "agrees",
            "The normal a_sur maps to world +z; ψ is the remaining rotation about z.",
            Evidence.max_of(
                table.check_downhand(seed=SEED, n=n),
                2 * n,
                "absolute, entries of R_F - Rz(ψ)",
                "random 2-5-row tables, bases, mountings and reachable normals, both branches",
            ),
            derivations=(table.derive_downhand,),
        ),
        Row(
            "15",
            "table IK, triangular equations",
            "15",
            r"{}^{Torg}R_{Tbl} = [u_{ij}]\, R_F\, [q_{ij}],\ \left({}^{Torg}R_{Tbl}\right)_{kl} = "
            r"\sum_{i}\sum_{j} u_{ki} r_{ij} q_{jl},\quad " + sp.latex(trig),
            "typo",
            "The double sum has lost its indices: it is the matrix product [u] R_F [q], entry "
            "(k, l) = Σ_i Σ_j u_ki r_ij q_jl, with [u] = (O_R_Torg)^T, [q] = (Tbl_R_Part "
            "Part_R_sur)^T. The triangular equation a c_ψ + b s_ψ + c = 0 is what an entry of "
            "Torg_R_Tbl that does not depend on the joints gives: for the Section V table "
            "(Torg_R_Tbl)_23 = 0, and the derived ψ solves it (evidence). A general two-joint "
            "table need not have such an entry, so the derivation eliminates through the "
            "normal column instead: A cos q_b + B sin q_b + D = 0 (shown; c the third row of C1, "
            "w = C2 m, h = C0^T g, see derive/table.py), then q_a, ψ.",
            None,
            Evidence.numeric(
                _section_v_psi_equation(1000),
                "absolute",
                "Section V tables with random mountings and sur frames, both branches",
            ),
            "([u] Rz(ψ) [q])_23 = 0 on the Section V table, ψ derived",
            (table.triangular_coefficients, table.solve_psi),
        ),
        Row(
            "50",
            "Section V table joints",
            "50",
            _eq(r"\theta_3", th3.xreplace(m_names))
            + r",\quad "
            + _eq(r"\theta_2", th2.xreplace(m_names)),
            "not reproducible",
            "The equation after 'the joint variables of the table can be computed as' is "
            "missing from the paper file. Derived instead for the pitch-roll table of "
            "Section V (rows α = -π/2, +π/2, 0; θ1 = 0; m = a_sur in Tbl): the general "
            "down-hand forms reduce to the shown ones, σ = ±1 the two branches; θ3 is free "
            "when m = ±e_z.",
            None,
            Evidence.identity(sp.Matrix(ident50), "Section V reduction"),
            "general down-hand forms, specialised to the Section V table",
            (table.derive_downhand,),
        ),
    ]


# -------------------------------------------------------------------------- the arm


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
        rf"H_1 = s_1\sqrt{{{_tex(px**2 + py**2)}}},\ H_2 = {_tex(pz - d1)},\ "
        rf"\xi_1 = {_tex(xi1)},\ \xi_D = {_tex(xiD.subs(Hsq, sp.Symbol('H^2')))},\ "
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
            _eq("{}^{B}p_{6}", sp.simplify(p_fk)),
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
            _eq(r"\theta_1", ik.q[0]),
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
            r"\theta_{23} = " + _tex(compact23) + r",\quad " + defs,
            "agrees",
            "The printed atan2 arguments are (-ξ_D, +η_D): atan2(-ξ_D, η_D) + atan2(H2, H1) "
            "= atan2(η23, ξ23), the derived θ2 + θ3 (the IK solves cos θ23 = ξ23/(2 d4 H²), "
            "sin θ23 = η23/(2 d4 H²) from a 2x2 linear system). The print is the elbow "
            "branch s3 = +1 (cos θ3 ≥ 0); the other branch takes the root with sgn3, as the "
            "appendix's η_D (corrected evidence). H1 = c1 p_x + s1 p_y as printed.",
            Evidence.numeric(np.concatenate(res18), "rad", _PAIRS2),
            Evidence.numeric(np.concatenate(res18_all), "rad", _PAIRS4),
            "sgn3 on the square root (both elbow branches)",
            (arm.arm_ik,),
        ),
        Row(
            "19",
            "reach condition",
            "19",
            _eq(r"\cos^2\theta_3", cos3_sq),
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
            _eq(r"\omega", omega),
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
            _eq(r"\omega - 1", omega_m1),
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
            _eq(r"\sin\theta_3\big|_{H = C}", sp.factor(sin3.subs(H_sym, C))),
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
            r"\rho^2 = " + _tex(px**2 + py**2) + r" \geq \delta_1^2",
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
            r"\left|" + _tex(sp.cos(theta5)) + r"\right| \leq \delta_5' = \cos\delta_5",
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
            r"\cos\theta_5 = " + _tex(app_display) + r",\quad " + defs,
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
                _PAIRS4,
            ),
            Evidence.numeric(
                np.concatenate([app[b] - cos5[b] for b in branches]),
                "absolute",
                _PAIRS4,
            ),
            "(-ξ1 η23 + a_z ξ23 H1)/(2 d4 H1 H²) (the appendix), with η_D's H → H²",
            (arm.cos_theta5_appendix, arm.arm_ik),
        ),
        Row(
            "appendix",
            "η_D",
            "appendix-defs",
            r"\eta_D = s_3\sqrt{4 d_4^2 H^2 - \xi_D^2},\quad \theta_{23} = " + _tex(compact23),
            "typo",
            "η_D prints 4 d4² H where 4 d4² H² is right (then η_D = 2 d4 H |cos θ3| s3, and "
            "ξ23/(2 d4 H²), η23/(2 d4 H²) are cos θ23, sin θ23: corrected evidence). As "
            "printed the radicand is negative for most poses (no real value). H1 = "
            "sgn1 sqrt(p_x² + p_y²) = c1 p_x + s1 p_y and the other definitions agree.",
            Evidence.numeric(printed_app, "absolute, cos θ5 of the appendix", _PAIRS4),
            Evidence.numeric(
                np.concatenate([theta23["app", b[0], b[1]] for b in branches]),
                "rad, atan2(η23, ξ23) against the IK's θ2 + θ3",
                _PAIRS4,
            ),
            "H → H² in η_D",
            (arm.cos_theta5_appendix,),
        ),
        Row(
            "appendix",
            "cos θ5 in Cartesian terms",
            "appendix-cos",
            r"\cos\theta_5 = " + _tex(arm.cos_theta5_appendix(sym)),
            "agrees",
            "With η_D corrected (row above) the appendix's cos θ5 is the derived one on every "
            "(shoulder, elbow) branch.",
            Evidence.numeric(
                np.concatenate([app[b] - cos5[b] for b in branches]),
                "absolute",
                _PAIRS4,
            ),
            derivations=(arm.cos_theta5_appendix,),
        ),
    ]


# ------------------------------------------------------------------------ the track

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
            _eq("Z", Z) + r",\quad " + _eq("A_0", A0),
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
            _eq(r"{}^{O}P_{track}", (Z * A0)[:3, 3]),
            "agrees",
            "P_track = P_z + R_z e3 d_t is the translation of the product Z A0.",
            _finding_ev(f["eq29"]),
            derivations=(tr.paper_frames,),
        ),
        Row(
            "30",
            "wrist centre in B on the paper's track",
            "30",
            _eq("p", adopted.alpha + adopted.beta * ps.d_t),
            "agrees",
            "p = (R_z R_0)^t (P_w - P_z - R_z e3 d_t) under the adopted reading.",
            _finding_ev(f["eq30"]),
            derivations=(tr.affine_wrist,),
        ),
        Row(
            "31",
            "φ = H² - C²",
            "31",
            _eq(r"\phi(d)", phi_d),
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
            _eq("f(d)", tr.objective(ls)),
            "agrees",
            "The paper's 'minimize f(x) = ½ φ(x)²' (after eq. 31, untagged).",
            Evidence.identity((phi_printed**2 / 2).xreplace(on_line) - tr.objective(ls)),
            derivations=(tr.objective,),
        ),
        Row(
            "33",
            "h(x) = 0",
            "33",
            _eq("h", p_vec - ls.alpha - ls.beta * d),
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
            _eq("g_1", g1)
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
            _eq(r"\lambda", lam),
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
            _eq("d_{tb}", forms.d_tb),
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
            r"d_{ta} = d_{tb} \mp \sqrt{\Delta},\quad " + _eq(r"\Delta", forms.ta.Delta),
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
            _eq(r"\frac{dp}{dd_t} = \beta", adopted.beta),
            "agrees",
            "On M, dp = -R_0(3, :)^T dd_t = β dd_t, and |β| = 1.",
            _finding_ev(f["eq42"]),
            derivations=(tr.affine_wrist,),
        ),
        Row(
            "43",
            "shoulder-constrained problem",
            "43",
            _eq("g_1", g1),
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
            _eq("p", ls.p()),
            "agrees",
            "α = R_o^T (P_w - o), β = -R_o^T u.",
            line_identity,
            derivations=(tr.affine_wrist,),
        ),
        Row(
            "45",
            "α and β",
            "45",
            _eq(r"\alpha", alpha_b) + r",\quad " + _eq(r"\beta", beta_b),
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
            _eq(r"\rho^2(d) - \delta_1^2", sp.expand(tr.rho_squared(ls) - ls.delta1**2)),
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
            + _tex(forms.t1.d_rho_min)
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
            _eq("d_{tb}", f["eq56"].derived),
            "agrees",
            "Independent of a_q, as the paper notes.",
            _finding_ev(f["eq56"]),
            derivations=(tr.paper_track_special_case,),
        ),
        Row(
            "57",
            "d_ta on the paper's track",
            "57",
            r"d_{ta} = d_{tb} \mp \sqrt{\Delta},\quad " + _eq(r"\Delta", f["eq57"].derived),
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
            _eq(r"\left(\frac{\text{gap}}{2}\right)^2", f["eq58 radicand corrected"].derived),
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


# ----------------------------------------------------- the track model, reading by reading


def _readings(ps: tr.PaperSymbols) -> list[tuple[str, str, tuple[sp.Matrix, sp.Matrix]]]:
    """The readings of eq. 28 judged in the report: (name, description, (Z, A0))."""
    Z_lit, A0_lit = tr.paper_frames_literal(ps)
    R0 = rot_x(-sp.pi / 2)
    return [
        (
            "literal",
            "R_z = rot(z, θz), R_0 = rot(x', -π/2), A0 = [R_0, e3 d_t] as printed",
            (Z_lit, A0_lit),
        ),
        (
            "own axis",
            "as printed, but A0 translates along its own z: A0 = [R_0, R_0 e3 d_t]",
            (Z_lit, homogeneous(R0, R0 * tr.E3 * ps.d_t)),
        ),
        (
            "x'-twist in Z, σ = +1 (adopted)",
            "R_z = rot(z, θz) rot(x', -π/2), R_0 = rot(x', +π/2)",
            tr.paper_frames(ps, 1),
        ),
        (
            "x'-twist in Z, σ = -1",
            "R_z = rot(z, θz) rot(x', +π/2), R_0 = rot(x', -π/2) (the printed R_0 kept)",
            tr.paper_frames(ps, -1),
        ),
    ]


def _reading_cell(printed: sp.Expr, derived: sp.Expr, mask: np.ndarray | None = None) -> str:
    _, symbols, samples = _paper_samples()
    if derived.has(sp.nan, sp.zoo, sp.oo):
        return "— (ρ constant along the track)"
    if sp.simplify(printed - derived) == 0:
        return "0 (identity)"
    rows = samples if mask is None else samples[mask]
    cols = list(rows.T)
    with np.errstate(all="ignore"):
        p, d = (
            np.broadcast_to(np.asarray(sp.lambdify(symbols, e, "numpy")(*cols), float), len(rows))
            for e in (printed, derived)
        )
    ev = Evidence.numeric(np.abs(p - d) / np.maximum(1.0, np.abs(d)), "relative", "")
    text = ev.text.split(" (")[0]
    return text + (f" ({ev.nonreal} of {ev.n} without a real value)" if ev.nonreal else "")


def track_readings() -> dict:
    """Each reading of eq. 28 against the printed eqs. 38b-40, 56-58 (relative residuals).

    Returns ``{"columns": [...], "rows": [{"reading", "description", "u", "z_B", cells...}],
    "n": samples}``; a cell is a bucketed residual, ``0 (identity)`` for a SymPy identity.
    """
    ps, _, _ = _paper_samples()
    (x, y, z), c, s, a_q = ps.P_w, sp.cos(ps.theta_z), sp.sin(ps.theta_z), ps.a_q
    Hw2 = x**2 + y**2 + (z - ps.d1) ** 2
    xpos = _x_prime_positive()
    out = []
    for name, desc, frames in _readings(ps):
        r = tr._specialise(ps, frames)
        Z, A0 = frames
        R_z, P_z, R_0 = Z[:3, :3], Z[:3, 3], A0[:3, :3]
        eq39 = (ps.P_w - P_z).dot(R_z[:, 2]) - R_0[2, 2] * ps.d1
        dtb = r.d_tb
        eq40 = dtb**2 + ps.C**2 - Hw2 - (a_q**2 - 2 * a_q * sp.sqrt(x**2 + y**2 - dtb**2))
        eq57c = dtb**2 + ps.C**2 - Hw2 - a_q**2 + 2 * a_q * (x * c + y * s)
        cells = {
            "u": sp.latex(r.u.T),
            "z_B": sp.latex((r.R_o[:, 2]).T),
            "eq. 38b is p_y = 0": "yes" if r.beta[0] == 0 and r.beta[2] == 0 else "no",
            "eq. 39": _reading_cell(eq39, r.d_tb),
            "eq. 40 (x'_w ≥ 0)": _reading_cell(eq40, r.Delta, xpos),
            "eq. 56": _reading_cell(-x * s + y * c, r.d_tb),
            "eq. 57 (corrected)": _reading_cell(eq57c, r.Delta),
            "eq. 58 centre (printed)": _reading_cell(x * s - y * c, r.t1_centre),
            "eq. 58 radicand (corrected)": _reading_cell(
                ps.delta1**2 - (x * c + y * s - a_q) ** 2, r.t1_radicand
            ),
        }
        out.append({"reading": name, "description": desc, **cells})
    columns = [k for k in out[0] if k not in ("reading", "description")]
    return {"columns": columns, "rows": out, "n": TRACK_N}


def all_rows() -> list[Row]:
    """Every row of the report, in equation order."""
    rows = seam_rows() + table_rows() + arm_rows() + track_rows()

    def key(row: Row) -> tuple[int, str]:
        head = row.eq.split("-")[0]
        return (int(head) if head.isdigit() else 1000, row.eq)

    return sorted(rows, key=key)
