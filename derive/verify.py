"""Numeric verification of emitted kernels inside the derivation run.

Each check loads the just-emitted NumPy text as a module and compares it against
an independent NumPy forward kinematics of the DH table (not derived by SymPy)
at seeded random configurations. A failure stops ``make derive``.
"""

from __future__ import annotations

import types
from collections.abc import Callable

import numpy as np

from .arm import BRANCHES, WV15

__all__ = ["CHECKS", "dh_fk_numeric", "load_module", "wrap_angle"]

N_SAMPLES = 2000
SEED = 20261213


def load_module(name: str, source: str) -> types.ModuleType:
    """Execute emitted NumPy kernel text (our own generated code) as a module."""
    mod = types.ModuleType(name)
    exec(compile(source, f"<generated {name}>", "exec"), mod.__dict__)  # noqa: S102
    return mod


def wrap_angle(x: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi]."""
    return -((-x + np.pi) % (2 * np.pi) - np.pi)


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
        [[h, 0, WV15["d1"], 0], [0, WV15["a2"], 0, 0], [-h, 0, 0, 0],
         [h, 0, WV15["d4"], 0], [-h, 0, 0, 0], [0, 0, 0, 0]], dtype=float,
    )  # fmt: skip


def check_arm(mod: types.ModuleType) -> dict[str, float]:
    """FK against the numeric DH product; FK(IK(T)) = T per valid branch; the
    generating configuration is among the eight; measures agree with the IK."""
    rng = np.random.default_rng(SEED)
    q = rng.uniform(-np.pi, np.pi, (N_SAMPLES, 6))
    T_ref = dh_fk_numeric(q, wv15_rows())
    (T,) = mod.arm_fk(q)
    fk_err = float(np.abs(T - T_ref).max())
    qs, status = mod.arm_ik(T_ref, 1e-9, 1e-12)
    valid = (status & 9) == 0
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
    H_ref = np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2 + (p[:, 2] - WV15["d1"]) ** 2)
    # cos theta5 of branch (s1, s3) equals cos of the IK's theta5 on that branch.
    cos5_ik = np.cos(qs[:, ::2, 4])
    cos5_err = float(np.where(valid[:, ::2], np.abs(cos5 - cos5_ik), 0).max())
    sin3 = np.sin(qs[..., 2])
    sin3_ref = (WV15["a2"] ** 2 + WV15["d4"] ** 2 - H_ref[:, None] ** 2) / (
        2 * WV15["a2"] * WV15["d4"]
    )
    sin3_err = float(np.where(valid, np.abs(sin3 - sin3_ref), 0).max())
    _ = BRANCHES
    return {
        "fk_vs_dh_mm": fk_err,
        "fk_ik_roundtrip_mm": round_trip_mm,
        "fk_ik_roundtrip_rot": round_trip_rot,
        "generating_config_recovered_rad": recovered,
        "H_mm": float(np.abs(H - H_ref).max()),
        "rho_mm": float(np.abs(rho - np.hypot(p[:, 0], p[:, 1])).max()),
        "cos_q5_vs_ik": cos5_err,
        "sin_q3_of_H": sin3_err,
    }


#: Per group: the check and the tolerance every reported residual must meet.
CHECKS: dict[str, tuple[Callable[[types.ModuleType], dict[str, float]], float]] = {
    "arm": (check_arm, 1e-8),
}
