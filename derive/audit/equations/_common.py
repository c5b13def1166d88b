"""What the audit rows of every topic share: the report's seed and sample count, LaTeX."""

from __future__ import annotations

from functools import cache

import sympy as sp

from ...derivations import arm, seam

__all__ = ["PAIRS2", "PAIRS4", "SEED", "N", "latex_eq", "latex_of"]

#: Seed of the report's own samples (the collected checks keep their own seeds).
SEED = 20261215
#: Configurations per numeric comparison made here.
N = 2000
#: The sample descriptions of the arm's per-branch comparisons.
PAIRS4 = f"(pose, branch) pairs: {N} poses × 4 (shoulder, elbow) branches"
PAIRS2 = f"(pose, branch) pairs: {N} poses × 2 shoulder branches, s3 = +1"

_LAMBDA = sp.Symbol("lambda", real=True)


def latex_of(expr: sp.Basic | sp.MatrixBase) -> str:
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


def latex_eq(lhs: str, expr: sp.Basic | sp.MatrixBase) -> str:
    """``lhs = `` the LaTeX of ``expr`` (:func:`latex_of`)."""
    return f"{lhs} = {latex_of(expr)}"
