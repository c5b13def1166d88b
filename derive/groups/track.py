"""Kernel group ``track``: redundancy resolution of the linear track (eqs. 25-49).

Specs built from :mod:`weldgen_derive.derivations.track` (the WV15's ``d1`` substituted
at emission) and
the numeric check run on the emitted NumPy text by ``make derive``: an independent
NumPy computation (4x4 track transforms inverted numerically, world-frame projection
for ``d_tb``, scipy's bounded minimiser, and a numeric IK + DH forward kinematics for
``cos theta5``) over seeded random tracks.
"""

from __future__ import annotations

import types
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.optimize import minimize_scalar

from ..codegen import Arg, Kernel, KernelGroup, Output
from ..derivations import arm
from ..derivations import track as tr
from ..derivations.verify import random_rotation
from .arm import dh_fk_numeric, wv15_rows

#: track_solve's bits by name: Delta < 0 (no H = C), rho > delta1 everywhere, track along z.
_SOLVE_BITS = dict(tr.SOLVE_STATUS_BITS)
_NO_TA, _NO_T1, _ALONG_Z = (
    _SOLVE_BITS[k] for k in ("H_OUT_OF_REACH", "RHO_OUT_OF_REACH", "AXIS_ALONG_Z")
)

#: Emission order of the discovered groups (lower first).
ORDER = 30
#: Every residual of :func:`check` must be at or below this.
TOLERANCE = 1e-9
N_TRACKS = 1000
N_POINTS = 8
SEED = 20261214

_COS5_BRANCHES = ((1, 1), (1, -1), (-1, 1), (-1, -1))


def _args() -> dict[str, Arg]:
    return {
        "P_w": Arg("P_w", (3,), doc="wrist centre (flange origin) in the world frame O, mm"),
        "a_w": Arg("a_w", (3,), doc="approach vector (z of frame 6) in O, unit"),
        "d": Arg("d", (), doc="track position, mm"),
        "R_o": Arg(
            "R_o", (3, 3), batched=False, doc="rotation of the arm base B in O (track origin)"
        ),
        "o": Arg("o", (3,), batched=False, doc="position of B in O at d = 0, mm"),
        "u": Arg("u", (3,), batched=False, doc="track axis in O, unit: B is at o + u d"),
        "C": Arg("C", (), batched=False, doc="target H, mm (eq. 22: (a2 + d4)/2)"),
        "delta1": Arg("delta1", (), batched=False, doc="shoulder bound on rho, mm (eq. 23)"),
        "eps_len": Arg("eps_len", (), batched=False, doc="mm: rho or H below this is singular"),
    }


def _track_subs(ts: tr.TrackSymbols, args: dict[str, Arg]) -> dict[sp.Symbol, sp.Symbol]:
    """TrackSymbols -> kernel argument symbols (same names; mapped explicitly)."""
    pairs = [
        (list(ts.R_o), args["R_o"].symbols()),
        (list(ts.o), args["o"].symbols()),
        (list(ts.u), args["u"].symbols()),
        (list(ts.P_w), args["P_w"].symbols()),
        (list(ts.a_w), args["a_w"].symbols()),
        ([ts.d, ts.eps_len], args["d"].symbols() + args["eps_len"].symbols()),
    ]
    return {a: b for src, dst in pairs for a, b in zip(src, dst, strict=True)}


def _solve_kernel(args: dict[str, Arg], d1: int) -> Kernel:
    ts = tr.TrackSymbols.make()
    forms = tr.derive_track_forms()
    ls = forms.ls
    alpha, beta = tr.affine_wrist(ts.R_o, ts.o, ts.u, ts.P_w)
    a_B = tr.approach_in_base(ts.R_o, ts.a_w)
    g = tr.guarded_solution(forms)
    consts = {ls.d1: d1, ls.C: args["C"].symbols()[0], ls.delta1: args["delta1"].symbols()[0]}
    sub = _track_subs(ts, args)

    def emit(e: sp.Expr) -> sp.Expr:
        return tr.on_track(e, ls, alpha, beta).xreplace(consts).xreplace(sub)

    def vec(m: sp.Matrix) -> tuple[sp.Expr, ...]:
        return tuple(e.xreplace(sub) for e in m)

    outputs = (
        Output(
            "alpha",
            (3,),
            vec(alpha),
            doc="p(d) = alpha + beta d: wrist centre in B at d = 0, mm (eq. 44)",
        ),
        Output("beta", (3,), vec(beta), doc="-R_o^T u: d p / d d in B (eq. 44)"),
        Output("d_tb", (), (emit(g.d_tb),), doc="track position minimising H, mm (eqs. 38b-39)"),
        Output(
            "Delta",
            (),
            (emit(g.Delta),),
            doc="(C^2 - H_min^2)/|u|^2, mm^2: H = C reachable iff >= 0 (eq. 40)",
        ),
        Output(
            "d_ta",
            (2,),
            tuple(emit(e) for e in g.d_ta),
            doc="d_tb -+ sqrt(max(0, Delta)), mm: H(d_ta) = C when Delta >= 0 (eq. 40)",
        ),
        Output("H_min", (), (emit(g.H_min),), doc="H at d_tb, mm"),
        Output(
            "disc1",
            (),
            (emit(g.disc1),),
            doc="A_xy delta1^2 - (alpha_x beta_y - alpha_y beta_x)^2, mm^2: "
            "rho = delta1 reachable iff >= 0",
        ),
        Output(
            "d_t1",
            (2,),
            tuple(emit(e) for e in g.d_t1),
            doc="track positions with rho = delta1 (minus, plus root), mm (eq. 47)",
        ),
        Output("a_B", (3,), vec(a_B), doc="approach in B, R_o^T a_w (Step 3), unit"),
        Output(
            "status",
            (),
            (emit(g.status),),
            ctype="int",
            doc="bit mask: 1 Delta < 0 (d_ta = d_tb), "
            "2 disc1 < 0 (rho > delta1 on the whole track; "
            "d_t1 = argmin rho), 4 track along the arm's z axis (rho constant; d_t1 = d_tb), "
            "8 degenerate axis |u|^2 < 1e-12",
            bits=tr.SOLVE_STATUS_BITS,
        ),
    )
    return Kernel(
        name="track_solve",
        doc="closed-form track positions for one wrist centre: d_tb (H minimal), d_ta (H = C), "
        "d_t1 (rho = delta1), with the line p(d) = alpha + beta d and the approach in B",
        derivations=(tr.guarded_solution,),
        equations="eqs. 25-47",
        inputs=tuple(args[k] for k in ("P_w", "a_w", "R_o", "o", "u", "C", "delta1")),
        outputs=outputs,
    )


def _eval_kernel(args: dict[str, Arg], dims: dict[str, int]) -> Kernel:
    ts = tr.TrackSymbols.make()
    sub = _track_subs(ts, args)
    p = tr.wrist_in_base(ts.R_o, ts.o, ts.u, ts.P_w, ts.d)
    v = p - dims["d1"] * tr.E3
    Hsq = v.dot(v)
    cos5 = tr.cos_theta5_along_track(ts, dims)
    guarded = [
        sp.Piecewise((cos5[b], Hsq >= ts.eps_len**2), (1, True)).xreplace(sub)
        for b in _COS5_BRANCHES
    ]
    outputs = (
        Output(
            "p",
            (3,),
            tuple(e.xreplace(sub) for e in p),
            doc="wrist centre in B, R_o^T (P_w - o - u d), mm",
        ),
        Output(
            "H",
            (),
            (sp.sqrt(Hsq).xreplace(sub),),
            doc="|p - d1 e3|: shoulder to wrist centre, mm (eq. 18)",
        ),
        Output(
            "rho",
            (),
            (sp.sqrt(p[0] ** 2 + p[1] ** 2).xreplace(sub),),
            doc="sqrt(px^2 + py^2), mm (eq. 23)",
        ),
        Output(
            "cos_q5",
            (4,),
            tuple(guarded),
            doc="cos theta5 for (s1, s3) = ++ +- -+ -- (eq. 48); 1 where H < eps_len; "
            "meaningful for H <= a2 + d4",
        ),
    )
    return Kernel(
        name="track_eval",
        doc="the arm's singularity measures at track position d: wrist centre in B, H, rho and "
        "cos theta5 per shoulder/elbow branch (the function Brent's method solves on)",
        derivations=(tr.cos_theta5_along_track,),
        equations="eqs. 27-31, 43, 48-49",
        inputs=tuple(args[k] for k in ("P_w", "a_w", "d", "R_o", "o", "u", "eps_len")),
        outputs=outputs,
    )


def group(dims: dict[str, int] | None = None) -> KernelGroup:
    """``track_solve`` and ``track_eval`` for the arm ``dims`` (default Table 1)."""
    dims = dims or arm.WV15
    args = _args()
    return KernelGroup(
        "track",
        "linear track: closed-form redundancy resolution and singularity measures along the track",
        (_solve_kernel(args, dims["d1"]), _eval_kernel(args, dims)),
    )


# ------------------------------------------------------------------------ the check


@dataclass(frozen=True)
class _Track:
    R_o: np.ndarray
    o: np.ndarray
    u: np.ndarray
    C: float
    delta1: float
    P_w: np.ndarray  # (N_POINTS, 3)
    a_w: np.ndarray
    d0: np.ndarray  # (N_POINTS,) track positions at which P_w is in reach


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _random_track(rng: np.random.Generator, kind: int) -> _Track:
    """kind 0: general; 1: upright base, horizontal track (the paper's); 2: track along z_B."""
    R_o = random_rotation(rng)
    u = _unit(rng.normal(size=3))
    if kind == 1:
        t = rng.uniform(-np.pi, np.pi)
        R_o = np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0.0, 0.0, 1.0]])
        u = _unit(np.array([*rng.normal(size=2), 0.0]))
    elif kind == 2:
        u = R_o[:, 2] * rng.choice([-1.0, 1.0])
    o = rng.uniform(-2000, 2000, 3)
    d0 = rng.uniform(-2000, 2000, N_POINTS)
    radius = rng.uniform(20, 1990, N_POINTS)
    p_B = np.array([0.0, 0.0, arm.WV15["d1"]]) + radius[:, None] * _unit(
        rng.normal(size=(N_POINTS, 3))
    )
    P_w = o + d0[:, None] * u + p_B @ R_o.T
    a_w = _unit(rng.normal(size=(N_POINTS, 3)))
    return _Track(R_o, o, u, rng.uniform(500, 1500), rng.uniform(10, 500), P_w, a_w, d0)


def _pose(tk: _Track, d: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = tk.R_o
    T[:3, 3] = tk.o + tk.u * d
    return T


def _wrist_ref(tk: _Track, P_w: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Wrist centres in B by inverting the 4x4 track transforms numerically."""
    d = np.broadcast_to(d, P_w.shape[:1])
    out = np.empty_like(P_w)
    for k in range(len(d)):
        out[k] = (np.linalg.inv(_pose(tk, float(d[k]))) @ np.append(P_w[k], 1.0))[:3]
    return out


def _H_ref(p: np.ndarray) -> np.ndarray:
    return np.linalg.norm(p - [0.0, 0.0, arm.WV15["d1"]], axis=-1)


def _rho_ref(p: np.ndarray) -> np.ndarray:
    return np.hypot(p[..., 0], p[..., 1])


def _cos5_numeric_ik(p: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """cos theta5 per (s1, s3) by a numeric IK: theta1 from the arm plane, theta3 by the
    law of cosines, theta2 as the angle turning FK(theta1, 0, theta3) onto p about the
    joint-2 axis, then ``cos theta5 = (0_R_3^T a)_z`` from the numeric DH chain.

    Returns ``(cos5 (n, 4), closure error (n, 4) mm, valid (n, 4))``.
    """
    a2, d4 = arm.WV15["a2"], arm.WV15["d4"]
    rows = wv15_rows()[:3]
    shoulder = np.array([0.0, 0.0, arm.WV15["d1"]])
    H = _H_ref(p)
    k = (a2**2 + d4**2 - H**2) / (2 * a2 * d4)
    n = len(p)
    cos5, closure = np.zeros((n, 4)), np.zeros((n, 4))
    valid = np.broadcast_to(((1 - k**2) > 1e-6) & (_rho_ref(p) > 1e-3), (4, n)).T.copy()
    for b, (s1, s3) in enumerate(_COS5_BRANCHES):
        q = np.zeros((n, 3))
        q[:, 0] = np.arctan2(s1 * p[:, 1], s1 * p[:, 0])
        q[:, 2] = np.arctan2(k, s3 * np.sqrt(np.clip(1 - k**2, 0, None)))
        T0 = dh_fk_numeric(q, rows)
        z1 = dh_fk_numeric(q[:, :1], rows[:1])[:, :3, 2]
        v0 = (
            T0[:, :3, :3] @ np.array([0.0, 0.0, d4]) + T0[:, :3, 3] - shoulder
        )  # wrist centre at theta2 = 0
        vt = p - shoulder
        q[:, 1] = np.arctan2(
            np.einsum("ij,ij->i", z1, np.cross(v0, vt)), np.einsum("ij,ij->i", v0, vt)
        )
        T = dh_fk_numeric(q, rows)
        wrist = T[:, :3, :3] @ np.array([0.0, 0.0, d4]) + T[:, :3, 3]
        closure[:, b] = np.linalg.norm(wrist - p, axis=1)
        cos5[:, b] = np.einsum("ij,ij->i", T[:, :3, 2], a)  # z of frame 3 . a = (3_R_6)[2, 2]
    return cos5, closure, valid


class _Residuals:
    """Running maxima of named residuals."""

    def __init__(self) -> None:
        self.worst: dict[str, float] = {}

    def add(self, name: str, values: np.ndarray | float) -> None:
        v = np.asarray(values, dtype=float)
        m = float(np.max(v)) if v.size else 0.0
        if not np.isfinite(m):
            m = np.inf
        self.worst[name] = max(self.worst.get(name, 0.0), m)


def _check_solve(mod: types.ModuleType, tk: _Track, res: _Residuals, use_scipy: bool) -> None:
    alpha, beta, d_tb, Delta, d_ta, H_min, disc1, d_t1, a_B, status = mod.track_solve(
        tk.P_w, tk.a_w, tk.R_o, tk.o, tk.u, tk.C, tk.delta1
    )
    d1 = arm.WV15["d1"]
    scale = 1.0 + np.linalg.norm(tk.P_w - tk.o, axis=1) + np.abs(tk.d0) + d1 + tk.C
    p0, p1 = _wrist_ref(tk, tk.P_w, np.zeros(N_POINTS)), _wrist_ref(tk, tk.P_w, np.ones(N_POINTS))
    res.add("alpha_rel", np.abs(alpha - p0).max(axis=1) / scale)
    res.add("beta", np.abs(beta - (p1 - p0)).max(axis=1) / scale)
    res.add("a_B", np.abs(a_B - tk.a_w @ tk.R_o).max())
    # d_tb: the foot of the perpendicular from P_w to the shoulder's line o + u d + d1 R_o e3.
    d_star = (tk.P_w - tk.o - d1 * tk.R_o[:, 2]) @ tk.u / (tk.u @ tk.u)
    res.add("d_tb_vs_projection_rel", np.abs(d_tb - d_star) / scale)
    H_at_tb = _H_ref(_wrist_ref(tk, tk.P_w, d_tb))
    res.add("H_min_rel", np.abs(H_min - H_at_tb) / scale)
    if use_scipy:

        def H_of(d: float) -> float:
            return float(_H_ref(_wrist_ref(tk, tk.P_w[:1], np.array([d])))[0])

        opt = minimize_scalar(
            H_of,
            bounds=(d_star[0] - 500, d_star[0] + 500),
            method="bounded",
            options={"xatol": 1e-9},
        )
        res.add("H(d_tb)_above_scipy_min_rel", max(0.0, H_at_tb[0] - opt.fun) / scale[0])
    margin = np.abs(H_at_tb - tk.C) > 1e-6 * tk.C
    res.add("Delta_sign_mismatch", (((status & _NO_TA) != 0) != (H_at_tb > tk.C))[margin])
    res.add("Delta_rel", np.abs(Delta - (tk.C**2 - H_at_tb**2)) / scale**2)
    ok = (status & _NO_TA) == 0
    for k in range(2):
        H_ta = _H_ref(_wrist_ref(tk, tk.P_w, d_ta[:, k]))
        res.add("H(d_ta)_minus_C_rel", (np.abs(H_ta - tk.C) / scale)[ok])
    res.add("d_ta_when_Delta<0", np.abs(d_ta - d_tb[:, None]).max(axis=1)[~ok] / scale[~ok])
    _check_t1(tk, d_t1, disc1, status, scale, res)


def _check_t1(
    tk: _Track,
    d_t1: np.ndarray,
    disc1: np.ndarray,
    status: np.ndarray,
    scale: np.ndarray,
    res: _Residuals,
) -> None:
    beta_xy = (tk.u @ tk.R_o)[:2]
    along_z = beta_xy @ beta_xy < 1e-12 * (tk.u @ tk.u)
    res.add("flag4_mismatch", (((status & _ALONG_Z) != 0) != along_z).astype(float))
    if along_z:
        return
    real = (status & _NO_T1) == 0
    for k in range(2):
        rho = _rho_ref(_wrist_ref(tk, tk.P_w, d_t1[:, k]))
        res.add("rho(d_t1)_minus_delta1_rel", (np.abs(rho - tk.delta1) / scale)[real])
    # No real root: rho > delta1 everywhere; d_t1 is then the minimiser of rho.
    h = 1e-3 * scale
    rho_c = _rho_ref(_wrist_ref(tk, tk.P_w, d_t1[:, 0]))
    rho_l = _rho_ref(_wrist_ref(tk, tk.P_w, d_t1[:, 0] - h))
    rho_r = _rho_ref(_wrist_ref(tk, tk.P_w, d_t1[:, 0] + h))
    bad = np.maximum.reduce([tk.delta1 - rho_c, rho_c - rho_l, rho_c - rho_r]) / scale
    res.add("no_root_but_rho_below_delta1_rel", np.maximum(bad, 0)[~real])
    # Independently, in O: rho(d) is the distance of P_w from the arm's z axis o + u d + s z_B.
    z = tk.R_o[:, 2]
    w = tk.P_w - tk.o
    w_perp, u_perp = w - np.outer(w @ z, z), tk.u - (tk.u @ z) * z
    d_star = w_perp @ u_perp / (u_perp @ u_perp)
    rho_min = np.linalg.norm(w_perp - np.outer(d_star, u_perp), axis=1)
    margin = np.abs(rho_min - tk.delta1) > 1e-6 * tk.delta1
    no_t1 = (status & _NO_T1) != 0
    res.add("flag2_mismatch", (no_t1 != (rho_min > tk.delta1))[margin].astype(float))
    res.add("disc1_rel", np.abs(disc1 / (u_perp @ u_perp) - (tk.delta1**2 - rho_min**2)) / scale**2)


def _check_eval(
    mod: types.ModuleType, tk: _Track, rng: np.random.Generator, res: _Residuals
) -> None:
    d = np.where(rng.random(N_POINTS) < 0.75, tk.d0, rng.uniform(-3000, 3000, N_POINTS))
    p, H, rho, cos5 = mod.track_eval(tk.P_w, tk.a_w, d, tk.R_o, tk.o, tk.u, 1e-9)
    p_ref = _wrist_ref(tk, tk.P_w, d)
    scale = 1.0 + np.linalg.norm(tk.P_w - tk.o, axis=1) + np.abs(d) + arm.WV15["d1"]
    res.add("p_rel", np.abs(p - p_ref).max(axis=1) / scale)
    res.add("H_rel", np.abs(H - _H_ref(p_ref)) / scale)
    res.add("rho_rel", np.abs(rho - _rho_ref(p_ref)) / scale)
    ref, closure, valid = _cos5_numeric_ik(p_ref, tk.a_w @ tk.R_o)
    res.add("numeric_ik_closure_rel", (closure / scale[:, None])[valid])
    res.add("cos_q5_vs_numeric_ik", np.abs(cos5 - ref)[valid])
    res.add("cos_q5_no_sample_checked", float(valid.sum() == 0))


def _degenerate_inputs(mod: types.ModuleType, res: _Residuals) -> None:
    """Finite outputs for degenerate but finite inputs (zero axis, on-axis points...)."""
    d1 = float(arm.WV15["d1"])
    R = np.eye(3)
    P = np.array(
        [[0.0, 0.0, d1], [0.0, 0.0, 0.0], [1e-300, 0.0, d1], [1e6, -1e6, 1e6], [0.0, 0.0, 3e3]]
    )
    a = np.array(
        [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]
    )
    bad = 0
    for u in ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1e-9, 0.0]):
        for C, delta1 in ((1000.0, 100.0), (0.0, 0.0)):
            outs = mod.track_solve(P, a, R, np.zeros(3), np.array(u), C, delta1)
            bad += sum(
                int(np.count_nonzero(~np.isfinite(np.asarray(x, dtype=float)))) for x in outs
            )
        for d in (0.0, 1.0, -d1):
            outs = mod.track_eval(P, a, np.full(len(P), d), R, np.zeros(3), np.array(u), 1e-9)
            bad += sum(int(np.count_nonzero(~np.isfinite(x))) for x in outs)
    res.add("nonfinite_outputs_degenerate_inputs", float(bad))


def check(mod: types.ModuleType) -> dict[str, float]:
    """Both kernels against an independent NumPy computation on seeded random tracks
    (general, upright-horizontal as in the paper, and along the arm's z axis)."""
    rng = np.random.default_rng(SEED)
    res = _Residuals()
    for i in range(N_TRACKS):
        tk = _random_track(rng, kind=(0 if i % 10 < 8 else i % 10 - 7))
        _check_solve(mod, tk, res, use_scipy=i % 4 == 0)
        _check_eval(mod, tk, rng, res)
    _degenerate_inputs(mod, res)
    return res.worst
