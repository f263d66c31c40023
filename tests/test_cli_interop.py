"""``omnikin import-urdf``, ``export ros2``, ``export wpilib``, ``import-ros2`` and
``simulate --log``: exit 0 with what they say they wrote; bad input → exit 2, one line on stderr,
no traceback, nothing written.  Also runs the round-trip commands of docs/interop.md."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import numpy as np
import pytest

from omnikin import load_robot, presets
from omnikin.cli import main
from omnikin.files import parse_yaml
from omnikin.interop import read_urdf, to_ros2_control
from omnikin.interop.urdf import MAX_URDF_BYTES

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
DEMO = DATA / "urdf" / "mecanum_demo.urdf"
OMNI = DATA / "urdf" / "omni_three.urdf"
FIG08 = ROOT / "examples" / "scenarios" / "fig08_four_mecanum_static_pi.yaml"
DEMO_JOINTS = (
    "front_left_wheel_joint,rear_left_wheel_joint,rear_right_wheel_joint,front_right_wheel_joint"
)


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def _one_error_line(err: str, pattern: str) -> None:
    assert err.count("\n") == 1 and err.startswith("omnikin: error: "), err
    assert "Traceback" not in err
    assert re.search(pattern, err), err


# ---------------------------------------------------------------------------------- import-urdf
def test_import_urdf_writes_a_robot_file_and_says_beta_was_given(tmp_path, capsys):
    out = tmp_path / "demo.yaml"
    status, stdout, err = _run(
        capsys, "import-urdf", DEMO, "--wheels", DEMO_JOINTS, "--mecanum", "--out", out
    )
    assert status == 0 and err == ""
    assert "note: URDF has no roller angle beta; used --mecanum: the mecanum X pattern" in stdout
    assert (
        "W1 front_left_wheel_joint: x = 0.6 m, y = 0.5 m, alpha = 0 deg, r = 0.3 m "
        "(collision sphere), beta = -45 deg" in stdout
    )
    assert f"wrote {out}" in stdout
    robot = presets.four_mecanum(0.6, 0.5, 0.3)
    assert f"robot: rank G = 3, condition number {robot.condition_number:.6g}" in stdout
    assert load_robot(out) == robot
    assert "# wheel joints: W1 = front_left_wheel_joint" in out.read_text()


def test_import_urdf_omni_with_beta_and_radius(tmp_path, capsys):
    out = tmp_path / "omni.yaml"
    status, stdout, _ = _run(
        capsys,
        "import-urdf",
        OMNI,
        "--wheels",
        "wheel_1_joint, wheel_2_joint, wheel_3_joint",
        "--beta-deg",
        "0",
        "--radius",
        "0.05",
        "--out",
        out,
    )
    assert status == 0 and "used --beta-deg 0" in stdout and "r = 0.05 m (given)" in stdout
    expected = read_urdf(
        OMNI, ["wheel_1_joint", "wheel_2_joint", "wheel_3_joint"], beta=0.0, radius=0.05
    ).robot
    back = load_robot(out)
    np.testing.assert_allclose(back.body_jacobian, expected.body_jacobian, rtol=0, atol=1e-12)


def test_import_urdf_xacro(tmp_path, capsys):
    out = tmp_path / "x.yaml"
    status, stdout, _ = _run(
        capsys,
        "import-urdf",
        DATA / "urdf" / "mecanum_demo.urdf.xacro",
        "--wheels",
        DEMO_JOINTS,
        "--mecanum",
        "--out",
        out,
    )
    assert status == 0 and "(xacro expanded)" in stdout
    assert load_robot(out) == presets.four_mecanum(0.6, 0.5, 0.3)


HOSTILE = (
    '<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b '
    '"&a;&a;&a;&a;&a;&a;&a;&a;">]>\n<robot name="&b;"><link name="base_link"/></robot>\n'
)


@pytest.mark.parametrize(
    "case, args, pattern",
    [
        (
            "missing-joint",
            [DEMO, "--wheels", DEMO_JOINTS.replace("rear_left_wheel_joint", "rl"), "--mecanum"],
            r"mecanum_demo\.urdf: joint 'rl' not found",
        ),
        (
            "not-connected",
            [OMNI, "--wheels", "wheel_1_joint,wheel_2_joint,lidar_joint", "--beta-deg", "0"],
            r"joint 'lidar_joint' is not connected to the base link 'base_link'",
        ),
        (
            "no-beta",
            [DEMO, "--wheels", DEMO_JOINTS],
            r"the roller angle beta is not in URDF: give --beta-deg .* or --mecanum",
        ),
        (
            "both",
            [DEMO, "--wheels", DEMO_JOINTS, "--mecanum", "--beta-deg", "45"],
            r"give --beta-deg or --mecanum, not both",
        ),
        (
            "bad-number",
            [DEMO, "--wheels", DEMO_JOINTS, "--beta-deg", "45,x,0,0"],
            r"Invalid value for --beta-deg: 'x': not a number",
        ),
        ("empty-joint", [DEMO, "--wheels", "a,,b", "--mecanum"], r"no empty entries"),
        (
            "zero-radius",
            [DEMO, "--wheels", DEMO_JOINTS, "--mecanum", "--radius", "0"],
            r"Invalid value for --radius: '0': must be a finite number > 0",
        ),
        (
            "no-file",
            ["nothing.urdf", "--wheels", DEMO_JOINTS, "--mecanum"],
            r"nothing\.urdf: no such file",
        ),
    ],
    ids=lambda v: v if isinstance(v, str) and "/" not in v and len(v) < 20 else None,
)
def test_import_urdf_bad_input(tmp_path, capsys, case, args, pattern):
    out = tmp_path / "robot.yaml"
    status, stdout, err = _run(capsys, "import-urdf", *args, "--out", out)
    assert status == 2
    _one_error_line(err, pattern)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_import_urdf_without_wheels_lists_the_candidates(tmp_path, capsys):
    status, _, err = _run(
        capsys, "import-urdf", OMNI, "--beta-deg", "0", "--out", tmp_path / "r.yaml"
    )
    assert status == 2
    _one_error_line(
        err,
        r"give --wheels J1,J2,\.\.\. .*the continuous and revolute joints of "
        r".*omni_three\.urdf are: wheel_1_joint, wheel_2_joint, wheel_3_joint, "
        r"lidar_joint",
    )
    assert list(tmp_path.iterdir()) == []


def test_import_urdf_refuses_hostile_and_huge_files(tmp_path, capsys):
    hostile = tmp_path / "hostile.urdf"
    hostile.write_text(HOSTILE)
    big = tmp_path / "big.urdf"
    with open(big, "wb") as fh:
        fh.truncate(MAX_URDF_BYTES + 10)
    out = tmp_path / "robot.yaml"
    status, _, err = _run(
        capsys, "import-urdf", hostile, "--wheels", "a,b,c", "--beta-deg", "0", "--out", out
    )
    assert status == 2
    _one_error_line(err, r"hostile\.urdf: DOCTYPE and ENTITY declarations are not accepted")
    assert "aaaa" not in err
    status, _, err = _run(
        capsys, "import-urdf", big, "--wheels", "a,b,c", "--beta-deg", "0", "--out", out
    )
    assert status == 2
    _one_error_line(err, rf"big\.urdf: file is {MAX_URDF_BYTES + 10} bytes; the limit")
    assert not out.exists()


def test_import_urdf_will_not_overwrite_its_input(tmp_path, capsys):
    copy = tmp_path / "demo.urdf"
    copy.write_bytes(DEMO.read_bytes())
    status, _, err = _run(
        capsys, "import-urdf", copy, "--wheels", DEMO_JOINTS, "--mecanum", "--out", copy
    )
    assert status == 2
    _one_error_line(err, r"--out .*demo\.urdf: would overwrite the input .*demo\.urdf")
    assert copy.read_bytes() == DEMO.read_bytes()


# -------------------------------------------------------------------------------- export ros2
def test_export_ros2_prints_the_parameter_file(tmp_path, capsys):
    robot_file = tmp_path / "mec.yaml"
    robot_file.write_text("preset: four_mecanum\nl1: 0.25\nl2: 0.1\nradius: 0.05\n")
    status, stdout, err = _run(capsys, "export", "ros2", robot_file)
    assert status == 0
    data = parse_yaml(stdout)
    params = data["mecanum_drive_controller"]["ros__parameters"]
    assert params["kinematics"]["sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(
        0.35, abs=1e-15
    )
    assert data["controller_manager"]["ros__parameters"]["update_rate"] == 100
    assert err.startswith("note: controller wheel order: front_left_wheel_joint = W1")
    assert stdout == to_ros2_control(presets.four_mecanum(), source_name=str(robot_file)).to_yaml()


def test_export_ros2_to_a_file_says_the_axes_must_be_flipped(tmp_path, capsys):
    robot_file = tmp_path / "tri.yaml"
    robot_file.write_text("preset: three_omni\n")
    out = tmp_path / "params.yaml"
    status, stdout, err = _run(
        capsys,
        "export",
        "ros2",
        robot_file,
        "--joints",
        "a,b,c",
        "--update-rate",
        "50",
        "--out",
        out,
    )
    assert status == 0 and err == ""
    assert (
        "note: the spin sense differs (the paper's omni presets drive the other way round): "
        "every wheel joint's axis must be flipped" in stdout
    )
    assert stdout.rstrip().endswith(f"wrote {out}")
    params = parse_yaml(out.read_text())["omni_wheel_drive_controller"]["ros__parameters"]
    assert params["wheel_names"] == ["a", "b", "c"]


@pytest.mark.parametrize(
    "args, pattern",
    [
        (
            [ROOT / "examples" / "robots" / "six_omni.yaml"],
            r"six-omni cannot be expressed by omni_wheel_drive_controller: the wheels are not equally "
            r"spaced .* nor by mecanum_drive_controller: it has 6 wheels",
        ),
        (
            [ROOT / "examples" / "robots" / "three_omni.yaml", "--joints", "a,b"],
            r"joint_names = \['a', 'b'\]: expected 3 joint names",
        ),
        (
            [ROOT / "examples" / "robots" / "three_omni.yaml", "--kind", "mecanum"],
            r"cannot be expressed by mecanum_drive_controller: it has 3 wheels",
        ),
        (["missing.yaml"], r"missing\.yaml: cannot read"),
    ],
    ids=["six-omni", "joints", "kind", "missing"],
)
def test_export_ros2_refusals(tmp_path, capsys, args, pattern):
    out = tmp_path / "params.yaml"
    status, stdout, err = _run(capsys, "export", "ros2", *args, "--out", out)
    assert status == 2 and stdout == ""
    _one_error_line(err, pattern)
    assert not out.exists()


def test_bare_export_prints_its_help(capsys):
    status, stdout, err = _run(capsys, "export")
    assert status == 0 and err == ""
    assert stdout.startswith("Usage: omnikin export") and "ros2" in stdout and "wpilib" in stdout


# ------------------------------------------------------------------------------ export wpilib
@pytest.mark.parametrize(
    "fmt, check",
    [
        ("json", lambda text: json.loads(text)["positions_m"]["front_left"] == [0.25, 0.1]),
        ("java", lambda text: "new Translation2d(0.25, 0.1); // W1" in text),
        ("python", lambda text: "FRONT_LEFT = Translation2d(0.25, 0.1)" in text),
    ],
)
def test_export_wpilib(capsys, fmt, check):
    status, stdout, err = _run(
        capsys,
        "export",
        "wpilib",
        ROOT / "examples" / "robots" / "four_mecanum.yaml",
        "--format",
        fmt,
    )
    assert status == 0 and err == "" and check(stdout)


def test_export_wpilib_refuses_an_omni_robot(tmp_path, capsys):
    status, stdout, err = _run(
        capsys,
        "export",
        "wpilib",
        ROOT / "examples" / "robots" / "three_omni.yaml",
        "--out",
        tmp_path / "k.json",
    )
    assert status == 2 and stdout == ""
    _one_error_line(
        err,
        r"cannot be expressed by WPILib's MecanumDriveKinematics: it has 3 "
        r"wheels",
    )
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------- import-ros2
def test_import_ros2_reads_both_controllers(tmp_path, capsys):
    out = tmp_path / "omni.yaml"
    status, stdout, err = _run(
        capsys, "import-ros2", DATA / "ros2" / "omni_wheel_drive_controller.yaml", "--out", out
    )
    assert status == 0
    assert err.startswith("omnikin: warning: ") and "publish_limited_velocity" in err
    assert "W2 left_wheel_joint" in stdout and load_robot(out).n_wheels == 4
    out = tmp_path / "mec.yaml"
    status, stdout, err = _run(
        capsys, "import-ros2", DATA / "ros2" / "mecanum_drive_controller.yaml", "--out", out
    )
    assert status == 0 and err == "" and "l1 = l2" in stdout
    demo = read_urdf(DEMO, DEMO_JOINTS.split(","), mecanum=True).robot
    np.testing.assert_allclose(
        load_robot(out).body_jacobian, demo.body_jacobian, rtol=0, atol=1e-15
    )


def test_import_ros2_bad_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "omni:\n  ros__parameters:\n    wheel_names: [a, b, c]\n    wheel_offset: 0.0\n"
        "    robot_radius: 0.2\n    wheel_radius: -1\n"
    )
    out = tmp_path / "robot.yaml"
    status, _, err = _run(capsys, "import-ros2", bad, "--out", out)
    assert status == 2
    _one_error_line(err, r"bad\.yaml: omni\.ros__parameters\.wheel_radius = -1: must be > 0")
    assert not out.exists()


# ------------------------------------------------------------------------------- simulate --log
def test_simulate_log_writes_an_mcap_file(tmp_path, capsys):
    reader = pytest.importorskip("mcap.reader")
    log = tmp_path / "logs" / "run.mcap"
    status, stdout, err = _run(
        capsys, "simulate", FIG08, "--out", tmp_path, "--log", log, "--log-every", "10"
    )
    assert status == 0 and err == ""
    assert f"and {log} (MCAP, for Foxglove)" in stdout
    with open(log, "rb") as fh:
        summary = reader.make_reader(fh).get_summary()
    counts = {
        c.topic: summary.statistics.channel_message_counts[i] for i, c in summary.channels.items()
    }
    assert counts["/tf"] == 121 and counts["/omnikin/scene"] == 1  # 1200 samples, every 10th


@pytest.mark.parametrize(
    "log, pattern",
    [
        ("run.txt", r"Invalid value for --log: '.*run\.txt': the file name must end in \.mcap"),
        ("file/run.mcap", r"--log .*file/run\.mcap: .*file is not a folder"),
    ],
    ids=["suffix", "parent-is-a-file"],
)
def test_simulate_log_bad_path_writes_nothing(tmp_path, capsys, log, pattern):
    (tmp_path / "file").write_text("x")
    status, _, err = _run(
        capsys, "simulate", FIG08, "--out", tmp_path / "out", "--log", tmp_path / log
    )
    assert status == 2
    _one_error_line(err, pattern)
    assert not (tmp_path / "out").exists()


# -------------------------------------------------------------------------------------- README
def _readme_commands() -> list[list[str]]:
    text = (ROOT / "docs" / "interop.md").read_text(encoding="utf-8")
    section = text.split("## Round trips with ROS and Foxglove", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```bash\n(.*?)```", section, flags=re.S).group(1)
    joined = re.sub(r"\\\n\s*", " ", block)
    return [shlex.split(line) for line in joined.splitlines() if line.strip()]


def test_readme_round_trip_commands_run(tmp_path, capsys, monkeypatch):
    commands = _readme_commands()
    assert [c[:2] for c in commands] == [
        ["omnikin", "import-urdf"],
        ["omnikin", "export"],
        ["omnikin", "import-ros2"],
        ["omnikin", "export"],
        ["omnikin", "simulate"],
    ]
    monkeypatch.chdir(tmp_path)
    for name in ("tests", "examples"):
        (tmp_path / name).symlink_to(ROOT / name)
    for command in commands:
        status, _, err = _run(capsys, *command[1:])
        assert status == 0, (command, err)
    assert load_robot("out/demo.yaml") == presets.four_mecanum(0.6, 0.5, 0.3)
    np.testing.assert_allclose(
        load_robot("out/demo_back.yaml").body_jacobian,
        load_robot("out/demo.yaml").body_jacobian,
        rtol=0,
        atol=1e-15,
    )
    assert Path("out/fig08.mcap").stat().st_size > 0


def test_readme_mcap_example_prints_what_it_says(tmp_path, capsys, monkeypatch):
    text = (ROOT / "docs" / "interop.md").read_text(encoding="utf-8")
    section = text.split("## Round trips with ROS and Foxglove", 1)[1].split("\n## ", 1)[0]
    code = re.search(r"```python\n(.*?)```", section, flags=re.S).group(1)
    expected = [line[2:] for line in code.splitlines() if line.startswith("# ")]
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README round trip", "exec"), {})
    assert capsys.readouterr().out.splitlines() == expected
