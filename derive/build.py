"""The kernel groups of ``generated/``: discovered from ``derive/kernels_*.py``.

Each such module defines ``ORDER`` (emission order), ``group() -> KernelGroup``
(the specs, from its derivation module), ``check(module) -> dict[str, float]``
(numeric residuals of the emitted NumPy kernels against an independent
computation) and ``TOLERANCE``. Adding a group is adding one module.
"""

from __future__ import annotations

import importlib
import pkgutil
import types
from pathlib import Path

__all__ = ["group_modules"]


def group_modules() -> list[types.ModuleType]:
    """Every ``kernels_*`` module of this package, sorted by ``(ORDER, name)``."""
    here = Path(__file__).resolve().parent
    names = sorted(
        m.name for m in pkgutil.iter_modules([str(here)]) if m.name.startswith("kernels_")
    )
    mods = [importlib.import_module(f".{n}", __package__) for n in names]
    for m in mods:
        for attr in ("ORDER", "group", "check", "TOLERANCE"):
            if not hasattr(m, attr):
                raise AttributeError(f"{m.__name__} lacks {attr}")
    return sorted(mods, key=lambda m: (m.ORDER, m.__name__))
