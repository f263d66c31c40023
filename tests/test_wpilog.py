"""WPILib data logs in (issue 21, item 1): .wpilog files written here with robotpy's
``DataLogWriter`` — encoder distances, arrays, struct fields; a Pose2d ground truth; a gyro —
read back as an omnikin wheel log."""

import math
import struct

import numpy as np
import pytest

wpiutil = pytest.importorskip("wpiutil")
wpilog = pytest.importorskip("wpiutil.log")

from wpimath.geometry import Pose2d, Rotation2d
from wpiutil import wpistruct

from omnikin import presets
from omnikin.errors import ConfigError
from omnikin.formats.align import resample, wheel_rates_from_truth
from omnikin.formats.log_convert import convert_log
from omnikin.formats.log_sources import LogNote
from omnikin.interop.wpilog import read_wpilog_streams, wpilog_to_log

BOOT_US = 7_300_000  # the FPGA clock at the first sample [µs]
LATENCY = 0.04  # the pose arrives 40 ms after it was measured
#: WPILib's MecanumDriveWheelPositions struct (Java's MecanumDriveWheelPositionsStruct).
WHEEL_POSITIONS_SCHEMA = "double frontLeft;double frontRight;double rearLeft;double rearRight"
#: WPILib's order FL, FR, RL, RR → the robot's W1..W4 = FL, RL, RR, FR (CONVENTIONS.md)
WPILIB_TO_ROBOT = {"frontLeft": 0, "rearLeft": 1, "rearRight": 2, "frontRight": 3}


class Match:
    """A mecanum robot driven for 12 s: wheels at 50 Hz (the robot loop), poses at 100 Hz."""

    def __init__(self, duration=12.0):
        self.robot = presets.four_mecanum()
        fine = np.arange(0.0, duration + 1.0, 1e-3)
        pose = np.column_stack(
            [
                0.8 * np.sin(0.5 * fine) + 0.2 * np.sin(1.7 * fine),
                0.5 * np.sin(0.4 * fine + 1.0) + 0.1 * np.cos(2.2 * fine),
                2.0 * np.sin(0.3 * fine) + 0.3 * np.sin(1.1 * fine) - 2.0,
            ]
        )
        u = wheel_rates_from_truth(self.robot, fine, pose)
        self.fine, self.fine_pose = fine, pose
        self.fine_angles = np.vstack(
            [np.zeros(4), np.cumsum(0.5 * (u[1:] + u[:-1]) * 1e-3, axis=0)]
        )
        self.max_accel = np.abs(np.gradient(u, fine, axis=0)).max()
        self.max_rate = np.abs(u).max()
        self.tw = np.arange(0.1, duration, 0.02)
        self.angles = resample(fine, self.fine_angles, self.tw)
        self.tp = np.arange(0.1, duration, 0.01)
        self.pose = resample(fine, pose, self.tp)

    @staticmethod
    def us(t):
        return BOOT_US + int(round(t * 1e6))


@pytest.fixture(scope="module")
def match():
    return Match()


def write_log(path, match, *, wheels="doubles", truth="pose2d", gyro=True):
    log = wpiutil.DataLogWriter(str(path))
    r = match.robot.radii
    if wheels == "doubles":  # one encoder distance [m] per wheel, robot order, W3 mirrored
        entries = [wpilog.DoubleLogEntry(log, f"/Drive/Module{i}/Distance") for i in range(4)]
    elif wheels == "array":  # positions in rotations, one double[] (robot order)
        entry = wpilog.DoubleArrayLogEntry(log, "/Drive/Rotations")
    else:  # struct:MecanumDriveWheelPositions, metres, WPILib's order
        log.addSchema(
            "struct:MecanumDriveWheelPositions", "structschema", WHEEL_POSITIONS_SCHEMA, 0
        )
        entry = wpilog.RawLogEntry(
            log, "/Drive/WheelPositions", "", "struct:MecanumDriveWheelPositions", 0
        )
    # robotpy 2026's StructLogEntry refuses a DataLogWriter ("Object is closed"): a Pose2d
    # entry written the way StructLogEntry writes one (schemas, then raw records)
    log.addStructSchema(Pose2d, 0)
    pose_entry = (
        wpilog.RawLogEntry(log, "/Mocap/Pose", "", "struct:Pose2d", 0)
        if truth == "pose2d"
        else wpilog.DoubleArrayLogEntry(log, "/Mocap/PoseArray")
    )
    gyro_entry = wpilog.DoubleLogEntry(log, "/Gyro/AngleDeg")
    for k, t in enumerate(match.tw):
        a = match.angles[k]
        if wheels == "doubles":
            for i, e in enumerate(entries):
                e.append((-1.0 if i == 2 else 1.0) * a[i] * r[i], match.us(t))
        elif wheels == "array":
            entry.append(list(a / (2 * math.pi)), match.us(t))
        else:
            by_name = {name: a[i] * r[i] for name, i in WPILIB_TO_ROBOT.items()}
            entry.append(
                struct.pack(
                    "<4d",
                    by_name["frontLeft"],
                    by_name["frontRight"],
                    by_name["rearLeft"],
                    by_name["rearRight"],
                ),
                match.us(t),
            )
        if k % 1000 == 999:  # robotpy 2026's DataLogWriter hangs when its buffer fills
            log.flush()
        if gyro:  # clockwise positive, degrees, as most FRC gyros' getAngle()
            gyro_entry.append(-math.degrees(np.interp(t, match.tp, match.pose[:, 2])), match.us(t))
    for k, t in enumerate(match.tp):
        x, y, th = match.pose[k]
        if truth == "pose2d":
            pose_entry.append(wpistruct.pack(Pose2d(x, y, Rotation2d(th))), match.us(t + LATENCY))
        else:
            pose_entry.append([x, y, th], match.us(t + LATENCY))
        if k % 2000 == 1999:
            log.flush()
    log.flush()
    log.stop()
    return path


@pytest.mark.parametrize(
    "wheels, selectors, unit",
    [
        (
            "doubles",
            [
                "/Drive/Module0/Distance",
                "/Drive/Module1/Distance",
                "-/Drive/Module2/Distance",
                "/Drive/Module3/Distance",
            ],
            "m",
        ),
        ("array", "/Drive/Rotations", "rot"),
        (
            "struct",
            (
                "/Drive/WheelPositions.frontLeft,/Drive/WheelPositions.rearLeft,"
                "/Drive/WheelPositions.rearRight,/Drive/WheelPositions.frontRight"
            ),
            "m",
        ),
    ],
    ids=["double-per-wheel", "double-array-rotations", "struct-fields"],
)
def test_wpilog_to_log(match, tmp_path, wheels, selectors, unit):
    path = write_log(tmp_path / "match.wpilog", match, wheels=wheels)
    s = read_wpilog_streams(
        path,
        match.robot,
        wheel_entries=selectors,
        wheel_unit=unit,
        truth_entry="/Mocap/Pose",
        gyro_entry="-/Gyro/AngleDeg",
        gyro_unit="deg",
    )
    # every stream on the log's clock (µs), from the first record kept
    np.testing.assert_allclose(s.wheel_t, match.tw - match.tw[0], atol=1e-12)
    np.testing.assert_allclose(s.truth_t, match.tp + LATENCY - match.tw[0], atol=1e-12)
    np.testing.assert_allclose(s.truth, match.pose, atol=1e-12)  # unwrapped, < −π
    np.testing.assert_allclose(s.wheel_angles, match.angles, atol=1e-12)
    np.testing.assert_allclose(
        s.gyro_theta, np.interp(match.tw, match.tp, match.pose[:, 2]), atol=1e-12
    )
    log, aligned, notes = wpilog_to_log(
        path, match.robot, wheel_entries=selectors, wheel_unit=unit, truth_entry="/Mocap/Pose"
    )
    # the 40 ms latency of the pose is found (wheels shifted onto the pose's clock)
    assert abs(aligned.offset_applied - LATENCY) < 3e-4
    assert any("wheels vs ground truth: time offset +" in n for n in notes)
    t_true = log.t + aligned.t0 - LATENCY + match.tw[0]  # on the motion's clock
    rows = np.rint((t_true - match.tp[0]) * 100).astype(int)
    np.testing.assert_allclose(t_true, match.tp[rows], atol=1e-9)
    np.testing.assert_allclose(log.truth, match.pose[rows], atol=1e-12)
    bound = 0.02**2 / 8 * match.max_accel + abs(aligned.offset_applied - LATENCY) * match.max_rate
    np.testing.assert_allclose(
        log.angles, resample(match.fine, match.fine_angles, t_true), atol=bound
    )


def test_pose_array_and_registry(match, tmp_path):
    path = write_log(tmp_path / "array.wpilog", match, wheels="array", truth="array")
    from omnikin.formats.robot_yaml import write_robot_yaml

    robot_file = write_robot_yaml(match.robot, tmp_path / "mecanum.yaml")
    with pytest.warns(LogNote, match="time offset"):
        log = convert_log(
            "wpilog",
            path,
            robot=str(robot_file),
            wheel_entries="/Drive/Rotations",
            wheel_unit="rot",
            truth_entry="/Mocap/PoseArray",
        )
    direct, _, _ = wpilog_to_log(
        path,
        match.robot,
        wheel_entries="/Drive/Rotations",
        wheel_unit="rot",
        truth_entry="/Mocap/PoseArray",
    )
    np.testing.assert_array_equal(log.angles, direct.angles)
    np.testing.assert_array_equal(log.truth, direct.truth)
    assert log.source == "wpilog array.wpilog"


def test_tracking_lost_dropped(match, tmp_path):
    lost = Match.__new__(Match)
    lost.__dict__.update(match.__dict__)
    lost.pose = match.pose.copy()
    lost.pose[50:60] = np.nan
    path = write_log(tmp_path / "lost.wpilog", lost, truth="array", gyro=False)
    s = read_wpilog_streams(
        path,
        match.robot,
        wheel_entries="/Drive/Module0/Distance,"
        "/Drive/Module1/Distance,-/Drive/Module2/Distance,"
        "/Drive/Module3/Distance",
        truth_entry="/Mocap/PoseArray",
    )
    assert s.truth.shape[0] == match.tp.size - 10
    assert s.notes == ("/Mocap/PoseArray: 10 non-finite poses (tracking lost) dropped",)


def test_wheels_only_offset_zero(match, tmp_path):
    path = write_log(tmp_path / "w.wpilog", match, gyro=False)
    log, aligned, _ = wpilog_to_log(
        path,
        match.robot,
        wheel_entries="/Drive/Module0/Distance,"
        "/Drive/Module1/Distance,-/Drive/Module2/Distance,"
        "/Drive/Module3/Distance",
    )
    assert log.truth is None and aligned.offset_applied == 0.0
    np.testing.assert_allclose(log.angles, match.angles, atol=1e-12)


def test_cli_convert_wpilog(match, tmp_path, capsys):
    from omnikin.cli import main
    from omnikin.formats.logs import read_log
    from omnikin.formats.robot_yaml import write_robot_yaml

    path = write_log(tmp_path / "m.wpilog", match, wheels="struct")
    robot_file = write_robot_yaml(match.robot, tmp_path / "mecanum.yaml")
    out = tmp_path / "m.csv"
    sel = ",".join(f"/Drive/WheelPositions.{n}" for n in WPILIB_TO_ROBOT)
    args = [
        "log",
        "convert",
        "--from",
        "wpilog",
        str(path),
        "--robot",
        str(robot_file),
        "--wheel-entries",
        sel,
        "--truth-entry",
        "/Mocap/Pose",
        "--gyro-entry",
        "-/Gyro/AngleDeg",
        "--gyro-unit",
        "deg",
        "--out",
        str(out),
    ]
    status = main(args)
    assert status == 0, capsys.readouterr().err
    assert "time offset" in capsys.readouterr().err
    log = read_log(out)
    assert log.gyro_theta is not None and log.truth is not None
    np.testing.assert_allclose(log.gyro_theta, log.truth[:, 2], atol=3e-3)
    # bad input: exit 2, one line, nothing written
    bad = tmp_path / "bad.csv"
    args[args.index("--wheel-entries") + 1] = "/Drive/WheelPositions.frontLeft"
    args[-1] = str(bad)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "1 selector for a robot of 4 wheels" in err and len(err.strip().splitlines()) == 1
    assert not bad.exists()


# ---------------------------------------------------------------------------------- bad input
@pytest.fixture(scope="module")
def struct_log(match, tmp_path_factory):
    return write_log(tmp_path_factory.mktemp("w") / "s.wpilog", match, wheels="struct")


@pytest.mark.parametrize(
    "kwargs, match_text",
    [
        (
            dict(wheel_entries="/Nope,/Nope,/Nope,/Nope"),
            r"no records of entry /Nope; the log has /Drive/WheelPositions, /Gyro/AngleDeg, /Mocap/Pose",
        ),
        (
            dict(wheel_entries="/Drive/WheelPositions"),
            (
                r"entry /Drive/WheelPositions is a struct:MecanumDriveWheelPositions: choose a field "
                r"\(frontLeft, frontRight, rearLeft, rearRight\)"
            ),
        ),
        (
            dict(wheel_entries=["/Drive/WheelPositions.frontLeft"] * 3),
            "3 selectors for a robot of 4 wheels",
        ),
        (
            dict(
                wheel_entries=["/Drive/WheelPositions.frontLeft"] * 4, truth_entry="/Gyro/AngleDeg"
            ),
            r"truth: entry /Gyro/AngleDeg is double; expected struct:Pose2d or double\[\]",
        ),
        (dict(wheel_entries=["/Gyro/AngleDeg[2]"] * 4), r"entry /Gyro/AngleDeg is a single number"),
        (
            dict(wheel_entries=["/Drive/WheelPositions.frontLeft"] * 4, wheel_unit="in"),
            "wheel_unit = 'in': must be 'm', 'rot' or 'rad'",
        ),
        (dict(wheel_entries=["a[b"] * 4), r"expected an entry name, NAME\[k\] or NAME.field"),
        (
            dict(wheel_entries=["/Drive/WheelPositions.frontLeft"] * 4, max_records=100),
            "more than 100 records in the chosen entries",
        ),
    ],
    ids=[
        "missing",
        "struct-no-field",
        "count",
        "truth-type",
        "index-of-number",
        "unit",
        "selector",
        "too-many",
    ],
)
def test_bad_entries(match, struct_log, kwargs, match_text):
    with pytest.raises(ConfigError, match=match_text):
        read_wpilog_streams(struct_log, match.robot, **kwargs)


def test_array_too_short(match, tmp_path):
    path = write_log(tmp_path / "a.wpilog", match, wheels="array")
    with pytest.raises(
        ConfigError,
        match=r"entry /Drive/Rotations record 1 has 4 elements; "
        r"element 7 was asked for",
    ):
        read_wpilog_streams(path, match.robot, wheel_entries=["/Drive/Rotations[7]"] * 4)


def test_cut_and_damaged_logs(match, tmp_path):
    """A log cut short (the robot lost power) reads what it holds; one whose records are
    damaged before an entry's first record says so."""
    path = write_log(tmp_path / "full.wpilog", match, wheels="struct", gyro=False)
    data = path.read_bytes()
    sel = ",".join(f"/Drive/WheelPositions.{n}" for n in WPILIB_TO_ROBOT)
    cut = tmp_path / "cut.wpilog"
    cut.write_bytes(data[: len(data) // 4])  # the wheel records come first
    s = read_wpilog_streams(cut, match.robot, wheel_entries=sel)
    assert 10 < s.wheel_t.size < match.tw.size
    np.testing.assert_allclose(s.wheel_angles, match.angles[: s.wheel_t.size], atol=1e-12)
    damaged = tmp_path / "damaged.wpilog"
    i = len(data) // 3
    damaged.write_bytes(data[:i] + b"\xff" * 64 + data[i + 64 :])
    with pytest.raises(
        ConfigError,
        match=r"entry /Mocap/Pose \(struct:Pose2d\) has no records "
        r"\(a log cut short or damaged\?\)",
    ):
        read_wpilog_streams(damaged, match.robot, wheel_entries=sel, truth_entry="/Mocap/Pose")


def test_not_a_wpilog(match, tmp_path):
    bad = tmp_path / "x.wpilog"
    bad.write_bytes(b"WPILOG?" + bytes(64))
    with pytest.raises(ConfigError, match=r"not a WPILib data log \(.wpilog\)"):
        read_wpilog_streams(bad, match.robot, wheel_entries="/x")
    with pytest.raises(ConfigError, match="no such file"):
        read_wpilog_streams(tmp_path / "none.wpilog", match.robot, wheel_entries="/x")
