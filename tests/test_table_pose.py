"""The table's forward chain (kernel ``table_pose``, weldgen.table.table_pose) and the
branch scan (weldgen.table._choose_branches), judged with the tests' own code.

The reference kinematics is tests/dh_reference.py (textbook DH links as products of
elementary matrices, plain 4x4 products); the branch scan is compared bit for bit with a
sample-by-sample loop of the continuity rule written here.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from dh_reference import chain, wrap
from hypothesis import given, settings
from hypothesis import strategies as st

from weldgen import table as tb
from weldgen.cell import Table
from weldgen.kernels import library

TURN = 2 * np.pi


# ------------------------------------------------------------------------ fixtures


def _rotation(rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    shape = (3, 3) if n is None else (n, 3, 3)
    q, r = np.linalg.qr(rng.normal(size=shape))
    q = q * np.sign(np.diagonal(r, axis1=-2, axis2=-1))[..., None, :]
    return np.where(np.linalg.det(q)[..., None, None] > 0, q, -q)


def _rigid(rng: np.random.Generator) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = _rotation(rng), rng.uniform(-1500, 1500, 3)
    return T


def _table(rng: np.random.Generator, k: int | None = None) -> Table:
    """A random table of 2-4 DH rows: two free joints, the others fixed at random values."""
    k = int(rng.integers(2, 5)) if k is None else k
    free = rng.choice(k, 2, replace=False)
    dh = np.column_stack([rng.uniform(-np.pi, np.pi, k), rng.uniform(-500, 500, (k, 2)),
                          rng.uniform(-np.pi, np.pi, k)])  # fmt: skip
    fixed = {j + 1: float(rng.uniform(-np.pi, np.pi)) for j in range(k) if j not in free}
    return Table(base=_rigid(rng), dh=dh, fixed=fixed, part=_rigid(rng))


def _joints(table: Table, qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Every joint (N, K): the fixed values and ``qa``, ``qb`` in the two free slots."""
    q = np.empty((len(qa), table.n_joints))
    free = [j - 1 for j in table.free_joints]
    for j, v in table.fixed.items():
        q[:, j - 1] = v
    q[:, free[0]], q[:, free[1]] = qa, qb
    return q


def _rz4(x: np.ndarray) -> np.ndarray:
    """Rotations about z by ``x`` (N,), as (N, 4, 4)."""
    R = np.broadcast_to(np.eye(4), (len(x), 4, 4)).copy()
    R[:, 0, 0], R[:, 1, 1] = np.cos(x), np.cos(x)
    R[:, 1, 0], R[:, 0, 1] = np.sin(x), -np.sin(x)
    return R


def _reference(table, q, R_sur, p, sur_T_tool, tool):
    """Every table_pose output from dh_reference's chain and plain 4x4 products."""
    O_T_Tbl = table.base @ chain(q, table.dh)
    O_T_part = O_T_Tbl @ table.part
    O_T_sur = np.broadcast_to(np.eye(4), O_T_part.shape).copy()
    O_T_sur[:, :3, :3] = O_T_part[:, :3, :3] @ R_sur
    O_T_sur[:, :3, 3] = np.einsum("nij,nj->ni", O_T_part[:, :3, :3], p) + O_T_part[:, :3, 3]
    R = O_T_sur[:, :3, :3]
    psi = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    c, s = np.cos(psi), np.sin(psi)
    Rz = np.zeros_like(R)
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
    n = R[:, :, 2]
    O_T_tool = O_T_sur @ sur_T_tool
    return {
        "O_T_Tbl": O_T_Tbl, "O_T_part": O_T_part, "world_point": O_T_sur[:, :3, 3],
        "O_R_sur": R, "psi": psi,
        "downhand_error": np.arctan2(np.linalg.norm(np.cross(n, [0, 0, 1]), axis=-1), n[:, 2]),
        "O_T_tool": O_T_tool, "O_T_flange": O_T_tool @ np.linalg.inv(tool),
        "rz_error": np.linalg.norm(R - Rz, axis=(1, 2)),
    }  # fmt: skip


# ------------------------------------------------------------------ the forward chain


def test_transforms_factor_the_whole_chain():
    """prod_i A_i(q) = T0 Rz(q_a) T1 Rz(q_b) T2 at random joints of random tables."""
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(200):
        table = _table(rng)
        t = tb.table_transforms(table)
        qa, qb = rng.uniform(-3 * TURN, 3 * TURN, (2, 20))
        q = _joints(table, qa, qb)

        mine = t.T0 @ _rz4(qa) @ t.T1 @ _rz4(qb) @ t.T2
        worst = max(worst, float(np.abs(mine - chain(q, table.dh)).max()))
        for T in (t.T0, t.T1, t.T2):
            assert np.array_equal(T[3], [0, 0, 0, 1])
            assert np.abs(T[:3, :3].T @ T[:3, :3] - np.eye(3)).max() <= 1e-14
    assert worst <= 1e-9  # mm (link lengths up to 500 mm); rotations far below


@pytest.mark.parametrize("rows", [2, 3, 4])
def test_pose_kernel_against_the_tests_own_dh_chain(kernels, rows):
    """table_pose at random joints (up to three turns), sur frames and weld points of
    random tables, bases, mountings, torches and tools, on both backends."""
    rng = np.random.default_rng(100 + rows)
    worst: dict[str, float] = {}
    for _ in range(40):
        table = _table(rng, rows)
        n = 64
        qa, qb = rng.uniform(-3 * TURN, 3 * TURN, (2, n))
        q = _joints(table, qa, qb)
        R_sur, p = _rotation(rng, n), rng.uniform(-400, 400, (n, 3))
        sur_T_tool, tool = _rigid(rng), _rigid(rng)
        pose = tb.table_pose(table, kernels, q, R_sur, p, sur_T_tool, np.linalg.inv(tool))
        ref = _reference(table, q, R_sur, p, sur_T_tool, tool)
        for name, want in ref.items():
            got = getattr(pose, name)
            assert got.shape == want.shape and not got.flags.writeable, name
            d = np.abs(wrap(got - want)) if name == "psi" else np.abs(got - want)
            worst[name] = max(worst.get(name, 0.0), float(d.max()))
        assert ((pose.psi > -np.pi) & (pose.psi <= np.pi)).all()
        for T in (pose.O_T_Tbl, pose.O_T_part, pose.O_T_tool, pose.O_T_flange):
            assert (T[:, 3] == [0, 0, 0, 1]).all()
    for name in ("O_T_Tbl", "O_T_part", "world_point", "O_T_tool", "O_T_flange"):
        assert worst[name] <= 1e-9, (name, worst[name])  # mm, frames up to ~4000 mm away
    for name in ("O_R_sur", "psi", "downhand_error", "rz_error"):
        assert worst[name] <= 1e-12, (name, worst[name])  # unitless or rad


def test_pose_at_the_downhand_joints_is_downhand_and_rz_psi(kernels):
    """At table_downhand's own joints the world normal is +z (down-hand error ~ 0),
    R_F = Rz(psi), and psi is table_downhand's (eq. 14)."""
    rng = np.random.default_rng(12)
    for _ in range(30):
        table = _table(rng)
        n = 200
        # reachable normals: world up carried back by random joints
        q_true = _joints(table, *rng.uniform(-np.pi, np.pi, (2, n)))
        R_tbl = chain(q_true, table.dh)[:, :3, :3]
        a = np.einsum("ji,nkj,k->ni", table.part[:3, :3], R_tbl, table.base[2, :3])
        o = np.cross(a, rng.normal(size=(n, 3)))
        o /= np.linalg.norm(o, axis=-1, keepdims=True)
        S = np.stack([np.cross(o, a), o, a], axis=-1)
        consts = tb.table_constants(table)
        shared = [table.base[:3, :3], consts.C0, consts.C1, consts.C2, table.part[:3, :3]]
        qa2, qb2, psi2, *_ = kernels.table_downhand(*shared, S)
        for k in (0, 1):
            q = _joints(table, qa2[:, k], qb2[:, k])
            pose = tb.table_pose(table, kernels, q, S, rng.uniform(-300, 300, (n, 3)),
                                 _rigid(rng), _rigid(rng))  # fmt: skip
            assert pose.downhand_error.max() <= 1e-12  # rad
            assert pose.rz_error.max() <= 1e-12
            assert np.abs(wrap(pose.psi - psi2[:, k])).max() <= 1e-12


def test_branches_kernel_is_table_downhand_without_psi(kernels):
    """table_branches gives exactly table_downhand's joints and flags (same expressions)."""
    rng = np.random.default_rng(13)
    table = _table(rng, 3)
    consts = tb.table_constants(table)
    shared = [table.base[:3, :3], consts.C0, consts.C1, consts.C2, table.part[:3, :3]]
    S = _rotation(rng, 3000)
    qa, qb, _psi, abd, _ab2, _disc, axis = kernels.table_downhand(*shared, S)
    for got, want in zip(kernels.table_branches(*shared, S), (qa, qb, abd, axis), strict=True):
        assert np.array_equal(got, want, equal_nan=True)


@settings(max_examples=25, deadline=None)
@given(
    rows=st.integers(2, 4),
    seed=st.integers(0, 2**32 - 1),
    scale=st.sampled_from([1e-3, 1.0, 1e3]),
)
def test_pose_backends_agree(rows, seed, scale):
    """C and NumPy table_pose to round-off, translations of any scale."""
    rng = np.random.default_rng(seed)
    table = _table(rng, rows)
    n = 50
    q = _joints(table, *rng.uniform(-10, 10, (2, n)))
    args = (q, _rotation(rng, n), scale * rng.uniform(-1, 1, (n, 3)), _rigid(rng), _rigid(rng))
    c = tb.table_pose(table, library("c"), *args)
    py = tb.table_pose(table, library("numpy"), *args)
    for f in dataclasses.fields(c):
        a, b = getattr(c, f.name), getattr(py, f.name)
        d = np.abs(wrap(a - b)) if f.name == "psi" else np.abs(a - b)
        assert d.max() <= 1e-9 * max(1.0, scale), f.name


# ---------------------------------------------------------------- the branch scan


AXIS_TOL, FREE_TOL = tb.AXIS_TOL, tb.FREE_TOL


def _wrapped_step(x):
    return x - TURN * np.rint(x / TURN)


def _scan_reference(qa2, qb2, abd, axis2, ref):
    """Step 2 of the continuity rule (weldgen.table's docstring) one sample at a time:
    the branch nearest the previous choice, whole turns added so each step is within
    half a turn; stops before an irregular sample (a branch not finite, q_a free) or one
    where the previous q_b still solves eq. 15 (step 1)."""
    n = qa2.shape[0]
    qa, qb, branch = np.zeros(n), np.zeros(n), np.zeros(n, np.int8)
    k_prev, ta, tb_ = -1, 0.0, 0.0
    for i in range(n):
        regular = np.isfinite(qa2[i]).all() and np.isfinite(qb2[i]).all()
        if not (regular and (axis2[i] > AXIS_TOL).all()):
            return i, qa, qb, branch
        if i == 0:
            c0 = wrap(qa2[0] - ref[0]) ** 2 + wrap(qb2[0] - ref[1]) ** 2
            k = 1 if c0[1] < c0[0] else 0
            ta, tb_ = np.rint((ref[0] - qa2[0, k]) / TURN), np.rint((ref[1] - qb2[0, k]) / TURN)
        else:
            da = [_wrapped_step(qa2[i, j] - qa2[i - 1, k_prev]) for j in (0, 1)]
            db = [_wrapped_step(qb2[i, j] - qb2[i - 1, k_prev]) for j in (0, 1)]
            cost = [da[j] ** 2 + db[j] ** 2 for j in (0, 1)]
            k = 1 if cost[1] < cost[0] else 0
            ta = ta + -np.rint((qa2[i, k] - qa2[i - 1, k_prev]) / TURN)
            tb_ = tb_ + -np.rint((qb2[i, k] - qb2[i - 1, k_prev]) / TURN)
        qa[i], qb[i], branch[i] = qa2[i, k] + TURN * ta, qb2[i, k] + TURN * tb_, k
        ref_b = ref[1] if i == 0 else qb[i - 1]
        A, B, D = abd[i]
        if abs(A * np.cos(ref_b) + B * np.sin(ref_b) + D) <= FREE_TOL:
            return i, qa, qb, branch
        k_prev = k
    return n, qa, qb, branch


def _tracks(rng: np.random.Generator, n: int):
    """Both branches of random, mostly smooth joint tracks: wraps at +-pi (q_a) and
    +-2 pi (q_b), near and equal branches, jumps, a NaN or a free q_a, a kept q_b."""
    step = rng.choice([1e-3, 0.05, 0.5, 2.0])
    t = np.cumsum(rng.normal(0, step, (n, 2, 2)), axis=0) + rng.uniform(-4, 4, (1, 2, 2))
    qa2 = wrap(t[:, 0])
    qb2 = 2 * wrap(t[:, 1] / 2)
    if rng.random() < 0.3:
        qa2[:, 1] = qa2[:, 0] + rng.normal(0, 1e-3, n)
        qb2[:, 1] = qb2[:, 0] + rng.normal(0, 1e-3, n)
    if rng.random() < 0.15:
        qa2[:, 1], qb2[:, 1] = qa2[:, 0], qb2[:, 0]
    abd, axis2 = rng.normal(size=(n, 3)), rng.uniform(0.1, 1.0, (n, 2))
    if rng.random() < 0.3:
        i, j = int(rng.integers(0, n)), int(rng.integers(0, 2))
        if rng.random() < 0.5:
            qa2[i, j] = np.nan
        else:
            axis2[i, j] = 0.0
    return qa2, qb2, abd, axis2


def test_branch_scan_is_the_sample_by_sample_rule_bit_for_bit():
    """weldgen.table._choose_branches (vectorised, in stretches) against the loop: the
    same stop and the same bits in every sample before it, over runs that end early
    (a kept q_b, an irregular sample) or not, across the stretch boundaries."""
    rng = np.random.default_rng(15)
    ends = {"kept": 0, "irregular": 0, "end": 0}
    for _ in range(80):
        n = int(rng.choice([1, 2, 7, 1023, 1024, 1025, 3100, 7200]))
        qa2, qb2, abd, axis2 = _tracks(rng, n)
        ref = (float(rng.uniform(-10, 10)), float(rng.uniform(-10, 10)))
        (
            stop_all,
            *_,
        ) = _scan_reference(qa2, qb2, abd, axis2, ref)
        if stop_all > 1 and rng.random() < 0.5:  # make some sample's eq. 15 hold at the kept q_b
            _, _, qb_ref, _ = _scan_reference(qa2, qb2, abd, axis2, ref)
            j = int(rng.integers(1, stop_all))
            x = qb_ref[j - 1]
            abd[j, 2] = -(abd[j, 0] * np.cos(x) + abd[j, 1] * np.sin(x))
        want_stop, want_qa, want_qb, want_k = _scan_reference(qa2, qb2, abd, axis2, ref)
        at = int(rng.integers(0, 3))
        qa, qb = np.full(at + n, np.nan), np.full(at + n, np.nan)
        branch = np.full(at + n, 9, np.int8)
        stop = tb._choose_branches(qa2, qb2, abd, axis2, ref, at, qa, qb, branch)
        assert stop == want_stop
        done = slice(at, at + stop)
        assert qa[done].tobytes() == want_qa[:stop].tobytes()
        assert qb[done].tobytes() == want_qb[:stop].tobytes()
        assert branch[done].tobytes() == want_k[:stop].tobytes()
        if stop == n:
            ends["end"] += 1
        else:
            regular = np.isfinite(qa2[stop]).all() and (axis2[stop] > AXIS_TOL).all()
            ends["kept" if regular else "irregular"] += 1
    assert min(ends.values()) >= 5, ends


def test_wrapped_joints_are_wrap_angle_bit_for_bit():
    rng = np.random.default_rng(14)
    edges = [np.pi, -np.pi, 0.0, -0.0, TURN, -TURN, 3 * np.pi, np.nextafter(np.pi, 4),
             np.nextafter(-np.pi, -4), 1e-300]  # fmt: skip
    x = np.concatenate([rng.uniform(-40, 40, 20000), edges])
    q = np.column_stack([np.full(len(x), 2.5), x, -x])
    got = tb._wrapped_joints(q, (2.5, None, None))
    want = -((-q + np.pi) % TURN - np.pi)
    assert got.tobytes() == want.tobytes()
    assert (np.abs(got) <= np.pi).all()
    assert math.isclose(got[0, 0], 2.5)
