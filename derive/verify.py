"""Shared helpers for the numeric checks run on emitted kernels by ``make derive``.

Each ``derive/kernels_<group>.py`` defines ``check(module) -> {name: residual}``;
the driver loads the just-emitted NumPy text with :func:`load_module` and fails
when a residual exceeds the group's ``TOLERANCE``.
"""

from __future__ import annotations

import types

import numpy as np

__all__ = ["load_module", "wrap_angle"]


def load_module(name: str, source: str) -> types.ModuleType:
    """Execute emitted NumPy kernel text (our own generated code) as a module."""
    mod = types.ModuleType(name)
    exec(compile(source, f"<generated {name}>", "exec"), mod.__dict__)
    return mod


def wrap_angle(x: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi]."""
    return -((-x + np.pi) % (2 * np.pi) - np.pi)
