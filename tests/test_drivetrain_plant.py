"""The dynamic plant (velocity loops driving the motors through the rigid-body dynamics) in the one
closed loop, and the SysId-style feedforward fit from a logged run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnikin import ExponentialController, PIController, presets, simulate
from omnikin.errors import SimulationError
from omnikin.motors import Battery, DCMotor
from omnikin.motors.drivetrain import Drivetrain
from omnikin.motors.sysid import fit_feedforward
from omnikin.simulation.drivetrain_plant import DrivetrainPlant, feedforward_gains


def _hobby(**kw):
    base = dict(mass=15.0, mu=2.0, efficiency=0.9, battery=Battery(12.0, 0.0))
    base.update(kw)
    return Drivetrain(
        presets.four_mecanum(l1=0.2, l2=0.2, radius=0.048),
        DCMotor.from_name("gobilda-5203-312"),
        **base,
    )


def test_full_throttle_is_the_closed_form_sprint():
    """A command far above free speed saturates every velocity loop at the bus voltage: the
    robot sprints forward as a DC motor driving a mass (the closed form of test_dynamics)."""
    dt = _hobby()
    m, r = dt.motor, 0.048
    m_eff = 15.0 + 4 * dt.wheel_inertia[0] / r**2
    k = 4 * dt.efficiency * m.k_t / (m.R * r * m_eff)
    v_inf = r * m.k_v * (12.0 - m.R * m.free_current)
    tau = r * m.k_v / k
    plant = DrivetrainPlant(dt, (0.0, 0.0, 0.0), dt=0.01)
    for step in range(1, 61):
        plant.apply(np.full(4, 1e4))
        v = v_inf * (1 - math.exp(-step * 0.01 / tau))
        assert abs(plant.twist()[0] - v) <= 1e-7 * v_inf
        assert abs(plant.twist()[1]) <= 1e-12 and abs(plant.twist()[2]) <= 1e-12
    x = v_inf * (0.6 - tau * (1 - math.exp(-0.6 / tau)))
    assert plant.pose()[0] == pytest.approx(x, rel=1e-6)
    np.testing.assert_allclose(plant.wheel_angles(), x / r, rtol=1e-6)


@pytest.mark.parametrize(
    "controller", [ExponentialController(2.0), PIController(2.0, 0.5)], ids=["model", "pi"]
)
def test_controllers_reach_a_static_target_through_the_motors(controller):
    dt = _hobby(battery=Battery(12.0, 0.05))
    res = simulate(dt.robot, controller, (0.5, 0.3, 0.4), (0.0, 0.0, 0.0), 6.0, 0.01, drivetrain=dt)
    ideal = simulate(dt.robot, controller, (0.5, 0.3, 0.4), (0.0, 0.0, 0.0), 6.0, 0.01)
    # the motors lag the ideal plant (which realises any command at once) but the loop
    # converges as it does there (the PI law is slow on either plant)
    final, final_ideal = np.abs(res.error[-1]).max(), np.abs(ideal.error[-1]).max()
    assert final <= max(1.3 * final_ideal, 1e-4)
    assert np.max(np.linalg.norm(res.pose[:, :2] - ideal.pose[:, :2], axis=1)) < 0.12


def test_drivetrain_plant_with_wheel_odometry():
    from omnikin.sensing import Sensors, WheelOdometry

    dt = _hobby()
    res = simulate(
        dt.robot,
        ExponentialController(2.0),
        (0.4, -0.2, 0.0),
        (0.0, 0.0, 0.0),
        4.0,
        0.01,
        drivetrain=dt,
        sensors=Sensors(),
        estimator=WheelOdometry(),
    )
    # no slip: odometry from the hub angles follows the true pose (to the error of taking the
    # twist constant over each 10 ms step while the robot accelerates)
    np.testing.assert_allclose(res.estimate[-1], res.pose[-1], atol=2e-4)
    assert np.abs(res.error[-1]).max() < 1e-3


def test_simulate_refuses_a_drivetrain_of_another_robot():
    with pytest.raises(SimulationError, match="drivetrain.robot: must be the simulated robot"):
        simulate(
            presets.three_omni(),
            ExponentialController(1.0),
            (0, 0, 0),
            (0, 0, 0),
            1.0,
            0.01,
            drivetrain=_hobby(),
        )
    with pytest.raises(SimulationError, match="not both"):
        simulate(
            _hobby().robot,
            ExponentialController(1.0),
            (0, 0, 0),
            (0, 0, 0),
            1.0,
            0.01,
            drivetrain=_hobby(),
            motor_time_constant=0.05,
        )


def test_sysid_fit_recovers_the_motor_model_from_a_logged_run():
    """Forward runs with the voltage held over each 20 ms (feedforward only): per wheel the
    dynamics is V = k_S + k_V·u + k_A·u̇ with k_S = R·I_f, k_V = G/k_v and
    k_A = R·(m r²/4 + J)/(η G k_t), which the fit recovers."""
    dt = _hobby()
    plant = DrivetrainPlant(dt, (0.0, 0.0, 0.0), dt=0.02, kp=0.0)
    rng = np.random.default_rng(3)
    speeds, volts = [], []
    level = 10.0
    for k in range(300):
        if k % 10 == 0:
            level = float(rng.uniform(5.0, 30.0))
        speeds.append(plant.wheel_speeds())
        plant.apply(np.full(4, level))
        volts.append(plant.voltages.copy())
    fit = fit_feedforward(np.array(speeds), np.array(volts), 0.02)
    m = dt.motor
    gain = dt.efficiency * m.k_t
    np.testing.assert_allclose(fit.k_s, m.R * m.free_current, rtol=1e-6)
    np.testing.assert_allclose(fit.k_v, 1.0 / m.k_v, rtol=1e-6)
    j_eff = 15.0 * 0.048**2 / 4 + dt.wheel_inertia[0]
    np.testing.assert_allclose(fit.k_a, m.R * j_eff / gain, rtol=1e-6)
    assert np.all(fit.r_squared > 0.999999)
    # the plant's own feedforward uses the same k_S and k_V
    ks, kv, _ = feedforward_gains(dt)
    assert ks == pytest.approx(m.R * m.free_current) and kv == pytest.approx(1.0 / m.k_v)


def test_sysid_refuses_too_little_data():
    with pytest.raises(SimulationError, match="only 3 usable samples"):
        fit_feedforward(np.ones((4, 2)), np.ones((4, 2)), 0.02)
    with pytest.raises(SimulationError, match="must have one shape"):
        fit_feedforward(np.ones((20, 2)), np.ones((20, 3)), 0.02)
