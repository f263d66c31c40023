"""URDF import of a swerve robot: a steering joint (vertical axis) above each drive joint."""

from __future__ import annotations

import math

import pytest

from omnikin.errors import ConfigError
from omnikin.formats.robot_file import load_robot
from omnikin.interop.urdf import swerve_from_urdf

SQUARE = load_robot("examples/robots/swerve_square.yaml", swerve=True)
NAMES = ("fl", "fr", "rl", "rr")


def _urdf(
    *, castor: float = 0.0, steer_axis: str = "0 0 1", yaw: float = 0.0, steer: bool = True
) -> str:
    parts = ['<robot name="swerve-square">', '<link name="base_link"/>']
    for name, m in zip(NAMES, SQUARE.modules):
        parent = "base_link"
        if steer:
            parts += [
                (
                    f'<joint name="{name}_steer" type="continuous"><parent link="base_link"/>'
                    f'<child link="{name}_module"/><origin xyz="{m.x} {m.y} 0" '
                    f'rpy="0 0 {yaw}"/><axis xyz="{steer_axis}"/>'
                    f'<limit effort="10" velocity="12.0"/></joint>'
                ),
                f'<link name="{name}_module"/>',
            ]
            parent, origin = f"{name}_module", f"{castor} 0 0"
        else:
            origin = f"{m.x} {m.y} 0"
        parts += [
            (
                f'<joint name="{name}_drive" type="continuous"><parent link="{parent}"/>'
                f'<child link="{name}_wheel"/><origin xyz="{origin}" rpy="0 0 0"/>'
                f'<axis xyz="0 1 0"/></joint>'
            ),
            (
                f'<link name="{name}_wheel"><collision><geometry>'
                f'<cylinder radius="{m.radius}" length="0.04"/></geometry></collision></link>'
            ),
        ]
    return "\n".join(parts + ["</robot>"])


def test_a_swerve_urdf_gives_the_robot_file_robot():
    imp = swerve_from_urdf(_urdf(), [f"{n}_drive" for n in NAMES])
    assert imp.robot == SQUARE
    assert imp.steer_joints == tuple(f"{n}_steer" for n in NAMES)
    assert imp.angle_offset == (0.0,) * 4 and imp.steer_sign == (1,) * 4


def test_a_turned_steering_zero_is_an_angle_offset():
    imp = swerve_from_urdf(_urdf(yaw=math.pi / 2), [f"{n}_drive" for n in NAMES])
    assert all(a == pytest.approx(math.pi / 2, abs=1e-12) for a in imp.angle_offset)
    assert imp.robot.positions.tolist() == SQUARE.positions.tolist()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (
            {"castor": 0.02},
            r"fl_steer.*passes 0\.02 m from drive joint 'fl_drive' \(a castor offset",
        ),
        ({"steer_axis": "1 0 0"}, r"steering joint 'fl_steer': its axis .* not vertical"),
        ({"steer": False}, r"drive joint 'fl_drive': no steering joint above it"),
    ],
    ids=["castor", "tilted-steering", "no-steering"],
)
def test_what_is_not_a_swerve_module_is_refused(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        swerve_from_urdf(_urdf(**kwargs), [f"{n}_drive" for n in NAMES])


def test_one_module_is_refused():
    with pytest.raises(ConfigError, match=r"1 drive joints given; a swerve robot needs at least 2"):
        swerve_from_urdf(_urdf(), ["fl_drive"])


def _cli(capsys, *args):
    from omnikin.cli import main

    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def test_import_urdf_swerve_writes_the_robot_file(capsys, tmp_path):
    urdf = tmp_path / "square.urdf"
    urdf.write_text(_urdf(yaw=math.pi / 2))
    out = tmp_path / "square.yaml"
    drives = ",".join(f"{n}_drive" for n in NAMES)
    status, text, err = _cli(
        capsys, "import-urdf", urdf, "--swerve", "--wheels", drives, "--out", out
    )
    assert status == 0, err
    back = load_robot(out, swerve=True)
    assert back.positions.tolist() == SQUARE.positions.tolist()
    assert back.radii.tolist() == SQUARE.radii.tolist()
    assert back.steering_rate_limits.tolist() == [12.0] * 4
    lines = text.splitlines()
    assert lines[0] == f"read {urdf}: 4 swerve modules below 'base_link'"
    assert lines[1] == (
        "  M1 fl_drive (steered by fl_steer): x = 0.29 m, y = 0.29 m, r = 0.0508 m, steering "
        "rate limit 12 rad/s; module angle = 90 deg + fl_steer"
    )
    assert "omnidirectional once the modules are steered" in lines[5]
    assert "# module angle [deg] = offset + sign * steering joint: M1 90 +" in out.read_text()


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--beta-deg", "0"], "--swerve modules have standard wheels: no --beta-deg or --mecanum"),
        (["--mecanum"], "--swerve modules have standard wheels"),
    ],
)
def test_import_urdf_swerve_refuses_roller_options(capsys, tmp_path, extra, message):
    urdf = tmp_path / "square.urdf"
    urdf.write_text(_urdf())
    out = tmp_path / "square.yaml"
    status, _, err = _cli(
        capsys,
        "import-urdf",
        urdf,
        "--swerve",
        "--wheels",
        "fl_drive,fr_drive",
        *extra,
        "--out",
        out,
    )
    assert status == 2 and message in err and not out.exists()


def test_import_urdf_swerve_names_a_castor_and_writes_nothing(capsys, tmp_path):
    urdf = tmp_path / "castor.urdf"
    urdf.write_text(_urdf(castor=0.03))
    out = tmp_path / "castor.yaml"
    drives = ",".join(f"{n}_drive" for n in NAMES)
    status, text, err = _cli(
        capsys, "import-urdf", urdf, "--swerve", "--wheels", drives, "--out", out
    )
    assert status == 2 and text == "" and not out.exists()
    assert err == (
        f"omnikin: error: {urdf}: steering joint 'fl_steer': its axis passes 0.03 m from drive "
        f"joint 'fl_drive' (a castor offset, which omnikin's swerve model does not include)\n"
    )
