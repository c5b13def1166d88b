"""Compile the generated C kernels once with cffi and cache the extension module.

The cache key is a hash of the C sources, headers, cdef, compiler flags and the
Python ABI, so a stale build is never loaded. Location: ``$WELDGEN_CACHE_DIR``,
else ``$XDG_CACHE_HOME/weldgen``, else ``~/.cache/weldgen``; safe to delete.
Builds go to a private temporary folder and are moved into place atomically, so
concurrent processes and interrupted builds never load a half-written file.

Beside each extension ``NAME.so`` a file ``.NAME.so.sha256`` holds its SHA-256, written
after it. An extension whose digest file is missing or does not match (truncated,
edited, a build interrupted between the two files) is rebuilt before it is loaded: a
truncated shared library can still load and then crash when a function in its lost
part is called.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import shutil
import sys
import sysconfig
import tempfile
from pathlib import Path
from types import ModuleType

from ._manifest import Manifest

__all__ = ["CFLAGS", "build_c_module", "cache_dir"]

CFLAGS = ["-O3", "-fno-math-errno", "-std=c99"]


def cache_dir() -> Path:
    env = os.environ.get("WELDGEN_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "weldgen"


def _cdef(manifest: Manifest) -> str:
    lines = []
    for spec in manifest.kernels.values():
        lines += [p + ";" for p in spec.c_prototypes]
    return "\n".join(lines)


def _key(manifest: Manifest, cdef: str) -> str:
    h = hashlib.sha256()
    for g in manifest.groups:
        for name in (g["c"], g["h"]):
            h.update(name.encode())
            h.update((manifest.root / name).read_bytes())
    h.update(cdef.encode())
    h.update(" ".join(CFLAGS).encode())
    h.update((sysconfig.get_config_var("EXT_SUFFIX") or "").encode())
    h.update(sys.version.encode())
    return h.hexdigest()[:16]


def _import_extension(name: str, path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def build_c_module(manifest: Manifest, target_dir: Path | None = None) -> ModuleType:
    """Return the compiled cffi module (``.lib``, ``.ffi``), building it if needed.

    ``manifest.root`` may be any folder holding a manifest, its C sources and a
    ``weldgen_kernels.h`` that includes every group header (``generated/``, or a
    per-cell folder of :mod:`weldgen.kernels.cell_kernels`). The extension is cached in
    ``target_dir`` (default :func:`cache_dir`).

    Raises whatever the compiler raises (e.g. ``cffi.VerificationError``) when no
    C compiler is available; the caller falls back to NumPy.
    """
    import cffi

    cdef = _cdef(manifest)
    key = _key(manifest, cdef)
    name = f"_weldgen_kernels_{key}"
    target_dir = Path(target_dir) if target_dir is not None else cache_dir()
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    target = target_dir / f"{name}{suffix}"
    digest = target.with_name(f".{target.name}.sha256")
    if target.is_file() and _intact(target, digest):
        try:
            return _import_extension(name, target)
        except ImportError:
            pass
    for path in (digest, target):  # corrupted, truncated or half built: rebuild
        path.unlink(missing_ok=True)
    target_dir.mkdir(parents=True, exist_ok=True)
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    ffi.set_source(
        name,
        '#include "weldgen_kernels.h"',
        sources=[str(p) for p in manifest.c_sources()],
        include_dirs=[str(manifest.root)],
        extra_compile_args=CFLAGS,
        libraries=["m"],
    )
    with tempfile.TemporaryDirectory(dir=target_dir, prefix=".build-") as tmp:
        built = Path(ffi.compile(tmpdir=tmp, verbose=False))
        staged = Path(tmp) / ("staged" + suffix)
        shutil.copyfile(built, staged)
        staged_digest = Path(tmp) / "staged.sha256"
        staged_digest.write_text(_sha256(staged) + "\n")
        os.replace(staged, target)
        os.replace(staged_digest, digest)
    return _import_extension(name, target)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _intact(target: Path, digest: Path) -> bool:
    """True if ``digest`` holds the SHA-256 of ``target``."""
    try:
        return digest.read_text().strip() == _sha256(target)
    except (OSError, ValueError):
        return False
