"""Status bit masks of the guarded closed forms: named bits, summed as SymPy expressions.

A kernel's integer ``status`` output is ``sum(value for name, value in bits if
condition[name])``; the ``(name, value)`` pairs travel with the output into
``kernels.json`` (:class:`weldgen_derive.codegen.Output`), so the runtime reads the
bit meanings from the manifest instead of repeating the literals.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy as sp

__all__ = ["StatusBits", "status_mask"]

#: ``(NAME, value)`` per bit, each value a distinct power of two.
StatusBits = tuple[tuple[str, int], ...]


def status_mask(bits: Sequence[tuple[str, int]], conditions: Mapping[str, sp.Basic]) -> sp.Expr:
    """The integer mask ``sum_k value_k [conditions[name_k]]`` (a sum of ``Piecewise``).

    Raises
    ------
    ValueError
        ``conditions`` does not name exactly the bits of ``bits``.
    """
    names = [n for n, _ in bits]
    if sorted(names) != sorted(conditions):
        raise ValueError(f"status bits {names} but conditions for {sorted(conditions)}")
    return sp.Add(*(sp.Piecewise((value, conditions[n]), (0, True)) for n, value in bits))
