"""The manifest of the generated kernels (``generated/kernels.json``)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from importlib import resources
from math import prod
from pathlib import Path
from typing import NamedTuple

import numpy as np

__all__ = [
    "ArgSpec",
    "KernelSpec",
    "Manifest",
    "OutSpec",
    "generated_dir",
    "load_manifest",
    "result_type",
    "shipped_manifest",
    "status_bits",
]


@dataclass(frozen=True)
class _Slot:
    """A named, shaped kernel argument: ``shape`` is per sample, ``()`` for a scalar."""

    name: str
    shape: tuple[int, ...]

    @property
    def size(self) -> int:
        return prod(self.shape)


@dataclass(frozen=True)
class ArgSpec(_Slot):
    """A kernel input; ``batched`` inputs carry a leading batch axis."""

    batched: bool
    doc: str


@dataclass(frozen=True)
class OutSpec(_Slot):
    """A kernel output of C type ``ctype`` (``double`` or ``int``)."""

    ctype: str
    doc: str
    #: Named bits of an ``int`` status output, ``(name, value)`` in the order of value.
    bits: tuple[tuple[str, int], ...] = ()

    @property
    def dtype(self) -> type[np.generic]:
        """The NumPy type of the C ``ctype`` (``double`` or ``int``)."""
        return _DTYPES[self.ctype]


_DTYPES: dict[str, type[np.generic]] = {"double": np.float64, "int": np.int32}


@dataclass(frozen=True)
class KernelSpec:
    name: str
    group: str
    doc: str
    inputs: tuple[ArgSpec, ...]
    outputs: tuple[OutSpec, ...]
    ops: dict[str, int]
    c_prototypes: tuple[str, str]


@dataclass(frozen=True)
class Manifest:
    root: Path
    groups: tuple[dict, ...]
    kernels: dict[str, KernelSpec]

    def c_sources(self) -> list[Path]:
        return [self.root / g["c"] for g in self.groups]


def generated_dir() -> Path:
    """Folder of the generated kernels shipped as ``weldgen._generated``."""
    return Path(str(resources.files("weldgen._generated")))


def load_manifest(root: Path | None = None) -> Manifest:
    root = root or generated_dir()
    data = json.loads((root / "kernels.json").read_text())
    kernels: dict[str, KernelSpec] = {}
    for g in data["groups"]:
        for k in g["kernels"]:
            kernels[k["name"]] = KernelSpec(
                name=k["name"],
                group=g["name"],
                doc=k["doc"],
                inputs=tuple(
                    ArgSpec(a["name"], tuple(a["shape"]), a["batched"], a["doc"])
                    for a in k["inputs"]
                ),
                outputs=tuple(
                    OutSpec(
                        o["name"],
                        tuple(o["shape"]),
                        o["ctype"],
                        o["doc"],
                        tuple(sorted(o.get("bits", {}).items(), key=lambda kv: kv[1])),
                    )
                    for o in k["outputs"]
                ),
                ops=k["ops"],
                c_prototypes=tuple(k["c_prototypes"]),
            )
    return Manifest(root, tuple(data["groups"]), kernels)


@cache
def shipped_manifest() -> Manifest:
    """The manifest of the shipped kernels (``generated/kernels.json``), read once."""
    return load_manifest()


def status_bits(kernel: str, output: str = "status") -> dict[str, int]:
    """The named bits of the shipped kernel ``kernel``'s int output ``output``, as the
    derivation declared them in ``generated/kernels.json`` (e.g. ``{"OUT_OF_REACH": 1}``);
    a new dict on each call.

    Raises KeyError if the kernel, the output or its bits are not in the manifest.
    """
    spec = shipped_manifest().kernels[kernel]
    for o in spec.outputs:
        if o.name == output:
            if not o.bits:
                raise KeyError(f"kernel {kernel}: output {output} declares no bits")
            return dict(o.bits)
    raise KeyError(f"kernel {kernel} has no output {output!r}")


@cache
def _named_result(name: str, fields: tuple[str, ...]) -> type[tuple]:
    camel = "".join(part[:1].upper() + part[1:] for part in name.split("_"))
    cls = NamedTuple(f"{camel}Result", [(f, np.ndarray) for f in fields])
    cls.__doc__ = f"The outputs of kernel ``{name}``: {', '.join(fields)}."
    cls.__module__ = __name__
    cls.__reduce__ = _as_plain_tuple  # pickles (e.g. to a worker process) as a tuple
    return cls


def _as_plain_tuple(self: tuple) -> tuple[type[tuple], tuple[tuple]]:
    return tuple, (tuple(self),)


def result_type(spec: KernelSpec) -> type[tuple]:
    """The named tuple kernel ``spec`` returns: one field per output, in the manifest's
    order and with its names (the same class for every library and backend)."""
    return _named_result(spec.name, tuple(o.name for o in spec.outputs))
