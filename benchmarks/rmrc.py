"""The baseline the paper argues against: resolved motion rate control (RMRC).

On the seven-axis chain of :mod:`chain` (track + WV15 + tool), the joint rates along the
seam are (paper, Section I)

* eq. 1: ``x_dot = J q_dot`` with ``J`` the 6 x 7 geometric Jacobian of the torch tip in O;
* eq. 2: ``q_dot = J^+ x_dot + (I - J^+ J) u``;
* eq. 3: ``J^+ = J^T (J J^T)^-1``;
* eq. 4: Yoshikawa's manipulability ``w = sqrt(det(J J^T))``, and ``u`` along ``grad w``
  (central differences, all 14 perturbed Jacobians in one batched evaluation). Since ``w``
  has units (mm^3 here) the step is ``u = k grad(w) / w``: the direction of ``grad w``, with
  ``k`` in rad (or mm for the track) per unit of ``ln w``;
* eq. 5: ``q(t) = q(t0) + integral of q_dot``, by fixed Euler steps: one step per seam sample
  (the sample spacing is the step), or ``substeps`` equal steps between samples with the
  target interpolated (linear in position, geodesic in rotation).

``feedback=False`` is the paper's open-loop scheme: ``x_dot`` is the change of the *target*
pose, so errors accumulate (drift). ``feedback=True`` takes ``x_dot`` from the *current*
pose to the next target (closed-loop inverse kinematics with gain 1), the usual remedy; it
bounds the drift but not the repeatability problem the paper quotes from Chang.

Lengths in mm, angles in rad.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from chain import Chain, FloatArray, pose_error, rotation_vector

from weldgen.geometry.angles import wrap_angle

__all__ = [
    "RmrcRun",
    "exp_rotation",
    "manipulability",
    "margins",
    "run_rmrc",
    "summarise",
]

GAIN = 0.001  # default k of u = k grad(w) / w per seam sample (rad per unit of ln w)
FD_STEP = 1e-6  # central-difference step of grad w, rad (track_scale mm for the track)
TRACK_SCALE = 1000.0  # mm of track per unit of the pseudoinverse's track coordinate (C)


def exp_rotation(omega: FloatArray) -> FloatArray:
    """Rodrigues: the rotation matrix of the axis-angle vector ``omega`` (3,), rad."""
    theta = float(np.linalg.norm(omega))
    K = np.array(
        [[0.0, -omega[2], omega[1]], [omega[2], 0.0, -omega[0]], [-omega[1], omega[0], 0.0]]
    )
    if theta < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(theta) / theta * K + (1.0 - np.cos(theta)) / theta**2 * (K @ K)


def manipulability(J: FloatArray) -> FloatArray:
    """Yoshikawa's ``w = sqrt(det(J J^T))`` (eq. 4) of Jacobians (..., 6, 7)."""
    return np.sqrt(np.maximum(np.linalg.det(J @ np.swapaxes(J, -1, -2)), 0.0))


_PERTURB = np.concatenate([np.eye(7), -np.eye(7)]) * FD_STEP


def _rate(
    chain: Chain, q: FloatArray, xdot: FloatArray, gain: float, track_scale: float
) -> FloatArray:
    """``q_dot`` of eq. 2 at ``q`` (7,) for the twist ``xdot`` (6,) = (mm, rad) per step.

    The pseudoinverse works in the coordinates ``(d / track_scale, theta)``: without the
    scale, a minimum-norm ``q_dot`` in (mm, rad) would leave the track still (1 mm of track
    costs as much as 1 rad of an arm joint, which moves the tip by up to 2000 mm).
    """
    scale = np.ones(7)
    scale[0] = track_scale
    Js = chain.jacobian(np.vstack([q, q + _PERTURB * (1.0 / scale)])) * scale
    J = Js[0]
    pinv = J.T @ np.linalg.inv(J @ J.T)  # eq. 3
    qdot = pinv @ xdot
    if gain:
        w = manipulability(Js[1:])
        grad = (w[:7] - w[7:]) / (2.0 * FD_STEP)
        u = gain * grad / manipulability(J)
        qdot += u - pinv @ (J @ u)  # (I - J^+ J) u
    return qdot * scale


@dataclass(frozen=True)
class RmrcRun:
    """Joint vectors at the seam samples, (N, 7), and the integration's wall time."""

    q: FloatArray
    seconds: float
    steps: int


def run_rmrc(
    chain: Chain,
    targets: FloatArray,
    q0: FloatArray,
    *,
    substeps: int = 1,
    gain: float = GAIN,
    feedback: bool = False,
    track_scale: float = TRACK_SCALE,
) -> RmrcRun:
    """Integrate eq. 2 along the target poses ``targets`` (N, 4, 4) from ``q0`` (7,).

    Returns the joint vector at every sample (the first is ``q0``); ``seconds`` is the
    wall time of the integration alone (``time.perf_counter_ns``).
    """
    targets = np.asarray(targets, dtype=float)
    q = np.array(q0, dtype=float)
    out = np.empty((len(targets), 7))
    out[0] = q
    t0 = time.perf_counter_ns()
    for k in range(len(targets) - 1):
        A, B = targets[k], targets[k + 1]
        v = B[:3, 3] - A[:3, 3]
        omega = rotation_vector(B[:3, :3] @ A[:3, :3].T)
        for j in range(1, substeps + 1):
            if feedback:
                f = j / substeps
                T = chain.fk(q)
                p_ref = A[:3, 3] + f * v
                R_ref = exp_rotation(f * omega) @ A[:3, :3]
                xdot = np.concatenate([p_ref - T[:3, 3], rotation_vector(R_ref @ T[:3, :3].T)])
            else:
                xdot = np.concatenate([v, omega]) / substeps
            q += _rate(chain, q, xdot, gain / substeps, track_scale)
        out[k + 1] = q
    seconds = (time.perf_counter_ns() - t0) * 1e-9
    return RmrcRun(q=out, seconds=seconds, steps=(len(targets) - 1) * substeps)


def margins(chain: Chain, q7: FloatArray) -> dict[str, FloatArray]:
    """Singularity margins along a joint path (N, 7), for RMRC and ours alike.

    ``w`` (eq. 4, mm^3) and ``sigma_min`` (smallest singular value of J, mm per rad) of the
    7-axis Jacobian; ``rho`` (eq. 23, mm, shoulder) of the wrist centre in B;
    ``wrist = 1 - |cos theta5|`` (eq. 48, the paper's delta5 margin); ``H`` (eq. 18, mm).
    """
    q7 = np.asarray(q7, dtype=float)
    J = chain.jacobian(q7)
    B_T_6 = chain.flange_in_base(q7[:, 1:])
    p = B_T_6[:, :3, 3]
    d1 = chain.dh[0, 2]
    return {
        "w": manipulability(J),
        "sigma_min": np.linalg.svd(J, compute_uv=False)[:, -1],
        "rho": np.hypot(p[:, 0], p[:, 1]),
        "wrist": 1.0 - np.abs(np.cos(q7[:, 5])),
        "H": np.linalg.norm(p - np.array([0.0, 0.0, d1]), axis=-1),
    }


def outside_limits(chain: Chain, q7: FloatArray) -> int:
    """Samples whose track position (``q7[:, 0]``, mm) is outside the track limits."""
    return int(((q7[:, 0] < chain.limits[0]) | (q7[:, 0] > chain.limits[1])).sum())


def summarise(
    chain: Chain, q7: FloatArray, targets: FloatArray, q_return: FloatArray | None
) -> dict[str, float]:
    """Drift (max and final; mm and deg), margins (min) and repeatability of a joint path.

    ``q_return``: the joint vector after running the seam forward and back (``None`` to
    skip); repeatability is its difference from ``q7[0]``: track in mm, arm joints in deg
    (wrapped), the largest of each.
    """
    dp, dr = pose_error(chain.fk(q7), targets)
    m = margins(chain, q7)
    out = {
        "drift_mm_max": float(dp.max()),
        "drift_mm_final": float(dp[-1]),
        "drift_deg_max": float(np.degrees(dr.max())),
        "drift_deg_final": float(np.degrees(dr[-1])),
        "min_w_mm3": float(m["w"].min()),
        "min_sigma_min": float(m["sigma_min"].min()),
        "min_rho_mm": float(m["rho"].min()),
        "min_wrist_margin": float(m["wrist"].min()),
        "max_H_mm": float(m["H"].max()),
        "track_min_mm": float(q7[:, 0].min()),
        "track_max_mm": float(q7[:, 0].max()),
    }
    if q_return is not None:
        dq = np.asarray(q_return, dtype=float) - q7[0]
        out["repeat_track_mm"] = float(abs(dq[0]))
        out["repeat_joint_deg"] = float(np.degrees(np.abs(wrap_angle(dq[1:])).max()))
    return out
