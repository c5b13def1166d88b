"""One-sample kernel calls with their buffers allocated once.

Public name: :class:`OneSample`, one kernel bound to fixed input and output buffers: a
call copies the inputs into place and runs the generated scalar C function
(``weldgen_<name>``) or, on the NumPy backend, the vectorised function on unbatched
arrays. Batch calls are :class:`~weldgen.kernels.KernelLibrary`'s (docs/architecture.md,
"Kernel results").
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ._manifest import KernelSpec, result_type

if TYPE_CHECKING:
    from ._library import KernelLibrary


__all__ = ["OneSample"]


class OneSample:
    """Kernel ``name`` of ``lib`` for one sample at a time.

    Calling it with the kernel's inputs (arrays of exactly the per-sample shapes, or
    Python floats for scalars) returns the outputs as arrays of the per-sample shapes,
    in the kernel's named result (:func:`~weldgen.kernels._manifest.result_type`). The
    returned arrays are this object's own buffers, overwritten by the next call: copy
    them to keep them. Not thread-safe (one object per thread).
    """

    def __init__(self, lib: KernelLibrary, name: str) -> None:
        spec: KernelSpec = lib.manifest.kernels[name]
        self.name = name
        self._spec = spec
        self._in = [np.zeros(a.shape) if a.shape else None for a in spec.inputs]
        self.outputs = result_type(spec)(*(np.zeros(o.shape, dtype=o.dtype) for o in spec.outputs))
        self._c_func: Any = None
        self._numpy_func: Any = None
        if lib.backend == "c":
            ffi, clib = lib.c_module.ffi, lib.c_module.lib
            self._c_func = getattr(clib, f"weldgen_{name}")
            self._ptrs = [None if b is None else ffi.from_buffer("double[]", b) for b in self._in]
            self._out_ptrs = [
                ffi.from_buffer(f"{o.ctype}[]", buf, require_writable=True)
                for o, buf in zip(spec.outputs, self.outputs, strict=True)
            ]
        else:
            self._numpy_func = lib.numpy_function(name)

    def __call__(self, *args: Any) -> tuple[np.ndarray, ...]:
        spec = self._spec
        if len(args) != len(spec.inputs):
            raise TypeError(f"{self.name} takes {len(spec.inputs)} arguments, got {len(args)}")
        c_args: list[Any] = []
        for a, buf, value in zip(spec.inputs, self._in, args, strict=True):
            if buf is None:
                c_args.append(float(value))
                continue
            arr = np.asarray(value, dtype=float)
            if arr.shape != a.shape:
                raise ValueError(
                    f"{self.name}: {a.name} must have shape {a.shape}, got {arr.shape}"
                )
            buf[...] = arr
            c_args.append(buf)
        if self._c_func is not None:
            ptrs = [p if p is not None else v for p, v in zip(self._ptrs, c_args, strict=True)]
            self._c_func(*ptrs, *self._out_ptrs)
            return self.outputs
        results = self._numpy_func(*c_args)
        for out, res in zip(self.outputs, results, strict=True):
            out[...] = res
        return self.outputs
