"""The MuJoCo swerve model (steer hinge + drive hinge per module, a sphere wheel with friction)
against the kinematics, open loop: twist error ≤ 2 % on three swerve robots."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from omnikin.errors import SimulationError
from omnikin.formats.robot_file import load_robot
from omnikin.physics.swerve_model import (
    build_swerve_model,
    load_swerve_model,
    swerve_open_loop,
)

NAMES = ("swerve_square", "swerve_three", "swerve_six_long")


@pytest.mark.parametrize("name", NAMES)
def test_open_loop_twist_error_is_below_two_percent(name):
    robot = load_robot(f"examples/robots/{name}.yaml", swerve=True)
    report = swerve_open_loop(load_swerve_model(robot))
    assert report.errors.shape == (12,)
    assert report.max_error <= 0.02  # measured: 0.13 %, 0.18 %, 0.09 %


def test_a_module_drives_along_its_angle_not_along_the_command():
    """Modules steered to 90° while the drives spin as for 'forward': the robot goes left."""
    robot = load_robot("examples/robots/swerve_square.yaml", swerve=True)
    model = load_swerve_model(robot)
    states = robot.module_states([0.5, 0.0, 0.0])
    d = model.make_data(np.full(4, math.pi / 2))
    for k in range(1000):
        model.command(d, np.full(4, math.pi / 2), states.speeds * min(1.0, k / 150))
        model.step(d)
    assert d.qvel[1] == pytest.approx(0.5, rel=0.02) and abs(d.qvel[0]) < 0.01


def test_the_generated_model_has_one_steer_and_one_drive_per_module():
    robot = load_robot("examples/robots/swerve_six_long.yaml", swerve=True)
    xml = build_swerve_model(robot)
    assert xml.count('type="sphere"') == 6 and xml.count("<position ") == 6
    assert xml.count("<velocity ") == 6
    with pytest.raises(SimulationError, match=r"unknown swerve physics setting\(s\) rollers"):
        build_swerve_model(robot, rollers=12)


@pytest.mark.parametrize("law", ["exponential", "pi"])
def test_the_papers_laws_drive_the_mujoco_swerve_robot(law):
    from omnikin import ExponentialController, PIController, StaticTarget
    from omnikin.physics.swerve_loop import swerve_closed_loop
    from omnikin.simulation.swerve_plant import simulate_swerve

    robot = load_robot("examples/robots/swerve_square.yaml", swerve=True)
    ctrl = ExponentialController(gain=0.8) if law == "exponential" else PIController(kp=0.8, ki=0.4)
    target = StaticTarget((1.0, 0.5, math.pi / 2))
    phys = swerve_closed_loop(load_swerve_model(robot), ctrl, target, (0, 0, 0), 10.0, 0.01)
    ideal = simulate_swerve(robot, ctrl, target, (0, 0, 0), 10.0, 0.01)
    final = np.hypot(*phys.error[-1, :2])
    assert final < (1e-3 if law == "exponential" else 0.03)
    assert final == pytest.approx(np.hypot(*ideal.error[-1, :2]), rel=0.15)
    # measured 4.4 cm (the servos steer more slowly than the ideal plant's 12 rad/s at first)
    assert np.max(np.hypot(*(phys.pose[:, :2] - ideal.pose[:, :2]).T)) < 0.06
