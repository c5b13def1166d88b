"""Kernel group ``arm``: the WV15's FK, all-branch IK and singularity measures.

Specs built from :mod:`weldgen_derive.derivations.arm` (Table 1 lengths substituted at emission) and
the numeric check run on the emitted NumPy text by ``make derive``.
"""

from __future__ import annotations

import types

import numpy as np
import sympy as sp

from ..codegen import Arg, Kernel, KernelGroup, Output, fastmath
from ..derivations import arm
from ..derivations.verify import random_rotation, wrap_angle

_BITS = dict(arm.IK_STATUS_BITS)
#: The bits that make a branch invalid (out of reach, wrist centre on the shoulder).
_UNREACHED = _BITS["OUT_OF_REACH"] | _BITS["ELBOW_FOLDED"]

#: Emission order of the discovered groups (lower first).
ORDER = 10
#: Every residual of :func:`check` must be at or below this.
TOLERANCE = 1e-9
N_SAMPLES = 2000
SEED = 20261213


_T_DOC = "pose B_T_6 of the flange in the arm base frame B, row-major 4x4, mm"


def _pose_subs(sym: arm.ArmSymbols, T: Arg) -> dict[sp.Symbol, sp.Symbol]:
    tsyms = T.symbols()
    return {sym.T[i, j]: tsyms[4 * i + j] for i in range(4) for j in range(4)}


def group(dims: dict[str, int] | None = None) -> KernelGroup:
    """FK, all-branch IK and singularity measures of the WV15 (Table 1)."""
    dims = dims or arm.WV15
    sym, ik = arm.derived_ik()
    nums = {sym.d1: dims["d1"], sym.a2: dims["a2"], sym.d4: dims["d4"]}

    q = Arg("q", (6,), doc="arm joint angles theta1..theta6, rad")
    q_syms = q.symbols()
    T06 = arm.forward_kinematics(sym)[-1].subs(nums).subs(dict(zip(sym.q, q_syms, strict=True)))
    fk = Kernel(
        name="arm_fk",
        doc="forward kinematics B_T_6(q) of the WV15 arm (Table 1, standard DH)",
        derivations=(arm.forward_kinematics,),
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
    branches = arm.ik_branches(sym, ik)
    bindings, q_exprs, status = _bound_branches(branches, nums, tsub, 8)
    ik_kernel = Kernel(
        name="arm_ik",
        doc="all eight closed-form IK branches of the WV15, branch b = (shoulder, elbow, wrist) "
        "signs in the order +++ ++- +-+ +-- -++ -+- --+ ---",
        derivations=(arm.arm_ik, arm.ik_branches),
        equations="eqs. 17-24",
        inputs=(T, eps_len, eps_ang),
        bindings=bindings,
        outputs=(
            Output("q", (8, 6), tuple(q_exprs), doc="theta1..theta6 of each branch, rad"),
            _ik_status(
                status,
                "bit mask per branch: 1 out of reach, 2 shoulder singular (theta1 free), "
                "4 wrist singular (theta4 free), 8 wrist centre on the shoulder",
            ),
        ),
    )

    on_track = _ik_on_track_kernel(sym, branches, nums, eps_len, eps_ang)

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
        derivations=(arm.arm_ik,),
        equations="eqs. 18-24, 48",
        inputs=(p, a, eps_len),
        outputs=(
            Output("H", (), (ik.H.subs(nums).subs(msub).subs({sym.s1: 1}),), doc="mm, eq. 18"),
            Output("rho", (), (ik.rho.subs(msub),), doc="mm, eq. 23"),
            Output("cos_q5", (4,), tuple(cos5), doc="cos theta5 for (s1, s3) = ++ +- -+ --"),
        ),
    )
    return KernelGroup(
        "arm",
        "Cybotech WV15 arm: FK, IK, singularity measures",
        (fk, ik_kernel, on_track, measures),
    )


def _bound_branches(
    branches: arm.ArmIKBranches,
    nums: dict[sp.Symbol, int],
    tsub: dict[sp.Symbol, sp.Expr],
    n: int,
) -> tuple[tuple[tuple[sp.Symbol, sp.Expr], ...], list[sp.Expr], list[sp.Expr]]:
    """The IK bindings, the joints of the first ``n`` branches (``6 n`` expressions, branch
    by branch) and their status masks, with the arm's numbers ``nums`` and then the
    kernel's input slots ``tsub`` substituted."""
    bindings = tuple((b, e.subs(nums).subs(tsub)) for b, e in branches.bindings)
    q_exprs = [e.subs(nums).subs(tsub) for qb in branches.q[:n] for e in qb]
    status = [e.subs(nums).subs(tsub) for e in branches.status[:n]]
    return bindings, q_exprs, status


def _ik_status(status: list[sp.Expr], doc: str) -> Output:
    """The ``status`` output of an IK kernel: one int bit mask per branch, its bits named
    by :data:`weldgen_derive.derivations.arm.IK_STATUS_BITS`."""
    return Output(
        "status", (len(status),), tuple(status), ctype="int", doc=doc, bits=arm.IK_STATUS_BITS
    )


def _ik_on_track_kernel(
    sym: arm.ArmSymbols,
    branches: arm.ArmIKBranches,
    nums: dict[sp.Symbol, int],
    eps_len: Arg,
    eps_ang: Arg,
) -> Kernel:
    """Steps 7-8 fused: the '++' pair of IK branches from the world flange pose.

    ``B_T_6 = O_T_B(d)^-1 O_T_6`` with ``O_T_B(d) = [O_R_B, o + u d]`` (eq. 44, the
    the cell's ``[track]``), written as bindings the IK reads, so the transform, the two
    wrist branches of shoulder '+' and elbow '+' and the measures H, rho (eqs. 18, 23)
    are one pass; the branches of the other shoulder and elbow are not computed (their
    bindings are read by no output, and the emitter drops them).
    """
    T = Arg("O_T_6", (4, 4), doc="flange pose in the world frame O, row-major 4x4, mm")
    d = Arg("d", doc="track position, mm")
    R_o = Arg("O_R_B", (3, 3), batched=False, doc="rotation of the track origin pose in O")
    o = Arg("o", (3,), batched=False, doc="position of the arm base B in O at d = 0, mm")
    u = Arg("u", (3,), batched=False, doc="unit track axis in O")
    Tw, Rm, om, um = T.matrix(), R_o.matrix(), o.matrix(), u.matrix()
    (dd,) = d.symbols()
    R_B6 = Rm.T * Tw[:3, :3]
    p_B = Rm.T * (Tw[:3, 3] - om - um * dd)
    pose: list[tuple[sp.Symbol, sp.Expr]] = []
    tsub: dict[sp.Symbol, sp.Expr] = {
        sym.eps_len: eps_len.symbols()[0], sym.eps_ang: eps_ang.symbols()[0]
    }
    for i in range(3):
        for j in range(4):
            b = sp.Symbol(f"B_T_6_{i}_{j}", real=True)
            pose.append((b, R_B6[i, j] if j < 3 else p_B[i]))
            tsub[sym.T[i, j]] = b
    ik_b, q_exprs, status = _bound_branches(branches, nums, tsub, 2)
    px, py = tsub[sym.T[0, 3]], tsub[sym.T[1, 3]]
    H, rho = sp.sqrt(branches.Hsq), sp.sqrt(px**2 + py**2)
    return Kernel(
        name="arm_ik_on_track",
        doc="the shoulder '+', elbow '+' IK branches (wrist + and -) of the WV15 carried by "
        "the track at d, from the world flange pose, with H and rho",
        derivations=(arm.arm_ik, arm.ik_branches, _ik_on_track_kernel),
        equations="eqs. 17-24, 44",
        inputs=(T, d, R_o, o, u, eps_len, eps_ang),
        bindings=(*pose, *ik_b),  # the emitter drops those of the other elbow
        outputs=(
            Output("q", (2, 6), tuple(q_exprs), doc="theta1..theta6 of +++ and ++-, rad"),
            _ik_status(status, "bit mask as arm_ik's"),
            Output("H", (), (H,), doc="shoulder to wrist centre, mm (eq. 18)"),
            Output("rho", (), (rho,), doc="wrist centre off the z0 axis, mm (eq. 23)"),
        ),
    )


def dh_fk_numeric(q: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``prod_i Rz(q_i + off_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` for q of shape (n, k)."""
    n = q.shape[0]
    T = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    for i, (alpha, a, d, off) in enumerate(rows):
        th = q[:, i] + off
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(alpha), np.sin(alpha)
        A = np.zeros((n, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = ct, -st * ca, st * sa, a * ct
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st, ct * ca, -ct * sa, a * st
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, d
        A[:, 3, 3] = 1.0
        T = T @ A
    return T


def wv15_rows() -> np.ndarray:
    h = np.pi / 2
    return np.array(
        [[h, 0, arm.WV15["d1"], 0], [0, arm.WV15["a2"], 0, 0], [-h, 0, 0, 0],
         [h, 0, arm.WV15["d4"], 0], [-h, 0, 0, 0], [0, 0, 0, 0]], dtype=float,
    )  # fmt: skip


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def check(mod: types.ModuleType) -> dict[str, float]:
    """FK against the numeric DH product; FK(IK(T)) = T per valid branch; the
    generating configuration is among the eight; measures agree with the IK."""
    rng = np.random.default_rng(SEED)
    q = rng.uniform(-np.pi, np.pi, (N_SAMPLES, 6))
    T_ref = dh_fk_numeric(q, wv15_rows())
    (T,) = mod.arm_fk(q)
    fk_err = float(np.abs(T - T_ref).max())
    qs, status = mod.arm_ik(T_ref, 1e-9, 1e-12)
    valid = (status & _UNREACHED) == 0
    if not valid.any(axis=1).all():
        raise AssertionError("some reachable poses have no valid IK branch")
    (T_back,) = mod.arm_fk(qs)
    d = np.abs(T_back - T_ref[:, None])
    round_trip_mm = float(d[..., :3, 3].max(axis=-1)[valid].max())
    round_trip_rot = float(d[..., :3, :3].max(axis=(-1, -2))[valid].max())
    dq = np.abs(wrap_angle(qs - q[:, None, :])).max(axis=-1)
    recovered = float(np.where(valid, dq, np.inf).min(axis=1).max())
    H, rho, cos5 = mod.arm_measures(T_ref[:, :3, 3], T_ref[:, :3, 2], 1e-9)
    p = T_ref[:, :3, 3]
    H_ref = np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2 + (p[:, 2] - arm.WV15["d1"]) ** 2)
    # cos theta5 of branch (s1, s3) equals cos of the IK's theta5 on that branch.
    cos5_ik = np.cos(qs[:, ::2, 4])
    cos5_err = float(np.where(valid[:, ::2], np.abs(cos5 - cos5_ik), 0).max())
    sin3 = np.sin(qs[..., 2])
    sin3_ref = (arm.WV15["a2"] ** 2 + arm.WV15["d4"] ** 2 - H_ref[:, None] ** 2) / (
        2 * arm.WV15["a2"] * arm.WV15["d4"]
    )
    sin3_err = float(np.where(valid, np.abs(sin3 - sin3_ref), 0).max())
    # The fused track kernel equals arm_ik's first two branches of B_T_6 = O_T_B^-1 O_T_6.
    R_o = random_rotation(rng)
    o, u = rng.uniform(-500, 500, 3), _unit(rng.normal(size=3))
    d = rng.uniform(-800, 800, N_SAMPLES)
    O_T_B = np.broadcast_to(np.eye(4), (N_SAMPLES, 4, 4)).copy()
    O_T_B[:, :3, :3], O_T_B[:, :3, 3] = R_o, o + u * d[:, None]
    O_T_6 = O_T_B @ T_ref
    q2, st2, H2, rho2 = mod.arm_ik_on_track(O_T_6, d, R_o, o, u, 1e-9, 1e-12)
    both = valid[:, :2] & ((st2 & _UNREACHED) == 0)
    on_track = max(
        float(np.where(both, np.abs(wrap_angle(q2 - qs[:, :2])).max(axis=-1), 0).max()),
        float(np.abs(H2 - H).max()), float(np.abs(rho2 - rho).max()),
    )  # fmt: skip
    if not np.array_equal(st2 & _UNREACHED, status[:, :2] & _UNREACHED):
        raise AssertionError("arm_ik_on_track reach flags differ from arm_ik's")
    atan2 = fastmath.check()
    return {
        "weldgen_atan2_vs_libm_rad": atan2["atan2_abs_error_rad"],
        "weldgen_atan2_signed_zeros": atan2["atan2_signed_zero_mismatches"],
        "weldgen_atan2_nan_not_propagated": atan2["atan2_nan_not_propagated"],
        "ik_on_track_vs_ik": on_track,
        "fk_vs_dh_mm": fk_err,
        "fk_ik_roundtrip_mm": round_trip_mm,
        "fk_ik_roundtrip_rot": round_trip_rot,
        "generating_config_recovered_rad": recovered,
        "H_mm": float(np.abs(H - H_ref).max()),
        "rho_mm": float(np.abs(rho - np.hypot(p[:, 0], p[:, 1])).max()),
        "cos_q5_vs_ik": cos5_err,
        "sin_q3_of_H": sin3_err,
    }
