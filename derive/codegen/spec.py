"""What a kernel computes: named, shaped inputs and outputs of SymPy expressions."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from math import prod
from typing import Any

import sympy as sp

__all__ = ["Arg", "Derivation", "Kernel", "KernelGroup", "Output", "derivation_name"]

#: A derivation function (or class) of :mod:`weldgen_derive`, cited by the object itself.
Derivation = Callable[..., Any]


def derivation_name(fn: Derivation) -> str:
    """``module.qualname`` of a derivation, e.g. ``weldgen_derive.derivations.arm.arm_ik``.

    Raises
    ------
    TypeError
        ``fn`` has no ``__module__`` / ``__qualname__`` (not a function or class).
    """
    module, qualname = getattr(fn, "__module__", None), getattr(fn, "__qualname__", None)
    if not isinstance(module, str) or not isinstance(qualname, str):
        raise TypeError(f"a derivation must be a function or class, got {fn!r}")
    return f"{module}.{qualname}"

_CTYPES = ("double", "int")


def _flat_names(name: str, shape: tuple[int, ...]) -> list[str]:
    if not shape:
        return [name]
    idx: list[tuple[int, ...]] = [()]
    for n in shape:
        idx = [(*i, k) for i in idx for k in range(n)]
    return [name + "_" + "_".join(str(k) for k in i) for i in idx]


@dataclass(frozen=True)
class Arg:
    """A kernel input.

    Parameters
    ----------
    name : C and Python identifier.
    shape : per-sample shape, ``()`` for a scalar.
    batched : True if the input varies per sample (a leading batch axis in
        NumPy, a stride in the C batch loop); False for a parameter shared by the
        whole batch (passed by value when scalar).
    doc : meaning, units and frame.
    """

    name: str
    shape: tuple[int, ...] = ()
    batched: bool = True
    doc: str = ""

    @property
    def size(self) -> int:
        return prod(self.shape)

    def symbols(self) -> list[sp.Symbol]:
        """The flat, row-major list of symbols ``name_i_j`` standing for the entries."""
        return [sp.Symbol(n, real=True) for n in _flat_names(self.name, self.shape)]

    def matrix(self) -> sp.Matrix:
        """The symbols as a Matrix (vectors as columns); scalars as 1x1."""
        syms = self.symbols()
        if len(self.shape) == 2:
            return sp.Matrix(self.shape[0], self.shape[1], syms)
        return sp.Matrix(syms)


@dataclass(frozen=True)
class Output:
    """A kernel output: ``exprs`` flattened row-major to ``shape``.

    ``bits`` names the bits of an ``int`` bit-mask output, ``(NAME, value)`` with
    distinct powers of two (written to the manifest as ``{"NAME": value}``).

    Raises
    ------
    ValueError
        ``exprs`` does not fill ``shape``, an unknown ``ctype``, or ``bits`` on a
        ``double`` output, repeated or not a distinct power of two.
    """

    name: str
    shape: tuple[int, ...]
    exprs: tuple[sp.Expr, ...]
    ctype: str = "double"
    doc: str = ""
    bits: tuple[tuple[str, int], ...] = ()

    def __post_init__(self) -> None:
        if len(self.exprs) != prod(self.shape):
            raise ValueError(f"output {self.name}: {len(self.exprs)} exprs for shape {self.shape}")
        if self.ctype not in _CTYPES:
            raise ValueError(f"output {self.name}: ctype {self.ctype!r} not in {_CTYPES}")
        if self.bits:
            names = [n for n, _ in self.bits]
            values = [v for _, v in self.bits]
            if self.ctype != "int":
                raise ValueError(f"output {self.name}: bits on a {self.ctype} output")
            if len(set(names)) != len(names) or len(set(values)) != len(values):
                raise ValueError(f"output {self.name}: repeated bits {self.bits}")
            if any(v <= 0 or v & (v - 1) for v in values):
                raise ValueError(f"output {self.name}: bit values {values} not powers of two")

    @property
    def size(self) -> int:
        return prod(self.shape)


@dataclass(frozen=True)
class Kernel:
    """One generated function: ``outputs = f(inputs)``.

    ``derivations`` are the functions whose expressions the kernel emits (the objects,
    rendered by :func:`derivation_name` in the file headers and the manifest; empty
    only for the audit's count-only kernels); ``equations`` the paper's equation
    numbers it implements.
    """

    name: str
    doc: str
    derivations: tuple[Derivation, ...]
    inputs: tuple[Arg, ...]
    outputs: tuple[Output, ...]
    equations: str = ""
    #: Named intermediates ``(symbol, expr)``, in order: each expr may use the
    #: inputs and earlier bindings, the outputs may use all of them. A value
    #: several outputs share (an angle and its turned copies) is written once,
    #: and SymPy never has to fold a Piecewise whose condition holds another.
    bindings: tuple[tuple[sp.Symbol, sp.Expr], ...] = ()
    #: Compute the lines that read only inputs shared by the batch (``batched=False``)
    #: once per call in C, before the batch loop, instead of once per sample.
    hoist: bool = False

    @property
    def derivation_names(self) -> tuple[str, ...]:
        """``module.qualname`` of each derivation, in the order given."""
        return tuple(derivation_name(fn) for fn in self.derivations)

    @property
    def source(self) -> str:
        """The derivations as one line of text (file headers)."""
        return ", ".join(self.derivation_names)

    def __post_init__(self) -> None:
        for fn in self.derivations:
            derivation_name(fn)  # raises TypeError for anything but a function or class
        names = [a.name for a in self.inputs] + [o.name for o in self.outputs]
        if len(set(names)) != len(names):
            raise ValueError(f"kernel {self.name}: duplicate argument names {names}")
        known = {s for a in self.inputs for s in a.symbols()}
        for sym, expr in self.bindings:
            free = sp.sympify(expr).free_symbols - known
            if free:
                raise ValueError(
                    f"kernel {self.name}: binding {sym} uses undeclared {sorted(map(str, free))}"
                )
            if sym in known:
                raise ValueError(f"kernel {self.name}: binding {sym} is bound twice")
            known.add(sym)
        for out in self.outputs:
            for e in out.exprs:
                free = sp.sympify(e).free_symbols - known
                if free:
                    raise ValueError(
                        f"kernel {self.name}: output {out.name} uses undeclared "
                        f"{sorted(map(str, free))}"
                    )


@dataclass(frozen=True)
class KernelGroup:
    """Kernels emitted together into ``generated/wg_<name>.{c,h,py}``."""

    name: str
    doc: str
    kernels: tuple[Kernel, ...] = field(default_factory=tuple)
