"""Calibration from logs (omnikin.calibration) and ``omnikin calibrate``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from omnikin import Robot, Wheel, load_robot
from omnikin.calibration import calibrate, evaluate, parse_fit
from omnikin.calibration.identify import motion_hint
from omnikin.cli import main
from omnikin.data import example_path
from omnikin.errors import ConfigError
from omnikin.formats.logs import WheelLog, write_log
from omnikin.formats.robot_file import load_robot_file
from omnikin.kinematics.replay import body_to_tracker, dead_reckon

LOGS = example_path("logs")
ROBOTS = example_path("robots")
OMNI3 = load_robot_file(ROBOTS / "optiodom_omni3.yaml").robot
OMNI4 = load_robot_file(ROBOTS / "optiodom_omni4.yaml").robot
TRACKER = (0.03, -0.02, math.radians(1.0))


def _perturbed(robot, radii, scale):
    return Robot(
        [
            Wheel(w.x * scale, w.y * scale, w.alpha, w.beta, w.radius * k)
            for w, k in zip(robot.wheels, radii)
        ],
        name=robot.name,
    )


def _twists(kind: str, n: int, dt: float) -> np.ndarray:
    t = np.arange(n) * dt
    if kind == "circle":  # forward while turning, both ways
        return np.stack([0.2 + 0 * t, 0.02 * np.sin(t), 0.25 * np.sign(np.cos(t / 8))], 1)
    if kind == "square":  # straight sides, spins at the corners
        side = (t % 10.0) < 7.0
        return np.stack([0.2 * side, 0.05 * side * np.cos(t), (1 - side) * (math.pi / 2) / 3], 1)
    # pure translation, never turning
    return np.stack([0.2 * np.cos(t / 3), 0.2 * np.sin(t / 4), 0 * t], 1)


def _log(
    true_robot,
    kind,
    *,
    n=1500,
    dt=0.04,
    tracker=TRACKER,
    glitches=0,
    jitter=0.0,
    seed=0,
    source=None,
):
    rng = np.random.default_rng(seed)
    tw = _twists(kind, n, dt)
    angles = np.vstack(
        [
            np.zeros(true_robot.n_wheels),
            np.cumsum(true_robot.body_wheel_speeds(tw[:-1]) * dt, axis=0),
        ]
    )
    body = dead_reckon(true_robot, angles, (0.0, 0.0, rng.uniform(-3, 3)))[0]
    truth = body_to_tracker(body, tracker)
    truth[:, 2] += rng.normal(0.0, jitter, n)
    if glitches:
        k = rng.choice(np.arange(10, n), glitches, replace=False)
        truth[k, :2] += rng.normal(0.0, 0.5, (glitches, 2))
    return WheelLog(t=np.arange(n) * dt, angles=angles, truth=truth, source=source or kind)


@pytest.mark.parametrize("nominal", [OMNI3, OMNI4], ids=["omni3", "omni4"])
def test_recovers_a_known_robot(nominal):
    radii = (1.02, 0.985, 1.01, 0.995)[: nominal.n_wheels]
    true = _perturbed(nominal, radii, 0.98)
    logs = [_log(true, k, seed=i) for i, k in enumerate(("circle", "square", "circle"))]
    cal = calibrate(nominal, logs)
    values = dict(zip(cal.names, cal.values))
    for i, w in enumerate(true.wheels):
        assert values[f"radius W{i + 1}"] == pytest.approx(w.radius, rel=1e-7)
    assert values["scale"] == pytest.approx(0.98, rel=1e-7)
    assert values["tracker x"] == pytest.approx(TRACKER[0], abs=1e-8)
    assert values["tracker y"] == pytest.approx(TRACKER[1], abs=1e-8)
    assert values["tracker theta"] == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(
        cal.robot.body_pseudo_inverse, true.body_pseudo_inverse, rtol=0, atol=1e-8
    )
    assert cal.cost < 1e-12 * max(cal.cost_nominal, 1.0)
    assert not cal.identifiability.unidentifiable


def _error(cal, true):
    v = dict(zip(cal.names, cal.values))
    return abs(v["radius W1"] / true.wheels[0].radius - 1) + abs(v["scale"] - 0.98)


def test_robust_to_mocap_glitches():
    true = _perturbed(OMNI3, (1.02, 0.985, 1.01), 0.98)
    logs = [
        _log(true, k, seed=i, glitches=30)  # 2 % of the samples off by ~0.5 m
        for i, k in enumerate(("circle", "square", "circle", "square"))
    ]
    robust = _error(calibrate(OMNI3, logs, f_scale=0.05), true)
    plain = _error(calibrate(OMNI3, logs, loss="linear", smooth=0.0, start_heading="truth"), true)
    assert robust < 5e-3 and robust < 0.3 * plain


def test_robust_to_heading_jitter():
    true = _perturbed(OMNI3, (1.02, 0.985, 1.01), 0.98)
    logs = [
        _log(true, k, seed=i, jitter=math.radians(2.0))  # 2° per sample
        for i, k in enumerate(("circle", "square", "circle", "square"))
    ]
    robust = _error(calibrate(OMNI3, logs), true)
    plain = _error(calibrate(OMNI3, logs, loss="linear", smooth=0.0, start_heading="truth"), true)
    assert robust < 3e-3 and robust < 0.2 * plain
    # the start heading from the (smoothed) truth instead of fitted: the jitter turns each run
    from_truth = _error(calibrate(OMNI3, logs, start_heading="truth"), true)
    assert robust < 0.3 * from_truth


def test_segments_method_recovers_too():
    true = _perturbed(OMNI4, (1.02, 0.985, 1.01, 0.995), 1.03)
    logs = [_log(true, k, seed=i) for i, k in enumerate(("circle", "square"))]
    cal = calibrate(OMNI4, logs, method="segments", segment_length=0.5, smooth=0.0)
    assert dict(zip(cal.names, cal.values))["scale"] == pytest.approx(1.03, rel=1e-7)


def test_roller_angles_and_drive_directions():
    true = Robot(
        [
            Wheel(w.x, w.y, w.alpha, w.beta + math.radians(d), w.radius * k)
            for w, d, k in zip(OMNI4.wheels, (2, -1, 1.5, -2), (1.02, 0.99, 1.0, 1.01))
        ]
    )
    logs = [
        _log(true, k, seed=i, tracker=(0.0, 0.0, 0.0))
        for i, k in enumerate(("circle", "square", "translate"))
    ]
    cal = calibrate(OMNI4, logs, fit="radius,beta")
    np.testing.assert_allclose(cal.robot.body_pseudo_inverse, true.body_pseudo_inverse, rtol=1e-6)
    assert dict(zip(cal.names, cal.values))["beta W1"] == pytest.approx(-43.0, abs=1e-4)
    with pytest.raises(
        ConfigError,
        match=r"radius, drive direction and roller angle act on its "
        r"wheel speed through two numbers only",
    ):
        calibrate(OMNI4, logs, fit="radius,alpha,beta")


def test_unidentifiable_parameters_are_named():
    true = _perturbed(OMNI3, (1.02, 0.985, 1.01), 0.98)
    straight = [
        _log(true, "translate", seed=1, tracker=(0.0, 0.0, 0.0)),
        _log(true, "translate", seed=2, tracker=(0.0, 0.0, 0.0)),
    ]
    with pytest.raises(
        ConfigError,
        match=r"translate and 1 other log\(s\): .*scale.* (is not "
        r"seen by|cannot be separated by) these logs \(runs "
        r"where the robot turns",
    ):
        calibrate(OMNI3, straight)
    # without turning, radii and the tracker's rotation are still identified
    cal = calibrate(OMNI3, straight, fit="radius")
    assert dict(zip(cal.names, cal.values))["radius W3"] == pytest.approx(
        true.wheels[2].radius, rel=1e-6
    )
    logs = [_log(true, "circle"), _log(true, "square")]
    with pytest.raises(
        ConfigError,
        match=r"W3 is not seen by these logs \(a wheel's position "
        r"along its own drive direction changes no wheel "
        r"speed.*no motion separates them",
    ):
        calibrate(OMNI3, logs, fit="position,tracker")
    assert "turns" in motion_hint(["scale", "radius W1"])


def test_bad_input():
    log = WheelLog(t=[0, 1], angles=np.zeros((2, 3)), source="notruth.csv")
    with pytest.raises(
        ConfigError,
        match=r"notruth.csv: no ground-truth columns \(x_true, "
        r"y_true, theta_true\): calibration fits",
    ):
        calibrate(OMNI3, [log])
    with pytest.raises(ConfigError, match=r"notruth.csv: 3 wheel columns"):
        calibrate(OMNI4, [log])
    with pytest.raises(ConfigError, match=r"calibrate: no logs given"):
        calibrate(OMNI3, [])
    with pytest.raises(ConfigError, match=r"--fit radius,wheels: expected a comma-separated list"):
        parse_fit("radius,wheels")
    with pytest.raises(ConfigError, match=r"method = 'magic': expected one of segments, path"):
        calibrate(OMNI3, [_log(OMNI3, "circle")], method="magic")
    with pytest.raises(ConfigError, match=r"f_scale = -1: must be > 0"):
        calibrate(OMNI3, [_log(OMNI3, "circle")], f_scale=-1)


def test_real_runs_held_out():
    """Fit on the shipped circle and one square run of OptiOdom's omni3; judge on the other
    square run (not fitted)."""
    from omnikin.interop.optiodom import convert_optiodom

    fitted = [
        convert_optiodom(LOGS / "221220201643_run-01.csv"),
        convert_optiodom(LOGS / "221220201934_run-01.csv"),
    ]
    held = [convert_optiodom(LOGS / "221220201934_run-02.csv")]
    cal = calibrate(OMNI3, fitted)
    nominal = evaluate(OMNI3, held)[0]["final_position_error"]
    calibrated = evaluate(cal.robot, held, cal.tracker)[0]["final_position_error"]
    assert calibrated < 0.5 * nominal
    values = dict(zip(cal.names, cal.values))
    for i in (1, 2, 3):  # OptiOdom identified ~0.097 m diameters (0.102 nominal)
        assert 0.043 < values[f"radius W{i}"] < 0.054
    assert all(np.isfinite(cal.std_errors)) and all(s > 0 for s in cal.std_errors)


def test_cli_calibrate(tmp_path, capsys):
    out = tmp_path / "cal.yaml"
    fitted = [tmp_path / "circle.csv", tmp_path / "square.csv"]
    from omnikin.interop.optiodom import convert_optiodom

    write_log(fitted[0], convert_optiodom(LOGS / "221220201643_run-01.csv"))
    write_log(fitted[1], convert_optiodom(LOGS / "221220201934_run-01.csv"))
    held = tmp_path / "square2.csv"
    write_log(held, convert_optiodom(LOGS / "221220201934_run-02.csv"))
    assert (
        main(
            [
                "calibrate",
                str(ROBOTS / "optiodom_omni3.yaml"),
                *map(str, fitted),
                "--out",
                str(out),
                "--validate",
                str(held),
                "--report",
                str(tmp_path / "rep"),
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "radius W1" in text and "±" in text and "tracker theta" in text
    assert "validation on 1 log(s)" in text and "calibrated" in text
    spec = load_robot_file(out)
    assert spec.counts_per_revolution == 12288 and spec.tracker != (0.0, 0.0, 0.0)
    assert load_robot(out).n_wheels == 3  # a normal robot file
    rep = json.loads((tmp_path / "rep" / "calibration.json").read_text())
    v = rep["validate"][str(held)]
    assert v["calibrated"]["final_position_error"] < 0.5 * v["nominal"]["final_position_error"]
    assert (tmp_path / "rep" / "square2.calibration.png").is_file()
    # the calibrated robot goes straight into the other tools
    assert main(["check", str(out)]) == 0
    assert main(["limits", str(out), "--wheel-speed-limit", "30"]) == 0
    scenario = tmp_path / "run.yaml"
    scenario.write_text(
        "robot: cal.yaml\ncontroller: {type: exponential, gain: 0.8}\n"
        "target: {type: trajectory, x: 'cos(t)', y: 'sin(t)'}\n"
        "initial_pose: {x: 1, y: 0, theta_deg: 0}\nduration: 2\ndt: 0.01\n"
    )
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "sim")]) == 0
    assert (
        main(["odometry", str(out), str(held), "--out", str(tmp_path / "odo"), "--no-figures"]) == 0
    )


def test_cli_calibrate_refuses_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "cal.yaml"
    notruth = tmp_path / "notruth.csv"
    notruth.write_text("t,angle_1,angle_2,angle_3\n0,0,0,0\n1,1,1,1\n")
    assert (
        main(["calibrate", str(ROBOTS / "optiodom_omni3.yaml"), str(notruth), "--out", str(out)])
        == 2
    )
    assert "notruth.csv: no ground-truth columns" in capsys.readouterr().err
    straight = tmp_path / "straight.csv"
    write_log(straight, _log(OMNI3, "translate", source=str(straight)))
    assert (
        main(
            [
                "calibrate",
                str(ROBOTS / "optiodom_omni3.yaml"),
                str(straight),
                "--out",
                str(out),
                "--report",
                str(tmp_path / "rep"),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "straight.csv: " in err and "these logs" in err and "Traceback" not in err
    assert (
        main(
            [
                "calibrate",
                str(ROBOTS / "optiodom_omni3.yaml"),
                str(straight),
                "--out",
                str(out),
                "--fit",
                "radius,size",
            ]
        )
        == 2
    )
    assert "--fit radius,size: expected" in capsys.readouterr().err
    assert (
        main(["calibrate", str(ROBOTS / "optiodom_omni4.yaml"), str(straight), "--out", str(out)])
        == 2
    )
    assert "the robot has 4 wheels" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notruth.csv", "straight.csv"]


# ------------------------------------------------------------------ slip and sensing (items 4, 5)
def test_slip_on_a_synthetic_log_and_on_the_shipped_omni4_run():
    from omnikin.calibration.slip import detect_slip, sensing_statistics
    from omnikin.interop.optiodom import convert_optiodom

    log = _log(OMNI4, "circle", n=1000, dt=0.01, tracker=(0.0, 0.0, 0.0))
    angles = np.array(log.angles)
    angles[500:, 2] += np.clip(np.arange(angles.shape[0] - 500) * 0.01, 0, 0.3)  # W3 spins 1 rad/s
    slipped = WheelLog(t=log.t, angles=angles, truth=log.truth, source="slip")
    flags, events = detect_slip(OMNI4, slipped)
    assert not flags[:500].any() and events
    assert 5.0 <= events[0].start <= 5.2 and events[0].wheel == -1  # four wheels: not named
    real = convert_optiodom(LOGS / "080920201015_run-01.csv")
    flags, events = detect_slip(OMNI4, real)
    assert (flags != 0).mean() < 0.01  # the wheels agree: the drift is not slip
    stats = sensing_statistics(OMNI4, [real])
    assert 1e-4 < stats["encoder_noise"] < 3e-3 and 0.0 < stats["slip_std"] < 0.1
    with pytest.raises(ConfigError, match=r"a robot of 3 wheels has none"):
        detect_slip(OMNI3, convert_optiodom(LOGS / "221220201934_run-01.csv"))


def test_encoder_noise_estimate():
    from omnikin.calibration.slip import sensing_statistics

    log = _log(OMNI4, "square", n=20000, dt=0.01, tracker=(0.0, 0.0, 0.0))
    walk = np.cumsum(np.random.default_rng(7).normal(0.0, 0.002, log.angles.shape), axis=0)
    noisy = WheelLog(t=log.t, angles=log.angles + walk, truth=log.truth)
    assert sensing_statistics(OMNI4, [noisy])["encoder_noise"] == pytest.approx(0.002, rel=0.03)
