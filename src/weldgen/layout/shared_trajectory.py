"""Step 1 shared between candidate layouts of one cell.

Public name: :class:`SharedWeldTrajectory`. The seam samples are computed once per cell,
the table's down-hand joints reused while the rotations of ``[table] base`` and ``[table]
part`` stay the same, and the forward chain (kernel ``table_pose``) recomputed per
candidate; what is shared and why is in docs/layout.md, "The search". A candidate's
:class:`~weldgen.planning.weld_trajectory.WeldTrajectory` is made by
:func:`~weldgen.planning.weld_trajectory.assemble_weld_trajectory`, as in
:func:`~weldgen.planning.weld_trajectory.weld_trajectory`, so the two are bit-identical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..cell import Cell, Table
from ..kernels import library
from ..kernels.cell_kernels import seam_library
from ..planning.seam import SeamSamples, sample_seam
from ..planning.table import TableMotion, TablePose, TableTransforms, table_transforms
from ..planning.weld_trajectory import (
    WeldTrajectory,
    assemble_weld_trajectory,
    solve_downhand_table,
    table_pose_of_motion,
)

__all__ = ["SharedWeldTrajectory"]


def _rotation_key(table: Table) -> tuple[bytes, ...]:
    """What the down-hand solution depends on: the rotations and the table's joints."""
    fixed = np.array(sorted(table.fixed.items()), dtype=float).reshape(-1, 2)
    return (np.ascontiguousarray(table.base[:3, :3]).tobytes(),
            np.ascontiguousarray(table.part[:3, :3]).tobytes(),
            np.ascontiguousarray(table.dh).tobytes(), fixed.tobytes())  # fmt: skip


@dataclass
class _TableEntry:
    key: tuple[bytes, ...]
    motion: TableMotion | None
    error: Exception | None
    #: table_transforms of the key's table (DH rows and fixed joints are in the key),
    #: folded on the first reuse and kept for the next candidates
    transforms: TableTransforms | None = None


class SharedWeldTrajectory:
    """Step 1 of the candidates of one cell (same part, seam, process, table joints).

    Parameters
    ----------
    cell
        Any candidate of the layout search (the start cell): its seam is sampled once.
    backend
        Kernel backend, as for :func:`weldgen.planning.weld_trajectory.weld_trajectory`.
    """

    def __init__(self, cell: Cell, *, backend: str | None = None) -> None:
        self.builtin = library(backend)
        self.seam_kernels = seam_library(cell, backend=backend)
        self.seam: SeamSamples = sample_seam(cell, self.seam_kernels)
        self._table: _TableEntry | None = None

    @property
    def n_samples(self) -> int:
        return int(self.seam.lam.shape[0])

    def _table_motion(self, cell: Cell) -> tuple[TableMotion, TablePose]:
        """The table joints for ``cell`` (solved, or reused for equal rotations) and their
        forward chain with this candidate's table base, part mounting and torch."""
        key = _rotation_key(cell.table)
        entry = self._table
        if entry is None or entry.key != key:
            try:
                motion, pose = solve_downhand_table(cell, self.seam, self.builtin)
            except Exception as exc:  # re-raised for every candidate of this rotation
                self._table = _TableEntry(key, None, exc)
                raise
            self._table = _TableEntry(key, motion, None)
            return motion, pose
        if entry.error is not None:
            raise entry.error
        assert entry.motion is not None
        if entry.transforms is None:
            entry.transforms = table_transforms(cell.table)
        pose = table_pose_of_motion(
            cell, self.seam, entry.motion, self.builtin, transforms=entry.transforms
        )
        return entry.motion, pose

    def weld(self, cell: Cell) -> WeldTrajectory:
        """Step 1 of candidate ``cell``: world weld points, sur frames, table, torch.

        Raises
        ------
        weldgen.errors.TableUnreachableError
            The table cannot make the normal vertical with this table base or mounting.
        """
        motion, pose = self._table_motion(cell)
        both_c = self.builtin.backend == self.seam_kernels.backend == "c"
        return assemble_weld_trajectory(cell, self.seam, motion, pose, both_c=both_c)
