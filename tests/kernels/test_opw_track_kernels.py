"""The generated OPW track kernels (opw_track_solve, opw_track_eval) on both backends,
judged by the test's own geometry: the OPW chain as DH rows (docs/opw.md), its product
(tests/support/dh_reference.py), joint 2's axis read off the chain's frame 1 and ``H``
as the distance from the wrist centre to that axis."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.arm_catalogue import ARMS, VARIANTS
from tests.support.dh_reference import chain, random_rotation, track_pose

#: opw_track_solve's bits (the kernel doc) and opw_track_eval's.
H_OUT_OF_REACH, RHO_OUT_OF_REACH, AXIS_ALONG_Z, NO_CLOSED_FORM = 1, 2, 4, 16
INSIDE_B_CYLINDER = 1
N = 6  # flange poses per track


def opw_rows(p) -> np.ndarray:
    """The generic OPW chain (alpha, a, d, theta0) of docs/opw.md, in q_opw."""
    a1, a2, b, c1, c2, c3, c4 = p
    h = np.pi / 2
    return np.array(
        [
            [-h, a1, c1, 0.0],
            [0.0, c2, b, -h],
            [-h, -a2, 0.0, -h],
            [h, 0.0, c3, 0.0],
            [-h, 0.0, 0.0, 0.0],
            [0.0, 0.0, c4, np.pi],
        ]
    )


def joint1_plus(W: np.ndarray, b: float) -> np.ndarray:
    """Joint 1's angle putting ``W`` at lateral offset ``b`` in front of joint 1 ('+')."""
    rho = np.hypot(W[..., 0], W[..., 1])
    ratio = b / np.maximum(rho, 1e-300)
    ratio = np.where(np.abs(ratio) <= 1 + 1e-9, np.clip(ratio, -1, 1), np.nan)
    return np.arctan2(W[..., 1], W[..., 0]) - np.arcsin(ratio)


def H_plus(W: np.ndarray, p) -> np.ndarray:
    """Distance from ``W`` (..., 3) to joint 2's axis on the '+' shoulder (NaN: rho < |b|)."""
    q1 = joint1_plus(W, p[2])
    q = np.zeros((*q1.shape, 1))
    q[..., 0] = np.nan_to_num(q1)
    T1 = chain(q, opw_rows(p)[:1])
    v = W - T1[..., :3, 3]
    dist = np.linalg.norm(np.cross(v, T1[..., :3, 2]), axis=-1)
    return np.where(np.isfinite(q1), dist, np.nan)


def X_plus(W: np.ndarray, p) -> np.ndarray:
    q1 = joint1_plus(W, p[2])
    return np.cos(q1) * W[..., 0] + np.sin(q1) * W[..., 1]


def wrist_in_base(R_o, o, u, P_w, a_w, c4, d) -> np.ndarray:
    """Wrist centres in B at track positions ``d`` (N,), by inverting O_T_B(d)."""
    origin = np.eye(4)
    origin[:3, :3], origin[:3, 3] = R_o, o
    T = np.linalg.inv(track_pose(origin, u, d))
    W = P_w - c4 * a_w
    return np.einsum("nij,nj->ni", T[:, :3, :3], W) + T[:, :3, 3]


def arms(rng: np.random.Generator) -> list[np.ndarray]:
    """The catalogue's OPW parameters and random arms (a1 = 0, b = 0, general)."""
    out = [np.array(v[2], float) for v in ARMS.values()]
    out += [np.array(v[0], float) for v in VARIANTS.values()]
    for i in range(12):
        a1 = 0.0 if i % 3 == 0 else rng.uniform(-300, 300)
        b = 0.0 if i % 4 == 0 else rng.uniform(-200, 200)
        a2 = rng.uniform(-250, 250)
        c1, c2, c3 = rng.uniform(300, 800), rng.uniform(300, 1100), rng.uniform(300, 1300)
        out.append(np.array([a1, a2, b, c1, c2, c3, rng.uniform(50, 250)]))
    return out


def track(rng: np.random.Generator, kind: str):
    R_o = random_rotation(rng)
    u = rng.normal(size=3)
    if kind == "horizontal":
        t = rng.uniform(-np.pi, np.pi)
        R_o = np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0, 0, 1.0]])
        u = np.array([*rng.normal(size=2), 0.0])
    elif kind == "vertical":
        u = R_o[:, 2] * rng.choice([-1.0, 1.0])
    return R_o, rng.uniform(-1500, 1500, 3), u / np.linalg.norm(u)


def poses(rng: np.random.Generator, p, R_o, o, u):
    """Flange poses in O whose wrist centres are within the arm's reach at some d."""
    a1, a2, _b, c1, c2, c3, c4 = p
    reach = c2 + np.hypot(a2, c3)
    W_B = np.array([a1, 0.0, c1]) + rng.uniform(0.2, 1.0, (N, 1)) * reach * _unit(
        rng.normal(size=(N, 3))
    )
    a_w = _unit(rng.normal(size=(N, 3)))
    d0 = rng.uniform(-1500, 1500, N)
    return o + d0[:, None] * u + W_B @ R_o.T + c4 * a_w, a_w


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


KINDS = ("horizontal", "vertical", "oblique")


@pytest.fixture(scope="module")
def cases():
    rng = np.random.default_rng(2026)
    out = []
    for p in arms(rng):
        for kind in KINDS:
            R_o, o, u = track(rng, kind)
            P_w, a_w = poses(rng, p, R_o, o, u)
            C = (p[4] + np.hypot(p[1], p[5])) / 2
            out.append((p, kind, R_o, o, u, P_w, a_w, float(C), float(rng.uniform(20, 400))))
    return out


def test_solve_against_sampled_geometry(kernels, cases):
    """H(d_ta) = C, d_tb the least sampled H, rho(d_t1) = delta1, the bits right."""
    counts = {"ta": 0, "tb": 0, "t1": 0, "ncf": 0}
    for p, kind, R_o, o, u, P_w, a_w, C, delta1 in cases:
        out = kernels.opw_track_solve(P_w, a_w, R_o, o, u, p, C, delta1)
        d_tb, d_ta, d_t1, status = out.d_tb, out.d_ta, out.d_t1, out.status
        oblique_general = kind == "oblique" and p[0] != 0
        assert (((status & NO_CLOSED_FORM) != 0) == oblique_general).all(), (p, kind)
        for k in range(N):
            if status[k] & RHO_OUT_OF_REACH == 0 and status[k] & AXIS_ALONG_Z == 0:
                W = wrist_in_base(R_o, o, u, P_w[[k, k]], a_w[[k, k]], p[6], d_t1[k])
                assert np.abs(np.hypot(W[:, 0], W[:, 1]) - delta1).max() <= 1e-6
                counts["t1"] += 1
            if oblique_general:
                counts["ncf"] += 1
                continue
            grid = np.linspace(d_tb[k].mean() - 8000, d_tb[k].mean() + 8000, 16001)
            Wg = wrist_in_base(R_o, o, u, np.repeat(P_w[k : k + 1], len(grid), 0),
                               np.repeat(a_w[k : k + 1], len(grid), 0), p[6], grid)  # fmt: skip
            Hg = H_plus(Wg, p)
            if np.isnan(Hg).all():
                continue  # a vertical track inside the cylinder rho < |b|
            W_tb = wrist_in_base(R_o, o, u, P_w[[k, k]], a_w[[k, k]], p[6], d_tb[k])
            H_tb = H_plus(W_tb, p)
            on_edge = np.hypot(W_tb[:, 0], W_tb[:, 1]) - abs(p[2]) < 1e-3
            assert (H_tb <= np.nanmin(Hg) + 1e-6 + np.where(on_edge, 1e-3, 0)).all()
            assert np.abs(H_tb - out.H_min[k]).max() <= 1e-6 + on_edge.any() * 1e-3
            counts["tb"] += 1
            outer = np.where(X_plus(Wg, p) >= p[0], Hg, np.inf)
            if abs(np.nanmin(outer) - C) < 1e-3:
                continue  # H = C grazes the line: either answer is right
            assert bool(status[k] & H_OUT_OF_REACH) == (np.nanmin(outer) > C), (p, kind, k)
            if status[k] & H_OUT_OF_REACH:
                assert (d_ta[k] == d_tb[k]).all()
                continue
            W_ta = wrist_in_base(R_o, o, u, P_w[[k, k]], a_w[[k, k]], p[6], d_ta[k])
            assert np.abs(H_plus(W_ta, p) - C).max() <= 1e-6
            assert (X_plus(W_ta, p) - p[0] >= -1e-6).all()
            counts["ta"] += 1
    assert counts["ta"] >= 60 and counts["tb"] >= 100 and counts["t1"] >= 50
    assert counts["ncf"] >= 50


def test_eval_against_a_configuration(kernels):
    """At the track position of a generated configuration: the wrist centre, H, rho and
    cos q5 of the generating branch; dH2 against a central difference of H^2."""
    rng = np.random.default_rng(7)
    checked = 0
    for p in arms(rng):
        R_o, o, u = track(rng, "oblique")
        q = rng.uniform(-np.pi, np.pi, (N, 6))
        rows = opw_rows(p)
        T_B = chain(q, rows)
        d = rng.uniform(-3000, 3000, N)
        origin = np.eye(4)
        origin[:3, :3], origin[:3, 3] = R_o, o
        T_O = track_pose(origin, u, d) @ T_B
        P_w, a_w = T_O[:, :3, 3], T_O[:, :3, 2]
        ev = kernels.opw_track_eval(P_w, a_w, d, R_o, o, u, p, 1e-9)
        W = T_B[:, :3, 3] - p[6] * T_B[:, :3, 2]
        np.testing.assert_allclose(ev.p, W, rtol=0, atol=1e-9)
        np.testing.assert_allclose(ev.rho, np.hypot(W[:, 0], W[:, 1]), rtol=0, atol=1e-9)
        inside = np.hypot(W[:, 0], W[:, 1]) < abs(p[2])
        assert (((ev.status & INSIDE_B_CYLINDER) != 0) == inside).all()
        H = H_plus(W, p)
        np.testing.assert_allclose(ev.H[~inside], H[~inside], rtol=0, atol=1e-9)
        # the generating branch: shoulder sign(X), elbow sign(sin(q3 + psi3))
        X = np.cos(q[:, 0]) * W[:, 0] + np.sin(q[:, 0]) * W[:, 1]
        s1 = np.where(X >= 0, 1, -1)
        s3 = np.where(np.sin(q[:, 2] + np.arctan2(p[1], p[5])) >= 0, 1, -1)
        branch = (1 - s1) + (1 - s3) // 2
        got = ev.cos_q5[np.arange(N), branch]
        np.testing.assert_allclose(got, np.cos(q[:, 4]), rtol=0, atol=1e-9)
        h = 1e-3
        Hp = kernels.opw_track_eval(P_w, a_w, d + h, R_o, o, u, p, 1e-9).H
        Hm = kernels.opw_track_eval(P_w, a_w, d - h, R_o, o, u, p, 1e-9).H
        fd = (Hp**2 - Hm**2) / (2 * h)
        far = np.hypot(W[:, 0], W[:, 1]) > abs(p[2]) + 10
        assert (np.abs(ev.dH2 - fd) <= 1e-5 * (1 + np.abs(fd)))[far].all()
        checked += int(far.sum())
    assert checked >= 50


def test_c_and_numpy_backends_agree(cases):
    from weldgen.kernels import library

    c, n = library("c"), library("numpy")
    for p, _, R_o, o, u, P_w, a_w, C, delta1 in cases[::3]:
        sc = c.opw_track_solve(P_w, a_w, R_o, o, u, p, C, delta1)
        sn = n.opw_track_solve(P_w, a_w, R_o, o, u, p, C, delta1)
        assert (sc.status == sn.status).all()
        for a, b in zip(sc[:-1], sn[:-1], strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9)
        d = np.linspace(-2000, 2000, N)
        ec = c.opw_track_eval(P_w, a_w, d, R_o, o, u, p, 1e-9)
        en = n.opw_track_eval(P_w, a_w, d, R_o, o, u, p, 1e-9)
        assert (ec.status == en.status).all()
        for a, b in zip(ec[:-1], en[:-1], strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9)
