"""``omnikin simulate SCENARIO --log run.bag`` (issue 21, item 6): a run as a ROS 2 bag (rosbag2,
MCAP storage) read back with the same reader as real bags (``rosbags``): topics and types,
/tf_static transient local, stamps = simulation time, poses and wheel angles equal to the run's,
/odom's twist and /cmd_vel exact, written atomically, and the errors."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability
from rosbags.rosbag2 import Reader as Reader2
from rosbags.typesys import Stores, get_typestore

import omnikin
from omnikin import presets
from omnikin.cli import main
from omnikin.errors import ConfigError, MissingDependencyError, SimulationError
from omnikin.formats.robot_file import robot_from_mapping
from omnikin.files import parse_yaml
from omnikin.geometry import integrate_body_twist
from omnikin.interop.bag_write import BAG_TOPICS, write_bag
from omnikin.interop.bags import bag_to_log, read_bag_streams, require_rosbags
from omnikin.kinematics.odometry import odometry_step

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = (
    ROOT
    / "src"
    / "omnikin"
    / "data"
    / "examples"
    / "scenarios"
    / "fig08_four_mecanum_static_model.yaml"
)


@pytest.fixture(scope="module")
def run():
    return omnikin.simulate(
        presets.four_mecanum(),
        omnikin.ExponentialController(0.8),
        omnikin.StaticTarget((1.0, -0.5, 2.5)),
        (0.2, 0.1, -3.0),
        duration=4.0,
        dt=0.01,
    )


def messages(path):
    """{topic: [(log time ns, message)]} with rosbags' reader (a folder: rosbag2)."""
    out = {}
    reader = Reader2(path)
    with reader:
        ts = get_typestore(Stores.ROS2_HUMBLE)
        for conn, ns, raw in reader.messages():
            out.setdefault(conn.topic, []).append((ns, ts.deserialize_cdr(raw, conn.msgtype)))
        connections = {c.topic: c for c in reader.connections}
    return out, connections


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_round_trip(run, tmp_path, storage):
    path = write_bag(run, tmp_path / "run.bag", storage=storage, start_time=1.7e9)
    assert sorted(p.suffix for p in path.iterdir()) == sorted(
        [".yaml", "." + ("mcap" if storage == "mcap" else "db3")]
    )
    msgs, conns = messages(path)
    assert {t: c.msgtype for t, c in conns.items()} == BAG_TOPICS
    # /tf_static: latched (transient local), once; the others volatile
    assert (
        conns["/tf_static"].ext.offered_qos_profiles[0].durability == QosDurability.TRANSIENT_LOCAL
    )
    assert conns["/odom"].ext.offered_qos_profiles[0].durability == QosDurability.VOLATILE
    k = run.t.size
    assert [len(msgs[t]) for t in BAG_TOPICS] == [k, k, k, 1, k]
    stamps = np.array([ns for ns, _ in msgs["/odom"]])
    np.testing.assert_array_equal(stamps, 1_700_000_000 * 10**9 + np.rint(run.t * 1e9))
    for ns, m in msgs["/odom"][:3]:
        assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == ns
    # /odom and /tf poses are the run's (θ unwrapped by the reader)
    s = read_bag_streams(path, run.robot, wheels_topic="/joint_states", truth_topic="/odom")
    np.testing.assert_allclose(s.truth, run.pose, rtol=0, atol=1e-12)
    s_tf = read_bag_streams(
        path,
        run.robot,
        wheels_topic="/joint_states",
        truth_topic="/tf",
        truth_frames=("odom", "base_link"),
    )
    np.testing.assert_allclose(s_tf.truth, run.pose, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.wheel_t, run.t, rtol=0, atol=1e-12)
    # /joint_states: dead reckoning on the wheel angles reproduces the run (exact integrator)
    pose = run.pose[0].copy()
    for d in np.diff(s.wheel_angles, axis=0):
        pose, _, _ = odometry_step(run.robot, pose, d)
    np.testing.assert_allclose(pose, run.pose[-1], rtol=0, atol=1e-10)
    velocity = np.array([m.velocity for _, m in msgs["/joint_states"]])
    np.testing.assert_array_equal(velocity, run.wheel_speeds)
    assert list(msgs["/joint_states"][0][1].name) == ["W1", "W2", "W3", "W4"]
    # /odom's twist takes each pose exactly to the next; /cmd_vel is G_b†·u
    twist = np.array(
        [
            (m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z)
            for _, m in msgs["/odom"]
        ]
    )
    np.testing.assert_allclose(
        integrate_body_twist(run.pose[:-1], twist[:-1], 0.01), run.pose[1:], rtol=0, atol=1e-12
    )
    # … and equals WPILib's Pose2d.log (an independent SE(2) logarithm) divided by dt
    wpimath = pytest.importorskip("wpimath.geometry")
    for i in range(0, k - 1, 37):
        a, b = (wpimath.Pose2d(p[0], p[1], wpimath.Rotation2d(p[2])) for p in run.pose[i : i + 2])
        ref = a.log(b)
        np.testing.assert_allclose(
            twist[i] * 0.01, (ref.dx, ref.dy, ref.dtheta), rtol=0, atol=1e-12
        )
    cmd = np.array([(m.linear.x, m.linear.y, m.angular.z) for _, m in msgs["/cmd_vel"]])
    np.testing.assert_allclose(cmd, run.robot.body_twist(run.wheel_speeds), rtol=0, atol=1e-12)
    # /tf_static: the wheel links where the robot's wheels are, yawed by α_i
    ((_, static),) = msgs["/tf_static"]
    for tf, w in zip(static.transforms, run.robot.wheels):
        assert tf.header.frame_id == "base_link"
        assert (tf.transform.translation.x, tf.transform.translation.y) == (w.x, w.y)
    # the robot file rides along in the metadata
    meta = parse_yaml((path / "metadata.yaml").read_text())
    robot = robot_from_mapping(
        parse_yaml(meta["rosbag2_bagfile_information"]["custom_data"]["omnikin.robot"])
    )
    np.testing.assert_allclose(robot.body_jacobian, run.robot.body_jacobian, atol=1e-12)


def test_mcap_for_foxglove(run, tmp_path):
    """The storage file is an MCAP of the ros2 profile (ros2msg schemas, CDR messages), with the
    QoS where ros2 bag play looks for it: what Foxglove and ros2 bag play open."""
    mcap_reader = pytest.importorskip("mcap.reader")
    path = write_bag(run, tmp_path / "run.bag", every=50)
    with open(path / "run.bag.mcap", "rb") as fh:
        reader = mcap_reader.make_reader(fh)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
    channels = {c.topic: c for c in summary.channels.values()}
    assert set(channels) == set(BAG_TOPICS)
    for topic, c in channels.items():
        schema = summary.schemas[c.schema_id]
        assert (c.message_encoding, schema.encoding, schema.name) == (
            "cdr",
            "ros2msg",
            BAG_TOPICS[topic],
        )
    qos = parse_yaml(channels["/tf_static"].metadata["offered_qos_profiles"])
    assert qos[0]["durability"] == 1 and qos[0]["depth"] == 1  # 1 = transient local


def test_every_and_highlevel_reader(run, tmp_path):
    path = write_bag(run, tmp_path / "run", every=7)  # a folder not named .bag
    with AnyReader([path]) as bag:
        counts = {c.topic: c.msgcount for c in bag.connections}
    assert counts == {
        "/odom": 58,
        "/joint_states": 58,
        "/tf": 58,
        "/tf_static": 1,
        "/cmd_vel": 58,
    }  # 400 samples: 0, 7, …, 399
    # the clocks agree: the fitted offset is a small fraction of the 70 ms step
    conv = bag_to_log(path, run.robot, wheels_topic="/joint_states", truth_topic="/odom")
    assert abs(conv.aligned.offset_applied) < 0.03 * 0.07
    conv = bag_to_log(
        path, run.robot, wheels_topic="/joint_states", truth_topic="/odom", offset=0.0
    )
    np.testing.assert_allclose(conv.log.truth, run.pose[0:400:7], rtol=0, atol=1e-12)
    np.testing.assert_allclose(conv.log.t, run.t[0:400:7], rtol=0, atol=1e-12)


def test_cli_simulate_log_bag(tmp_path, capsys):
    out, bag = tmp_path / "out", tmp_path / "run.bag"
    assert (
        main(["simulate", str(SCENARIO), "--out", str(out), "--log", str(bag), "--log-every", "10"])
        == 0
    )
    assert "(ROS 2 bag, MCAP storage: ros2 bag play" in capsys.readouterr().out
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "run.bag.mcap"]
    csv = np.loadtxt(out / f"{SCENARIO.stem}.csv", delimiter=",", skiprows=1)
    s = read_bag_streams(
        bag, presets.four_mecanum(), wheels_topic="/joint_states", truth_topic="/odom"
    )
    rows = np.r_[0 : csv.shape[0] : 10, csv.shape[0] - 1]
    np.testing.assert_allclose(s.truth, csv[rows, 1:4], rtol=0, atol=1e-12)
    # a second run replaces the bag; leftovers of the staging folder never remain
    assert main(["simulate", str(SCENARIO), "--out", str(out), "--log", str(bag)]) == 0
    with AnyReader([bag / "run.bag.mcap"]) as reader:
        assert {c.topic: c.msgcount for c in reader.connections}["/odom"] == csv.shape[0]
    assert sorted(os.listdir(tmp_path)) == ["out", "run.bag"]


@pytest.mark.parametrize(
    "setup, log, match",
    [
        ("folder", "notabag.bag", "exists and is not a rosbag2 folder"),
        (None, "run.txt", "the file name must end in .mcap (Foxglove MCAP) or .bag (ROS 2 bag)"),
        ("file", "plain.bag", "exists and is not a rosbag2 folder"),
    ],
    ids=["foreign-folder", "suffix", "foreign-file"],
)
def test_cli_bad_log(tmp_path, capsys, setup, log, match):
    target = tmp_path / log
    if setup == "folder":
        target.mkdir()
        (target / "keep.txt").write_text("mine")
    elif setup == "file":
        target.write_text("mine")
    out = tmp_path / "out"
    assert main(["simulate", str(SCENARIO), "--out", str(out), "--log", str(target)]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1
    assert not out.exists()  # nothing written
    if setup == "folder":
        assert (target / "keep.txt").read_text() == "mine"


def test_failure_leaves_old_bag_and_no_outputs(tmp_path, monkeypatch, capsys):
    out, bag = tmp_path / "out", tmp_path / "run.bag"
    assert (
        main(["simulate", str(SCENARIO), "--out", str(out), "--log", str(bag), "--log-every", "50"])
        == 0
    )
    before = (bag / "run.bag.mcap").read_bytes()
    csv_before = (out / f"{SCENARIO.stem}.csv").read_bytes()
    import omnikin.interop.bag_write as bw

    def broken(result, path, **kw):
        Path(path).mkdir()
        (Path(path) / "metadata.yaml").write_text("half")
        raise SimulationError("disk full (simulated)")

    monkeypatch.setattr(bw, "write_bag", broken)
    assert main(["simulate", str(SCENARIO), "--out", str(out), "--log", str(bag)]) == 2
    assert "disk full (simulated)" in capsys.readouterr().err
    assert (bag / "run.bag.mcap").read_bytes() == before  # the old bag, untouched
    assert (out / f"{SCENARIO.stem}.csv").read_bytes() == csv_before
    assert sorted(os.listdir(tmp_path)) == ["out", "run.bag"]  # no staging folder left


def test_robot_with_fewer_wheels_refused(run, tmp_path):
    path = write_bag(run, tmp_path / "run.bag", every=40)
    with pytest.raises(
        ConfigError, match="name wheel 4 but the robot has 3 wheels: is it the right robot file"
    ):
        read_bag_streams(path, presets.three_omni(), wheels_topic="/joint_states")
    s = read_bag_streams(
        path,
        presets.three_omni(),
        wheels_topic="/joint_states",
        joint_map={"W1": 1, "W2": 2, "W3": 3},
    )  # on purpose: allowed
    np.testing.assert_array_equal(s.wheel_angles.shape, (11, 3))


def test_write_bag_errors(run, tmp_path):
    with pytest.raises(SimulationError, match="storage = 'zip': must be 'mcap' or 'sqlite3'"):
        write_bag(run, tmp_path / "a", storage="zip")
    with pytest.raises(SimulationError, match="every = 0: must be an integer >= 1"):
        write_bag(run, tmp_path / "a", every=0)
    with pytest.raises(SimulationError, match="joint_names: expected 4 different names"):
        write_bag(run, tmp_path / "a", joint_names=["a", "a", "b", "c"])
    assert not (tmp_path / "a").exists()


def test_missing_rosbags(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)
    with pytest.raises(MissingDependencyError, match=r'pip install "omnikin\[logs\]"'):
        require_rosbags()
