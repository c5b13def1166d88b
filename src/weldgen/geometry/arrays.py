"""The array type the runtime's signatures name (``FloatArray``, a float64 NumPy array) and
the read-only arrays that frozen dataclasses hold (:func:`frozen`, :func:`frozen_product`,
:func:`read_only_view`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

__all__ = ["FloatArray", "frozen", "frozen_product", "read_only_view"]

#: A float64 array of any shape (the shape is stated in each docstring).
FloatArray = NDArray[np.float64]


def frozen(a: ArrayLike, dtype: DTypeLike | None = None) -> NDArray:
    """``a`` as a C-contiguous read-only array (of ``dtype`` if given); no copy where ``a``
    already is one (it is then made read-only itself)."""
    out = np.ascontiguousarray(a, dtype=dtype)
    out.setflags(write=False)
    return out


def read_only_view(a: NDArray) -> NDArray:
    """A read-only view of ``a`` (no copy; ``a`` itself keeps its flags)."""
    v = a.view()
    v.setflags(write=False)
    return v


def frozen_product(A: ArrayLike, B: ArrayLike) -> NDArray[np.float64]:
    """``A @ B`` (stacks of matrices, or a stack by one matrix), read-only."""
    out = np.matmul(A, B)
    out.setflags(write=False)
    return out
