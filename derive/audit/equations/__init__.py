"""Every numbered equation the method uses (eqs. 6-58, appendix), re-derived and judged.

The findings were worked out in :mod:`weldgen_derive.derivations` and are collected here
by topic, not redone: :mod:`.seam` (eqs. 6-13, 51-54), :mod:`.table` (eqs. 14-15,
Section V), :mod:`.arm` (eqs. 16-24, 48, appendix), :mod:`.track` (eqs. 25-49, 56-58),
:mod:`.readings` (the track model reading by reading), :mod:`.opw` (the OPW class,
not in the paper: the WV15 reduction and the OPW kernels), :mod:`.opw_track` (the track
generalised to the OPW class: not the paper's, unnumbered rows). Each section function returns
:class:`~weldgen_derive.audit.evidence.Row` objects: the printed form (a key of
:data:`weldgen_derive.audit.paper_text.PRINTED`), the derived form (``sympy.latex`` of the
expression used), a verdict, the evidence (the residual of the print as it reads against
the derivation and, for a typo or a convention, of the corrected print; bucketed by
:class:`~weldgen_derive.audit.evidence.Evidence`) and the derivation functions.

Residuals are relative (``|printed - derived| / max(1, |derived|)``) unless the row
states a unit; angles are compared wrapped to ``(-pi, pi]``.
"""

from __future__ import annotations

from ..evidence import Row
from ._common import SEED
from .arm import arm_rows
from .opw import opw_rows
from .opw_track import opw_track_rows
from .readings import track_readings
from .seam import seam_rows
from .table import table_rows
from .track import TRACK_N, TRACK_SEED, track_findings, track_rows

__all__ = [
    "SEED",
    "TRACK_N",
    "TRACK_SEED",
    "all_rows",
    "arm_rows",
    "opw_rows",
    "opw_track_rows",
    "seam_rows",
    "table_rows",
    "track_findings",
    "track_readings",
    "track_rows",
]


def all_rows() -> list[Row]:
    """Every row of the report, in equation order (numbered heads first, then by text)."""
    rows = (
        seam_rows() + table_rows() + arm_rows() + track_rows() + opw_rows() + opw_track_rows()
    )

    def key(row: Row) -> tuple[int, str]:
        head = row.eq.split("-")[0]
        return (int(head) if head.isdigit() else 1000, row.eq)

    return sorted(rows, key=key)
