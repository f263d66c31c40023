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
