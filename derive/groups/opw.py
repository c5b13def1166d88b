"""Kernel group ``opw``: FK, all-branch IK and measures of any arm of the OPW class.

Specs built from :mod:`weldgen_derive.derivations.opw` with the arm's parameters and
joint map as kernel inputs (docs/opw.md), and the numeric check run on the emitted
NumPy text by ``make derive``. The kernels take and give the robot's own joint values
``q_i = sign_i (q_opw_i + offset_i)``; the IK folds the joint map into its atan2
arguments, ``sign (atan2(y, x) + off) = atan2(sign (y cos off + x sin off),
x cos off - y sin off)``, so each angle comes out in (-pi, pi] without a wrap, and the
wrist '-' branch is the flip of the '+' one (no atan2 of its own).
"""

from __future__ import annotations

import types
from functools import cache

import numpy as np
import sympy as sp

from ..codegen import Arg, Kernel, KernelGroup, Output
from ..derivations import opw
from ..derivations.dh import DHRow
from ..derivations.verify import random_rotation, wrap_angle

_BITS = dict(opw.IK_STATUS_BITS)
#: The bits that make a branch invalid (out of reach, wrist centre on joint 2's axis).
_UNREACHED = _BITS["OUT_OF_REACH"] | _BITS["ELBOW_FOLDED"]

#: Emission order of the discovered groups (lower first): after ``arm``.
ORDER = 15
#: Every residual of :func:`check` must be at or below this.
TOLERANCE = 1e-9
N_ARMS = 24
N_SAMPLES = 400
SEED = 20261222

_T_DOC = "pose B_T_6 of the flange in the arm base frame B (OPW base), row-major 4x4, mm"
_OPW_DOC = "OPW parameters (a1, a2, b, c1, c2, c3, c4), mm (docs/opw.md)"
_MAP_DOC = (
    "joint map (sign_1..sign_6, offset_1..offset_6): +-1 and rad; "
    "q_i = sign_i (q_opw_i + offset_i)"
)
_STATUS_DOC = (
    "bit mask per branch: 1 out of reach, 2 shoulder singular (joint 1 free where rho < "
    "eps_len), 4 wrist singular (joint 4 free), 8 wrist centre on joint 2's axis"
)


def _sym(name: str) -> sp.Symbol:
    return sp.Symbol(f"opw_{name}", real=True)


class _Params:
    """The shared inputs ``opw[7]``, ``joint_map[12]`` and what the kernels derive from
    them once: ``L3``, and ``cos``, ``sin`` of each offset (bindings)."""

    def __init__(self) -> None:
        self.opw = Arg("opw", (7,), batched=False, doc=_OPW_DOC)
        self.joint_map = Arg("joint_map", (12,), batched=False, doc=_MAP_DOC)
        self.P = self.opw.symbols()
        J = self.joint_map.symbols()
        self.sign, self.off = J[:6], J[6:]
        self.co = [_sym(f"co{i + 1}") for i in range(6)]
        self.so = [_sym(f"so{i + 1}") for i in range(6)]
        self.L3 = _sym("L3")
        a2, c3 = self.P[1], self.P[5]
        self.bindings: list[tuple[sp.Symbol, sp.Expr]] = [(self.L3, sp.sqrt(a2**2 + c3**2))]
        for i in range(6):
            self.bindings += [(self.co[i], sp.cos(self.off[i])), (self.so[i], sp.sin(self.off[i]))]

    def subs(self, sym: opw.OPWSymbols, *, joint_map: bool = True) -> dict[sp.Symbol, sp.Expr]:
        """The derivation's parameter symbols -> the inputs; the free angles ``q1_free =
        -offset_1``, ``q4_free = -offset_4`` (the robot's joints 1 and 4 at 0), or 0
        (OPW values) without a joint map."""
        out: dict[sp.Symbol, sp.Expr] = dict(zip(sym.params, self.P, strict=True))
        out[sym.L3] = self.L3
        if joint_map:
            out[sym.q1_free], out[sym.q4_free] = -self.off[0], -self.off[3]
        else:
            out[sym.q1_free], out[sym.q4_free] = sp.S.Zero, sp.S.Zero
        return out

    def trig(self) -> dict[sp.Expr, sp.Symbol]:
        """``cos(offset_i) -> co_i``, ``sin(offset_i) -> so_i``."""
        out: dict[sp.Expr, sp.Symbol] = {}
        for i in range(6):
            out[sp.cos(self.off[i])] = self.co[i]
            out[sp.sin(self.off[i])] = self.so[i]
        return out

    def fold(self, i: int, expr: sp.Expr) -> sp.Expr:
        """The robot's joint ``i`` (0-based) of the OPW angle ``expr``, in (-pi, pi].

        ``atan2(y, x)`` folds into ``atan2(sign (y co + x so), x co - y so)``; a
        ``Piecewise`` folds piece by piece; a constant piece (a free angle) must be a
        multiple of pi once mapped, and gives 0 or pi.
        """
        if isinstance(expr, sp.Piecewise):
            return _pw(*((self.fold(i, v), c) for v, c in expr.args))
        sg, co, so = self.sign[i], self.co[i], self.so[i]
        if isinstance(expr, sp.atan2):
            y, x = expr.args
            return sp.atan2(sg * (y * co + x * so), x * co - y * so)
        k = sp.simplify(sp.expand(expr + self.off[i]) / sp.pi)
        if not k.is_Integer:
            raise AssertionError(f"free angle {expr} of joint {i + 1} is not a multiple of pi")
        return sp.pi if k % 2 else sp.S.Zero


def _pw(*args: tuple[sp.Expr, sp.Basic]) -> sp.Expr:
    return sp.Piecewise(*args, evaluate=False)


def _turn_pi(theta: sp.Expr) -> sp.Expr:
    """``theta + pi`` in (-pi, pi], theta in (-pi, pi]."""
    positive = sp.StrictGreaterThan(theta, 0, evaluate=False)
    return _pw((theta - sp.pi, positive), (theta + sp.pi, True))


def _wrap_once(x: sp.Expr) -> sp.Expr:
    """``x`` in (-3 pi, 3 pi) to (-pi, pi] by one turn."""
    return _pw(
        (x - 2 * sp.pi, sp.StrictGreaterThan(x, sp.pi, evaluate=False)),
        (x + 2 * sp.pi, sp.LessThan(x, -sp.pi, evaluate=False)),
        (x, True),
    )


def _needed(
    bindings: list[tuple[sp.Symbol, sp.Expr]], outputs: list[sp.Expr]
) -> tuple[tuple[sp.Symbol, sp.Expr], ...]:
    """The bindings some output reads, directly or through others, in order."""
    need: set[sp.Symbol] = set().union(*(sp.sympify(e).free_symbols for e in outputs))
    for b, e in reversed(bindings):
        if b in need:
            need |= sp.sympify(e).free_symbols
    return tuple((b, e) for b, e in bindings if b in need)


class _Branches:
    """The derivation's eight branches with the kernel's inputs substituted."""

    def __init__(self, prm: _Params, tsub: dict[sp.Symbol, sp.Expr], *, joint_map: bool = True):
        sym, _ = opw.derived_opw_ik()
        br = _branches()
        self.sym, self.prm = sym, prm
        sub = {**prm.subs(sym, joint_map=joint_map), **tsub}
        trig = prm.trig()
        self.bindings = [(s, e.xreplace(sub).xreplace(trig)) for s, e in br.bindings]
        # 0_R_3 takes (cos q23, sin q23) = (C23n, S23n) / H^2. Divided by their own norm
        # instead, 0_R_3 is orthonormal even where rounding moves (cos q3, sin q3) off
        # the unit circle (near the stretched elbow, sqrt(D) small), so 3_R_6 is a
        # rotation and FK(IK) keeps the rotation to rounding; the norm is floored at
        # eps_len^2, so that at H = 0 (C23n = S23n = 0, flagged ELBOW_FOLDED) the wrist
        # angles stay finite.
        names = {s.name: s for s, _ in self.bindings}
        guarded: list[tuple[sp.Symbol, sp.Expr]] = []
        for s, e in self.bindings:
            tag = s.name.rsplit("_", 1)[1]
            if s.name.startswith("ik_R36_") and f"ik_C23n_{tag}" in names:
                n23 = _sym(f"n23_{tag}")
                if n23.name not in names:
                    c23, s23 = names[f"ik_C23n_{tag}"], names[f"ik_S23n_{tag}"]
                    norm = sp.Max(sp.sqrt(c23**2 + s23**2), sub[sym.eps_len] ** 2)
                    guarded.append((n23, norm))
                    names[n23.name] = n23
                e = e.xreplace({names[f"ik_Hsq_{tag[0]}"]: n23})
            guarded.append((s, e))
        self.bindings = guarded
        self.expr = dict(self.bindings)
        self.by_name = {s.name: s for s, _ in self.bindings}
        self.status = [e.xreplace(sub) for e in br.status]
        self._sub = sub

    def get(self, base: str, s1: int, s3: int = 1) -> sp.Symbol:
        """The binding ``ik_<base>`` of shoulder ``s1``, elbow ``s3``, wrist '+'."""
        t1, t3 = "p" if s1 > 0 else "m", "p" if s3 > 0 else "m"
        for tag in ("", t1, t1 + t3, t1 + t3 + "p"):
            name = f"ik_{base}_{tag}" if tag else f"ik_{base}"
            if name in self.by_name:
                return self.by_name[name]
        raise KeyError(f"ik_{base} of branch {s1:+d}{s3:+d}")

    def robot_q(self) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[list[sp.Expr]]]:
        """The robot's joint values of the eight branches (:data:`opw.BRANCHES` order),
        with the bindings they add (the folded '+' wrist angles, shared by the flip)."""
        prm, extra = self.prm, []
        e5 = _sym("e5")  # 2 offset_5 sign_5 in [-pi, pi]: the q5 flip's constant
        c5, s5 = prm.co[4], prm.so[4]
        extra.append((e5, prm.sign[4] * sp.atan2(2 * s5 * c5, c5**2 - s5**2)))
        out: dict[tuple[int, int, int], list[sp.Expr]] = {}
        for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            tag = ("p" if s1 > 0 else "m") + ("p" if s3 > 0 else "m")
            r1 = prm.fold(0, self.expr[self.get("theta1", s1)])
            y23, x23 = self.expr[self.get("theta23", s1, s3)].args
            y3, x3 = self.expr[self.get("theta3", s1, s3)].args
            # q2_opw = q23 - q3: the difference as one atan2 (both pairs scaled by > 0).
            r2 = prm.fold(1, sp.atan2(y23 * x3 - x23 * y3, x23 * x3 + y23 * y3))
            r3 = prm.fold(2, sp.atan2(y3, x3))
            wrist = []
            for j, base in ((3, "theta4"), (4, "theta5"), (5, "theta6")):
                r = _sym(f"r{j + 1}_{tag}")
                extra.append((r, prm.fold(j, self.expr[self.get(base, s1, s3)])))
                wrist.append(r)
            r4, r5, r6 = wrist
            small = sp.StrictLessThan(
                self.get("wrist_sq", s1, s3), self.sym.eps_ang**2, evaluate=False
            ).xreplace(self._sub)
            flip = [
                _pw((r4, small), (_turn_pi(r4), True)),
                _wrap_once(e5 - r5),
                _pw((r6, small), (_turn_pi(r6), True)),
            ]
            out[(s1, s3, 1)] = [r1, r2, r3, r4, r5, r6]
            out[(s1, s3, -1)] = [r1, r2, r3, *flip]
        return extra, [out[b] for b in opw.BRANCHES]


def _pose_subs(sym: opw.OPWSymbols, syms: list[sp.Symbol]) -> dict[sp.Symbol, sp.Symbol]:
    return {sym.T[i, j]: syms[4 * i + j] for i in range(3) for j in range(4)}


def _eps(sym: opw.OPWSymbols, eps_len: Arg, eps_ang: Arg | None) -> dict[sp.Symbol, sp.Symbol]:
    out = {sym.eps_len: eps_len.symbols()[0]}
    if eps_ang is not None:
        out[sym.eps_ang] = eps_ang.symbols()[0]
    return out


@cache
def _branches() -> opw.OPWIKBranches:
    sym, ik = opw.derived_opw_ik()
    return opw.opw_ik_branches(sym, ik)


def _fk_kernel(prm: _Params) -> Kernel:
    """``B_T_6`` from the robot's joints: ``q_opw = sign q - offset`` through the cosines
    and sines of ``q`` and the offsets (no angle sum per joint)."""
    sym = opw.OPWSymbols.make()
    q = Arg("q", (6,), doc="the robot's joint values q1..q6, rad")
    qs = q.symbols()
    rows = opw.opw_rows(sym)
    sub = dict(zip(sym.params, prm.P, strict=True))
    bindings: list[tuple[sp.Symbol, sp.Expr]] = []
    T = sp.eye(4)
    for i, row in enumerate(rows):
        c, s = _sym(f"c{i + 1}"), _sym(f"s{i + 1}")
        sg, co, so = prm.sign[i], prm.co[i], prm.so[i]
        # cos, sin of q_opw = sign q - offset
        bindings.append((c, sp.cos(qs[i]) * co + sg * sp.sin(qs[i]) * so))
        bindings.append((s, sg * sp.sin(qs[i]) * co - sp.cos(qs[i]) * so))
        c0, s0 = sp.cos(row.offset), sp.sin(row.offset)
        ct, st = c * c0 - s * s0, s * c0 + c * s0
        a, d = (sp.sympify(v).xreplace(sub) for v in (row.a, row.d))
        T = T * _link(ct, st, DHRow(row.alpha, a, d))
        if i < 5:
            F = sp.Matrix(3, 4, lambda a, b, i=i: _sym(f"F{i + 1}_{a}{b}"))
            bindings += [(F[a, b], T[a, b]) for a in range(3) for b in range(4)]
            T = F.col_join(sp.Matrix([[0, 0, 0, 1]]))
    exprs = [sp.expand(e) for e in T]
    return Kernel(
        name="opw_fk",
        doc="forward kinematics B_T_6(q) of an OPW-class arm from the robot's joint values",
        derivations=(opw.forward_kinematics, opw.robot_joint_values, _fk_kernel),
        equations="docs/opw.md (OPW chain)",
        inputs=(q, prm.opw, prm.joint_map),
        bindings=(*prm.bindings, *bindings),
        hoist=True,
        outputs=(Output("T", (4, 4), tuple(exprs), doc=_T_DOC),),
    )


def _link(ct: sp.Expr, st: sp.Expr, row: DHRow) -> sp.Matrix:
    ca, sa = sp.cos(row.alpha), sp.sin(row.alpha)
    return sp.Matrix(
        [
            [ct, -st * ca, st * sa, row.a * ct],
            [st, ct * ca, -ct * sa, row.a * st],
            [0, sa, ca, row.d],
            [0, 0, 0, 1],
        ]
    )


def _ik_kernel(prm: _Params, eps_len: Arg, eps_ang: Arg) -> Kernel:
    sym, _ = opw.derived_opw_ik()
    T = Arg("T", (4, 4), doc=_T_DOC)
    tsub = {**_pose_subs(sym, T.symbols()), **_eps(sym, eps_len, eps_ang)}
    br = _Branches(prm, tsub)
    extra, qb = br.robot_q()
    q_exprs = [e for row in qb for e in row]
    bindings = _needed([*prm.bindings, *br.bindings, *extra], [*q_exprs, *br.status])
    return Kernel(
        name="opw_ik",
        doc="all eight closed-form IK branches of an OPW-class arm, the robot's joint values, "
        "branch b = (shoulder, elbow, wrist) signs in the order +++ ++- +-+ +-- -++ -+- --+ ---",
        derivations=(opw.opw_ik, opw.opw_ik_branches, _Branches.robot_q),
        equations="docs/opw.md (inverse kinematics)",
        inputs=(T, prm.opw, prm.joint_map, eps_len, eps_ang),
        bindings=bindings,
        hoist=True,
        outputs=(
            Output("q", (8, 6), tuple(q_exprs), doc="q1..q6 of each branch, rad, in (-pi, pi]"),
            _status(br.status, _STATUS_DOC),
        ),
    )


def _status(status: list[sp.Expr], doc: str) -> Output:
    return Output(
        "status", (len(status),), tuple(status), ctype="int", doc=doc, bits=opw.IK_STATUS_BITS
    )


def _ik_on_track_kernel(prm: _Params, eps_len: Arg, eps_ang: Arg) -> Kernel:
    """``B_T_6 = O_T_B(d)^-1 O_T_6`` with ``O_T_B(d) = [O_R_B, o + u d]`` as bindings the
    IK reads, then the shoulder '+', elbow '+' branches (wrist + and -), ``H`` and
    ``rho``; the other branches are not computed."""
    sym, _ = opw.derived_opw_ik()
    T = Arg("O_T_6", (4, 4), doc="flange pose in the world frame O, row-major 4x4, mm")
    d = Arg("d", doc="track position, mm")
    R_o = Arg("O_R_B", (3, 3), batched=False, doc="rotation of the arm base B in O")
    o = Arg("o", (3,), batched=False, doc="position of the arm base B in O at d = 0, mm")
    u = Arg("u", (3,), batched=False, doc="unit track axis in O")
    Tw, Rm, om, um = T.matrix(), R_o.matrix(), o.matrix(), u.matrix()
    (dd,) = d.symbols()
    R_B6 = Rm.T * Tw[:3, :3]
    p_B = Rm.T * (Tw[:3, 3] - om - um * dd)
    pose: list[tuple[sp.Symbol, sp.Expr]] = []
    tsub: dict[sp.Symbol, sp.Expr] = _eps(sym, eps_len, eps_ang)
    for i in range(3):
        for j in range(4):
            b = sp.Symbol(f"B_T_6_{i}_{j}", real=True)
            pose.append((b, R_B6[i, j] if j < 3 else p_B[i]))
            tsub[sym.T[i, j]] = b
    br = _Branches(prm, tsub)
    extra, qb = br.robot_q()
    q_exprs = [*qb[0], *qb[1]]
    H = sp.sqrt(br.get("Hsq", 1))
    rho = sp.sqrt(br.get("rho_sq", 1))
    outs = [*q_exprs, *br.status[:2], H, rho]
    bindings = _needed([*pose, *prm.bindings, *br.bindings, *extra], outs)
    return Kernel(
        name="opw_ik_on_track",
        doc="the shoulder '+', elbow '+' IK branches (wrist + and -) of an OPW-class arm "
        "carried by the track at d, from the world flange pose, with H and rho",
        derivations=(opw.opw_ik, opw.opw_ik_branches, _ik_on_track_kernel),
        equations="docs/opw.md (inverse kinematics); eq. 44",
        inputs=(T, d, R_o, o, u, prm.opw, prm.joint_map, eps_len, eps_ang),
        bindings=bindings,
        hoist=True,
        outputs=(
            Output("q", (2, 6), tuple(q_exprs), doc="q1..q6 of +++ and ++-, rad, in (-pi, pi]"),
            _status(br.status[:2], "bit mask as opw_ik's"),
            Output("H", (), (H,), doc="wrist centre to joint 2's axis on shoulder '+', mm"),
            Output("rho", (), (rho,), doc="wrist centre to joint 1's axis, mm"),
        ),
    )


def _measures_kernel(prm: _Params, eps_len: Arg) -> Kernel:
    """``H`` per shoulder, ``rho``, ``cos q5`` per (shoulder, elbow) from the flange
    origin and approach; joint 1's free angle is the OPW 0 (no joint map here)."""
    sym, _ = opw.derived_opw_ik()
    p = Arg("p", (3,), doc="flange origin in the arm base frame B, mm")
    a = Arg("a", (3,), doc="approach (z of the flange frame) in B, unit")
    tsub: dict[sp.Symbol, sp.Expr] = {sym.T[i, 3]: p.symbols()[i] for i in range(3)}
    tsub.update({sym.T[i, 2]: a.symbols()[i] for i in range(3)})
    tsub.update(_eps(sym, eps_len, None))
    br = _Branches(prm, tsub, joint_map=False)
    el = eps_len.symbols()[0]
    H = [sp.sqrt(br.get("Hsq", s1)) for s1 in (1, -1)]
    cos5 = []
    for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        folded = sp.StrictLessThan(br.get("Hsq", s1), el**2, evaluate=False)
        cos5.append(_pw((sp.S.One, folded), (br.get("R36_22", s1, s3), True)))
    rho = sp.sqrt(br.get("rho_sq", 1))
    bindings = _needed([*prm.bindings, *br.bindings], [*H, rho, *cos5])
    return Kernel(
        name="opw_measures",
        doc="singularity measures of an OPW-class arm from the flange origin p and approach a: "
        "H (wrist centre to joint 2's axis) per shoulder, rho (to joint 1's axis), cos q5 per "
        "(shoulder, elbow)",
        derivations=(opw.opw_measures, _measures_kernel),
        equations="docs/opw.md (measures)",
        inputs=(p, a, prm.opw, eps_len),
        bindings=bindings,
        hoist=True,
        outputs=(
            Output("H", (2,), tuple(H), doc="mm, shoulder + and -"),
            Output("rho", (), (rho,), doc="mm"),
            Output(
                "cos_q5", (4,), tuple(cos5),
                doc="cos q5 for (shoulder, elbow) = ++ +- -+ --; 1 where H < eps_len",
            ),
        ),
    )  # fmt: skip


@cache
def group() -> KernelGroup:
    """FK, all-branch IK, the IK on the track and the measures, parameters as inputs."""
    prm = _Params()
    eps_len = Arg("eps_len", batched=False, doc="mm: rho^2 - b^2 or H below this is singular")
    eps_ang = Arg("eps_ang", batched=False, doc="|sin q5| below this is the wrist singularity")
    return KernelGroup(
        "opw",
        "any arm of the OPW class: FK, IK, singularity measures (parameters as inputs)",
        (
            _fk_kernel(prm),
            _ik_kernel(prm, eps_len, eps_ang),
            _ik_on_track_kernel(prm, eps_len, eps_ang),
            _measures_kernel(prm, eps_len),
        ),
    )


# --- the numeric check -------------------------------------------------------------

#: The WV15 in the class (docs/opw.md): parameters and joint map (rad).
WV15_OPW = (0.0, 0.0, 0.0, 1000.0, 1000.0, 1000.0, 0.0)
WV15_MAP = (1, -1, -1, 1, 1, 1, 0.0, -np.pi / 2, np.pi / 2, np.pi, 0.0, np.pi)


def opw_frames_numeric(q: np.ndarray, prm: np.ndarray, jmap: np.ndarray) -> np.ndarray:
    """``0_T_i`` (n, 6, 4, 4) of the OPW chain at the robot's joints q (n, 6): a plain
    NumPy DH product of the rows typed here from docs/opw.md."""
    a1, a2, b, c1, c2, c3, c4 = prm
    h = np.pi / 2
    rows = [(-h, a1, c1, 0), (0, c2, b, -h), (-h, -a2, 0, -h), (h, 0, c3, 0), (-h, 0, 0, 0),
            (0, 0, c4, np.pi)]  # fmt: skip
    q_opw = np.asarray(jmap[:6]) * q - np.asarray(jmap[6:])
    n = q.shape[0]
    T = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    out = np.empty((n, 6, 4, 4))
    for i, (alpha, a, d, off) in enumerate(rows):
        th = q_opw[:, i] + off
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(alpha), np.sin(alpha)
        A = np.zeros((n, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = ct, -st * ca, st * sa, a * ct
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st, ct * ca, -ct * sa, a * st
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, d
        A[:, 3, 3] = 1.0
        T = T @ A
        out[:, i] = T
    return out


def random_arm(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Random OPW parameters (a1, a2, b != 0 in general) and a random joint map (offsets
    in (-2 pi, 2 pi): the kernels take any)."""
    prm = np.array([
        rng.uniform(0, 400), rng.uniform(-250, 250), rng.uniform(-250, 250),
        rng.uniform(300, 900), rng.uniform(400, 1200), rng.uniform(400, 1200),
        rng.uniform(0, 200),
    ])  # fmt: skip
    jmap = np.concatenate([rng.choice([-1.0, 1.0], 6), rng.uniform(-2 * np.pi, 2 * np.pi, 6)])
    return prm, jmap


def _axis_distance(W: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Distance from points W (..., 3) to the z axis of frames T (..., 4, 4)."""
    v = W - T[..., :3, 3]
    z = T[..., :3, 2]
    along = np.einsum("...i,...i->...", v, z)
    return np.sqrt(np.maximum(np.einsum("...i,...i->...", v, v) - along**2, 0))


def _check_arm(mod, prm, jmap, rng, worst: dict[str, float]) -> None:
    n = N_SAMPLES
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    frames = opw_frames_numeric(q, prm, jmap)
    T_ref = frames[:, -1]

    def keep(key: str, value: float) -> None:
        worst[key] = max(worst.get(key, 0.0), float(value))

    (T,) = mod.opw_fk(q, prm, jmap)
    keep("fk_vs_dh_mm", np.abs(T - T_ref).max())
    qs, status = mod.opw_ik(T_ref, prm, jmap, 1e-9, 1e-12)
    if not np.isfinite(qs).all():
        raise AssertionError("opw_ik gave a non-finite joint value")
    keep("ik_outside_range_rad", np.maximum(np.abs(qs) - np.pi, 0).max())
    keep("ik_at_minus_pi", float((qs == -np.pi).sum()))
    valid = (status & _UNREACHED) == 0
    if not valid.any(axis=1).all():
        raise AssertionError("some reachable poses have no valid IK branch")
    back = opw_frames_numeric(qs.reshape(-1, 6), prm, jmap)[:, -1].reshape(n, 8, 4, 4)
    d = np.abs(back - T_ref[:, None])
    keep("fk_ik_roundtrip_mm", d[..., :3, 3].max(axis=-1)[valid].max())
    keep("fk_ik_roundtrip_rot", d[..., :3, :3].max(axis=(-1, -2))[valid].max())
    (T_k,) = mod.opw_fk(qs, prm, jmap)
    keep("fk_kernel_of_ik_mm", np.abs(T_k - T_ref[:, None])[valid].max())
    dq = np.abs(wrap_angle(qs - q[:, None, :])).max(axis=-1)
    regular = (status == 0).all(axis=1)
    keep("generating_config_recovered_rad", np.where(valid, dq, np.inf).min(axis=1)[regular].max())
    # The measures against geometric distances, at the IK's own configurations.
    p, a = T_ref[:, :3, 3], T_ref[:, :3, 2]
    H, rho, cos5 = mod.opw_measures(p, a, prm, 1e-9)
    W = p - prm[6] * a
    keep("rho_mm", np.abs(rho - np.hypot(W[:, 0], W[:, 1])).max())
    fr = opw_frames_numeric(qs.reshape(-1, 6), prm, jmap).reshape(n, 8, 6, 4, 4)
    H_geo = _axis_distance(W[:, None], fr[:, :, 0])  # joint 2's axis: z of DH frame 1
    shoulder = np.repeat([0, 1], 4)
    keep("H_mm", np.where(valid, np.abs(H[:, shoulder] - H_geo), 0).max())
    q5_opw = jmap[4] * qs[:, ::2, 4] - jmap[10]
    keep("cos_q5_vs_ik", np.where(valid[:, ::2], np.abs(cos5 - np.cos(q5_opw)), 0).max())
    # The fused track kernel equals opw_ik's first two branches of B_T_6 = O_T_B^-1 O_T_6.
    R_o = random_rotation(rng)
    o, u = rng.uniform(-500, 500, 3), rng.normal(size=3)
    u /= np.linalg.norm(u)
    dtr = rng.uniform(-800, 800, n)
    O_T_B = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    O_T_B[:, :3, :3], O_T_B[:, :3, 3] = R_o, o + u * dtr[:, None]
    q2, st2, H2, rho2 = mod.opw_ik_on_track(
        O_T_B @ T_ref, dtr, R_o, o, u, prm, jmap, 1e-9, 1e-12
    )
    # Compared where the wrist is well conditioned: at |sin q5| = s, the rounding of
    # O_T_B^-1 O_T_6 (1e-13 of 1e3 mm) moves q4 and q6 by about 1e-13 / s.
    sin5 = np.abs(np.sin(jmap[4] * qs[:, :2, 4] - jmap[10]))
    both = valid[:, :2] & ((st2 & _UNREACHED) == 0) & (sin5 > 1e-3)
    # and H where X^2 = rho^2 - b^2 > 1 mm^2: X = sqrt(rho^2 - b^2) magnifies rounding.
    planar = rho**2 - prm[2] ** 2 > 1.0
    keep("ik_on_track_vs_ik", max(
        float(np.where(both, np.abs(wrap_angle(q2 - qs[:, :2])).max(axis=-1), 0).max()),
        float(np.abs(H2 - H[:, 0])[planar].max()), float(np.abs(rho2 - rho).max()),
    ))  # fmt: skip
    if not np.array_equal(st2 & _UNREACHED, status[:, :2] & _UNREACHED):
        raise AssertionError("opw_ik_on_track reach flags differ from opw_ik's")


def check(mod: types.ModuleType) -> dict[str, float]:
    """FK against the numeric DH product; FK(IK(T)) = T on every valid branch, the
    generating configuration among the eight (wrapped), every angle in (-pi, pi]; the
    measures against the geometric distances; the track kernel against the IK; over
    random arms of the class (random signs and offsets) and the WV15's map."""
    rng = np.random.default_rng(SEED)
    worst: dict[str, float] = {}
    arms = [(np.array(WV15_OPW), np.array(WV15_MAP))]
    arms += [random_arm(rng) for _ in range(N_ARMS)]
    for prm, jmap in arms:
        _check_arm(mod, prm, jmap, rng, worst)
    # The WV15 map: the OPW FK equals the WV15's own chain (Table 1) at the same q.
    from .arm import dh_fk_numeric, wv15_rows

    q = rng.uniform(-np.pi, np.pi, (N_SAMPLES, 6))
    (T,) = mod.opw_fk(q, np.array(WV15_OPW), np.array(WV15_MAP))
    worst["wv15_map_fk_vs_table1_mm"] = float(np.abs(T - dh_fk_numeric(q, wv15_rows())).max())
    return worst
