"""The arm: forward and inverse kinematics of a built-in arm (eqs. 16-24 for the WV15).

Validated wrappers over the generated kernels: ``arm_fk``, ``arm_ik`` and
``arm_measures`` of the Cybotech WV15 (Table 1, the default), ``opw_fk``, ``opw_ik`` and
``opw_measures`` with the parameters of any other model of ``weldgen models`` (the OPW
class, docs/opw.md): :func:`fk`, :func:`ik`, :func:`ik_status`, :func:`measures`,
:class:`PoseIK`, the branch labels and the ``STATUS_*`` bits (the same for every arm).
``B`` is the arm base frame, frame 6 the flange; joint values are the robot's own; mm and
rad. Frames, the branch numbering ``b = 4 i1 + 2 i3 + i5`` and the singular choices are in
docs/conventions.md, "Arm".
"""

from __future__ import annotations

from functools import cache
from typing import Final

import numpy as np

from ..kernels import KernelLibrary, library, status_bits
from .kinematics import EPS_ANG, EPS_LEN, ArmKinematics, opw_kinematics

__all__ = [
    "BRANCH_LABELS",
    "EPS_ANG",
    "EPS_LEN",
    "STATUS_ELBOW_FOLDED",
    "STATUS_OUT_OF_REACH",
    "STATUS_SHOULDER_SINGULAR",
    "STATUS_UNREACHED",
    "STATUS_WRIST_SINGULAR",
    "PoseIK",
    "fk",
    "ik",
    "ik_status",
    "measures",
]

#: Branch labels (shoulder, elbow, wrist) in kernel order.
BRANCH_LABELS: Final = ("+++", "++-", "+-+", "+--", "-++", "-+-", "--+", "---")
#: The status bits of kernel ``arm_ik`` (and ``arm_ik_on_track``), named in
#: ``generated/kernels.json`` (docs/conventions.md, "Arm", singular poses).
_IK_BITS: Final = status_bits("arm_ik")
STATUS_OUT_OF_REACH: Final = _IK_BITS["OUT_OF_REACH"]
STATUS_SHOULDER_SINGULAR: Final = _IK_BITS["SHOULDER_SINGULAR"]
STATUS_WRIST_SINGULAR: Final = _IK_BITS["WRIST_SINGULAR"]
STATUS_ELBOW_FOLDED: Final = _IK_BITS["ELBOW_FOLDED"]
#: The bits that make a branch invalid (it does not reach the pose); singular branches
#: (shoulder or wrist singular) still reach it.
STATUS_UNREACHED: Final = STATUS_OUT_OF_REACH | STATUS_ELBOW_FOLDED


def _check_model(model: str | None) -> str:
    """The catalogue key of ``model`` (``"wv15"`` for None).

    Raises
    ------
    ValueError
        ``model`` is not a name of ``weldgen.cell.CATALOGUE`` (``weldgen models``).
    """
    if model is None:
        return "wv15"
    from ..cell import CATALOGUE

    if not isinstance(model, str) or model.lower() not in CATALOGUE:
        names = ", ".join(CATALOGUE)
        raise ValueError(f"unknown arm model {model!r}; built-in models: {names}")
    return model.lower()


def _kinematics(model: str | None, backend: str | None = None) -> ArmKinematics:
    """The kernels of built-in arm ``model`` (:func:`_check_model`) on ``backend``'s
    library: the WV15's own, the OPW kernels for every other model."""
    return _bound(_check_model(model), library(backend))


@cache
def _bound(name: str, lib: KernelLibrary) -> ArmKinematics:
    from ..cell import CATALOGUE, arm_model_dh
    from ..geometry.opw_class import opw_from_dh

    params = opw_from_dh(arm_model_dh(name), CATALOGUE[name].joint_sign)
    return opw_kinematics(params, lib, wv15=name == "wv15")


def _check_tolerances(eps_len: float, eps_ang: float) -> None:
    if not (eps_len > 0 and eps_ang > 0):
        raise ValueError(f"tolerances must be positive, got eps_len={eps_len}, eps_ang={eps_ang}")


def fk(q: np.ndarray, model: str | None = None) -> np.ndarray:
    """Forward kinematics ``B_T_6(q)`` (eq. 16).

    Parameters
    ----------
    q : array_like, shape (..., 6)
        The robot's joint values q1..q6, rad.
    model : str, optional
        Built-in arm model (``weldgen models``); default ``"wv15"``.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        Flange pose in the arm base frame B, mm.

    Raises
    ------
    ValueError
        Unknown ``model``.
    """
    return _kinematics(model).fk(q)


def ik_status(
    T: np.ndarray, model: str | None = None, *, eps_len: float = EPS_LEN, eps_ang: float = EPS_ANG
) -> tuple[np.ndarray, np.ndarray]:
    """All eight closed-form IK branches with their status bit masks (eqs. 17-24).

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)
        Flange poses ``B_T_6``, mm.
    model : str, optional
        Built-in arm model (``weldgen models``); default ``"wv15"``.
    eps_len : float
        Singularity tolerance on ``rho`` and ``H``, mm.
    eps_ang : float
        Singularity tolerance on ``|sin theta5|``.

    Returns
    -------
    q : ndarray, shape (..., 8, 6)
        theta1..theta6 per branch (:data:`BRANCH_LABELS` order), rad; finite for finite
        input (an out-of-reach branch holds the fully stretched arm).
    status : ndarray of int, shape (..., 8)
        ``STATUS_OUT_OF_REACH`` (eq. 19), ``STATUS_SHOULDER_SINGULAR``,
        ``STATUS_WRIST_SINGULAR``, ``STATUS_ELBOW_FOLDED``; the free-angle choices are in
        docs/conventions.md, "Arm".

    Raises
    ------
    ValueError
        Unknown ``model``, a tolerance not positive, or a pose with NaN or infinity.
    """
    kin = _kinematics(model)
    _check_tolerances(eps_len, eps_ang)
    T = np.asarray(T)
    shaped = T.ndim >= 2 and T.shape[-2:] == (4, 4) and T.dtype.kind in "biuf"
    if shaped and not np.isfinite(T).all():
        raise ValueError("ik: the pose contains NaN or infinity")
    return kin.ik(T, float(eps_len), float(eps_ang))


def ik(
    T: np.ndarray, model: str | None = None, *, eps_len: float = EPS_LEN, eps_ang: float = EPS_ANG
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse kinematics of ``B_T_6`` poses: ``(q, valid)`` (CONTRACT.md); the
    parameters and the errors are :func:`ik_status`'s.

    Returns
    -------
    q : ndarray, shape (..., 8, 6)
        theta1..theta6 of the eight branches (:data:`BRANCH_LABELS` order), rad.
    valid : ndarray of bool, shape (..., 8)
        True where the branch reaches the pose (no :data:`STATUS_UNREACHED` bit);
        singular but reachable branches are valid.
    """
    branches = ik_status(T, model, eps_len=eps_len, eps_ang=eps_ang)
    return branches.q, (branches.status & STATUS_UNREACHED) == 0


def measures(
    p: np.ndarray, a: np.ndarray, model: str | None = None, *, eps_len: float = EPS_LEN
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Singularity measures from the flange origin and the approach vector alone.

    Parameters
    ----------
    p : array_like, shape (..., 3)
        Flange origin in B, mm (the wrist centre for the WV15, whose flange is there).
    a : array_like, shape (..., 3)
        Approach vector (z of frame 6) in B.
    model : str, optional
        Built-in arm model (``weldgen models``); default ``"wv15"``.

    Returns
    -------
    H : distance from the wrist centre to joint 2's axis, mm (eq. 18): (...,) on the
        shoulder ``+`` for the WV15 (its shoulder is on joint 1's axis), (..., 2) for the
        shoulder ``+`` and ``-`` of any other model.
    rho : (...,) distance from the wrist centre to joint 1's axis, mm (eq. 23).
    cos_q5 : (..., 4) ``cos q5`` for (shoulder, elbow) = ``++ +- -+ --`` (eq. 48).

    Raises
    ------
    ValueError
        Unknown ``model``.
    """
    return _kinematics(model).measures(p, a, float(eps_len))


class PoseIK:
    """Inverse kinematics one pose per call, for loops that cannot batch (eqs. 17-24).

    The same kernel and results as :func:`ik` for one (4, 4) pose, calling the scalar
    kernel ``weldgen_arm_ik`` directly. The returned arrays are this object's buffers,
    overwritten by the next call: copy them to keep them. One object per thread.

    Parameters
    ----------
    backend : ``"c"``, ``"numpy"`` or None (the default backend)
    eps_len, eps_ang : the singularity tolerances of :func:`ik_status`.
    model : str, optional
        Built-in arm model (``weldgen models``); default ``"wv15"``.

    Raises
    ------
    ValueError
        Unknown ``model`` or a tolerance not positive.
    """

    def __init__(
        self,
        *,
        backend: str | None = None,
        eps_len: float = EPS_LEN,
        eps_ang: float = EPS_ANG,
        model: str | None = None,
    ) -> None:
        _check_tolerances(eps_len, eps_ang)
        kin = _kinematics(model, backend)
        name, params = kin.ik_kernel
        self._kernel = kin.lib.one(name)
        self._eps = (*params, float(eps_len), float(eps_ang))
        self._mask = np.zeros(8, dtype=np.int32)
        self._valid = np.zeros(8, dtype=bool)

    def __call__(self, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(q, valid)`` for one flange pose ``B_T_6`` (4, 4), mm; as :func:`ik`.

        Raises
        ------
        ValueError
            ``T`` is not a finite (4, 4) array.
        """
        T = np.asarray(T, dtype=float)
        if not np.isfinite(T).all():
            raise ValueError("ik: the pose contains NaN or infinity")
        result = self._kernel(T, *self._eps)
        np.bitwise_and(result.status, STATUS_UNREACHED, out=self._mask)
        np.equal(self._mask, 0, out=self._valid)
        return result.q, self._valid
