r"""Names from files inside generated code and files stay text (issue 25, item 14;
docs/hardening.md, "Names in generated code").

A robot named ``x\u000a static { … }`` exported with ``export wpilib --format java`` used to put
that name verbatim in a ``//`` comment, and javac reads ``\u000a`` as a newline before it reads
comments: the rest of the name became code.  Each target language has one escaping function in
:mod:`omnikin.formats.escaping`; these tests check each against its language's own reader
(javac and java, Python's compiler, PyYAML) on hostile names and on arbitrary text."""

from __future__ import annotations

import ast
import json
import random
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from omnikin import Robot, presets
from omnikin.cli import main
from omnikin.files import parse_yaml
from omnikin._checks import printable
from omnikin.formats.escaping import (
    c_comment,
    java_comment,
    java_string,
    python_comment,
    python_string,
    xml_attribute,
    yaml_comment,
    yaml_string,
)
from omnikin.formats.robot_file import load_robot
from omnikin.formats.robot_yaml import robot_to_yaml
from omnikin.interop.ros2 import to_ros2_control
from omnikin.interop.wpilib import to_wpilib_mecanum

ROOT = Path(__file__).resolve().parents[1]
MECANUM = ROOT / "examples" / "robots" / "four_mecanum.yaml"

#: Names that end a comment or a literal in some language if written as they are.
HOSTILE = [
    r"x\u000a static { System.exit(3); } //",  # javac's Unicode escape: a newline
    r"x\u000d static { System.exit(3); } //",  # ... a carriage return
    r"x\uuu000a static { System.exit(3); } //",  # several u's are one escape too
    r"x\\u000a static { System.exit(3); } //",  # an escaped backslash, then \u
    "x */ static { System.exit(3); } /* ",
    "x\nstatic { System.exit(3); } //",
    "x\rstatic { System.exit(3); } //",
    "x\u2028\u2029\u0085 static { System.exit(3); } //",
    "x\x1b]0;owned\x07\x1b[2J",
    'x"; INJECTED = 1; "',
    "x' + str(__import__('os').getpid()) + '",
    "x\nINJECTED = 1",
    "ünïcødé 😀 \u202eevil",
    "trailing backslash \\",
]
CODEPOINT_TEXT = st.text(
    st.characters(min_codepoint=0, max_codepoint=0x10FFFF, blacklist_categories=("Cs",)),
    max_size=40,
)


def _robot(name: str) -> Robot:
    return Robot(presets.four_mecanum().wheels, name=name)


# ----------------------------------------------------------------------------------- Java
_STUBS = {
    "edu/wpi/first/math/geometry/Translation2d.java": "package edu.wpi.first.math.geometry;\n"
    "public class Translation2d { public Translation2d(double x, double y) {} }\n",
    "edu/wpi/first/math/kinematics/MecanumDriveKinematics.java": "package edu.wpi.first.math.kinematics;\n"
    "import edu.wpi.first.math.geometry.Translation2d;\n"
    "public class MecanumDriveKinematics { public MecanumDriveKinematics(Translation2d a, "
    "Translation2d b, Translation2d c, Translation2d d) {} }\n",
}


def _javac_run(tmp_path: Path, sources: dict, main_class: str) -> str:
    """Compile ``sources`` (path → text) with WPILib stubs, run ``main_class``; its stdout."""
    javac, java = shutil.which("javac"), shutil.which("java")
    if javac is None or java is None:
        pytest.skip("no JDK (javac) on this machine")
    files = []
    for rel, text in {**_STUBS, **sources}.items():
        path = tmp_path / "src" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        files.append(str(path))
    out = tmp_path / "classes"
    subprocess.run(
        [javac, "-encoding", "UTF-8", "-d", str(out), *files],
        check=True,
        capture_output=True,
        timeout=120,
    )
    run = subprocess.run(
        [java, "-cp", str(out), main_class],
        capture_output=True,
        text=True,
        timeout=60,
        encoding="utf-8",
    )
    assert run.returncode == 0, (run.returncode, run.stderr)
    return run.stdout


def test_exported_java_compiles_and_runs_nothing_from_any_hostile_name(tmp_path):
    """One package per name: each class is loaded (its static initialisers run) and must not
    exit; every constant keeps its value."""
    sources, loads = {}, []
    for i, name in enumerate(HOSTILE):
        java = to_wpilib_mecanum(_robot(name)).to_java()
        assert all(line.isprintable() for line in java.splitlines())
        sources[f"p{i}/MecanumConstants.java"] = f"package p{i};\n" + java
        loads.append(f"System.out.println(p{i}.MecanumConstants.kFrontLeftMetersPerRadian);")
    sources["Main.java"] = (
        "public class Main { public static void main(String[] a) { " + " ".join(loads) + " } }\n"
    )
    out = _javac_run(tmp_path, sources, "Main")
    assert out.split() == ["0.05"] * len(HOSTILE)


def _random_texts(n: int, seed: int = 25) -> list[str]:
    """``n`` texts of random code points (no surrogates), control characters and backslash-u
    sequences well represented: one javac run checks them all."""
    rng = random.Random(seed)
    pool = ["\\", "u", "000a", '"', "\n", "\r", "\x00", "\x1b", "\u2028", "\x7f", "\x85"]
    texts = []
    for _ in range(n):
        parts = []
        for _ in range(rng.randrange(1, 12)):
            if rng.random() < 0.5:
                parts.append(rng.choice(pool))
            else:
                c = rng.randrange(0x110000)
                parts.append(chr(c) if not 0xD800 <= c < 0xE000 else "x")
        texts.append("".join(parts))
    return texts


def test_java_string_literals_hold_exactly_the_text(tmp_path):
    """javac reads ``java_string(t)`` back as ``t``, code point for code point."""
    texts = _random_texts(300) + HOSTILE
    fields = "\n".join(
        f"  static final String S{i} = {java_string(t)};" for i, t in enumerate(texts)
    )
    prints = " ".join(f"dump(S{i});" for i in range(len(texts)))
    main_java = (
        "public class Main {\n" + fields + "\n"
        "  static void dump(String s) { StringBuilder b = new StringBuilder(\"[\");\n"
        "    s.codePoints().forEach(c -> b.append(c).append(','));\n"
        "    System.out.println(b.append(']')); }\n"
        "  public static void main(String[] a) { " + prints + " } }\n"
    )
    out = _javac_run(tmp_path, {"Main.java": main_java}, "Main")
    got = [[int(c) for c in line.strip("[]").split(",") if c] for line in out.splitlines()]
    assert got == [[ord(c) for c in t] for t in texts]


@given(CODEPOINT_TEXT)
def test_java_comments_never_end_and_never_hold_a_unicode_escape(text):
    c = java_comment(text)
    assert c.isprintable() and "*/" not in c
    # javac reads \u as an escape only after an even number of backslashes: every run of
    # backslashes here has even length, so the one before a "u" is always escaped itself
    assert "\\" not in c.replace("\\\\", ""), c


# --------------------------------------------------------------------------------- Python
def test_exported_python_runs_nothing_from_any_hostile_name():
    pytest.importorskip("wpimath")
    for name in HOSTILE:
        code = to_wpilib_mecanum(_robot(name)).to_python()
        namespace: dict = {}
        exec(compile(code, "<export>", "exec"), namespace)
        assert "INJECTED" not in namespace
        assert namespace["METERS_PER_RADIAN"] == (0.05, 0.05, 0.05, 0.05)


@given(CODEPOINT_TEXT)
def test_python_comments_and_strings_hold_any_text(text):
    tree = ast.parse(f"# {python_comment(text)}\nX = {python_string(text)}\n")
    assert [type(n) for n in tree.body] == [ast.Assign]
    assert ast.literal_eval(python_string(text)) == text


# ----------------------------------------------------------------------------------- YAML
@given(CODEPOINT_TEXT)
def test_yaml_strings_and_comments_read_back_exactly(text):
    doc = f"# {yaml_comment(text)}\nname: {yaml_string(text)}\n"
    assert yaml.safe_load(doc) == {"name": text}
    if text.isprintable():
        assert parse_yaml(doc) == {"name": text}


def test_a_lone_surrogate_becomes_a_replacement_character():
    assert yaml.safe_load(yaml_string("a\ud800b")) == "a\ufffdb"


@pytest.mark.parametrize("name", [n for n in HOSTILE if n.isprintable()])
def test_robot_files_keep_printable_hostile_names(tmp_path, name):
    path = tmp_path / "r.yaml"
    path.write_text(robot_to_yaml(_robot(name), comments=["from x\nwheels: []"]), encoding="utf-8")
    assert load_robot(path).name == name


@pytest.mark.parametrize("name", HOSTILE)
def test_ros2_parameter_files_keep_hostile_names_as_values(name):
    joints = [f"{name}{i}" for i in range(4)] if name.isprintable() else None
    text = to_ros2_control(_robot("r"), joint_names=joints, source_name=name).to_yaml()
    assert all(line.isprintable() for line in text.splitlines())
    assert text.splitlines()[0].startswith("# mecanum_drive_controller")
    data = yaml.safe_load(text)
    assert set(data) == {"controller_manager", "mecanum_drive_controller"}
    if joints is not None:
        params = data["mecanum_drive_controller"]["ros__parameters"]
        assert sorted(v for k, v in params.items() if k.endswith("command_joint_name")) == sorted(
            joints
        )


def test_the_json_form_is_strict_and_keeps_the_name():
    for name in HOSTILE:
        text = to_wpilib_mecanum(_robot(name)).to_json()
        assert text.isascii()
        assert json.loads(text)["robot"] == name


# -------------------------------------------------------------------------------------- C
C_HOSTILE = HOSTILE + [
    "x *\\ int evil_injected = 1; /* ",
    "x ???/\nint evil_injected = 1;",
    "x *\\\\/ int evil_injected = 1;",
    "x \\\nint evil_injected = 1;",
]


@given(CODEPOINT_TEXT)
def test_c_comments_hold_no_comment_end_backslash_or_trigraph(text):
    c = c_comment(text)
    assert all(32 <= ord(ch) < 127 for ch in c)
    assert not any(s in c for s in ("*/", "/*", "??", "\\"))


@pytest.mark.parametrize("name", C_HOSTILE)
def test_exported_c_of_a_hostile_name_keeps_it_in_comments(tmp_path, name):
    """The preprocessor strips the comments: nothing of the name may be left, and the files
    compile with every warning an error (``-Wcomment`` included)."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    from omnikin.interop.c_export import to_c

    code = to_c(Robot(presets.three_omni().wheels, name=name), source_name=name)
    for rel, text in code.files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text, encoding="utf-8")
    for rel in ("omnikin.h", "omnikin.c"):
        pre = subprocess.run(
            [cc, "-std=c99", "-E", "-P", "-I", str(tmp_path), str(tmp_path / rel)],
            check=True,
            capture_output=True,
            text=True,
            timeout=60,
        ).stdout
        assert not any(w in pre for w in ("evil_injected", "System", "INJECTED", "owned")), rel
    subprocess.run(
        [
            cc,
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-fsyntax-only",
            str(tmp_path / "omnikin.c"),
        ],
        check=True,
        capture_output=True,
        timeout=60,
    )


# ------------------------------------------------------------------------------------ XML
@given(CODEPOINT_TEXT)
def test_xml_attributes_parse_and_hold_the_printable_text(text):
    import xml.etree.ElementTree as ET

    assert ET.fromstring(f"<m a={xml_attribute(text)}/>").get("a") == printable(text)


@pytest.mark.parametrize("name", HOSTILE)
def test_mujoco_models_of_hostile_names_are_well_formed_xml(name):
    import xml.etree.ElementTree as ET

    from omnikin.physics.model import build_model

    root = ET.fromstring(build_model(_robot(name), 8))
    assert root.tag == "mujoco" and root.get("model") == printable(name)


# ------------------------------------------------------------------------- the CLI, end to end
def test_export_wpilib_java_of_a_robot_file_with_a_unicode_escape_name(tmp_path, capsys):
    robot = tmp_path / "r.yaml"
    robot.write_text(
        MECANUM.read_text().replace(
            "name: four-mecanum", "name: 'x\\u000a static { System.exit(3); } //'"
        )
    )
    assert "\\u000a" in load_robot(robot).name
    assert main(["export", "wpilib", str(robot), "--format", "java"]) == 0
    java = capsys.readouterr().out
    out = _javac_run(
        tmp_path,
        {
            "p/MecanumConstants.java": "package p;\n" + java,
            "Main.java": "public class Main { public static void main("
            "String[] a) { System.out.println(p.MecanumConstants"
            ".kRearRightMetersPerRadian); } }\n",
        },
        "Main",
    )
    assert out.strip() == "0.05"


def test_swerve_wpilib_export_escapes_the_name():
    """The swerve export (SwerveDriveKinematics) goes through the same per-language escaping."""
    from omnikin.interop.wpilib_swerve import to_wpilib_swerve
    from omnikin.kinematics.swerve import SwerveModule, SwerveRobot

    robot = SwerveRobot(
        [SwerveModule(x, y, 0.05) for x, y in ((0.3, 0.3), (0.3, -0.3), (-0.3, 0.3), (-0.3, -0.3))],
        name="x\\u000a static { System.exit(3); } //\nimport os",
    )
    form = to_wpilib_swerve(robot)
    java = form.to_java()
    assert "\\\\u000a" in java and "\nimport os" not in java
    assert all(
        line.startswith(("//", "import", "public", "  ", "}", "")) for line in java.splitlines()
    )
    py = form.to_python()
    assert "\nimport os" not in py
    assert '"NaN"' not in form.to_json() and "NaN" not in form.to_json()
