"""Operation counts read off the emitted C text (STYLE.md practice 5).

Categories follow the paper's "Computational Issues": ``mul``, ``add`` (additions
and subtractions), ``div``, ``sqrt`` and ``call`` (transcendental calls: atan2,
sin, cos, ...), plus ``neg`` (unary minus), ``cmp`` (comparisons), ``select``
(conditional choices) and ``minmax`` (fmax/fmin/fabs), which the paper does not count.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

__all__ = ["CATEGORIES", "count_c_ops"]

CATEGORIES = ("mul", "add", "div", "sqrt", "call", "neg", "cmp", "select", "minmax")
_TRANSCENDENTAL = {
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log", "pow",
    "sinh", "cosh", "tanh", "log1p", "expm1", "cbrt", "hypot",
    "weldgen_atan2",  # the emitted atan2 of derive/codegen/fastmath.py
}  # fmt: skip
_MINMAX = {"fmax", "fmin", "fabs", "weldgen_max", "weldgen_min"}
_TOKEN = re.compile(
    r"(?P<num>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<id>[A-Za-z_]\w*)"
    r"|(?P<op><=|>=|==|!=|&&|\|\||[-+*/<>?:()\[\],=!])"
    r"|(?P<ws>\s+)"
)
_OPERAND_END = {"num", "id", ")", "]"}


def _tokens(text: str) -> Iterable[tuple[str, str]]:
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ValueError(f"cannot tokenise C at {text[pos : pos + 20]!r}")
        pos = m.end()
        kind = m.lastgroup or ""
        if kind != "ws":
            yield kind, m.group()


def count_c_ops(expressions: Iterable[str]) -> dict[str, int]:
    """Count operations in C right-hand sides (one expression string each)."""
    counts = dict.fromkeys(CATEGORIES, 0)
    for text in expressions:
        prev = ""
        toks = list(_tokens(text))
        for i, (kind, tok) in enumerate(toks):
            nxt = toks[i + 1][1] if i + 1 < len(toks) else ""
            if kind == "id" and nxt == "(":
                if tok == "sqrt":
                    counts["sqrt"] += 1
                elif tok in _TRANSCENDENTAL:
                    counts["call"] += 1
                elif tok in _MINMAX:
                    counts["minmax"] += 1
                elif tok == "weldgen_pick":  # derive/codegen/fastmath.py: a branch-free c ? a : b
                    counts["select"] += 1
            elif tok == "*":
                counts["mul"] += 1
            elif tok == "/":
                counts["div"] += 1
            elif tok in {"+", "-"}:
                if prev in _OPERAND_END:
                    counts["add"] += 1
                elif tok == "-":
                    counts["neg"] += 1
            elif tok in {"<", ">", "<=", ">=", "==", "!="}:
                counts["cmp"] += 1
            elif tok == "?":
                counts["select"] += 1
            prev = kind if kind in {"num", "id"} else tok
    return counts
