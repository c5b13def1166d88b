"""The OPW IK (derive/derivations/opw.py) judged by the test's own kinematics.

Forward kinematics here is a plain NumPy product of DH links written in this file; it
never calls the derivation's chain. The catalogue arms' data (DH rows, signs, OPW
parameters, reference FK poses) are tests/support/arm_catalogue.toml, transcribed from
../shared/arms/catalogue.md.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from weldgen_derive.derivations import opw

from tests.support.arm_catalogue import ARMS
from tests.support.arm_catalogue import VARIANTS as CATALOGUE_VARIANTS
from weldgen.geometry.opw_class import opw_from_dh

H, PI = np.pi / 2, np.pi
EPS_LEN, EPS_ANG = 1e-9, 1e-12


# ----------------------------------------------------------------- test-side kinematics


def dh_link(theta: np.ndarray, alpha: float, a: float, d: float) -> np.ndarray:
    """``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` as a product of elementary matrices, (..., 4, 4)."""
    theta = np.asarray(theta, dtype=float)
    Rz = np.zeros((*theta.shape, 4, 4))
    Rz[..., 0, 0], Rz[..., 0, 1] = np.cos(theta), -np.sin(theta)
    Rz[..., 1, 0], Rz[..., 1, 1] = np.sin(theta), np.cos(theta)
    Rz[..., 2, 2] = Rz[..., 3, 3] = 1.0
    Tz, Tx, Rx = np.eye(4), np.eye(4), np.eye(4)
    Tz[2, 3], Tx[0, 3] = d, a
    Rx[1:3, 1:3] = [[np.cos(alpha), -np.sin(alpha)], [np.sin(alpha), np.cos(alpha)]]
    return Rz @ Tz @ Tx @ Rx


def fk(rows: np.ndarray, signs: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The flange pose of the DH chain at robot joint values ``q`` (..., 6)."""
    q = np.asarray(q, dtype=float)
    T = np.broadcast_to(np.eye(4), (*q.shape[:-1], 4, 4))
    for i, (alpha, a, d, off) in enumerate(rows):
        T = T @ dh_link(signs[i] * q[..., i] + off, alpha, a, d)
    return T


def catalogue_rows(p: tuple[float, ...], offsets_deg: tuple[float, ...]) -> np.ndarray:
    """Section 0 of the catalogue: the generic rows, ``theta_off = theta0 - offsets``."""
    a1, a2, b, c1, c2, c3, c4 = p
    theta0 = np.array([0, -H, -H, 0, 0, PI]) - np.radians(offsets_deg)
    return np.array(
        [
            [-H, a1, c1, theta0[0]],
            [0, c2, b, theta0[1]],
            [-H, -a2, 0, theta0[2]],
            [H, 0, c3, theta0[3]],
            [-H, 0, 0, theta0[4]],
            [0, 0, c4, theta0[5]],
        ]
    )


def opw_geometric_fk(p: tuple[float, ...], q: np.ndarray) -> np.ndarray:
    """The OPW convention stated geometrically (not as DH rows), in OPW joint values.

    At ``q = 0`` the arm points up; joints turn about z, y, y, z, y, z of the frames
    before them; ``W = Rz(q1) (a1 + c2 sin q2 + L3 sin(q23 + psi3), b, c1 + c2 cos q2 +
    L3 cos(q23 + psi3))``, flange ``W + c4 R e3``, ``R = Rz(q1) Ry(q23) Rz(q4) Ry(q5) Rz(q6)``.
    """
    a1, a2, b, c1, c2, c3, c4 = p
    k, psi3 = np.hypot(a2, c3), np.arctan2(a2, c3)

    def rz(t: float) -> np.ndarray:
        return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])

    def ry(t: float) -> np.ndarray:
        return np.array([[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]])

    q23 = q[1] + q[2]
    w1 = np.array(
        [
            a1 + c2 * np.sin(q[1]) + k * np.sin(q23 + psi3),
            b,
            c1 + c2 * np.cos(q[1]) + k * np.cos(q23 + psi3),
        ]
    )
    R = rz(q[0]) @ ry(q23) @ rz(q[3]) @ ry(q[4]) @ rz(q[5])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = rz(q[0]) @ w1 + c4 * R[:, 2]
    return T


def quaternion(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix, w >= 0."""
    w = np.sqrt(max(0.0, 1 + np.trace(R))) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return np.array([w, x, y, z])


def wrap(x: np.ndarray) -> np.ndarray:
    return -((-np.asarray(x) + np.pi) % (2 * np.pi) - np.pi)


# --------------------------------------------------------------- the catalogue's arms

#: The catalogue arms and the variants given by OPW parameters only (tests/support).
CATALOGUE, VARIANTS = ARMS, CATALOGUE_VARIANTS


# ------------------------------------------------------------ the lambdified IK


class StagedIK:
    """The eight-branch IK of the derivation, lambdified binding by binding (NumPy)."""

    def __init__(self) -> None:
        sym, ik = opw.derived_opw_ik()
        br = opw.opw_ik_branches(sym, ik)
        self.sym = sym
        known = [*list(sym.T[:3, :]), *sym.params, sym.L3, sym.eps_len, sym.eps_ang]
        known += [sym.q1_free, sym.q4_free]
        self.steps = []
        for s, e in br.bindings:
            self.steps.append(sp.lambdify(known, e, "numpy"))
            known.append(s)
        outs = [list(qb) for qb in br.q] + [list(br.status), list(br.H), list(br.cos_q5)]
        self.out = sp.lambdify(known, outs, "numpy")

    def __call__(
        self, T: np.ndarray, p, q1_free: float = 0.0, q4_free: float = 0.0, eps_len=EPS_LEN
    ):
        """Poses (N, 4, 4) -> OPW joint values (N, 8, 6), status (N, 8), H, cos q5 (N, 8)."""
        n = len(T)
        vals = [T[:, i, j] for i in range(3) for j in range(4)]
        vals += [*p, float(np.hypot(p[1], p[5])), eps_len, EPS_ANG, q1_free, q4_free]
        # numpy.select evaluates every piece: the guarded divisions of the unused ones
        with np.errstate(divide="ignore", invalid="ignore"):
            for f in self.steps:
                vals.append(np.broadcast_to(np.asarray(f(*vals), dtype=float), (n,)))
            o = self.out(*vals)
        q, status, Hm, c5 = o[:8], o[8], o[9], o[10]
        q = np.stack([np.stack([np.broadcast_to(v, (n,)) for v in qb], -1) for qb in q], 1)
        status = np.stack([np.broadcast_to(s, (n,)) for s in status], 1).astype(int)
        Hm = np.stack([np.broadcast_to(h, (n,)) for h in Hm], 1)
        c5 = np.stack([np.broadcast_to(c, (n,)) for c in c5], 1)
        return q, status, Hm, c5


@pytest.fixture(scope="module")
def solver() -> StagedIK:
    return StagedIK()


def opw_params(P) -> tuple[float, ...]:
    return (P.a1, P.a2, P.b, P.c1, P.c2, P.c3, P.c4)


def solve_robot(solver: StagedIK, rows, signs, T, eps_len=EPS_LEN):
    """The class check, then the IK, mapped to the robot's joint values."""
    P = opw_from_dh(rows, signs)
    q_opw, status, Hm, c5 = solver(T, opw_params(P), -P.offsets[0], -P.offsets[3], eps_len)
    return P, wrap(P.to_robot(q_opw)), status, Hm, c5


def round_trip(rows, signs, T, q_robot, status) -> tuple[float, float]:
    """Largest position (mm) and rotation error of FK(IK) over the reachable branches."""
    ok = (status & 1) == 0
    Tb = fk(rows, np.asarray(signs), q_robot)
    dp = np.abs(Tb[..., :3, 3] - T[:, None, :3, 3]).max(-1)
    dR = np.abs(Tb[..., :3, :3] - T[:, None, :3, :3]).max((-1, -2))
    return float(dp[ok].max(initial=0.0)), float(dR[ok].max(initial=0.0))


# ------------------------------------------------------------------ the convention


def test_generic_rows_are_the_opw_convention():
    """Section 0's rows (as written by the catalogue) = the OPW convention stated geometrically."""
    rng = np.random.default_rng(11)
    for _ in range(50):
        p = tuple(rng.uniform(-500, 500, 7))
        q = rng.uniform(-np.pi, np.pi, 6)
        T_rows = fk(catalogue_rows(p, (0,) * 6), np.ones(6), q)
        np.testing.assert_allclose(T_rows, opw_geometric_fk(p, q), atol=1e-9)


def test_derivation_rows_equal_the_catalogue_rows():
    sym = opw.OPWSymbols.make()
    p = (150.0, -115.0, 30.0, 445.0, 700.0, 795.0, 85.0)
    values = dict(zip(sym.params, p, strict=True))
    rows = [
        [float(sp.sympify(v).subs(values)) for v in (r.alpha, r.a, r.d, r.offset)]
        for r in opw.opw_rows(sym)
    ]
    np.testing.assert_allclose(rows, catalogue_rows(p, (0,) * 6), atol=1e-12)


# ---------------------------------------------------------------- the catalogue


@pytest.mark.parametrize("name", list(CATALOGUE))
def test_catalogue_reference_poses(name):
    rows, signs, *_, refs = CATALOGUE[name]
    for q, pos, quat in refs:
        T = fk(np.array(rows, float), np.array(signs), q)
        np.testing.assert_allclose(T[:3, 3], pos, atol=1e-3)
        got = quaternion(T[:3, :3])
        assert min(np.abs(got - quat).max(), np.abs(got + np.array(quat)).max()) <= 1e-6


def test_catalogue_round_trips(solver):
    rng = np.random.default_rng(5)
    arms = {n: (v[0], v[1]) for n, v in CATALOGUE.items()}
    arms |= {n: (catalogue_rows(p, o), s) for n, (p, o, s) in VARIANTS.items()}
    for rows, signs in arms.values():
        rows = np.array(rows, float)
        q = rng.uniform(-np.pi, np.pi, (100, 6))
        T = fk(rows, np.array(signs), q)
        _, qr, status, _, _ = solve_robot(solver, rows, signs, T)
        dp, dR = round_trip(rows, signs, T, qr, status)
        assert dp <= 1e-9 and dR <= 1e-12
        assert (np.abs(wrap(qr - q[:, None, :])).max(-1).min(-1) <= 1e-7).all()


# ------------------------------------------------------------- random arms of the class


def random_class_arm(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Random DH rows of the class, in any of its DH spellings, and random joint signs.

    ``alpha`` in {+-pi/2} or {0, pi} as the class requires; ``a4 = a5 = a6 = d5 = 0``
    (spherical wrist, flange on joint 6's axis); every other length random (shoulder
    offset, lateral offsets ``d2, d3``, elbow offset ``a3``, forearm ``d4`` of either sign,
    flange ``d6``), random theta offsets.
    """
    pm = rng.choice([-1.0, 1.0], 6)
    alpha = [pm[0] * H, (PI if pm[1] < 0 else 0.0), pm[2] * H, pm[3] * H, pm[4] * H,
             (PI if pm[5] < 0 else 0.0)]  # fmt: skip
    a = [rng.uniform(-300, 300), rng.choice([-1, 1]) * rng.uniform(200, 900),
         rng.uniform(-300, 300), 0.0, 0.0, 0.0]  # fmt: skip
    d = [rng.uniform(-200, 800), rng.uniform(-200, 200), rng.uniform(-200, 200),
         rng.choice([-1, 1]) * rng.uniform(100, 900), 0.0, rng.uniform(-50, 300)]  # fmt: skip
    off = rng.uniform(-np.pi, np.pi, 6)
    return np.column_stack([alpha, a, d, off]), rng.choice([-1, 1], 6)


def test_random_arms_round_trip(solver):
    """200 random arms x 25 random configurations: all branches, the generating one among them."""
    rng = np.random.default_rng(2026)
    worst_p = worst_R = worst_gen = 0.0
    for _ in range(200):
        rows, signs = random_class_arm(rng)
        q = rng.uniform(-np.pi, np.pi, (25, 6))
        T = fk(rows, signs, q)
        _, qr, status, _, _ = solve_robot(solver, rows, signs, T)
        dp, dR = round_trip(rows, signs, T, qr, status)
        worst_p, worst_R = max(worst_p, dp), max(worst_R, dR)
        gen = np.abs(wrap(qr - q[:, None, :])).max(-1)
        gen = np.where((status & 1) == 0, gen, np.inf).min(-1)
        worst_gen = max(worst_gen, float(gen.max()))
    assert worst_p <= 1e-9, worst_p
    assert worst_R <= 1e-12, worst_R
    assert worst_gen <= 1e-6, worst_gen


def test_eight_distinct_branches_at_a_generic_pose(solver):
    rows, signs = CATALOGUE["ABB IRB 2600-12/1.65"][:2]
    rows = np.array(rows, float)
    T = fk(rows, np.array(signs), np.array([[0.3, 0.2, -0.4, 0.5, 0.8, -0.3]]))
    _, qr, status, _, _ = solve_robot(solver, rows, signs, T)
    ok = np.flatnonzero(status[0] == 0)
    assert len(ok) >= 4
    valid = qr[0, ok]
    dist = np.abs(wrap(valid[:, None, :] - valid[None, :, :])).max(-1)
    assert (dist + np.eye(len(ok)) * 9 > 1e-3).all()  # no two branches alike


# ------------------------------------------------------------------ singular poses


def test_wrist_singular_flagged_and_free_angle(solver):
    """q5 = 0 (OPW): bit 4 on the generating shoulder/elbow, robot joint 4 = 0 there,
    joint 6 carrying the sum, and FK(IK) still exact on every branch."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        rows, signs = random_class_arm(rng)
        P = opw_from_dh(rows, signs)
        q_opw = rng.uniform(-np.pi, np.pi, (5, 6))
        q_opw[:, 4] = 0.0
        q = P.to_robot(q_opw)
        T = fk(rows, signs, q)
        _, qr, status, _, c5 = solve_robot(solver, rows, signs, T)
        # the branches of the generating shoulder and elbow: q1..q3 as generated
        same = np.abs(wrap(qr[..., :3] - q[:, None, :3])).max(-1) <= 1e-7
        assert (same.sum(-1) == 2).all()  # the wrist '+' and '-' of one shoulder/elbow
        assert ((status[same] & 4) != 0).all()
        assert np.abs(wrap(qr[..., 3][same])).max() <= 1e-9
        assert np.abs(np.abs(c5[same]) - 1).max() <= 1e-12
        dp, dR = round_trip(rows, signs, T, qr, status)
        assert dp <= 1e-9 and dR <= 1e-9


def _pose_with_wrist_centre(P, W: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    R = q * np.sign(np.diag(r))
    R = R if np.linalg.det(R) > 0 else -R
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = W + P.c4 * R[:, 2]
    return T


def test_shoulder_singular_flagged_and_free_angle(solver):
    """Wrist centre on joint 1's axis (b = 0): bit 2, robot joint 1 = 0 on '+', pi on '-'."""
    rows, signs = CATALOGUE["KUKA KR 16-2"][:2]
    rows = np.array(rows, float)
    P = opw_from_dh(rows, signs)
    rng = np.random.default_rng(8)
    T = np.stack([_pose_with_wrist_centre(P, np.array([0, 0, z]), rng) for z in (900, 1300)])
    _, qr, status, _, _ = solve_robot(solver, rows, signs, T)
    ok = (status & 1) == 0
    assert ok.any() and ((status & 2) != 0).all()
    q1 = qr[..., 0]
    assert np.abs(wrap(q1[:, :4][ok[:, :4]])).max() <= 1e-12
    assert np.abs(np.abs(wrap(q1[:, 4:][ok[:, 4:]])) - np.pi).max() <= 1e-12
    dp, dR = round_trip(rows, signs, T, qr, status)
    assert dp <= 1e-9 and dR <= 1e-12


def test_shoulder_singular_with_lateral_offset(solver):
    """With b != 0 the shoulder branches meet at rho = |b|: bit 2 set, FK(IK) exact."""
    p = (100.0, -50.0, 120.0, 500.0, 700.0, 650.0, 90.0)
    rows = catalogue_rows(p, (0,) * 6)
    P = opw_from_dh(rows, np.ones(6))
    rng = np.random.default_rng(9)
    rho = 120.0 + 1e-9
    W = np.array([rho * np.cos(0.7), rho * np.sin(0.7), 900.0])
    T = _pose_with_wrist_centre(P, W, rng)[None]
    _, qr, status, _, _ = solve_robot(solver, rows, np.ones(6), T, eps_len=1e-3)
    assert ((status & 1) == 0).any()
    assert ((status & 2) != 0).all()
    dp, _ = round_trip(rows, np.ones(6), T, qr, status)
    assert dp <= 1e-6  # the two shoulder branches coincide: X = 0 up to rounding


def test_out_of_reach_and_folded(solver):
    rows, signs = CATALOGUE["FANUC M-10iA (ARC Mate 100iC)"][:2]
    rows = np.array(rows, float)
    P = opw_from_dh(rows, signs)
    rng = np.random.default_rng(10)
    far = _pose_with_wrist_centre(P, np.array([5000.0, 0, 0]), rng)[None]
    _, _, status, _, _ = solve_robot(solver, rows, signs, far)
    assert ((status & 1) != 0).all()
    # An arm with c2 = L3 folded onto itself: the wrist centre on joint 2's axis.
    p = (150.0, 0.0, 0.0, 450.0, 640.0, 640.0, 100.0)
    rows2 = catalogue_rows(p, (0,) * 6)
    P2 = opw_from_dh(rows2, np.ones(6))
    T = fk(rows2, np.ones(6), np.array([[0.3, 0.4, np.pi, 0.2, 0.6, 0.1]]))
    _, _, status, Hm, _ = solve_robot(solver, rows2, np.ones(6), T)
    assert abs(P2.L3 - P2.L2) <= 1e-9
    assert ((status & 8) != 0).any() and np.nanmin(Hm) <= 1e-6


# ------------------------------------------------------------------- measures


def test_measures_are_the_distances(solver):
    """H: wrist centre to joint 2's axis, rho: to joint 1's axis, at the generating branch."""
    rng = np.random.default_rng(12)
    for _ in range(30):
        rows, signs = random_class_arm(rng)
        q = rng.uniform(-np.pi, np.pi, (1, 6))
        T = fk(rows, signs, q)
        P, qr, _, Hm, c5 = solve_robot(solver, rows, signs, T)
        b = int(np.argmin(np.abs(wrap(qr[0] - q[0])).max(-1)))
        # the test's own frames at the generating configuration
        frames, Tk = [np.eye(4)], np.eye(4)
        for i, (alpha, a, d, off) in enumerate(rows):
            Tk = Tk @ dh_link(signs[i] * q[0, i] + off, alpha, a, d)
            frames.append(Tk)
        W = frames[4][:3, 3]  # on joints 4, 5, 6: the wrist centre

        dist = [float(np.linalg.norm(np.cross(W - F[:3, 3], F[:3, 2]))) for F in frames[:3]]
        assert abs(Hm[0, b] - dist[1]) <= 1e-9
        assert abs(P.L3 - dist[2]) <= 1e-9
        z4, z6 = frames[3][:3, 2], frames[5][:3, 2]
        assert abs(abs(c5[0, b]) - abs(z4 @ z6)) <= 1e-9


def test_measures_derived_on_the_chain():
    """opw_measures asserts H, rho, L3 as distances on the chain; its check is not vacuous."""
    sym, ik = opw.derived_opw_ik()
    m = opw.opw_measures(sym, ik)
    assert set(m) == {"H", "rho", "cos_q5", "L2", "L3", "C"}
    q1 = sym.q[0]
    with pytest.raises(AssertionError):
        opw._require_trig(sp.sin(q1) ** 2 + sp.cos(q1) ** 2 - 1 + sym.a1, (q1,), "false")
    opw._require_trig(sp.sin(q1) ** 4 - sp.cos(q1) ** 4 - 2 * sp.sin(q1) ** 2 + 1, (q1,), "true")
