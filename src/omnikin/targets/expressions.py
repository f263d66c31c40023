"""A small, whitelisted language for trajectory expressions in files: ``x: "2*cos(2*pi*t)"``.

Text is parsed with :func:`ast.parse` (``mode="eval"``) and translated node by node into a sympy
expression; nothing the user writes is ever evaluated, executed or handed to ``sympify``.  The
result carries the exact first and second derivatives with respect to the time ``t`` [s]
(``sympy.diff``) and fast numpy callables compiled from that trusted tree.

The language
------------
* numbers: integer and decimal literals (``3``, ``0.7``, ``1e-3``); decimals are read exactly
  (``0.7`` is 7/10), so derivatives are exact;
* names: the time ``t`` and the constants ``pi`` and ``e``;
* operators: ``+ - * / **``, unary ``-`` and ``+``, parentheses (``/`` is exact division);
* functions (see :data:`FUNCTIONS`): ``sin cos tan asin acos atan atan2(y, x) sinh cosh tanh
  exp log sqrt abs sign min(a, b) max(a, b)``.  ``log`` is the natural logarithm.  ``abs``,
  ``sign``, ``min`` and ``max`` are differentiated where they are smooth: d|f|/dt = sign(f)·f',
  d sign(f)/dt = 0, and ``min``/``max`` are (a + b ∓ |a − b|)/2; at a kink the derivative takes
  the value of ``sign(0) = 0``.

Everything else is rejected with an :class:`~omnikin.ExpressionError` that names the offending part
and its 1-based column: attributes, subscripts, other names, keyword or starred arguments,
lambdas, comprehensions, comparisons, boolean operators, conditional expressions, strings,
f-strings, bytes, booleans, complex numbers, and the bounds below.

Bounds (module constants)
-------------------------
:data:`MAX_LENGTH` characters of printable ASCII; :data:`MAX_NODES` syntax nodes;
:data:`MAX_DEPTH` levels of nesting (a chain ``a + b - c + ...`` or ``a * b / c ...`` counts as one
level, as it becomes one sympy ``Add``/``Mul``); number literals at most :data:`MAX_LITERAL` in
magnitude; a constant exponent at most :data:`MAX_EXPONENT` in magnitude (checked before the power
is formed, so ``9**9**9`` is refused without being computed); every constant sub-expression must be
a finite real number at most :data:`MAX_CONSTANT` in magnitude, and exact fractions at most
:data:`MAX_RATIONAL_BITS` bits in numerator and denominator; and an estimate of the size of the
second derivative (computed on the syntax tree before any differentiation) at most
:data:`MAX_DERIVATIVE_COST`.  Together they bound the time parsing takes (well under a second).

Evaluation
----------
The callables take an array of times and return float arrays of the same shape, constants
broadcast.  Where an expression is undefined (``log(t)`` at t = 0, ``sqrt(t)`` for t < 0) the
numpy result is ``nan`` or ``±inf`` without a warning; callers that must not see those values
(:class:`~omnikin.targets.TrajectoryTarget`) check and raise.

``sympy`` is imported only when an expression is parsed, so ``import omnikin`` stays light.

The interval bounds that refuse a target with a pole between the samples
(:func:`unbounded_between`, :func:`check_target_between_samples`) live in
:mod:`omnikin.targets.expression_bounds` and are re-exported here.

>>> x = parse_expression("2*cos(2*pi*t)")
>>> x.first
-4*pi*sin(2*pi*t)
>>> x.second
-8*pi**2*cos(2*pi*t)
>>> [round(float(v), 12) for v in x([0.0, 0.25])]
[2.0, 0.0]
"""

from __future__ import annotations

import ast
import math
import re
import warnings
from dataclasses import dataclass
from functools import cached_property
from typing import Any
from collections.abc import Callable

import numpy as np

from ..errors import ExpressionError

__all__ = [
    "unbounded_between",  # noqa: F822 (expression_bounds, via __getattr__)
    "check_target_between_samples",  # noqa: F822 (expression_bounds, via __getattr__)
    "BOUND_START_INTERVALS",  # noqa: F822 (expression_bounds, via __getattr__)
    "BOUND_BISECTIONS",  # noqa: F822 (expression_bounds, via __getattr__)
    "BOUND_MAX_INTERVALS",  # noqa: F822 (expression_bounds, via __getattr__)
    "MAX_LENGTH",
    "MAX_NODES",
    "MAX_DEPTH",
    "MAX_LITERAL",
    "MAX_EXPONENT",
    "MAX_CONSTANT",
    "MAX_RATIONAL_BITS",
    "MAX_DERIVATIVE_COST",
    "FUNCTIONS",
    "NAMES",
    "Expression",
    "parse_expression",
    "time_symbol",
]

#: Longest accepted expression text, in characters.
MAX_LENGTH = 500
#: Most syntax nodes (numbers, names, operators, calls) in one expression.
MAX_NODES = 250
#: Deepest nesting; a chain of ``+``/``-`` or of ``*``/``/`` counts as one level.
MAX_DEPTH = 24
#: Largest magnitude of a number literal (``1e6`` is accepted, ``1e7`` is not).
MAX_LITERAL = 1e6
#: Largest magnitude of an exponent that is a constant (``t**100`` is accepted, ``t**101`` not).
MAX_EXPONENT = 100
#: Largest magnitude of any constant sub-expression (``1e6*1e6`` is accepted, ``(1e6)**3`` not).
MAX_CONSTANT = 1e15
#: Most bits in the numerator or denominator of an exact constant fraction.
MAX_RATIONAL_BITS = 2048
#: Largest estimated size (tree nodes) of the second derivative.
MAX_DERIVATIVE_COST = 20_000

#: The allowed functions and their numbers of arguments.
FUNCTIONS: dict[str, int] = {
    "sin": 1,
    "cos": 1,
    "tan": 1,
    "asin": 1,
    "acos": 1,
    "atan": 1,
    "atan2": 2,
    "sinh": 1,
    "cosh": 1,
    "tanh": 1,
    "exp": 1,
    "log": 1,
    "sqrt": 1,
    "abs": 1,
    "sign": 1,
    "min": 2,
    "max": 2,
}
#: The allowed names: the time and two constants.
NAMES = ("t", "pi", "e")

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_BAD_BINOPS = {
    ast.FloorDiv: "//",
    ast.Mod: "%",
    ast.MatMult: "@",
    ast.LShift: "<<",
    ast.RShift: ">>",
    ast.BitOr: "|",
    ast.BitXor: "^",
    ast.BitAnd: "&",
}
_KINDS = {
    ast.Lambda: "lambda",
    ast.ListComp: "list comprehension",
    ast.SetComp: "set comprehension",
    ast.DictComp: "dict comprehension",
    ast.GeneratorExp: "generator expression",
    ast.Compare: "comparison",
    ast.BoolOp: "boolean operator ('and'/'or')",
    ast.IfExp: "conditional expression",
    ast.JoinedStr: "f-string",
    ast.FormattedValue: "f-string",
    ast.NamedExpr: "assignment expression (:=)",
    ast.Tuple: "tuple",
    ast.List: "list",
    ast.Set: "set",
    ast.Dict: "dict",
    ast.Starred: "starred expression",
    ast.Await: "await",
    ast.Yield: "yield",
    ast.YieldFrom: "yield",
    ast.Slice: "slice",
    ast.Subscript: "subscript",
    ast.Attribute: "attribute access",
}


# ------------------------------------------------------------------------------ sympy, lazily
_SYMPY: dict[str, Any] = {}


def _sympy():
    import sympy

    return sympy


def time_symbol():
    """The sympy symbol of time, ``t`` (declared real)."""
    return _sympy().Symbol("t", real=True)


def smooth_functions():
    """``abs`` and ``sign`` as sympy functions with the derivatives used where they are smooth.

    d|f|/dt = sign(f)·f' and d sign(f)/dt = 0; at a kink the derivative takes the value of
    ``sign(0) = 0``.  The two classes are made once and cached.

    Returns
    -------
    abs_, sign : type
        The sympy function classes the language's ``abs`` and ``sign`` build.

    Examples
    --------
    >>> abs_, sign = smooth_functions()
    >>> t = time_symbol()
    >>> abs_(t ** 3).diff(t)
    3*t**2*sign(t**3)
    """
    if "abs" in _SYMPY:
        return _SYMPY["abs"], _SYMPY["sign"]
    sp = _sympy()

    def numpy_code(name):
        def code(self, printer):
            return (
                f"{printer._module_format(printer._module + '.' + name)}"
                f"({printer._print(self.args[0])})"
            )

        return code

    def abs_eval(cls, x):
        if x.is_number:
            return sp.Abs(x)
        if x.is_extended_nonnegative:
            return x
        if x.is_extended_nonpositive:
            return -x
        if x.could_extract_minus_sign():
            return cls(-x)
        return None

    def sign_eval(cls, x):
        if x.is_number:
            return sp.sign(x)
        if x.is_extended_positive:
            return sp.S.One
        if x.is_extended_negative:
            return sp.S.NegativeOne
        if x.could_extract_minus_sign():
            return -cls(-x)
        return None

    sign = type(
        "sign",
        (sp.Function,),
        {
            "nargs": 1,
            "eval": classmethod(sign_eval),
            "fdiff": lambda self, argindex=1: sp.S.Zero,
            "_numpycode": numpy_code("sign"),
            "_pythoncode": numpy_code("sign"),
            "__module__": __name__,
        },
    )
    abs_ = type(
        "abs",
        (sp.Function,),
        {
            "nargs": 1,
            "eval": classmethod(abs_eval),
            "fdiff": lambda self, argindex=1: sign(self.args[0]),
            "_numpycode": numpy_code("abs"),
            "_pythoncode": numpy_code("abs"),
            "__module__": __name__,
        },
    )
    _SYMPY["abs"], _SYMPY["sign"] = abs_, sign
    return abs_, sign


def _function_table():
    if "table" in _SYMPY:
        return _SYMPY["table"]
    sp = _sympy()
    abs_, sign = smooth_functions()
    table = {
        "sin": sp.sin,
        "cos": sp.cos,
        "tan": sp.tan,
        "asin": sp.asin,
        "acos": sp.acos,
        "atan": sp.atan,
        "atan2": sp.atan2,
        "sinh": sp.sinh,
        "cosh": sp.cosh,
        "tanh": sp.tanh,
        "exp": sp.exp,
        "log": sp.log,
        "sqrt": sp.sqrt,
        "abs": abs_,
        "sign": sign,
        "min": lambda a, b: (a + b - abs_(a - b)) / 2,
        "max": lambda a, b: (a + b + abs_(a - b)) / 2,
    }
    _SYMPY["table"] = table
    return table


# ------------------------------------------------------------------------------ the expression
@dataclass(frozen=True)
class Expression:
    """A function of time ``t`` [s] with its exact first and second derivatives.

    Build one with :func:`parse_expression` (untrusted text) or :meth:`from_sympy` (trusted code).

    Attributes
    ----------
    text : str
        The source text (for reports and file metadata).
    value, first, second : sympy.Expr
        f(t), df/dt and d²f/dt², exact.
    """

    text: str
    value: Any
    first: Any
    second: Any

    @classmethod
    def from_sympy(cls, expr, *, text: str | None = None, name: str | None = None) -> Expression:
        """An expression from trusted sympy code (or a number).

        A symbol named ``t`` (with any assumptions) is taken as the time; other symbols are an
        error.  ``text`` defaults to ``str(expr)``.

        >>> import sympy
        >>> Expression.from_sympy(sympy.Symbol("t") ** 3).second
        6*t
        """
        sp = _sympy()
        prefix = f"{name}: " if name else ""
        if isinstance(expr, bool) or not isinstance(expr, (int, float, sp.Basic)):
            raise ExpressionError(
                f"{prefix}expected a sympy expression in t or a number, got {type(expr).__name__}"
            )
        expr = sp.sympify(expr)  # a number or an existing sympy object: no parsing of text
        if not isinstance(expr, sp.Expr):
            raise ExpressionError(f"{prefix}{expr!r} is not a scalar expression")
        t = time_symbol()
        # free symbols are typed as sympy.Basic: read the name of each (symbol) by getattr
        others = sorted(str(s) for s in expr.free_symbols if getattr(s, "name", None) != "t")
        if others:
            raise ExpressionError(
                f"{prefix}unknown symbols {', '.join(others)}: only the time t is allowed"
            )
        expr = expr.subs({s: t for s in expr.free_symbols})
        return _finish(expr, str(expr) if text is None else text, prefix)

    # -------------------------------------------------------------------- numerical evaluation
    @cached_property
    def _callables(self) -> tuple[Callable, Callable, Callable]:
        return _compile(self.value), _compile(self.first), _compile(self.second)

    @property
    def callables(self) -> tuple[Callable, Callable, Callable]:
        """Numpy functions ``(f, df/dt, d²f/dt²)``: float array of t's shape in, out."""
        return self._callables

    def __call__(self, t) -> np.ndarray:
        """f(t) as a float array of t's shape."""
        return self._callables[0](t)

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(f(t), f'(t), f''(t)) as float arrays of t's shape."""
        f0, f1, f2 = self._callables
        return f0(t), f1(t), f2(t)

    @property
    def is_constant(self) -> bool:
        """True when the expression does not depend on t."""
        return not self.value.free_symbols

    def __str__(self) -> str:
        return self.text


def _constant_value(expr):
    """A constant subexpression as one 17-digit float, evaluated with enough precision that a
    cancellation (sympy folds ``asin(sin(10**15))`` into ``-10**15 + 318309886183791*pi``) keeps
    its digits; ``None`` if it is not a finite real number."""
    sp = _sympy()
    try:
        v = expr.evalf(30, maxn=400)
    except (ArithmeticError, ValueError, TypeError, RecursionError):
        return None
    if not v.is_Float or not v.is_finite:
        return None
    return sp.Float(v, 17)


def _fold_constants(expr):
    """``expr`` with every constant sum or product that mixes numbers and symbols like π (where
    float evaluation would cancel digits) replaced by its value, accurately."""
    if not expr.args or expr.is_Number:
        return expr
    if not expr.free_symbols:
        if expr.is_Add or expr.is_Mul:
            value = _constant_value(expr)
            return expr if value is None else value
        return expr.func(*[_fold_constants(a) for a in expr.args])
    if expr.is_Add or expr.is_Mul:
        consts = [a for a in expr.args if not a.free_symbols]
        rest = [_fold_constants(a) for a in expr.args if a.free_symbols]
        if len(consts) > 1 or (consts and (consts[0].is_Add or consts[0].is_Mul)):
            value = _constant_value(expr.func(*consts))
            if value is not None:
                consts = [value]
        return expr.func(*consts, *rest)
    return expr.func(*[_fold_constants(a) for a in expr.args])


def _compile(expr) -> Callable:
    """A numpy function of t for a trusted sympy tree.

    Exact fractions and integers beyond 2**53 become 17-digit floats first, so that the generated
    code never divides Python integers into an overflow.  Where the expression is undefined the
    result is nan (or ±inf), without a warning.
    """
    sp = _sympy()
    expr = _fold_constants(expr)
    numbers = {
        a: sp.Float(a, 17) for a in expr.atoms(sp.Rational) if not a.is_Integer or abs(a) > 2**53
    }
    fn = sp.lambdify(
        time_symbol(), expr.xreplace(numbers) if numbers else expr, modules="numpy", cse=True
    )

    def evaluate(t):
        arr = np.asarray(t, dtype=float)
        with np.errstate(all="ignore"):
            try:
                out = np.asarray(fn(arr))
            except (ArithmeticError, ValueError):
                return np.full(arr.shape, np.nan)
            if np.iscomplexobj(out):
                out = np.where(np.imag(out) == 0, np.real(out), np.nan)
            return np.array(np.broadcast_to(out, arr.shape), dtype=float)

    evaluate.__doc__ = f"Evaluate {expr} on an array of times."
    return evaluate


# ------------------------------------------------------------------------------ parsing
class _Reject(Exception):
    def __init__(self, message: str, column: int | None):
        super().__init__(message)
        self.column = column


def parse_expression(text, *, name: str | None = None) -> Expression:
    """Parse a trajectory expression in the whitelisted language (see the module docstring).

    ``name`` (e.g. ``"x"``) prefixes error messages.  Raises :class:`~omnikin.ExpressionError`;
    never evaluates or executes the text.

    >>> parse_expression("0.9 + 0.7*sin(4*pi*t)").second
    -56*pi**2*sin(4*pi*t)/5
    >>> parse_expression("__import__('os')", name="x")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    omnikin.errors.ExpressionError: x: __import__ is not an allowed function (column 1); ...
    """
    prefix = f"{name}: " if name else ""
    try:
        value, source = _parse(text)
    except _Reject as exc:
        where = f" (column {exc.column})" if exc.column is not None else ""
        message = str(exc)
        if where and "; " in message:  # "foo is not an allowed function (column 1); allowed: .."
            head, tail = message.split("; ", 1)
            message = f"{head}{where}; {tail}"
        else:
            message += where
        raise ExpressionError(prefix + message) from None
    except RecursionError:  # not expected within MAX_DEPTH; a last line of defence
        raise ExpressionError(prefix + "expression is too deeply nested") from None
    return _finish(value, source, prefix)


def _finish(value, text: str, prefix: str) -> Expression:
    """Differentiate twice and check the results (shared by parsing and :meth:`from_sympy`)."""
    sp = _sympy()
    try:
        _check_tree(value, "expression")
        t = time_symbol()
        first = _clean(sp.diff(value, t))
        _check_tree(first, "first derivative")
        second = _clean(sp.diff(first, t))
        _check_tree(second, "second derivative")
    except _Reject as exc:
        raise ExpressionError(prefix + str(exc)) from None
    except RecursionError:
        raise ExpressionError(prefix + "expression is too deeply nested to differentiate") from None
    return Expression(text=text, value=value, first=first, second=second)


def _clean(expr):
    sp = _sympy()
    if expr.has(sp.DiracDelta):  # from sympy's own Abs/sign/Heaviside, if a caller used them
        expr = expr.replace(sp.DiracDelta, lambda *args: sp.S.Zero)
    return expr


def _check_tree(expr, what: str) -> None:
    sp = _sympy()
    if expr.has(sp.Derivative, sp.Subs, sp.Integral):
        raise _Reject(
            f"the {what} cannot be written in closed form "
            f"(abs or sign of an expression that may be complex?)",
            None,
        )
    if expr.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        raise _Reject(f"the {what} is undefined (division by zero or an infinite limit)", None)
    if expr.has(sp.I):
        raise _Reject(f"the {what} is not real-valued", None)


def _parse(text):
    if not isinstance(text, str):
        raise _Reject(f"expected a string, got {type(text).__name__}", None)
    if len(text) > MAX_LENGTH:
        raise _Reject(
            f"expression of {len(text)} characters; at most {MAX_LENGTH} are accepted", None
        )
    for i, ch in enumerate(text):
        if not " " <= ch <= "~":
            raise _Reject(f"character {ch!r} is not allowed (printable ASCII only)", i + 1)
    stripped = text.lstrip(" ")
    if not stripped.strip():
        raise _Reject("empty expression", None)
    offset = len(text) - len(stripped)
    try:
        with warnings.catch_warnings():  # "invalid decimal literal", "invalid escape": refuse
            warnings.simplefilter("error")
            tree = ast.parse(stripped, mode="eval")
    except Warning as exc:
        raise _Reject(f"invalid syntax: {exc}", None) from None
    except SyntaxError as exc:
        column = None if exc.offset is None else exc.offset + offset
        raise _Reject(f"invalid syntax: {exc.msg}", column) from None
    except (ValueError, MemoryError, RecursionError):
        raise _Reject("invalid syntax", None) from None
    builder = _Builder(stripped, offset)
    builder.scan(tree.body)
    value, _ = builder.build(tree.body)
    return value, text


def _group(node):
    if isinstance(node, ast.BinOp):
        if isinstance(node.op, (ast.Add, ast.Sub)):
            return "add"
        if isinstance(node.op, (ast.Mult, ast.Div)):
            return "mul"
    return None


_DECIMAL = re.compile(r"(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")

# Cost estimates (s0, s1, s2): sizes of f, f', f'' as trees, computed on the syntax tree.
_LEAF = (1, 1, 1)


def _cost_sum(terms):
    n = len(terms)
    return tuple(sum(c[i] for c in terms) + n for i in range(3))


def _cost_function(args):
    """A function g(a, b, ...): g' = Σ ∂g·a', g'' = Σ ∂²g·a'a' + ∂g·a''; each ∂ copies the args."""
    s0 = sum(a[0] for a in args)
    s1 = sum(a[1] for a in args)
    s2 = sum(a[2] for a in args)
    n = len(args)
    return (s0 + 1, 2 * n * s0 + s1 + 4 * n, 6 * n * n * s0 + 3 * n * s1 + s2 + 12 * n * n)


def _cost_product(factors):
    """A product Π a_i: f' = Σ a_i' Π_{j≠i} a_j, f'' = Σ a_i'' Π_{j≠i} a_j + Σ_{i≠k} a_i' a_k' Π."""
    n = len(factors)
    t0 = sum(f[0] for f in factors)
    t1 = sum(f[1] for f in factors)
    t2 = sum(f[2] for f in factors)
    return (t0 + n, t1 + (n - 1) * t0 + n, t2 + 2 * (n - 1) * t1 + (n - 1) ** 2 * t0 + n * n)


class _Builder:
    def __init__(self, text: str, offset: int):
        self.text = text
        self.offset = offset
        self.sp = _sympy()
        self.t = time_symbol()
        self.table = _function_table()

    # -------------------------------------------------------------------- helpers
    def col(self, node) -> int | None:
        c = getattr(node, "col_offset", None)
        return None if c is None else c + 1 + self.offset

    def segment(self, node, limit: int = 40) -> str:
        seg = ast.get_source_segment(self.text, node) or type(node).__name__
        return seg if len(seg) <= limit else seg[: limit - 3] + "..."

    def scan(self, root) -> None:
        """Size, depth and every syntactic rule, before anything is built.

        Of several violations the one furthest left is reported; at the same column a wrong name
        wins over a wrong construct, and an outer construct over an inner one.
        """
        nodes = 0
        found = []
        stack = [(root, 1)]
        while stack:
            node, depth = stack.pop()
            nodes += 1
            if nodes > MAX_NODES:
                raise _Reject(
                    f"expression has more than {MAX_NODES} parts; at most {MAX_NODES} are accepted",
                    None,
                )
            if depth > MAX_DEPTH:
                raise _Reject(
                    f"expression is nested more than {MAX_DEPTH} levels deep", self.col(node)
                )
            try:
                self.check_syntax(node)
            except _Reject as exc:
                named = isinstance(node, ast.Name) or (
                    isinstance(node, ast.Call)
                    and isinstance(node.func, ast.Name)
                    and node.func.id not in FUNCTIONS
                )
                found.append((exc.column or 0, 0 if named else 1, depth, len(found), exc))
            group = _group(node)
            for child in ast.iter_child_nodes(node):
                if (
                    isinstance(node, ast.Call)
                    and child is node.func
                    and isinstance(child, ast.Name)
                ):
                    continue  # checked with the call
                if isinstance(child, ast.keyword):
                    child = child.value
                if isinstance(child, ast.expr):
                    same = group is not None and _group(child) == group
                    stack.append((child, depth if same else depth + 1))
        if found:
            raise min(found, key=lambda v: v[:4])[4]

    def check_syntax(self, node) -> None:
        """The rules that need no evaluation: node kinds, names, operators, calls, literals."""
        if isinstance(node, ast.Constant):
            self.constant(node)
        elif isinstance(node, ast.Name):
            if node.id in NAMES:
                return
            if node.id in FUNCTIONS:
                raise _Reject(f"{node.id} is a function; call it as {node.id}(...)", self.col(node))
            raise _Reject(f"name {node.id!r} is not allowed; use t, pi or e", self.col(node))
        elif isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.USub, ast.UAdd)):
                symbol = "not" if isinstance(node.op, ast.Not) else "~"
                raise _Reject(f"operator '{symbol}' is not allowed", self.col(node))
        elif isinstance(node, ast.BinOp):
            symbol = _BAD_BINOPS.get(type(node.op))
            if symbol is not None:
                hint = " (use ** for powers)" if symbol == "^" else ""
                raise _Reject(
                    f"operator '{symbol}' is not allowed{hint}", self.operator_column(node)
                )
        elif isinstance(node, ast.Call):
            self.check_call(node)
        elif isinstance(node, ast.Attribute):
            raise _Reject(f"attribute access '.{node.attr}' is not allowed", self.col(node))
        elif isinstance(node, ast.Subscript):
            raise _Reject(f"subscript '{self.segment(node)}' is not allowed", self.col(node))
        else:
            kind = _KINDS.get(type(node), type(node).__name__)
            raise _Reject(f"{kind} is not allowed", self.col(node))

    def check_call(self, node) -> None:
        if not isinstance(node.func, ast.Name):
            raise _Reject(
                f"only named functions can be called, not '{self.segment(node.func)}'",
                self.col(node),
            )
        fname = node.func.id
        if fname not in FUNCTIONS:
            raise _Reject(
                f"{fname} is not an allowed function; allowed: {', '.join(sorted(FUNCTIONS))}",
                self.col(node),
            )
        if node.keywords:
            kw = node.keywords[0]
            label = f"'{kw.arg}='" if kw.arg else "'**'"
            raise _Reject(f"keyword argument {label} is not allowed in {fname}(...)", self.col(kw))
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                raise _Reject(f"starred argument is not allowed in {fname}(...)", self.col(arg))
        arity = FUNCTIONS[fname]
        if len(node.args) != arity:
            plural = "" if arity == 1 else "s"
            raise _Reject(
                f"{fname} takes {arity} argument{plural}, got {len(node.args)}", self.col(node)
            )

    def check_constant(self, value, node) -> None:
        """A constant sub-expression must be a finite real of bounded size."""
        sp = self.sp
        if not value.is_number:
            if value.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
                raise _Reject(
                    f"'{self.segment(node)}' is undefined (division by zero?)", self.col(node)
                )
            if value.has(sp.I):
                raise _Reject(f"'{self.segment(node)}' is not real-valued", self.col(node))
            # sympy distributes powers over products: (1000*t)**100 has the factor 10**300
            for number in value.atoms(sp.Rational):
                if max(abs(number.p).bit_length(), number.q.bit_length()) > MAX_RATIONAL_BITS:
                    raise _Reject(
                        f"'{self.segment(node)}' has a constant that needs more than "
                        f"{MAX_RATIONAL_BITS} bits",
                        self.col(node),
                    )
                if abs(number) > MAX_CONSTANT:
                    raise _Reject(
                        f"'{self.segment(node)}' has a constant factor "
                        f"{float(number):.3g}, larger than {MAX_CONSTANT:g} in "
                        f"magnitude",
                        self.col(node),
                    )
            return
        if isinstance(value, sp.Rational):
            if max(abs(value.p).bit_length(), value.q.bit_length()) > MAX_RATIONAL_BITS:
                raise _Reject(
                    f"constant '{self.segment(node)}' needs more than {MAX_RATIONAL_BITS} bits",
                    self.col(node),
                )
        if value.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
            raise _Reject(
                f"'{self.segment(node)}' is undefined (division by zero?)", self.col(node)
            )
        try:
            number = value.evalf(20, maxn=60)
            real = bool(number.is_real) and bool(number.is_finite)
            large = real and bool(abs(number) > MAX_CONSTANT)
        except (TypeError, ValueError, ArithmeticError):
            real = large = False
        if not real:
            raise _Reject(
                f"constant '{self.segment(node)}' is not a finite real number", self.col(node)
            )
        if large:
            raise _Reject(
                f"constant '{self.segment(node)}' = {str(number.evalf(3)).lower()} is larger "
                f"than {MAX_CONSTANT:g} in magnitude",
                self.col(node),
            )

    # -------------------------------------------------------------------- the translation
    def build(self, node):
        """(sympy value, cost) of a node; the cost is checked before the value is formed."""
        value, cost = self._build(node)
        self.check_constant(value, node)
        return value, cost

    def afford(self, cost, node):
        if cost[2] > MAX_DERIVATIVE_COST:
            raise _Reject(
                f"expression is too complex to differentiate: the second derivative "
                f"of '{self.segment(node)}' would have about {cost[2]} nodes "
                f"(at most {MAX_DERIVATIVE_COST})",
                self.col(node),
            )
        return cost

    def _build(self, node):
        sp = self.sp
        self.check_syntax(node)  # already passed in scan(); kept as a second lock
        if isinstance(node, ast.Constant):
            return self.constant(node), _LEAF
        if isinstance(node, ast.Name):
            return {"t": self.t, "pi": sp.pi, "e": sp.E}[node.id], _LEAF
        if isinstance(node, ast.UnaryOp):
            value, cost = self.build(node.operand)
            if isinstance(node.op, ast.USub):
                return -value, _cost_sum([cost])
            return value, cost
        if isinstance(node, ast.BinOp):
            return self.binop(node)
        return self.call(node)

    def constant(self, node):
        sp = self.sp
        v = node.value
        if isinstance(v, bool) or v is None or v is Ellipsis:
            raise _Reject(f"{v!r} is not allowed; only numbers are", self.col(node))
        if isinstance(v, str):
            raise _Reject(f"string {self.segment(node)} is not allowed", self.col(node))
        if isinstance(v, bytes):
            raise _Reject(f"bytes {self.segment(node)} are not allowed", self.col(node))
        if isinstance(v, complex):
            raise _Reject(f"complex number {self.segment(node)} is not allowed", self.col(node))
        if not _DECIMAL.fullmatch(self.segment(node, limit=MAX_LENGTH)):
            raise _Reject(
                f"number {self.segment(node)} must be written in decimal digits "
                f"(like 12, 0.5 or 1e-3)",
                self.col(node),
            )
        if isinstance(v, int):
            if abs(v) > MAX_LITERAL:
                raise _Reject(
                    f"number {self.segment(node)} is too large "
                    f"(at most {MAX_LITERAL:g} in magnitude)",
                    self.col(node),
                )
            return sp.Integer(v)
        if isinstance(v, float):
            if not math.isfinite(v) or abs(v) > MAX_LITERAL:
                raise _Reject(
                    f"number {self.segment(node)} is too large "
                    f"(at most {MAX_LITERAL:g} in magnitude)",
                    self.col(node),
                )
            return sp.Rational(repr(v))
        raise _Reject(f"constant {self.segment(node)} is not allowed", self.col(node))

    def operator_column(self, node) -> int | None:
        symbol = _BINOPS.get(type(node.op)) or _BAD_BINOPS.get(type(node.op), "")
        start = getattr(node.left, "end_col_offset", None)
        stop = getattr(node.right, "col_offset", None)
        if symbol and start is not None and stop is not None:
            i = self.text.find(symbol, start, stop)
            if i >= 0:
                return i + 1 + self.offset
        return self.col(node)

    def binop(self, node):
        sp = self.sp
        group = _group(node)
        if group is not None:
            # Flatten a chain a ± b ± c ... or a * b / c ... iteratively (no deep recursion).
            operands = []
            stack = [(node, False)]
            while stack:
                n, inverted = stack.pop()
                if _group(n) == group:
                    flip = isinstance(n.op, (ast.Sub, ast.Div))
                    stack.append((n.right, inverted ^ flip))
                    stack.append((n.left, inverted))
                else:
                    operands.append((n, inverted))
            values, costs = [], []
            for n, inverted in operands:
                value, cost = self.build(n)
                if inverted and group == "mul":
                    if value.is_zero:
                        raise _Reject(f"division by zero ('{self.segment(n)}')", self.col(n))
                    cost = _cost_function([cost])
                values.append((value, inverted))
                costs.append(cost)
            if group == "add":
                self.afford(_cost_sum(costs), node)
                return sp.Add(*(-v if inv else v for v, inv in values)), _cost_sum(costs)
            self.afford(_cost_product(costs), node)
            return sp.Mul(*(1 / v if inv else v for v, inv in values)), _cost_product(costs)
        # a ** b
        base, cbase = self.build(node.left)
        exponent, cexp = self.build(node.right)
        if exponent.is_number:
            if abs(exponent.evalf(20)) > MAX_EXPONENT:
                raise _Reject(
                    f"exponent '{self.segment(node.right)}' is too large: a constant "
                    f"exponent must be at most {MAX_EXPONENT} in magnitude",
                    self.col(node.right),
                )
            if base.is_zero and exponent.is_extended_negative:
                raise _Reject(f"division by zero ('{self.segment(node)}')", self.col(node))
            if base.is_number and not exponent.is_integer:
                # A constant to a fractional power: sympy would factor the exact rationals
                # (0.2862**-0.2969 builds integers of thousands of digits).  Its derivative is
                # zero either way, so a 30-digit value loses nothing that matters.
                value = sp.Pow(base, exponent, evaluate=False).evalf(30)
                if not (value.is_real and value.is_finite):
                    raise _Reject(
                        f"'{self.segment(node)}' is not a finite real number", self.col(node)
                    )
                return value, _LEAF
            cost = _cost_function([cbase])
        else:  # b**x = exp(x log b)
            cost = _cost_function([_cost_product([cexp, _cost_function([cbase])])])
        self.afford(cost, node)
        return sp.Pow(base, exponent), cost

    def call(self, node):
        self.check_call(node)
        fname = node.func.id
        built = [self.build(arg) for arg in node.args]
        costs = [b[1] for b in built]
        if fname in ("min", "max"):  # (a + b ∓ |a − b|) / 2: each argument appears twice
            both = _cost_sum(costs)
            cost = _cost_product([_cost_sum([both, _cost_function([both])]), _LEAF])
        else:
            cost = _cost_function(costs)
        self.afford(cost, node)
        return self.table[fname](*(b[0] for b in built)), cost


# ------------------------------------------------------------- the interval bounds, re-exported
_BOUND_NAMES = frozenset(
    {
        "unbounded_between",
        "check_target_between_samples",
        "BOUND_START_INTERVALS",
        "BOUND_BISECTIONS",
        "BOUND_MAX_INTERVALS",
    }
)


def __getattr__(name: str):
    # PEP 562: expression_bounds imports this module, so its names are fetched on first use
    if name in _BOUND_NAMES:
        from . import expression_bounds

        return getattr(expression_bounds, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
