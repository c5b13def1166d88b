"""Uniform Python access to the generated kernels, on either backend.

Public name: :class:`KernelLibrary`: every kernel of the manifest as a method taking NumPy
arrays with leading batch axes and returning its outputs as a named tuple
(:func:`~weldgen.kernels._manifest.result_type`, the same type on both backends;
docs/architecture.md, "Kernel results"). The C backend calls the generated ``*_batch``
loop, the NumPy backend the generated vectorised functions. ``out=`` (one array per
output, in the manifest's order, e.g. :meth:`KernelLibrary.output_block`) makes the kernel
write into those arrays and return them.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
from collections.abc import Callable
from math import prod
from types import ModuleType
from typing import Any

import numpy as np

from ._manifest import KernelSpec, Manifest, generated_dir, result_type
from ._one import OneSample

__all__ = ["KernelLibrary"]


def _as_float_array(name: str, value: Any, spec_shape: tuple[int, ...], kernel: str) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{kernel}: {name} must be a real numeric array, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    nd = len(spec_shape)
    if arr.ndim < nd or arr.shape[arr.ndim - nd :] != spec_shape:
        raise ValueError(
            f"{kernel}: {name} must have shape (..., {', '.join(map(str, spec_shape))}), "
            f"got {arr.shape}"
        )
    return arr


def _check_out(spec: KernelSpec, out: tuple[np.ndarray, ...], batch: tuple[int, ...]) -> None:
    """``out=`` must hold one C-contiguous, writable array per output, of its exact
    shape (batch + per-sample) and dtype: the kernel writes into them."""
    if len(out) != len(spec.outputs):
        raise TypeError(f"{spec.name}: out= needs {len(spec.outputs)} arrays, got {len(out)}")
    for o, buf in zip(spec.outputs, out, strict=True):
        want = batch + o.shape
        ok = (
            isinstance(buf, np.ndarray)
            and buf.shape == want
            and buf.dtype == o.dtype
            and buf.flags.c_contiguous
            and buf.flags.writeable
        )
        if not ok:
            raise ValueError(
                f"{spec.name}: out {o.name} must be a writable C-contiguous "
                f"{np.dtype(o.dtype).name} array of shape {want}"
            )


def _load_numpy_module(manifest: Manifest, stem: str) -> ModuleType:
    """The emitted NumPy module ``stem`` (e.g. ``wg_arm.py``) of ``manifest``.

    Imported as ``weldgen._generated.<name>`` for the shipped kernels; for any other
    manifest folder (e.g. a per-cell cache entry) loaded from its file, under a
    module name unique to that folder (not entered in ``sys.modules``).
    """
    if manifest.root.resolve() == generated_dir().resolve():
        return importlib.import_module(f"weldgen._generated.{stem[:-3]}")
    path = manifest.root / stem
    tag = hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:16]
    spec = importlib.util.spec_from_file_location(f"_weldgen_{stem[:-3]}_{tag}", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load the NumPy kernels {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class KernelLibrary:
    """The generated kernels bound to one backend (``"c"`` or ``"numpy"``)."""

    def __init__(self, manifest: Manifest, backend: str, c_module: ModuleType | None = None):
        if backend not in ("c", "numpy"):
            raise ValueError(f"unknown backend {backend!r}")
        if backend == "c" and c_module is None:
            raise ValueError("the C backend needs the compiled module")
        self.manifest = manifest
        self.backend = backend
        self._c = c_module
        self._py: dict[str, ModuleType] = {}
        for spec in manifest.kernels.values():
            setattr(self, spec.name, self._bind(spec))

    @property
    def c_module(self) -> ModuleType:
        """The compiled cffi module (``ffi``, ``lib``); only on the C backend."""
        if self._c is None:
            raise AttributeError("the NumPy backend has no C module")
        return self._c

    def numpy_function(self, name: str) -> Callable[..., Any]:
        """The emitted NumPy function of kernel ``name`` (either backend)."""
        return self._numpy_function(self.manifest.kernels[name])

    def output_block(self, name: str, n: int) -> tuple[np.ndarray, ...] | None:
        """Empty outputs of kernel ``name`` for ``n`` samples, views of one allocation,
        as its named result (for ``out=``); None on the NumPy backend (its kernels
        allocate their own results, which ``out=`` would copy) or where an output is not
        float64.
        """
        if self.backend != "c":
            return None
        spec = self.manifest.kernels[name]
        if any(o.dtype != np.float64 for o in spec.outputs):
            return None
        block = np.empty(n * sum(o.size for o in spec.outputs))
        views, at = [], 0
        for o in spec.outputs:
            views.append(block[at : at + n * o.size].reshape((n, *o.shape)))
            at += n * o.size
        return result_type(spec)(*views)

    def one(self, name: str) -> OneSample:
        """Kernel ``name`` for one sample per call, buffers allocated once (:class:`OneSample`)."""
        return OneSample(self, name)

    def _numpy_function(self, spec: KernelSpec) -> Callable[..., Any]:
        if spec.group not in self._py:
            stem = next(g["py"] for g in self.manifest.groups if g["name"] == spec.group)
            self._py[spec.group] = _load_numpy_module(self.manifest, stem)
        return getattr(self._py[spec.group], spec.name)

    def _bind(self, spec: KernelSpec) -> Callable[..., tuple[np.ndarray, ...]]:
        np_func = self._numpy_function(spec) if self.backend == "numpy" else None
        c_func = getattr(self._c.lib, f"weldgen_{spec.name}_batch") if self._c else None
        named = result_type(spec)

        def kernel(*args: Any, out: tuple[np.ndarray, ...] | None = None) -> tuple[np.ndarray, ...]:
            if len(args) != len(spec.inputs):
                names = ", ".join(a.name for a in spec.inputs)
                raise TypeError(f"{spec.name}({names}) takes {len(spec.inputs)} arguments")
            arrays = [
                _as_float_array(a.name, v, a.shape, spec.name)
                for a, v in zip(spec.inputs, args, strict=True)
            ]
            batch = np.broadcast_shapes(
                *(
                    arr.shape[: arr.ndim - len(a.shape)]
                    for a, arr in zip(spec.inputs, arrays, strict=True)
                    if a.batched
                )
            )
            for a, arr in zip(spec.inputs, arrays, strict=True):
                if not a.batched and arr.shape != a.shape:
                    raise ValueError(
                        f"{spec.name}: {a.name} is shared by the batch: shape {a.shape}"
                    )
            if out is not None:
                _check_out(spec, out, batch)
            if np_func is not None:
                results = np_func(*arrays)
                if out is None:
                    return named(*results)
                for buf, res in zip(out, results, strict=True):
                    buf[...] = res
                return out if type(out) is named else named(*out)
            outs = self._call_c(spec, c_func, arrays, batch, out)
            return outs if type(outs) is named else named(*outs)

        kernel.__name__ = spec.name
        kernel.__doc__ = spec.doc
        return kernel

    def _call_c(
        self,
        spec: KernelSpec,
        func: Any,
        arrays: list[np.ndarray],
        batch: tuple[int, ...],
        out: tuple[np.ndarray, ...] | None = None,
    ) -> list[np.ndarray] | tuple[np.ndarray, ...]:
        ffi = self._c.ffi  # type: ignore[union-attr]
        n = prod(batch)
        c_args: list[Any] = [n]
        keep: list[np.ndarray] = []
        for a, arr in zip(spec.inputs, arrays, strict=True):
            if not a.batched:
                if a.shape:
                    buf = np.ascontiguousarray(arr)
                    keep.append(buf)
                    c_args.append(ffi.from_buffer("double[]", buf))
                else:
                    c_args.append(float(arr))
                continue
            buf = np.ascontiguousarray(np.broadcast_to(arr, batch + a.shape))
            keep.append(buf)
            c_args.append(ffi.from_buffer("double[]", buf))
        outs = (
            out
            if out is not None
            else [np.empty(batch + o.shape, dtype=o.dtype) for o in spec.outputs]
        )
        for o, buf in zip(spec.outputs, outs, strict=True):
            c_args.append(ffi.from_buffer(f"{o.ctype}[]", buf, require_writable=True))
        if n:
            func(*c_args)
        return outs

    def __repr__(self) -> str:
        return f"<KernelLibrary backend={self.backend!r} kernels={sorted(self.manifest.kernels)}>"
