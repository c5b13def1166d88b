"""Kernel group ``opw_track``: the track redundancy for any arm of the OPW class.

Specs built from :mod:`weldgen_derive.derivations.opw_track` (the parameters
``opw = (a1, a2, b, c1, c2, c3, c4)`` are inputs, shared by the batch) and the numeric
check run on the emitted NumPy text by ``make derive``: an independent NumPy computation
(4x4 track transforms inverted numerically; ``H`` as the distance from the wrist centre
to joint 2's axis at the '+' shoulder's joint-1 angle; the least ``H`` and the ``H = C``
points by dense sampling refined by scipy; ``cos q5`` by a numeric IK and the OPW DH
chain) over seeded random arms of the class and random tracks of every kind.
"""

from __future__ import annotations

import types
from dataclasses import dataclass
from functools import cache

import mpmath
import numpy as np
import sympy as sp
from scipy.optimize import brentq, minimize_scalar

from ..codegen import Arg, Kernel, KernelGroup, Output, emit_group
from ..derivations import opw
from ..derivations import opw_track as ot
from ..derivations import track as tr
from ..derivations.dh import dh_frames_numeric
from ..derivations.status import status_mask
from ..derivations.verify import load_module, random_rotation

#: opw_track_solve's bits by name.
_BITS = dict(ot.SOLVE_STATUS_BITS)
_NO_TA, _NO_T1, _ALONG_Z, _NCF = (
    _BITS[k] for k in ("H_OUT_OF_REACH", "RHO_OUT_OF_REACH", "AXIS_ALONG_Z", "NO_CLOSED_FORM")
)
_INSIDE = dict(ot.EVAL_STATUS_BITS)["INSIDE_B_CYLINDER"]

#: Emission order of the discovered groups (lower first).
ORDER = 35
#: Every residual of :func:`check` must be at or below this.
TOLERANCE = 1e-9
N_TRACKS = 60
#: mm of H allowed where the returned d is on the cylinder rho = |b| (module docstring).
EDGE_TOL = 1e-3
N_POINTS = 6
SEED = 20261222
#: The half-width of the sampled track, mm (the kernels' exactness is claimed over it).
SPAN = 5000.0

_BRANCHES = ((1, 1), (1, -1), (-1, 1), (-1, -1))


def _args() -> dict[str, Arg]:
    return {
        "P_w": Arg("P_w", (3,), doc="flange origin in the world frame O, mm"),
        "a_w": Arg("a_w", (3,), doc="approach vector (flange z axis) in O, unit"),
        "d": Arg("d", (), doc="track position, mm"),
        "R_o": Arg(
            "R_o", (3, 3), batched=False, doc="rotation of the arm base B in O (track origin)"
        ),
        "o": Arg("o", (3,), batched=False, doc="position of B in O at d = 0, mm"),
        "u": Arg("u", (3,), batched=False, doc="track axis in O, unit: B is at o + u d"),
        "opw": Arg(
            "opw", (7,), batched=False, doc="OPW parameters (a1, a2, b, c1, c2, c3, c4), mm"
        ),
        "C": Arg("C", (), batched=False, doc="target H, mm (default (L2 + L3)/2)"),
        "delta1": Arg("delta1", (), batched=False, doc="shoulder bound on rho, mm"),
        "eps_len": Arg("eps_len", (), batched=False, doc="mm: H below this is singular"),
    }


def _world(args: dict[str, Arg]) -> dict[str, sp.Matrix]:
    """Kernel symbols as matrices, and the wrist centre ``W = P_w - c4 a_w`` in O."""
    m = {k: args[k].matrix() for k in ("P_w", "a_w", "R_o", "o", "u", "opw")}
    m["W"] = m["P_w"] - m["opw"][6] * m["a_w"]
    return m


def _bind(name: str, exprs: sp.Matrix) -> tuple[list[tuple[sp.Symbol, sp.Expr]], sp.Matrix]:
    syms = [sp.Symbol(f"{name}_{'xyz'[i]}", real=True) for i in range(3)]
    return list(zip(syms, exprs, strict=True)), sp.Matrix(syms)


def _solve_kernel(args: dict[str, Arg]) -> Kernel:
    w = _world(args)
    alpha_e, beta_e = tr.affine_wrist(w["R_o"], w["o"], w["u"], w["W"])
    b_al, alpha = _bind("line_alpha", alpha_e)
    b_be, beta = _bind("line_beta", beta_e)
    s, g = ot.derived_guarded()
    ls = s.ls
    opw = w["opw"]
    sub = dict(zip(ls.alpha, alpha, strict=True)) | dict(zip(ls.beta, beta, strict=True))
    sub |= {s.a1: opw[0], s.b: opw[2], ls.d1: opw[3]}
    sub |= {ls.C: args["C"].symbols()[0], ls.delta1: args["delta1"].symbols()[0]}

    def emit(e: sp.Expr) -> sp.Expr:
        return sp.sympify(e).xreplace(sub)

    a_B = tr.approach_in_base(w["R_o"], w["a_w"])
    outputs = (
        Output(
            "alpha", (3,), tuple(alpha), doc="wrist centre in B at d = 0: p(d) = alpha + beta d, mm"
        ),
        Output("beta", (3,), tuple(beta), doc="-R_o^T u: d p / d d in B"),
        Output(
            "d_tb",
            (2,),
            tuple(emit(e) for e in g.d_tb),
            doc="track positions minimising the '+' shoulder's H where rho >= |b|, ascending "
            "(two where the minimum is reached twice, else equal), mm; NO_CLOSED_FORM: "
            "both -B/A (|p - c1 e3| least), a start",
        ),
        Output(
            "H_min",
            (),
            (emit(g.H_min),),
            doc="H at d_tb, mm (NO_CLOSED_FORM: H at -B/A)",
        ),
        Output(
            "Delta",
            (),
            (emit(g.Delta),),
            doc="C^2 - H_min^2, mm^2: H = C on the line iff >= 0 (vertical track: bit 1 too)",
        ),
        Output(
            "d_ta",
            (2,),
            tuple(emit(e) for e in g.d_ta),
            doc="track positions with H = C on the outer side (X >= a1), ascending; one "
            "such point: returned twice; none (bit 1) or NO_CLOSED_FORM: d_tb, mm",
        ),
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
            doc="track positions with rho = delta1 (minus, plus root), mm; bit 2: both "
            "the argmin of rho; bit 4: both -B/A",
        ),
        Output("a_B", (3,), tuple(a_B), doc="approach in B, R_o^T a_w, unit"),
        Output(
            "status",
            (),
            (emit(g.status),),
            ctype="int",
            doc="bit mask: 1 no H = C on the outer side of the reachable line (d_ta = "
            "d_tb), 2 rho > delta1 on the whole line, 4 track along the arm's z axis "
            "(rho constant), 8 degenerate axis |u|^2 < 1e-12, 16 NO_CLOSED_FORM (a1 != 0, "
            "track neither horizontal nor vertical: d_tb, d_ta, H_min, Delta are "
            "placeholders, bit 1 is not decided; solve on opw_track_eval)",
            bits=ot.SOLVE_STATUS_BITS,
        ),
    )
    return Kernel(
        name="opw_track_solve",
        doc="closed-form track positions for one flange pose of an OPW arm (shoulder '+'): "
        "d_tb (H least), d_ta (H = C), d_t1 (rho = delta1) where a closed form exists "
        "(a1 = 0, a horizontal or a vertical track), the line p(d) = alpha + beta d of the "
        "wrist centre and the approach in B",
        derivations=(ot.guarded_opw_track, ot.no_shoulder_offset, ot.horizontal_track),
        inputs=tuple(args[k] for k in ("P_w", "a_w", "R_o", "o", "u", "opw", "C", "delta1")),
        outputs=outputs,
        bindings=(*b_al, *b_be, *((sym, emit(e)) for sym, e in g.bindings)),
    )


def _eval_kernel(args: dict[str, Arg]) -> Kernel:
    w = _world(args)
    d, eps_len = args["d"].symbols()[0], args["eps_len"].symbols()[0]
    b_p, p = _bind("ev_p", tr.wrist_in_base(w["R_o"], w["o"], w["u"], w["W"], d))
    b_be, beta = _bind("ev_beta", -w["R_o"].T * w["u"])
    b_a, a_B = _bind("ev_aB", tr.approach_in_base(w["R_o"], w["a_w"]))
    a1, a2, b, c1, _, c3, c4 = w["opw"]
    osym, _ = opw.derived_opw_ik()
    values = dict(zip(osym.params, w["opw"], strict=True))
    values |= {osym.L3: sp.sqrt(a2**2 + c3**2), osym.eps_len: eps_len}
    c5_bind, c5 = ot.cos_q5_staged(p + c4 * a_B, a_B, values)
    u_sq = p[0] ** 2 + p[1] ** 2
    X = sp.Symbol("ev_X", real=True)
    Z = p[2] - c1
    du = 2 * (p[0] * beta[0] + p[1] * beta[1])
    inside = u_sq < b**2
    dH2 = 2 * Z * beta[2] + sp.Piecewise((0, inside), ((X - a1) * du / sp.Max(X, eps_len), True))
    guarded = [sp.Piecewise((c5[k][0], c5[k][1] >= eps_len**2), (1, True)) for k in _BRANCHES]
    outputs = (
        Output("p", (3,), tuple(p), doc="wrist centre in B, R_o^T (P_w - c4 a_w - o - u d), mm"),
        Output(
            "H",
            (),
            (sp.sqrt((X - a1) ** 2 + Z**2),),
            doc="shoulder '+': distance from the wrist centre to joint 2's axis, "
            "sqrt((X - a1)^2 + (p_z - c1)^2), X = sqrt(max(rho^2 - b^2, 0)), mm",
        ),
        Output(
            "dH2",
            (),
            (dH2,),
            doc="d(H^2)/dd, mm (X below eps_len taken as eps_len; inside rho < |b| only "
            "the Z term)",
        ),
        Output("rho", (), (sp.sqrt(u_sq),), doc="distance to joint 1's axis, mm"),
        Output(
            "cos_q5",
            (4,),
            tuple(guarded),
            doc="cos q5 of the OPW IK for (shoulder, elbow) = ++ +- -+ -- from the wrist "
            "centre and the approach alone; 1 where that shoulder's H < eps_len",
        ),
        Output(
            "status",
            (),
            (status_mask(ot.EVAL_STATUS_BITS, {"INSIDE_B_CYLINDER": inside}),),
            ctype="int",
            doc="bit mask: 1 rho < |b| (inside the cylinder: out of reach on every branch)",
            bits=ot.EVAL_STATUS_BITS,
        ),
    )
    return Kernel(
        name="opw_track_eval",
        doc="an OPW arm's measures at track position d: wrist centre in B, the '+' "
        "shoulder's H and d(H^2)/dd, rho, cos q5 per shoulder/elbow branch (what a "
        "bracketed root solves on)",
        derivations=(ot.h_plus, ot.cos_q5_staged),
        inputs=tuple(args[k] for k in ("P_w", "a_w", "d", "R_o", "o", "u", "opw", "eps_len")),
        outputs=outputs,
        bindings=(
            *b_p,
            *b_be,
            *b_a,
            (X, sp.sqrt(sp.Max(0, u_sq - b**2))),
            *c5_bind,
        ),
    )


def group() -> KernelGroup:
    """``opw_track_solve`` and ``opw_track_eval`` with the OPW parameters as inputs."""
    args = _args()
    return KernelGroup(
        "opw_track",
        "linear track for any arm of the OPW class: closed-form redundancy resolution "
        "(shoulder '+') and the measures along the track",
        (_solve_kernel(args), _eval_kernel(args)),
    )


# ------------------------------------------------------------------------ the check


@dataclass(frozen=True)
class _Case:
    """One arm, one track and N_POINTS flange poses; ``kind`` names the track."""

    kind: str
    opw: np.ndarray  # (a1, a2, b, c1, c2, c3, c4)
    R_o: np.ndarray
    o: np.ndarray
    u: np.ndarray
    C: float
    delta1: float
    P_w: np.ndarray  # (N_POINTS, 3) flange origins in O
    a_w: np.ndarray


#: Track kinds, in turn: the closed-form ones, then the general oblique one.
KINDS = ("horizontal", "near_horizontal", "vertical", "oblique_a1_zero", "oblique")


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rot_z(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _random_arm(rng: np.random.Generator, i: int) -> np.ndarray:
    """Random OPW parameters; every third arm has a1 = 0, every fourth b = 0."""
    a1 = 0.0 if i % 3 == 0 else rng.uniform(20, 400) * rng.choice([-1.0, 1.0])
    b = 0.0 if i % 4 == 0 else rng.uniform(-200, 200)
    a2 = rng.uniform(-250, 250)
    c1, c2, c3 = rng.uniform(300, 800), rng.uniform(300, 1100), rng.uniform(300, 1300)
    c4 = rng.uniform(50, 250) * rng.choice([-1.0, 1.0])
    return np.array([a1, a2, b, c1, c2, c3, c4])


def _random_case(rng: np.random.Generator, i: int) -> _Case:
    kind = KINDS[i % len(KINDS)]
    opw_p = _random_arm(rng, i)
    if kind == "oblique_a1_zero":
        opw_p[0] = 0.0
    elif kind == "oblique" and opw_p[0] == 0.0:
        opw_p[0] = rng.uniform(20, 400)
    R_o = random_rotation(rng)
    u = _unit(rng.normal(size=3))
    if kind in ("horizontal", "near_horizontal"):
        R_o = _rot_z(rng.uniform(-np.pi, np.pi))
        t = rng.uniform(-np.pi, np.pi)
        tilt = 0.9e-13 * rng.choice([-1.0, 1.0]) if kind == "near_horizontal" else 0.0
        u = np.array([np.cos(t), np.sin(t), tilt])
    elif kind == "vertical":
        u = R_o[:, 2] * rng.choice([-1.0, 1.0])
    a1, a2, b, c1, c2, c3, c4 = opw_p
    L3 = np.hypot(a2, c3)
    C = (c2 + L3) / 2 * rng.uniform(0.8, 1.2)
    o = rng.uniform(-2000, 2000, 3)
    d0 = rng.uniform(-2000, 2000, N_POINTS)
    # wrist centres within reach of the arm (in B), some near the cylinder rho = |b|
    r = rng.uniform(0.2, 1.0, N_POINTS) * (c2 + L3)
    W_B = np.array([a1, 0.0, c1]) + r[:, None] * _unit(rng.normal(size=(N_POINTS, 3)))
    near = rng.random(N_POINTS) < 0.3
    W_B[near, :2] = _unit(W_B[near, :2]) * (abs(b) + rng.uniform(0, 50, near.sum()))[:, None]
    a_w = _unit(rng.normal(size=(N_POINTS, 3)))
    P_w = o + d0[:, None] * u + W_B @ R_o.T + c4 * a_w
    return _Case(kind, opw_p, R_o, o, u, float(C), float(rng.uniform(10, 400)), P_w, a_w)


def _wrist_ref(cs: _Case, d: np.ndarray) -> np.ndarray:
    """Wrist centres in B at track positions ``d`` (one per sample) by inverting the 4x4
    track transforms numerically."""
    W = cs.P_w - cs.opw[6] * cs.a_w
    out = np.empty((N_POINTS, 3))
    for k in range(N_POINTS):
        T = np.eye(4)
        T[:3, :3] = cs.R_o
        T[:3, 3] = cs.o + cs.u * float(d[k])
        out[k] = (np.linalg.inv(T) @ np.append(W[k], 1.0))[:3]
    return out


def _line_ref(cs: _Case) -> tuple[np.ndarray, np.ndarray]:
    """``alpha``, ``beta`` (N_POINTS, 3) from the inverted transforms at d = 0 and d = 1."""
    p0 = _wrist_ref(cs, np.zeros(N_POINTS))
    return p0, _wrist_ref(cs, np.ones(N_POINTS)) - p0


def _joint1(Wb: np.ndarray, b: float, s1: int) -> np.ndarray:
    """Joint 1's angle of shoulder ``s1`` for wrist centres in B: the wrist centre at
    lateral offset ``b`` from the arm plane (``asin(b / rho)``), in front (``s1 = 1``)
    or behind; NaN inside the cylinder rho < |b| (beyond rounding)."""
    rho = np.hypot(Wb[..., 0], Wb[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = b / rho
        # on the cylinder's edge up to rounding (1e-9 relative): on it
        ratio = np.where(np.abs(ratio) <= 1 + 1e-9, np.clip(ratio, -1, 1), np.nan)
        lat = np.arcsin(ratio)
    return np.arctan2(Wb[..., 1], Wb[..., 0]) - np.where(s1 > 0, lat, np.pi - lat)


def _H_ref(Wb: np.ndarray, opw_p: np.ndarray, s1: int = 1) -> np.ndarray:
    """Distance from the wrist centre to joint 2's axis at joint 1's angle (:func:`_joint1`)."""
    a1, b, c1 = opw_p[0], opw_p[2], opw_p[3]
    q = _joint1(Wb, b, s1)
    c, s = np.cos(q), np.sin(q)
    o2 = np.stack([a1 * c, a1 * s, np.full_like(c, c1)], -1)
    axis = np.stack([-s, c, np.zeros_like(c)], -1)
    return np.linalg.norm(np.cross(Wb - o2, axis), axis=-1)


def _X_ref(Wb: np.ndarray, opw_p: np.ndarray) -> np.ndarray:
    """The wrist centre's distance in front of joint 1 in the arm plane ('+' shoulder)."""
    q = _joint1(Wb, opw_p[2], 1)
    return np.cos(q) * Wb[..., 0] + np.sin(q) * Wb[..., 1]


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


def _H_line(alpha: np.ndarray, beta: np.ndarray, opw_p: np.ndarray, d: np.ndarray) -> np.ndarray:
    return _H_ref(alpha + beta * np.asarray(d)[..., None], opw_p)


def _scan(
    alpha: np.ndarray, beta: np.ndarray, opw_p: np.ndarray, C: float, centre: float
) -> tuple[float, list[float], list[float]]:
    """Dense sampling of the '+' shoulder's H over the reachable track near ``centre``:
    the least H (refined by scipy), its minimisers and the outer H = C points (brentq).
    """
    grid = np.linspace(centre - 2 * SPAN, centre + 2 * SPAN, 8001)
    H = _H_line(alpha, beta, opw_p, grid)
    X = _X_ref(alpha + beta * grid[:, None], opw_p)
    H = np.where(np.isfinite(H), H, np.inf)
    best = []
    H_min = float(np.min(H))
    Hp = np.concatenate(([np.inf], H, [np.inf]))
    local = (Hp[1:-1] <= Hp[:-2]) & (Hp[1:-1] <= Hp[2:])
    for k in np.flatnonzero(local & (H_min + 1e-6 * (1 + H_min) + 1e-3 >= H)):
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        with np.errstate(invalid="ignore"):  # inf where out of reach
            opt = minimize_scalar(
                lambda t: float(np.nan_to_num(_H_line(alpha, beta, opw_p, t), nan=np.inf)),
                bounds=(lo, hi),
                method="bounded",
                options={"xatol": 1e-10},
            )
        best.append((float(opt.fun), float(opt.x)))
    H_min = min(min(f for f, _ in best), H_min)
    # distinct minimisers: refined minima within 1e-7 mm of the least, 1 mm apart
    argmin: list[float] = []
    for f, x in sorted(best, key=lambda t: t[1]):
        if f <= H_min + 1e-7 and (not argmin or x - argmin[-1] > 1.0):
            argmin.append(x)
    roots = []
    f = H - C
    for k in np.flatnonzero((f[:-1] * f[1:] < 0) & np.isfinite(f[:-1]) & np.isfinite(f[1:])):
        x = brentq(lambda t: float(_H_line(alpha, beta, opw_p, t)) - C, grid[k], grid[k + 1],
                   xtol=1e-12)  # fmt: skip
        if _X_ref(alpha + beta * x, opw_p) - opw_p[0] >= 0:
            roots.append(x)
    outer_min = np.min(np.where(X - opw_p[0] >= 0, H, np.inf))
    return H_min, argmin, roots if outer_min <= C else []


def _check_solve(mod: types.ModuleType, cs: _Case, res: _Residuals) -> None:
    alpha, beta, d_tb, H_min, Delta, d_ta, disc1, d_t1, a_B, status = mod.opw_track_solve(
        cs.P_w, cs.a_w, cs.R_o, cs.o, cs.u, cs.opw, cs.C, cs.delta1
    )
    al_ref, be_ref = _line_ref(cs)
    scale = 1.0 + np.linalg.norm(cs.P_w - cs.o, axis=1)
    res.add("alpha_rel", np.abs(alpha - al_ref).max(axis=1) / scale)
    res.add("beta", np.abs(beta - be_ref).max(axis=1))
    res.add("a_B", np.abs(a_B - cs.a_w @ cs.R_o).max())
    ncf_expected = cs.kind == "oblique"
    res.add(f"NO_CLOSED_FORM_mismatch[{cs.kind}]", (((status & _NCF) != 0) != ncf_expected))
    finite = np.all([np.isfinite(x).all() for x in (d_tb, H_min, Delta, d_ta)])
    res.add("nonfinite_solve_outputs", float(not finite))
    res.add("d_tb_ascending", np.maximum(d_tb[:, 0] - d_tb[:, 1], 0))
    res.add("d_ta_ascending", np.maximum(d_ta[:, 0] - d_ta[:, 1], 0))
    res.add("Delta_is_C2_minus_Hmin2_rel", np.abs(Delta - (cs.C**2 - H_min**2)) / scale**2)
    for k in range(N_POINTS):
        _check_point(cs, k, al_ref[k], be_ref[k], d_tb[k], float(H_min[k]), d_ta[k],
                     int(status[k]), res)  # fmt: skip
    _check_t1(cs, d_t1, disc1, status, scale, res)


def _check_point(
    cs: _Case,
    k: int,
    alpha: np.ndarray,
    beta: np.ndarray,
    d_tb: np.ndarray,
    H_min: float,
    d_ta: np.ndarray,
    status: int,
    res: _Residuals,
) -> None:
    if status & _NCF:
        return  # placeholders: the runtime solves on opw_track_eval
    H_tb = _H_line(alpha, beta, cs.opw, d_tb)
    scale = 1.0 + np.linalg.norm(alpha) + np.abs(d_tb).max()
    H_ref, argmin, roots = _scan(alpha, beta, cs.opw, cs.C, float(np.mean(d_tb)))
    if not np.isfinite(H_ref):
        return  # the whole line inside the cylinder (vertical track)
    # H at the returned d (NaN: inside rho < |b|, a failure) against the least sampled H.
    edge = np.hypot(*(alpha[:2] + beta[:2] * d_tb[:, None]).T) - abs(cs.opw[2]) < 1e-3
    # H has an infinite slope in d on the cylinder's edge: 1e-13 mm in d is ~1e-4 mm in H
    tol_edge = np.where(edge, EDGE_TOL, 0.0)
    res.add(
        f"H(d_tb)_above_sampled_min_rel[{cs.kind}]",
        np.maximum(np.nan_to_num(H_tb, nan=np.inf) - H_ref - tol_edge, 0) / scale,
    )
    res.add(f"H_min_vs_H(d_tb)_rel[{cs.kind}]", np.max(np.abs(H_min - H_tb) - tol_edge) / scale)
    # both minimisers returned where the minimum is reached twice (far apart)
    if len(argmin) > 1:
        gap = min(abs(d_tb[0] - min(argmin)), abs(d_tb[1] - max(argmin)))
        twice = abs(d_tb[1] - d_tb[0] - (max(argmin) - min(argmin)))
        res.add(f"two_minimisers_missed_rel[{cs.kind}]", max(0.0, min(gap, twice) - 1e-3) / scale)
    margin = abs(H_ref - cs.C) > 1e-6 * cs.C
    no_ta = bool(status & _NO_TA)
    if margin:
        res.add(f"H_OUT_OF_REACH_mismatch[{cs.kind}]", float(no_ta != (len(roots) == 0)))
    if no_ta:
        res.add("d_ta_when_no_ta", np.abs(d_ta - d_tb).max() / scale)
        return
    H_ta = _H_line(alpha, beta, cs.opw, d_ta)
    res.add(
        f"H(d_ta)_minus_C_rel[{cs.kind}]", np.abs(np.nan_to_num(H_ta, nan=np.inf) - cs.C) / scale
    )
    X_ta = _X_ref(alpha + beta * d_ta[:, None], cs.opw)
    res.add(f"d_ta_inner_side_rel[{cs.kind}]", np.maximum(cs.opw[0] - X_ta, 0).max() / scale)
    if margin and roots:
        # every outer root found by sampling is one of d_ta
        miss = max(min(abs(r - d_ta[0]), abs(r - d_ta[1])) for r in roots)
        res.add(f"outer_root_missed_rel[{cs.kind}]", max(0.0, miss - 1e-6) / scale)


def _check_t1(
    cs: _Case, d_t1: np.ndarray, disc1: np.ndarray, status: np.ndarray, scale: np.ndarray,
    res: _Residuals,
) -> None:  # fmt: skip
    z = cs.R_o[:, 2]
    along_z = np.sum((cs.u - (cs.u @ z) * z) ** 2) < 1e-12 * (cs.u @ cs.u)
    res.add("flag4_mismatch", (((status & _ALONG_Z) != 0) != along_z).astype(float))
    if along_z:
        return
    real = (status & _NO_T1) == 0
    for k in range(2):
        rho = np.hypot(*_wrist_ref(cs, d_t1[:, k])[:, :2].T)
        res.add("rho(d_t1)_minus_delta1_rel", (np.abs(rho - cs.delta1) / scale)[real])
    W = cs.P_w - cs.opw[6] * cs.a_w - cs.o
    w_perp, u_perp = W - np.outer(W @ z, z), cs.u - (cs.u @ z) * z
    d_star = w_perp @ u_perp / (u_perp @ u_perp)
    rho_min = np.linalg.norm(w_perp - np.outer(d_star, u_perp), axis=1)
    margin = np.abs(rho_min - cs.delta1) > 1e-6 * cs.delta1
    res.add("flag2_mismatch", ((~real) != (rho_min > cs.delta1))[margin].astype(float))
    res.add("disc1_rel", np.abs(disc1 / (u_perp @ u_perp) - (cs.delta1**2 - rho_min**2)) / scale**2)


def _H2_mp(alpha: np.ndarray, beta: np.ndarray, opw_p: np.ndarray, d: mpmath.mpf) -> mpmath.mpf:
    """``H^2`` of the '+' shoulder at ``d`` in 40-digit arithmetic (the geometric form)."""
    a1, b, c1 = (mpmath.mpf(float(v)) for v in (opw_p[0], opw_p[2], opw_p[3]))
    W = [mpmath.mpf(float(alpha[i])) + mpmath.mpf(float(beta[i])) * d for i in range(3)]
    rho = mpmath.sqrt(W[0] ** 2 + W[1] ** 2)
    q = mpmath.atan2(W[1], W[0]) - mpmath.asin(b / rho)
    c, s = mpmath.cos(q), mpmath.sin(q)
    v = [W[0] - a1 * c, W[1] - a1 * s, W[2] - c1]
    along = -s * v[0] + c * v[1]
    return v[0] ** 2 + v[1] ** 2 + v[2] ** 2 - along**2


def _cos5_numeric_ik(Wb: np.ndarray, aB: np.ndarray, opw_p: np.ndarray) -> tuple[np.ndarray, ...]:
    """``cos q5`` per (s1, s3) by a numeric IK on the OPW DH chain: joint 1 from
    :func:`_joint1`, joint 3 by the law of cosines (elbow sign of ``sin(q3 + psi3)``),
    joint 2 as the angle about joint 2's axis turning the chain's wrist centre onto ``W``;
    ``cos q5`` = joint 4's axis . approach. Returns (cos5, closure mm, valid), each (n, 4).
    """
    _, a2, b, _, c2, c3, c4 = opw_p
    rows = opw.opw_dh_rows(opw_p)
    L3, psi = np.hypot(a2, c3), np.arctan2(a2, c3)
    n = len(Wb)
    cos5, closure, valid = np.zeros((n, 4)), np.zeros((n, 4)), np.zeros((n, 4), bool)
    for j, (s1, s3) in enumerate(_BRANCHES):
        q1 = _joint1(Wb, b, s1)
        H = _H_ref(Wb, opw_p, s1)
        k = (H**2 - c2**2 - L3**2) / (2 * c2 * L3)
        for i in range(n):
            if not (np.isfinite(q1[i]) and abs(k[i]) < 1 - 1e-6 and H[i] > 1.0):
                continue
            q3 = np.arctan2(s3 * np.sqrt(1 - k[i] ** 2), k[i]) - psi
            q = [q1[i], 0.0, q3, 0.0, 0.0, 0.0]
            F = dh_frames_numeric(rows, q)
            W0 = F[6][:3, 3] - c4 * F[6][:3, 2]
            o1, z1 = F[1][:3, 3], F[1][:3, 2]
            v0, vt = W0 - o1, Wb[i] - o1
            v0, vt = v0 - (v0 @ z1) * z1, vt - (vt @ z1) * z1
            q[1] = np.arctan2(z1 @ np.cross(v0, vt), v0 @ vt)
            F = dh_frames_numeric(rows, q)
            closure[i, j] = np.linalg.norm(F[6][:3, 3] - c4 * F[6][:3, 2] - Wb[i])
            cos5[i, j] = F[3][:3, 2] @ aB[i]
            valid[i, j] = True
    return cos5, closure, valid


def _check_eval(
    mod: types.ModuleType, cs: _Case, rng: np.random.Generator, res: _Residuals
) -> None:
    d = rng.uniform(-SPAN, SPAN, N_POINTS)
    p, H, dH2, rho, cos5, status = mod.opw_track_eval(
        cs.P_w, cs.a_w, d, cs.R_o, cs.o, cs.u, cs.opw, 1e-9
    )
    p_ref = _wrist_ref(cs, d)
    scale = 1.0 + np.linalg.norm(cs.P_w - cs.o, axis=1) + np.abs(d)
    res.add("p_rel", np.abs(p - p_ref).max(axis=1) / scale)
    rho_ref = np.hypot(p_ref[:, 0], p_ref[:, 1])
    res.add("rho_rel", np.abs(rho - rho_ref) / scale)
    inside = rho_ref < abs(cs.opw[2])
    margin = np.abs(rho_ref - abs(cs.opw[2])) > 1e-6
    res.add("INSIDE_B_CYLINDER_mismatch", (((status & _INSIDE) != 0) != inside)[margin])
    H_ref = _H_ref(p_ref, cs.opw)
    ok = ~inside & margin
    res.add("H_rel", (np.abs(H - H_ref) / scale)[ok])
    res.add(
        "nonfinite_eval_outputs",
        float(not all(np.isfinite(x).all() for x in (p, H, dH2, rho, cos5))),
    )
    al, be = _line_ref(cs)
    X = _X_ref(p_ref, cs.opw)
    mpmath.mp.dps = 40
    h = mpmath.mpf("1e-12")
    for k in np.flatnonzero(ok & (X > 1.0)):
        dk = mpmath.mpf(float(d[k]))
        fd = (_H2_mp(al[k], be[k], cs.opw, dk + h) - _H2_mp(al[k], be[k], cs.opw, dk - h)) / (2 * h)
        res.add("dH2_rel", abs(dH2[k] - float(fd)) / (scale[k] * (1 + abs(float(fd)))))
    ref, closure, valid = _cos5_numeric_ik(p_ref, cs.a_w @ cs.R_o, cs.opw)
    res.add("numeric_ik_closure_rel", (closure / scale[:, None])[valid])
    res.add("cos_q5_vs_numeric_ik", np.abs(cos5 - ref)[valid])


def _degenerate_inputs(mod: types.ModuleType, res: _Residuals) -> None:
    """Finite outputs for degenerate but finite inputs (zero axis, points on the axes...)."""
    opw_p = np.array([150.0, -100.0, 80.0, 500.0, 700.0, 800.0, 100.0])
    P = np.array([[150.0, 0.0, 500.0], [0.0, 0.0, 100.0], [1e-300, 0.0, 500.0],
                  [1e6, -1e6, 1e6], [0.0, 80.0, 3e3]])  # fmt: skip
    a = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                  [0.0, 0.0, -1.0]])  # fmt: skip
    bad = 0
    for arm_p in (opw_p, opw_p * [0, 1, 1, 1, 1, 1, 1], opw_p * [1, 1, 0, 1, 1, 1, 1]):
        for u in (
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [0.0, 1e-9, 0.0],
            [0.6, 0, 0.8],
        ):
            for C, delta1 in ((1000.0, 100.0), (0.0, 0.0)):
                outs = mod.opw_track_solve(
                    P, a, np.eye(3), np.zeros(3), np.array(u), arm_p, C, delta1
                )
                bad += sum(int(np.count_nonzero(~np.isfinite(np.asarray(x, float)))) for x in outs)
            for d in (0.0, 1.0, -500.0):
                outs = mod.opw_track_eval(P, a, np.full(len(P), d), np.eye(3), np.zeros(3),
                                          np.array(u), arm_p, 1e-9)  # fmt: skip
                bad += sum(int(np.count_nonzero(~np.isfinite(np.asarray(x, float)))) for x in outs)
    res.add("nonfinite_outputs_degenerate_inputs", float(bad))


@cache
def kernel_residuals() -> dict[str, float]:
    """:func:`check` of the emitted NumPy kernels, once per process (the audit's rows)."""
    emitted = emit_group(group())
    return check(load_module("wg_opw_track", emitted.files["wg_opw_track.py"]))


def check(mod: types.ModuleType) -> dict[str, float]:
    """Both kernels against an independent NumPy computation on seeded random OPW arms
    (a1 = 0, b = 0 and general) and tracks of every kind (:data:`KINDS`)."""
    rng = np.random.default_rng(SEED)
    res = _Residuals()
    for i in range(N_TRACKS):
        cs = _random_case(rng, i)
        _check_solve(mod, cs, res)
        _check_eval(mod, cs, rng, res)
    _degenerate_inputs(mod, res)
    return res.worst
