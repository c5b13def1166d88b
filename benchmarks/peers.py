"""Numerical IK peers on the same chain: Robotics Toolbox for Python and Pinocchio.

Both are optional (``pip install -e ".[bench]"``); a missing one is reported by
:func:`versions` as ``None`` and skipped by the benchmark, never a crash.

The chain is :class:`chain.Chain` (track + WV15 + tool) rebuilt in each library, in metres
(the libraries' native unit; 1e-9 mm = 1e-12 m is still far above double round-off), with
the track a prismatic joint along ``[track] axis`` when ``track=True`` (the 7-axis problem)
or without it (the 6-axis problem, targets given in the arm base frame B):

* RTB: an ``ETS`` of constant ``SE3`` transforms and ``tz``/``Rz`` joints, solved by its C++
  ``ik_LM`` (Levenberg-Marquardt, Chan's damping), ``ik_NR`` (Newton-Raphson) and ``ik_GN``
  (Gauss-Newton); ``tol`` is their threshold on ``E = e^T e / 2`` (m, rad).
* Pinocchio: a ``pin.Model`` of ``JointModelPZ`` and ``JointModelRZ`` joints with constant
  placements; closed-loop IK as in Pinocchio's documented example (damped least squares on
  ``log6`` of the error of the last joint frame, ``computeJointJacobian``, ``Jlog6``,
  ``integrate``), with the documented step ``DT = 0.1`` and a full step ``DT = 1``.

A :class:`Solver` works in the library's units: :meth:`Solver.target` and
:meth:`Solver.seed` convert from ours (mm, rad) *before* timing, :meth:`Solver.solve` is the
timed call, :meth:`Solver.joints` converts back.
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from chain import Chain, FloatArray

__all__ = ["M_PER_MM", "Solver", "fk_check", "solvers", "versions"]

M_PER_MM = 1e-3
PEERS = {"rtb": "roboticstoolbox-python", "pinocchio": "pin"}


def versions() -> dict[str, str | None]:
    """Installed version of each peer (``None`` if it is missing or does not import)."""
    out: dict[str, str | None] = {}
    for peer, dist in PEERS.items():
        try:
            __import__("roboticstoolbox" if peer == "rtb" else "pinocchio")
            out[peer] = importlib.metadata.version(dist)
        except Exception:  # missing, or broken binary wheel: reported, not fatal
            out[peer] = None
    return out


def _metres(T: FloatArray) -> FloatArray:
    out = np.array(T, dtype=float)
    out[..., :3, 3] *= M_PER_MM
    return out


def _axis_frame(u: FloatArray) -> FloatArray:
    """A rotation whose z column is the unit vector ``u``."""
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    helper = np.eye(3)[np.argmin(np.abs(u))]
    x = np.cross(helper, u)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(u, x), u])


def _segments(chain: Chain, track: bool) -> tuple[FloatArray, FloatArray, list[FloatArray]]:
    """``(before_track, after_track, link_constants + tool)`` as 4x4 matrices, metres.

    ``O_T_B(d) = Trans(o) R_u Tz(d) R_u^T R_o`` with ``R_u`` a rotation taking z to the
    track axis: so the track is a ``tz`` joint between two constant transforms.
    """
    R_u = np.eye(4)
    R_u[:3, :3] = _axis_frame(chain.axis)
    before = np.eye(4)
    before[:3, 3] = chain.origin[:3, 3]
    before = before @ R_u
    after = R_u.T.copy()
    after[:3, :3] = R_u[:3, :3].T @ chain.origin[:3, :3]
    C = [_metres(c) for c in chain.constants]
    C[-1] = C[-1] @ _metres(chain.tool)
    if not track:
        before = after = np.eye(4)
    before = _metres(before)
    # A joint that turns the other way (sign -1): Rz(-q) = F Rz(q) F with F = Rx(pi), so
    # the constant before it takes F on the right and its own constant F on the left.
    F = np.diag([1.0, -1.0, -1.0, 1.0])
    for i, sign in enumerate(chain.signs):
        if sign < 0:
            if i > 0:
                C[i - 1] = C[i - 1] @ F
            elif track:
                after = after @ F
            else:
                before = before @ F
            C[i] = F @ C[i]
    return before, after, C


@dataclass
class Solver:
    """One peer solver at one setting, in the library's units (m, rad)."""

    peer: str
    method: str
    setting: str
    track: bool
    solve: Callable[[Any, FloatArray], tuple[FloatArray, bool]]
    fk: Callable[[FloatArray], FloatArray]
    target: Callable[[FloatArray], Any]

    @property
    def name(self) -> str:
        return f"{self.peer}.{self.method}"

    def seed(self, q: FloatArray) -> FloatArray:
        """Our joint vector (mm, rad) in the library's units."""
        q = np.array(q, dtype=float)
        if self.track:
            q[..., 0] *= M_PER_MM
        return q

    def joints(self, q: FloatArray) -> FloatArray:
        """The library's joint vector back in ours (mm, rad)."""
        q = np.array(q, dtype=float)
        if self.track:
            q[..., 0] /= M_PER_MM
        return q


def _rtb(chain: Chain, track: bool) -> list[Solver]:
    from roboticstoolbox import ET

    before, after, C = _segments(chain, track)
    ets = ET.SE3(before)
    if track:
        lo, hi = chain.limits * M_PER_MM
        ets = ets * ET.tz(qlim=[lo, hi]) * ET.SE3(after)
    for c in C:
        ets = ets * ET.Rz() * ET.SE3(c)
    out = []
    for method in ("ik_LM", "ik_NR", "ik_GN"):
        for tol in (1e-6, 1e-12, 1e-20, 1e-26):  # 1e-6: RTB's default
            fn = getattr(ets, method)

            def solve(T, q0, fn=fn, tol=tol):
                sol = fn(T, q0=q0, ilimit=100, slimit=100, tol=tol, joint_limits=False)
                return np.asarray(sol.q, dtype=float), bool(sol.success)

            out.append(
                Solver("rtb", method, f"tol={tol:g}", track, solve, ets.eval, lambda T: _metres(T))
            )
    return out


def _pin(chain: Chain, track: bool) -> list[Solver]:
    import pinocchio as pin

    before, after, C = _segments(chain, track)
    model = pin.Model()
    parent = 0
    place = pin.SE3(before)
    if track:
        parent = model.addJoint(parent, pin.JointModelPZ(), place, "track")
        place = pin.SE3(after)
    for i in range(6):
        parent = model.addJoint(parent, pin.JointModelRZ(), place, f"joint{i + 1}")
        place = pin.SE3(C[i]) if i < 5 else None
    tip = pin.SE3(C[5])  # joint 6 frame -> torch tip
    tip_inv = tip.inverse()
    data = model.createData()
    last = parent

    def fk(q):
        pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
        return (data.oMi[last] * tip).homogeneous

    def target(T):  # the desired pose of the last joint frame
        return pin.SE3(_metres(T)) * tip_inv

    out = []
    for dt in (0.1, 1.0):
        for eps in (1e-10, 1e-13):

            def solve(oMdes, q0, dt=dt, eps=eps, it_max=1000, damp=1e-12):
                q = np.array(q0, dtype=float)
                eye = np.eye(6)
                for _ in range(it_max):
                    pin.forwardKinematics(model, data, q)
                    iMd = data.oMi[last].actInv(oMdes)
                    err = pin.log(iMd).vector
                    if np.linalg.norm(err) < eps:
                        return q, True
                    J = pin.computeJointJacobian(model, data, q, last)
                    J = -pin.Jlog6(iMd.inverse()) @ J
                    v = -J.T @ np.linalg.solve(J @ J.T + damp * eye, err)
                    q = pin.integrate(model, q, v * dt)
                return q, False

            out.append(
                Solver("pinocchio", "clik", f"DT={dt:g} eps={eps:g}", track, solve, fk, target)
            )
    return out


def solvers(chain: Chain, track: bool, installed: dict[str, str | None]) -> list[Solver]:
    """Every peer solver setting for the 7-axis (``track``) or the 6-axis problem."""
    out: list[Solver] = []
    if installed.get("rtb"):
        out += _rtb(chain, track)
    if installed.get("pinocchio"):
        out += _pin(chain, track)
    return out


def fk_check(solver: Solver, ours: Callable[[FloatArray], FloatArray], q: FloatArray) -> dict:
    """The peer's forward kinematics against ours at joint vectors ``q`` (n, 6 or 7).

    ``ours`` maps our joint vectors to poses in mm. Returns the largest position (mm) and
    rotation-matrix entry differences and whether they meet 1e-9 mm and 1e-12.
    """
    T_ours = ours(q)
    T_peer = np.stack([solver.fk(solver.seed(qi)) for qi in q])
    T_peer[:, :3, 3] /= M_PER_MM
    dp = float(np.abs(T_peer[:, :3, 3] - T_ours[:, :3, 3]).max())
    dr = float(np.abs(T_peer[:, :3, :3] - T_ours[:, :3, :3]).max())
    return {"samples": len(q), "pos_mm": dp, "rot": dr, "ok": dp <= 1e-9 and dr <= 1e-12}
