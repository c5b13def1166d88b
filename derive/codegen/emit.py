"""Emission: one CSE per kernel, then C, header and NumPy text through templates.

The output is deterministic for a given SymPy version and input (canonical CSE
order, sorted manifests, no timestamps); the driver also fixes PYTHONHASHSEED.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import jinja2
import sympy as sp

from . import fastmath
from .opcount import count_c_ops
from .printers import CPrinter, NumpyPrinter
from .spec import Arg, Kernel, KernelGroup, Output

__all__ = ["EmittedGroup", "emit_group", "kernel_manifest"]

TEMPLATES = Path(__file__).resolve().parent / "templates"
C_PREFIX = "weldgen_"


@dataclass(frozen=True)
class _Line:
    target: str
    c: str
    py: str


@dataclass(frozen=True)
class _Emitted:
    kernel: Kernel
    temps: tuple[_Line, ...]
    outputs: tuple[tuple[_Line, ...], ...]
    ops: dict[str, int]


@dataclass(frozen=True)
class EmittedGroup:
    """The text of ``wg_<group>.c``, ``.h`` and ``.py`` plus the manifest entries."""

    group: KernelGroup
    files: dict[str, str]
    manifest: dict


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["pytuple"] = lambda shape: repr(tuple(shape))
    env.filters["shapestr"] = lambda shape: "(" + ", ".join(str(n) for n in shape) + ")"
    return env


def _c_slots(args: tuple[Arg, ...]) -> dict[sp.Symbol, str]:
    slots: dict[sp.Symbol, str] = {}
    for a in args:
        syms = a.symbols()
        if not a.shape:
            slots[syms[0]] = a.name
        else:
            slots.update({s: f"{a.name}[{i}]" for i, s in enumerate(syms)})
    return slots


def _py_index(shape: tuple[int, ...], flat: int) -> str:
    idx = []
    for n in reversed(shape):
        idx.append(flat % n)
        flat //= n
    return ", ".join(str(i) for i in reversed(idx))


def _py_slots(args: tuple[Arg, ...]) -> dict[sp.Symbol, str]:
    slots: dict[sp.Symbol, str] = {}
    for a in args:
        syms = a.symbols()
        if not a.shape:
            slots[syms[0]] = a.name
            continue
        lead = "..., " if a.batched else ""
        for i, s in enumerate(syms):
            slots[s] = f"{a.name}[{lead}{_py_index(a.shape, i)}]"
    return slots


def _ordered(
    temps: list[tuple[sp.Symbol, sp.Expr]], bound: list[tuple[sp.Symbol, sp.Expr]]
) -> list[tuple[sp.Symbol, sp.Expr]]:
    """CSE temporaries and bindings in one list, each after what it reads.

    A stable topological order: the CSE order, a binding placed as soon as its
    own reads are available and before the first line that reads it.
    """
    names = {s for s, _ in bound} | {s for s, _ in temps}
    pending = [(s, e, e.free_symbols & names) for s, e in (*bound, *temps)]
    done: set[sp.Symbol] = set()
    order: list[tuple[sp.Symbol, sp.Expr]] = []
    while pending:
        for k, (s, e, reads) in enumerate(pending):
            if reads <= done:
                order.append((s, e))
                done.add(s)
                del pending[k]
                break
        else:
            raise ValueError(f"cyclic kernel bindings: {[str(s) for s, _ in pending]}")
    return order


def _read_bindings(kernel: Kernel) -> list[tuple[sp.Symbol, sp.Expr]]:
    """The kernel's bindings some output reads, directly or through others, in order:
    a binding no output needs is not emitted."""
    outputs = [sp.sympify(e) for out in kernel.outputs for e in out.exprs]
    need: set[sp.Symbol] = set().union(*(e.free_symbols for e in outputs))
    for b, e in reversed(kernel.bindings):
        if b in need:
            need |= sp.sympify(e).free_symbols
    return [(b, sp.sympify(e)) for b, e in kernel.bindings if b in need]


def _emit_kernel(kernel: Kernel) -> _Emitted:
    bindings = _read_bindings(kernel)
    flat = [e for _, e in bindings] + [sp.sympify(e) for out in kernel.outputs for e in out.exprs]
    temps, reduced = sp.cse(flat, symbols=sp.numbered_symbols("t"), order="canonical")
    nb = len(bindings)
    body = _ordered(temps, [(s, reduced[i]) for i, (s, _) in enumerate(bindings)])
    reduced = reduced[nb:]
    cp, pp = CPrinter(_c_slots(kernel.inputs)), NumpyPrinter(_py_slots(kernel.inputs))
    temp_lines = tuple(_Line(str(s), cp.doprint(e), pp.doprint(e)) for s, e in body)
    outs: list[tuple[_Line, ...]] = []
    pos = 0
    for out in kernel.outputs:
        lines = []
        for i in range(out.size):
            e = reduced[pos + i]
            py_target = f"{out.name}[..., {_py_index(out.shape, i)}]"
            lines.append(_Line(f"{out.name}[{i}]", cp.doprint(e), f"{py_target} = {pp.doprint(e)}"))
        outs.append(tuple(lines))
        pos += out.size
    ops = count_c_ops([ln.c for ln in temp_lines] + [ln.c for o in outs for ln in o])
    return _Emitted(kernel, temp_lines, tuple(outs), ops)


def _c_params(kernel: Kernel, *, restrict: bool, batch: bool) -> list[str]:
    """C parameters: scalars by value (pointers for batched scalars in the batch
    entry point), arrays and outputs by pointer."""
    r = " restrict" if restrict else ""
    params = ["size_t n"] if batch else []
    for a in kernel.inputs:
        if not a.shape and not (batch and a.batched):
            params.append(f"double {a.name}")
        else:
            params.append(f"const double *{r} {a.name}")
    for o in kernel.outputs:
        params.append(f"{o.ctype} *{r} {o.name}")
    return params


def _batch_call_args(kernel: Kernel) -> list[str]:
    args = []
    for a in kernel.inputs:
        if not a.batched:
            args.append(a.name)
        elif not a.shape:
            args.append(f"{a.name}[i]")
        else:
            args.append(f"{a.name} + {a.size} * i")
    args += [f"{o.name} + {o.size} * i" for o in kernel.outputs]
    return args


def c_prototypes(kernel: Kernel, *, restrict: bool) -> tuple[str, str]:
    """The scalar and the batch C prototypes of a kernel (without the ``;``)."""
    one = ", ".join(_c_params(kernel, restrict=restrict, batch=False))
    many = ", ".join(_c_params(kernel, restrict=restrict, batch=True))
    return f"void {C_PREFIX}{kernel.name}({one})", f"void {C_PREFIX}{kernel.name}_batch({many})"


def _c_context(e: _Emitted) -> dict:
    k = e.kernel
    scalar, batch = c_prototypes(k, restrict=True)
    impl_params = ", ".join(_c_params(k, restrict=True, batch=False))
    return {
        "impl": f"static inline void {C_PREFIX}{k.name}_impl({impl_params})",
        "impl_name": f"{C_PREFIX}{k.name}_impl",
        "scalar": scalar,
        "batch": batch,
        "scalar_args": ", ".join([a.name for a in k.inputs] + [o.name for o in k.outputs]),
        "batch_args": ", ".join(_batch_call_args(k)),
        "batched_inputs": [a.name for a in k.inputs if a.batched],
    }


def _output_manifest(o: Output) -> dict:
    entry: dict = {"name": o.name, "shape": list(o.shape), "ctype": o.ctype, "doc": o.doc}
    if o.bits:
        entry["bits"] = dict(o.bits)
    return entry


def kernel_manifest(e: _Emitted) -> dict:
    k = e.kernel
    return {
        "name": k.name,
        "doc": k.doc,
        "derivations": list(k.derivation_names),
        "equations": k.equations,
        "inputs": [
            {"name": a.name, "shape": list(a.shape), "batched": a.batched, "doc": a.doc}
            for a in k.inputs
        ],
        "outputs": [_output_manifest(o) for o in k.outputs],
        "ops": e.ops,
        "temporaries": len(e.temps),
        "c_prototypes": list(c_prototypes(k, restrict=False)),
    }


def emit_group(group: KernelGroup) -> EmittedGroup:
    """CSE, print and lay out every kernel of ``group``."""
    env = _environment()
    emitted = [_emit_kernel(k) for k in group.kernels]
    lines = [ln.c for e in emitted for ln in (*e.temps, *(x for o in e.outputs for x in o))]
    uses_helpers = any(f"{name}(" in text for text in lines for name in fastmath.HELPERS)
    ctx = {
        "group": group,
        "fastmath": fastmath.c_source() if uses_helpers else "",
        "kernels": emitted,
        "prefix": C_PREFIX,
        "c": {e.kernel.name: _c_context(e) for e in emitted},
        "stem": f"wg_{group.name}",
    }
    files = {
        f"wg_{group.name}.c": env.get_template("group.c.j2").render(ctx),
        f"wg_{group.name}.h": env.get_template("group.h.j2").render(ctx),
        f"wg_{group.name}.py": env.get_template("group_numpy.py.j2").render(ctx),
    }
    manifest = {
        "name": group.name,
        "doc": group.doc,
        "c": f"wg_{group.name}.c",
        "h": f"wg_{group.name}.h",
        "py": f"wg_{group.name}.py",
        "kernels": [kernel_manifest(e) for e in emitted],
    }
    return EmittedGroup(group, files, manifest)
