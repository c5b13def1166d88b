"""Kernel groups built from the derivations: what ``generated/`` contains.

Each ``*_group()`` function turns the symbolic results of one derivation module
into :class:`~derive.codegen.Kernel` specs, substituting the numeric constants
(e.g. Table 1's lengths) at emission.
"""

from __future__ import annotations

import sympy as sp

from . import arm
from .codegen import Arg, Kernel, KernelGroup, Output

__all__ = ["arm_group", "all_groups"]

_T_DOC = "pose B_T_6 of the flange in the arm base frame B, row-major 4x4, mm"


def _pose_subs(sym: arm.ArmSymbols, T: Arg) -> dict[sp.Symbol, sp.Symbol]:
    tsyms = T.symbols()
    return {sym.T[i, j]: tsyms[4 * i + j] for i in range(4) for j in range(4)}


def _branch_subs(sym: arm.ArmSymbols, signs: tuple[int, int, int]) -> dict[sp.Symbol, int]:
    return dict(zip((sym.s1, sym.s3, sym.s5), signs, strict=True))


def arm_group(dims: dict[str, int] | None = None) -> KernelGroup:
    """FK, all-branch IK and singularity measures of the WV15 (Table 1)."""
    dims = dims or arm.WV15
    sym = arm.ArmSymbols.make()
    nums = {sym.d1: dims["d1"], sym.a2: dims["a2"], sym.d4: dims["d4"]}

    q = Arg("q", (6,), doc="arm joint angles theta1..theta6, rad")
    q_syms = q.symbols()
    T06 = arm.forward_kinematics(sym)[-1].subs(nums).subs(dict(zip(sym.q, q_syms, strict=True)))
    fk = Kernel(
        name="arm_fk",
        doc="forward kinematics B_T_6(q) of the WV15 arm (Table 1, standard DH)",
        source="derive/arm.py:forward_kinematics",
        equations="eq. 16",
        inputs=(q,),
        outputs=(Output("T", (4, 4), tuple(T06), doc=_T_DOC),),
    )

    T = Arg("T", (4, 4), doc=_T_DOC)
    eps_len = Arg("eps_len", batched=False, doc="mm: rho or H below this is singular")
    eps_ang = Arg("eps_ang", batched=False, doc="|sin theta5| below this is the wrist singularity")
    tsub = _pose_subs(sym, T)
    tsub[sym.eps_len] = eps_len.symbols()[0]
    tsub[sym.eps_ang] = eps_ang.symbols()[0]
    ik = arm.arm_ik(sym)
    q_exprs: list[sp.Expr] = []
    status: list[sp.Expr] = []
    for signs in arm.BRANCHES:
        sub = {**nums, **_branch_subs(sym, signs)}
        q_exprs += [e.subs(sub).subs(tsub) for e in ik.q]
        status.append(ik.status.subs(sub).subs(tsub))
    ik_kernel = Kernel(
        name="arm_ik",
        doc="all eight closed-form IK branches of the WV15, branch b = (shoulder, elbow, wrist) "
        "signs in the order +++ ++- +-+ +-- -++ -+- --+ ---",
        source="derive/arm.py:arm_ik",
        equations="eqs. 17-24",
        inputs=(T, eps_len, eps_ang),
        outputs=(
            Output("q", (8, 6), tuple(q_exprs), doc="theta1..theta6 of each branch, rad"),
            Output(
                "status",
                (8,),
                tuple(status),
                ctype="int",
                doc="bit mask per branch: 1 out of reach, 2 shoulder singular (theta1 free), "
                "4 wrist singular (theta4 free), 8 wrist centre on the shoulder",
            ),
        ),
    )

    p = Arg("p", (3,), doc="wrist centre in the arm base frame B, mm")
    a = Arg("a", (3,), doc="approach vector (z of frame 6) in B, unit")
    msub = {sym.T[i, 3]: p.symbols()[i] for i in range(3)}
    msub.update({sym.T[i, 2]: a.symbols()[i] for i in range(3)})
    msub[sym.eps_len] = eps_len.symbols()[0]
    cos5 = [
        ik.cos_q5.subs({**nums, sym.s1: s1, sym.s3: s3}).subs(msub)
        for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1))
    ]
    measures = Kernel(
        name="arm_measures",
        doc="singularity measures from the wrist centre p and approach a alone: "
        "H (shoulder to wrist centre), rho = sqrt(px^2 + py^2), cos theta5 per (shoulder, elbow)",
        source="derive/arm.py:arm_ik",
        equations="eqs. 18-24, 48",
        inputs=(p, a, eps_len),
        outputs=(
            Output("H", (), (ik.H.subs(nums).subs(msub).subs({sym.s1: 1}),), doc="mm, eq. 18"),
            Output("rho", (), (ik.rho.subs(msub),), doc="mm, eq. 23"),
            Output("cos_q5", (4,), tuple(cos5), doc="cos theta5 for (s1, s3) = ++ +- -+ --"),
        ),
    )
    return KernelGroup("arm", "Cybotech WV15 arm: FK, IK, singularity measures", (fk, ik_kernel, measures))


def all_groups() -> list[KernelGroup]:
    """Every kernel group of ``generated/``, in emission order."""
    return [arm_group()]
