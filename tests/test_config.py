"""Robot files: the examples, the ``preset:`` form, and errors that name the file, the wheel, the
field, the value and what was expected — plus the YAML reader's refusals (omnikin.files)."""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from omnikin import (
    ConfigError,
    GeometryError,
    OmnikinError,
    load_robot,
    presets,
    robot_from_mapping,
)
from omnikin.formats.robot_file import MAX_WHEELS
from omnikin.files import MAX_FILE_BYTES, MAX_NESTING, parse_yaml, read_yaml

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "robots"
EXAMPLE_FILES = sorted(
    p for p in EXAMPLES.glob("*.yaml") if not p.stem.startswith("swerve")
)  # swerve: test_swerve_cli

GOOD_WHEELS = """\
wheels:
  - {x: 0.25, y: 0.1, alpha_deg: 0, beta_deg: -45, radius: 0.05}
  - {x: -0.25, y: 0.1, alpha_deg: 0, beta_deg: 45, radius: 0.05}
  - {x: -0.25, y: -0.1, alpha_deg: 0, beta_deg: -45, radius: 0.05}
  - {x: 0.25, y: -0.1, alpha_deg: 0, beta_deg: 45, radius: 0.05}
"""


def _write(tmp_path: Path, text: str | bytes, name: str = "robot.yaml") -> Path:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text, encoding="utf-8")
    return p


def _wheels(*entries: str, head: str = "") -> str:
    return head + "wheels:\n" + "".join(f"  - {{{e}}}\n" for e in entries)


W_OK = (
    "x: 0.3, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05",
    "x: -0.15, y: 0.26, alpha_deg: -150, beta_deg: 0, radius: 0.05",
    "x: -0.15, y: -0.26, alpha_deg: -30, beta_deg: 0, radius: 0.05",
)


def _with(i: int, entry: str) -> tuple[str, ...]:
    out = list(W_OK)
    out[i] = entry
    return tuple(out)


# ------------------------------------------------------------------------------ examples
def test_there_are_examples():
    assert {p.name for p in EXAMPLE_FILES} >= {
        "three_omni.yaml",
        "four_mecanum.yaml",
        "six_omni.yaml",
        "mixed_hybrid.yaml",
        "five_omni_irregular.yaml",
    }


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=[p.stem for p in EXAMPLE_FILES])
def test_every_example_loads_cleanly(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot = load_robot(path)
    assert robot.rank == 3
    assert robot.is_controllable()
    assert robot.name


@pytest.mark.parametrize("stem", ["three_omni", "four_mecanum", "six_omni"])
def test_example_matches_preset(stem):
    robot = load_robot(EXAMPLES / f"{stem}.yaml")
    preset = presets.PRESETS[stem]()
    assert robot.name == preset.name
    assert robot.n_wheels == preset.n_wheels
    for a, b in zip(robot.wheels, preset.wheels):
        assert (a.x, a.y, a.alpha, a.beta, a.radius) == pytest.approx(
            (b.x, b.y, b.alpha, b.beta, b.radius), abs=1e-12
        )
    np.testing.assert_allclose(
        robot.body_jacobian,
        preset.body_jacobian,
        rtol=0,
        atol=1e-12 * np.abs(preset.body_jacobian).max(),
    )


def test_mixed_and_irregular_examples_keep_per_wheel_radii():
    hybrid = load_robot(EXAMPLES / "mixed_hybrid.yaml")
    assert [w.kind for w in hybrid.wheels] == ["mecanum", "omni", "omni", "mecanum"]
    np.testing.assert_array_equal(hybrid.radii, [0.05, 0.04, 0.04, 0.05])
    five = load_robot(EXAMPLES / "five_omni_irregular.yaml")
    np.testing.assert_array_equal(five.radii, [0.05, 0.045, 0.05, 0.06, 0.05])


# --------------------------------------------------------------------------- valid forms
@pytest.mark.parametrize("stem", ["three_omni", "four_mecanum", "six_omni"])
def test_preset_form(tmp_path, stem):
    robot = load_robot(_write(tmp_path, f"preset: {stem}\n"))
    assert robot == presets.PRESETS[stem]()
    assert robot.name == presets.PRESETS[stem]().name


def test_preset_form_with_parameters_and_name(tmp_path):
    p = _write(tmp_path, "preset: four_mecanum\nl1: 0.3\nl2: 0.2\nradius: 0.076\nname: big\n")
    robot = load_robot(p)
    assert robot == presets.four_mecanum(l1=0.3, l2=0.2, radius=0.076)
    assert robot.name == "big"


def test_alpha_rad_equals_alpha_deg(tmp_path):
    rad = _wheels(*[e.replace("alpha_deg: 90", f"alpha_rad: {math.pi / 2!r}") for e in W_OK])
    a = load_robot(_write(tmp_path, rad, "rad.yaml"))
    b = load_robot(_write(tmp_path, _wheels(*W_OK), "deg.yaml"))
    assert a.wheels[0].alpha == pytest.approx(b.wheels[0].alpha, abs=1e-15)


def test_robot_from_mapping_without_a_file():
    data = {
        "name": "tri",
        "wheels": [
            {"x": 0.3, "y": 0.0, "alpha_deg": 90, "beta_deg": 0, "radius": 0.05},
            {"x": -0.15, "y": 0.26, "alpha_deg": -150, "beta_rad": 0.0, "radius": 0.05},
            {"x": -0.15, "y": -0.26, "alpha_rad": -math.pi / 6, "beta_deg": 0, "radius": 0.05},
        ],
    }
    robot = robot_from_mapping(data)
    assert robot.name == "tri" and robot.n_wheels == 3
    data["wheels"][1]["radius"] = -1
    with pytest.raises(ConfigError, match=r"^<robot>: wheels\[1\]\.radius = -1: must be > 0$"):
        robot_from_mapping(data)


# ---------------------------------------------------------------------- schema errors
SCHEMA_ERRORS = {
    "missing-key": (
        _wheels(*_with(1, "x: -0.15, y: 0.26, alpha_deg: -150, beta_deg: 0")),
        ConfigError,
        r"wheels\[1\]: missing required key 'radius'",
    ),
    "unknown-wheel-key": (
        _wheels(*_with(2, W_OK[2] + ", z: 0.1")),
        ConfigError,
        r"wheels\[2\]\.z: unknown key; expected one of: alpha_deg, alpha_rad, "
        r"beta_deg, beta_rad, radius, x, y",
    ),
    "unknown-top-key": (
        _wheels(*W_OK, head="colour: red\n"),
        ConfigError,
        r"colour: unknown key; expected one of: counts_per_revolution, drivetrain, "
        r"name, tracker, wheels",
    ),
    "both-alpha": (
        _wheels(*_with(0, W_OK[0] + ", alpha_rad: 1.5")),
        ConfigError,
        r"wheels\[0\]: give alpha_deg or alpha_rad, not both",
    ),
    "neither-alpha": (
        _wheels(*_with(1, "x: -0.15, y: 0.26, beta_deg: 0, radius: 0.05")),
        ConfigError,
        r"wheels\[1\]: missing required key alpha_deg \(or alpha_rad\)",
    ),
    "neither-beta": (
        _wheels(*_with(2, "x: -0.15, y: -0.26, alpha_deg: -30, radius: 0.05")),
        ConfigError,
        r"wheels\[2\]: missing required key beta_deg \(or beta_rad\)",
    ),
    "boolean-radius": (
        _wheels(*_with(2, W_OK[2].replace("radius: 0.05", "radius: true"))),
        ConfigError,
        r"wheels\[2\]\.radius = True: must be a number",
    ),
    "string-x": (
        _wheels(*_with(0, W_OK[0].replace("x: 0.3", "x: '0.3'"))),
        ConfigError,
        r"wheels\[0\]\.x = a string of 3 characters: must be a number",
    ),
    "null-y": (
        _wheels(*_with(1, W_OK[1].replace("y: 0.26", "y: null"))),
        ConfigError,
        r"wheels\[1\]\.y = None: must be a number",
    ),
    "string-angle": (
        _wheels(*_with(1, W_OK[1].replace("alpha_deg: -150", "alpha_deg: west"))),
        ConfigError,
        r"wheels\[1\]\.alpha_deg = a string of 4 characters: "
        r"must be a number",
    ),
    "nan-x": (
        _wheels(*_with(0, W_OK[0].replace("x: 0.3", "x: .nan"))),
        ConfigError,
        r"wheels\[0\]\.x = nan: must be a finite number",
    ),
    "inf-radius": (
        _wheels(*_with(0, W_OK[0].replace("radius: 0.05", "radius: .inf"))),
        ConfigError,
        r"wheels\[0\]\.radius = inf: must be a finite number",
    ),
    "huge-int": (
        _wheels(*_with(0, W_OK[0].replace("x: 0.3", "x: 1" + "0" * 400))),
        ConfigError,
        r"wheels\[0\]\.x = 1000.*: must be a finite number of sensible size",
    ),
    "far-away-wheel": (
        _wheels(*_with(0, W_OK[0].replace("x: 0.3", "x: 5000"))),
        ConfigError,
        r"wheels\[0\]\.x = 5000: must be at most 1000 in magnitude",
    ),
    "negative-radius": (
        _wheels(*_with(1, W_OK[1].replace("radius: 0.05", "radius: -0.05"))),
        ConfigError,
        r"wheels\[1\]\.radius = -0\.05: must be > 0",
    ),
    "zero-radius": (
        _wheels(*_with(1, W_OK[1].replace("radius: 0.05", "radius: 0"))),
        ConfigError,
        r"wheels\[1\]\.radius = 0: must be > 0",
    ),
    "beta-90": (
        _wheels(*_with(0, W_OK[0].replace("beta_deg: 0", "beta_deg: 90"))),
        GeometryError,
        r"wheels\[0\]: beta = 1\.57079.* rad \(90 deg\): must lie strictly between -90 "
        r"and 90 deg",
    ),
    "beta-near-minus-90": (
        _wheels(*_with(2, W_OK[2].replace("beta_deg: 0", "beta_deg: -89.99999"))),
        GeometryError,
        r"wheels\[2\]: beta = -1\.57079615\d* rad \(-90 deg\): "
        r"must lie strictly between",
    ),
    "two-wheels": (
        _wheels(*W_OK[:2]),
        ConfigError,
        r"wheels = a list of 2 entries: must have at least 3 entries, has 2",
    ),
    "no-wheels": (
        "wheels: []\n",
        ConfigError,
        r"wheels = a list of 0 entries: must have at least 3 entries",
    ),
    "too-many-wheels": (
        _wheels(
            *[
                f"x: {0.01 * k}, y: 0, alpha_deg: 90, beta_deg: 0, radius: 0.05"
                for k in range(MAX_WHEELS + 1)
            ]
        ),
        ConfigError,
        rf"wheels: has {MAX_WHEELS + 1} entries; at most "
        rf"{MAX_WHEELS} are accepted",
    ),
    "mapping-for-list": (
        "wheels:\n  front: {x: 0.3, y: 0, alpha_deg: 90, beta_deg: 0, radius: 0.05}\n",
        ConfigError,
        r"wheels = a mapping of \d keys?: must be a list",
    ),
    "scalar-wheel": (
        _wheels(*W_OK[:2]) + "  - 0.3\n",
        ConfigError,
        r"wheels\[2\] = 0\.3: must be a mapping \(key: value\)",
    ),
    "list-at-top": (
        "- {x: 0, y: 0}\n",
        ConfigError,
        r"not a robot file: .*\(it is a list of "
        r"1 entry\)$",
    ),
    "empty-file": ("", ConfigError, r"not a robot file: .*\(it is None\)$"),
    "no-wheels-key": (
        "name: nothing\n",
        ConfigError,
        r"not a robot file: expected a mapping "
        r"with a 'wheels' list or a 'preset'",
    ),
    "name-not-string": (
        _wheels(*W_OK, head="name: 5\n"),
        ConfigError,
        r"name = 5: must be a string",
    ),
    "unknown-preset": (
        "preset: five_omni\n",
        ConfigError,
        r"preset = 'five_omni': must be one of: three_omni, four_mecanum, "
        r"six_omni",
    ),
    "preset-bad-parameter": (
        "preset: three_omni\nl: -0.5\n",
        ConfigError,
        r"l = -0\.5: must be > 0",
    ),
    "preset-boolean-parameter": (
        "preset: six_omni\nradius: yes\n",
        ConfigError,
        r"radius = True: must be a number",
    ),
    "preset-unknown-parameter": (
        "preset: three_omni\nl1: 0.2\n",
        ConfigError,
        r"l1: unknown key; expected one of: counts_per_revolution, drivetrain, "
        r"l, name, preset, radius, tracker",
    ),
    "preset-and-wheels": (
        "preset: three_omni\n" + _wheels(*W_OK),
        ConfigError,
        r"wheels: unknown key",
    ),
    # a valid file describing an impossible robot
    "degenerate-same-handed": (
        GOOD_WHEELS.replace("beta_deg: -45", "beta_deg: 45"),
        GeometryError,
        r"robot is not omnidirectional \(rank G = 2 < 3\): "
        r"it cannot translate along",
    ),
    "degenerate-radial": (
        _wheels(
            "x: 0.3, y: 0, alpha_deg: 0, beta_deg: 0, radius: 0.05",
            "x: 0, y: 0.3, alpha_deg: 90, beta_deg: 0, radius: 0.05",
            "x: -0.3, y: 0, alpha_deg: 180, beta_deg: 0, radius: 0.05",
        ),
        GeometryError,
        r"robot is not omnidirectional .*: it cannot rotate in place",
    ),
    "coincident-wheels": (
        _wheels(*_with(2, W_OK[0].replace("alpha_deg: 90", "alpha_deg: 0"))),
        GeometryError,
        r"wheels W1 and W3 are both at \(0\.3, 0\) m",
    ),
}


@pytest.mark.parametrize("text, exc, match", SCHEMA_ERRORS.values(), ids=SCHEMA_ERRORS.keys())
def test_schema_errors_name_file_field_value_and_expectation(tmp_path, text, exc, match):
    p = _write(tmp_path, text)
    with pytest.raises(exc, match=rf"^{re.escape(str(p))}: {match}") as info:
        load_robot(p)
    assert isinstance(info.value, OmnikinError) and isinstance(info.value, ValueError)
    assert "\n" not in str(info.value)


# ---------------------------------------------------------------------- reader refusals
def test_aliases_are_refused(tmp_path):
    text = (
        "wheels:\n"
        "  - &w {x: 0.3, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05}\n"
        "  - *w\n  - *w\n"
    )
    p = _write(tmp_path, text)
    with pytest.raises(
        ConfigError,
        match=rf"^{re.escape(str(p))}: line 3, column 5: aliases "
        r"\(\*w\) are not accepted",
    ):
        load_robot(p)


def test_alias_bomb_is_refused_quickly():
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 12)]
    with pytest.raises(ConfigError, match=r"^bomb\.yaml: line 2, .*aliases \(\*a0\)"):
        parse_yaml("\n".join(lines), "bomb.yaml")


def test_duplicate_keys_are_refused(tmp_path):
    text = _wheels(*_with(1, "x: -0.15, y: 0.26, alpha_deg: -150, beta_deg: 0, radius: 0.05, x: 9"))
    p = _write(tmp_path, text)
    with pytest.raises(
        ConfigError,
        match=rf"^{re.escape(str(p))}: line 3, .*duplicate key 'x' "
        r"\(first at line 3\)",
    ):
        load_robot(p)


def test_duplicate_top_level_keys_are_refused(tmp_path):
    p = _write(tmp_path, "name: a\n" + _wheels(*W_OK) + "name: b\n")
    with pytest.raises(
        ConfigError,
        match=r"line 6, column 1: duplicate key 'name' \(first at "
        r"line 1\)",
    ):
        load_robot(p)


def test_python_object_tags_are_refused_without_executing(tmp_path):
    marker = tmp_path / "pwned"
    p = _write(
        tmp_path, f"name: !!python/object/apply:os.system ['touch {marker}']\n" + _wheels(*W_OK)
    )
    with pytest.raises(
        ConfigError,
        match=rf"^{re.escape(str(p))}: line 1, .*the tag "
        r"'tag:yaml\.org,2002:python/object/apply:os\.system' "
        r"is not accepted",
    ):
        load_robot(p)
    assert not marker.exists()


@pytest.mark.parametrize(
    "text",
    [
        "name: !!binary aGVsbG8=\n",
        "name: !!set {a}\n",
        "name: !!omap [a: 1]\n",
        "name: !!timestamp 2001-01-01\n",
        "name: !custom 1\n",
    ],
    ids=["binary", "set", "omap", "timestamp", "local-tag"],
)
def test_object_building_tags_are_refused(tmp_path, text):
    p = _write(tmp_path, text + _wheels(*W_OK))
    with pytest.raises(
        ConfigError,
        match=rf"^{re.escape(str(p))}: line 1, .*the tag .* is not "
        r"accepted: files are plain data",
    ):
        load_robot(p)


def test_dates_stay_strings_and_are_refused_as_numbers(tmp_path):
    p = _write(
        tmp_path,
        _wheels("x: 2001-12-14, y: 0, alpha_deg: 0, beta_deg: 0, radius: 0.05", *W_OK[1:], W_OK[0]),
    )
    with pytest.raises(
        ConfigError,
        match=r"wheels\[0\]\.x = a string of 10 characters: must be "
        r"a number",
    ):
        load_robot(p)


def test_non_utf8_bytes_are_refused(tmp_path):
    p = _write(tmp_path, b"name: caf\xe9\n" + _wheels(*W_OK).encode())
    with pytest.raises(
        ConfigError,
        match=rf"^{re.escape(str(p))}: not UTF-8 text \(invalid byte "
        r"at offset 9\)",
    ):
        load_robot(p)


def test_file_over_the_size_limit_is_refused_before_parsing(tmp_path):
    text = _wheels(*W_OK)
    text += "#" * (MAX_FILE_BYTES + 1 - len(text) - 1) + "\n"
    p = _write(tmp_path, text)
    assert p.stat().st_size == MAX_FILE_BYTES + 1
    with pytest.raises(
        ConfigError,
        match=rf"^{re.escape(str(p))}: file is {MAX_FILE_BYTES + 1} "
        rf"bytes; the limit is {MAX_FILE_BYTES} bytes$",
    ):
        load_robot(p)
    # one byte less is fine (a comment padded file)
    p.write_text(text[:-2] + "\n", encoding="utf-8")
    assert load_robot(p).n_wheels == 3


def test_read_yaml_size_limit_is_a_parameter(tmp_path):
    p = _write(tmp_path, "a: 1\n")
    with pytest.raises(ConfigError, match=r"file is 5 bytes; the limit is 4 bytes"):
        read_yaml(p, max_bytes=4)
    assert read_yaml(p, max_bytes=5) == {"a": 1}


def test_nonexistent_file(tmp_path):
    p = tmp_path / "missing.yaml"
    with pytest.raises(
        ConfigError,
        match=rf"^{re.escape(str(p))}: cannot read: No such file or "
        r"directory$",
    ):
        load_robot(p)


def test_directory_is_not_a_robot_file(tmp_path):
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(tmp_path))}: not a regular file$"):
        load_robot(tmp_path)


def test_invalid_yaml_syntax_names_the_line(tmp_path):
    p = _write(tmp_path, "wheels:\n  - {x: 0.3, y: [\n")
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(p))}: line \d+, column \d+: "):
        load_robot(p)


def test_deep_nesting_is_refused():
    deep = "[" * (MAX_NESTING + 5) + "]" * (MAX_NESTING + 5)
    with pytest.raises(
        ConfigError,
        match=rf"^deep\.yaml: line 1, .*nesting deeper than "
        rf"{MAX_NESTING} levels",
    ):
        parse_yaml(deep, "deep.yaml")


def test_moderate_nesting_is_fine():
    depth = MAX_NESTING - 2
    assert parse_yaml("[" * depth + "1" + "]" * depth) is not None


@pytest.mark.parametrize("path", [None, 5, b"robot.yaml"], ids=["none", "int", "bytes"])
def test_load_functions_refuse_a_path_that_is_not_a_file_name(path):
    from omnikin import load_scenario

    with pytest.raises(ConfigError, match=r"path = .*: expected a file name"):
        load_robot(path)
    with pytest.raises(ConfigError, match=r"path = .*: expected a file name"):
        load_scenario(path)
