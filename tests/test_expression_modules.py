"""The expression language (targets/expressions.py) and its interval bounds
(targets/expression_bounds.py) are two modules; the old import paths keep working, and neither
module evaluates user text."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from omnikin.targets import expression_bounds, expressions

BOUND_NAMES = [
    "unbounded_between",
    "check_target_between_samples",
    "BOUND_START_INTERVALS",
    "BOUND_BISECTIONS",
    "BOUND_MAX_INTERVALS",
]


@pytest.mark.parametrize("name", BOUND_NAMES)
def test_the_bounds_are_re_exported_from_expressions(name):
    assert getattr(expressions, name) is getattr(expression_bounds, name)
    assert name in expressions.__all__ and name in expression_bounds.__all__


def test_star_import_and_unknown_names():
    space: dict = {}
    exec("from omnikin.targets.expressions import *", space)  # our module, not user text
    assert set(expressions.__all__) <= set(space)
    with pytest.raises(AttributeError, match="has no attribute 'nothing_here'"):
        expressions.nothing_here  # noqa: B018


@pytest.mark.parametrize("module", [expressions, expression_bounds], ids=lambda m: m.__name__)
def test_neither_module_evaluates_text(module):
    tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
    calls = [node.func for node in ast.walk(tree) if isinstance(node, ast.Call)]
    builtins = {f.id for f in calls if isinstance(f, ast.Name)}
    methods = {f.attr for f in calls if isinstance(f, ast.Attribute)}
    assert not builtins & {"eval", "exec", "compile", "__import__"}
    assert not methods & {"parse_expr", "eval"}
    if module is expression_bounds:  # it only reads sympy trees the language built
        assert "sympify" not in methods and "parse_expression" not in builtins


def test_the_bounds_module_does_not_load_sympy_on_import():
    code = (
        "import sys, omnikin.targets.expression_bounds, omnikin.targets.expressions as e; "
        "e.check_target_between_samples; print('sympy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_a_pole_found_through_either_path_is_the_same():
    e = expressions.parse_expression("1/(t - 2)")
    assert expressions.unbounded_between(e.value, 0.0, 5.0) == pytest.approx(2.0, abs=1e-9)
    assert expression_bounds.unbounded_between(e.value, 0.0, 5.0) == (
        expressions.unbounded_between(e.value, 0.0, 5.0)
    )
