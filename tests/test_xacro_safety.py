"""A robot description is data: no URDF or xacro file runs code, reads the environment or a file
outside its folder, or makes omnikin work without bound (issue 25, items 1-3 and three parts of
item 14).  One test per class of attack, each with the message it must get; then ordinary xacro
(properties, arithmetic, args, macros with parameters and blocks, if/unless, includes when
trusted) expands to the same robot as the equivalent plain URDF."""

from __future__ import annotations

import math
import os
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnikin import ConfigError
from omnikin.cli import main
from omnikin.formats.robot_file import MAX_WHEELS
from omnikin.interop import (
    read_ros2_parameters,
    read_urdf,
    robot_from_urdf,
    wheel_joint_names,
)
from omnikin.interop.safe_xml import parse_xml
from omnikin.interop.xacro import (
    MAX_CALLS,
    MAX_EXPANDED_ELEMENTS,
    MAX_MACRO_DEPTH,
    MAX_NESTING,
    MAX_STEPS,
    MAX_STRING_CHARS,
    expand_xacro,
)

DATA = Path(__file__).resolve().parent / "data" / "urdf"
NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
JOINTS = ["j0", "j1", "j2"]
YAWS = (0.0, 2 * math.pi / 3, -2 * math.pi / 3)


def _wheels(radius: str = "0.03", yaw1: str | None = None) -> str:
    """Three omni wheels 120 deg apart on a 0.2 m circle (plain URDF elements)."""
    parts = ['<link name="base_link"/>']
    for i, yaw in enumerate(YAWS):
        rpy = f"0 0 {yaw!r}" if (i != 1 or yaw1 is None) else yaw1
        parts.append(
            f'<joint name="j{i}" type="continuous"><parent link="base_link"/>'
            f'<child link="w{i}"/><origin xyz="{0.2 * math.cos(yaw)!r} {0.2 * math.sin(yaw)!r} 0"'
            f' rpy="{rpy}"/><axis xyz="1 0 0"/></joint>'
            f'<link name="w{i}"><collision><geometry><cylinder radius="{radius}" length="0.02"/>'
            f'</geometry></collision></link>'
        )
    return "".join(parts)


def _write(path: Path, body: str, *, name: str = "r") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f'<robot name="{name}" {NS}>{body}</robot>')
    return path


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def _cli_refuses(capsys, tmp_path, args, pattern: str) -> str:
    out = tmp_path / "written.yaml"
    status, _, err = _run(capsys, *args, "--out", out)
    assert status == 2, err
    assert err.count("\n") == 1 and err.startswith("omnikin: error: ") and "Traceback" not in err
    assert re.search(pattern, err), err
    assert not out.exists()
    return err


# ------------------------------------------------------------------ code execution: $(eval)
@pytest.mark.parametrize("trust", [False, True], ids=["untrusted", "trusted"])
@pytest.mark.parametrize(
    "radius",
    [
        "$(eval 0.03)",
        # parentheses smuggled as ${'\x28'} / ${'\x29'} past the $(...) lexer, as in the attack
        "$(eval open${'\\x28'}'CANARY','w'${'\\x29'}.write${'\\x28'}'x'${'\\x29'} and 0.03)",
    ],
    ids=["eval", "eval-with-smuggled-parentheses"],
)
def test_eval_is_refused_and_never_runs(tmp_path, radius, trust):
    canary = tmp_path / "canary"
    path = _write(tmp_path / "r.urdf.xacro", _wheels(radius.replace("CANARY", str(canary))))
    with pytest.raises(
        ConfigError,
        match=r"r\.urdf\.xacro: xacro: <cylinder radius>: refused: "
        r"\$\(eval \.\.\.\) is Python code and is never run",
    ):
        read_urdf(path, JOINTS, beta=0.0, trust=trust)
    assert not canary.exists()


def test_text_that_spells_eval_after_substitution_stays_text(tmp_path):
    """``${'$'}${'\\x28'}eval ...)`` makes the characters of ``$(eval ...)``; a substitution's
    result is never expanded again, so it is a radius that is not a number."""
    path = _write(tmp_path / "r.urdf.xacro", _wheels("${'$'}${'\\x28'}eval 0.06/2)"))
    with pytest.raises(
        ConfigError,
        match=r"link 'w0' collision cylinder radius = "
        r"'\$\(eval 0\.06/2\)': expected 1 finite number",
    ):
        read_urdf(path, JOINTS, beta=0.0, trust=True)


# ------------------------------------------------- code execution without any __ name or eval
@pytest.mark.parametrize(
    "expression, pattern",
    [
        ("python.vars()", r"the 'python' namespace \(Python builtins\) is not available"),
        ("python.type(0).mro()", r"the 'python' namespace"),
        ("python.type(0).mro()[-1].__subclasses__()", r"the 'python' namespace"),
        (
            (
                "[c for c in ().__class__.__base__.__subclasses__() if c.__name__ == 'BuiltinImporter']"
                "[0].load_module('os').system('touch CANARY')"
            ),
            r"attribute access \('\.'\) is not accepted",
        ),
        ("__import__('os').system('touch CANARY')", r"names starting with __ are not accepted"),
        ("open('CANARY', 'w')", r"a call of a function that is not whitelisted"),
        ("getattr(0, 'real')", r"a call of a function that is not whitelisted"),
        ("(lambda: 0.03)()", r"a call of a function that is not whitelisted"),
        ("[0.03][0]", r"subscripts \(\[\.\.\.\]\) are not accepted"),
        ("(0.03).real", r"attribute access \('\.'\) is not accepted"),
        ("math.sys", r"attribute access \('\.'\) is not accepted"),
        ("f'0.03'", r"the construct JoinedStr is not accepted"),
    ],
    ids=[
        "python.vars",
        "mro",
        "subclasses",
        "load_module",
        "__import__",
        "open",
        "getattr",
        "lambda",
        "subscript",
        "attribute",
        "math.sys",
        "f-string",
    ],
)
def test_python_escapes_are_refused(tmp_path, expression, pattern):
    canary = tmp_path / "canary"
    body = _wheels("${" + expression.replace("CANARY", str(canary)) + "}")
    path = _write(tmp_path / "r.urdf.xacro", body)
    with pytest.raises(
        ConfigError, match=r"r\.urdf\.xacro: xacro: <cylinder radius>: refused: " + pattern
    ):
        read_urdf(path, JOINTS, beta=0.0, trust=True)
    assert not canary.exists()


# ------------------------------------------------------ other files and the environment
@pytest.mark.parametrize(
    "expression",
    [
        "xacro.load_yaml('../outside/secret.yaml')['password']",
        "load_yaml('../outside/secret.yaml')['password']",
        "xacro.load_yaml('inside.yaml')['password']",  # even inside the folder, trusted
    ],
    ids=["xacro.load_yaml-outside", "load_yaml-outside", "load_yaml-inside"],
)
def test_load_yaml_is_refused_and_nothing_is_read(tmp_path, capsys, expression):
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "secret.yaml").write_text("password: hunter2\n")
    (tmp_path / "robot").mkdir()
    (tmp_path / "robot" / "inside.yaml").write_text("password: hunter2\n")
    path = _write(
        tmp_path / "robot" / "r.urdf.xacro",
        _wheels(),
        name="${" + expression.replace("'", "&apos;") + "}",
    )
    with pytest.raises(
        ConfigError,
        match=r"<robot name>: refused: load_yaml is not supported: "
        r"an expression never reads a file",
    ) as info:
        read_urdf(path, JOINTS, beta=0.0, trust=True)
    assert "hunter2" not in str(info.value)
    err = _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0", "--trust-xacro"),
        r"refused: load_yaml is not supported",
    )
    assert "hunter2" not in err


@pytest.mark.parametrize("where", ["name", "radius", "text"])
@pytest.mark.parametrize(
    "substitution, pattern",
    [
        ("$(env HOME)", r"refused: \$\(env \.\.\.\) would read the environment"),
        (
            "$(optenv OMNIKIN_TEST_SECRET)",
            r"refused: \$\(optenv \.\.\.\) would read the environment",
        ),
        ("$(optenv OMNIKIN_TEST_SECRET 0.03)", r"refused: \$\(optenv \.\.\.\)"),
        ("$(anon x)", r"refused: \$\(anon \.\.\.\) is not supported"),
        (
            "$(something else)",
            (
                r"refused: this \$\(\.\.\.\) is not supported \(only \$\(arg NAME\) "
                r"and \$\(find PACKAGE\)\)"
            ),
        ),
    ],
    ids=["env", "optenv", "optenv-default", "anon", "unknown"],
)
def test_the_environment_is_never_read(tmp_path, monkeypatch, substitution, pattern, where):
    """Wherever it stands (the robot's name, which goes into the written file, a number, a
    simulator plugin's text that omnikin does not even use), the substitution is refused."""
    monkeypatch.setenv("OMNIKIN_TEST_SECRET", "hunter2")
    body, name = _wheels(), "r"
    if where == "name":
        name = substitution
    elif where == "radius":
        body = _wheels(substitution)
    else:
        body += f"<gazebo><plugin>{substitution}</plugin></gazebo>"
    path = _write(tmp_path / "r.urdf.xacro", body, name=name)
    with pytest.raises(ConfigError, match=pattern) as info:
        read_urdf(path, JOINTS, beta=0.0, trust=True)
    assert "hunter2" not in str(info.value) and os.environ["HOME"] not in str(info.value)


# --------------------------------------------------------------------------------- includes
def _parts() -> str:
    return f'<robot {NS}>{_wheels()}</robot>'


def test_include_outside_the_folder_is_refused_even_trusted(tmp_path, capsys):
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "parts.xacro").write_text(_parts())
    top = tmp_path / "robot"
    refusal = r"refused: <xacro:include> of a file outside the top file's folder"
    for filename in (
        "../outside/parts.xacro",
        str(tmp_path / "outside" / "parts.xacro"),
        "sub/../../outside/parts.xacro",
    ):
        path = _write(top / "r.urdf.xacro", f'<xacro:include filename="{filename}"/>')
        with pytest.raises(
            ConfigError, match=r"r\.urdf\.xacro: xacro: <xacro:include>: " + refusal
        ):
            read_urdf(path, JOINTS, beta=0.0, trust=True)
    _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0", "--trust-xacro"),
        refusal,
    )


@pytest.mark.skipif(sys.platform == "win32", reason="symbolic links")
def test_include_through_a_symbolic_link_out_of_the_folder_is_refused(tmp_path):
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "parts.xacro").write_text(_parts())
    top = tmp_path / "robot"
    top.mkdir()
    (top / "parts.xacro").symlink_to(tmp_path / "outside" / "parts.xacro")
    (top / "linked").symlink_to(tmp_path / "outside", target_is_directory=True)
    for filename in ("parts.xacro", "linked/parts.xacro"):
        path = _write(top / "r.urdf.xacro", f'<xacro:include filename="{filename}"/>')
        with pytest.raises(
            ConfigError,
            match=r"refused: <xacro:include> of a file outside the "
            r"top file's folder \(the resolved path, symbolic "
            r"links followed\)",
        ):
            read_urdf(path, JOINTS, beta=0.0, trust=True)


def test_include_inside_the_folder_needs_trust(tmp_path, capsys):
    top = tmp_path / "robot"
    (top / "parts").mkdir(parents=True)
    (top / "parts" / "wheels.xacro").write_text(_parts())
    path = _write(top / "r.urdf.xacro", '<xacro:include filename="parts/wheels.xacro"/>')
    needs = r"refused: <xacro:include> reads another file; only with --trust-xacro \(trust=True\)"
    with pytest.raises(ConfigError, match=r"r\.urdf\.xacro: xacro: <xacro:include>: " + needs):
        read_urdf(path, JOINTS, beta=0.0)
    _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0"),
        needs,
    )
    plain = robot_from_urdf(f"<robot name='r'>{_wheels()}</robot>", JOINTS, beta=0.0)
    assert robot_from_urdf(path, JOINTS, beta=0.0, trust=True) == plain
    out = tmp_path / "robot.yaml"
    status, stdout, err = _run(
        capsys,
        "import-urdf",
        path,
        "--wheels",
        ",".join(JOINTS),
        "--beta-deg",
        "0",
        "--trust-xacro",
        "--out",
        out,
    )
    assert status == 0 and "(xacro expanded)" in stdout and out.exists(), err


def test_an_include_cycle_and_an_entity_in_an_included_file_are_refused(tmp_path):
    top = tmp_path / "robot"
    top.mkdir()
    (top / "a.xacro").write_text(f'<robot {NS}><xacro:include filename="b.xacro"/></robot>')
    (top / "b.xacro").write_text(f'<robot {NS}><xacro:include filename="a.xacro"/></robot>')
    path = _write(top / "r.urdf.xacro", '<xacro:include filename="a.xacro"/>')
    with pytest.raises(ConfigError, match=r"<xacro:include>: a file includes itself"):
        read_urdf(path, JOINTS, beta=0.0, trust=True)
    (top / "e.xacro").write_text('<!DOCTYPE r [<!ENTITY a "aaaa">]><robot>&a;</robot>')
    path = _write(top / "r.urdf.xacro", '<xacro:include filename="e.xacro"/>')
    with pytest.raises(
        ConfigError,
        match=r"included file e\.xacro: DOCTYPE and ENTITY "
        r"declarations are not accepted",
    ):
        read_urdf(path, JOINTS, beta=0.0, trust=True)


def test_entities_in_a_xacro_file_are_refused(tmp_path):
    path = tmp_path / "r.urdf.xacro"
    path.write_text(
        '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">'
        '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>'
        f'<robot name="&b;" {NS}>{_wheels()}</robot>'
    )
    with pytest.raises(
        ConfigError,
        match=r"r\.urdf\.xacro: DOCTYPE and ENTITY declarations are "
        r"not accepted",
    ):
        read_urdf(path, JOINTS, beta=0.0, trust=True)


# ------------------------------------------------------------------------------------ bombs
@pytest.mark.parametrize(
    "expression",
    [
        "9**9**9",
        "9**9**9**9",
        "(-9)**9**9",
        "10**400",
        "2.0**5000",
        "0.5**-5000",
        "(10**20)**2",
    ],
    ids=[
        "9**9**9",
        "9**9**9**9",
        "negative-base",
        "10**400",
        "float",
        "negative-exponent",
        "nested",
    ],
)
def test_huge_powers_are_refused_before_they_are_computed(tmp_path, expression):
    path = _write(tmp_path / "r.urdf.xacro", _wheels("${" + expression + "}"))
    with pytest.raises(
        ConfigError,
        match=r"<cylinder radius>: refused: a power larger than "
        r"1e\+30 in magnitude \(refused before it was "
        r"computed\)",
    ):
        read_urdf(path, JOINTS, beta=0.0)


@pytest.mark.parametrize(
    "expression, pattern",
    [
        ("10**20 * 10**20", r"refused: a number larger than 1e\+30 in magnitude"),
        ("float('inf')", r"refused: float\(\) of text that is not a number"),
        ("exp(1000)", r"an overflow in an expression"),
        ("1 / 0", r"a division by zero in an expression"),
        ("sqrt(-1)", r"an operation on values of the wrong kind or range"),
        ("'ab' * 10", r"refused: text in arithmetic \(only text \+ text joins\)"),
        ("-" * 60 + "1", r"refused: an expression nested more than 50 deep"),
        ("1+" * 600 + "1", r"an expression of 1201 characters \(at most 1000\)"),
    ],
    ids=["product", "float-inf", "exp", "zero-division", "sqrt", "string-repeat", "deep", "long"],
)
def test_expressions_out_of_range_are_refused(tmp_path, expression, pattern):
    path = _write(tmp_path / "r.urdf.xacro", _wheels("${" + expression + "}"))
    with pytest.raises(ConfigError, match=r"r\.urdf\.xacro: xacro: <cylinder radius>: " + pattern):
        read_urdf(path, JOINTS, beta=0.0)


def _levels(leaf: str, levels: int = 8, calls: int = 10) -> str:
    parts = [f'<xacro:macro name="m0">{leaf}</xacro:macro>']
    for i in range(1, levels + 1):
        parts.append(f'<xacro:macro name="m{i}">' + f"<xacro:m{i - 1}/>" * calls + "</xacro:macro>")
    return "".join(parts) + f"<xacro:m{levels}/>"


def test_a_macro_bomb_is_refused_while_it_expands(tmp_path, capsys):
    """8 levels x 10 calls would make 10**8 elements: refused when the calls pass the limit."""
    path = _write(tmp_path / "bomb.urdf.xacro", _levels('<link name="x"/>'))
    assert path.stat().st_size < 1400
    pattern = rf"the expansion makes more than {MAX_CALLS} macro calls and block insertions"
    with pytest.raises(ConfigError, match=r"bomb\.urdf\.xacro: xacro: <xacro:m0>: " + pattern):
        read_urdf(path, JOINTS, beta=0.0)
    _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0"),
        pattern,
    )


def test_elements_are_counted_as_they_are_made(tmp_path):
    body = (
        '<xacro:property name="b">'
        + "<x/>" * 100
        + "</xacro:property>"
        + '<xacro:insert_block name="b"/>' * 300
    )
    path = _write(tmp_path / "b.urdf.xacro", body)
    with pytest.raises(
        ConfigError,
        match=rf"<x>: the expansion makes more than "
        rf"{MAX_EXPANDED_ELEMENTS} elements",
    ):
        read_urdf(path, JOINTS, beta=0.0)


def test_work_that_makes_no_elements_is_bounded_too(tmp_path):
    expression = "max(" + ",".join(["1"] * 450) + ")"  # 452 nodes, nested 2 deep
    path = _write(tmp_path / "b.urdf.xacro", f'<a b="${{{expression}}}"/>' * 600)
    with pytest.raises(
        ConfigError,
        match=rf"<a b>: the expansion takes more than {MAX_STEPS} "
        rf"steps",
    ):
        read_urdf(path, JOINTS, beta=0.0)


@pytest.mark.parametrize(
    "body, pattern",
    [
        (
            '<xacro:property name="a0" value="xxxxxxxxxx"/>'
            + "".join(
                f'<xacro:property name="a{i}" value="${{a{i - 1}}}${{a{i - 1}}}"/>'
                for i in range(1, 40)
            ),
            rf"a substitution longer than {MAX_STRING_CHARS} characters",
        ),
        (
            '<xacro:property name="a0" value="xxxxxxxxxx"/>'
            + "".join(
                f'<xacro:property name="a{i}" value="${{a{i - 1} + a{i - 1}}}"/>'
                for i in range(1, 40)
            ),
            rf"a string longer than {MAX_STRING_CHARS} characters",
        ),
        (
            '<xacro:property name="b0"><link name="x"/></xacro:property>'
            + "".join(
                f'<xacro:property name="b{i}"><xacro:insert_block name="b{i - 1}"/>'
                f'<xacro:insert_block name="b{i - 1}"/></xacro:property>'
                for i in range(1, 30)
            )
            + '<xacro:insert_block name="b29"/>',
            rf"more than {MAX_CALLS} macro calls and block insertions",
        ),
        (
            '<xacro:macro name="m"><xacro:m/></xacro:macro><xacro:m/>',
            rf"macro calls nest more than {MAX_MACRO_DEPTH} deep",
        ),
        ("<a>" * 1000 + "</a>" * 1000, rf"nest more than {MAX_NESTING} deep"),
        (
            f'<xacro:property name="s" value="{"y" * 9000}"/>'
            + _levels('<link name="${s}"/>', levels=3),
            r"the expansion is larger than 5000000 characters",
        ),
    ],
    ids=["string-doubling", "string-sum", "block-doubling", "recursion", "nesting", "size"],
)
def test_every_other_bomb_is_bounded(tmp_path, body, pattern):
    path = _write(tmp_path / "b.urdf.xacro", body)
    with pytest.raises(ConfigError, match=r"b\.urdf\.xacro: xacro: .*" + pattern):
        read_urdf(path, JOINTS, beta=0.0)


# ------------------------------------------------------------- a URDF file is never expanded
def test_a_urdf_file_is_never_expanded(tmp_path, capsys):
    canary = tmp_path / "canary"
    path = tmp_path / "r.urdf"
    path.write_text(
        f"<robot name='r' {NS}>{_wheels('${0.03}')}"
        f"<gazebo><plugin>$(eval open('{canary}', 'w'))</plugin></gazebo></robot>"
    )
    hint = (
        r"this is a URDF file and xacro is not expanded in it \(rename it \.xacro or "
        r"\.urdf\.xacro if it is meant as xacro\)"
    )
    with pytest.raises(
        ConfigError,
        match=r"r\.urdf: link 'w0' collision cylinder radius = "
        r"'\$\{0\.03\}': expected 1 finite number; " + hint,
    ):
        read_urdf(path, JOINTS, beta=0.0, trust=True)
    _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0", "--trust-xacro"),
        hint,
    )
    assert not canary.exists()
    # the same text named .xacro is expanded: $(eval) refused
    xacro = tmp_path / "r.xacro"
    xacro.write_text(path.read_text())
    with pytest.raises(ConfigError, match=r"refused: \$\(eval \.\.\.\)"):
        read_urdf(xacro, JOINTS, beta=0.0)


def test_a_urdf_file_with_xacro_elements_is_refused(tmp_path, capsys):
    path = tmp_path / "r.urdf"
    path.write_text(
        f"<robot name='r' {NS}><xacro:property name='r' value='0.03'/>{_wheels('${r}')}</robot>"
    )
    pattern = (
        r"r\.urdf: has <xacro:\.\.\.> elements, but it is a URDF file and xacro is not "
        r"expanded in it \(name it \.xacro or \.urdf\.xacro if it is meant as xacro\)"
    )
    with pytest.raises(ConfigError, match=pattern):
        read_urdf(path, JOINTS, beta=0.0)
    with pytest.raises(ConfigError, match=pattern):
        wheel_joint_names(path)
    _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0"),
        pattern,
    )


def test_a_plain_urdf_with_dollar_text_it_does_not_use_still_reads(tmp_path):
    """``$(find ...)`` in a simulator plugin's text of a .urdf file is text, as any other."""
    path = tmp_path / "r.urdf"
    path.write_text(
        f"<robot name='r'>{_wheels()}<gazebo><parameters>$(find pkg)/c.yaml"
        f"</parameters></gazebo></robot>"
    )
    assert read_urdf(path, JOINTS, beta=0.0).robot.n_wheels == 3


# ------------------------------------------------------------ ordinary xacro expands the same
_ORDINARY = """
  <xacro:arg name="wheel_radius" default="0.03"/>
  <xacro:arg name="with_lidar" default="true"/>
  <xacro:property name="ring" value="0.2"/>
  <xacro:property name="r" value="$(arg wheel_radius)"/>
  <xacro:property name="third" value="${2 * pi / 3}"/>
  <xacro:property name="wheel_geometry">
    <geometry><cylinder radius="${r}" length="${r * 2 / 3}"/></geometry>
  </xacro:property>
  <link name="base_link"/>
  <xacro:macro name="wheel" params="i k *geom z:=0 prefix:=^|w">
    <joint name="j${i}" type="continuous">
      <parent link="base_link"/><child link="${prefix}${i}"/>
      <origin xyz="${ring * cos(k * third)} ${ring * math.sin(k * third)} ${z}"
              rpy="0 0 ${k * third if k &lt; 2 else -third}"/>
      <axis xyz="1 0 0"/>
    </joint>
    <link name="${prefix}${i}"><collision><xacro:insert_block name="geom"/></collision></link>
  </xacro:macro>
  <xacro:wheel i="0" k="0"><xacro:insert_block name="wheel_geometry"/></xacro:wheel>
  <xacro:wheel i="1" k="1" z="${0.0}">
    <geometry><cylinder radius="${r}" length="${r * 2 / 3}"/></geometry>
  </xacro:wheel>
  <xacro:call macro="wheel" i="2" k="2"><xacro:insert_block name="wheel_geometry"/></xacro:call>
  <xacro:unless value="${ring > 0.1}">
    <joint name="j0" type="fixed"><parent link="base_link"/><child link="w0"/></joint>
  </xacro:unless>
  <xacro:if value="$(arg with_lidar)">
    <link name="lidar"/>
    <joint name="lidar_joint" type="continuous"><parent link="base_link"/>
      <child link="lidar"/><axis xyz="0 0 1"/></joint>
  </xacro:if>
  <gazebo><parameters>$(find my_robot)/config/c.yaml costs $$(nothing)</parameters></gazebo>
"""


def test_ordinary_xacro_expands_to_the_same_robot_as_plain_urdf(tmp_path):
    path = _write(tmp_path / "r.urdf.xacro", _ORDINARY)
    plain = read_urdf(f"<robot name='r'>{_wheels()}</robot>", JOINTS, beta=0.0)
    read = read_urdf(path, JOINTS, beta=0.0)
    assert read.xacro and not plain.xacro and read.robot.name == "r"
    for a, b in zip(read.wheels, plain.wheels):
        np.testing.assert_allclose(a.position, b.position, rtol=0, atol=1e-15)
        assert a.alpha == pytest.approx(b.alpha, abs=1e-15)
        assert a.radius == b.radius == 0.03 and a.radius_source == "collision cylinder"
    assert wheel_joint_names(path) == JOINTS + ["lidar_joint"]
    assert wheel_joint_names(path, xacro_args={"with_lidar": "false"}) == JOINTS
    bigger = read_urdf(path, JOINTS, beta=0.0, xacro_args={"wheel_radius": "0.05"})
    assert [w.radius for w in bigger.wheels] == [0.05] * 3


def test_xacro_args_on_the_command_line(tmp_path, capsys):
    path = _write(tmp_path / "r.urdf.xacro", _ORDINARY)
    out = tmp_path / "robot.yaml"
    status, stdout, err = _run(
        capsys,
        "import-urdf",
        path,
        "--wheels",
        ",".join(JOINTS),
        "--beta-deg",
        "0",
        "--xacro-arg",
        "wheel_radius=0.05",
        "--xacro-arg",
        "with_lidar=false",
        "--out",
        out,
    )
    assert status == 0, err
    assert stdout.count("r = 0.05 m (collision cylinder)") == 3
    _cli_refuses(
        capsys,
        tmp_path,
        (
            "import-urdf",
            path,
            "--wheels",
            ",".join(JOINTS),
            "--beta-deg",
            "0",
            "--xacro-arg",
            "1bad",
        ),
        r"--xacro-arg.*'1bad': expected NAME=VALUE",
    )


def test_scopes_and_unknown_names(tmp_path):
    body = (
        '<xacro:macro name="m"><xacro:property name="inner" value="1"/></xacro:macro>'
        '<xacro:m/>' + _wheels("${inner}")
    )
    with pytest.raises(
        ConfigError,
        match=r"<cylinder radius>: a name that is no property "
        r"defined before it",
    ):
        read_urdf(_write(tmp_path / "r.urdf.xacro", body), JOINTS, beta=0.0)
    body = (
        '<xacro:macro name="m"><xacro:property name="outer" value="0.03" scope="parent"/>'
        '</xacro:macro><xacro:m/>' + _wheels("${outer}")
    )
    assert (
        read_urdf(_write(tmp_path / "r.urdf.xacro", body), JOINTS, beta=0.0).wheels[0].radius
        == 0.03
    )
    for body, pattern in [
        ("<xacro:nothing/>", r"<xacro:nothing>: a xacro element that is no macro defined"),
        ('<xacro:element xacro:name="link"/>', r"<xacro:element> is not supported"),
        (
            '<xacro:macro name="m" params="a"/><xacro:m/>',
            r"a macro call without a value for a parameter that has no default",
        ),
        (
            '<xacro:macro name="m" params="a"/><xacro:m a="1" b="2"/>',
            r"a macro call with a parameter the macro does not declare",
        ),
        ('<xacro:if value="maybe"/>', r"<xacro:if> value is neither true/false nor a number"),
        ('<xacro:if value="1e400"/>', r"<xacro:if> value: a number larger than 1e\+30"),
        (
            '<xacro:property name="x" value="$(arg nothing)"/>',
            r"\$\(arg \.\.\.\) of an argument that has no value",
        ),
        ('<link name="${1 +}"/>', r"an expression that is not valid syntax"),
        ('<link name="${1"/>', r"a \$\{ or \$\( without its closing bracket"),
    ]:
        with pytest.raises(ConfigError, match=r"r\.urdf\.xacro: xacro: .*" + pattern):
            read_urdf(_write(tmp_path / "r.urdf.xacro", body + _wheels()), JOINTS, beta=0.0)


def test_text_around_directives_is_kept():
    root = parse_xml(
        f'<robot {NS}><p>a<xacro:if value="1">b</xacro:if>c${{1+1}}</p>'
        f'<xacro:property name="x" value="2"/>tail ${{x}}</robot>',
        "<x>",
    )
    out = expand_xacro(root, "<x>")
    assert out.find("p").text == "abc2" and out.find("p").tail == "tail 2"


def test_the_xacro_package_is_never_imported(monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)  # import xacro -> ImportError
    read = read_urdf(
        DATA / "mecanum_demo.urdf.xacro",
        [
            "front_left_wheel_joint",
            "rear_left_wheel_joint",
            "rear_right_wheel_joint",
            "front_right_wheel_joint",
        ],
        mecanum=True,
    )
    assert read.xacro and read.robot.n_wheels == 4


# ----------------------------------------------------------------- issue 25, item 14 (parts)
def test_a_ros2_file_with_more_wheels_than_a_robot_file_allows_is_refused(tmp_path, capsys):
    names = ", ".join(f"w{i}" for i in range(1024))
    params = tmp_path / "p.yaml"
    params.write_text(
        f"omni:\n  ros__parameters:\n    wheel_names: [{names}]\n"
        f"    wheel_offset: 0.0\n    robot_radius: 0.2\n    wheel_radius: 0.05\n"
    )
    pattern = (
        rf"omni\.ros__parameters\.wheel_names: has 1024 entries; at most {MAX_WHEELS} "
        rf"are accepted"
    )
    with pytest.raises(ConfigError, match=r"p\.yaml: " + pattern):
        read_ros2_parameters(params)
    _cli_refuses(capsys, tmp_path, ("import-ros2", params), pattern)


@pytest.mark.parametrize(
    "key, value, pattern",
    [
        ("wheel_offset", "1e308", r"wheel_offset = 1e\+308: must be at most 1000 in magnitude"),
        ("wheel_offset", ".inf", r"wheel_offset = inf: must be a finite number"),
        ("robot_radius", "1e308", r"robot_radius = 1e\+308: must be at most 1000 in magnitude"),
    ],
    ids=["yaw", "yaw-inf", "radius"],
)
def test_absurd_ros2_numbers_are_refused(tmp_path, capsys, key, value, pattern):
    params = {
        "wheel_names": "[a, b, c]",
        "wheel_offset": "0.0",
        "robot_radius": "0.2",
        "wheel_radius": "0.05",
        key: value,
    }
    path = tmp_path / "p.yaml"
    path.write_text(
        "omni:\n  ros__parameters:\n" + "".join(f"    {k}: {v}\n" for k, v in params.items())
    )
    with pytest.raises(ConfigError, match=r"p\.yaml: omni\.ros__parameters\." + pattern):
        read_ros2_parameters(path)
    _cli_refuses(capsys, tmp_path, ("import-ros2", path), pattern)


def test_a_joint_whose_child_link_is_missing_is_refused_even_with_a_radius(tmp_path, capsys):
    path = tmp_path / "r.urdf"
    path.write_text(
        f"<robot name='r'>{_wheels()}</robot>".replace('<link name="w1">', '<link name="other">')
    )
    pattern = r"r\.urdf: joint 'j1': its child link 'w1' is not defined \(no <link name='w1'>\)"
    with pytest.raises(ConfigError, match=pattern):
        read_urdf(path, JOINTS, beta=0.0, radius=0.03)
    _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0", "--radius", "0.03"),
        pattern,
    )
    parentless = tmp_path / "p.urdf"
    parentless.write_text(
        f"<robot name='r'>{_wheels()}</robot>".replace(
            '<link name="base_link"/>', '<link name="body"/>', 1
        )
    )
    with pytest.raises(
        ConfigError,
        match=r"joint 'j0': its parent link 'base_link' is not "
        r"defined",
    ):
        read_urdf(parentless, JOINTS, beta=0.0, radius=0.03)


@pytest.mark.parametrize(
    "rpy, xyz, pattern",
    [
        (
            "0 0 1e308",
            None,
            (
                r"joint 'j1' origin rpy = '0 0 1e308': expected 3 finite numbers of at "
                r"most 1000 rad in magnitude"
            ),
        ),
        (
            "0 0 -1e308",
            None,
            r"joint 'j1' origin rpy = '0 0 -1e308': expected 3 finite numbers of at most 1000",
        ),
        (
            "0 1e4 0",
            None,
            r"joint 'j1' origin rpy = '0 1e4 0': expected 3 finite numbers of at most 1000 rad",
        ),
        ("0 0 inf", None, r"joint 'j1' origin rpy = '0 0 inf': expected 3 finite numbers$"),
        ("0 0 nan", None, r"joint 'j1' origin rpy = '0 0 nan': expected 3 finite numbers$"),
        ("0 0 1_0", None, r"joint 'j1' origin rpy = '0 0 1_0': expected 3 finite numbers$"),
        (
            None,
            "1e308 0 0",
            (
                r"joint 'j0' origin xyz = '1e308 0 0': expected 3 finite numbers of at "
                r"most 1000 m"
            ),
        ),
    ],
    ids=["yaw-1e308", "yaw-minus", "pitch-1e4", "inf", "nan", "underscore", "xyz"],
)
def test_absurd_urdf_numbers_are_refused(tmp_path, capsys, rpy, xyz, pattern):
    text = f"<robot name='r'>{_wheels(yaw1=rpy)}</robot>"
    if xyz is not None:
        text = text.replace('<origin xyz="0.2 0.0 0"', f'<origin xyz="{xyz}"', 1).replace(
            f'xyz="{0.2 * math.cos(YAWS[1])!r} {0.2 * math.sin(YAWS[1])!r} 0"', f'xyz="{xyz}"'
        )
    path = tmp_path / "r.urdf"
    path.write_text(text)
    with pytest.raises(ConfigError, match=r"r\.urdf: " + pattern):
        read_urdf(path, JOINTS, beta=0.0, radius=0.03)
    _cli_refuses(
        capsys,
        tmp_path,
        ("import-urdf", path, "--wheels", ",".join(JOINTS), "--beta-deg", "0", "--radius", "0.03"),
        pattern.rstrip("$"),
    )


def test_an_absurd_number_from_xacro_is_refused_the_same_way(tmp_path):
    path = _write(tmp_path / "r.urdf.xacro", _wheels(yaw1="0 0 ${10**20}"))
    with pytest.raises(
        ConfigError,
        match=r"joint 'j1' origin rpy = '0 0 100000000000000000000'"
        r": expected 3 finite numbers of at most 1000 rad",
    ):
        read_urdf(path, JOINTS, beta=0.0)


# ------------------------------------------------------------------------- properties (fuzz)
_TOKENS = [
    "1",
    "2.5",
    "1e3",
    "9",
    "0",
    "-",
    "+",
    "*",
    "/",
    "**",
    "//",
    "%",
    "(",
    ")",
    " ",
    "pi",
    "r",
    "s",
    "sin",
    "sqrt",
    "min",
    "max",
    "int",
    "float",
    ",",
    ".",
    "[",
    "]",
    "'a'",
    "'\\x28'",
    "python",
    "xacro",
    "load_yaml",
    "__class__",
    "mro",
    "not",
    "and",
    "or",
    "if",
    "else",
    "==",
    "<",
    "lambda",
    ":",
    "$",
    "{",
    "}",
    "$(",
    "eval",
    "env",
    "arg",
    "find",
]


@given(st.lists(st.sampled_from(_TOKENS), max_size=25).map("".join))
def test_any_expression_is_a_value_or_a_config_error(expression):
    """Whatever a ``${...}`` holds, expanding it gives a value or a ConfigError naming the place
    (never another exception, never a hang)."""
    root = parse_xml(
        f'<robot {NS}><xacro:property name="r" value="0.5"/>'
        f'<xacro:property name="s" value="text"/>'
        f'<link name="a"><cylinder radius="${{{_attr(expression)}}}"/></link>'
        f'</robot>',
        "<x>",
    )
    try:
        out = expand_xacro(root, "<x>")
    except ConfigError as exc:
        assert str(exc).startswith("<x>: xacro: ")
    else:
        assert isinstance(out.find(".//cylinder").get("radius"), str)


def _attr(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")


@given(st.text(alphabet="${}()'\"\\ x.1+*_aevlnrgfid<>&", max_size=40))
def test_any_attribute_text_is_text_or_a_config_error(text):
    root = parse_xml(f'<robot {NS}><link name="{_attr(text)}"/></robot>', "<x>")
    try:
        out = expand_xacro(root, "<x>")
    except ConfigError as exc:
        assert str(exc).startswith("<x>: xacro: ")
    else:
        if "$" not in text:
            assert out.find("link").get("name") == text


_SNIPPETS = [
    '<xacro:property name="p" value="${p * 2}"/>',
    '<xacro:property name="p" value="1"/>',
    '<xacro:property name="b"><l a="${p}"/><xacro:insert_block name="b"/></xacro:property>',
    '<xacro:insert_block name="b"/>',
    (
        '<xacro:macro name="m" params="q:=1 *blk">'
        '<xacro:insert_block name="blk"/><xacro:m><x/></xacro:m></xacro:macro>'
    ),
    '<xacro:macro name="n" params="q:=^|2"><n q="${q}"/><xacro:n/><xacro:n/></xacro:macro>',
    "<xacro:m><y/></xacro:m>",
    "<xacro:n/>",
    '<xacro:if value="${p > 2}"><xacro:n/></xacro:if>',
    '<xacro:unless value="0"><z/></xacro:unless>',
    '<xacro:arg name="a" default="3"/>',
    '<k v="$(arg a)"/>',
    '<xacro:call macro="n"/>',
    "<w>",
    "</w>",
]


@given(st.lists(st.sampled_from(_SNIPPETS), max_size=12).map("".join))
def test_any_document_of_directives_expands_within_bounds_or_is_refused(body):
    try:
        root = parse_xml(f"<robot {NS}>{body}</robot>", "<x>")
    except ConfigError:
        return  # unbalanced <w>: not XML
    try:
        out = expand_xacro(root, "<x>")
    except ConfigError as exc:
        assert str(exc).startswith("<x>: xacro: ")
    else:
        assert sum(1 for _ in out.iter()) <= MAX_EXPANDED_ELEMENTS + 1


def test_long_plain_text_with_a_dollar_is_not_a_bomb(tmp_path):
    """The file's own text is bounded by its size: only what substitutions make is limited."""
    text = "$5 " * 20_000
    path = _write(
        tmp_path / "r.urdf.xacro", _wheels() + f"<gazebo><plugin>{text}${{1}}</plugin></gazebo>"
    )
    assert read_urdf(path, JOINTS, beta=0.0).robot.n_wheels == 3
