"""Calibration of a swerve robot from its logs (issue 22 item 5, and the real-data direction):
each module's wheel radius and steering encoder offset recovered from logs of a robot that
differs from its nominal file (the ideal swerve plant drives the true robot; its drive and
steering encoders are logged as a real robot's would be)."""

from __future__ import annotations


import numpy as np
import pytest

import omnikin
from omnikin.calibration import calibrate
from omnikin.calibration.fit import evaluate
from omnikin.cli import main
from omnikin.errors import ConfigError
from omnikin.formats.logs import WheelLog, write_log
from omnikin.kinematics.swerve import SwerveModule, SwerveRobot
from omnikin.kinematics.swerve_command import SwerveCommandModel
from omnikin.simulation.swerve_plant import SwervePlant

NOMINAL = omnikin.load_robot(
    omnikin.data.example_path("robots") / "swerve_square.yaml", swerve=True
)
RADIUS_ERROR = np.array([0.02, 0.01, -0.015, 0.0])  # the true radii, relative to the file's
OFFSETS = np.radians([2.0, -1.0, 0.5, -1.5])  # the true encoder offsets δ_i
TRUE = SwerveRobot(
    [
        SwerveModule(m.x, m.y, m.radius * (1 + e))  # no steering limit: the plant is exact
        for m, e in zip(NOMINAL.modules, RADIUS_ERROR)
    ],
    name=NOMINAL.name,
)


def _log(seed: int, path=None, duration: float = 12.0, dt: float = 0.02) -> WheelLog:
    """The true robot driving translations in several directions and turns; the encoders read
    each module's angle minus its offset, a_i − δ_i."""
    rng = np.random.default_rng(seed)
    plant = SwervePlant(TRUE, (0.0, 0.0, 0.0), dt=dt)
    model = SwerveCommandModel(TRUE)
    twist = np.zeros(3)
    rows = []
    for k in range(round(duration / dt) + 1):
        rows.append((plant.wheel_angles(), plant.module_angles() - OFFSETS, plant.pose().copy()))
        if k % 50 == 0:  # a new motion every second
            twist = rng.uniform([-1.0, -1.0, -1.5], [1.0, 1.0, 1.5])
        plant.apply(model.body_wheel_speeds(twist))
    log = WheelLog(
        t=np.arange(len(rows)) * dt,
        angles=np.array([r[0] for r in rows]),
        steering=np.array([r[1] for r in rows]),
        truth=np.array([r[2] for r in rows]),
        source=str(path or f"log-{seed}"),
    )
    if path is not None:
        write_log(path, log)
    return log


def test_radii_and_steering_offsets_are_recovered():
    logs = [_log(1), _log(2)]
    cal = calibrate(NOMINAL, logs, fit="radius,steer", loss="linear")
    np.testing.assert_allclose(cal.robot.radii, TRUE.radii, rtol=1e-6)
    np.testing.assert_allclose(cal.steering_offsets, OFFSETS, atol=1e-6)
    held_out = _log(3)
    before = evaluate(NOMINAL, [held_out])[0]["final_position_error"]
    after = evaluate(cal.robot, [held_out], steering_offsets=cal.steering_offsets)[0]
    assert before > 0.05 and after["final_position_error"] < 1e-4


def test_scale_and_tracker_fit_as_for_omni_robots():
    logs = [_log(4), _log(5)]
    cal = calibrate(NOMINAL, logs, fit="radius,scale", loss="linear")
    assert cal.names[:4] == ["radius M1", "radius M2", "radius M3", "radius M4"]
    assert cal.names[4] == "scale" and cal.steering_offsets == (0.0, 0.0, 0.0, 0.0)


def test_a_swerve_log_without_module_angles_is_refused():
    log = _log(6)
    plain = WheelLog(t=log.t, angles=log.angles, truth=log.truth, source="plain.csv")
    with pytest.raises(
        ConfigError, match=r"plain\.csv: no module angle columns \(steer_1 \.\. steer_4\)"
    ):
        calibrate(NOMINAL, [plain])
    with pytest.raises(
        ConfigError,
        match=r"--fit alpha: expected a comma-separated list of radius, scale, tracker, position, steer",
    ):
        calibrate(NOMINAL, [log], fit="alpha")


def test_omnikin_calibrate_writes_the_calibrated_swerve_robot(capsys, tmp_path):
    paths = [tmp_path / f"run{i}.csv" for i in (1, 2, 3)]
    for i, p in enumerate(paths, start=1):
        _log(i, p)
    out = tmp_path / "calibrated.yaml"
    nominal = omnikin.data.example_path("robots") / "swerve_square.yaml"
    status = main(
        [
            "calibrate",
            str(nominal),
            str(paths[0]),
            str(paths[1]),
            "--fit",
            "radius,steer",
            "--loss",
            "linear",
            "--validate",
            str(paths[2]),
            "--out",
            str(out),
        ]
    )
    text = capsys.readouterr().out
    assert status == 0
    back = omnikin.load_robot(out, swerve=True)
    np.testing.assert_allclose(back.radii, TRUE.radii, rtol=1e-5)  # as written (6 digits)
    assert back.steering_rate_limits.tolist() == [12.0] * 4  # kept from the file
    line = next(ln for ln in text.splitlines() if ln.startswith("steering encoder offsets"))
    shown = [
        float(v)
        for v in line.split(":")[1].replace("deg", "").replace("M", " ").split(",")
        for v in [v.split()[1]]
    ]
    np.testing.assert_allclose(shown, np.degrees(OFFSETS), atol=1e-3)
    assert (
        "# steering encoder offsets [deg], to add to each module's encoder angle: M1 +2.0000"
        in out.read_text()
    )
    calibrated = next(ln for ln in text.splitlines() if ln.startswith("  calibrated"))
    assert float(calibrated.split()[1]) < 1e-3  # final position error on the held-out log [m]


def test_the_disagreement_weighs_the_same_whatever_the_sample_rate():
    """The modules' disagreement grows with an interval's length: weighted by the log's mean
    distance per interval, what a radius pattern adds to it does not depend on the sample
    rate (the same 12 s drive logged at 200, 50 and 12.5 Hz)."""
    from omnikin.calibration.fit import (
        _consistency_weights,
        _prepare,
        _residuals,
        swerve_columns,
    )
    from omnikin.calibration.model import SwerveParameterModel

    fine = _log(7, dt=0.005)
    model = SwerveParameterModel(TRUE, (0.0, 0.0, 0.0), ("radius",))
    pattern = np.array([0.01, -0.01, -0.01, 0.01])  # diagonals against each other
    added = []
    for every in (1, 4, 16):
        idx = np.arange(0, len(fine), every)
        log = WheelLog(
            t=fine.t[idx],
            angles=fine.angles[idx],
            steering=fine.steering[idx] + OFFSETS,  # the true angles: the true robot
            truth=fine.truth[idx],
        )
        data = _prepare([log], "path", 1.0, 0.0, True, swerve_columns)
        data.consistency = _consistency_weights(data, [log], 1.0, True)
        k = data.truth_rel.size
        change = (
            _residuals(model, data, pattern, 0.3)[k:]
            - _residuals(model, data, 0 * pattern, 0.3)[k:]
        )
        added.append(float(np.sum(change**2)))
    assert max(added) / min(added) < 1.2, added
