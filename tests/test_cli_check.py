"""``omnikin check ROBOT.yaml``: the report, ``--json``, ``--theta-deg`` and one-line errors."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from omnikin import load_robot, presets
from omnikin.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "robots"
EXAMPLE_FILES = sorted(
    p for p in EXAMPLES.glob("*.yaml") if not p.stem.startswith("swerve")
)  # swerve: test_swerve_cli
SCRIPT = Path(sys.executable).parent / "omnikin"

TRI = """\
wheels:
  - {x: 0.3, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05}
  - {x: -0.15, y: 0.26, alpha_deg: -150, beta_deg: 0, radius: 0.05}
  - {x: -0.15, y: -0.26, alpha_deg: -30, beta_deg: 0, radius: 0.05}
"""


def _run(capsys, *args):
    status = main(["check", *map(str, args)])
    out, err = capsys.readouterr()
    return status, out, err


def _printed_matrix(out: str) -> np.ndarray:
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("G(theta")) + 1
    rows = [
        [float(t) for t in re.sub(r"[\[\]]", " ", line).split()]
        for line in lines[start:]
        if line.strip()
    ]
    return np.array(rows)


# --------------------------------------------------------------------------- good files
@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=[p.stem for p in EXAMPLE_FILES])
def test_check_prints_the_report(capsys, path):
    robot = load_robot(path)
    status, out, err = _run(capsys, path)
    assert status == 0 and err == ""
    assert out.startswith(f"robot: {robot.name} ({robot.n_wheels} wheels)\n")
    for i, w in enumerate(robot.wheels):
        assert re.search(
            rf"^\s+W{i + 1}\s+{w.kind}\s+{w.x:.4f}\s+{w.y:.4f}\s+{w.alpha_deg:.3f}"
            rf"\s+{w.beta_deg:.3f}\s+{w.radius:.4f}$",
            out,
            re.M,
        ), f"W{i + 1}"
    assert "rank G = 3 (3 needed: omnidirectional)" in out
    assert f"condition number = {robot.condition_number:.6g}\n" in out
    assert "controllable (Eq.29-30, A = 0, B = G^+): yes" in out
    assert "G(theta = 0 deg)" in out
    np.testing.assert_allclose(_printed_matrix(out), robot.inverse_jacobian(0.0), rtol=0, atol=1e-6)


def test_check_four_mecanum_numbers(capsys):
    status, out, _ = _run(capsys, EXAMPLES / "four_mecanum.yaml", "--theta-deg", "30")
    assert status == 0
    assert "condition number = 2.85714" in out
    assert "G(theta = 30 deg)" in out
    np.testing.assert_allclose(_printed_matrix(out)[0], [27.320508, -7.320508, -7.0], atol=1e-6)


@pytest.mark.parametrize(
    "theta_deg", ["0", "30", "-135.5", "720"], ids=["zero", "thirty", "negative", "two-turns"]
)
def test_json_matches_the_library(capsys, theta_deg):
    path = EXAMPLES / "mixed_hybrid.yaml"
    status, out, err = _run(capsys, path, "--json", f"--theta-deg={theta_deg}")
    assert status == 0 and err == ""
    rep = json.loads(out)
    robot = load_robot(path)
    theta = math.radians(float(theta_deg))
    assert rep["name"] == robot.name and rep["n_wheels"] == robot.n_wheels
    assert rep["rank"] == 3 and rep["controllable"] is True
    assert rep["theta_rad"] == theta
    assert rep["condition_number"] == robot.condition_number
    assert rep["singular_values"] == robot.singular_values.tolist()
    np.testing.assert_array_equal(np.array(rep["inverse_jacobian"]), robot.inverse_jacobian(theta))
    assert [w["kind"] for w in rep["wheels"]] == [w.kind for w in robot.wheels]
    assert [w["index"] for w in rep["wheels"]] == [1, 2, 3, 4]
    for got, w in zip(rep["wheels"], robot.wheels):
        assert (got["x"], got["y"], got["radius"]) == (w.x, w.y, w.radius)
        assert (got["alpha_deg"], got["beta_deg"]) == (w.alpha_deg, w.beta_deg)


def test_check_preset_file(tmp_path, capsys):
    p = tmp_path / "six.yaml"
    p.write_text("preset: six_omni\nl: 0.4\n", encoding="utf-8")
    status, out, _ = _run(capsys, p, "--json")
    assert status == 0
    np.testing.assert_array_equal(
        np.array(json.loads(out)["inverse_jacobian"]), presets.six_omni(l=0.4).inverse_jacobian(0.0)
    )


def test_unnamed_robot_is_shown_by_its_file_name(tmp_path, capsys):
    p = tmp_path / "tri.yaml"
    p.write_text(TRI, encoding="utf-8")
    status, out, _ = _run(capsys, p)
    assert status == 0
    assert out.startswith(f"robot: {p} (3 wheels)\n")


# ---------------------------------------------------------------------------- bad files
BAD = {
    "nonexistent": (None, r"missing\.yaml: cannot read: No such file or directory"),
    "directory": ("<dir>", r": not a regular file"),
    "not-yaml": ("wheels: [\n", r"bad\.yaml: line \d+, column \d+: "),
    "negative-radius": (
        TRI.replace(
            "radius: 0.05}\n  - {x: -0.15, y: 0.26", "radius: -0.05}\n  - {x: -0.15, y: 0.26", 1
        ),
        r"bad\.yaml: wheels\[0\]\.radius = -0\.05: must be > 0",
    ),
    "boolean-radius": (
        TRI.replace("radius: 0.05}", "radius: true}", 1),
        r"bad\.yaml: wheels\[0\]\.radius = True: must be a number",
    ),
    # omni wheels driving radially: no wheel can turn the robot
    "degenerate": (
        "wheels:\n"
        "  - {x: 0.3, y: 0, alpha_deg: 0, beta_deg: 0, radius: 0.05}\n"
        "  - {x: 0, y: 0.3, alpha_deg: 90, beta_deg: 0, radius: 0.05}\n"
        "  - {x: -0.3, y: 0, alpha_deg: 180, beta_deg: 0, radius: 0.05}\n",
        r"bad\.yaml: robot is not omnidirectional \(rank G = 2 < 3\): it cannot "
        r"rotate in place",
    ),
    "alias": (
        "wheels:\n  - &w {x: 0, y: 0, alpha_deg: 0, beta_deg: 0, radius: 0.05}\n  - *w\n  - *w\n",
        r"bad\.yaml: line 3, column 5: aliases \(\*w\) are not "
        r"accepted",
    ),
    "python-tag": (
        "name: !!python/object/apply:os.system ['echo pwned']\n" + TRI,
        r"bad\.yaml: line 1, .*the tag .*python/object/apply:os.system.* is not accepted",
    ),
    "non-utf8": (b"name: \xff\n" + TRI.encode(), r"bad\.yaml: not UTF-8 text"),
    "two-wheels": (
        "\n".join(TRI.splitlines()[:3]) + "\n",
        r"bad\.yaml: wheels = .*: must have at least 3 entries, has 2",
    ),
}


def _bad_path(tmp_path: Path, content) -> Path:
    if content is None:
        return tmp_path / "missing.yaml"
    if content == "<dir>":
        return tmp_path
    p = tmp_path / "bad.yaml"
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


@pytest.mark.parametrize("as_json", [False, True], ids=["text", "json"])
@pytest.mark.parametrize("content, match", BAD.values(), ids=BAD.keys())
def test_bad_file_is_one_line_and_status_2(tmp_path, capsys, content, match, as_json):
    p = _bad_path(tmp_path, content)
    status, out, err = _run(capsys, p, *(["--json"] if as_json else []))
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.endswith("\n")
    assert err.startswith("omnikin: error: ")
    assert re.search(match, err), err
    assert "Traceback" not in err


def test_non_finite_heading_is_a_usage_error(capsys):
    status, out, err = _run(capsys, EXAMPLES / "three_omni.yaml", "--theta-deg", "nan")
    assert status == 2 and out == ""
    assert "--theta-deg" in err and "must be finite" in err
    assert "Traceback" not in err


# ----------------------------------------------------------------- installed script
def test_installed_script_good_file():
    assert SCRIPT.exists(), SCRIPT
    proc = subprocess.run(
        [str(SCRIPT), "check", str(EXAMPLES / "three_omni.yaml"), "--theta-deg", "90", "--json"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    rep = json.loads(proc.stdout)
    np.testing.assert_array_equal(
        np.array(rep["inverse_jacobian"]), presets.three_omni().inverse_jacobian(math.pi / 2)
    )


def test_installed_script_degenerate_file(tmp_path):
    p = _bad_path(tmp_path, BAD["degenerate"][0])
    proc = subprocess.run(
        [str(SCRIPT), "check", str(p)], capture_output=True, text=True, timeout=60, check=False
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert re.search(BAD["degenerate"][1], lines[0])
    assert "Traceback" not in proc.stderr
