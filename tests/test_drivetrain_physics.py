"""The drivetrain dynamics against the MuJoCo roller-level model: accelerations from rest in 12
directions under the same wheel torques, within 5 %."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("scipy")

from omnikin import presets
from omnikin.motors.physics_check import check_accelerations

pytestmark = pytest.mark.physics


@pytest.mark.parametrize(
    "robot", [presets.four_mecanum(), presets.three_omni()], ids=["four_mecanum", "three_omni"]
)
@pytest.mark.parametrize("hold, bound", [(0.04, 0.006), (0.1, 0.05)], ids=["40ms", "100ms"])
def test_accelerations_from_rest_agree_with_mujoco(robot, hold, bound):
    c = check_accelerations(robot, hold=hold)
    assert len(c.directions_deg) == 12
    assert np.all(c.relative_error <= bound), c.relative_error
    # the torques used drive the robot in the direction asked, without turning it
    ang = np.radians(c.directions_deg)
    along = c.measured[:, 0] * np.cos(ang) + c.measured[:, 1] * np.sin(ang)
    assert np.all(along > 0)
    np.testing.assert_allclose(c.predicted[:, 2], 0.0, atol=1e-9)
