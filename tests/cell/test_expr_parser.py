"""Tests of the safe expression parser (weldgen.cell.parse_expression)."""

from __future__ import annotations

import time
import warnings
from fractions import Fraction
from pathlib import Path

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from weldgen.cell import CONSTANTS, FUNCTIONS, parse_expression
from weldgen.cell._expr import MAX_LENGTH, MAX_NESTING
from weldgen.errors import CellError, ExpressionError, WeldgenError

SEAM = ("lam",)
SURFACE = ("r", "alpha", "z")
lam = sympy.Symbol("lam", real=True)
r, alpha, z = (sympy.Symbol(name, real=True) for name in SURFACE)


def seam(text: str) -> sympy.Expr:
    return parse_expression(text, SEAM, "seam.r")


def refused(text: object, variables: tuple[str, ...] = SEAM) -> ExpressionError:
    with pytest.raises(ExpressionError) as info:
        parse_expression(text, variables, "seam.r")
    return info.value


# -- what is accepted ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("2*pi/2000*lam", sympy.pi * lam / 1000),
        ("(lam - 1000)**2/100**2 + 100", (lam - 1000) ** 2 / 10000 + 100),
        ("lam", lam),
        ("-2**2", sympy.Integer(-4)),
        ("2**-1", sympy.Rational(1, 2)),
        ("2**3**2", sympy.Integer(512)),
        ("1 - 2 - 3", sympy.Integer(-4)),
        ("8/2/2", sympy.Integer(2)),
        ("2*3 + 4", sympy.Integer(10)),
        ("+lam", lam),
        ("--lam", lam),
        ("E**lam", sympy.exp(lam)),
        ("E", sympy.E),
        ("pi", sympy.pi),
        ("lam**0.5", sympy.sqrt(lam)),
        ("abs(lam)", sympy.Abs(lam)),
        ("atan2(lam, 1)", sympy.atan2(lam, 1)),
        ("(sin)(lam)", sympy.sin(lam)),
        ("  lam + 1  ", lam + 1),
        ("(lam +\n 1)", lam + 1),
        ("lam**lam", lam**lam),
        ("2**100", sympy.Integer(2) ** 100),
        ("2**-100", sympy.Rational(1, 2**100)),
        ("0x10", sympy.Integer(16)),
    ],
)
def test_accepted_expressions_build_the_expected_sympy(text: str, expected: sympy.Expr) -> None:
    assert seam(text) == expected


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("0.1", Fraction(1, 10)),
        ("0.5", Fraction(1, 2)),
        ("1e-3", Fraction(1, 1000)),
        ("1.5E2", Fraction(150)),
        (".25", Fraction(1, 4)),
        ("3.", Fraction(3)),
        ("1_000.5", Fraction(2001, 2)),
        ("0.1000000000000000000001", Fraction(1000000000000000000001, 10**22)),
    ],
)
def test_decimal_literals_are_exact_rationals(text: str, value: Fraction) -> None:
    result = seam(text)
    assert result.is_Rational
    assert Fraction(int(result.p), int(result.q)) == value


def test_integers_are_sympy_integers() -> None:
    result = seam("12345678901234567890")
    assert isinstance(result, sympy.Integer)
    assert int(result) == 12345678901234567890


def test_variables_are_real_symbols() -> None:
    result = parse_expression("r - (z - 1000)**2/100**2 - 100 + 0*alpha", SURFACE, "part.surface")
    assert result == r - (z - 1000) ** 2 / 10000 - 100
    for symbol in result.free_symbols:
        assert symbol.is_real
    assert seam("lam").is_real


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_whitelisted_function(name: str) -> None:
    function, arity = FUNCTIONS[name]
    arguments = ", ".join(["lam"] * arity)
    assert seam(f"{name}({arguments})") == function(*([lam] * arity))


def test_abs_is_sympy_abs() -> None:
    assert seam("abs(lam)").func is sympy.Abs


def test_constants_are_pi_and_e() -> None:
    assert dict(CONSTANTS) == {"pi": sympy.pi, "E": sympy.E}


def test_limits_at_their_boundary_are_accepted() -> None:
    assert seam("lam" + " " * (MAX_LENGTH - 3)) == lam
    assert seam("(" * MAX_NESTING + "lam" + ")" * MAX_NESTING) == lam
    assert seam("+".join(["lam"] * 150)) == 150 * lam
    assert seam("lam**100") == lam**100
    assert seam("lam**-100") == lam**-100


# -- what is refused ----------------------------------------------------------------

HOSTILE = [
    ("__import__('os').system('touch /tmp/pwned')", "expr-construct"),
    ("__import__('os')", "expr-dunder"),
    ("().__class__.__bases__", "expr-construct"),
    ("lambda: 0", "expr-construct"),
    ("[x for x in ()]", "expr-construct"),
    ("(x for x in ())", "expr-construct"),
    ("9**9**9", "expr-big-exponent"),
    ("(" * 10000 + "lam" + ")" * 10000, "expr-too-long"),
    ("(" * (MAX_NESTING + 1) + "lam" + ")" * (MAX_NESTING + 1), "expr-too-nested"),
    ("[" * 500 + "]" * 500, "expr-too-nested"),
    ("\uff4c\uff41\uff4d", "expr-non-ascii"),  # fullwidth "lam"
    ("l\u0430m", "expr-non-ascii"),  # Cyrillic a
    ("\U0001d459am", "expr-non-ascii"),  # mathematical italic l
    ("lam\u00a0+ 1", "expr-non-ascii"),  # no-break space
    ("exec", "expr-unknown-name"),
    ("eval", "expr-unknown-name"),
    ("open", "expr-unknown-name"),
    ("exec('import os')", "expr-unknown-function"),
    ("eval('1')", "expr-unknown-function"),
    ("open('/etc/passwd')", "expr-unknown-function"),
    ("sin.__self__", "expr-construct"),
    ("sin.__self__.open('x')", "expr-construct"),
    ("lam if 1 else 0", "expr-construct"),
    ('f"{lam}"', "expr-construct"),
    ("f'{__import__(\"os\")}'", "expr-construct"),
    ("(lam := 1)", "expr-construct"),
    ("lam[0]", "expr-construct"),
    ("lam < 1", "expr-construct"),
    ("lam and 1", "expr-construct"),
    ("not lam", "expr-operator"),
    ("'lam'", "expr-construct"),
    ("b'lam'", "expr-construct"),
    ("True", "expr-construct"),
    ("None", "expr-construct"),
    ("1j", "expr-construct"),
    ("...", "expr-construct"),
    ("(lam, 1)", "expr-construct"),
    ("{lam: 1}", "expr-construct"),
    ("sin(*[lam])", "expr-construct"),
    ("sin(x=lam)", "expr-construct"),
    ("sin(lam)(1)", "expr-call-form"),
    ("__builtins__", "expr-dunder"),
    ("globals()", "expr-unknown-function"),
    ("lam\x00", "expr-control-char"),
    ("-" * 997 + "lam", "expr-too-deep"),
    ("exp(exp(exp(100)))", "expr-not-real"),
    ("((9**99)**99)**99", "expr-big-constant"),
    ("(1/9**99)**99", "expr-big-constant"),
    ("9" * 999, "expr-not-real"),
]


@pytest.mark.parametrize(("text", "code"), HOSTILE, ids=lambda value: repr(value)[:40])
def test_hostile_input_is_refused_quickly_without_side_effects(
    text: str, code: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    marker = tmp_path / "pwned"
    payloads = [text, text.replace("/tmp/pwned", str(marker))]
    for payload in payloads:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            start = time.perf_counter()
            err = refused(payload)
            elapsed = time.perf_counter() - start
        assert elapsed < 1.0, f"took {elapsed:.3f} s"
        assert err.code == code, str(err)
        assert "[seam] r" in str(err)
        assert caught == []
    assert not marker.exists()
    assert not Path("/tmp/pwned").exists()
    assert capsys.readouterr() == ("", "")


# (text, error code, what the problem says): constants that are not finite reals, and
# syntax errors, which give the position
REFUSED_WITH_REASON: list[tuple[str, str, str]] = [
    ("1/0", "expr-not-real", "infinite"),
    ("log(0)", "expr-not-real", "infinite"),
    ("lam + 1/0", "expr-not-real", "infinite"),
    ("lam/(lam - lam)", "expr-not-real", "infinite"),
    ("0**-1", "expr-not-real", "infinite"),
    ("tan(pi/2)", "expr-not-real", "infinite"),
    ("atan2(0, 0)", "expr-not-real", "undefined"),
    ("sqrt(-1)", "expr-not-real", "complex"),
    ("log(-1)", "expr-not-real", "complex"),
    ("acos(2)", "expr-not-real", "outside the real domain"),
    ("(-8)**(1/3)", "expr-not-real", "outside the real domain"),
    ("exp(1000)", "expr-not-real", "too large"),
    ("sinh(1000)*lam", "expr-not-real", "too large"),
    ("1e400", "expr-not-real", "too large"),
    ("exp(exp(lam - lam + 100))", "expr-not-real", "too large"),
    ("lam +", "expr-syntax", "column"),
    ("lam )", "expr-syntax", "column 5"),
    ("(lam", "expr-syntax", "column"),
    ("lam lam", "expr-syntax", "column"),
    (" lam\n+ 1", "expr-syntax", "line 2, column 1"),
]


@pytest.mark.parametrize(("text", "code", "reason"), REFUSED_WITH_REASON)
def test_refused_with_code_and_reason(text: str, code: str, reason: str) -> None:
    """Constants must be finite reals; syntax errors give the position."""
    err = refused(text)
    assert err.code == code
    assert reason in err.problem


@pytest.mark.parametrize(
    "text", ["1e200*lam", "lam*1e100*1e100", "exp(400)", "1e100*(1e-100*lam + 1e100)", "-2e150"]
)
def test_constants_above_1e150_are_refused(text: str) -> None:
    err = refused(text)
    assert err.code == "expr-big-value"
    assert "at most 1e+150" in err.problem and "[seam] r" in str(err)


@pytest.mark.parametrize("text", ["1e150*lam", "-1e150", "1e-308*lam", "5e-324*lam", "1e-400"])
def test_tiny_constants_and_1e150_are_accepted(text: str) -> None:
    assert seam(text).is_number or seam(text).free_symbols == {lam}


def test_big_constant_exponent_is_refused_before_computing() -> None:
    start = time.perf_counter()
    err = refused("9**9**9")
    assert time.perf_counter() - start < 1.0
    assert "387420489" in err.problem
    assert "at most 100" in err.problem
    assert refused("lam**101").code == "expr-big-exponent"
    assert refused("lam**(-2*60)").code == "expr-big-exponent"
    assert refused("2**exp(5)").code == "expr-big-exponent"


def test_too_long_and_empty() -> None:
    assert refused("lam" + " " * (MAX_LENGTH - 2)).code == "expr-too-long"
    assert refused("").code == "expr-empty"
    assert refused(" \n\t ").code == "expr-empty"


def test_tree_depth_is_guarded() -> None:
    err = refused("+".join(["lam"] * 250))
    assert err.code == "expr-too-deep"
    assert "200" in err.problem


@pytest.mark.parametrize("value", [None, 5, 1.5, b"lam", ["lam"], True])
def test_non_string_is_refused(value: object) -> None:
    err = refused(value)
    assert err.code == "expr-type"


def test_errors_name_key_piece_position_and_reason() -> None:
    err = refused("lam + sinn(lam)")
    assert isinstance(err, CellError)
    assert isinstance(err, WeldgenError)
    assert err.key == "seam.r"
    assert err.expression == "lam + sinn(lam)"
    assert str(err) == (
        "[seam] r: unknown function `sinn` at column 7 (did you mean `sin`?); "
        "allowed functions are sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, "
        "exp, log, sqrt, abs"
    )


def test_unknown_names_get_a_suggestion() -> None:
    assert "did you mean `lam`" in refused("lamb").problem
    assert "did you mean `E`" in refused("e").problem
    assert "did you mean `pi`" in refused("PI").problem
    assert "allowed names are lam, pi, E" in refused("x").problem
    surface_err = refused("lam", SURFACE)
    assert "allowed names are r, alpha, z, pi, E" in surface_err.problem


def test_operator_messages() -> None:
    err = refused("lam ^ 2")
    assert err.code == "expr-operator"
    assert "(** is the power)" in err.problem
    for text in ("lam // 2", "lam % 2", "lam @ lam", "lam << 1", "~lam"):
        assert refused(text).code == "expr-operator"


def test_function_misuse() -> None:
    assert refused("sin").code == "expr-uncalled-function"
    err = refused("atan2(lam)")
    assert err.code == "expr-arity"
    assert "takes 2 argument(s), got 1" in err.problem
    assert refused("sin()").code == "expr-arity"


def test_invalid_variable_names_are_a_programming_error() -> None:
    for variables in (("pi",), ("sin",), ("not a name",)):
        with pytest.raises(ValueError, match="invalid expression variable"):
            parse_expression("1", variables, "seam.r")


def test_parses_are_memoised_per_text_and_variables_and_errors_are_not() -> None:
    text = "(lam - 1000)**2/100**2 + 100 + 0*7.25"
    first = parse_expression(text, SEAM, "seam.r")
    assert parse_expression(text, ["lam"], "seam.z") is first  # the key names errors only
    other = parse_expression("r + 7.25", SURFACE, "part.surface")
    assert other == r + sympy.Rational(29, 4)
    with pytest.raises(ExpressionError, match="unknown name `r`"):
        parse_expression("r + 7.25", SEAM, "seam.r")  # another variable set, its own result
    # A refused text is refused every time, each error naming its own key and text.
    bad = "lam + sinn(lam) + 7.25"
    for key in ("seam.r", "seam.alpha", "part.surface", "seam.r"):
        with pytest.raises(ExpressionError) as info:
            parse_expression(bad, SEAM, key)
        assert info.value.key == key and info.value.expression == bad
        assert info.value.code == "expr-unknown-function"
        assert str(info.value).startswith(f"[{key.split('.')[0]}] {key.split('.')[1]}: ")
        assert info.value.__cause__ is None and info.value.__suppress_context__


# -- properties -----------------------------------------------------------------------

_TOKENS = [
    "lam",
    "r",
    "x",
    "pi",
    "E",
    "e",
    "1",
    "0",
    "2",
    "0.5",
    "1e3",
    "9",
    "100",
    "+",
    "-",
    "*",
    "/",
    "**",
    "(",
    ")",
    ",",
    " ",
    ".",
    "_",
    "__",
    "[",
    "]",
    "sin",
    "cos",
    "atan2",
    "log",
    "sqrt",
    "abs",
    "exp",
    "lambda",
    ":",
    "if",
    "else",
    "'",
    '"',
    "=",
    "<",
    "and",
    "not",
    "j",
    "#",
    "\\",
    "\n",
    "\u00e9",
]


def _check_outcome(text: str) -> None:
    try:
        result = parse_expression(text, SEAM, "seam.z")
    except ExpressionError as err:
        assert err.key == "seam.z"
        assert err.problem
    else:
        assert isinstance(result, sympy.Expr)
        assert {symbol.name for symbol in result.free_symbols} <= set(SEAM)


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=40))
def test_fuzz_random_text_never_crashes(text: str) -> None:
    _check_outcome(text)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.sampled_from(_TOKENS), max_size=25).map("".join))
def test_fuzz_token_soup_never_crashes(text: str) -> None:
    _check_outcome(text)


def _polynomials() -> st.SearchStrategy[tuple[str, Fraction]]:
    """(text, exact value at lam = 3/2) of random fully parenthesised expressions."""
    at = Fraction(3, 2)
    leaves = st.one_of(
        st.just(("lam", at)),
        st.integers(-50, 50).map(lambda n: (str(n), Fraction(n))),
        st.decimals(-100, 100, places=3, allow_nan=False).map(lambda d: (str(d), Fraction(d))),
    )

    def combine(children: st.SearchStrategy[tuple[str, Fraction]]) -> st.SearchStrategy:
        def apply(op: str, a: tuple[str, Fraction], b: tuple[str, Fraction]):
            value = {"+": a[1] + b[1], "-": a[1] - b[1], "*": a[1] * b[1]}[op]
            return (f"({a[0]}) {op} ({b[0]})", value)

        power = st.tuples(children, st.integers(0, 3)).map(
            lambda pair: (f"({pair[0][0]})**{pair[1]}", pair[0][1] ** pair[1])
        )
        return st.one_of(st.builds(apply, st.sampled_from("+-*"), children, children), power)

    return st.recursive(leaves, combine, max_leaves=8)


@settings(max_examples=100, deadline=None)
@given(_polynomials())
def test_random_polynomials_evaluate_exactly(case: tuple[str, Fraction]) -> None:
    text, expected = case
    result = seam(text).subs(lam, sympy.Rational(3, 2))
    assert result == sympy.Rational(expected.numerator, expected.denominator)
