"""The paper's track model, reading by reading: each reading of eq. 28 against the
printed eqs. 38b-40, 56-58 (relative residuals over the track's seeded samples).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ...derivations import track as tr
from ...derivations.dh import homogeneous, rot_x
from ..evidence import Evidence
from .track import TRACK_N, _paper_samples, _x_prime_positive

__all__ = ["track_readings"]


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
