"""Trajectory expressions in scenario files, end to end through ``simulate``: hostile
expressions refused with one line, fuzzed expressions give finite outputs or exit 2
(docs/hardening.md, Trajectory expressions)."""

from __future__ import annotations

import re
import time

import pytest
from hostile_cli import (
    E2E_EXAMPLES,
    HANG_GUARD,
    assert_finite_outputs,
    assert_refused,
    cli,
    run_quietly,
    scenario_text,
    write,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnikin.targets import expressions as ex

# ================================================================== 2. expressions, end to end
HOSTILE_EXPRESSIONS = {
    "import": (
        "__import__('os').system('touch {marker}')",
        r"__import__ is not an allowed "
        r"function \(column 1\)",
    ),
    "dunder-walk": (
        "().__class__.__bases__[0].__subclasses__()",
        r"only named functions can be called",
    ),
    "power-tower": ("9**9**9", r"exponent '9\*\*9' is too large"),
    "huge-literal": ("1e400*t", r"number 1e400 is too large"),
    "overflowing-number": (float("inf"), r"must be a finite number$"),
    "too-long": ("t+" * 300 + "t", r"expression of 601 characters; at most 500"),
    "too-deep": (
        "sin(" * 40 + "t" + ")" * 40,
        r"expression is nested more than 24 levels "
        r"deep",
    ),
    "unicode": ("t + π", r"character 'π' is not allowed"),
    "syntax": ("sin(t", r"invalid syntax"),
    "not-a-string": (["t"], r"must be an expression in t \(a string\) or a number"),
    "undefined-in-run": ("log(t - 1)", None),
}


@pytest.mark.parametrize(
    "expression, match", HOSTILE_EXPRESSIONS.values(), ids=HOSTILE_EXPRESSIONS.keys()
)
def test_hostile_expression_in_a_scenario_file(tmp_path, capsys, expression, match):
    marker = tmp_path / "pwned"
    if isinstance(expression, str):
        expression = expression.format(marker=marker)
    scenario = write(
        tmp_path / "s.yaml",
        scenario_text(target={"type": "trajectory", "x": expression, "y": "0"}),
    )
    out = tmp_path / "out"
    where = (r"target\.x = .*: " + match) if match else r"target: .*x\* = -?(nan|inf) at t = 0 s"
    start = time.perf_counter()
    assert_refused(
        capsys,
        ["simulate", scenario, "--out", out],
        re.escape(str(scenario)) + ": " + where,
        out=out,
    )
    assert time.perf_counter() - start < 2.0 * HANG_GUARD
    assert not marker.exists()


def test_fuzzer_regression_constant_fractional_power_runs(tmp_path, capsys):
    scenario = write(
        tmp_path / "s.yaml",
        scenario_text(target={"type": "trajectory", "x": "(0.2862**-0.2969)*t", "y": "0.5*t"}),
    )
    status, _, err = cli(capsys, "simulate", scenario, "--out", tmp_path / "out")
    assert status == 0, err
    assert_finite_outputs(tmp_path / "out", "s", steps=200)


_UNARY = sorted(name for name, n in ex.FUNCTIONS.items() if n == 1)
_BINARY = sorted(name for name, n in ex.FUNCTIONS.items() if n == 2)
_GRAMMAR = st.recursive(
    st.one_of(
        st.sampled_from(["t", "pi", "e", "t", "1e400", "x", "__import__('os')"]),
        st.floats(-50, 50).map(lambda v: f"{v:.4g}"),
    ),
    lambda c: st.one_of(
        st.tuples(c, st.sampled_from(["+", "-", "*", "/", "**", "%"]), c).map(
            lambda v: f"({v[0]}{v[1]}{v[2]})"
        ),
        st.tuples(st.sampled_from(_UNARY + ["open"]), c).map(lambda v: f"{v[0]}({v[1]})"),
        st.tuples(st.sampled_from(_BINARY), c, c).map(lambda v: f"{v[0]}({v[1]}, {v[2]})"),
    ),
    max_leaves=8,
)


@settings(
    max_examples=E2E_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(x=_GRAMMAR, y=_GRAMMAR, theta=st.one_of(st.none(), _GRAMMAR))
def test_fuzz_expressions_through_simulate(tmp_path_factory, x, y, theta):
    """Random expressions as a moving target: exit 0 with finite outputs, or exit 2 with one line
    naming the file and the target; never a crash, never NaN in a file."""
    tmp = tmp_path_factory.mktemp("expr")
    target = {"type": "trajectory", "x": x, "y": y, **({} if theta is None else {"theta": theta})}
    scenario = write(tmp / "s.yaml", scenario_text(target=target, integrator="exact"))
    out = tmp / "out"
    status, stdout, stderr = run_quietly("simulate", scenario, "--out", out)
    if status == 0:
        assert_finite_outputs(out, "s", steps=200)
    else:
        assert status == 2, stderr
        assert stderr.count("\n") == 1 and "Traceback" not in stderr, stderr
        assert re.match(
            re.escape(f"omnikin: error: {scenario}: ") + r"(target|the closed loop)", stderr
        ), stderr
        assert not out.exists()
