"""Expression printers: SymPy -> C99 and SymPy -> NumPy, with inputs mapped to slots.

Both printers map each input symbol to its array slot (``T[5]`` in C, ``T[..., 1, 1]``
in NumPy, STYLE.md practice 4), print rationals as double literals (no run-time
division for a constant), expand small integer powers into products in C, and
print ``Piecewise`` as a conditional (ternary in C, ``numpy.where`` in NumPy).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

__all__ = ["CPrinter", "NumpyPrinter", "float_literal", "fold_piecewise"]

_MAX_EXPANDED_POWER = 4


def float_literal(value: sp.Rational | float) -> str:
    """Shortest round-trip double literal, always with a decimal point or exponent."""
    text = repr(float(value))
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text


def fold_piecewise(print_: Callable[[sp.Basic], str], expr: sp.Piecewise, select: str) -> str:
    """``select(c1, v1, select(c2, v2, ... v_last))``: a Piecewise as nested selects.

    Raises
    ------
    ValueError
        The last condition is not ``True`` (the expression has no value everywhere).
    """
    *pairs, (last_val, last_cond) = expr.args
    if last_cond != sp.true:
        raise ValueError("Piecewise without a final True branch has no value everywhere")
    text = print_(last_val)
    for val, cond in reversed(pairs):
        text = f"{select}({print_(cond)}, {print_(val)}, {text})"
    return text


class _SlotPrinter:
    """What both printers share: an input symbol prints as its slot text, a rational or
    float as a double literal, ``Max``/``Min`` as nested two-argument calls."""

    def __init__(self, slots: Mapping[sp.Symbol, str], settings: dict) -> None:
        super().__init__(settings)
        self._slots = dict(slots)

    def _print_Symbol(self, expr: sp.Symbol) -> str:
        return self._slots.get(expr) or super()._print_Symbol(expr)

    def _print_Rational(self, expr: sp.Rational) -> str:
        return float_literal(expr)

    def _print_Float(self, expr: sp.Float) -> str:
        return float_literal(expr)

    def _minmax(self, name: str, args: tuple[sp.Expr, ...]) -> str:
        """``name(name(a0, a1), a2)...``: the arguments folded left to right."""
        text = self._print(args[0])
        for a in args[1:]:
            text = f"{name}({text}, {self._print(a)})"
        return text


class CPrinter(_SlotPrinter, C99CodePrinter):
    """C99 printer; ``slots`` maps a Symbol to the C text that reads it."""

    def __init__(self, slots: Mapping[sp.Symbol, str]) -> None:
        # No math.h macros (M_PI, ...): they are not C99; constants print as literals.
        super().__init__(slots, {"strict": False, "math_macros": {}})

    def _print_NumberSymbol(self, expr: sp.NumberSymbol) -> str:
        return float_literal(float(expr))

    _print_Pi = _print_NumberSymbol
    _print_Exp1 = _print_NumberSymbol
    _print_GoldenRatio = _print_NumberSymbol
    _print_EulerGamma = _print_NumberSymbol
    _print_Catalan = _print_NumberSymbol

    def _print_Integer(self, expr: sp.Integer) -> str:
        return float_literal(expr)

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, exp = expr.base, expr.exp
        b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"] + 1)
        if exp == sp.S.Half:
            return f"sqrt({self._print(base)})"
        if exp == -sp.S.Half:
            return f"(1.0/sqrt({self._print(base)}))"
        if exp.is_Integer and 1 < exp <= _MAX_EXPANDED_POWER:
            return "(" + "*".join([b] * int(exp)) + ")"
        if exp == -1:
            return f"(1.0/{b})"
        if exp.is_Integer and -_MAX_EXPANDED_POWER <= exp < -1:
            return "(1.0/(" + "*".join([b] * int(-exp)) + "))"
        return f"pow({self._print(base)}, {self._print(exp)})"

    def _print_Piecewise(self, expr: sp.Piecewise) -> str:
        # weldgen_pick (derive/codegen/fastmath.py) evaluates both values and chooses on the
        # bits: no data-dependent branch; a discarded value may be NaN, never trapped.
        return fold_piecewise(self._print, expr, "weldgen_pick")

    def _print_Max(self, expr: sp.Max) -> str:
        # fmax/fmin are library calls without -ffast-math; these are inline selects
        return self._minmax("weldgen_max", expr.args)

    def _print_Min(self, expr: sp.Min) -> str:
        return self._minmax("weldgen_min", expr.args)

    def _print_atan2(self, expr: sp.atan2) -> str:
        # derive/codegen/fastmath.py: emitted with the kernels, a few ulp from the C library's
        y, x = expr.args
        return f"weldgen_atan2({self._print(y)}, {self._print(x)})"

    def _print_BooleanTrue(self, expr: sp.Basic) -> str:
        return "1"

    def _print_BooleanFalse(self, expr: sp.Basic) -> str:
        return "0"


class NumpyPrinter(_SlotPrinter, NumPyPrinter):
    """NumPy printer; ``slots`` maps a Symbol to the Python text that reads it."""

    def __init__(self, slots: Mapping[sp.Symbol, str]) -> None:
        super().__init__(slots, {"fully_qualified_modules": True, "strict": False})

    def _print_Piecewise(self, expr: sp.Piecewise) -> str:
        return fold_piecewise(self._print, expr, "numpy.where")

    def _print_Pow(self, expr: sp.Pow) -> str:
        if expr.exp == -1:
            return f"(1.0/{self.parenthesize(expr.base, 60)})"
        return super()._print_Pow(expr)

    def _print_Max(self, expr: sp.Max) -> str:
        return self._minmax("numpy.maximum", expr.args)

    def _print_Min(self, expr: sp.Min) -> str:
        return self._minmax("numpy.minimum", expr.args)
