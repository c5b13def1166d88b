"""What a kernel computes: named, shaped inputs and outputs of SymPy expressions."""

from __future__ import annotations

from dataclasses import dataclass, field
from math import prod

import sympy as sp

__all__ = ["Arg", "Kernel", "KernelGroup", "Output"]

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
    """A kernel output: ``exprs`` flattened row-major to ``shape``."""

    name: str
    shape: tuple[int, ...]
    exprs: tuple[sp.Expr, ...]
    ctype: str = "double"
    doc: str = ""

    def __post_init__(self) -> None:
        if len(self.exprs) != prod(self.shape):
            raise ValueError(f"output {self.name}: {len(self.exprs)} exprs for shape {self.shape}")
        if self.ctype not in _CTYPES:
            raise ValueError(f"output {self.name}: ctype {self.ctype!r} not in {_CTYPES}")

    @property
    def size(self) -> int:
        return prod(self.shape)


@dataclass(frozen=True)
class Kernel:
    """One generated function: ``outputs = f(inputs)``.

    ``source`` names the derivation (``derive/<module>.py:<function>``) for the
    file header; ``equations`` the paper's equation numbers it implements.
    """

    name: str
    doc: str
    source: str
    inputs: tuple[Arg, ...]
    outputs: tuple[Output, ...]
    equations: str = ""
    #: Named intermediates ``(symbol, expr)``, in order: each expr may use the
    #: inputs and earlier bindings, the outputs may use all of them. A value
    #: several outputs share (an angle and its turned copies) is written once,
    #: and SymPy never has to fold a Piecewise whose condition holds another.
    bindings: tuple[tuple[sp.Symbol, sp.Expr], ...] = ()

    def __post_init__(self) -> None:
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
