"""Audit rows of the seam and the weld frame: eqs. 6-13 and 51-54 (Section II, Section V).

The findings of :mod:`weldgen_derive.derivations.seam`, collected and judged.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ...derivations import seam
from ..evidence import Evidence, Row
from ._common import SEED, latex_eq, latex_of

__all__ = ["seam_rows"]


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
            latex_eq("{}^{Part}P_{sur}", seam.weld_point(r, al, z)),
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
            latex_eq(r"\operatorname{surf}_{\text{eq. 51}}", forms.surface),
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
            r"a_{sur} = \frac{1}{\lVert\nabla\operatorname{surf}\rVert}" + latex_of(grad),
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
            latex_eq(
                r"(r, \alpha, z)_{\text{eqs. 52-53}}", sp.Matrix([forms.r, forms.alpha, forms.z])
            ),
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
            r"o_{sur} = \frac{1}{b_0}" + latex_of(dP) + r",\quad " + latex_eq("b_0", speed),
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
            latex_eq(r"n_{sur}\ (\text{basis } e_r, e_\alpha, e_z)", n_cyl),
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
            latex_eq("x_w", seam.weave_offset()),
            "agrees",
            "With the travelled arc length s = V_p t.",
            Evidence.identity(x_w - seam.weave_offset().subs(seam.S, V_p * t)),
            derivations=(seam.weave_offset,),
        ),
        Row(
            "13",
            "weaved weld point",
            "13",
            latex_eq("{}^{Part}P_{weld}", P_sur + seam.weave_offset() * n_sur),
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
            latex_eq(r"\operatorname{surf}", forms.surface),
            "agrees",
            "Used as printed (example cell examples/skewed_pipe.toml).",
            Evidence.identity(forms.surface - (r - (z - 1000) ** 2 / 100**2 - 100)),
            derivations=(seam.paper_seam,),
        ),
        Row(
            "52-53",
            "spiral seam",
            "52-53",
            latex_eq(r"(r, \alpha, z)", sp.Matrix([forms.r, forms.alpha, forms.z])),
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
            latex_eq(r"\frac{ds}{d\lambda}", forms.speed),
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
            "k² → r² k² in the integrand: $"
            + latex_of(printed54)
            + r" \to "
            + latex_of(forms.speed)
            + "$",
            (seam.arc_length_speed, seam.arc_length_comparison),
        ),
    ]
