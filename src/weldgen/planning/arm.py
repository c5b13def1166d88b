"""The arm: forward and inverse kinematics of the Cybotech WV15 (Table 1, eqs. 16-24).

Validated wrappers over the generated kernels ``arm_fk``, ``arm_ik`` and ``arm_measures``
(``weldgen_derive.derivations.arm``): :func:`fk`, :func:`ik`, :func:`ik_status`,
:func:`measures`, :class:`PoseIK`, the branch labels and the ``STATUS_*`` bits. ``B`` is
the arm base frame, frame 6 the flange; mm and rad. Frames, the branch numbering
``b = 4 i1 + 2 i3 + i5`` and the singular choices are in docs/conventions.md, "Arm".
"""

from __future__ import annotations

from typing import Final

import numpy as np

from ..kernels import library, status_bits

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
#: Default singularity tolerances: mm for rho and H, unitless for |sin theta5|.
EPS_LEN: Final = 1e-9
EPS_ANG: Final = 1e-12


def _check_model(model: str | None) -> None:
    """Raise ValueError unless ``model`` is None or a built-in arm (``weldgen.cell.ARM_MODELS``)."""
    if model is None:
        return
    from ..cell import ARM_MODELS

    if model.lower() not in ARM_MODELS:
        names = ", ".join(ARM_MODELS)
        raise ValueError(f"unknown arm model {model!r}; built-in models: {names}")


def _check_tolerances(eps_len: float, eps_ang: float) -> None:
    if not (eps_len > 0 and eps_ang > 0):
        raise ValueError(f"tolerances must be positive, got eps_len={eps_len}, eps_ang={eps_ang}")


def fk(q: np.ndarray, model: str | None = None) -> np.ndarray:
    """Forward kinematics ``B_T_6(q)`` (eq. 16).

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles theta1..theta6, rad.
    model : str, optional
        Built-in arm model; default ``"wv15"``.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        Flange pose in the arm base frame B, mm.
    """
    _check_model(model)
    return library().arm_fk(q).T


def ik_status(
    T: np.ndarray, model: str | None = None, *, eps_len: float = EPS_LEN, eps_ang: float = EPS_ANG
) -> tuple[np.ndarray, np.ndarray]:
    """All eight closed-form IK branches with their status bit masks (eqs. 17-24).

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)
        Flange poses ``B_T_6``, mm.
    model : str, optional
        Built-in arm model; default ``"wv15"``.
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
    _check_model(model)
    _check_tolerances(eps_len, eps_ang)
    T = np.asarray(T)
    shaped = T.ndim >= 2 and T.shape[-2:] == (4, 4) and T.dtype.kind in "biuf"
    if shaped and not np.isfinite(T).all():
        raise ValueError("ik: the pose contains NaN or infinity")
    return library().arm_ik(T, float(eps_len), float(eps_ang))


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
    p: np.ndarray, a: np.ndarray, *, eps_len: float = EPS_LEN
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Singularity measures from the wrist centre and the approach vector alone.

    Parameters
    ----------
    p : array_like, shape (..., 3)
        Wrist centre in B, mm.
    a : array_like, shape (..., 3)
        Approach vector (z of frame 6) in B.

    Returns
    -------
    H : (...,) distance from the shoulder (frame 1 origin) to the wrist centre, mm (eq. 18).
    rho : (...,) ``sqrt(px^2 + py^2)``, mm (eq. 23).
    cos_q5 : (..., 4) ``cos theta5`` for (shoulder, elbow) = ``++ +- -+ --`` (eq. 48).
    """
    return library().arm_measures(p, a, float(eps_len))


class PoseIK:
    """Inverse kinematics one pose per call, for loops that cannot batch (eqs. 17-24).

    The same kernel and results as :func:`ik` for one (4, 4) pose, calling the scalar
    kernel ``weldgen_arm_ik`` directly. The returned arrays are this object's buffers,
    overwritten by the next call: copy them to keep them. One object per thread.

    Parameters
    ----------
    backend : ``"c"``, ``"numpy"`` or None (the default backend)
    eps_len, eps_ang : the singularity tolerances of :func:`ik_status`.
    """

    def __init__(
        self, *, backend: str | None = None, eps_len: float = EPS_LEN, eps_ang: float = EPS_ANG
    ) -> None:
        _check_tolerances(eps_len, eps_ang)
        self._kernel = library(backend).one("arm_ik")
        self._eps = (float(eps_len), float(eps_ang))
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
