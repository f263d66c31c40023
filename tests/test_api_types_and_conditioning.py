"""No wrong result with exit 0 from the Python API: type gaps (complex, boolean) refused, mixed
wheel scales judged ill-conditioned rather than immobile, mobility judged scale-free
(docs/hardening.md, second round, class 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import GeometryError, Robot, SimulationError, Wheel, presets
from omnikin.control import ExponentialController


# ------------------------------------------------------------ class 5: no wrong result
@pytest.mark.parametrize(
    "value",
    [
        [1j, 0, 0],
        np.array([1 + 1j, 0, 0]),
        [np.True_, 0, 0],
        {"x": 1, "y": 0, "theta": 0},
        "1,0,0",
        [1, "0", 0],
        [np.complex128(1), 0, 0],
    ],
    ids=["complex", "complex-array", "np-true", "dict", "string", "string-entry", "np-complex"],
)
def test_type_gaps_in_the_kinematics_api_are_refused(value):
    robot = presets.three_omni()
    for call in (
        lambda: robot.wheel_speeds(value, 0.0),
        lambda: robot.world_velocity(value, 0.0),
        lambda: robot.residual(value),
        lambda: robot.body_wheel_speeds(value),
    ):
        with pytest.raises(GeometryError, match=r"must be an array of real numbers"):
            call()


@pytest.mark.parametrize("theta", [1j, np.complex128(0.5), np.True_, "0.5"])
def test_complex_or_boolean_headings_are_refused(theta):
    with pytest.raises(GeometryError, match="theta = .*: must be an angle in radians"):
        presets.three_omni().wheel_speeds([1.0, 0.0, 0.0], theta)


@pytest.mark.parametrize("gain", [np.complex128(1.0), 1 + 0j, np.True_, "0.8"])
def test_complex_or_boolean_gains_and_poses_are_refused(gain):
    with pytest.raises(SimulationError, match="must be a number"):
        ExponentialController(gain)
    from omnikin import simulate

    with pytest.raises(SimulationError, match="initial_pose = .*: must be 3 finite numbers"):
        simulate(
            presets.three_omni(), ExponentialController(1.0), (1, 1, 0), [gain, 0, 0], 0.1, 0.01
        )


@pytest.mark.parametrize("small,big", [(1e-6, 1e3), (2e-6, 1e3), (1e-6, 5e2)])
def test_mixed_wheel_scales_are_ill_conditioned_not_immobile(small, big):
    wheels = [
        Wheel(big * math.cos(a), big * math.sin(a), a + math.pi / 2, 0.0, small if i == 1 else big)
        for i, a in enumerate((0.0, 2.1, 4.2))
    ]
    with pytest.raises(
        GeometryError,
        match=r"ill-conditioned .* can produce every planar "
        r"motion",
    ) as info:
        Robot(wheels)
    assert "cannot" not in str(info.value) and "turn 0" not in str(info.value)


def test_a_truly_degenerate_robot_still_says_what_it_cannot_do():
    wheels = [Wheel(x, 0.0, 0.0, 0.0, 0.05) for x in (0.1, 0.2, 0.3)]
    with pytest.raises(GeometryError, match=r"not omnidirectional .* cannot"):
        Robot(wheels)


@settings(max_examples=60, deadline=None)
@given(st.floats(-6, 3), st.floats(-6, 3))
def test_mobility_is_judged_scale_free(log_r, log_d):
    """Scaling every radius or every distance does not change whether a robot can move."""
    r, d = 10.0**log_r, 10.0**log_d
    wheels = [
        Wheel(d * math.cos(a), d * math.sin(a), a + math.pi / 2, 0.0, r) for a in (0.0, 2.0, 4.0)
    ]
    robot = Robot(wheels)
    assert robot.rank == 3
