"""The cell's arm as the planner sees it: its generated kernels with its parameters bound.

Public names: :class:`ArmKinematics`, :func:`arm_kinematics`. The Cybotech WV15 of the
paper runs on its own kernels (``arm_*``, ``track_*``: Table 1, eqs. 16-24 and 38-49); any
other arm of the ortho-parallel spherical-wrist class on the parametric OPW kernels
(``opw_*``, ``opw_track_*``) with its parameters ``(a1, a2, b, c1, c2, c3, c4)`` and joint
map (signs, offsets) as inputs (docs/opw.md). Both give the robot's own joint values and
the same measures: ``H`` the distance from the wrist centre to joint 2's axis, ``rho`` to
joint 1's axis, ``cos q5`` of the wrist bend. Inputs are flange poses: the wrist centre is
``p - c4 a`` (``c4 = 0`` for the WV15). mm, rad.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from ..cell import Robot, Track
from ..geometry.arrays import FloatArray
from ..geometry.opw_class import OPWParameters
from ..geometry.rigid import rigid_inverse
from ..kernels import KernelLibrary

__all__ = [
    "EPS_ANG",
    "EPS_LEN",
    "ArmKinematics",
    "arm_kinematics",
    "ik_pair_on_track",
    "opw_kinematics",
]

#: Default singularity tolerances: mm for rho and H, unitless for |sin q5|.
EPS_LEN: Final = 1e-9
EPS_ANG: Final = 1e-12


@dataclass(frozen=True, eq=False)
class ArmKinematics:
    """One arm's kernels with its parameters bound (see the module docstring).

    Every method calls the WV15's kernel or the OPW kernel by name (not built from a
    prefix, so that generated/EQUATIONS.md finds every call); the OPW kernels take the
    arm's parameters (and the joint-space ones its joint map) before their scalar
    tolerances.

    Attributes
    ----------
    lib : the kernel library (either backend).
    wv15 : True for the paper's WV15 (its own kernels).
    opw : (7,) ``a1, a2, b, c1, c2, c3, c4``, mm.
    joint_map : (12,) signs then offsets (rad): ``q = sign (q_opw + offset)``.
    reach : the largest ``H``, ``L2 + L3``, mm.
    """

    lib: KernelLibrary
    wv15: bool
    opw: FloatArray
    joint_map: FloatArray
    reach: float

    @property
    def backend(self) -> str:
        return self.lib.backend

    @property
    def reach_name(self) -> str:
        """How messages name the reach (``"a2 + d4"`` for the WV15, eq. 18)."""
        return "a2 + d4" if self.wv15 else "L2 + L3"

    @property
    def ik_kernel(self) -> tuple[str, tuple[FloatArray, ...]]:
        """The all-branch IK kernel's name and the parameters it takes before ``eps_len,
        eps_ang`` (for :meth:`KernelLibrary.one`)."""
        return ("arm_ik", ()) if self.wv15 else ("opw_ik", (self.opw, self.joint_map))

    def fk(self, q: FloatArray) -> FloatArray:
        """``B_T_6`` (..., 4, 4) for robot joint values ``q`` (..., 6), mm."""
        if self.wv15:
            return self.lib.arm_fk(q).T
        return self.lib.opw_fk(q, self.opw, self.joint_map).T

    def ik(
        self,
        T: FloatArray,
        eps_len: float = EPS_LEN,
        eps_ang: float = EPS_ANG,
        out: tuple[np.ndarray, ...] | None = None,
    ) -> Any:
        """All eight branches of ``B_T_6`` poses (..., 4, 4): ``(q (..., 8, 6), status)``;
        ``out``: the kernel's output arrays to fill."""
        if self.wv15:
            return self.lib.arm_ik(T, eps_len, eps_ang, out=out)
        return self.lib.opw_ik(T, self.opw, self.joint_map, eps_len, eps_ang, out=out)

    def ik_on_track(
        self, O_T_6: FloatArray, d: FloatArray, R_o: FloatArray, o: FloatArray, u: FloatArray
    ) -> Any:
        """The shoulder ``+``, elbow ``+`` branches (wrist ``+``, ``-``) of world flange poses
        (N, 4, 4) with the base at track position ``d`` (N,): ``(q (N, 2, 6), status (N, 2),
        H (N,), rho (N,))``."""
        if self.wv15:
            return self.lib.arm_ik_on_track(O_T_6, d, R_o, o, u, EPS_LEN, EPS_ANG)
        return self.lib.opw_ik_on_track(
            O_T_6, d, R_o, o, u, self.opw, self.joint_map, EPS_LEN, EPS_ANG
        )

    def measures(self, p: FloatArray, a: FloatArray, eps_len: float = EPS_LEN) -> Any:
        """``(H, rho, cos_q5)`` from flange origins ``p`` and approaches ``a`` (..., 3) in B:
        ``H`` (...,) for the WV15, (..., 2) per shoulder otherwise."""
        if self.wv15:
            return self.lib.arm_measures(p, a, eps_len)
        return self.lib.opw_measures(p, a, self.opw, eps_len)

    def track_solve(
        self,
        P_w: FloatArray,
        a_w: FloatArray,
        R_o: FloatArray,
        o: FloatArray,
        u: FloatArray,
        C: float,
        delta1: float,
    ) -> Any:
        """The closed-form track positions (eqs. 38-47) for flange origins ``P_w`` and
        approaches ``a_w`` (N, 3) in O: fields ``d_tb`` ((N,) or (N, 2)), ``Delta``,
        ``d_ta`` (N, 2), ``H_min``, ``d_t1`` (N, 2), ``status`` (bits named by the kernel)."""
        if self.wv15:
            return self.lib.track_solve(P_w, a_w, R_o, o, u, C, delta1)
        return self.lib.opw_track_solve(P_w, a_w, R_o, o, u, self.opw, C, delta1)

    def track_eval(
        self,
        P_w: FloatArray,
        a_w: FloatArray,
        d: FloatArray,
        R_o: FloatArray,
        o: FloatArray,
        u: FloatArray,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(H, rho, cos_q5 (..., 4))`` at track positions ``d`` (eqs. 18, 23, 48)."""
        if self.wv15:
            m = self.lib.track_eval(P_w, a_w, d, R_o, o, u, EPS_LEN)
        else:
            m = self.lib.opw_track_eval(P_w, a_w, d, R_o, o, u, self.opw, EPS_LEN)
        return m.H, m.rho, m.cos_q5

    def track_slope(
        self,
        P_w: FloatArray,
        a_w: FloatArray,
        d: FloatArray,
        R_o: FloatArray,
        o: FloatArray,
        u: FloatArray,
    ) -> FloatArray:
        """``d(H^2)/dd`` at track positions ``d``, mm (OPW arms; the WV15's ``H^2`` is the
        quadratic of eq. 38 and needs no slope)."""
        if self.wv15:
            raise ValueError("track_slope is for the OPW kernels; the WV15 has closed forms")
        return self.lib.opw_track_eval(P_w, a_w, d, R_o, o, u, self.opw, EPS_LEN).dH2

    def cos_q5(self, q: FloatArray) -> FloatArray:
        """Cos of the wrist bend (1 at the wrist singularity) for robot joint values
        ``q`` (..., 6): ``cos q5`` of the OPW chain, ``sign_5 q_5 - offset_5`` (``q5``
        itself for the WV15, whose joint 5 has sign 1 and offset 0)."""
        return np.cos(self.joint_map[4] * q[..., 4] - self.joint_map[10])


def opw_kinematics(params: OPWParameters, lib: KernelLibrary, *, wv15: bool) -> ArmKinematics:
    """The :class:`ArmKinematics` of an arm of the class given by its OPW parameters and
    joint map (:func:`~weldgen.geometry.opw_class.opw_from_dh`); ``wv15`` selects the
    WV15's own kernels (the caller has checked that the arm is the WV15)."""
    return ArmKinematics(
        lib=lib,
        wv15=wv15,
        opw=np.array(params.lengths, dtype=float),
        joint_map=np.array([*params.signs, *params.offsets], dtype=float),
        reach=float(params.L2 + params.L3),
    )


def arm_kinematics(robot: Robot, lib: KernelLibrary) -> ArmKinematics:
    """The :class:`ArmKinematics` of a validated ``robot`` on the kernels of ``lib``."""
    return opw_kinematics(robot.opw, lib, wv15=bool(robot.is_wv15))


def ik_pair_on_track(
    arm: ArmKinematics, track: Track, O_T_6: FloatArray, d: FloatArray, pair: int
) -> tuple[FloatArray, np.ndarray, FloatArray, FloatArray]:
    """Step 7 of the (shoulder, elbow) ``pair`` (0..3 for ``++ +- -+ --``) for world flange
    poses ``O_T_6`` (N, 4, 4) with the base at track positions ``d`` (N,): both wrist
    branches ``(q (N, 2, 6), status (N, 2), H, rho)``; ``arm_ik_on_track`` for ``++``, the
    all-branch IK of the flange in the base frame ``inv(O_T_B(d)) O_T_6`` for the others
    (``H`` of the pair's shoulder)."""
    if pair == 0:
        origin = np.asarray(track.origin, dtype=float)
        out = arm.ik_on_track(O_T_6, d, origin[:3, :3], origin[:3, 3], track.axis)
        return out.q, out.status, out.H, out.rho
    B_T_6 = np.ascontiguousarray(rigid_inverse(track.base_pose(d)) @ O_T_6)
    sol = arm.ik(B_T_6)
    H, rho, _ = arm.measures(
        np.ascontiguousarray(B_T_6[:, :3, 3]), np.ascontiguousarray(B_T_6[:, :3, 2])
    )
    H = np.asarray(H)
    if H.ndim == 2:
        H = H[:, pair // 2]
    cols = slice(2 * pair, 2 * pair + 2)
    return sol.q[:, cols].copy(), sol.status[:, cols].copy(), H.copy(), np.asarray(rho).copy()
