"""``weldgen_atan2`` and the branch-free selects the emitted C calls (``weldgen_fastmath.h``).

The closed forms end in ``atan2`` (ten calls for all eight IK branches), and the C
library's is the largest cost of the IK kernel. This module derives a replacement
that stays within a few units in the last place of ``atan2`` for finite input:

* octant reduction: ``t0 = min(|x|, |y|) / max(|x|, |y|)`` in ``[0, 1]``;
* ``atan(t0) = pi/4 + atan((lo - hi)/(lo + hi))`` above ``tan(pi/8)``, so the polynomial
  works on ``|t| <= tan(pi/8)``;
* ``atan(t) = t P(t^2)``, ``P`` evaluated by Estrin's scheme, the polynomial interpolating
  ``atan(sqrt(u))/sqrt(u)``
  at the Chebyshev nodes of ``u`` in ``[0, tan(pi/8)^2]``, its coefficients computed
  with mpmath at 50 digits (:func:`coefficients`), then rounded to doubles;
* the octant undone: ``pi/2 - r`` where ``|y| > |x|``, ``pi - r`` where ``x`` is
  negative (its sign bit, so ``atan2(+0, -0) = pi`` as in C), the sign of ``y`` last;
* a NaN argument gives NaN (both infinite gives NaN too, where C gives a multiple of pi/4:
  the kernels never pass infinities).

Every choice is made by ``weldgen_pick`` (both values computed, then chosen on the bits):
data-dependent branches mispredict on every other pose of a random batch. The C printer
uses it for every ``Piecewise``, ``Max`` and ``Min`` too.

:func:`check` measures the error against Python's ``math.atan2`` (the C library's),
evaluating the same double operations in the same order as the C text.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import mpmath
import numpy as np

__all__ = [
    "DEGREE",
    "HEADER",
    "HELPERS",
    "TAN_PI_8",
    "c_header",
    "c_source",
    "check",
    "coefficients",
    "evaluate",
]

#: The C functions :func:`c_source` defines, which the C printer calls.
HELPERS = ("weldgen_pick", "weldgen_max", "weldgen_min", "weldgen_atan2")
#: The emitted header holding them (:func:`c_header`), included by every kernel file
#: that calls one.
HEADER = "weldgen_fastmath.h"

#: Degree of ``P`` in ``u = t^2`` (``atan`` is then odd of degree 2 DEGREE + 1).
DEGREE = 11
#: The reduction threshold ``tan(pi/8) = sqrt(2) - 1``, as a double.
TAN_PI_8 = float(mpmath.sqrt(2) - 1)
_DPS = 50


@cache
def coefficients(degree: int = DEGREE) -> tuple[float, ...]:
    """``P``'s monomial coefficients ``c0 .. c_degree`` (``atan(t) ~ t sum c_k t^2k``)."""
    with mpmath.workdps(_DPS):
        top = (mpmath.sqrt(2) - 1) ** 2
        n = degree + 1
        nodes = [top / 2 * (1 + mpmath.cos(mpmath.pi * (k + mpmath.mpf(1) / 2) / n))
                 for k in range(n)]  # fmt: skip

        def f(u: mpmath.mpf) -> mpmath.mpf:
            return mpmath.atan(mpmath.sqrt(u)) / mpmath.sqrt(u)

        V = mpmath.matrix([[u**j for j in range(n)] for u in nodes])
        c = mpmath.lu_solve(V, mpmath.matrix([f(u) for u in nodes]))
        return tuple(float(c[j]) for j in range(n))


def evaluate(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The C function's arithmetic on NumPy doubles, operation for operation."""
    c = coefficients()
    ax, ay = np.abs(x), np.abs(y)
    hi, lo = np.maximum(ax, ay), np.minimum(ax, ay)
    t0 = np.where(hi > 0.0, lo / np.where(hi > 0.0, hi, 1.0), 0.0)
    tr = (lo - hi) / np.where(hi > 0.0, lo + hi, 1.0)
    big = t0 > TAN_PI_8
    t = np.where(big, tr, t0)
    u = t * t
    r = t * _estrin(c, u, lambda a, b, p: a + b * p, lambda p: p * p) + np.where(
        big, math.pi / 4, 0.0
    )
    r = np.where(ay > ax, math.pi / 2 - r, r)
    r = np.where(np.signbit(x), math.pi - r, r)
    return np.where(np.isnan(x) | np.isnan(y), x + y, np.copysign(r, y))


def _estrin(c: tuple[float, ...], u: Any, fma: Any, square: Any) -> Any:
    """``sum c_k u^k`` by Estrin's scheme: pairs ``c_2i + c_2i+1 u``, then pairs of pairs
    with ``u^2``, ``u^4``, ...: a dependency depth of about log2(degree) instead of
    Horner's degree. ``fma(a, b, p)`` makes ``a + b p`` and ``square(p)`` makes ``p p``,
    so the one scheme computes in NumPy (:func:`evaluate`) and writes the C text
    (:func:`c_source`) in the same order of operations; an odd term is carried up as it
    is."""
    terms: list[Any] = list(c)
    power = u
    while len(terms) > 1:
        paired = [fma(terms[i], terms[i + 1], power) for i in range(0, len(terms) - 1, 2)]
        terms = paired + terms[len(paired) * 2 :]
        if len(terms) > 1:
            power = square(power)
    return terms[0]


def _estrin_c(c: tuple[float, ...]) -> tuple[list[str], str]:
    """The C lines of :func:`_estrin` for ``u`` and the name of its result."""
    lines: list[str] = []

    def emit(expr: str, prefix: str) -> str:
        name = f"{prefix}{len(lines)}"
        lines.append(f"    const double {name} = {expr};")
        return name

    def fma(a: Any, b: Any, p: str) -> str:
        return emit(f"{_c_term(a)} + {_c_term(b)} * {p}", "e")

    result = _estrin(c, "u", fma, lambda p: emit(f"{p} * {p}", "u"))
    return lines, result


def _c_term(x: Any) -> str:
    return repr(x) if isinstance(x, float) else str(x)


def c_source() -> str:
    """The ``static inline`` C definitions of :data:`HELPERS` (needs ``<math.h>``)."""
    poly_lines, poly = _estrin_c(coefficients())
    return "\n".join([
        "#include <stdint.h>",
        "#include <string.h>",
        "",
        "/* c ? a : b on the bits, both evaluated: no branch to mispredict */",
        "static inline double weldgen_pick(int c, double a, double b)",
        "{",
        "    uint64_t ua, ub;",
        "    memcpy(&ua, &a, sizeof ua);",
        "    memcpy(&ub, &b, sizeof ub);",
        "    const uint64_t m = (uint64_t)0 - (uint64_t)(c != 0);",
        "    const uint64_t r = (ua & m) | (ub & ~m);",
        "    double out;",
        "    memcpy(&out, &r, sizeof out);",
        "    return out;",
        "}",
        "",
        "/* fmax and fmin (a NaN argument is dropped), without the library call */",
        "static inline double weldgen_max(double a, double b)",
        "{",
        "    return weldgen_pick(b > a || a != a, b, a);",
        "}",
        "",
        "static inline double weldgen_min(double a, double b)",
        "{",
        "    return weldgen_pick(b < a || a != a, b, a);",
        "}",
        "",
        "/* atan2(y, x) for finite y, x within a few ulp: derive/codegen/fastmath.py */",
        "static inline double weldgen_atan2(double y, double x)",
        "{",
        "    const double ax = fabs(x), ay = fabs(y);",
        "    const int steep = ay > ax;",
        "    const double hi = weldgen_pick(steep, ay, ax), lo = weldgen_pick(steep, ax, ay);",
        "    const int zero = !(hi > 0.0);",
        "    /* lo / hi and, above tan(pi/8), (t0 - 1) / (t0 + 1): independent divisions */",
        "    const double t0 = weldgen_pick(zero, 0.0, lo / weldgen_pick(zero, 1.0, hi));",
        "    const double tr = (lo - hi) / weldgen_pick(zero, 1.0, lo + hi);",
        f"    const int big = t0 > {TAN_PI_8!r};",
        "    const double t = weldgen_pick(big, tr, t0);",
        "    const double u = t * t;",
        *poly_lines,
        f"    const double r0 = t * {poly} + weldgen_pick(big, {math.pi / 4!r}, 0.0);",
        f"    const double r1 = weldgen_pick(steep, {math.pi / 2!r} - r0, r0);",
        f"    const double r2 = weldgen_pick(signbit(x) != 0, {math.pi!r} - r1, r1);",
        "    /* NaN in, NaN out, as the C library's (the kernels' finiteness checks rely on it) */",
        "    return weldgen_pick(x != x || y != y, x + y, copysign(r2, y));",
        "}",
    ])  # fmt: skip


def c_header(note: str) -> str:
    """The text of :data:`HEADER`: an include guard, ``<math.h>`` and :func:`c_source`.

    ``note`` is the "autogenerated, do not edit" line of the header comment.
    """
    return (
        f"/*\n * {HEADER}: the branch-free helpers the kernels call ({', '.join(HELPERS)}).\n"
        f" *\n * {note}\n"
        " * Depends only on the C99 headers <math.h>, <stdint.h>, <string.h>.\n */\n"
        "#ifndef WELDGEN_FASTMATH_H\n#define WELDGEN_FASTMATH_H\n\n#include <math.h>\n"
        f"{c_source()}\n\n#endif\n"
    )


def check(n: int = 400_000, seed: int = 20261213) -> dict[str, float]:
    """Largest errors against ``math.atan2`` (rad), and the special cases."""
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.uniform(-8, 8, (2, n))
    y, x = rng.normal(size=n) * scale[0], rng.normal(size=n) * scale[1]
    # the octant boundaries and the reduction threshold, where branches meet
    th = np.concatenate([np.linspace(-math.pi, math.pi, 20001), math.pi / 8 * np.arange(-8, 9)])
    y, x = np.concatenate([y, np.sin(th), [0.0, -0.0, 0.0, -0.0, 1.0, -1.0]]), np.concatenate(
        [x, np.cos(th), [1.0, 1.0, -1.0, -1.0, 0.0, -0.0]]
    )
    ref = np.array([math.atan2(a, b) for a, b in zip(y.tolist(), x.tolist(), strict=True)])
    err = np.abs(evaluate(y, x) - ref)
    zeros = evaluate(np.array([0.0, -0.0, 0.0, -0.0]), np.array([1.0, 1.0, -0.0, -0.0]))
    ref0 = [math.atan2(0.0, 1.0), math.atan2(-0.0, 1.0), math.atan2(0.0, -0.0),
            math.atan2(-0.0, -0.0)]  # fmt: skip
    nan = evaluate(np.array([math.nan, 1.0, math.nan]), np.array([1.0, math.nan, math.nan]))
    return {
        "atan2_nan_not_propagated": float(np.sum(~np.isnan(nan))),
        "atan2_abs_error_rad": float(err.max()),
        "atan2_ulps_of_pi": float(err.max() / math.ulp(math.pi)),
        "atan2_signed_zero_mismatches": float(np.sum(np.copysign(1, zeros) != np.copysign(1, ref0))
                                              + np.sum(zeros != ref0)),
    }  # fmt: skip
