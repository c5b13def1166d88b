"""derive/codegen/fastmath.py: the emitted weldgen_atan2, compiled, against the C
library's atan2."""

from __future__ import annotations

import ctypes
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from weldgen_derive.codegen import fastmath

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")


@pytest.fixture(scope="module")
def c_atan2(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    d = tmp_path_factory.mktemp("fastmath")
    src = d / "a.c"
    src.write_text(
        "#include <math.h>\n#include <stddef.h>\n" + fastmath.c_source() + "\n"
        "void many(size_t n, const double *y, const double *x, double *out)\n"
        "{ for (size_t i = 0; i < n; ++i) out[i] = weldgen_atan2(y[i], x[i]); }\n"
        "void mm(size_t n, const double *a, const double *b, double *mx, double *mn)\n"
        "{ for (size_t i = 0; i < n; ++i) {\n"
        "    mx[i] = weldgen_max(a[i], b[i]); mn[i] = weldgen_min(a[i], b[i]); } }\n"
        "void pick(size_t n, const int *c, const double *a, const double *b, double *out)\n"
        "{ for (size_t i = 0; i < n; ++i) out[i] = weldgen_pick(c[i], a[i], b[i]); }\n"
    )
    lib = d / "a.so"
    # the flags of the kernel build (weldgen/kernels/_cbuild.py)
    subprocess.run(["cc", "-O3", "-fno-math-errno", "-std=c99", "-shared", "-fPIC", str(src),
                    "-o", str(lib), "-lm"], check=True)  # fmt: skip
    return ctypes.CDLL(str(Path(lib)))


def _run(lib: ctypes.CDLL, y: np.ndarray, x: np.ndarray) -> np.ndarray:
    y, x = np.ascontiguousarray(y, float), np.ascontiguousarray(x, float)
    out = np.empty_like(y)
    ptr = ctypes.POINTER(ctypes.c_double)
    lib.many(ctypes.c_size_t(len(y)), y.ctypes.data_as(ptr), x.ctypes.data_as(ptr),
             out.ctypes.data_as(ptr))  # fmt: skip
    return out


def test_within_one_ulp_of_pi_everywhere(c_atan2: ctypes.CDLL) -> None:
    rng = np.random.default_rng(3)
    scale = 10.0 ** rng.uniform(-300, 300, (2, 200_000))
    y, x = rng.normal(size=200_000) * scale[0], rng.normal(size=200_000) * scale[1]
    th = np.linspace(-math.pi, math.pi, 100_001)
    y, x = np.concatenate([y, np.sin(th)]), np.concatenate([x, np.cos(th)])
    ref = np.arctan2(y, x)
    got = _run(c_atan2, y, x)
    assert np.abs(got - ref).max() <= math.ulp(math.pi)
    # small angles keep their relative accuracy
    small = np.abs(ref) < 1e-3
    assert (np.abs(got - ref)[small] <= 4 * np.spacing(np.abs(ref[small])) + 1e-300).all()


def test_c_text_is_what_the_numpy_model_computes(c_atan2: ctypes.CDLL) -> None:
    rng = np.random.default_rng(4)
    y, x = rng.normal(size=50_000), rng.normal(size=50_000)
    assert np.array_equal(_run(c_atan2, y, x), fastmath.evaluate(y, x))


def test_signed_zeros_and_axes(c_atan2: ctypes.CDLL) -> None:
    y = np.array([0.0, -0.0, 0.0, -0.0, 1.0, -1.0, 1.0, -1.0, 0.0, -0.0])
    x = np.array([1.0, 1.0, -1.0, -1.0, 0.0, 0.0, -0.0, -0.0, 0.0, -0.0])
    got = _run(c_atan2, y, x)
    ref = np.array([math.atan2(a, b) for a, b in zip(y, x, strict=True)])
    assert np.array_equal(got, ref)
    assert np.array_equal(np.signbit(got), np.signbit(ref))


def test_nan_propagates(c_atan2: ctypes.CDLL) -> None:
    y = np.array([math.nan, 1.0, math.nan, -0.0])
    x = np.array([1.0, math.nan, math.nan, math.nan])
    assert np.isnan(_run(c_atan2, y, x)).all()


def test_max_min_are_fmax_fmin(c_atan2: ctypes.CDLL) -> None:
    a = np.array([1.0, -2.0, math.nan, 3.0, math.nan, -0.0, 5.0])
    b = np.array([2.0, -3.0, 4.0, math.nan, math.nan, 7.0, 5.0])
    mx, mn = np.empty_like(a), np.empty_like(a)
    ptr = ctypes.POINTER(ctypes.c_double)
    c_atan2.mm(ctypes.c_size_t(len(a)), a.ctypes.data_as(ptr), b.ctypes.data_as(ptr),
               mx.ctypes.data_as(ptr), mn.ctypes.data_as(ptr))  # fmt: skip
    np.testing.assert_array_equal(mx, np.fmax(a, b))
    np.testing.assert_array_equal(mn, np.fmin(a, b))


def test_pick_keeps_the_bits(c_atan2: ctypes.CDLL) -> None:
    c = np.array([1, 0, 7, 0], dtype=np.intc)
    a = np.array([-0.0, 1.0, math.inf, 2.0])
    b = np.array([0.0, math.nan, 3.0, -math.inf])
    out = np.empty_like(a)
    ptr = ctypes.POINTER(ctypes.c_double)
    c_atan2.pick(ctypes.c_size_t(len(a)), c.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
                 a.ctypes.data_as(ptr), b.ctypes.data_as(ptr), out.ctypes.data_as(ptr))  # fmt: skip
    assert np.signbit(out[0]) and math.isnan(out[1]) and out[2] == math.inf
    assert out[3] == -math.inf
