"""Step 1 of the paper's algorithm: the weld trajectory in the world, made down-hand.

For every sample of a cell's seam (equal arc length, constant weld speed, eq. 54):
the weld point and sur frame on the part (with weave, eqs. 6-13), the table joints
that make the surface normal point up (eqs. 14-15, branch chosen for continuity), the
rotation ``psi`` of the sur frame about world z, the world weld point and sur frame,
and the world pose of the torch tip ``Sph(beta1, beta2, r_stk)``.

Pipeline: :func:`weldgen.seam_kernels.seam_library` (per-cell kernels, cached),
:func:`weldgen.seam.sample_seam`, :func:`weldgen.table.solve_table`,
:func:`weldgen.torch.torch_pose`.  Frames and conventions: docs/conventions.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .cell import Cell
from .kernels import library
from .seam import SeamSamples, sample_seam
from .seam_kernels import seam_library
from .table import TableMotion, solve_table
from .torch import torch_pose

__all__ = ["WeldTrajectory", "assemble_weld_trajectory", "weld_trajectory"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class WeldTrajectory:
    """Per-sample Step 1 arrays (read-only; N samples, K table joints; mm, rad, s).

    Attributes
    ----------
    lam : (N,)
        Seam parameter.
    s : (N,)
        Arc length along the nominal seam, mm (``i * spacing``).
    t : (N,)
        Time, s (``s / speed``).
    length : float
        Length of the nominal seam, mm.
    part_point : (N, 3)
        Weld point (weave included, on the surface), part frame, mm.
    part_normal : (N, 3)
        Outward unit surface normal at ``part_point``, part frame.
    part_R_sur : (N, 3, 3)
        Sur frame ``[n_sur o_sur a_sur]`` (columns) in the part frame.
    table_q : (N, K)
        Every table joint (fixed ones included), rad, wrapped to ``(-pi, pi]``.
    table_q_unwrapped : (N, K)
        The same, continuous along the seam.
    table_branch : (N,) int8
        ``0`` / ``1``: branch ``sigma = +1`` / ``-1`` of the table IK; ``-1``: previous
        ``q_b`` kept (see :mod:`weldgen.table`).
    psi : (N,)
        Rotation of the sur frame about world z (eq. 14), rad, ``(-pi, pi]``.
    O_T_part : (N, 4, 4)
        Part frame in the world ``O_T_Torg prod(table DH) Tbl_T_Part``, mm.
    world_point : (N, 3)
        Weld point in the world O, mm.
    O_R_sur : (N, 3, 3)
        Sur frame in the world (from the table forward kinematics); equals
        ``Rz(psi)`` (down-hand) to round-off.
    O_T_tool : (N, 4, 4)
        Torch tip pose in the world, ``O_T_sur sur_T_tool``, mm; the weld point is
        ``tip + stickout * z_tool``.
    downhand_error : (N,)
        Angle between the world normal and world +z, rad (recomputed by forward
        kinematics; at most ``weldgen.table.DOWNHAND_TOL``).
    backend : str
        Kernel backend used, ``"c"`` (built-in and seam kernels in C) or ``"numpy"``.
    """

    lam: FloatArray
    s: FloatArray
    t: FloatArray
    length: float
    part_point: FloatArray
    part_normal: FloatArray
    part_R_sur: FloatArray
    table_q: FloatArray
    table_q_unwrapped: FloatArray
    table_branch: NDArray[np.int8]
    psi: FloatArray
    O_T_part: FloatArray
    world_point: FloatArray
    O_R_sur: FloatArray
    O_T_tool: FloatArray
    downhand_error: FloatArray
    backend: str

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return int(self.lam.shape[0])


def _frozen(a: FloatArray) -> FloatArray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def weld_trajectory(cell: Cell, *, backend: str | None = None) -> WeldTrajectory:
    """Step 1 for ``cell``: every sample's world weld point, sur frame, torch and table.

    Parameters
    ----------
    cell
        A validated cell (:func:`weldgen.cell.load_cell`).
    backend
        ``"c"``, ``"numpy"`` or None (default: C where possible, ``WELDGEN_BACKEND``).

    Returns
    -------
    WeldTrajectory

    Raises
    ------
    weldgen.geometry_errors.GeometryError
        The seam leaves the surface, the surface has no normal, the seam stops, or the
        table cannot make the normal vertical (the message names where).
    """
    builtin = library(backend)
    seam_kernels = seam_library(cell, backend=backend)
    seam = sample_seam(cell, seam_kernels)
    motion = solve_table(cell.table, seam.R_part_sur, builtin, lam=seam.lam)
    both_c = builtin.backend == seam_kernels.backend == "c"
    out = assemble_weld_trajectory(cell, seam, motion, motion.O_T_Tbl, both_c=both_c)
    _check_outputs(out)
    return out


def assemble_weld_trajectory(
    cell: Cell,
    seam: SeamSamples,
    motion: TableMotion,
    O_T_Tbl: FloatArray,
    *,
    both_c: bool,
) -> WeldTrajectory:
    """The :class:`WeldTrajectory` of ``cell`` from its seam samples and table motion.

    The last part of :func:`weld_trajectory`, shared with the layout search, which
    samples the seam once and moves the table (``O_T_Tbl``, (N, 4, 4), mm, the table
    top in the world frame) between candidates: world weld points and sur frames, the
    torch pose (Sph transform, Fig. 5) and the down-hand error. ``both_c`` says the
    built-in and the seam kernels ran in C.
    """
    O_T_part = O_T_Tbl @ np.asarray(cell.table.part, dtype=float)
    O_R_part = O_T_part[:, :3, :3]
    world_point = np.einsum("nij,nj->ni", O_R_part, seam.point) + O_T_part[:, :3, 3]
    O_R_sur = O_R_part @ seam.R_part_sur
    O_T_sur = np.zeros((seam.lam.shape[0], 4, 4))
    O_T_sur[:, :3, :3], O_T_sur[:, :3, 3], O_T_sur[:, 3, 3] = O_R_sur, world_point, 1.0
    n_world = O_R_sur[..., 2]
    return WeldTrajectory(
        lam=seam.lam,
        s=seam.s,
        t=seam.t,
        length=seam.length,
        part_point=seam.point,
        part_normal=_frozen(seam.normal),
        part_R_sur=seam.R_part_sur,
        table_q=motion.q,
        table_q_unwrapped=motion.q_unwrapped,
        table_branch=motion.branch,
        psi=motion.psi,
        O_T_part=_frozen(O_T_part),
        world_point=_frozen(world_point),
        O_R_sur=_frozen(O_R_sur),
        O_T_tool=_frozen(torch_pose(O_T_sur, cell.torch)),
        downhand_error=_frozen(np.arctan2(np.hypot(n_world[:, 0], n_world[:, 1]), n_world[:, 2])),
        backend="c" if both_c else "numpy",
    )


def _check_outputs(traj: WeldTrajectory, tol: float = 1e-9) -> None:
    """Internal consistency: every array finite, the world sur frame ``Rz(psi)`` (eq. 14).

    The seam and table checks before this raise a :class:`GeometryError` for every
    faulty input, so a failure here is a bug.
    """
    bad = [
        k for k, v in vars(traj).items() if isinstance(v, np.ndarray) and not np.isfinite(v).all()
    ]
    if bad:
        raise RuntimeError(f"internal error: non-finite Step 1 outputs {bad}")
    c, s = np.cos(traj.psi), np.sin(traj.psi)
    Rz = np.zeros_like(traj.O_R_sur)
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
    err = np.abs(traj.O_R_sur - Rz).max(initial=0.0)
    if not err <= tol:
        raise RuntimeError(f"internal error: the world sur frame differs from Rz(psi) by {err:.3g}")
