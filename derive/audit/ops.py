"""The op-count budget: the paper's Steps 1-7 against our kernels, counted after CSE.

Counts are read off emitted C by :func:`weldgen_derive.codegen.opcount.count_c_ops`, from two
sources:

* the shipped kernels of ``generated/`` (their manifest entries), and the per-cell
  seam kernels of the paper's spiral, emitted here with
  :func:`weldgen_derive.groups.cell.seam_group` exactly as the runtime emits them for
  ``examples/skewed_pipe.toml``;
* report-only kernels, emitted here with the same CSE and counter but never written to
  ``generated/``: the work a step does on the paper's own cell (the track of Section V
  item 9 under the adopted reading of eq. 28, one (shoulder, elbow) branch), the one-branch
  IK, and the matrix product the runtime does in NumPy (Step 7's ``B_T_6``; Step 1's
  composition is the shipped kernel ``table_pose``).

A row is *same work* when it computes what the paper's step computes on the paper's cell;
only those rows carry the claim "ours <= paper" (every counted category). Rows doing more
or different work say what and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from ..codegen import Arg, Kernel, KernelGroup, Output, emit_group
from ..derivations import arm, seam
from ..derivations import track as tr
from ..groups.cell import seam_group

__all__ = [
    "CATEGORIES",
    "PAPER_COST_US",
    "PAPER_K",
    "PAPER_STEPS",
    "PAPER_TOTAL_PRINTED",
    "OpRow",
    "op_rows",
    "paper_total",
]

#: The categories the paper counts (m, a, div, sqrt, f), in our counter's names.
CATEGORIES = ("mul", "add", "div", "sqrt", "call")
_SYMBOL = {"mul": "m", "add": "a", "div": "div", "sqrt": "sqrt", "call": "f"}

#: "Computational Issues", per step (Step 6 per iteration of Steps 3-5).
PAPER_STEPS: dict[str, dict[str, int]] = {
    "1": {"mul": 73, "add": 38, "call": 4},
    "2": {"mul": 15, "add": 15, "sqrt": 1},
    "3": {"mul": 24, "add": 18},
    "4": {"mul": 8, "add": 6, "sqrt": 1},
    "5": {"mul": 25, "add": 11, "sqrt": 1, "div": 1},
    "6": {"mul": 57, "add": 35, "sqrt": 2, "div": 1},
    "7": {"mul": 9, "add": 6},
}
#: "usually k = 5" iterations of Steps 3-5 in Step 6.
PAPER_K = 5
#: The total as printed: "greater than 439m + 269a + 10sqrt + 4f + 6div".
PAPER_TOTAL_PRINTED = {"mul": 439, "add": 269, "sqrt": 10, "call": 4, "div": 6}
#: Microseconds per operation on the 16 MHz 68020 + 68881, as the paper states them.
PAPER_COST_US = {"mul": 5.87, "add": 4.66, "sqrt": 7.9, "call": 28.47, "div": 7.78}

Ops = dict[str, int]


def _ops(d: dict[str, int] | None = None) -> Ops:
    return {c: int((d or {}).get(c, 0)) for c in CATEGORIES}


def add_ops(*parts: Ops, scale: int = 1) -> Ops:
    """Sum of op counts (each category), times ``scale``."""
    return {c: scale * sum(p.get(c, 0) for p in parts) for c in CATEGORIES}


def fmt_ops(ops: Ops) -> str:
    """``73m + 38a + 4f`` in the paper's notation (zero categories left out)."""
    parts = [f"{ops[c]}{_SYMBOL[c]}" if c in ("mul", "add", "call") else f"{ops[c]} {_SYMBOL[c]}"
             for c in CATEGORIES if ops.get(c)]  # fmt: skip
    return " + ".join(parts) if parts else "0"


def paper_total(k: int = PAPER_K) -> Ops:
    """Steps 1-7 with ``k`` iterations in Step 6 (the print's total is this for k = 5,
    except its sqrt count)."""
    steps = [_ops(PAPER_STEPS[s]) for s in "12345"]
    return add_ops(*steps, add_ops(_ops(PAPER_STEPS["6"]), scale=k), _ops(PAPER_STEPS["7"]))


def paper_cost_us(ops: Ops) -> float:
    """Time of ``ops`` at the paper's per-operation times (68020 + 68881), microseconds."""
    return sum(ops[c] * PAPER_COST_US[c] for c in CATEGORIES)


@dataclass(frozen=True)
class OpRow:
    """One line of the op-count table.

    ``paper`` is the paper's count for ``step`` (None where the paper has none);
    ``same_work`` marks the rows that carry the claim ``ours <= paper``.
    """

    step: str
    what: str
    kernels: str
    ours: Ops
    paper: Ops | None
    same_work: bool
    note: str
    extra: dict[str, int] = field(default_factory=dict)

    def to_json(self) -> dict:
        return {
            "step": self.step,
            "what": self.what,
            "kernels": self.kernels,
            "ours": self.ours,
            "paper": self.paper,
            "same_work": self.same_work,
            "note": self.note,
            "not_counted_by_the_paper": self.extra,
        }


# --------------------------------------------------------------- report-only kernels


def _count(kernels: list[Kernel]) -> dict[str, dict[str, int]]:
    """Emit kernels (not written anywhere) and read their op counts, all categories."""
    emitted = emit_group(KernelGroup("report", "report-only kernels", tuple(kernels)))
    return {k["name"]: k["ops"] for k in emitted.manifest["kernels"]}


def _kernel(name: str, inputs: list[Arg], outputs: list[Output], doc: str) -> Kernel:
    return Kernel(name, doc, (), tuple(inputs), tuple(outputs))


def _out(name: str, exprs: list[sp.Expr], shape: tuple[int, ...] | None = None) -> Output:
    return Output(name, shape if shape is not None else (len(exprs),), tuple(exprs))


def _rigid(name: str) -> tuple[Arg, sp.Matrix]:
    """A constant rigid transform (3x4 input, last row 0 0 0 1)."""
    a = Arg(name, (3, 4), batched=False)
    return a, sp.Matrix.vstack(a.matrix(), sp.Matrix([[0, 0, 0, 1]]))


@dataclass(frozen=True)
class _PaperCell:
    """Kernel arguments of the paper's track (Section V item 9, adopted reading)."""

    c: Arg = field(default_factory=lambda: Arg("c", batched=False, doc="cos theta_z"))
    s: Arg = field(default_factory=lambda: Arg("s", batched=False, doc="sin theta_z"))
    a_q: Arg = field(default_factory=lambda: Arg("a_q", batched=False))
    C: Arg = field(default_factory=lambda: Arg("C", batched=False))
    delta1: Arg = field(default_factory=lambda: Arg("delta1", batched=False))
    P_w: Arg = field(default_factory=lambda: Arg("P_w", (3,)))
    a_w: Arg = field(default_factory=lambda: Arg("a_w", (3,)))
    d: Arg = field(default_factory=lambda: Arg("d"))

    def subs(self, ps: tr.PaperSymbols) -> dict[sp.Basic, sp.Basic]:
        sym = {sp.cos(ps.theta_z): self.c, sp.sin(ps.theta_z): self.s, ps.a_q: self.a_q}
        sym |= {ps.C: self.C, ps.delta1: self.delta1, ps.d_t: self.d}
        out: dict[sp.Basic, sp.Basic] = {k: v.symbols()[0] for k, v in sym.items()}
        out |= dict(zip(ps.P_w, self.P_w.symbols(), strict=True))
        out[ps.d1] = arm.WV15["d1"]
        return out


def _paper_track_kernels() -> list[Kernel]:
    """Steps 2-5 and 7 as the paper does them on its own track, one branch (++)."""
    ps = tr.PaperSymbols.make()
    r = tr._specialise(ps, tr.paper_frames(ps, 1))
    cell = _PaperCell()
    sub = cell.subs(ps)

    def on(e: sp.Expr) -> sp.Expr:
        return sp.sympify(e).subs(sub)

    d_tb = on(r.d_tb)
    root = sp.sqrt(sp.Max(0, on(r.Delta)))
    step2 = _kernel(
        "paper_step2",
        [cell.P_w, cell.c, cell.s, cell.a_q, cell.C],
        [_out("d_tb", [d_tb], ()), _out("d_ta", [d_tb - root, d_tb + root])],
        "eqs. 56-57 (corrected) as derived: d_tb and both d_ta",
    )
    R_o = r.R_o.applyfunc(on)
    p = (r.alpha + r.beta * ps.d_t).applyfunc(on)
    a = R_o.T * cell.a_w.matrix()
    step3 = _kernel(
        "paper_step3",
        [cell.P_w, cell.a_w, cell.d, cell.c, cell.s, cell.a_q],
        [_out("p", list(p)), _out("a", list(a))],
        "eq. 30 and Step 3's a = (R_z R_0)^T R_w e3",
    )
    pa, aa, rho = Arg("p", (3,)), Arg("a", (3,)), Arg("rho")
    px, py, _ = pa.symbols()
    ok = sp.Piecewise((1, sp.sqrt(px**2 + py**2) >= cell.delta1.symbols()[0]), (0, True))
    step4 = _kernel(
        "paper_step4",
        [pa, cell.delta1],
        [_out("rho", [sp.sqrt(px**2 + py**2)], ()), Output("ok", (), (ok,), ctype="int")],
        "eq. 23's check: rho = sqrt(px^2 + py^2) >= delta1 (rho is the appendix's H1)",
    )
    radicand = sp.sqrt(sp.Max(0, on(r.t1_radicand)))
    tb_in = Arg("d_tb")
    step4_active = _kernel(
        "paper_step4_active",
        [cell.P_w, cell.c, cell.s, cell.a_q, cell.delta1, tb_in],
        [_out("d_t1", [tb_in.symbols()[0] - radicand, tb_in.symbols()[0] + radicand])],
        "eq. 58 (corrected), centre d_tb from Step 2: only when the check fails",
    )
    sym, ik = arm.derived_ik()
    T = sym.T
    nums = {sym.d1: arm.WV15["d1"], sym.a2: arm.WV15["a2"], sym.d4: arm.WV15["d4"]}
    nums |= {sym.s1: 1, sym.s3: 1}
    to_pa = {T[i, 3]: pa.symbols()[i] for i in range(3)} | {
        T[i, 2]: aa.symbols()[i] for i in range(3)
    }
    appendix = arm.cos_theta5_appendix(sym).subs(nums).xreplace(to_pa)
    appendix = appendix.subs(sp.sqrt(px**2 + py**2), rho.symbols()[0])
    step5 = _kernel(
        "paper_step5",
        [pa, aa, rho],
        [_out("cos_q5", [appendix], ())],
        "cos theta5 (the appendix's form, eta_D corrected), shoulder and elbow +, "
        "H1 = rho from Step 4",
    )
    eps = Arg("eps_len", batched=False)
    ik_form = ik.cos_q5.subs(nums).xreplace(to_pa | {sym.eps_len: eps.symbols()[0]})
    step5_ik = _kernel(
        "paper_step5_ik_form",
        [pa, aa, eps],
        [_out("cos_q5", [ik_form], ())],
        "cos theta5 as the shipped kernels write it ((3_R_6)_33), one branch",
    )
    nw, ow = Arg("n_w", (3,)), Arg("o_w", (3,))
    step7 = _kernel(
        "paper_step7",
        [nw, ow, cell.c, cell.s],
        [_out("n", list(R_o.T * nw.matrix())), _out("o", list(R_o.T * ow.matrix()))],
        "B_T_6's n and o columns (a and p are Step 3's): (R_z R_0)^T applied",
    )
    return [step2, step3, step4, step4_active, step5, step5_ik, step7]


def _base_pose() -> Kernel:
    """Step 7's ``B_T_6 = O_T_B(d)^-1 O_T_6`` on the general track (NumPy at run time)."""
    O_T_6 = Arg("O_T_6", (3, 4))
    R_o, o, u = (
        Arg("R_o", (3, 3), batched=False),
        Arg("o", (3,), batched=False),
        Arg("u", (3,), batched=False),
    )
    d = Arg("d")
    M = O_T_6.matrix()
    Rt = R_o.matrix().T
    pos = Rt * (M[:, 3] - o.matrix() - u.matrix() * d.symbols()[0])
    return _kernel(
        "base_pose",
        [O_T_6, R_o, o, u, d],
        [_out("B_T_6", list(sp.Matrix.hstack(Rt * M[:, :3], pos)), (3, 4))],
        "the arm's pose in its base frame",
    )


def _ik_one_branch() -> Kernel:
    """One branch (+++) of the shipped ``arm_ik``, same expressions."""
    sym, ik = arm.derived_ik()
    T = Arg("T", (4, 4))
    eps_len, eps_ang = Arg("eps_len", batched=False), Arg("eps_ang", batched=False)
    tsub = dict(zip(list(sym.T), T.symbols(), strict=True))
    tsub |= {sym.eps_len: eps_len.symbols()[0], sym.eps_ang: eps_ang.symbols()[0]}
    sub = {sym.d1: arm.WV15["d1"], sym.a2: arm.WV15["a2"], sym.d4: arm.WV15["d4"]}
    sub |= {sym.s1: 1, sym.s3: 1, sym.s5: 1}
    q = [e.subs(sub).xreplace(tsub) for e in ik.q]
    status = ik.status.subs(sub).xreplace(tsub)
    return _kernel(
        "arm_ik_one_branch",
        [T, eps_len, eps_ang],
        [_out("q", q), Output("status", (), (status,), ctype="int")],
        "the closed-form IK of branch +++ only",
    )


def report_kernel_ops() -> dict[str, dict[str, int]]:
    """Op counts (all categories) of every report-only kernel and of the paper's spiral."""
    kernels = [*_paper_track_kernels(), _base_pose(), _ik_one_branch()]
    counts = _count(kernels)
    spiral = emit_group(seam_group(*seam.paper_seam()[:4]))
    counts |= {f"{k['name']}[spiral]": k["ops"] for k in spiral.manifest["kernels"]}
    return counts


# ------------------------------------------------------------------------- the table


def _split(all_ops: dict[str, int]) -> tuple[Ops, dict[str, int]]:
    ours = _ops(all_ops)
    extra = {k: v for k, v in all_ops.items() if k not in CATEGORIES and v}
    return ours, extra


def op_rows(shipped: dict[str, dict[str, int]]) -> list[OpRow]:
    """The op-count table. ``shipped``: manifest ops of the generated kernels by name."""
    rep = report_kernel_ops()
    allk = {**shipped, **rep}

    def ops(*names: str, scale: int = 1) -> tuple[Ops, dict[str, int]]:
        total: dict[str, int] = {}
        for n in names:
            for c, v in allk[n].items():
                total[c] = total.get(c, 0) + scale * v
        return _split(total)

    P = {s: _ops(v) for s, v in PAPER_STEPS.items()}
    rows: list[OpRow] = []

    def row(step, what, names, paper, same, note, scale=1):
        ours, extra = ops(*names, scale=scale)
        rows.append(OpRow(step, what, " + ".join(names), ours, paper, same, note, extra))

    row(
        "1",
        "weld pose O_T_w from the trajectory",
        ["seam_frame[spiral]", "table_branches", "table_pose"],
        P["1"],
        False,
        "Different work: the sur frame of a general surface (a per-cell kernel, here the "
        "paper's spiral), with fault measures; the down-hand IK of a general two-joint table, "
        "both branches with the singularity flags the continuity rule reads and the joints' "
        "cos/sin in closed form (table_branches, table_downhand without psi and the reach "
        "flags); the full chain O_T_Torg, table, part, torch and tool (table_pose, from the "
        "chosen branch's cos/sin: part frame, world weld point, psi, down-hand error, the "
        "check |R_F - Rz(psi)|, flange; its 2 f are two atan2; the table top, world sur "
        "frame and torch tip are constant transforms of these, formed only when asked for). "
        "The paper does not say what its 73m + 38a + 4f cover.",
    )
    row(
        "2",
        "d_tb and d_ta (Stage 1)",
        ["paper_step2"],
        P["2"],
        True,
        "Same work: eqs. 56-57 (corrected) as derived, on the paper's track.",
    )
    row(
        "2 (shipped)",
        "track_solve: every closed form of the track",
        ["track_solve"],
        P["2"],
        False,
        "More work: a general track (any R_o, o, u), also the line α, β, H_min, the shoulder "
        "roots d_t1 (eq. 47, once per sample instead of in Step 4) and a_B (Step 3's a, "
        "independent of d), with guarded divisions and status flags.",
    )
    row(
        "3",
        "p and a in B",
        ["paper_step3"],
        P["3"],
        True,
        "Same work: eq. 30 and a = (R_z R_0)^T R_w e3 on the paper's track.",
    )
    row(
        "4",
        "θ1 check (eq. 23)",
        ["paper_step4"],
        P["4"],
        True,
        "Same work: ρ = sqrt(p_x² + p_y²) ≥ δ1 (ρ is the appendix's H1, reused by Step 5). "
        "The new d_t of eq. 47 is needed only when the check fails (next row), as Step 5's "
        "Brent search is not in Step 5's count either.",
    )
    row(
        "4 (active)",
        "d_t1 when the check fails",
        ["paper_step4_active"],
        None,
        False,
        "Eq. 58 (corrected) with d_tb from Step 2; not in the paper's per-step figure.",
    )
    row(
        "5",
        "cos θ5 (eq. 48 / appendix)",
        ["paper_step5"],
        P["5"],
        True,
        "Same work: the appendix's cos θ5 (η_D corrected), one (shoulder, elbow) branch, "
        "H1 = ρ from Step 4.",
    )
    row(
        "5 (shipped form)",
        "cos θ5 as (³R₆)₃₃, one branch",
        ["paper_step5_ik_form"],
        P["5"],
        False,
        "The form the shipped kernels use (the IK's own, via c1, s1, cos θ23, sin θ23 with "
        "its guards): more operations than the appendix's; equal values (see eq. 48).",
    )
    row(
        "3-5 (shipped)",
        "track_eval: p, H, ρ, cos θ5 × 4 branches",
        ["track_eval"],
        P["6"],
        False,
        "More work: a general track, H as well, cos θ5 for all four (shoulder, elbow) "
        "branches, guards; a is computed once per sample in track_solve.",
    )
    per_iter = add_ops(*(ops(n)[0] for n in ("paper_step3", "paper_step4", "paper_step5")))
    rows.append(
        OpRow(
            "6",
            f"k × (Steps 3-5), k = {PAPER_K}",
            f"{PAPER_K} × (paper_step3 + paper_step4 + paper_step5)",
            add_ops(per_iter, scale=PAPER_K),
            add_ops(P["6"], scale=PAPER_K),
            True,
            "Same work, with the paper's k.",
        )
    )
    row(
        "6 (shipped)",
        "wrist iteration: one track_eval evaluation",
        ["track_eval"],
        P["6"],
        False,
        "Different work: the roots of |cos θ5(d)| = δ5 are bracketed on a 257-point grid "
        "over the whole track (so that every root is found, not only a nearby one) and "
        "refined by Brent's method; per evaluation as shown (how many evaluations a sample "
        "makes is counted by `make bench`, docs/benchmarks.md). Only samples with an "
        "active wrist constraint iterate (none on the skewed pipe).",
    )
    row(
        "7",
        "B_T_6 (n and o columns)",
        ["paper_step7"],
        P["7"],
        True,
        "Same work, as far as the paper's 9m + 6a can go: it counts no transcendental call, "
        "so it cannot include solving for θ1..θ6 (at least six atan2); it fits (R_z R_0)^T "
        "applied to n and o (a and p are Step 3's).",
    )
    row(
        "7 (shipped)",
        "B_T_6, IK of all eight branches, measures",
        ["base_pose", "arm_ik", "arm_measures"],
        P["7"],
        False,
        "More work: B_T_6 on a general track (NumPy at run time, counted as a kernel), the "
        "closed-form IK of all eight branches with status flags (the coordinator follows "
        "one, chosen by continuity), and H, ρ, cos θ5 of the final pose.",
    )
    row(
        "7 (one branch)",
        "IK of branch +++",
        ["arm_ik_one_branch"],
        None,
        False,
        "The closed-form IK alone, one branch: what solving for θ1..θ6 costs (the paper "
        "counts none of it).",
    )
    return rows


def totals(rows: list[OpRow]) -> dict[str, Ops]:
    """Same-work totals of Steps 2-7 (k = 5) against the paper's, and the paper's own sums."""
    same = [r for r in rows if r.same_work]
    ours_2_7 = add_ops(*(r.ours for r in same))
    paper_2_7 = add_ops(*(r.paper for r in same if r.paper is not None))
    return {
        "ours_same_work_steps_2_7": ours_2_7,
        "paper_steps_2_7": paper_2_7,
        "paper_steps_1_7": paper_total(),
        "paper_printed_total": _ops(PAPER_TOTAL_PRINTED),
    }
