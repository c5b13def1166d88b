"""The user error of ``weldgen layout``: :class:`LayoutError`."""

from __future__ import annotations

from ..errors import WeldgenError, one_line

__all__ = ["LayoutError"]


class LayoutError(WeldgenError):
    """A ``weldgen layout`` setting that cannot be used: a ``--vary`` key that is not a
    layout key, an empty or non-numeric range, an unknown weight, a Dask cluster that
    cannot be reached or Dask not installed. The message is one line naming the option.
    """

    def __init__(self, message: str) -> None:
        super().__init__(one_line(message))
