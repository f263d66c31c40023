"""omnikin's log CSV (formats/logs.py), the OptiOdom converter and ``omnikin log convert``."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin.cli import main
from omnikin.data import example_path
from omnikin.errors import ConfigError
from omnikin.formats import logs as logs_mod
from omnikin.formats.log_convert import CONVERTERS, convert_log
from omnikin.formats.logs import WheelLog, counts_to_angles, read_log, write_log
from omnikin.formats.robot_file import load_robot_file
from omnikin.interop.optiodom import (
    OptiOdomMetadata,
    convert_optiodom,
    optiodom_robot,
    read_optiodom_metadata,
    read_optiodom_run,
)

LOGS = example_path("logs")
ROBOTS = example_path("robots")


def _write(tmp_path, text, name="run.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


# ------------------------------------------------------------------ reading and writing
def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(1)
    n = 500
    log = WheelLog(
        t=np.cumsum(rng.uniform(0.001, 0.02, n)),
        angles=rng.normal(size=(n, 4)),
        truth=rng.normal(size=(n, 3)) * [1, 1, 0.1],
        gyro_theta=rng.normal(size=n) * 0.1,
        gyro_rate=rng.normal(size=n),
        source="x",
    )
    path = write_log(tmp_path / "r.csv", log)
    back = read_log(path, n_wheels=4)
    for name in ("t", "angles", "truth", "gyro_theta", "gyro_rate"):
        np.testing.assert_array_equal(getattr(back, name), getattr(log, name))
    assert back.source == str(path)
    assert (tmp_path / "r.csv").read_text().splitlines()[0] == (
        "t,angle_1,angle_2,angle_3,angle_4,x_true,y_true,theta_true,gyro_theta,gyro_rate"
    )


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False), min_size=6, max_size=30)
)
def test_any_finite_angles_round_trip(tmp_path_factory, values):
    a = np.array(values[: len(values) // 3 * 3], dtype=float).reshape(-1, 3)
    if a.shape[0] < 2:
        return
    log = WheelLog(t=np.arange(a.shape[0]) * 0.5, angles=a)
    p = write_log(tmp_path_factory.mktemp("h") / "h.csv", log)
    np.testing.assert_array_equal(read_log(p).angles, a)


def test_columns_in_any_order_and_wrapped_heading_unwrapped(tmp_path):
    p = _write(
        tmp_path,
        "theta_true,angle_2,t,angle_1,angle_3,y_true,x_true\n"
        "3.1,2,0,1,3,5,4\n-3.1,20,1,10,30,50,40\n",
    )
    log = read_log(p, n_wheels=3)
    assert log.angles.tolist() == [[1, 2, 3], [10, 20, 30]]
    assert log.truth[:, :2].tolist() == [[4, 5], [40, 50]]
    assert log.truth[1, 2] == pytest.approx(-3.1 + 2 * math.pi, abs=1e-12)


def test_counts_scalar_and_per_wheel(tmp_path):
    p = _write(tmp_path, "t,count_1,count_2,count_3\n0,0,0,0\n1,1024,-512,2048\n")
    np.testing.assert_allclose(
        read_log(p, counts_per_revolution=1024).angles[1],
        [2 * math.pi, -math.pi, 4 * math.pi],
        rtol=0,
        atol=1e-15,
    )
    np.testing.assert_allclose(
        read_log(p, counts_per_revolution=[1024, 512, 2048]).angles[1],
        [2 * math.pi, -2 * math.pi, 2 * math.pi],
        rtol=0,
        atol=1e-15,
    )
    with pytest.raises(
        ConfigError,
        match=r"counts_per_revolution = -1: must be one positive "
        r"number or 3 \(one per wheel\)",
    ):
        read_log(p, counts_per_revolution=-1)
    with pytest.raises(
        ConfigError,
        match=r"run.csv: header: count_1 \.\. count_3 columns need "
        r"the encoder counts per wheel revolution",
    ):
        read_log(p)


def test_robot_file_counts_per_revolution(tmp_path):
    spec = load_robot_file(ROBOTS / "optiodom_omni3.yaml")
    assert spec.counts_per_revolution == 12 * 1024
    assert spec.tracker == (0.0, 0.0, 0.0)
    bad = _write(tmp_path, "preset: three_omni\ncounts_per_revolution: [1, 2]\n", "r.yaml")
    with pytest.raises(ConfigError, match=r"r.yaml: counts_per_revolution = a list of 2 entries"):
        load_robot_file(bad)


@pytest.mark.parametrize(
    "text, kw, message",
    [
        (
            "t,angle_1,angle_2\n0,0,0\n1,1,2\n",
            {"n_wheels": 3},
            r"run.csv: header: 2 wheel columns \(angle_1 \.\. angle_2\), but the robot has 3 wheels",
        ),
        (
            "t,angle_1,angle_2,angle_3\n0,0,0,0\n1,1,2,3\n1,2,3,4\n",
            {},
            r"run.csv: row 3, column t: t = 1.0 s does not increase \(row 2: t = 1.0 s\)",
        ),
        (
            "t,angle_1,angle_2,angle_3\n0,0,0,0\n1,1,nan,3\n",
            {},
            r"run.csv: row 2, column angle_2: NaN; every sample must be a finite number",
        ),
        (
            "t,angle_1,angle_2,angle_3\n0,0,0,0\n1,1,inf,3\n",
            {},
            r"run.csv: row 2, column angle_2: infinite",
        ),
        (
            "t,angle_1,angle_2,angle_3\n0,0,0,0\n1,1,sk-secret,3\n",
            {},
            r"^[^k]*run.csv: row 2, column angle_2: not a decimal number$",
        ),
        (
            "t,angle_1,angle_2,angle_3\n0,0,0,0\n1,1,3\n",
            {},
            r"run.csv: row 2: 3 values, but the header has 4 columns",
        ),
        (
            "t,angle_1,angle_2,angle_3\n0,0,0\n1,1,3\n",
            {},
            r"run.csv: row 1: 3 values, but the header has 4 columns",
        ),
        (
            "t,angle_1,password,angle_2\n0,0,0,0\n",
            {},
            r"run.csv: header, column 3: unknown column name; expected t, angle_<i>",
        ),
        ("t,angle_1,angle_1,angle_2\n0,0,0,0\n", {}, r"header, column 3: a second column"),
        ("angle_1,angle_2,angle_3\n0,0,0\n", {}, r"header: no column t"),
        ("t,x_true\n0,0\n", {}, r"header: no wheel columns"),
        ("t,angle_1,count_2,angle_3\n0,0,0,0\n", {}, r"both angle_<i> and count_<i> columns"),
        ("t,angle_1,angle_3,angle_4\n0,0,0,0\n", {}, r"angle_2 is missing"),
        (
            "t,angle_1,angle_2,angle_3,x_true,theta_true\n0,0,0,0,0,0\n",
            {},
            r"ground truth needs x_true, y_true, theta_true; y_true missing",
        ),
        ("", {}, r"run.csv: empty log"),
        ("t,angle_1,angle_2,angle_3\n0,0,0,0\n", {}, r"1 sample\(s\): a log needs at least 2 rows"),
    ],
)
def test_bad_logs(tmp_path, text, kw, message):
    with pytest.raises(ConfigError, match=message) as info:
        read_log(_write(tmp_path, text), **kw)
    assert "secret" not in str(info.value) and "password" not in str(info.value)


def test_bounded(tmp_path, monkeypatch):
    p = _write(tmp_path, "t,angle_1,angle_2,angle_3\n" + "".join(f"{k},0,0,0\n" for k in range(50)))
    monkeypatch.setattr(logs_mod, "MAX_LOG_BYTES", 100)
    with pytest.raises(ConfigError, match=r"run.csv: log is \d+ bytes; the limit is 100 bytes"):
        read_log(p)
    monkeypatch.setattr(logs_mod, "MAX_LOG_BYTES", 10**9)
    monkeypatch.setattr(logs_mod, "MAX_LOG_ROWS", 10)
    with pytest.raises(ConfigError, match=r"more than 10 samples; split the log"):
        read_log(p)
    with pytest.raises(ConfigError, match=r"not a regular file"):
        read_log(tmp_path)
    (tmp_path / "bin.csv").write_bytes(b"t,angle_1,angle_2,angle_3\n0,0,0,\xff\n")
    with pytest.raises(ConfigError, match=r"bin.csv: not UTF-8 text"):
        read_log(tmp_path / "bin.csv")


def test_wheel_log_checks_python_values():
    with pytest.raises(
        ConfigError, match=r"<log>: t has shape \(1,\): expected \(N,\) with N >= 2"
    ):
        WheelLog(t=[0.0], angles=[[0, 0, 0]])
    with pytest.raises(ConfigError, match=r"truth has shape \(2, 2\): expected \(2, 3\)"):
        WheelLog(t=[0, 1], angles=np.zeros((2, 3)), truth=np.zeros((2, 2)))
    with pytest.raises(ConfigError, match=r"row 2, column gyro_rate: NaN"):
        WheelLog(t=[0, 1], angles=np.zeros((2, 3)), gyro_rate=[0, np.nan])
    log = WheelLog(t=[0, 1], angles=np.zeros((2, 3)), source="a.csv")
    with pytest.raises(
        ConfigError,
        match=r"a.csv: no ground-truth columns \(x_true, y_true, "
        r"theta_true\): calibrate",
    ):
        log.require_truth("calibrate needs them")
    assert not log.angles.flags.writeable
    assert "2 samples" in repr(log)


def test_write_is_atomic(tmp_path):
    p = tmp_path / "keep.csv"
    p.write_text("old")
    with pytest.raises(ConfigError):
        write_log(p, "not a log")
    assert p.read_text() == "old"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["keep.csv"]


def test_counts_to_angles_doc():
    np.testing.assert_allclose(counts_to_angles(np.array([[4.0]]), 8), [[math.pi]], atol=1e-15)


# ------------------------------------------------------------------ OptiOdom
def _upstream_j(meta: OptiOdomMetadata) -> np.ndarray:
    """Upstream's J (simulateRobot_omni3.m / _omni4.m), surface displacements → body motion."""
    if meta.kind == "omni3":
        (length,) = meta.lengths
        s3 = math.sqrt(3.0)
        return np.array([[-s3 / 3, s3 / 3, 0], [-1 / 3, -1 / 3, 2 / 3], [-1 / (3 * length)] * 3])
    l1, l2 = meta.lengths
    return np.array(
        [[1 / 4, -1 / 4, 1 / 4, -1 / 4], [-1 / 4, -1 / 4, 1 / 4, 1 / 4], [-1 / (2 * (l1 + l2))] * 4]
    )


@pytest.mark.parametrize("ds", ["221220201934", "080920201015"], ids=["omni3", "omni4"])
def test_nominal_robot_is_upstreams_kinematics(ds):
    meta = read_optiodom_metadata(LOGS / f"{ds}_metadata.csv")
    robot = optiodom_robot(meta)
    # G_b† maps wheel angles to body motion; upstream's J maps surface displacements r·Δφ
    r = np.array(meta.diameters) / 2
    np.testing.assert_allclose(robot.body_pseudo_inverse, _upstream_j(meta) * r, rtol=0, atol=1e-12)
    shipped = load_robot_file(ROBOTS / f"optiodom_{meta.kind}.yaml")
    np.testing.assert_allclose(
        shipped.robot.body_pseudo_inverse, robot.body_pseudo_inverse, rtol=0, atol=1e-13
    )
    assert shipped.counts_per_revolution == meta.counts_per_revolution


def test_optiodom_run_is_cumulative_and_matches_shipped_conversion():
    meta = read_optiodom_metadata(LOGS / "221220201934_metadata.csv")
    raw = np.loadtxt(LOGS / "221220201934_run-01.csv", delimiter=",")
    log = read_optiodom_run(LOGS / "221220201934_run-01.csv", meta)
    np.testing.assert_allclose(
        log.angles, np.cumsum(raw[:, 4:], axis=0) * 2 * math.pi / 12288, rtol=0, atol=1e-12
    )
    np.testing.assert_array_equal(log.truth[:, :2], raw[:, 1:3])
    shipped = read_log(LOGS / "omni3_square_run-01.csv", n_wheels=3)
    np.testing.assert_array_equal(shipped.angles, log.angles)
    np.testing.assert_array_equal(shipped.truth, log.truth)
    # the metadata beside the run is found by its name
    np.testing.assert_array_equal(
        convert_optiodom(LOGS / "221220201934_run-01.csv").angles, log.angles
    )


def test_optiodom_bad_input(tmp_path):
    bad = _write(tmp_path, "type,diff\nngear,1\n", "m.csv")
    with pytest.raises(ConfigError, match=r"m.csv: row type: expected omni3 or omni4"):
        read_optiodom_metadata(bad)
    bad = _write(tmp_path, "type,omni3\nngear,12\nencRes,1024\nLi,0.195\nDi,0.1,0.1\n", "m.csv")
    with pytest.raises(ConfigError, match=r"m.csv: row Di: expected 3 positive numbers"):
        read_optiodom_metadata(bad)
    meta = read_optiodom_metadata(LOGS / "221220201934_metadata.csv")
    run = _write(tmp_path, "0,0,0,0,0,0\n0.04,0,0,0,1,1\n", "x_run-01.csv")
    with pytest.raises(ConfigError, match=r"x_run-01.csv: 6 columns; an OptiOdom omni3 run has 7"):
        read_optiodom_run(run, meta)
    run = _write(tmp_path, "0,0,0,0,0,0,0\n0.04,0,0,0,1,oops,1\n", "x_run-01.csv")
    with pytest.raises(
        ConfigError,
        match=r"row 2, column odo_2: not a decimal number \(an "
        r"OptiOdom run file has no header\)",
    ):
        read_optiodom_run(run, meta)
    with pytest.raises(ConfigError, match=r"give the data set's metadata file"):
        convert_optiodom(run)


def test_converter_registry():
    assert "optiodom" in CONVERTERS
    with pytest.raises(ConfigError, match=r"--from nosuch: unknown log source"):
        convert_log("nosuch", "x.csv")
    with pytest.raises(
        ConfigError,
        match=r"--topic: not an option of --from optiodom \(it "
        r"takes: --metadata\)",
    ):
        convert_log("optiodom", "x.csv", topic="/joint_states")


# ------------------------------------------------------------------ CLI
def test_cli_convert(tmp_path, capsys):
    out = tmp_path / "o" / "run.csv"
    assert (
        main(
            [
                "log",
                "convert",
                "--from",
                "optiodom",
                str(LOGS / "221220201643_run-01.csv"),
                "--metadata",
                str(LOGS / "221220201643_metadata.csv"),
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert "1475 samples over 58.96 s, 3 wheels, ground truth" in capsys.readouterr().out
    log = read_log(out, n_wheels=3)
    assert log.has_truth and len(log) == 1475


def test_cli_convert_bad_input_writes_nothing(tmp_path, capsys):
    bad = _write(tmp_path, "1,2,3\n", "bad_run-01.csv")
    meta = LOGS / "221220201643_metadata.csv"
    out = tmp_path / "out.csv"
    assert (
        main(
            [
                "log",
                "convert",
                "--from",
                "optiodom",
                str(bad),
                "--metadata",
                str(meta),
                "--out",
                str(out),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "bad_run-01.csv: 3 columns" in err and "Traceback" not in err
    assert not out.exists()
    assert (
        main(
            [
                "log",
                "convert",
                "--from",
                "optiodom",
                str(bad),
                "--metadata",
                str(meta),
                "--out",
                str(bad),
            ]
        )
        == 2
    )
    assert "would overwrite the input" in capsys.readouterr().err
    assert bad.read_text() == "1,2,3\n"
    assert sorted(os.listdir(tmp_path)) == ["bad_run-01.csv"]
