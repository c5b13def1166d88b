"""Kernel code generation: specs, printers, op counting and emission.

Layers (STYLE.md): :mod:`.spec` says what a kernel computes, :mod:`.printers`
turns one expression into C or NumPy text, :mod:`.opcount` counts the emitted C,
:mod:`.emit` runs one CSE per kernel and lays files out through the jinja
templates in ``templates/`` beside them; :mod:`.fastmath` derives the C helpers
the printed kernels call.
"""

from .emit import EmittedGroup, emit_group
from .spec import Arg, Kernel, KernelGroup, Output

__all__ = ["Arg", "EmittedGroup", "Kernel", "KernelGroup", "Output", "emit_group"]
