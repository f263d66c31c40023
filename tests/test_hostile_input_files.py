"""Hostile and broken robot and scenario files (docs/hardening.md, Files): each class of bad
input through ``check`` (text and ``--json``), ``simulate`` and ``animate``, as a scenario and as
the robot file a scenario names, gives exit 2, one line and nothing written; the pure-Python YAML
fallback refuses the same."""

from __future__ import annotations

import re
import time

import pytest
import yaml
from hostile_cli import (
    HANG_GUARD,
    ROOT,
    TRI,
    alias_bomb,
    assert_refused,
    flow_list,
    scenario_text,
    write,
)

from omnikin import ConfigError
from omnikin.files import MAX_FILE_BYTES, MAX_NESTING, MAX_NODES
from omnikin.formats.robot_file import MAX_WHEELS, robot_from_mapping

# ===================================================================== 1. files, per class
#: Robot files: id → (content, what the message says after "<file>: ").
ROBOT_FILES = {
    "over-size-limit": (
        TRI + "#" * MAX_FILE_BYTES + "\n",
        rf"file is {len(TRI) + MAX_FILE_BYTES + 1} bytes; the limit is "
        rf"{MAX_FILE_BYTES} bytes$",
    ),
    "alias": (
        "wheels:\n  - &w {x: 0.3, y: 0, alpha_deg: 90, beta_deg: 0, radius: 0.05}\n"
        "  - *w\n  - *w\n",
        r"line 3, column 5: aliases \(\*w\) are not accepted",
    ),
    "alias-bomb": (alias_bomb(), r"line 2, column 10: aliases \(\*a0\) are not accepted"),
    "merge-key": (
        "<<: {name: x}\n" + TRI,
        r"line 1, .*constructor for the tag "
        r"'tag:yaml\.org,2002:merge'",
    ),
    "python-object-tag": (
        "name: !!python/object/apply:os.system ['echo pwned']\n" + TRI,
        r"line 1, column 7: the tag 'tag:yaml\.org,2002:python/object/apply:"
        r"os\.system' is not accepted: files are plain data",
    ),
    "python-name-tag": (
        "name: !!python/name:os.system\n" + TRI,
        r"line 1, .*the tag .*python/name:os\.system' is not accepted",
    ),
    "set-tag": ("name: !!set {a: null}\n" + TRI, r"line 1, .*the tag .*set' is not accepted"),
    "local-tag": ("name: !robot x\n" + TRI, r"line 1, .*the tag '!robot' is not accepted"),
    "tag-directive": (
        "%TAG !e! tag:evil.example,2000:\n---\nname: !e!x 1\n" + TRI,
        r"line 3, .*the tag 'tag:evil\.example,2000:x' is not accepted",
    ),
    "deep-nesting": (
        "name: " + "[" * (MAX_NESTING + 8) + "]" * (MAX_NESTING + 8) + "\n" + TRI,
        rf"line 1, column \d+: nesting deeper than {MAX_NESTING} levels",
    ),
    "very-deep-nesting": ("name: " + "[" * 400_000 + "\n", r"line 1, column \d+: .*nesting"),
    "non-utf8": (b"name: caf\xe9\n" + TRI.encode(), r"not UTF-8 text \(invalid byte at offset 9\)"),
    "utf16": ("\ufeff" + TRI).encode("utf-16-le"),
    "nul-byte": ("name: a\x00b\n" + TRI, r"character #x0000 at offset 7 is not accepted"),
    "multiple-documents": (
        TRI + "---\n" + TRI,
        r"line 5, column 1: expected a single document "
        r"in the stream but found another document$",
    ),
    "not-yaml": ("wheels: [\n", r"line 2, column 1: "),
    "duplicate-key": (
        TRI + "wheels: []\n",
        r"line 5, column 1: duplicate key 'wheels' \(first "
        r"at line 1\)",
    ),
    "boolean-for-number": (
        TRI.replace("radius: 0.05}", "radius: yes}", 1),
        r"wheels\[0\]\.radius = True: must be a number$",
    ),
    "string-for-number": (
        TRI.replace("x: 0.3", "x: '0.3'"),
        r"wheels\[0\]\.x = a string of 3 characters: must be a number$",
    ),
    "octal-looking-number": (
        TRI.replace("x: 0.3", "x: 017"),
        r"wheels\[0\]\.x = a string of 3 characters: must be a number$",
    ),
    "sexagesimal-number": (
        TRI.replace("alpha_deg: 90", "alpha_deg: 1:30"),
        r"wheels\[0\]\.alpha_deg = a string of 4 characters: must be a number$",
    ),
    "null-for-number": (
        TRI.replace("y: 0.0", "y: null"),
        r"wheels\[0\]\.y = None: must be a "
        r"number$",
    ),
    "overflowing-float": (
        TRI.replace("x: 0.3", "x: 1e400"),
        r"wheels\[0\]\.x = inf: must be a finite number$",
    ),
    "nan": (TRI.replace("x: 0.3", "x: .nan"), r"wheels\[0\]\.x = nan: must be a finite number$"),
    "huge-integer": (
        TRI.replace("x: 0.3", "x: 1" + "0" * 400),
        r"wheels\[0\]\.x = 1000.*: must be a finite number of sensible size$",
    ),
    "absurd-distance": (
        TRI.replace("x: 0.3", "x: 1e6"),
        r"wheels\[0\]\.x = 1000000\.0: must be at most 1000 in magnitude$",
    ),
    "negative-radius": (
        TRI.replace("radius: 0.05}", "radius: -0.05}", 1),
        r"wheels\[0\]\.radius = -0\.05: must be > 0$",
    ),
    "ten-thousand-wheels": (
        "wheels:\n" + "- {}\n" * 10_000,
        rf"wheels: has 10000 entries; at most {MAX_WHEELS} are accepted$",
    ),
    "half-a-million-entries": (
        flow_list((MAX_FILE_BYTES - 20) // 2),
        rf"line 1, column \d+: more than {MAX_NODES} values",
    ),
    "mapping-for-list": (
        "wheels: {front: {x: 0.3}}\n",
        r"wheels = a mapping of 1 key: must be a list$",
    ),
    "list-for-mapping": (
        "wheels:\n  - [0.3, 0, 90, 0, 0.05]\n  - [0, 0, 0, 0, 0]\n  - [1, 1, 1, 1, 1]\n",
        r"wheels\[0\] = a list of 5 entries: must be a mapping",
    ),
    "top-level-list": (
        "- " + TRI.replace("\n", "\n  "),
        r"not a robot file: .*\(it is a list of 1 entry\)$",
    ),
    "top-level-scalar": ("42\n", r"not a robot file: .*\(it is 42\)$"),
    "empty": ("", r"not a robot file: .*\(it is None\)$"),
    "escape-codes-in-name": (
        'name: "\\e]0;owned\\a\\e[2J"\n' + TRI,
        r"name = '\\x1b\]0;owned\\x07\\x1b\[2J': must be printable text",
    ),
    "escape-codes-in-key": ('"\\e[2Jboom": 1\n' + TRI, r"'\\x1b\[2Jboom': unknown key"),
    "lone-surrogate": ('name: "\\ud800"\n' + TRI, r"line 1, .*invalid Unicode character"),
    "degenerate-robot": (
        TRI.replace("alpha_deg: 90", "alpha_deg: 0")
        .replace("alpha_deg: -150", "alpha_deg: 120")
        .replace("alpha_deg: -30", "alpha_deg: -120"),
        r"robot is not omnidirectional",
    ),
}
ROBOT_FILES["utf16"] = (ROBOT_FILES["utf16"], r"not UTF-8 text \(invalid byte at offset 0\)")


@pytest.mark.parametrize("as_json", [False, True], ids=["text", "json"])
@pytest.mark.parametrize("content, match", ROBOT_FILES.values(), ids=ROBOT_FILES.keys())
def test_hostile_robot_file_check(tmp_path, capsys, content, match, as_json):
    path = write(tmp_path / "robot.yaml", content)
    start = time.perf_counter()
    assert_refused(
        capsys,
        ["check", path, *(["--json"] if as_json else [])],
        re.escape(str(path)) + ": " + match,
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


@pytest.mark.parametrize("command", ["simulate", "animate"])
@pytest.mark.parametrize("content, match", ROBOT_FILES.values(), ids=ROBOT_FILES.keys())
def test_hostile_robot_file_named_by_a_scenario(tmp_path, capsys, content, match, command):
    robot = write(tmp_path / "robots" / "robot.yaml", content)
    scenario = write(tmp_path / "s.yaml", scenario_text(robot="robots/robot.yaml"))
    out = tmp_path / "out"
    target = ["--out", out] if command == "simulate" else ["--out", out / "s.gif"]
    start = time.perf_counter()
    assert_refused(
        capsys,
        [command, scenario, *target],
        re.escape(f"{scenario}: robot: {robot}: ") + match,
        out=out,
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


#: Scenario files: id → (content, what the message says after "<file>: ").
SCENARIO_FILES = {
    "over-size-limit": (
        scenario_text() + "#" * MAX_FILE_BYTES,
        rf"file is \d+ bytes; the limit is {MAX_FILE_BYTES} bytes$",
    ),
    "alias-bomb": (alias_bomb(), r"line 2, column 10: aliases \(\*a0\) are not accepted"),
    "python-tag": (
        "duration: !!python/object/apply:time.sleep [100]\n",
        r"line 1, .*python/object/apply:time\.sleep' is not accepted",
    ),
    "deep-nesting": (
        "robot: " + "{a: " * 100 + "1" + "}" * 100 + "\n",
        rf"line 1, column \d+: nesting deeper than {MAX_NESTING} levels",
    ),
    "non-utf8": (b"name: \xff\n" + scenario_text().encode(), r"not UTF-8 text"),
    "duplicate-key": (
        scenario_text() + "dt: 0.001\n",
        r"line \d+, column 1: duplicate key "
        r"'dt' \(first at line \d+\)",
    ),
    "negative-duration": (scenario_text(duration=-12), r"duration = -12: must be > 0$"),
    "zero-dt": (scenario_text(dt=0), r"dt = 0: must be > 0$"),
    "dt-longer-than-duration": (
        scenario_text(dt=5),
        r"dt = 5: must not exceed duration "
        r"\(2 s\)$",
    ),
    "overflowing-duration": (
        scenario_text().replace("duration: 2", "duration: 1e400"),
        r"duration = inf: must be a finite number$",
    ),
    "nan-dt": (
        scenario_text().replace("dt: 0.01", "dt: .nan"),
        r"dt = nan: must be a finite "
        r"number$",
    ),
    "absurd-duration": (
        scenario_text(duration=1e7),
        r"duration = 10000000\.0: must be at most "
        r"1e\+06 in magnitude$",
    ),
    "too-many-steps": (
        scenario_text(duration=1e5, dt=1e-5),
        r"dt: duration/dt = 1e\+10 steps; at most 10000000 are allowed",
    ),
    "boolean-gain": (
        scenario_text(controller={"type": "exponential", "gain": True}),
        r"controller\.gain = True: must be a number$",
    ),
    "string-gain": (
        scenario_text(controller={"type": "exponential", "gain": "fast"}),
        r"controller\.gain = a string of 4 characters: must be a number$",
    ),
    "absurd-gain": (
        scenario_text(controller={"type": "exponential", "gain": 1e9}),
        r"controller\.gain = 1000000000\.0: must be at most 1e\+06 in magnitude$",
    ),
    "list-for-controller": (
        scenario_text(controller=["exponential", 0.8]),
        r"controller = a list of 2 entries: must be a mapping",
    ),
    "list-for-pose": (
        scenario_text(initial_pose=[0, 0, 0]),
        r"initial_pose = a list of 3 entries: must be a mapping",
    ),
    "mapping-for-duration": (
        scenario_text(duration={"seconds": 2}),
        r"duration = a mapping of 1 key: must be a number$",
    ),
    "list-for-target": (
        scenario_text(target=[1, 2]),
        r"target = a list of 2 entries: must be a mapping with a 'type' key",
    ),
    "zero-wheel-limit": (
        scenario_text(wheel_speed_limit=0),
        r"wheel_speed_limit = 0: must be "
        r"> 0$",
    ),
    "infinite-wheel-limit": (
        scenario_text().replace("dt: 0.01", "dt: 0.01\nwheel_speed_limit: .inf"),
        r"wheel_speed_limit = inf: must be a finite number$",
    ),
    "negative-motor-lag": (
        scenario_text(motor_time_constant=-0.05),
        r"motor_time_constant = -0\.05: must be > 0$",
    ),
    "number-for-integrator": (scenario_text(integrator=4), r"integrator = 4: must be a string$"),
    "absurd-target": (
        scenario_text(target={"type": "static", "x": 1e300, "y": 0}),
        r"target\.x = 1e\+300: must be at most 1e\+06 in magnitude$",
    ),
    "hundred-wheels-inline": (
        scenario_text(robot={"wheels": [{} for _ in range(100)]}),
        rf"robot\.wheels: has 100 entries; at most {MAX_WHEELS} are "
        rf"accepted$",
    ),
    "escape-codes-in-robot-path": (
        scenario_text(robot="\x1b]0;owned\x07.yaml"),
        r"robot = '\\x1b\]0;owned\\x07\.yaml': must be printable",
    ),
    "robot-path-is-a-device": (
        scenario_text(robot="/dev/zero"),
        r"robot: /dev/zero: not a regular file$",
    ),
    "robot-path-is-a-folder": (scenario_text(robot="."), r"robot: .*: not a regular file$"),
    "robot-path-missing": (
        scenario_text(robot="nowhere.yaml"),
        r"robot: .*nowhere\.yaml: cannot read: No such file or directory$",
    ),
}


@pytest.mark.parametrize("command", ["simulate", "animate"])
@pytest.mark.parametrize("content, match", SCENARIO_FILES.values(), ids=SCENARIO_FILES.keys())
def test_hostile_scenario_file(tmp_path, capsys, content, match, command):
    scenario = write(tmp_path / "s.yaml", content)
    out = tmp_path / "out"
    target = ["--out", out] if command == "simulate" else ["--out", out / "s.gif"]
    start = time.perf_counter()
    assert_refused(
        capsys, [command, scenario, *target], re.escape(str(scenario)) + ": " + match, out=out
    )
    assert time.perf_counter() - start < 1.0 * HANG_GUARD


_PARITY = {
    k: ROBOT_FILES[k][0]
    for k in (
        "alias",
        "alias-bomb",
        "python-object-tag",
        "local-tag",
        "deep-nesting",
        "duplicate-key",
        "multiple-documents",
        "not-yaml",
        "half-a-million-entries",
    )
}


@pytest.mark.parametrize("text", _PARITY.values(), ids=_PARITY.keys())
def test_the_pure_python_fallback_refuses_the_same(text):
    """Without libyaml the same checks run on PyYAML's own events."""
    from omnikin import files

    for loader in (files._StrictCLoader, files._StrictLoader):
        with pytest.raises(yaml.MarkedYAMLError) as info:
            yaml.load(text, Loader=loader)
        assert info.value.problem_mark is not None


def test_the_pure_python_fallback_reads_the_examples_the_same():
    from omnikin import files

    for path in sorted((ROOT / "examples").rglob("*.yaml")):
        text = path.read_text()
        assert yaml.load(text, Loader=files._StrictLoader) == yaml.load(
            text, Loader=files._StrictCLoader
        ), path


def test_a_million_wheels_through_the_library_is_refused_quickly():
    wheel = {"x": 0.3, "y": 0.0, "alpha_deg": 90, "beta_deg": 0, "radius": 0.05}
    start = time.perf_counter()
    with pytest.raises(
        ConfigError,
        match=rf"^<robot>: wheels: has 1000000 entries; at most "
        rf"{MAX_WHEELS} are accepted$",
    ):
        robot_from_mapping({"wheels": [wheel] * 1_000_000})
    assert time.perf_counter() - start < 0.1 * HANG_GUARD
