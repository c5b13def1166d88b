"""Shared helpers for the numeric checks run on emitted kernels by ``make derive``.

Each kernel-group module of :mod:`weldgen_derive.groups` defines
``check(module) -> {name: residual}``;
the driver loads the just-emitted NumPy text with :func:`load_module` and fails
when a residual exceeds the group's ``TOLERANCE``.
"""

from __future__ import annotations

import types

import numpy as np

__all__ = ["load_module", "random_rotation", "wrap_angle"]


def load_module(name: str, source: str) -> types.ModuleType:
    """Execute emitted NumPy kernel text (our own generated code) as a module."""
    mod = types.ModuleType(name)
    exec(compile(source, f"<generated {name}>", "exec"), mod.__dict__)
    return mod


def wrap_angle(x: np.ndarray) -> np.ndarray:
    """Angles to (-pi, pi]."""
    return -((-x + np.pi) % (2 * np.pi) - np.pi)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A random proper rotation matrix (3x3), from the QR of a Gaussian matrix."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q
