"""Numbers read from text have one syntax: decimal digits, an optional dot and exponent
(issue 25, item 14; docs/hardening.md, "Number syntax").  ``1_000`` and ``0.2_5`` — which
Python's ``float``/``int`` and PyYAML's YAML 1.1 resolver read as 1000 and 0.25 — are refused
in robot and scenario files, command-line options, lists of numbers, recorded-path CSVs and
trajectory expressions, with one line saying why."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from omnikin import ConfigError
from omnikin._checks import decimal_number
from omnikin.cli import main
from omnikin.files import _StrictLoader, parse_yaml, read_yaml
from omnikin.formats.robot_file import load_robot
from omnikin.formats.scenario import load_scenario
from omnikin.planning.recorded import read_recorded_csv
from omnikin.targets.expressions import ExpressionError, parse_expression

ROOT = Path(__file__).resolve().parents[1]
ROBOT = ROOT / "examples" / "robots" / "three_omni.yaml"
SCENARIO = ROOT / "examples" / "scenarios" / "fig07_three_omni_static_model.yaml"
UNDERSCORED = ["1_000", "0.2_5", "-1_0", "1_0e3", "1e1_0", ".5_", "1_", "+2_0.5"]


def _one_line_refusal(capsys, *args, match: str) -> str:
    status = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert status == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert re.search(match, err), err
    return err


@pytest.mark.parametrize("text", UNDERSCORED)
def test_underscore_numbers_in_yaml_are_refused_with_line_and_column(text):
    with pytest.raises(
        ConfigError,
        match=r"<string>: line 2, column 4: a number with '_' in "
        r"it is not accepted",
    ):
        parse_yaml(f"a: 1\nb: {text}\n")


@pytest.mark.parametrize("text", ["1_000", "0.2_5"])
def test_the_pure_python_loader_refuses_them_too(text):
    with pytest.raises(yaml.MarkedYAMLError, match="a number with '_'"):
        yaml.load(f"b: {text}", Loader=_StrictLoader)


@pytest.mark.parametrize(
    "text,value",
    [
        ("'1_000'", "1_000"),
        ("snake_case", "snake_case"),
        ("_1", "_1"),
        ("a1_2", "a1_2"),
        ("1000", 1000),
        ("0.25", 0.25),
        ("1e-3", 0.001),
    ],
)
def test_text_with_underscores_and_plain_numbers_are_unchanged(text, value):
    assert parse_yaml(f"v: {text}") == {"v": value}


def test_a_robot_file_with_an_underscore_radius_is_refused(tmp_path):
    path = tmp_path / "r.yaml"
    path.write_text(ROBOT.read_text().replace("radius: 0.05}", "radius: 0.0_5}", 1))
    with pytest.raises(ConfigError, match=r"r\.yaml: line \d+, column \d+: a number with '_'"):
        load_robot(path)


def test_a_scenario_with_an_underscore_duration_is_refused(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "robot: {preset: three_omni}\ncontroller: {type: exponential, gain: 0.8}\n"
        "target: {type: static, x: 1, y: 1}\nduration: 1_0\ndt: 0.01\n"
    )
    with pytest.raises(ConfigError, match=r"s\.yaml: line 4, column 11: a number with '_'"):
        load_scenario(path)
    with pytest.raises(ConfigError, match="a number with '_'"):
        read_yaml(path)


@pytest.mark.parametrize(
    "args,option",
    [
        (["ik", ROBOT, "--vx", "1_0"], "--vx"),
        (["ik", ROBOT, "--omega", "0.2_5"], "--omega"),
        (["check", ROBOT, "--theta-deg", "9_0"], "--theta-deg"),
        (["fk", ROBOT, "--wheel-speeds", "1,2_0,3"], "--wheel-speeds"),
        (["limits", ROBOT, "--wheel-speed-limit", "6_0"], "--wheel-speed-limit"),
        (["ik", ROBOT, "--vx", "\u0661\u0662"], "--vx"),  # Arabic-Indic digits
    ],
    ids=["vx", "omega", "theta", "wheel-speeds", "limit", "non-ascii-digits"],
)
def test_command_line_numbers_with_underscores_are_refused(capsys, args, option):
    _one_line_refusal(
        capsys,
        *args,
        match=rf"omnikin: error: Invalid value for '?{option}'?: .*"
        rf"(is not accepted|not a decimal number|is not a wheel speed)",
    )


@pytest.mark.parametrize(
    "args,option",
    [
        (["animate", "x.yaml", "--fps", "1_5"], "--fps"),
        (["simulate", "x.yaml", "--log-every", "1_0"], "--log-every"),
        (["sweep", SCENARIO, "--lambda", "0.5:1_0:3"], "--lambda"),
        (["sweep", SCENARIO, "--lambda", "0.5:1:1_0"], "--lambda"),
    ],
    ids=["fps", "log-every", "grid-end", "grid-count"],
)
def test_whole_numbers_and_grids_with_underscores_are_refused(capsys, args, option):
    _one_line_refusal(capsys, *args, match=rf"Invalid value for '?{option}'?: .*(_|whole number)")


def test_the_plain_forms_still_work(capsys):
    assert main(["ik", str(ROBOT), "--vx", "1.5", "--vy", "-2e-1", "--omega", ".5"]) == 0
    assert "W1" in capsys.readouterr().out
    assert main(["fk", str(ROBOT), "--wheel-speeds", " 1, -2.5e0 ,3."]) == 0


def test_a_recorded_path_with_an_underscore_cell_is_refused(tmp_path):
    path = tmp_path / "lap.csv"
    path.write_text("t,x,y,theta\n0,0,0,0\n1,1_0,0,0\n")
    with pytest.raises(ConfigError, match=r"lap\.csv: line 3, column x: '_' in a number"):
        read_recorded_csv(path)
    path.write_text("t,x,y,theta\n0,0,0,0\n1,\u0661,0,0\n")
    with pytest.raises(ConfigError, match=r"line 3, column x: not a decimal number"):
        read_recorded_csv(path)


@pytest.mark.parametrize("text", ["1_000*t", "t + 0.2_5"])
def test_trajectory_expressions_refuse_underscores(text):
    with pytest.raises(ExpressionError, match="must be written in decimal digits"):
        parse_expression(text)


_DIGITS = st.text("0123456789", min_size=1, max_size=6)
_WHOLE = st.from_regex(r"0|[1-9][0-9]{0,5}", fullmatch=True)  # 017 is octal-looking: text
_DECIMAL = st.builds(
    lambda s, i, f, e: f"{s}{i}{f}{e}",
    st.sampled_from(["", "-", "+"]),
    _WHOLE,
    st.sampled_from(["", "."]) | _DIGITS.map(lambda d: "." + d),
    st.sampled_from([""])
    | st.builds(lambda sg, d: f"e{sg}{d}", st.sampled_from(["", "-", "+"]), _DIGITS),
)


@given(_DECIMAL, st.data())
def test_decimal_text_reads_as_float_and_any_underscore_is_refused(text, data):
    """A plain decimal reads exactly as ``float`` does, in the CLI helper and the YAML loader;
    with one ``_`` inserted after a digit (a form ``float`` accepts) it is refused by both."""
    assert decimal_number(text) == float(text)
    assert parse_yaml(f"v: {text}")["v"] == float(text)
    digits = [i for i, c in enumerate(text) if c.isdigit()]
    k = data.draw(st.sampled_from(digits))
    bad = text[: k + 1] + "_" + text[k + 1 :]
    with pytest.raises(ValueError, match="'_' in a number is not accepted"):
        decimal_number(bad)
    with pytest.raises(ConfigError, match="a number with '_' in it is not accepted"):
        parse_yaml(f"v: {bad}")


@pytest.mark.parametrize("value", ["1_0", "2_0.5"])
def test_the_budget_factor_from_the_environment_refuses_underscores(monkeypatch, value):
    from omnikin import SimulationError, budget

    monkeypatch.setenv(budget.ENV, value)
    with pytest.raises(SimulationError, match=r"OMNIKIN_BUDGET = .*: must be a finite number > 0"):
        budget.scale()
    monkeypatch.setenv(budget.ENV, "2.5")
    assert budget.scale() == 2.5
