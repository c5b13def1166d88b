"""Backend selection, the NumPy fallback, and the C build cache."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import weldgen.kernels as kernels


def _backend_in_subprocess(env: dict[str, str]) -> str:
    code = "import weldgen.kernels as k; print(k.backend)"
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code], env={**os.environ, **env},
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    return out.stdout.strip()


def test_env_forces_numpy():
    assert _backend_in_subprocess({"WELDGEN_BACKEND": "numpy"}) == "numpy"


def test_default_is_c_where_a_compiler_exists():
    assert _backend_in_subprocess({"WELDGEN_BACKEND": ""}) == "c"


def test_bad_env_value_is_a_clear_error(monkeypatch):
    kernels.library.cache_clear()
    monkeypatch.setenv("WELDGEN_BACKEND", "fortran")
    try:
        with pytest.raises(ValueError, match="WELDGEN_BACKEND"):
            kernels.library()
    finally:
        kernels.library.cache_clear()


def test_fallback_to_numpy_with_a_warning(monkeypatch):
    def no_compiler(_manifest):
        raise OSError("cc: not found")

    kernels.library.cache_clear()
    monkeypatch.delenv("WELDGEN_BACKEND", raising=False)
    monkeypatch.setattr(kernels, "build_c_module", no_compiler)
    try:
        with pytest.warns(RuntimeWarning, match="using NumPy kernels"):
            lib = kernels.library()
        assert lib.backend == "numpy"
        (T,) = lib.arm_fk(np.zeros(6))
        assert T.shape == (4, 4)
    finally:
        kernels.library.cache_clear()


_BUILD = (
    "from weldgen.kernels import _cbuild, _manifest\n"
    "m = _cbuild.build_c_module(_manifest.load_manifest())\n"
    "import numpy as np\n"
    "out = np.empty(16)\n"
    "m.lib.weldgen_arm_fk(m.ffi.from_buffer('double[]', np.zeros(6)), "
    "m.ffi.from_buffer('double[]', out))\n"
    "print(out[3])\n"
)


def _build_in_subprocess(cache) -> str:
    # Never load the extension in this process: the test overwrites the file.
    out = subprocess.run(
        [sys.executable, "-c", _BUILD], env={**os.environ, "WELDGEN_CACHE_DIR": str(cache)},
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    return out.stdout.strip()


def _damage(path, how: str) -> None:
    """Corrupt a compiled extension: garbage, or truncated to half or to nothing."""
    data = path.read_bytes()
    path.write_bytes({"garbage": b"\x7fELF truncated", "half": data[: len(data) // 2],
                      "empty": b""}[how])  # fmt: skip


@pytest.mark.parametrize("damage", ["garbage", "half", "empty"])
def test_cache_rebuilds_a_corrupted_entry(tmp_path, damage):
    assert float(_build_in_subprocess(tmp_path)) == 1000.0  # px of FK at q = 0
    built = list(tmp_path.glob("_weldgen_kernels_*"))
    assert len(built) == 1
    size = built[0].stat().st_size
    _damage(built[0], damage)
    assert float(_build_in_subprocess(tmp_path)) == 1000.0
    assert built[0].stat().st_size == size
    assert built[0].stat().st_size > 1000
    assert not list(tmp_path.glob(".build-*")), "temporary build folders left behind"
