"""The one timing loop of the benchmarks: a call repeated after a warm-up, in ns."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

__all__ = ["repeat_ns"]


def repeat_ns(fn: Callable[[], object], repeats: int, warm: int = 1) -> np.ndarray:
    """``fn()`` timed ``repeats`` times (ns, ``time.perf_counter_ns``) after ``warm``
    untimed calls."""
    for _ in range(warm):
        fn()
    out = np.empty(repeats)
    for k in range(repeats):
        t0 = time.perf_counter_ns()
        fn()
        out[k] = time.perf_counter_ns() - t0
    return out
