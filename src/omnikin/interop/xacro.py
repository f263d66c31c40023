"""omnikin's own xacro expander: the macro subset robot descriptions use, as data, never as code.

A xacro file is expanded here, not by the ``xacro`` package: ``${...}`` is parsed with
:func:`ast.parse` and walked over a whitelist of node types (nothing is ever passed to ``eval``),
no file is read except ``<xacro:include>`` of a file inside the top file's folder when the caller
trusts the file (``trust=True``, ``--trust-xacro``), and the environment is never read.

What is supported
-----------------
* ``<xacro:property name= value= [default=] [scope="parent"|"global"]/>`` and block properties
  (``<xacro:property name=...>`` with children) inserted by ``<xacro:insert_block name=/>``;
* ``<xacro:arg name= default=/>`` and ``$(arg name)``, the values given by the caller
  (``args={"name": "value"}``, ``--xacro-arg name=value``) taking precedence over defaults;
* ``<xacro:macro name= params=>`` with parameters ``p``, ``p:=default``, ``p:=^``, ``p:=^|default``,
  ``*block`` and ``**block``, called as ``<xacro:NAME .../>`` or ``<xacro:call macro=.../>``;
  properties and macros are scoped as in xacro (a call sees its caller's names);
* ``<xacro:if value=>`` / ``<xacro:unless value=>``;
* ``<xacro:include filename=/>`` of a file inside the top file's folder (the resolved path,
  so a symbolic link cannot lead out), only with ``trust=True``;
* ``$(find pkg)`` is never resolved: it becomes the text ``package://pkg`` (what URDF uses for a
  package's files), so a plugin's parameter file may name it; an include through it is refused;
* ``$${`` and ``$$(`` for a literal ``${`` / ``$(``.

The expression language of ``${...}``: numbers, strings, ``True``/``False``, property names,
``pi`` and ``e``; ``+ - * / // % **``, unary ``-``/``+``/``not``, comparisons, ``and``/``or``,
``a if c else b``, parentheses; the functions of :data:`FUNCTIONS` (also as ``math.NAME``).

Refused, with a :class:`~omnikin.ConfigError` naming the file and the construct:
``$(eval ...)``, ``$(env ...)``, ``$(optenv ...)`` and every other ``$(...)`` but ``arg`` and
``find``; ``load_yaml`` / ``xacro.load_yaml`` (always, trusted or not); ``python``, every other
attribute access, subscript, name not defined and call of a function not whitelisted;
``<xacro:element>``, ``<xacro:attribute>``, an include's ``ns``, glob patterns in includes.
Expression text is never echoed in a message (the element and attribute are named).

Bounds, checked while expanding (not after): see the module constants
:data:`MAX_EXPRESSION_CHARS`, :data:`MAX_MAGNITUDE` (a power is refused from the logarithm of its
result before it is computed, so ``9**9**9`` costs nothing), :data:`MAX_STRING_CHARS`,
:data:`MAX_MACRO_DEPTH`, :data:`MAX_NESTING`, :data:`MAX_CALLS`, :data:`MAX_EXPANDED_ELEMENTS`,
:data:`MAX_STEPS`, :data:`MAX_INCLUDES`, and the output size ``max_chars``.

>>> text = '''<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
...   <xacro:property name="r" value="0.05"/>
...   <xacro:macro name="wheel" params="i x:=0.2">
...     <link name="w${i}"><collision><geometry><cylinder radius="${r}" length="${r/2}"/>
...     </geometry></collision></link>
...   </xacro:macro>
...   <xacro:wheel i="1"/>
... </robot>'''
>>> from omnikin.interop.safe_xml import parse_xml
>>> out = expand_xacro(parse_xml(text, "<x>"), "<x>")
>>> out.find("link").get("name"), out.find(".//cylinder").attrib
('w1', {'radius': '0.05', 'length': '0.025'})
"""

from __future__ import annotations

import ast
import functools
import math
import os
import re
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, overload

from ..errors import ConfigError
from ..files import read_regular
from .safe_xml import parse_xml

__all__ = [
    "FUNCTIONS",
    "MAX_CALLS",
    "MAX_EXPANDED_ELEMENTS",
    "MAX_EXPRESSION_CHARS",
    "MAX_INCLUDES",
    "MAX_MACRO_DEPTH",
    "MAX_MAGNITUDE",
    "MAX_NESTING",
    "MAX_STEPS",
    "MAX_STRING_CHARS",
    "XACRO_NS",
    "expand_xacro",
    "is_xacro_path",
]

XACRO_NS = "http://www.ros.org/wiki/xacro"

#: Longest ``${...}`` expression accepted [characters].
MAX_EXPRESSION_CHARS = 1000
#: Largest magnitude of a number an expression may produce (or a power would produce).
MAX_MAGNITUDE = 1e30
#: Longest string a substitution or a string expression may produce [characters].
MAX_STRING_CHARS = 10_000
#: Deepest nesting of macro calls.
MAX_MACRO_DEPTH = 32
#: Deepest nesting of elements, macro calls, conditionals and includes being expanded together.
MAX_NESTING = 150
#: Most macro calls and block insertions in one expansion (a bomb multiplies these first).
MAX_CALLS = 5_000
#: Most elements the expansion may create (counted as they are created).
MAX_EXPANDED_ELEMENTS = 20_000
#: Most units of work: elements visited, expression nodes evaluated, substitutions made.
MAX_STEPS = 200_000
#: Most ``<xacro:include>`` files read in one expansion.
MAX_INCLUDES = 100
#: Deepest nesting of an expression's syntax tree.
MAX_EXPRESSION_DEPTH = 50

#: The functions ``${...}`` may call (also as ``math.NAME``), and the constants it knows.
FUNCTIONS = {
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "asin": math.asin,
    "acos": math.acos,
    "atan": math.atan,
    "atan2": math.atan2,
    "sinh": math.sinh,
    "cosh": math.cosh,
    "tanh": math.tanh,
    "sqrt": math.sqrt,
    "exp": math.exp,
    "log": math.log,
    "log10": math.log10,
    "hypot": math.hypot,
    "radians": math.radians,
    "degrees": math.degrees,
    "abs": abs,
    "fabs": math.fabs,
    "floor": math.floor,
    "ceil": math.ceil,
    "round": round,
    "min": min,
    "max": max,
    "int": int,
    "float": float,
}
CONSTANTS = {"pi": math.pi, "e": math.e, "True": True, "False": False}

#: Names that xacro's Python evaluation offers and omnikin refuses, with why.
_FORBIDDEN = {
    "python": "the 'python' namespace (Python builtins) is not available",
    "xacro": "the 'xacro' namespace (load_yaml, arg, ...) is not available",
    "load_yaml": "load_yaml is not supported: an expression never reads a file",
    "math": "'math' only as math.<function>",
}
_LEXER = re.compile(r"\$\$+[{(]|\$\{[^}]*\}|\$\([^)]*\)|[^$]+|\$")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_EXTENSIONS_REFUSED = {
    "eval": "$(eval ...) is Python code and is never run",
    "env": "$(env ...) would read the environment",
    "optenv": "$(optenv ...) would read the environment",
    "anon": "$(anon ...) is not supported",
    "dirname": "$(dirname) is not supported",
    "cwd": "$(cwd) is not supported",
}
_BINOPS = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.FloorDiv: lambda a, b: a // b,
    ast.Mod: lambda a, b: a % b,
}
_COMPARE = {
    ast.Eq: lambda a, b: a == b,
    ast.NotEq: lambda a, b: a != b,
    ast.Lt: lambda a, b: a < b,
    ast.LtE: lambda a, b: a <= b,
    ast.Gt: lambda a, b: a > b,
    ast.GtE: lambda a, b: a >= b,
}


def is_xacro_path(path) -> bool:
    """Whether a file's name says it is xacro (``.xacro``, ``.urdf.xacro``)."""
    return Path(path).name.lower().endswith(".xacro")


class _Fail(Exception):
    """An expression refused (or in error: ``refused=False``); the expander adds the file and
    the place."""

    def __init__(self, message: str, refused: bool = True) -> None:
        super().__init__(message)
        self.refused = refused


# A value in an expression: a number, a truth value or text.
_Value = bool | int | float | str
# Where a message points: a tag, or a tag and a detail (an attribute, "text", "text after").
_Where = str | tuple[str, str]


@dataclass
class _Macro:
    name: str
    params: list  # (name, kind: "" | "*" | "**", default or None, inherit: bool)
    body: ET.Element
    folder: Path | None


@dataclass
class _Scope:
    parent: _Scope | None = None
    props: dict[str, _Value] = field(default_factory=dict)
    # block properties / params: list of elements
    blocks: dict[str, list[ET.Element]] = field(default_factory=dict)
    macros: dict[str, _Macro] = field(default_factory=dict)

    def lookup(self, table: str, name: str) -> tuple[bool, Any]:
        """(found, value) of ``name`` in ``table`` ("props", "blocks" or "macros") of this
        scope or the nearest enclosing one; the value's type is the table's."""
        scope = self
        while scope is not None:
            values = getattr(scope, table)
            if name in values:
                return True, values[name]
            scope = scope.parent
        return False, None

    def top(self) -> _Scope:
        scope = self
        while scope.parent is not None:
            scope = scope.parent
        return scope


_PREFIX = "{" + XACRO_NS + "}"


def _local(tag) -> str | None:
    """The local name of a tag in the xacro namespace, else None."""
    return tag[len(_PREFIX) :] if tag.startswith(_PREFIX) else None


def _place(where) -> str:
    """How a message names the place: ``<origin xyz>``, ``<xacro:macro>``, ``<link> text``."""
    if isinstance(where, tuple):
        tag, detail = where
        name = _place(tag)
        if detail == "text":
            return f"{name} text"
        if detail == "text after":
            return f"text after {name}"
        return f"{name[:-1]} {_short(detail)}>"
    if isinstance(where, str) and where.startswith("{"):
        local = _local(where)
        return f"<xacro:{local}>" if local is not None else f"<{_short(where)}>"
    if isinstance(where, str) and not where.startswith("<"):
        return f"<{where}>"
    return str(where)


def _text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _literal(value):
    """A property's text as xacro reads it in an expression: a number if it is one."""
    if not isinstance(value, str):
        return value
    text = value.strip()
    if _NUMBER.fullmatch(text):
        number = float(text) if any(c in text for c in ".eE") else int(text)
        if abs(number) > MAX_MAGNITUDE or not math.isfinite(number):
            raise _Fail(f"a number larger than {MAX_MAGNITUDE:g} in magnitude")
        return number
    if text in ("true", "True"):
        return True
    if text in ("false", "False"):
        return False
    return value


class _Expander:
    def __init__(
        self, source: str, path: Path | None, trust: bool, args: dict, max_chars: int
    ) -> None:
        self.source = source
        self.top_folder = None if path is None else path.resolve().parent
        self.trust = trust
        self.args = dict(args)
        self.max_chars = max_chars
        self.elements = 0
        self.chars = 0
        self.steps = 0
        self.includes = 0
        self.calls = 0
        self.include_bytes = 0
        self.nesting = 0
        self.macro_depth = 0
        self.files: list[Path] = [] if path is None else [path.resolve()]
        self.where: _Where = "<robot>"

    # ------------------------------------------------------------------------- bounds
    def fail(self, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: xacro: {_place(self.where)}: {message}")

    def step(self, n: int = 1) -> None:
        self.steps += n
        if self.steps > MAX_STEPS:
            raise self.fail(
                f"the expansion takes more than {MAX_STEPS} steps (the limit of "
                f"work for one xacro file)"
            )

    def count(self, el: ET.Element) -> None:
        self.elements += 1
        if self.elements > MAX_EXPANDED_ELEMENTS:
            raise self.fail(
                f"the expansion makes more than {MAX_EXPANDED_ELEMENTS} elements "
                f"(the limit for one xacro file)"
            )
        attrib = el.attrib
        self.add_chars(
            len(el.tag) + 4 * len(attrib) + sum(map(len, attrib)) + sum(map(len, attrib.values()))
        )

    def add_chars(self, n: int) -> None:
        self.chars += n
        if self.chars > self.max_chars:
            raise self.fail(
                f"the expansion is larger than {self.max_chars} characters (the "
                f"limit for one xacro file)"
            )

    def count_call(self) -> None:
        self.calls += 1
        if self.calls > MAX_CALLS:
            raise self.fail(
                f"the expansion makes more than {MAX_CALLS} macro calls and block "
                f"insertions (the limit for one xacro file)"
            )

    def too_deep(self):
        if self.nesting > MAX_NESTING:
            raise self.fail(f"elements, macro calls and includes nest more than {MAX_NESTING} deep")

    # ------------------------------------------------------------------- substitution
    @overload
    def value(self, text: str, scope: _Scope, what: _Where) -> _Value: ...
    @overload
    def value(self, text: None, scope: _Scope, what: _Where) -> None: ...
    def value(self, text: str | None, scope: _Scope, what: _Where) -> _Value | None:
        """The value of an attribute or text: one ``${...}`` keeps its type, else a string."""
        if text is None:
            return None
        if "$" not in text:
            return text
        before = self.where
        self.where = what
        try:
            parts: list[_Value] = []
            made = 0  # characters substituted (the file's own text is bounded)
            for m in _LEXER.finditer(text):
                token = m.group()
                self.step()
                if token.startswith("$$"):
                    parts.append(token[1:])
                    continue
                if token.startswith("${"):
                    part = self.expression(token[2:-1], scope)
                elif token.startswith("$("):
                    part = self.extension(token[2:-1])
                elif token == "$" and text[m.end() : m.end() + 1] in ("{", "("):
                    raise self.fail("a ${ or $( without its closing bracket")
                else:
                    parts.append(token)
                    continue
                parts.append(part)
                made += len(part) if isinstance(part, str) else 0
                if made > MAX_STRING_CHARS:
                    raise self.fail(f"a substitution longer than {MAX_STRING_CHARS} characters")
            if len(parts) == 1:
                return parts[0]
            return "".join(_text(p) for p in parts)
        finally:
            self.where = before

    @overload
    def string(self, text: str, scope: _Scope, what: _Where) -> str: ...
    @overload
    def string(self, text: None, scope: _Scope, what: _Where) -> None: ...
    def string(self, text: str | None, scope: _Scope, what: _Where) -> str | None:
        v = self.value(text, scope, what)
        return None if v is None else _text(v)

    def extension(self, body: str) -> str:
        words = body.split()
        if not words:
            raise self.fail("an empty $()")
        kind = words[0]
        if kind == "arg":
            if len(words) != 2:
                raise self.fail("$(arg NAME) takes one name")
            if words[1] not in self.args:
                raise self.fail(
                    "$(arg ...) of an argument that has no value (no default in "
                    "<xacro:arg> and none given with --xacro-arg NAME=VALUE)"
                )
            return self.args[words[1]]
        if kind == "find":
            if len(words) != 2:
                raise self.fail("$(find PACKAGE) takes one name")
            return f"package://{words[1]}"
        why = _EXTENSIONS_REFUSED.get(
            kind, "this $(...) is not supported (only $(arg NAME) and $(find PACKAGE))"
        )
        raise self.fail(
            f"refused: {why}; a xacro file is data and never runs code or reads the environment"
        )

    # --------------------------------------------------------------------- expressions
    def expression(self, text: str, scope: _Scope) -> _Value:
        if len(text) > MAX_EXPRESSION_CHARS:
            raise self.fail(
                f"an expression of {len(text)} characters (at most {MAX_EXPRESSION_CHARS})"
            )
        try:
            body = _parse(text.strip())
        except (SyntaxError, ValueError, RecursionError, MemoryError):
            raise self.fail("an expression that is not valid syntax") from None
        try:
            if isinstance(body, str):
                raise _Fail(body)
            value = self.node(body, scope, 0)
        except _Fail as exc:
            raise self.fail(f"refused: {exc}" if exc.refused else str(exc)) from None
        except ConfigError:
            raise
        except (ZeroDivisionError, OverflowError, ValueError, TypeError) as exc:
            kind = {
                ZeroDivisionError: "a division by zero",
                OverflowError: "an overflow",
            }.get(
                type(exc),
                "an operation on values of the wrong kind or range "
                "(e.g. sqrt of a negative number, text times a number)",
            )
            raise self.fail(f"{kind} in an expression") from None
        return value

    def number(self, v: object) -> _Value:
        if isinstance(v, bool):
            return v
        if isinstance(v, complex):
            raise _Fail("a complex number")
        if isinstance(v, (int, float)):
            if isinstance(v, float) and not math.isfinite(v):
                raise _Fail("a result that is not a finite number")
            if abs(v) > MAX_MAGNITUDE:
                raise _Fail(f"a number larger than {MAX_MAGNITUDE:g} in magnitude")
            return v
        if isinstance(v, str):
            if len(v) > MAX_STRING_CHARS:
                raise _Fail(f"a string longer than {MAX_STRING_CHARS} characters")
            return v
        raise _Fail("a value that is neither a number nor text")  # pragma: no cover

    def node(self, node: ast.AST, scope: _Scope, depth: int) -> _Value:
        self.step()
        if depth > MAX_EXPRESSION_DEPTH:
            raise _Fail(f"an expression nested more than {MAX_EXPRESSION_DEPTH} deep")
        d = depth + 1
        if isinstance(node, ast.Constant):
            if isinstance(node.value, (bool, int, float, str)):
                return self.number(node.value)
            raise _Fail(f"a constant of type {type(node.value).__name__}")
        if isinstance(node, ast.Name):
            return self.name(node.id, scope)
        if isinstance(node, ast.UnaryOp):
            v = self.node(node.operand, scope, d)
            if isinstance(node.op, ast.Not):
                return not v
            if isinstance(v, str):
                raise _Fail("a sign in front of text")
            if isinstance(node.op, ast.USub):
                return self.number(-v)
            if isinstance(node.op, ast.UAdd):
                return self.number(+v)
            raise _Fail("the operator ~")
        if isinstance(node, ast.BinOp):
            a = self.node(node.left, scope, d)
            b = self.node(node.right, scope, d)
            if isinstance(node.op, ast.Pow):
                return self.power(a, b)
            op = _BINOPS.get(type(node.op))
            if op is None:
                raise _Fail(f"the operator {type(node.op).__name__}")
            if isinstance(a, str) or isinstance(b, str):
                if not (isinstance(node.op, ast.Add) and isinstance(a, str) and isinstance(b, str)):
                    raise _Fail("text in arithmetic (only text + text joins)")
                if len(a) + len(b) > MAX_STRING_CHARS:
                    raise _Fail(f"a string longer than {MAX_STRING_CHARS} characters")
            return self.number(op(a, b))
        if isinstance(node, ast.BoolOp):
            value: _Value = False  # always replaced: a BoolOp has two operands or more
            for operand in node.values:
                value = self.node(operand, scope, d)
                if isinstance(node.op, ast.And) and not value:
                    return value
                if isinstance(node.op, ast.Or) and value:
                    return value
            return value
        if isinstance(node, ast.Compare):
            left = self.node(node.left, scope, d)
            for op, right_node in zip(node.ops, node.comparators):
                right = self.node(right_node, scope, d)
                fn = _COMPARE.get(type(op))
                if fn is None:
                    raise _Fail(f"the comparison {type(op).__name__}")
                if not fn(left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.IfExp):
            test = self.node(node.test, scope, d)
            return self.node(node.body if test else node.orelse, scope, d)
        if isinstance(node, ast.Call):
            return self.call(node, scope, d)
        if isinstance(node, ast.Attribute):
            if (
                isinstance(node.value, ast.Name)
                and node.value.id == "math"
                and node.attr in ("pi", "e")
            ):
                return CONSTANTS[node.attr]
            raise _Fail(self.attribute_refusal(node))
        if isinstance(node, ast.Subscript):
            raise _Fail("subscripts ([...]) are not accepted")
        raise _Fail(f"the construct {type(node).__name__} is not accepted")

    @staticmethod
    def attribute_refusal(node: ast.Attribute) -> str:
        base = node.value
        while isinstance(base, (ast.Attribute, ast.Call, ast.Subscript)):
            base = base.value if not isinstance(base, ast.Call) else base.func
        if node.attr == "load_yaml" or (isinstance(base, ast.Name) and base.id == "xacro"):
            return _FORBIDDEN["load_yaml"] if node.attr == "load_yaml" else _FORBIDDEN["xacro"]
        if isinstance(base, ast.Name) and base.id == "python":
            return _FORBIDDEN["python"]
        return "attribute access ('.') is not accepted (only math.<function> and math.pi)"

    def power(self, a: _Value, b: _Value) -> _Value:
        if isinstance(a, str) or isinstance(b, str):
            raise _Fail("text in arithmetic (only text + text joins)")
        a, b = float(a) if isinstance(a, bool) else a, float(b) if isinstance(b, bool) else b
        if a != 0 and abs(a) != 1:
            size = b * math.log10(abs(a))  # log10 |a ** b|, before computing a ** b
            if size > math.log10(MAX_MAGNITUDE):
                raise _Fail(
                    f"a power larger than {MAX_MAGNITUDE:g} in magnitude (refused "
                    f"before it was computed)"
                )
        elif a == 0 and b < 0:
            raise ZeroDivisionError
        return self.number(a**b)

    def name(self, name: str, scope: _Scope) -> _Value:
        found, value = scope.lookup("props", name)
        if found:
            return self.number(_literal(value))
        if name in CONSTANTS:
            return CONSTANTS[name]
        if name in _FORBIDDEN:
            raise _Fail(_FORBIDDEN[name])
        if name in FUNCTIONS:
            raise _Fail("a function used without calling it")
        raise _Fail(
            "a name that is no property defined before it, nor pi, e, True or False", refused=False
        )

    def call(self, node: ast.Call, scope: _Scope, depth: int) -> _Value:
        func = node.func
        if (
            isinstance(func, ast.Attribute)
            and isinstance(func.value, ast.Name)
            and func.value.id == "math"
            and func.attr in FUNCTIONS
        ):
            fname = func.attr
        elif isinstance(func, ast.Name) and func.id in FUNCTIONS:
            fname = func.id
        elif isinstance(func, ast.Name) and func.id in _FORBIDDEN:
            raise _Fail(_FORBIDDEN[func.id])
        elif isinstance(func, ast.Attribute):
            raise _Fail(self.attribute_refusal(func))
        else:
            raise _Fail(
                f"a call of a function that is not whitelisted (the functions: "
                f"{', '.join(FUNCTIONS)})"
            )
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise _Fail("keyword or starred arguments")
        args = [self.node(a, scope, depth) for a in node.args]
        if fname in ("int", "float"):
            if len(args) != 1:
                raise _Fail(f"{fname}() takes one argument")
            if isinstance(args[0], str):
                args[0] = _literal(args[0])
                if isinstance(args[0], str):
                    raise _Fail(f"{fname}() of text that is not a number")
        elif any(isinstance(a, str) for a in args):
            raise _Fail(f"{fname}() of text")
        if not args:
            raise _Fail(f"{fname}() without arguments")
        return self.number(FUNCTIONS[fname](*args))

    # ------------------------------------------------------------------------ elements
    def expand(self, root: ET.Element) -> ET.Element:
        out = ET.Element(root.tag)
        scope = _Scope()
        self.attributes(root, out, scope)
        self.count(out)
        out.text = self.string(root.text, scope, (root.tag, "text"))
        self.children(root, out, scope, self.top_folder, text=False)
        return out

    def attributes(self, el: ET.Element, out: ET.Element, scope: _Scope) -> None:
        for k, v in el.attrib.items():
            if "$" in v:
                v = self.string(v, scope, (el.tag, k))
            if not k.startswith(_PREFIX):
                out.set(k, v)

    def children(
        self, el: ET.Element, out: ET.Element, scope: _Scope, folder: Path | None, text: bool = True
    ) -> None:
        """The content of a directive (``if``, a macro's body, an included file) into ``out``:
        its text, then its elements."""
        if text and el.text and el.text.strip():
            self.append_text(out, self.string(el.text, scope, (el.tag, "text")))
        for child in el:
            self.element(child, out, scope, folder)

    def element(self, el: ET.Element, out: ET.Element, scope: _Scope, folder: Path | None) -> None:
        tag = el.tag
        if not isinstance(tag, str):  # comments and processing instructions
            return
        self.steps += 1
        if self.steps > MAX_STEPS:
            self.step(0)
        self.nesting += 1
        if self.nesting > MAX_NESTING:
            self.too_deep()
        before = self.where
        self.where = tag
        try:
            if tag.startswith(_PREFIX):
                self.directive(tag[len(_PREFIX) :], el, out, scope, folder)
                if el.tail and el.tail.strip():  # text after a directive stays
                    self.append_text(out, self.string(el.tail, scope, (tag, "text after")))
                return
            new = ET.SubElement(out, tag)
            self.attributes(el, new, scope)
            self.count(new)
            text, tail = el.text, el.tail
            if text:
                new.text = text = self.string(text, scope, (tag, "text"))
                self.add_chars(len(text))
            if tail:
                new.tail = tail = self.string(tail, scope, (tag, "text after"))
                self.add_chars(len(tail))
            for child in el:
                self.element(child, new, scope, folder)
        finally:
            self.where = before
            self.nesting -= 1

    def append_text(self, out: ET.Element, text: str) -> None:
        self.add_chars(len(text))
        if len(out):
            out[-1].tail = (out[-1].tail or "") + text
        else:
            out.text = (out.text or "") + text

    def directive(
        self, kind: str, el: ET.Element, out: ET.Element, scope: _Scope, folder: Path | None
    ) -> None:
        where = f"<xacro:{kind}>"
        if kind == "property":
            self.property(el, scope)
        elif kind == "arg":
            name = self.required(el, "name", where)
            if name not in self.args and el.get("default") is not None:
                self.args[name] = self.string(el.get("default"), scope, f"{where} default")
        elif kind == "macro":
            self.define_macro(el, scope, folder)
        elif kind in ("if", "unless"):
            if self.condition(el, scope, where) == (kind == "if"):
                self.children(el, out, scope, folder)
        elif kind == "insert_block":
            name = self.string(self.required(el, "name", where), scope, f"{where} name")
            found, block = scope.lookup("blocks", name)
            if not found:
                raise self.fail("<xacro:insert_block> of a block that is not defined")
            self.count_call()
            for item in block:
                self.element(item, out, scope, folder)
        elif kind == "include":
            self.include(el, out, scope, folder)
        elif kind == "call":
            name = self.string(self.required(el, "macro", where), scope, f"{where} macro")
            self.call_macro(name, el, out, scope, folder, skip=("macro",))
        elif kind in ("element", "attribute"):
            raise self.fail(f"<xacro:{kind}> is not supported by omnikin's xacro expander")
        else:
            self.call_macro(kind, el, out, scope, folder)

    def required(self, el: ET.Element, attr: str, where: str) -> str:
        value = el.get(attr)
        if value is None:
            raise self.fail(f"{where} without {attr}=")
        return value

    def condition(self, el: ET.Element, scope: _Scope, where: str) -> bool:
        value = self.value(self.required(el, "value", where), scope, f"{where} value")
        if isinstance(value, str):
            try:
                value = _literal(value)
            except _Fail as exc:
                raise self.fail(f"{where} value: {exc}") from None
        if isinstance(value, str):
            raise self.fail(f"{where} value is neither true/false nor a number")
        return bool(value)

    def property(self, el: ET.Element, scope: _Scope) -> None:
        where = "<xacro:property>"
        name = self.required(el, "name", where)
        if not name.isidentifier():
            raise self.fail("a property name that is not an identifier")
        target = scope
        where_to = el.get("scope")
        if where_to == "parent":
            target = scope.parent or scope
        elif where_to == "global":
            target = scope.top()
        elif where_to is not None:
            raise self.fail("scope= must be parent or global")
        value, default = el.get("value"), el.get("default")
        if value is not None:
            target.props[name] = self.value(value, scope, f"{where} value")
        elif default is not None:
            found, _ = scope.lookup("props", name)
            if not found:
                target.props[name] = self.value(default, scope, f"{where} default")
        else:
            target.blocks[name] = [c for c in el if isinstance(c.tag, str)]

    def define_macro(self, el: ET.Element, scope: _Scope, folder: Path | None) -> None:
        name = self.required(el, "name", "<xacro:macro>")
        name = name.removeprefix("xacro:")
        params = []
        for word in (el.get("params") or "").split():
            kind = "**" if word.startswith("**") else "*" if word.startswith("*") else ""
            word = word[len(kind) :]
            pname, has_default, default = word.partition(":=")
            if not pname.isidentifier():
                raise self.fail("a macro parameter that is not an identifier")
            inherit = False
            if has_default and default.startswith("^"):
                inherit, default = True, default[2:] if default.startswith("^|") else None
                has_default = default is not None
            params.append((pname, kind, default if has_default else None, inherit))
        scope.macros[name] = _Macro(name, params, el, folder)

    def call_macro(
        self,
        name: str,
        el: ET.Element,
        out: ET.Element,
        scope: _Scope,
        folder: Path | None,
        skip=(),
    ) -> None:
        found, macro = scope.lookup("macros", name)
        if not found:
            raise self.fail(
                "a xacro element that is no macro defined before it, nor one "
                "omnikin supports (property, arg, macro, if, unless, insert_block, "
                "include, call)"
            )
        self.step()
        self.count_call()
        self.macro_depth += 1
        try:
            if self.macro_depth > MAX_MACRO_DEPTH:
                raise self.fail(f"macro calls nest more than {MAX_MACRO_DEPTH} deep")
            inner = _Scope(parent=scope)
            given = {k: v for k, v in el.attrib.items() if k not in skip}
            blocks = [c for c in el if isinstance(c.tag, str)]
            names = {p[0] for p in macro.params}
            if set(given) - names:
                raise self.fail("a macro call with a parameter the macro does not declare")
            for pname, kind, default, inherit in macro.params:
                if kind == "*":
                    if not blocks:
                        raise self.fail("a macro call without the block its *parameter needs")
                    inner.blocks[pname] = [blocks.pop(0)]
                elif kind == "**":
                    if not blocks:
                        raise self.fail("a macro call without the block its **parameter needs")
                    inner.blocks[pname] = [c for c in blocks.pop(0) if isinstance(c.tag, str)]
                elif pname in given:
                    inner.props[pname] = self.value(
                        given[pname], scope, f"<xacro:{name}> parameter"
                    )
                else:
                    ok = False
                    if inherit:
                        ok, value = scope.lookup("props", pname)
                        if ok:
                            inner.props[pname] = value
                    if not ok and default is not None:
                        inner.props[pname] = self.value(default, scope, "<xacro:macro> default")
                        ok = True
                    if not ok:
                        raise self.fail(
                            "a macro call without a value for a parameter that has no default"
                        )
            self.children(macro.body, out, inner, macro.folder)
        finally:
            self.macro_depth -= 1

    def include(self, el: ET.Element, out: ET.Element, scope: _Scope, folder: Path | None) -> None:
        where = "<xacro:include>"
        name = self.string(self.required(el, "filename", where), scope, f"{where} filename")
        if el.get("ns") is not None:
            raise self.fail("<xacro:include ns=...> is not supported")
        if name.startswith("package://"):
            raise self.fail(
                "refused: an include through $(find ...): omnikin never resolves "
                "ROS packages; copy the file next to the top file"
            )
        if not self.trust:
            raise self.fail(
                "refused: <xacro:include> reads another file; only with "
                "--trust-xacro (trust=True), and only inside the top file's folder"
            )
        if folder is None or self.top_folder is None:
            raise self.fail("refused: <xacro:include> in xacro text that is not a file")
        if any(c in name for c in "*?["):
            raise self.fail("glob patterns in <xacro:include> are not supported")
        target = (folder / name).resolve()
        if not target.is_relative_to(self.top_folder):
            raise self.fail(
                "refused: <xacro:include> of a file outside the top file's folder "
                "(the resolved path, symbolic links followed)"
            )
        if target in self.files:
            raise self.fail("a file includes itself")
        self.includes += 1
        if self.includes > MAX_INCLUDES:
            raise self.fail(f"more than {MAX_INCLUDES} included files")
        raw = read_regular(target, self.max_chars, "included xacro file")
        self.include_bytes += len(raw)
        if self.include_bytes > self.max_chars:
            raise self.fail(f"the included files hold more than {self.max_chars} bytes")
        shown = os.path.relpath(target, self.top_folder)
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise self.fail(f"the included file {shown} is not UTF-8 text") from None
        root = parse_xml(text, f"{self.source}: included file {shown}")
        if root.tag != "robot":
            raise self.fail(f"the included file {shown} has no <robot> root")
        self.files.append(target)
        try:
            self.children(root, out, scope, target.parent)
        finally:
            self.files.pop()


@functools.lru_cache(maxsize=1024)
def _parse(text: str):
    """The syntax tree of an expression, or why it is refused (macros repeat the same
    expressions: each is parsed once).  The trees are only read, never changed."""
    with warnings.catch_warnings():  # "invalid decimal literal" for 1if: an error here
        warnings.simplefilter("ignore", SyntaxWarning)
        tree = ast.parse(text, mode="eval")
    try:
        _refuse_escapes(tree)
    except _Fail as exc:
        return str(exc)
    return tree.body


def _refuse_escapes(tree: ast.AST) -> None:
    """The constructs xacro's own evaluation offers for reaching files or Python, named first
    (before anything is evaluated) so the message says what was refused."""
    nodes = list(ast.walk(tree))
    for node in nodes:
        if isinstance(node, ast.Attribute) and node.attr == "load_yaml":
            raise _Fail(_FORBIDDEN["load_yaml"])
        if isinstance(node, ast.Name) and node.id in ("python", "xacro", "load_yaml"):
            raise _Fail(_FORBIDDEN[node.id])
    for node in nodes:
        if isinstance(node, ast.Attribute) and node.attr.startswith("_"):
            raise _Fail("attribute access ('.') is not accepted (only math.<function> and math.pi)")
        if isinstance(node, ast.Name) and node.id.startswith("__"):
            raise _Fail("names starting with __ are not accepted")


def _short(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def expand_xacro(
    root: ET.Element,
    source: str,
    path=None,
    *,
    trust: bool = False,
    args=None,
    max_chars: int = 5_000_000,
) -> ET.Element:
    """Expand a parsed xacro document into plain URDF (a new element tree).

    Parameters
    ----------
    root : xml.etree.ElementTree.Element
        The parsed document (:func:`omnikin.interop.safe_xml.parse_xml`).
    source : str
        How messages name the file.
    path : path-like, optional
        The file; includes are resolved from its folder and must stay inside it.
    trust : bool
        Allow ``<xacro:include>`` of files inside the top file's folder (default: refused).
    args : mapping of str to str, optional
        Values of ``<xacro:arg>`` arguments (over their defaults).
    max_chars : int
        Limit of the expansion's size [characters], checked while it is made.

    Returns
    -------
    xml.etree.ElementTree.Element

    Raises
    ------
    ConfigError
        A construct that is refused or not supported, or a bound reached; the message names
        the file, the element and attribute, and the construct or the bound.
    """
    args = {} if args is None else dict(args)
    for k, v in args.items():
        if not isinstance(k, str) or not isinstance(v, str) or not k.isidentifier():
            raise ConfigError(f"{source}: xacro args: expected NAME=VALUE text pairs")
    expander = _Expander(source, None if path is None else Path(path), trust, args, max_chars)
    try:
        return expander.expand(root)
    except RecursionError:
        raise expander.fail("the expansion nests too deep") from None
