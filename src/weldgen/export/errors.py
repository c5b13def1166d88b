"""The one user error of the exports: a plan folder or cell that cannot be exported.

Writing problems (an existing output file without ``--force``, a folder that cannot be
written) are :class:`weldgen.plan_output.OutputError`, as for ``weldgen plan``.
"""

from __future__ import annotations

from ..errors import WeldgenError, one_line

__all__ = ["ExportError"]


class ExportError(WeldgenError):
    """A plan folder (``trajectory.csv``, ``cell.json``) or cell that cannot be exported.

    The message is one line naming the file and, where there is one, the key or column:
    ``out/cell.json: [robot] dh: expected 6 rows of 4 numbers, got 5 row(s)``.
    """

    def __init__(self, message: str) -> None:
        super().__init__(one_line(message))
