"""Audit rows of the track generalised to the OPW class (docs/opw.md, "The track,
generalised"): which case has a closed form, and the emitted kernels' residuals.

Not equations of the paper (``printed`` is empty): each row states a form of
:mod:`weldgen_derive.derivations.opw_track` and its evidence, the residuals of the
``opw_track`` group's check (:func:`weldgen_derive.groups.opw_track.kernel_residuals`:
the emitted NumPy kernels against independent geometry on random arms and tracks).
"""

from __future__ import annotations

import sympy as sp

from ...derivations import opw_track as ot
from ...derivations import track as tr
from ...groups import opw_track as gk
from ..evidence import Evidence, Row
from ._common import latex_of

__all__ = ["opw_track_rows"]

_OVER = (
    f"flange poses: {gk.N_TRACKS} random OPW arms and tracks × {gk.N_POINTS} poses, "
    "track positions within ±5000 mm"
)


def _worst(res: dict[str, float], *names: str) -> float:
    """The largest residual whose name starts with one of ``names``."""
    vals = [v for k, v in res.items() if any(k.startswith(n) for n in names)]
    if not vals:
        raise KeyError(f"no residual named {names}")
    return max(vals)


def _kind(res: dict[str, float], kind: str) -> float:
    return max(v for k, v in res.items() if k.endswith(f"[{kind}]"))


def opw_track_rows() -> list[Row]:
    """The OPW track: the unchanged shoulder bound, the three closed-form cases, the
    general track (no closed form: a bracketed root) and the measures along the track."""
    res = gk.kernel_residuals()
    s, _g = ot.derived_guarded()
    ls = s.ls
    n = gk.N_TRACKS * gk.N_POINTS
    h_sq = ot.h_squared(s)
    quart = ot.general_track_quartics(s)["H = C"]
    Hp, Hm = (h_sq.subs(s.s1, sg) for sg in (1, -1))
    product = sp.expand((Hp - ls.C**2) * (Hm - ls.C**2)) - quart.as_expr()
    rel = "relative, |H(d) - target| / (1 + |P_w - o| + |d|)"
    return [
        Row(
            "OPW track: shoulder bound",
            "shoulder bound along the track, any arm of the class",
            "",
            latex_of(sp.Eq(sp.Symbol("d_{t1}"), tr.derive_track_forms().t1.d_t1[1])),
            "agrees",
            "rho^2(d) is the quadratic of the WV15 track: d_t1 keeps its closed form "
            "(opw_track_solve.d_t1, bits 2 and 4 as track_solve's).",
            Evidence.max_of(_worst(res, "rho(d_t1)"), n, "relative", _OVER),
            derivations=(tr.solve_t1, ot.guarded_opw_track),
        ),
        Row(
            "OPW track: no shoulder offset",
            "a1 = 0: H^2 quadratic for any track (closed form)",
            "",
            latex_of(sp.Eq(sp.Symbol("H^2"), sp.expand(tr.h_squared(ls) - s.b**2))),
            "agrees",
            "With no shoulder offset H^2 = |p - c1 e3|^2 - b^2 where rho >= |b|: d_tb = -B/A "
            "(or the edge rho = |b| with the smaller |Z| where -B/A is inside the cylinder), "
            "d_ta the paper's roots with C^2 -> C^2 + b^2, each kept where rho >= |b|. "
            "Evidence: H(d_ta) - C, H(d_tb) above the sampled least H, H_min - H(d_tb) and "
            "the bits, on oblique tracks of a1 = 0 arms (the a1 = 0 arms on horizontal and "
            "vertical tracks, which take this case first, are in those rows).",
            Evidence.max_of(_kind(res, "oblique_a1_zero"), n, rel, _OVER),
            derivations=(ot.no_shoulder_offset, ot.guarded_opw_track),
        ),
        Row(
            "OPW track: horizontal",
            "conditions on rho (closed form)",
            "",
            latex_of(
                sp.Eq(
                    sp.Symbol(r"\rho_{ta}"),
                    sp.sqrt(s.b**2 + (s.a1 + sp.sqrt(ls.C**2 - sp.Symbol("Z") ** 2)) ** 2),
                )
            ),
            "agrees",
            "beta_z^2 <= 1e-26 |beta|^2: Z constant, H a function of rho; d_ta from rho^2 = "
            "(a1 + sqrt(C^2 - Z^2))^2 + b^2 (the outer side), d_tb from rho^2 = X_t^2 + b^2 "
            "with X_t = max(a1, X_min): two minimisers where the track crosses rho^2 = "
            "a1^2 + b^2 or enters the cylinder rho < |b|. Evidence includes tracks tilted by "
            "0.9e-13 (inside the tolerance); on the cylinder's edge H has an infinite slope "
            f"and the check allows {gk.EDGE_TOL:g} mm there.",
            Evidence.max_of(
                max(_kind(res, "horizontal"), _kind(res, "near_horizontal")), n, rel, _OVER
            ),
            derivations=(ot.horizontal_track, ot.guarded_opw_track),
        ),
        Row(
            "OPW track: vertical",
            "X constant, H^2 quadratic (closed form)",
            "",
            latex_of(sp.Eq(sp.Symbol("d_{tb}"), ot.vertical_track(s)["d_tb"])),
            "agrees",
            "beta_x^2 + beta_y^2 <= 1e-26 |beta|^2: X constant, d_ta = d_tb -+ "
            "sqrt(C^2 - H_min^2)/|beta_z| where X >= a1 and rho >= |b| (otherwise bit 1, "
            "even where Delta >= 0: the H = C points are on the inner side).",
            Evidence.max_of(_kind(res, "vertical"), n, rel, _OVER),
            derivations=(ot.vertical_track, ot.guarded_opw_track),
        ),
        Row(
            "OPW track: oblique",
            "a1 != 0, neither horizontal nor vertical: no closed form, a bracketed root remains",
            "",
            latex_of(sp.Eq(quart.as_expr(), 0)),
            "agrees",
            "H = C and dH^2/dd = 0 are quartics in d once the root is squared away, holding "
            "both shoulders' roots (the identity below). opw_track_solve flags the case "
            "NO_CLOSED_FORM (bit 16; d_tb, d_ta are -B/A placeholders) and the runtime "
            "solves by Brent's method on opw_track_eval (H - C, dH2), bracketed on a grid "
            "of H over the track limits widened by their span and twice the reach: the "
            "only bracketed root of the "
            "track besides cos q5 (as in the paper). Bit 16 was flagged exactly on these "
            f"tracks (mismatches: {int(_worst(res, 'NO_CLOSED_FORM_mismatch'))}).",
            Evidence.identity(product, "H = C quartic = product over the shoulders"),
            derivations=(ot.general_track_quartics,),
        ),
        Row(
            "OPW track: measures",
            "H, dH^2/dd, rho, cos q5 along the track (opw_track_eval)",
            "",
            latex_of(sp.Eq(sp.Symbol("H"), ot.h_plus(s, ls.d))),
            "agrees",
            "The '+' shoulder's H (distance to joint 2's axis) and d(H^2)/dd (against a "
            "40-digit central difference), rho, and cos q5 of the OPW IK per shoulder/elbow "
            "(against a numeric IK on the OPW DH chain).",
            Evidence.max_of(
                _worst(res, "H_rel", "dH2_rel", "rho_rel", "cos_q5_vs_numeric_ik"),
                n,
                "relative (cos q5 absolute)",
                _OVER,
            ),
            derivations=(ot.h_plus, ot.cos_q5_staged),
        ),
    ]
