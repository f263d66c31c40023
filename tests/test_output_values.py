"""What the CLI prints and writes is finite, strict JSON and free of terminal control codes
(issue 25, items 13 and 15; docs/hardening.md, "Overflowing results", "Strict JSON everywhere",
"Text from files on the terminal").

* A result that overflows the floating-point range is refused with one line naming the option
  (``ik --vx 1e308 --vy 1e308`` printed ±inf, ``fk --wheel-speeds 1e308,…`` printed
  "residual = inf rad/s (nan % of |u|)").
* Every JSON document goes through :func:`omnikin.files.json_text` (``allow_nan=False``;
  non-finite values as ``null``): no ``Infinity`` or ``NaN`` anywhere.
* Every line the CLI prints goes through :func:`omnikin.cli._common.echo`, which escapes
  control characters, so a name or a path from a file cannot retitle or clear the terminal.
"""

from __future__ import annotations

import ast
import json
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from omnikin.cli import _debug_warning, _one_line_warning, main
from omnikin.cli._common import echo
from omnikin.files import json_safe, json_text
from omnikin.web.api import strict_json

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "omnikin"
THREE = ROOT / "examples" / "robots" / "three_omni.yaml"
FOUR = ROOT / "examples" / "robots" / "four_mecanum.yaml"
SCENARIO = ROOT / "examples" / "scenarios" / "fig07_three_omni_static_model.yaml"
ESC = "\x1b]0;owned\x07\x1b[2J"


def _strict(text: str):
    """``json.loads`` that refuses NaN, Infinity and -Infinity."""

    def refuse(word):
        raise AssertionError(f"non-standard JSON constant {word}")

    return json.loads(text, parse_constant=refuse)


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out = capsys.readouterr()
    return status, out.out, out.err


def _refused_one_line(capsys, *args, match: str):
    status, out, err = _run(capsys, *args)
    assert status == 2, (out, err)
    assert out == "", out
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert re.search(match, err), err
    return err


# ------------------------------------------------------------------- 13: overflowing results
@pytest.mark.parametrize(
    "extra",
    [[], ["--json"], ["--body"], ["--theta-deg", "45"]],
    ids=["text", "json", "body", "heading"],
)
def test_ik_refuses_velocities_whose_wheel_speeds_overflow(capsys, extra):
    _refused_one_line(
        capsys,
        "ik",
        THREE,
        "--vx",
        "1e308",
        "--vy",
        "1e308",
        *extra,
        match=r"^omnikin: error: Invalid value for --vx/--vy: the (wheel speeds|"
        r"body twist components) overflow the floating-point range",
    )


def test_ik_names_only_the_options_given(capsys):
    _refused_one_line(capsys, "ik", THREE, "--omega", "1e308", match=r"for --omega: the wheel")


@pytest.mark.parametrize("extra", [[], ["--json"]], ids=["text", "json"])
def test_fk_refuses_wheel_speeds_whose_norm_overflows(capsys, extra):
    _refused_one_line(
        capsys,
        "fk",
        FOUR,
        "--wheel-speeds",
        "1e308,-1e308,1e308,1e308",
        *extra,
        match=r"Invalid value for --wheel-speeds: the norms \|u\| and \|residual\| "
        r"overflow",
    )


def test_fk_of_huge_but_representable_speeds_is_exact_not_nan(capsys):
    """|u| = 2e200 is representable: numpy's norm squares the entries and overflows; the
    scaled norm gives the same relative residual as for (1, -1, 1, 1)."""
    _, small, _ = _run(capsys, "fk", FOUR, "--wheel-speeds", "1,-1,1,1", "--json")
    status, big, err = _run(
        capsys, "fk", FOUR, "--wheel-speeds", "1e200,-1e200,1e200,1e200", "--json"
    )
    assert status == 0, err
    small, big = _strict(small), _strict(big)
    assert big["relative_residual"] == pytest.approx(small["relative_residual"], rel=1e-12)
    assert big["residual_norm"] == pytest.approx(small["residual_norm"] * 1e200, rel=1e-12)
    status, text, _ = _run(capsys, "fk", FOUR, "--wheel-speeds", "1e200,-1e200,1e200,1e200")
    assert status == 0 and "nan" not in text and "inf" not in text
    assert "(50 % of |u|)" in text


_MAGNITUDE = st.builds(
    lambda m, e, s: s * m * 10.0**e,
    st.floats(1, 9.99),
    st.integers(-300, 308),
    st.sampled_from([1, -1]),
).filter(math.isfinite)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(_MAGNITUDE, min_size=3, max_size=3), st.booleans())
def test_ik_prints_finite_strict_json_or_refuses(capsys, v, body):
    args = ["ik", THREE, "--vx", repr(v[0]), "--vy", repr(v[1]), "--omega", repr(v[2]), "--json"]
    status, out, err = _run(capsys, *(args + (["--body"] if body else [])))
    if status == 0:
        rep = _strict(out)
        assert all(
            math.isfinite(x) for k in ("wheel_speeds", "wheel_rpm", "body_twist") for x in rep[k]
        )
    else:
        assert status == 2 and "overflow the floating-point range" in err, err


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(_MAGNITUDE, min_size=4, max_size=4))
def test_fk_prints_finite_strict_json_or_refuses(capsys, u):
    status, out, err = _run(capsys, "fk", FOUR, "--wheel-speeds", ",".join(map(repr, u)), "--json")
    if status == 0:
        rep = _strict(out)
        assert 0.0 <= rep["relative_residual"] <= 1.0 + 1e-9
        assert all(
            math.isfinite(x) for k in ("body_twist", "world_velocity", "residual") for x in rep[k]
        )
    else:
        assert status == 2 and "--wheel-speeds" in err and "overflow" in err, err


# ------------------------------------------------------------------- 13: strict JSON writer
def test_json_text_writes_null_for_non_finite_values_and_plain_numbers_for_numpy():
    data = {
        "settling_time": math.inf,
        "error": np.float32("nan"),
        "n": np.int64(3),
        "flag": np.True_,
        "u": np.array([1.0, -np.inf]),
        "t": (np.float64(2.5),),
    }
    text = json_text(data)
    assert _strict(text) == {
        "settling_time": None,
        "error": None,
        "n": 3,
        "flag": True,
        "u": [1.0, None],
        "t": [2.5],
    }
    assert "Infinity" not in text and "NaN" not in text
    assert json_safe([math.nan]) == [None]
    assert strict_json({"a": np.float32("inf")}) == {"a": None}


def _json_calls():
    """(file, line, call) for every json.dump / json.dumps call in the package."""
    for path in sorted(SRC.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr in ("dump", "dumps")
                and isinstance(node.func.value, ast.Name)
                and node.func.value.id == "json"
            ):
                yield path.relative_to(SRC).as_posix(), node.lineno, node


#: json.dumps calls that write no output: the study fingerprint hashes its canonical text
#: (a scenario may hold NaN for "off" limits, which must not crash the hash).
_NOT_OUTPUT = {"study/spec.py"}


def test_every_json_writer_refuses_nan_and_infinity():
    calls = list(_json_calls())
    assert calls, "the scan found no json calls: it is broken"
    for where, line, call in calls:
        if where in _NOT_OUTPUT and not any(k.arg == "allow_nan" for k in call.keywords):
            continue
        strict = [
            k
            for k in call.keywords
            if k.arg == "allow_nan" and isinstance(k.value, ast.Constant) and k.value.value is False
        ]
        assert strict, f"{where}:{line}: json.{call.func.attr} without allow_nan=False"


@pytest.mark.parametrize(
    "args",
    [
        ["check", THREE, "--json"],
        ["ik", THREE, "--vx", "1", "--json"],
        ["fk", FOUR, "--wheel-speeds", "1,2,3,4", "--json"],
        ["export", "wpilib", FOUR],
    ],
    ids=["check", "ik", "fk", "wpilib"],
)
def test_every_json_printed_is_strict(capsys, args):
    status, out, err = _run(capsys, *args)
    assert status == 0, err
    _strict(out)


def test_a_run_that_never_settles_writes_null_not_infinity(tmp_path, capsys):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        SCENARIO.read_text()
        .replace("duration: 12 ", "duration: 0.05 ")
        .replace("robot: ../robots/three_omni.yaml", f"robot: {THREE}")
    )
    status, _, err = _run(capsys, "simulate", scenario, "--out", tmp_path / "o")
    assert status == 0, err
    metrics = _strict((tmp_path / "o" / "s.metrics.json").read_text())
    assert metrics["metrics"]["settling_time"] is None


# ------------------------------------------------------------- 15: control codes on screen
def test_echo_escapes_control_characters_and_keeps_newlines(capsys):
    echo(f"name {ESC}\nsecond line\u2028\u202e\r")
    out = capsys.readouterr().out
    assert out == "name \\x1b]0;owned\\x07\\x1b[2J\nsecond line\\u2028\\u202e\\r\n"


def test_warnings_are_escaped_with_and_without_debug(capsys):
    _one_line_warning(UserWarning(f"robot {ESC}"), UserWarning, "f.py", 1)
    _debug_warning(UserWarning(f"robot {ESC}"), UserWarning, f"f{ESC}.py", 7)
    err = capsys.readouterr().err
    assert "\x1b" not in err and "\x07" not in err
    assert err.splitlines()[1].startswith("omnikin: warning: UserWarning: robot \\x1b]0;")


def test_no_command_prints_without_the_escaping_echo():
    """Every module of the CLI prints through _common.echo.  import_urdf is being reworked by a
    parallel change (issue 25, items 1-3, 14) and is converted when the two are merged."""
    pending: set[str] = set()
    for path in sorted((SRC / "cli").glob("*.py")):
        if path.name in pending | {"_common.py"}:
            continue
        text = path.read_text(encoding="utf-8")
        assert "click.echo(" not in text and "click.secho(" not in text, path.name
        assert not re.search(r"(?<![\w.])print\(", text), path.name


def test_a_scenario_and_folder_named_with_escape_codes_print_escaped(tmp_path, capsys):
    name = f"lap{ESC}"
    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(
        SCENARIO.read_text().replace("robot: ../robots/three_omni.yaml", f"robot: {THREE}")
    )
    status, out, err = _run(capsys, "simulate", scenario, "--out", tmp_path / name)
    assert status == 0, err
    assert out and all(line.isprintable() for line in out.splitlines()), out
    assert "lap\\x1b]0;owned\\x07" in out


def test_an_error_quoting_a_file_path_is_escaped(tmp_path, capsys):
    err = _refused_one_line(
        capsys, "check", tmp_path / f"missing{ESC}.yaml", match=r"missing\\x1b\]0;owned\\x07"
    )
    assert "\x1b" not in err


def test_a_library_warning_in_a_command_is_escaped(capsys, monkeypatch):
    """A warning raised while a command runs (here while ``check`` loads its robot) is printed
    by the CLI's printer, escaped."""
    import omnikin.cli.check as check_command

    real = check_command.load_robot

    def warning_load(path, **kwargs):
        warnings.warn(f"robot {ESC}", UserWarning, stacklevel=1)
        return real(path, **kwargs)

    monkeypatch.setattr(check_command, "load_robot", warning_load)
    status, out, err = _run(capsys, "check", THREE)
    assert status == 0, err
    assert err.startswith("omnikin: warning: robot \\x1b]0;owned") and "\x1b" not in err
