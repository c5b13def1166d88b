"""Runs of a boolean mask along the samples (NumPy): the one home of the operation."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["first_where", "index_runs", "runs"]


def runs(mask: ArrayLike) -> list[tuple[int, int]]:
    """The half-open ranges ``[a, b)`` of the runs of True in ``mask`` (N,), in order.

    Examples
    --------
    >>> runs([False, True, True, False, True])
    [(1, 3), (4, 5)]
    """
    flags = np.asarray(mask, dtype=bool).astype(np.int8)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], flags, [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def index_runs(idx: ArrayLike) -> list[tuple[int, int]]:
    """The runs of consecutive values of the ascending indices ``idx``, as inclusive
    ``(first, last)`` pairs.

    Examples
    --------
    >>> index_runs([3, 4, 5, 9, 12, 13])
    [(3, 5), (9, 9), (12, 13)]
    """
    out: list[tuple[int, int]] = []
    for i in np.asarray(idx, dtype=np.intp).tolist():
        if out and i == out[-1][1] + 1:
            out[-1] = (out[-1][0], i)
        else:
            out.append((i, i))
    return out


def first_where(mask: ArrayLike, values: ArrayLike) -> float:
    """``values`` at the first True of ``mask`` (which must have one), as a float."""
    return float(np.asarray(values)[np.flatnonzero(mask)[0]])
