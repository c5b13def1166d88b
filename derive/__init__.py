"""Symbolic derivations of weldgen (build time; SymPy) and their code generation.

Subpackages, each importing only from those listed after it:

* :mod:`.audit`: the paper audit (``generated/REPORT.md``, ``report.json``) and the
  equation index (``generated/EQUATIONS.md``);
* :mod:`.groups`: the kernel groups (specs built from the derivations, with the
  numeric check of the emitted kernels); :mod:`.groups.cell` is the per-cell seam group;
* :mod:`.derivations`: one concept of the paper (Ahmad & Luo) per module, returning
  SymPy expressions;
* :mod:`.codegen`: specs, printers, op counting, the emitted C helpers, templates.

``python -m weldgen_derive`` (``make derive``) writes ``generated/``. The package never
imports the runtime ``weldgen`` and uses relative imports only.

The runtime derives the kernels of one cell through this module's three names,
resolved on first access so that ``import weldgen_derive`` alone loads no SymPy:

* :data:`SEAM_GROUP_NAME`: the per-cell group's name (files ``wg_<name>.*``);
* :func:`seam_group`: ``seam_group(surface, r, alpha, z) -> KernelGroup``;
* :func:`emit_group`: ``emit_group(group) -> EmittedGroup`` (files and manifest);

and :func:`seam_sources`, the files whose text the per-cell kernels depend on.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["SEAM_GROUP_NAME", "emit_group", "seam_group", "seam_sources"]

_LAZY = {
    "SEAM_GROUP_NAME": (".groups.cell", "GROUP"),
    "seam_group": (".groups.cell", "seam_group"),
    "emit_group": (".codegen", "emit_group"),
}

_ROOT = Path(__file__).resolve().parent


def seam_sources() -> list[Path]:
    """The files the per-cell seam kernels are derived and emitted from, sorted.

    The seam derivation, the per-cell group, the whole of :mod:`.codegen` (its modules
    and templates); a change to any of them changes the emitted text, so
    a cache of per-cell kernels keys on their contents.
    """
    files = [_ROOT / "derivations" / "seam.py", _ROOT / "groups" / "cell.py"]
    files += (_ROOT / "codegen").glob("*.py")
    files += (_ROOT / "codegen" / "templates").glob("*.j2")
    return sorted(files)


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    module, attr = _LAZY[name]
    value = getattr(importlib.import_module(module, __name__), attr)
    globals()[name] = value
    return value
