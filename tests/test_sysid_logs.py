"""SysId from log files (omnikin.motors.sysid.fit_logs, ``omnikin sysid``): the four WPILib SysId
tests (quasistatic ramp and dynamic step, forward and backward) synthesised from the DC-motor
model of wheels on a test stand, written to omnikin log CSVs with speed_<i>/voltage_<i> columns,
read back and fitted."""

from __future__ import annotations

import json

import numpy as np
import pytest

from omnikin.cli import main
from omnikin.errors import ConfigError
from omnikin.formats.logs import WheelLog, read_log, write_log
from omnikin.motors import DCMotor
from omnikin.motors.sysid import fit_logs

T = 0.005  # s, the motor controllers' status period
MOTOR = DCMotor.from_name("neo")
GEARING = 8.45
J = np.array([0.0030, 0.0035, 0.0040, 0.0045])  # kg m^2 per wheel, reflected


def _model():
    """k_S, k_V, k_A of each wheel from the motor's constants: V = R·I + G·u/k_v with
    J·u̇ = G·k_t·(I − I_f·sgn u)."""
    m = MOTOR
    ks = m.R * m.free_current
    kv = GEARING / m.k_v
    ka = m.R * J / (GEARING * m.k_t)
    return np.full(4, ks), np.full(4, kv), ka


def _run(volts: np.ndarray) -> np.ndarray:
    """Exact wheel speeds at the sample times with each voltage held for T (first-order
    response from the motor's electrical and mechanical equations; at rest while |V| ≤ k_S)."""
    ks, kv, ka = _model()
    a = np.exp(-T * kv / ka)
    u = np.zeros((volts.shape[0], 4))
    for k in range(volts.shape[0] - 1):
        v, now = volts[k], u[k]
        sg = np.where(now != 0, np.sign(now), np.where(np.abs(v) > ks, np.sign(v), 0.0))
        target = (v - ks * sg) / kv
        u[k + 1] = np.where(sg == 0, 0.0, target + (now - target) * a)
    return u


def _tests(noise=0.0, seed=0):
    """Quasistatic (1 V/s ramp, 7 s) and dynamic (7 V step, 2 s), forward and backward."""
    rng = np.random.default_rng(seed)
    logs = []
    for kind in ("quasistatic", "dynamic"):
        for sign in (1.0, -1.0):
            if kind == "quasistatic":
                t = np.arange(0.0, 7.0, T)
                v = sign * 1.0 * t
            else:
                t = np.arange(0.0, 2.0, T)
                v = np.full(t.size, sign * 7.0)
            volts = np.repeat(v[:, None], 4, axis=1)
            u = _run(volts)
            angles = np.cumsum(u * T, axis=0)
            if noise:
                u = u + rng.normal(0.0, noise, u.shape)
                volts = volts + rng.normal(0.0, 0.01, volts.shape)
            logs.append(
                WheelLog(t=t, angles=angles, speeds=u, voltages=volts, source=f"{kind}{sign:+}")
            )
    return logs


def _cli(capsys, *args):
    status = main([str(a) for a in args])
    out = capsys.readouterr()
    return status, out.out, out.err


def _write(tmp_path, logs):
    paths = []
    for log in logs:
        p = tmp_path / f"{log.source}.csv"
        write_log(p, log)
        paths.append(str(p))
    return paths


def test_noiseless_tests_recover_the_motor_constants_to_1e_6(tmp_path):
    paths = _write(tmp_path, _tests())
    fit, period = fit_logs([read_log(p, n_wheels=4) for p in paths])
    ks, kv, ka = _model()
    assert period == pytest.approx(T, rel=1e-9)
    assert np.allclose(fit.k_s, ks, rtol=1e-6)
    assert np.allclose(fit.k_v, kv, rtol=1e-6)
    assert np.allclose(fit.k_a, ka, rtol=1e-6)
    assert np.all(fit.r_squared > 1 - 1e-12)


def test_noisy_tests_recover_the_constants_within_stated_bounds():
    """0.05 rad/s speed noise (0.1 % of the dynamic test's top speed) and 10 mV on the
    voltages, five noise draws: k_S within 0.02 V, k_V within 0.5 %, k_A within 10 %
    (measured 0.017 V, 0.30 %, 5.6 %; docs/drivetrain.md).  k_A is the weak one: the 5 ms
    samples see the ~10 ms transients of the dynamic tests only a few times."""
    ks, kv, ka = _model()
    worst = np.zeros(3)
    for seed in range(5):
        fit, _ = fit_logs(_tests(noise=0.05, seed=seed))
        worst = np.maximum(
            worst,
            [
                np.max(np.abs(fit.k_s - ks)),
                np.max(np.abs(fit.k_v / kv - 1)),
                np.max(np.abs(fit.k_a / ka - 1)),
            ],
        )
    assert worst[0] <= 0.02
    assert worst[1] <= 0.005
    assert worst[2] <= 0.10


def test_the_cli_prints_the_fit_and_writes_json(tmp_path, capsys):
    paths = _write(tmp_path, _tests())
    out = tmp_path / "fit.json"
    status, text, err = _cli(capsys, "sysid", *paths, "--json", out)
    assert status == 0, err
    assert "4 log(s)" in text and "W4" in text
    data = json.loads(out.read_text())
    ks, kv, ka = _model()
    assert np.allclose(data["k_a"], ka, rtol=1e-6)
    assert np.allclose(data["k_v"], kv, rtol=1e-6)
    status, text, _ = _cli(capsys, "sysid", *paths, "--json", "-")
    assert status == 0 and json.loads(text)["period"] == pytest.approx(T)


def test_the_cli_compares_with_the_robot_files_drivetrain(tmp_path, capsys):
    paths = _write(tmp_path, _tests())
    robot = tmp_path / "robot.yaml"
    robot.write_text(
        "preset: four_mecanum\nl1: 0.26\nl2: 0.28\nradius: 0.0762\n"
        "drivetrain:\n  motor: neo\n  gearing: 8.45\n  mass: 30\n"
    )
    status, text, err = _cli(capsys, "sysid", *paths, "--robot", robot)
    assert status == 0, err
    ks, kv, _ = _model()
    assert f"| {ks[0]:.5g}, {kv[0]:.5g}, " in text


def test_a_log_without_voltage_columns_is_one_line_and_exit_2(tmp_path, capsys):
    log = _tests()[0]
    bare = WheelLog(t=log.t, angles=log.angles, speeds=log.speeds, source="bare")
    p = tmp_path / "bare.csv"
    write_log(p, bare)
    status, text, err = _cli(capsys, "sysid", p)
    assert status == 2 and text == ""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1
    assert "bare.csv: header: no voltage_1 .. voltage_4 columns" in lines[0]
    with pytest.raises(ConfigError, match="no voltage_1 .. voltage_4 columns"):
        fit_logs([read_log(p)])


def test_a_missing_speed_column_of_one_wheel_is_refused(tmp_path, capsys):
    p = tmp_path / "gap.csv"
    p.write_text("t,angle_1,angle_2,speed_1,voltage_1,voltage_2\n0,0,0,0,0,0\n1,1,1,1,1,1\n")
    status, text, err = _cli(capsys, "sysid", p)
    assert status == 2
    assert "gap.csv: header: speed_2 is missing; expected speed_1 .. speed_2" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_logs_of_different_periods_or_with_gaps_are_refused():
    a, b = _tests()[:2]
    slow = WheelLog(t=b.t * 2, angles=b.angles, speeds=b.speeds, voltages=b.voltages, source="s")
    with pytest.raises(ConfigError, match="s: sample period 0.01 s, but the logs' median"):
        fit_logs([slow, a, a])
    t = a.t.copy()
    t[100:] += 0.5
    gap = WheelLog(t=t, angles=a.angles, speeds=a.speeds, voltages=a.voltages, source="g")
    with pytest.raises(ConfigError, match="g: row 101, column t: a step of 0.505 s"):
        fit_logs([gap])


def test_speed_and_voltage_columns_round_trip(tmp_path):
    log = _tests()[1]
    p = tmp_path / "rt.csv"
    write_log(p, log)
    back = read_log(p)
    assert np.array_equal(back.speeds, log.speeds)
    assert np.array_equal(back.voltages, log.voltages)
    assert back.slice(0, 10).voltages.shape == (10, 4)


# --------------------------------------------------------------- currents instead of voltages
ROBOT_FILE = (
    "preset: four_mecanum\nl1: 0.26\nl2: 0.28\nradius: 0.0762\n"
    "drivetrain:\n  motor: neo\n  gearing: 8.45\n  mass: 30\n"
)


def _current_logs():
    """The four tests with each wheel's measured motor current instead of its voltage: the
    armature equation I = (V − G·u/k_v)/R of the motor that ran them (at rest, V/R)."""
    m = MOTOR
    out = []
    for log in _tests():
        amps = (log.voltages - GEARING * log.speeds / m.k_v) / m.R
        out.append(
            WheelLog(
                t=log.t, angles=log.angles, speeds=log.speeds, currents=amps, source=log.source
            )
        )
    return out


def _drivetrain(tmp_path):
    from omnikin.formats.drivetrain_file import load_drivetrain

    robot = tmp_path / "robot.yaml"
    robot.write_text(ROBOT_FILE)
    return robot, load_drivetrain(robot, {})[1]


def test_currents_with_the_drivetrain_give_the_fit_of_the_voltages(tmp_path):
    robot, drive = _drivetrain(tmp_path)
    paths = _write(tmp_path, _current_logs())
    read = [read_log(p, n_wheels=4) for p in paths]
    assert all(log.voltages is None and log.currents is not None for log in read)
    fit, period = fit_logs(read, drive)
    ref, _ = fit_logs(_tests())
    for name in ("k_s", "k_v", "k_a"):
        np.testing.assert_allclose(getattr(fit, name), getattr(ref, name), rtol=1e-9)
    ks, kv, ka = _model()
    assert np.allclose(fit.k_a, ka, rtol=1e-6) and np.allclose(fit.k_s, ks, rtol=1e-6)
    assert period == pytest.approx(T, rel=1e-9)


def test_the_cli_fits_currents_with_the_robot_file(tmp_path, capsys):
    robot, _ = _drivetrain(tmp_path)
    (tmp_path / "v").mkdir()
    (tmp_path / "a").mkdir()
    volts = _write(tmp_path / "v", _tests())
    amps = _write(tmp_path / "a", _current_logs())
    status, by_volts, err = _cli(capsys, "sysid", *volts, "--robot", robot)
    assert status == 0, err
    status, by_amps, err = _cli(capsys, "sysid", *amps, "--robot", robot)
    assert status == 0, err
    assert by_amps.splitlines()[1:] == by_volts.splitlines()[1:]  # the table, to 5 digits


def test_currents_without_the_motor_model_are_one_line_and_exit_2(tmp_path, capsys):
    p = _write(tmp_path, _current_logs()[:1])[0]
    status, text, err = _cli(capsys, "sysid", p)
    assert status == 2 and text == "" and len(err.strip().splitlines()) == 1
    assert (
        "current_<i> columns without voltages: turning currents into the motors' voltages " in err
    )
    assert "--robot" in err and "Traceback" not in err
    with pytest.raises(ConfigError, match=r"current_<i> columns without voltages"):
        fit_logs([read_log(p)])


def test_the_drivetrain_must_have_the_logs_wheels(tmp_path):
    _, drive = _drivetrain(tmp_path)
    log = _current_logs()[0]
    three = WheelLog(
        t=log.t, angles=log.angles[:, :3], speeds=log.speeds[:, :3], currents=log.currents[:, :3]
    )
    with pytest.raises(ConfigError, match=r"^<log>: 3 wheels, but the drivetrain's robot has 4$"):
        fit_logs([three], drive)


def test_current_columns_round_trip(tmp_path):
    log = _current_logs()[1]
    p = tmp_path / "rt.csv"
    write_log(p, log)
    back = read_log(p)
    assert np.array_equal(back.currents, log.currents) and back.voltages is None
    assert "current_4" in p.read_text().split("\n", 1)[0]
    assert back.slice(0, 10).currents.shape == (10, 4)
