"""Audit rows of the positioner's down-hand IK: eqs. 14-15 and Section V's table.

The findings of :mod:`weldgen_derive.derivations.table`, collected and judged.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ...derivations import table
from ...derivations.dh import rot_x, rot_z
from ...derivations.verify import random_rotation
from ..evidence import Evidence, Row
from ._common import SEED, latex_eq

__all__ = ["section_v_forms", "table_rows"]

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


def section_v_forms() -> tuple[table.DownhandForms, sp.Matrix]:
    """:func:`~weldgen_derive.derivations.table.derive_downhand` on the Section V table
    (``C0 = Rx(-pi/2)``, ``C1 = Rx(pi/2)``, ``O_R_Torg = C2 = Tbl_R_Part = I``), and the
    symbolic normal ``m`` (the third column of ``Part_R_sur``, 3x1) it is written in."""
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
    f5, m = section_v_forms()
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
            product + r",\quad " + latex_eq("R_F", rot_z(psi)) + r",\quad \psi = "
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
            "w = C2 m, h = C0^T g, see derive/derivations/table.py), then q_a, ψ.",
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
            latex_eq(r"\theta_3", th3.xreplace(m_names))
            + r",\quad "
            + latex_eq(r"\theta_2", th2.xreplace(m_names)),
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
