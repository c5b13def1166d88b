"""The array type the runtime's signatures name: ``FloatArray``, a float64 NumPy array."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["FloatArray"]

#: A float64 array of any shape (the shape is stated in each docstring).
FloatArray = NDArray[np.float64]
