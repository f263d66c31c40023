"""The whitelisted expression language of trajectory files: what it accepts, exactly, and what it
refuses — with a message naming the offending part and its column — without evaluating anything."""

from __future__ import annotations

import ast
import math
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnikin import ConfigError, ExpressionError
from omnikin.targets import expressions as ex
from omnikin.targets.expressions import Expression, parse_expression, time_symbol

#: Time bounds here catch a hang or work done before a refusal, not speed (speed targets are
#: benchmarks): each is the bound on a quiet machine times this slack for a shared, loaded one.
HANG_GUARD = 10

T = time_symbol()


def _fuzz_settings(examples: int = 300) -> settings:
    """~300 examples by default; a profile asking for more (``HYPOTHESIS_PROFILE=fuzz``) wins."""
    return settings(
        max_examples=max(examples, settings.default.max_examples),
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )


# ------------------------------------------------------------------------------ hostile input
HOSTILE = [
    (
        "import",
        "__import__('os').system('touch /tmp/pwned')",
        r"__import__ is not an allowed function \(column 1\)",
    ),
    ("dunder-class", "().__class__", r"attribute access '\.__class__' is not allowed \(column 1\)"),
    (
        "mro-walk",
        "().__class__.__bases__[0].__subclasses__()",
        r"(not allowed|can be called).*\(column 1\)",
    ),
    ("lambda", "lambda: 0", r"lambda is not allowed \(column 1\)"),
    ("power-tower", "9**9**9", r"exponent '9\*\*9' is too large.*\(column 4\)"),
    ("comprehension", "[x for x in ()]", r"list comprehension is not allowed \(column 1\)"),
    ("attribute", "t.real", r"attribute access '\.real' is not allowed \(column 1\)"),
    ("subscript", "t[0]", r"subscript 't\[0\]' is not allowed \(column 1\)"),
    ("open", "open('x')", r"open is not an allowed function \(column 1\)"),
    ("string", '"a"', r"string \"a\" is not allowed \(column 1\)"),
    ("bytes", "b'a'", r"bytes b'a' are not allowed"),
    ("complex", "1j", r"complex number 1j is not allowed \(column 1\)"),
    ("arity", "sin(t, t)", r"sin takes 1 argument, got 2 \(column 1\)"),
    ("arity-atan2", "atan2(t)", r"atan2 takes 2 arguments, got 1"),
    ("unknown-function", "foo(t)", r"foo is not an allowed function \(column 1\)"),
    ("huge-float", "1e400", r"number 1e400 is too large \(at most 1e\+06 in magnitude\)"),
    ("huge-int", "10000001", r"number 10000001 is too large"),
    ("other-name", "x + 1", r"name 'x' is not allowed \(column 1\); use t, pi or e"),
    ("bare-function", "sin", r"sin is a function \(column 1\); call it as sin\(\.\.\.\)"),
    ("keyword", "sin(x=t)", r"keyword argument 'x=' is not allowed in sin\(\.\.\.\) \(column 5\)"),
    ("double-star", "sin(**t)", r"keyword argument '\*\*' is not allowed"),
    ("starred", "sin(*t)", r"starred argument is not allowed in sin\(\.\.\.\) \(column 5\)"),
    ("comparison", "t < 1", r"comparison is not allowed"),
    ("boolean", "t and 1", r"boolean operator"),
    ("not", "not t", r"operator 'not' is not allowed"),
    ("conditional", "t if t else 1", r"conditional expression is not allowed"),
    ("f-string", "f'{t}'", r"f-string is not allowed"),
    ("walrus", "(t := 1)", r"assignment expression \(:=\) is not allowed"),
    ("tuple", "t, t", r"tuple is not allowed"),
    ("true", "True", r"True is not allowed"),
    ("none", "None", r"None is not allowed"),
    ("xor", "t^2", r"operator '\^' is not allowed \(use \*\* for powers\) \(column 2\)"),
    ("modulo", "t % 2", r"operator '%' is not allowed \(column 3\)"),
    ("floor-div", "t // 2", r"operator '//' is not allowed"),
    ("call-of-call", "sin(t)(t)", r"only named functions can be called"),
    ("division-by-zero", "t/0", r"division by zero \('0'\) \(column 3\)"),
    ("zero-power", "0**-1", r"division by zero"),
    ("log-zero", "log(0)", r"'log\(0\)' is undefined"),
    ("imaginary", "sqrt(-1)", r"constant 'sqrt\(-1\)' is not a finite real number"),
    ("imaginary-t", "sqrt(-t**2)", r"is not real-valued"),
    (
        "big-constant",
        "1e6*1e6*1e6",
        r"= 1\.00e\+18 is larger than 1e\+15 in magnitude \(column 1\)",
    ),
    ("big-exp", "exp(exp(exp(10)))", r"is larger than 1e\+15"),
    ("exponent", "t**101", r"exponent '101' is too large: a constant exponent must be at most 100"),
    ("huge-fraction", "((1/999999)**100)**100", r"needs more than 2048 bits"),
    ("syntax", "sin(t", r"invalid syntax"),
    ("empty", "   ", r"empty expression"),
    ("newline", "t\n+1", r"character '\\n' is not allowed \(printable ASCII only\) \(column 2\)"),
    ("unicode", "t + \u03c0", r"character 'π' is not allowed .*\(column 5\)"),
    ("too-long", "t+" * 250 + "t", r"expression of 501 characters; at most 500 are accepted"),
    ("too-deep", "sin(" * 30 + "t" + ")" * 30, r"nested more than 24 levels deep"),
    ("too-deep-unary", "-" * 40 + "t", r"nested more than 24 levels deep"),
    ("parentheses", "(" * 210 + "t" + ")" * 210, r"expression of 421 characters|invalid syntax"),
    ("too-many-nodes", "+".join(["t*t"] * 100), r"more than 250 parts"),
    (
        "too-complex",
        "*".join(f"sin({i}*t+1)" for i in range(1, 21)),
        r"too complex to differentiate",
    ),
    ("hexadecimal", "0x10 * t", r"number 0x10 must be written in decimal digits"),
    ("underscore", "1_000", r"number 1_000 must be written in decimal digits"),
    ("escape", r"'\p'", r"invalid syntax: invalid escape sequence"),
    ("not-a-string", 3.5, r"expected a string, got float"),
]


@pytest.mark.parametrize("text, pattern", [h[1:] for h in HOSTILE], ids=[h[0] for h in HOSTILE])
def test_hostile_expressions_are_rejected(text, pattern):
    start = time.perf_counter()
    with pytest.raises(ExpressionError, match=pattern):
        parse_expression(text)
    assert time.perf_counter() - start < 2.0 * HANG_GUARD


def test_expression_errors_are_config_errors_and_value_errors():
    with pytest.raises(ConfigError):
        parse_expression("foo(t)")
    with pytest.raises(ValueError):
        parse_expression("foo(t)")


def test_nothing_is_executed(tmp_path):
    target = tmp_path / "pwned"
    payloads = [
        f"__import__('os').system('touch {target}')",
        f"open('{target}', 'w').write('x')",
        f"[c for c in ().__class__.__base__.__subclasses__()][0]('{target}')",
        f"(lambda: __import__('pathlib').Path('{target}').touch())()",
    ]
    for text in payloads:
        with pytest.raises(ExpressionError):
            parse_expression(text)
    assert not target.exists()
    existed = Path("/tmp/pwned").exists()
    with pytest.raises(ExpressionError, match="__import__ is not an allowed function"):
        parse_expression("__import__('os').system('touch /tmp/pwned')")
    assert Path("/tmp/pwned").exists() == existed


@pytest.mark.parametrize(
    "text",
    [
        "9**9**9",
        "9**9**9**9",
        "(9**9)**(9**9)",
        "2**2**2**2**2**2",
        "10**10**10",
        "exp(9**9**9)",
        "t**(9**9**9)",
        "(-9)**9**9",
    ],
    ids=[
        "9^9^9",
        "9^9^9^9",
        "(9^9)^(9^9)",
        "2-tower",
        "10-tower",
        "exp",
        "t-power",
        "negative-base",
    ],
)
def test_power_towers_are_refused_without_being_computed(text):
    start = time.perf_counter()
    with pytest.raises(ExpressionError, match="too large"):
        parse_expression(text)
    assert time.perf_counter() - start < 0.5 * HANG_GUARD


def test_the_source_never_evaluates_user_text():
    tree = ast.parse(Path(ex.__file__).read_text())
    calls = [node.func for node in ast.walk(tree) if isinstance(node, ast.Call)]
    builtins = {f.id for f in calls if isinstance(f, ast.Name)}
    methods = [f.attr for f in calls if isinstance(f, ast.Attribute)]
    assert not builtins & {"eval", "exec", "compile", "__import__"}
    assert "parse_expr" not in methods and "eval" not in methods
    # sympify once, in Expression.from_sympy, on objects that are numbers or sympy trees already
    assert methods.count("sympify") == 1


def test_columns_and_name_prefix():
    with pytest.raises(ExpressionError, match=r"^y: foo is not an allowed function \(column 5\)"):
        parse_expression("t + foo(t)", name="y")
    with pytest.raises(ExpressionError, match=r"name 'x' is not allowed \(column 3\)"):
        parse_expression("  x")
    # the leftmost offence is reported
    with pytest.raises(ExpressionError, match=r"name 'a' is not allowed \(column 1\)"):
        parse_expression("a + b.c")


# ------------------------------------------------------------------------------ the bounds
def test_bounds_are_inclusive():
    assert parse_expression("1e6").value == 10**6
    assert parse_expression("1000000*t").value == 10**6 * T
    assert parse_expression("t**100").value == T**100
    assert parse_expression("t**-100").value == T**-100
    assert parse_expression("1e6*1e6*1000").value == 10**15
    assert parse_expression("t+" * 124 + "t").value == 125 * T  # 249 nodes
    assert parse_expression(" " * 490 + "2*t").value == 2 * T  # 493 characters
    assert parse_expression("sin(" * 22 + "t" + ")" * 22).value.has(sp.sin)
    assert ex.MAX_LENGTH == 500 and ex.MAX_EXPONENT == 100 and ex.MAX_LITERAL == 1e6


def test_long_sums_are_one_level_deep():
    text = " + ".join(f"{k}*sin({k}*t)" for k in range(1, 31))
    assert len(parse_expression(text).value.args) == 30


# ------------------------------------------------------------------------------ what it accepts
VALID = [
    ("circle", "2*cos(2*pi*t)", 2 * sp.cos(2 * sp.pi * T)),
    (
        "decimals-exact",
        "1.2 + 0.7*sin(2*pi*t)",
        sp.Rational(6, 5) + sp.Rational(7, 10) * sp.sin(2 * sp.pi * T),
    ),
    ("euler", "e**t", sp.exp(T)),
    ("division-exact", "t/3", T / 3),
    ("unary", "-t + +t - -t", T),
    ("polynomial", "0.1*t**3 - 0.5*t**2 + 2", sp.Rational(1, 10) * T**3 - T**2 / 2 + 2),
    ("atan2", "atan2(sin(t), cos(t) + 2)", sp.atan2(sp.sin(T), sp.cos(T) + 2)),
    ("hyperbolic", "sinh(t) + cosh(t) + tanh(t)", sp.sinh(T) + sp.cosh(T) + sp.tanh(T)),
    (
        "inverse-trig",
        "asin(t/2) + acos(t/3) + atan(t)",
        sp.asin(T / 2) + sp.acos(T / 3) + sp.atan(T),
    ),
    (
        "sqrt-log-exp",
        "sqrt(t**2 + 1) * log(t**2 + 2) * exp(-t)",
        sp.sqrt(T**2 + 1) * sp.log(T**2 + 2) * sp.exp(-T),
    ),
    ("tan", "tan(t/4)", sp.tan(T / 4)),
    ("spaces", "  2 * t  ", 2 * T),
    ("constant", "3", sp.Integer(3)),
    ("tiny-fraction", "(1/999999)**100", sp.Rational(1, 999999) ** 100),
]


@pytest.mark.parametrize("text, expected", [v[1:] for v in VALID], ids=[v[0] for v in VALID])
def test_valid_expressions_and_exact_derivatives(text, expected):
    e = parse_expression(text)
    assert sp.simplify(e.value - expected) == 0
    assert sp.simplify(e.first - sp.diff(expected, T)) == 0
    assert sp.simplify(e.second - sp.diff(expected, T, 2)) == 0
    assert e.text == text
    t = np.linspace(0.1, 1.9, 7)
    for f, sym in zip(e.evaluate(t), (expected, sp.diff(expected, T), sp.diff(expected, T, 2))):
        want = np.array([float(sym.subs(T, v)) for v in t])
        np.testing.assert_allclose(f, want, rtol=1e-12, atol=1e-12)


def test_kinks_are_differentiated_where_smooth():
    a = parse_expression("abs(t - 1)")
    value, first, second = a.evaluate(np.array([0.0, 2.0]))
    np.testing.assert_array_equal(value, [1.0, 1.0])
    np.testing.assert_array_equal(first, [-1.0, 1.0])
    np.testing.assert_array_equal(second, [0.0, 0.0])
    s = parse_expression("sign(t)")
    assert s.first == 0 and s.second == 0
    m = parse_expression("min(t, 1)")
    np.testing.assert_array_equal(m.evaluate(np.array([0.5, 2.0]))[0], [0.5, 1.0])
    np.testing.assert_array_equal(m.evaluate(np.array([0.5, 2.0]))[1], [1.0, 0.0])
    big = parse_expression("max(sin(t), 0.5)")
    np.testing.assert_allclose(
        big.evaluate(np.array([0.0, math.pi / 2]))[0], [0.5, 1.0], atol=1e-15
    )
    assert "abs" in str(parse_expression("abs(t)").value)  # prints back in the language


@pytest.mark.parametrize("shape", [(), (5,), (2, 3)], ids=["scalar", "vector", "matrix"])
def test_constants_broadcast_to_the_shape_of_t(shape):
    e = parse_expression("3")
    t = np.zeros(shape)
    for out, want in zip(e.evaluate(t), (3.0, 0.0, 0.0)):
        assert out.shape == shape and out.dtype == np.float64
        assert np.all(out == want)
    assert e.is_constant and not parse_expression("t").is_constant


def test_undefined_points_give_nan_or_inf_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(parse_expression("log(t)")(np.array([0.0])), [-np.inf])
        assert np.isnan(parse_expression("sqrt(t)")(np.array([-1.0]))).all()
        assert np.isnan(parse_expression("t**(1/3)")(np.array([-8.0]))).all()
        assert np.isnan(parse_expression("asin(t)")(np.array([2.0]))).all()


def test_from_sympy():
    s = sp.Symbol("t")
    e = Expression.from_sympy(s**3 + sp.sin(s), text="t**3 + sin(t)")
    assert e.text == "t**3 + sin(t)"
    assert sp.simplify(e.second - (6 * T - sp.sin(T))) == 0
    assert Expression.from_sympy(2.5).value == 2.5
    with pytest.raises(ExpressionError, match="unknown symbols u"):
        Expression.from_sympy(sp.Symbol("u") * s)
    with pytest.raises(ExpressionError, match="expected a sympy expression"):
        Expression.from_sympy("t**2")  # text must go through parse_expression


def test_import_omnikin_does_not_load_sympy():
    code = (
        "import sys, omnikin, omnikin.targets.expressions, omnikin.targets; "
        "print('sympy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ------------------------------------------------------------------------------ fuzzing
def _check_outcome(text) -> None:
    """Either a finite, twice-differentiable expression in t, or an ExpressionError."""
    start = time.perf_counter()
    try:
        e = parse_expression(text)
    except ExpressionError:
        assert time.perf_counter() - start < 5.0 * HANG_GUARD
        return
    assert time.perf_counter() - start < 5.0 * HANG_GUARD
    for part in (e.value, e.first, e.second):
        assert isinstance(part, sp.Expr)
        assert part.free_symbols <= {T}
        assert not part.has(sp.zoo, sp.nan, sp.oo, -sp.oo, sp.I, sp.Derivative)
    t = np.array([-1.5, 0.0, 0.25, 2.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        values = e.evaluate(t)
    for v in values:
        assert v.shape == t.shape and v.dtype == np.float64


_TOKENS = [
    "t",
    "pi",
    "e",
    "1",
    "2.5",
    "0",
    "100",
    "1e6",
    "1e400",
    "9",
    "j",
    "x",
    "_",
    "sin",
    "cos",
    "atan2",
    "sqrt",
    "log",
    "abs",
    "min",
    "foo",
    "__import__",
    "lambda",
    "for",
    "in",
    "if",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ".",
    ":",
    "'",
    '"',
    "+",
    "-",
    "*",
    "/",
    "**",
    "%",
    "^",
    "<",
    "=",
    "@",
    "~",
    "!",
    " ",
    "\\",
    "#",
    "\t",
]


@_fuzz_settings()
@given(
    st.one_of(st.text(max_size=40), st.lists(st.sampled_from(_TOKENS), max_size=25).map("".join))
)
def test_fuzz_random_text(text):
    _check_outcome(text)


_LEAVES = st.one_of(
    st.sampled_from(["t", "pi", "e", "t", "t"]),
    st.integers(-(10**7), 10**7).map(str),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.floats(0, 10).map(lambda v: f"{v:.3g}"),
    st.sampled_from(
        [
            "x",
            "'s'",
            "1j",
            "True",
            "None",
            "().__class__",
            "t.real",
            "[t]",
            "{}",
            "...",
            "b'x'",
            "f'{t}'",
            "1e400",
            "lambda: t",
        ]
    ),
)
_UNARY = sorted(name for name, n in ex.FUNCTIONS.items() if n == 1)
_BINARY = sorted(name for name, n in ex.FUNCTIONS.items() if n == 2)


def _extend(children):
    ops = st.sampled_from(["+", "-", "*", "/", "**", "+", "*", "%", "//", "^", "<", " and "])
    return st.one_of(
        st.tuples(children, ops, children).map(lambda v: f"({v[0]}{v[1]}{v[2]})"),
        st.tuples(st.sampled_from(["-", "+", "-", "not ", "~"]), children).map("".join),
        st.tuples(st.sampled_from(_UNARY + ["foo", "open", "__import__"]), children).map(
            lambda v: f"{v[0]}({v[1]})"
        ),
        st.tuples(st.sampled_from(_BINARY + ["sin"]), children, children).map(
            lambda v: f"{v[0]}({v[1]}, {v[2]})"
        ),
        st.tuples(children, children).map(lambda v: f"{v[0]}[{v[1]}]"),
        st.tuples(children, st.sampled_from(["real", "__class__"])).map(lambda v: f"{v[0]}.{v[1]}"),
    )


@_fuzz_settings()
@given(st.recursive(_LEAVES, _extend, max_leaves=12))
def test_fuzz_random_syntax_trees(text):
    _check_outcome(text)


_CLEAN = st.recursive(
    st.one_of(st.sampled_from(["t", "pi", "e"]), st.floats(-50, 50).map(lambda v: f"{v:.4g}")),
    lambda c: st.one_of(
        st.tuples(c, st.sampled_from(["+", "-", "*", "/", "**"]), c).map(
            lambda v: f"({v[0]}{v[1]}{v[2]})"
        ),
        st.tuples(st.sampled_from(_UNARY), c).map(lambda v: f"{v[0]}({v[1]})"),
        st.tuples(st.sampled_from(_BINARY), c, c).map(lambda v: f"{v[0]}({v[1]}, {v[2]})"),
    ),
    max_leaves=10,
)


@_fuzz_settings()
@given(_CLEAN)
def test_fuzz_grammar_only(text):
    _check_outcome(text)


@pytest.mark.parametrize(
    "text, value",
    [("0.2862**-0.2969", 0.2862**-0.2969), ("2**0.5", 2**0.5), ("(0.5**0.5)**2", 0.5)],
    ids=["fuzz-found-huge-integer", "sqrt2", "nested"],
)
def test_constant_to_a_fractional_power_is_a_number_not_a_huge_rational(text, value):
    """Found by the grammar fuzzer: sympy factored exact rationals into integers of thousands
    of digits (then failed to print them).  Constant powers are evaluated to 30 digits."""
    e = parse_expression(text)
    assert float(e.value) == pytest.approx(value, rel=1e-15)
    assert e.first == 0


def test_constant_power_that_is_not_real_is_refused():
    with pytest.raises(ExpressionError, match=r"is not a finite real number \(column 1\)"):
        parse_expression("(-8)**(1/3)")
