"""``simulate_batch`` on a swerve robot (issue 22, item 5): every run of the batch is the run
``omnikin.simulate`` does for that run's gains, start and target (to 1e-12; it is the same loop on
the same plant), and what a swerve batch cannot do is refused."""

from __future__ import annotations

import numpy as np
import pytest

import omnikin
from omnikin import ExponentialController, PIController, TrajectoryTarget
from omnikin.errors import SimulationError
from omnikin.kinematics.swerve import SwerveRobot
from omnikin.simulation import simulate_batch

ROBOT = SwerveRobot.square(0.29, radius=0.0508, steering_rate_limit=8.0)
THREE = omnikin.load_robot(omnikin.data.example_path("robots") / "swerve_three.yaml", swerve=True)
TOL = 1e-12


def _check_runs(res, robot, controllers, targets, poses, duration, dt, limit):
    for i, (ctrl, target, pose) in enumerate(zip(controllers, targets, poses)):
        one = omnikin.simulate(robot, ctrl, target, pose, duration, dt, wheel_speed_limit=limit)
        m = one.metrics()
        np.testing.assert_allclose(res.final_error[i], one.error[-1], rtol=0, atol=TOL)
        assert res.settling_time[i] == pytest.approx(m.settling_time, abs=TOL)
        assert res.peak_wheel_speed[i] == pytest.approx(m.peak_wheel_speed, rel=TOL)
        assert res.iae[i] == pytest.approx(m.iae, rel=TOL)
        assert res.overshoot[i] == pytest.approx(m.overshoot, abs=TOL)
        np.testing.assert_allclose(res.pose[i], one.pose[::5], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.error[i], one.error[::5], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.wheel_speeds[i], one.wheel_speeds[::5], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.saturation[i], one.saturation[::5], rtol=0, atol=TOL)


@pytest.mark.parametrize("robot", [ROBOT, THREE], ids=["square", "three"])
def test_each_batch_run_is_simulate_for_that_run_static_targets(robot):
    rng = np.random.default_rng(7)
    n = 6
    poses = rng.uniform(-1.0, 1.0, (n, 3))
    targets = rng.uniform(-1.0, 1.0, (n, 3))
    lam = np.array([0.5, 1.0, 1.5, 2.0, 3.0, 4.0])
    res = simulate_batch(
        robot,
        ExponentialController(1.0),
        poses,
        targets,
        4.0,
        0.01,
        wheel_speed_limit=30.0,
        gains={"gain": lam},
        store_every=5,
    )
    assert res.backend == "general" and res.wheel_speeds.shape == (n, 80, robot.n_modules)
    assert np.any(res.saturation < 1.0)  # the limit acted somewhere
    ctrls = [ExponentialController(float(g)) for g in lam]
    _check_runs(res, robot, ctrls, [tuple(t) for t in targets], poses, 4.0, 0.01, 30.0)


def test_each_batch_run_is_simulate_for_that_run_moving_target_pi():
    eight = TrajectoryTarget.from_expressions(x="sin(t)", y="0.5*sin(2*t)")
    poses = np.array([[0.1, 0.0, 0.0], [-0.2, 0.3, 1.0], [0.0, -0.4, -2.0]])
    kp = np.array([0.5, 1.0, 2.0])
    res = simulate_batch(
        ROBOT,
        PIController(0.8, 0.4),
        poses,
        eight,
        5.0,
        0.01,
        wheel_speed_limit=25.0,
        gains={"kp": kp},
        store_every=5,
    )
    ctrls = [PIController(float(k), 0.4) for k in kp]
    _check_runs(res, ROBOT, ctrls, [eight] * 3, poses, 5.0, 0.01, 25.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"backend": "numba"}, r"^backend = 'numba': a swerve robot's batch runs on the general"),
        ({"backend": "numpy"}, r"^backend = 'numpy': a swerve robot's batch runs on the general"),
        ({"motor_time_constant": 0.05}, r"^motor_time_constant = 0.05: the ideal swerve plant"),
        ({"wheel_acceleration_limit": 9.0}, r"^wheel_acceleration_limit = 9.0: the ideal swerve"),
        ({"gains": {"gain": [1.0, 300.0]}}, r"^gains\['gain'\]\[1\] = 300.0: "),
    ],
    ids=["numba", "numpy", "motor-lag", "acceleration", "unstable-gain"],
)
def test_what_a_swerve_batch_cannot_do_is_refused(kwargs, message):
    with pytest.raises(SimulationError, match=message):
        simulate_batch(
            ROBOT,
            ExponentialController(1.0),
            [0, 0, 0],
            [[1, 0, 0], [0, 1, 0]],
            1.0,
            0.01,
            **kwargs,
        )
