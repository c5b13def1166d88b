"""Rows of the derivation report and their evidence, bucketed for a deterministic file.

A residual is never printed as a raw float: it is rounded up to a power of ten (the
smallest ``10^k`` at or above the maximum residual over ``N`` seeded configurations),
so ``generated/REPORT.md`` is byte-identical across runs and machines with the same
package versions. Exact SymPy zeros are kept apart as "symbolic identity".
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..codegen.spec import Derivation, derivation_name

__all__ = ["VERDICTS", "Evidence", "Row", "bucket", "is_identity"]

#: The four verdicts of the report, in the order the summary counts them.
VERDICTS = ("agrees", "typo", "convention", "not reproducible")


def bucket(value: float) -> float:
    """The smallest power of ten at or above ``value`` (0 for 0), e.g. ``3e-13 -> 1e-12``."""
    if value < 0 or not math.isfinite(value):
        raise ValueError(f"a residual must be finite and >= 0, got {value}")
    if value == 0:
        return 0.0
    k = math.ceil(math.log10(value))
    if 10.0 ** (k - 1) >= value:  # log10 rounding just above an exact power
        k -= 1
    return float(f"1e{k}")


def is_identity(expr: sp.Basic | sp.MatrixBase) -> bool:
    """True when ``expr`` (a scalar or a matrix) simplifies to exactly zero."""
    items = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    for e in items:
        e = sp.expand(e)
        if e != 0 and sp.simplify(e) != 0:
            return False
    return True


@dataclass(frozen=True)
class Evidence:
    """Bucketed residual of one comparison.

    ``bound`` is the power-of-ten bucket (0.0 for an exact zero, None when the
    comparison is symbolic but not zero, e.g. "printed = 2 x derived"); ``n`` the number
    of seeded configurations (0: a SymPy identity); ``nonreal`` how many of them give
    the compared form no real value (excluded from the maximum).
    """

    bound: float | None
    n: int
    unit: str = ""
    over: str = ""
    text: str = ""
    nonreal: int = 0

    @staticmethod
    def identity(expr: sp.Basic | sp.MatrixBase, what: str = "") -> Evidence:
        """Exact zero of ``expr``; raises if SymPy cannot show it (the derivation changed)."""
        if not is_identity(expr):
            raise AssertionError(f"report: expected a symbolic identity: {what or expr}")
        return Evidence(0.0, 0, text="0 (symbolic identity)")

    @staticmethod
    def differs(text: str) -> Evidence:
        """A symbolic comparison that is not zero, described by ``text``."""
        return Evidence(None, 0, text=text)

    @staticmethod
    def numeric(residuals: Iterable[float] | np.ndarray, unit: str, over: str) -> Evidence:
        """Bucket of ``max |residuals|`` over the finite entries (NaN: no real value)."""
        r = np.abs(np.asarray(residuals, dtype=float).ravel())
        finite = np.isfinite(r)
        if not finite.any():
            raise ValueError("no finite residual")
        return Evidence.max_of(
            float(r[finite].max()), int(r.size), unit, over, int((~finite).sum())
        )

    @staticmethod
    def max_of(value: float, n: int, unit: str, over: str, nonreal: int = 0) -> Evidence:
        """Bucket of a maximum residual ``value`` already taken over ``n`` configurations."""
        b = bucket(value)
        return Evidence(b, n, unit, over, _numeric_text(b, n, unit, over, nonreal), nonreal)

    @property
    def symbolic(self) -> bool:
        return self.n == 0

    def to_json(self) -> dict:
        """The fields and ``symbolic``, by name, in report order."""
        return {name: getattr(self, name) for name in _EVIDENCE_JSON}


#: The keys of :meth:`Evidence.to_json`, in the order report.json lists them.
_EVIDENCE_JSON = ("bound", "n", "unit", "over", "nonreal", "symbolic", "text")


def _numeric_text(b: float, n: int, unit: str, over: str, nonreal: int) -> str:
    value = "0" if b == 0 else f"≤ {b:.0e}".replace("e-0", "e-").replace("e+0", "e+")
    value = value.replace("e+", "e")
    tail = f"; no real value for {nonreal} of them" if nonreal else ""
    return f"{value} ({unit}; N = {n} {over}{tail})"


@dataclass(frozen=True)
class Row:
    """One equation of the paper, judged.

    ``derivations`` are the functions that derive it (the objects; rendered as
    ``module.qualname``). ``printed`` is a key of
    :data:`weldgen_derive.audit.paper_text.PRINTED` (the quoted LaTeX) or
    ``""`` for an equation absent from the paper file; ``derived`` the LaTeX of the
    expression used; ``printed_ev`` compares the print (as it reads) with the
    derivation, ``fixed_ev`` the print after the stated correction or convention
    (``fixed_what``) with the derivation.
    """

    eq: str
    topic: str
    printed: str
    derived: str
    verdict: str
    note: str
    printed_ev: Evidence | None
    fixed_ev: Evidence | None = None
    fixed_what: str = ""
    derivations: tuple[Derivation, ...] = ()

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"eq. {self.eq}: unknown verdict {self.verdict!r}")

    @property
    def derivation_names(self) -> tuple[str, ...]:
        """``module.qualname`` of each derivation, in the order given."""
        return tuple(derivation_name(fn) for fn in self.derivations)

    def to_json(self) -> dict:
        return {
            "eq": self.eq,
            "topic": self.topic,
            "verdict": self.verdict,
            "note": self.note,
            "printed_key": self.printed,
            "derived_latex": self.derived,
            "printed_vs_derived": self.printed_ev.to_json() if self.printed_ev else None,
            "corrected_vs_derived": self.fixed_ev.to_json() if self.fixed_ev else None,
            "correction": self.fixed_what,
            "derivations": list(self.derivation_names),
        }
