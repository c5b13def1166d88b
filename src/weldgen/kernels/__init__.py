"""The generated kernels, loaded once: C through cffi, NumPy as the fallback.

``weldgen.kernels.backend`` is ``"c"`` or ``"numpy"``: which kernels the runtime
uses. The C kernels are compiled on first use and cached (see
:mod:`weldgen.kernels._cbuild` for the cache location); where no C compiler is
available the NumPy kernels are used with a :class:`RuntimeWarning`. Setting the
environment variable ``WELDGEN_BACKEND=numpy`` forces the NumPy kernels
(``WELDGEN_BACKEND=c`` makes a failed C build an error instead of a fallback).

Every kernel call returns a named tuple of its outputs, the fields named as in the
manifest (:func:`result_type`; :mod:`weldgen.kernels._library`).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

from ..errors import ConfigurationError
from ._cbuild import build_c_module, cache_dir
from ._library import KernelLibrary
from ._manifest import Manifest, load_manifest, result_type, shipped_manifest, status_bits

__all__ = [
    "KernelLibrary",
    "backend",
    "cache_dir",
    "library",
    "load_library",
    "result_type",
    "status_bits",
]


@cache
def library(backend: str | None = None) -> KernelLibrary:
    """The kernel library for ``backend`` (``"c"``, ``"numpy"``, or None = default).

    The default honours ``WELDGEN_BACKEND`` and otherwise prefers C.
    """
    return _bind_backend(shipped_manifest(), backend, lambda manifest: build_c_module(manifest))


def load_library(
    root: Path, backend: str | None = None, *, build_dir: Path | None = None
) -> KernelLibrary:
    """The kernels of any manifest folder ``root`` (e.g. a per-cell cache entry).

    Same backend rules as :func:`library`; the NumPy modules are loaded from their
    files, the C extension is built from the folder's sources and cached in
    ``build_dir`` (default :func:`cache_dir`). Not memoised.
    """
    return _bind_backend(
        load_manifest(Path(root)), backend, lambda manifest: build_c_module(manifest, build_dir)
    )


def _bind_backend(
    manifest: Manifest, backend: str | None, build: Callable[[Manifest], ModuleType]
) -> KernelLibrary:
    wanted = backend or os.environ.get("WELDGEN_BACKEND", "").strip().lower() or None
    if wanted not in (None, "c", "numpy"):
        raise ConfigurationError(f"WELDGEN_BACKEND must be 'c' or 'numpy', got {wanted!r}")
    if wanted == "numpy":
        return KernelLibrary(manifest, "numpy")
    try:
        module = build(manifest)
    except Exception as exc:  # no compiler, no headers, ...
        if wanted == "c":
            raise ConfigurationError(
                f"cannot build the C kernels ({type(exc).__name__}: {exc}); install a C "
                "compiler (cc), or do not ask for the C backend (WELDGEN_BACKEND=c) to "
                "fall back to the NumPy kernels"
            ) from exc
        warnings.warn(
            f"weldgen: C kernels unavailable ({type(exc).__name__}: {exc}); using NumPy kernels",
            RuntimeWarning,
            stacklevel=3,
        )
        return KernelLibrary(manifest, "numpy")
    return KernelLibrary(manifest, "c", module)


def __getattr__(name: str) -> Any:
    if name == "backend":
        return library().backend
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
