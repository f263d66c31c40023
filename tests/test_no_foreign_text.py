"""Nothing from a foreign file is echoed in a message: values are described by type and size,
names and file names escaped (docs/hardening.md, second round, class 1)."""

from __future__ import annotations

import re

import pytest
from hostile_cli import (
    ROBOT,
    SECRET,
    cli,
    refused,
    scenario_file,
)
from hypothesis import given
from hypothesis import strategies as st

from omnikin import ConfigError
from omnikin._checks import describe, printable
from omnikin.formats.robot_file import robot_from_mapping

# ------------------------------------------------------------ class 1: nothing echoed
FOREIGN = {
    "credentials-json": f'{{"api_key": "{SECRET}", "user": "root"}}',
    "shadow-like": f"root:{SECRET}:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n",
    "string-wheels": f'wheels: "{SECRET}"\n',
    "string-in-wheel": f"wheels:\n  - {{x: '{SECRET}', y: 0, radius: 0.05, alpha_deg: 0, "
    f"beta_deg: 0}}\n",
    "list-top": f"- {SECRET}\n- 2\n",
    "string-radius": "wheels:\n"
    + "".join(
        f"  - {{x: {x}, y: 0.1, radius: '{SECRET}', alpha_deg: 90, beta_deg: 0}}\n"
        for x in (0.1, 0.2, 0.3)
    ),
    "dict-for-number": f"wheels:\n  - {{x: {{k: {SECRET}}}, y: 0, radius: 0.05, alpha_deg: 0,"
    f" beta_deg: 0}}\n",
    "preset-secret": f"preset: {SECRET}\n",
}


@pytest.mark.parametrize("content", FOREIGN.values(), ids=FOREIGN.keys())
@pytest.mark.parametrize("via", ["check", "scenario-robot-path"])
def test_a_foreign_file_is_never_quoted(tmp_path, capsys, content, via):
    secret_file = tmp_path / "secret.json"
    secret_file.write_text(content, encoding="utf-8")
    if via == "check":
        line = refused(capsys, "check", secret_file, match=re.escape(str(secret_file)))
    else:
        scen = scenario_file(tmp_path, robot=str(secret_file))
        line = refused(
            capsys,
            "simulate",
            scen,
            "--out",
            tmp_path / "o",
            match=re.escape(str(scen)) + ": robot: ",
        )
    said = line.replace(str(tmp_path), "<tmp>")
    assert SECRET not in said and "sk-live" not in said and "root" not in said, line
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "value,expected",
    [
        ("sk-live", "a string of 7 characters"),
        ({"a": 1, "b": 2}, "a mapping of 2 keys"),
        ([1], "a list of 1 entry"),
        (None, "None"),
        (2.5, "2.5"),
        (10**5000, "an integer of about 5001 digits"),
        (b"xy", "a byte string of 2 characters"),
        (object(), "a object object"),
    ],
    ids=["str", "dict", "list", "none", "float", "huge-int", "bytes", "object"],
)
def test_describe_names_the_type_not_the_contents(value, expected):
    assert describe(value).startswith(expected)


@given(st.text(min_size=1, max_size=60))
def test_a_string_where_a_number_belongs_is_never_quoted(text):
    data = {"wheels": [{"x": text, "y": 0.0, "radius": 0.05, "alpha_deg": 0, "beta_deg": 0}] * 3}
    with pytest.raises(ConfigError) as info:
        robot_from_mapping(data, "r.yaml")
    n = len(text)
    assert str(info.value) == (
        f"r.yaml: wheels[0].x = a string of {n} character{'' if n == 1 else 's'}: must be a number"
    )


@given(
    st.text(alphabet=st.characters(min_codepoint=0, max_codepoint=0x2030), min_size=1, max_size=20)
)
def test_escaped_text_is_printable_and_keeps_printable_text(text):
    shown = printable(text)
    assert shown.isprintable()
    if text.isprintable():
        assert shown == text


def test_control_characters_in_a_file_name_are_escaped(tmp_path, capsys):
    bad = tmp_path / "r\x1b]0;owned\x07\x1b[2J.yaml"
    bad.write_text("wheels: 3\n", encoding="utf-8")
    line = refused(capsys, "check", bad, match=r"\\x1b\]0;owned\\x07")
    assert "\x1b" not in line


def test_a_robot_path_may_leave_the_scenario_folder(tmp_path, capsys):
    """Documented decision: robot: is any regular robot file (../robots/x.yaml is the common
    layout); what protects a foreign file is that nothing of it is quoted."""
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "r.yaml").write_text(ROBOT.read_text(), encoding="utf-8")
    (tmp_path / "scen").mkdir()
    scen = scenario_file(tmp_path / "scen", robot="../robots/r.yaml")
    status, out, err = cli(capsys, "simulate", scen, "--out", tmp_path / "o")
    assert status == 0, err
