"""The kernel groups of ``generated/``: the modules of :mod:`weldgen_derive.groups`.

A group module defines ``ORDER`` (emission order), ``group() -> KernelGroup`` (the
specs, from its derivation module), ``check(module) -> dict[str, float]`` (numeric
residuals of the emitted NumPy kernels against an independent computation) and
``TOLERANCE``. A module of the package without ``ORDER`` (the per-cell group
:mod:`weldgen_derive.groups.cell`) is not part of ``generated/``. Adding a group is
adding one module.
"""

from __future__ import annotations

import importlib
import pkgutil
import types

from . import groups

__all__ = ["group_modules"]

_REQUIRED = ("ORDER", "group", "check", "TOLERANCE")


def group_modules() -> list[types.ModuleType]:
    """Every module of :mod:`.groups` that defines ``ORDER``, sorted by ``(ORDER, name)``.

    Raises
    ------
    AttributeError
        A module with ``ORDER`` lacks one of ``group``, ``check``, ``TOLERANCE``.
    """
    names = sorted(
        m.name for m in pkgutil.iter_modules(groups.__path__) if not m.name.startswith("_")
    )
    mods = [importlib.import_module(f"{groups.__name__}.{n}") for n in names]
    mods = [m for m in mods if hasattr(m, "ORDER")]
    for m in mods:
        for attr in _REQUIRED:
            if not hasattr(m, attr):
                raise AttributeError(f"{m.__name__} lacks {attr}")
    return sorted(mods, key=lambda m: (m.ORDER, m.__name__))
