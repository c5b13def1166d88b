"""Kernel group ``table``: the down-hand positioner IK of :mod:`~weldgen_derive.derivations.table`
(eqs. 14-15).

One set of kernels serves every two-joint table: the constant rotations of a cell
(``O_R_Torg``, ``C0``, ``C1``, ``C2`` of :func:`weldgen_derive.derivations.table.table_constants`,
``Tbl_R_Part``) are inputs shared by the batch, the sur frame ``Part_R_sur`` is per
sample.

* ``table_downhand`` (reference only, :data:`REFERENCE_ONLY`: judged here, not shipped):
  both branches (``sigma = +1, -1``) of ``(q_a, q_b, psi)`` and
  the flags ``A, B, D`` (eq. 15's ``A cos q_b + B sin q_b + D = 0``), ``A^2 + B^2``
  (zero: ``q_b`` free), ``D^2 - A^2 - B^2`` (positive: unreachable) and
  ``v_x^2 + v_y^2`` per branch (zero: ``q_a`` free).
* ``table_branches``: the part of ``table_downhand`` the run-time continuity rule reads
  (both branches of the joints, ``A, B, D``, ``v_x^2 + v_y^2``): the same expressions,
  without ``psi`` (two ``atan2`` and a chain of products per branch) and the reach flags;
  and per branch ``cs = (cos q_a, sin q_a, cos q_b, sin q_b)``, algebraic
  (:func:`weldgen_derive.derivations.table.cos_sin_qb`, ``cos(atan2(y, x)) = x / hypot(x, y)``), for
  ``table_pose``. Both kernels form ``Rz(q_b)`` from these (no ``cos``/``sin`` call).
* ``table_free_qb``: the free-angle variant, ``q_a`` and ``psi`` for a given ``q_b``
  (the previous sample's, kept through the table singularity) and the eq. 15
  residual of that ``q_b``.
* ``table_psi`` (reference only): ``psi`` for given ``(q_a, q_b)``.
* ``table_pose``: everything after the joints are known, in one pass
  (:func:`~weldgen_derive.derivations.table.derive_pose`), from their cosines and sines
  (no library call):
  the part frame ``O_T_part = O_T0 Rz(q_a) T1 Rz(q_b) T2_Part`` (``O_T0 = O_T_Torg T0``,
  ``T2_Part = T2 Tbl_T_Part``, :func:`~weldgen_derive.derivations.table.table_transforms`),
  the world weld
  point, ``psi`` and the down-hand error of the world sur frame, ``|R_F - Rz(psi)|_F``
  and the flange (``sur_T_flange = sur_T_tool tool_T_flange``). The table top, the world
  sur frame and the torch tip are constant transforms of these: the run time forms them
  when asked.

:func:`check` recomputes the table from the textbook 4x4 DH links at seeded random
tables (2-5 rows, random fixed joints and offsets), bases, mountings and normals,
independently of ``C0, C1, C2`` and of every derived formula; ``table_branches``' cosines
and sines against ``np.cos``/``np.sin`` of its angles; ``table_pose`` against the
textbook 4x4 DH product and plain 4x4 products at random 2-4-row tables (fixed joints,
offsets, link lengths), bases, mountings, torches, tools, joints, sur frames and weld
points, and at ``table_branches``' cosines and sines of the down-hand joints (down-hand,
``R_F = Rz(psi)``, ``table_downhand``'s ``psi``).
"""

from __future__ import annotations

import types
from functools import cache

import numpy as np
import sympy as sp

from ..codegen import Arg, Kernel, KernelGroup, Output, emit_group
from ..derivations import table as tb
from ..derivations.dh import dh_frames_numeric
from ..derivations.verify import load_module, random_rotation, wrap_angle

#: Emission order of the discovered groups (lower first).
ORDER = 20
#: Every residual of :func:`check` must be at or below this.
TOLERANCE = 1e-9
N_SAMPLES = 1000
SEED = 20261214

_DERIVATIONS = (tb.derive_downhand,)
_EQS = "eqs. 14-15"
_SHARED = (
    ("O_R_Torg", "rotation of the table base Torg in the world O (cell constant)"),
    ("C0", "constant factor before joint a: Torg_R_Tbl = C0 Rz(q_a) C1 Rz(q_b) C2"),
    ("C1", "constant factor between joints a and b"),
    ("C2", "constant factor after joint b"),
    ("Tbl_R_Part", "rotation of the part frame in the table-top frame Tbl (cell constant)"),
)
_SUR_DOC = "sur frame [n_sur o_sur a_sur] (columns) in the part frame, per sample"


def _inputs() -> tuple[tuple[Arg, ...], tb.TableInputs]:
    args = tuple(Arg(name, (3, 3), batched=False, doc=doc) for name, doc in _SHARED)
    args += (Arg("Part_R_sur", (3, 3), doc=_SUR_DOC),)
    inputs = tb.TableInputs(*(sp.ImmutableMatrix(a.matrix()) for a in args))
    return args, inputs


def _branches(expr: sp.Expr, sigma: sp.Symbol) -> tuple[sp.Expr, sp.Expr]:
    """``expr`` at ``sigma = +1`` and ``sigma = -1`` (kernel branch order)."""
    return tuple(expr.xreplace({sigma: s}) for s in (sp.Integer(1), sp.Integer(-1)))


#: Kernels specified and judged here but not shipped in ``generated/`` (the runtime
#: calls neither): the full down-hand solution with ``psi`` and the reach flags, and
#: ``psi`` of given joints. :func:`reference_kernels` evaluates them.
REFERENCE_ONLY = ("table_downhand", "table_psi")


def group() -> KernelGroup:
    """The shipped kernels: both branches with the flags the continuity rule reads, the
    free-angle variant and the forward chain (not :data:`REFERENCE_ONLY`)."""
    specs = _specs()
    return KernelGroup(
        "table",
        "Down-hand positioner table: IK (both branches), the free-angle variant, and the "
        "forward chain from the joints to the torch and flange",
        tuple(k for k in specs if k.name not in REFERENCE_ONLY),
    )


@cache
def reference_kernels() -> types.ModuleType:
    """The :data:`REFERENCE_ONLY` kernels as a NumPy module (the emitted NumPy text of
    their specs, with the shipped kernels' CSE and printer, held in memory only).

    Same call signatures and batch rules as a group module of ``generated/``:
    ``table_downhand(O_R_Torg, C0, C1, C2, Tbl_R_Part, Part_R_sur) -> (qa, qb, psi, abd,
    ab2, disc, axis_a_norm2)`` and ``table_psi(..., Part_R_sur, qa, qb) -> (psi,)``.
    """
    kernels = tuple(k for k in _specs() if k.name in REFERENCE_ONLY)
    emitted = emit_group(KernelGroup("table_reference", "reference-only table kernels", kernels))
    return load_module("wg_table_reference", emitted.files["wg_table_reference.py"])


def _specs() -> tuple[Kernel, ...]:
    """Every table kernel spec, shipped or :data:`REFERENCE_ONLY`."""
    args, inp = _inputs()
    f = tb.derive_downhand(inp)
    sig = inp.sigma
    downhand = Kernel(
        name="table_downhand",
        doc="down-hand joints of a two-joint table, both branches (sigma = +1, -1), "
        "and the singularity/reach flags",
        derivations=_DERIVATIONS,
        equations=_EQS,
        inputs=args,
        outputs=(
            Output("qa", (2,), _branches(f.qa, sig), doc="joint a (rad) per branch"),
            Output("qb", (2,), _branches(f.qb, sig), doc="joint b (rad) per branch"),
            Output("psi", (2,), _branches(f.psi, sig), doc="rotation of sur about world z (rad)"),
            Output("abd", (3,), (f.A, f.B, f.D), doc="A, B, D of A cos q_b + B sin q_b + D = 0"),
            Output("ab2", (), (f.ab2,), doc="A^2 + B^2; 0: normal along the q_b axis (q_b free)"),
            Output("disc", (), (f.disc,), doc="D^2 - A^2 - B^2; > 0: normal cannot be vertical"),
            Output(
                "axis_a_norm2",
                (2,),
                _branches(f.axis_a_norm2, sig),
                doc="v_x^2 + v_y^2 per branch; 0: the q_a axis carries the normal (q_a free)",
            ),
        ),
    )
    trig = [_branches(x, sig) for x in (f.cos_qa, f.sin_qa, f.cos_qb, f.sin_qb)]
    cs = tuple(t[k] for k in range(2) for t in trig)  # (2, 4): branch, then cos/sin
    branches = Kernel(
        name="table_branches",
        doc="what the run-time continuity rule reads of the down-hand solution (the reference "
        "kernel table_downhand, judged in derive, not shipped): both branches of "
        "the joints, A, B, D and v_x^2 + v_y^2 (no psi, no reach flags), and the cosines "
        "and sines of the joints for table_pose",
        derivations=_DERIVATIONS,
        equations=_EQS,
        inputs=args,
        outputs=(
            *(o for o in downhand.outputs if o.name in ("qa", "qb", "abd", "axis_a_norm2")),
            Output(
                "cs", (2, 4), cs,
                doc="per branch (cos q_a, sin q_a, cos q_b, sin q_b), algebraic (no library "
                "call); NaN where the angle is free",
            ),
        ),
    )  # fmt: skip
    qb_arg = Arg("qb", doc="joint b (rad), e.g. kept from the previous sample")
    qb_sub = {f.qb_sym: qb_arg.symbols()[0]}
    free_qb = Kernel(
        name="table_free_qb",
        doc="joint a and psi for a given joint b (the free angle kept by continuity), "
        "with the eq. 15 residual of that q_b",
        derivations=_DERIVATIONS,
        equations=_EQS,
        inputs=(*args, qb_arg),
        outputs=(
            Output("qa", (), (f.qa_of_qb.xreplace(qb_sub),), doc="joint a (rad)"),
            Output("psi", (), (f.psi_of_qb.xreplace(qb_sub),), doc="psi (rad)"),
            Output(
                "axis_a_norm2",
                (),
                (f.axis_a_norm2_of_qb.xreplace(qb_sub),),
                doc="v_x^2 + v_y^2; 0: q_a free",
            ),
            Output(
                "residual",
                (),
                (f.residual_of_qb.xreplace(qb_sub),),
                doc="A cos q_b + B sin q_b + D; 0: q_b makes the normal vertical",
            ),
        ),
    )
    qa_arg = Arg("qa", doc="joint a (rad)")
    q_sub = {**qb_sub, f.qa_sym: qa_arg.symbols()[0]}
    psi = Kernel(
        name="table_psi",
        doc="psi = atan2(R_F[1, 0], R_F[0, 0]) for given joints a and b",
        derivations=(tb.solve_psi,),
        equations="eq. 14",
        inputs=(*args, qa_arg, qb_arg),
        outputs=(Output("psi", (), (f.psi_of_q.xreplace(q_sub),), doc="psi (rad)"),),
    )
    return (downhand, branches, free_qb, psi, _pose_kernel())


_RIGID = "rigid transform, row-major 4x4, mm (the last row is taken as 0 0 0 1, not read)"


def _pose_kernel() -> Kernel:
    """``table_pose``: the forward chain of
    :func:`~weldgen_derive.derivations.table.derive_pose` in one pass."""
    docs = {
        "O_T0": "O_T_Torg T0: the table base in the world with the constant DH factor before "
        "joint a (derive/derivations/table.py:table_transforms)",
        "T1": "constant DH factor between joints a and b",
        "T2_Part": "T2 Tbl_T_Part: the constant DH factor after joint b, then the part frame "
        "in the table-top frame Tbl",
        "sur_T_flange": "sur_T_tool tool_T_flange: the torch tip in the sur frame, "
        "Sph(beta1, beta2, r_stk), then the flange in the tool frame (the inverse of the "
        "robot's tool)",
    }
    shared = tuple(
        Arg(name, (4, 4), batched=False, doc=f"{doc}; {_RIGID}") for name, doc in docs.items()
    )
    per_sample = (
        Arg("cs", (4,), doc="(cos q_a, sin q_a, cos q_b, sin q_b) of the joints a and b "
            "(offsets excluded), e.g. table_branches' cs of the chosen branch"),
        Arg("Part_R_sur", (3, 3), doc=_SUR_DOC),
        Arg("p", (3,), doc="weld point in the part frame, mm"),
    )  # fmt: skip
    top = [sp.ImmutableMatrix(a.matrix()[:3, :]) for a in shared]
    cs, R, p = per_sample
    f = tb.derive_pose(
        tb.PoseInputs(*top, sp.ImmutableMatrix(cs.matrix()), sp.ImmutableMatrix(R.matrix()),
                      sp.ImmutableMatrix(p.matrix()))
    )  # fmt: skip

    def out(name: str, M: sp.Matrix, doc: str) -> Output:
        return Output(name, M.shape if M.shape[1] > 1 else (M.shape[0],), tuple(M), doc=doc)

    return Kernel(
        name="table_pose",
        doc="part frame, world weld point, psi, down-hand error, flange pose and the eq. 14 "
        "check for given cosines and sines of the table joints, in one pass",
        derivations=(tb.derive_pose, tb.table_transforms),
        equations="eqs. 14-15",
        inputs=(*shared, *per_sample),
        bindings=f.bindings,
        outputs=(
            out("O_T_part", f.O_T_part, "part frame in the world, O_T0 Rz(qa) T1 Rz(qb) T2_Part, "
                "mm"),
            out("world_point", f.world_point, "weld point in the world O, mm"),
            Output("psi", (), (f.psi,), doc="atan2(R_F[1, 0], R_F[0, 0]) of the world sur "
                   "frame R_F = O_R_part Part_R_sur (eq. 14), rad"),
            Output(
                "downhand_error", (), (f.downhand_error,),
                doc="angle between the world normal R_F e_z and world +z, rad",
            ),
            out("O_T_flange", f.O_T_flange, "flange in the world, [R_F, world_point] "
                "sur_T_flange, mm"),
            Output(
                "rz_error", (), (f.rz_error,),
                doc="Frobenius norm of R_F - Rz(psi) (0 when down-hand, eq. 14)",
            ),
        ),
    )  # fmt: skip


# ------------------------------------------------------------------------- check


def _rz(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _case_inputs(cases: list, consts: list) -> list[np.ndarray]:
    """Kernel inputs for a list of cases: the shared matrices are per case here, so the
    kernels are called once per case with a batch of one sample."""
    return [
        [c.O_R_Torg, k.C0, k.C1, k.C2, c.Tbl_R_Part, c.Part_R_sur]
        for c, k in zip(cases, consts, strict=True)
    ]


def _R_F(c, q: np.ndarray) -> np.ndarray:
    """``O_R_Torg Torg_R_Tbl(q) Tbl_R_Part Part_R_sur`` from the numeric DH product."""
    return c.O_R_Torg @ dh_frames_numeric(c.dh, q)[-1][:3, :3] @ c.Tbl_R_Part @ c.Part_R_sur


def _align_to_up(v: np.ndarray, yaw: float) -> np.ndarray:
    """A rotation taking the unit vector ``v`` to ``+e_z``, then turning by ``yaw`` about z."""
    k = np.cross(v, [0.0, 0.0, 1.0])
    s, c = np.linalg.norm(k), v[2]
    if s < 1e-12:
        R = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        k = k / s
        K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        R = np.eye(3) + s * K + (1 - c) * K @ K
    return _rz(yaw) @ R


def _singular_case(c, rng: np.random.Generator):
    """The same table and mounting with the normal along the ``q_b`` axis, and a base
    rotation that makes that axis vertical at the generating joints (so the normal is
    reachable and ``q_b`` is free)."""
    free = [i for i, v in enumerate(c.q_fixed) if v is None]
    frames = dh_frames_numeric(c.dh, c.q_true)
    axis_b = frames[free[1]][:3, 2]  # in Torg; independent of q_b
    O_R_Torg = _align_to_up(axis_b, rng.uniform(-np.pi, np.pi))
    a_part = c.Tbl_R_Part.T @ frames[-1][:3, :3].T @ axis_b
    n = np.cross(a_part, rng.normal(size=3))
    n /= np.linalg.norm(n)
    return tb._Case(
        c.dh, c.q_fixed, O_R_Torg, c.Tbl_R_Part,
        np.column_stack([n, np.cross(a_part, n), a_part]), c.q_true,
    )  # fmt: skip


def _flags_reference(c) -> tuple[float, float, float]:
    """``(A^2 + B^2, D^2 - A^2 - B^2, 1 - (up . axis_a)^2)`` from angles between axes.

    With ``c_ab = cos(axis_a, axis_b)``, ``c_mb = cos(normal, axis_b)`` and
    ``c_ua = cos(up, axis_a)`` (all constant over the joint space):
    ``A^2 + B^2 = (1 - c_ab^2)(1 - c_mb^2)``, ``D = c_ab c_mb - c_ua`` (the spherical
    triangle up - axis_a - axis_b - normal); at a solution ``v_x^2 + v_y^2 = 1 - c_ua^2``.
    """
    free = [i for i, v in enumerate(c.q_fixed) if v is None]
    frames = dh_frames_numeric(c.dh, c.q_true)
    R_tbl = frames[-1][:3, :3]
    axis_a, axis_b = (c.O_R_Torg @ frames[i][:3, 2] for i in free)
    normal = c.O_R_Torg @ R_tbl @ c.Tbl_R_Part @ c.Part_R_sur[:, 2]
    c_ab, c_mb, c_ua = axis_a @ axis_b, normal @ axis_b, axis_a[2]
    ab2 = (1 - c_ab**2) * (1 - c_mb**2)
    return ab2, (c_ab * c_mb - c_ua) ** 2 - ab2, 1 - c_ua**2


def check(mod: types.ModuleType) -> dict[str, float]:
    """Both branches down-hand (numeric DH product); the generating joints among them;
    flags from axis angles; ``table_branches`` equal to ``table_downhand``, its ``cs``
    the cos and sin of its angles; free-angle kernels through the singularity;
    ``table_psi``; ``table_pose`` against the DH product and at table_branches' ``cs`` of
    the down-hand joints (``pose_*``).

    Residuals are max-abs over ``N_SAMPLES`` seeded random cases (rad, mm or unitless).
    """
    rng = np.random.default_rng(SEED)
    rng_pose = np.random.default_rng(SEED + 1)  # own stream: the others stay as they were
    cases = [tb._random_case(rng) for _ in range(N_SAMPLES)]
    consts = [tb.table_constants(c.dh, c.q_fixed) for c in cases]
    inputs = _case_inputs(cases, consts)
    res = dict.fromkeys(
        ("downhand", "R_F_is_Rz_psi", "generating_joints", "ab2", "disc", "axis_a_norm2",
         "free_qb_matches_branch", "free_qb_residual", "free_qb_singular_downhand", "psi",
         "branches_vs_downhand", "branches_cos_sin", "pose_at_downhand"),
        0.0,
    )  # fmt: skip
    ref = reference_kernels()
    for c, args in zip(cases, inputs, strict=True):
        qa, qb, psi, abd, ab2, disc, axis = ref.table_downhand(*args)
        *lean, cs = mod.table_branches(*args)
        res["branches_vs_downhand"] = max(
            res["branches_vs_downhand"],
            *(float(np.abs(x - y).max()) for x, y in zip(lean, (qa, qb, abd, axis), strict=True)),
        )
        # the algebraic cos and sin are those of the branch's angles
        res["branches_cos_sin"] = max(
            res["branches_cos_sin"], float(np.abs(cs - _trig(qa, qb)).max())
        )
        truth = np.array([c.q_true[i] for i, v in enumerate(c.q_fixed) if v is None])
        dist = []
        for k in range(2):
            q = tb.full_joint_vector(c.q_fixed, qa[k], qb[k])
            R_F = _R_F(c, q)
            res["downhand"] = max(res["downhand"], float(np.abs(R_F[:, 2] - [0, 0, 1]).max()))
            res["R_F_is_Rz_psi"] = max(res["R_F_is_Rz_psi"], float(np.abs(R_F - _rz(psi[k])).max()))
            dist.append(float(np.abs(wrap_angle(np.array([qa[k], qb[k]]) - truth)).max()))
            # the free-angle kernel at the branch's own q_b reproduces the branch
            fqa, fpsi, faxis, fres = mod.table_free_qb(*args, qb[k])
            diff = wrap_angle(np.array([fqa - qa[k], fpsi - psi[k]]))
            res["free_qb_matches_branch"] = max(
                res["free_qb_matches_branch"], float(np.abs(diff).max()), abs(faxis - axis[k])
            )
        res["generating_joints"] = max(res["generating_joints"], min(dist))
        ab2_ref, disc_ref, axis_ref = _flags_reference(c)
        res["ab2"] = max(res["ab2"], abs(ab2 - ab2_ref))
        res["disc"] = max(res["disc"], abs(disc - disc_ref), abs(abd[0] ** 2 + abd[1] ** 2 - ab2))
        res["axis_a_norm2"] = max(res["axis_a_norm2"], float(np.abs(axis - axis_ref).max()))
        # residual of an arbitrary q_b: the normal's and world up's components along axis_a
        qb_any = rng.uniform(-np.pi, np.pi)
        *_, fres = mod.table_free_qb(*args, qb_any)
        free = [i for i, v in enumerate(c.q_fixed) if v is None]
        q = tb.full_joint_vector(c.q_fixed, 0.0, qb_any)
        frames = dh_frames_numeric(c.dh, q)
        axis_a = c.O_R_Torg @ frames[free[0]][:3, 2]
        normal = c.O_R_Torg @ frames[-1][:3, :3] @ c.Tbl_R_Part @ c.Part_R_sur[:, 2]
        res["free_qb_residual"] = max(
            res["free_qb_residual"], abs(fres - (axis_a @ normal - axis_a[2]))
        )
        # psi of arbitrary joints
        qa_any = rng.uniform(-np.pi, np.pi)
        (p,) = ref.table_psi(*args, qa_any, qb_any)
        R_F = _R_F(c, tb.full_joint_vector(c.q_fixed, qa_any, qb_any))
        res["psi"] = max(res["psi"], abs(float(wrap_angle(p - np.arctan2(R_F[1, 0], R_F[0, 0])))))
        # through the singularity: any kept q_b with qa from table_free_qb is down-hand
        s = _singular_case(c, rng)
        s_args = [s.O_R_Torg, *args[1:5], s.Part_R_sur]
        s_ab2 = ref.table_downhand(*s_args)[4]
        fqa, fpsi, _faxis, fres = mod.table_free_qb(*s_args, qb_any)
        R_F = _R_F(s, tb.full_joint_vector(s.q_fixed, fqa, qb_any))
        res["free_qb_singular_downhand"] = max(
            res["free_qb_singular_downhand"],
            float(np.abs(R_F[:, 2] - [0, 0, 1]).max()),
            float(np.abs(R_F - _rz(fpsi)).max()),
            abs(float(fres)),
            float(s_ab2),
        )
        # table_pose at both down-hand branches: down-hand, R_F = Rz(psi), table_downhand's psi
        res["pose_at_downhand"] = max(
            res["pose_at_downhand"], _pose_at_downhand(mod, c, cs, psi, rng_pose)
        )
    res.update(_check_pose(mod, rng_pose))
    return res


# ------------------------------------------------------------- check of table_pose


def _rigid(rng: np.random.Generator, R: np.ndarray | None = None) -> np.ndarray:
    """A random rigid transform (4x4, translation within 1500 mm), rotation ``R`` if given."""
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng) if R is None else R
    T[:3, 3] = rng.uniform(-1500, 1500, 3)
    return T


def _pose_case(rng: np.random.Generator) -> dict:
    """A random table of 2-4 DH rows (two free joints, the others fixed, offsets, link
    lengths and offsets up to 500 mm), base, mounting, torch and tool."""
    k = int(rng.integers(2, 5))
    free = sorted(int(i) for i in rng.choice(k, 2, replace=False))
    dh = [(float(rng.uniform(-np.pi, np.pi)), *(float(v) for v in rng.uniform(-500, 500, 2)),
           float(rng.uniform(-np.pi, np.pi))) for _ in range(k)]  # fmt: skip
    q_fixed = [None if i in free else float(rng.uniform(-np.pi, np.pi)) for i in range(k)]
    return {"dh": dh, "q_fixed": q_fixed, "O_T_Torg": _rigid(rng), "Tbl_T_Part": _rigid(rng),
            "sur_T_tool": _rigid(rng), "tool": _rigid(rng)}  # fmt: skip


def _pose_inputs(case: dict) -> list[np.ndarray]:
    """The shared inputs of table_pose: the constant products folded here as at run time."""
    t = tb.table_transforms(case["dh"], case["q_fixed"])
    return [case["O_T_Torg"] @ t.T0, t.T1, t.T2 @ case["Tbl_T_Part"],
            case["sur_T_tool"] @ np.linalg.inv(case["tool"])]  # fmt: skip


def _trig(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """table_pose's ``cs`` input ``(cos q_a, sin q_a, cos q_b, sin q_b)``, shape (..., 4)."""
    return np.stack([np.cos(qa), np.sin(qa), np.cos(qb), np.sin(qb)], axis=-1)


def _pose_reference(case: dict, qa: float, qb: float, R_sur: np.ndarray, p: np.ndarray) -> dict:
    """Every table_pose output from the textbook 4x4 DH links and full 4x4 products."""
    q = tb.full_joint_vector(case["q_fixed"], qa, qb)
    O_T_Tbl = case["O_T_Torg"] @ dh_frames_numeric(case["dh"], q)[-1]
    O_T_part = O_T_Tbl @ case["Tbl_T_Part"]
    O_T_sur = np.eye(4)
    O_T_sur[:3, :3] = O_T_part[:3, :3] @ R_sur
    O_T_sur[:3, 3] = (O_T_part @ np.append(p, 1.0))[:3]
    O_T_tool = O_T_sur @ case["sur_T_tool"]
    R = O_T_sur[:3, :3]
    psi = float(np.arctan2(R[1, 0], R[0, 0]))
    n = R[:, 2]
    return {
        "O_T_part": O_T_part, "world_point": O_T_sur[:3, 3], "psi": psi,
        "downhand_error": float(np.arccos(np.clip(n[2], -1.0, 1.0))),
        "O_T_flange": O_T_tool @ np.linalg.inv(case["tool"]),
        "rz_error": float(np.linalg.norm(R - _rz(psi))),  # Frobenius
    }  # fmt: skip


_POSE_OUTPUTS = ("O_T_part", "world_point", "psi", "downhand_error", "O_T_flange", "rz_error")


def _check_pose(mod: types.ModuleType, rng: np.random.Generator) -> dict[str, float]:
    """``table_pose`` at random joints (up to two turns either way), sur frames and weld
    points of random tables against :func:`_pose_reference`: max-abs per output (mm for
    the translations and the weld point, unitless for rotations, rad for the angles;
    ``psi`` wrapped, ``downhand_error`` from ``arccos`` away from its ends)."""
    worst = {f"pose_{name}": 0.0 for name in _POSE_OUTPUTS}
    n = 8
    for _ in range(N_SAMPLES):
        case = _pose_case(rng)
        qa, qb = rng.uniform(-4 * np.pi, 4 * np.pi, (2, n))
        R_sur = np.array([random_rotation(rng) for _ in range(n)])
        p = rng.uniform(-500, 500, (n, 3))
        got = dict(zip(_POSE_OUTPUTS, mod.table_pose(*_pose_inputs(case), _trig(qa, qb), R_sur, p),
                       strict=True))  # fmt: skip
        for i in range(n):
            ref = _pose_reference(case, qa[i], qb[i], R_sur[i], p[i])
            for name in _POSE_OUTPUTS:
                d = np.abs(np.asarray(got[name][i]) - ref[name])
                if name == "psi":
                    d = np.abs(wrap_angle(d))
                if name == "downhand_error" and min(ref[name], np.pi - ref[name]) < 1e-4:
                    continue  # arccos is ill-conditioned there; the kernel's atan2 is not
                worst[f"pose_{name}"] = max(worst[f"pose_{name}"], float(d.max()))
    return worst


def _pose_at_downhand(mod, c, cs: np.ndarray, psi: np.ndarray, rng) -> float:
    """table_pose at table_branches' cos and sin of the down-hand joints of case ``c`` (both
    branches; random translations and torch): down-hand error, ``rz_error`` and the
    difference to table_downhand's ``psi`` (rad)."""
    dh, q_fixed = c.dh, c.q_fixed
    t = tb.table_transforms(dh, q_fixed)
    base, part = _rigid(rng, c.O_R_Torg), _rigid(rng, c.Tbl_R_Part)
    R_sur = np.broadcast_to(c.Part_R_sur, (2, 3, 3))
    p = rng.uniform(-500, 500, (2, 3))
    out = mod.table_pose(base @ t.T0, t.T1, t.T2 @ part, _rigid(rng), cs, R_sur, p)
    psi_p, down, rz = out[2], out[3], out[5]
    return float(max(np.abs(down).max(), np.abs(rz).max(), np.abs(wrap_angle(psi_p - psi)).max()))
