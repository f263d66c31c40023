"""ROS bags in (issue 21, item 1): rosbag1 and rosbag2 (sqlite3, MCAP) written here with the
``rosbags`` writers — JointState wheels, PoseStamped / Odometry / tf ground truth, an Imu — read
back as an omnikin wheel log."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

pytest.importorskip("rosbags")

from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin, Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from omnikin import presets
from omnikin.errors import ConfigError
from omnikin.formats.align import resample, wheel_rates_from_truth
from omnikin.formats.log_convert import convert_log
from omnikin.formats.log_sources import LogNote
from omnikin.interop.bags import bag_to_log, read_bag_streams, wheel_aliases, yaw_from_quaternion

EPOCH_NS = 1_766_000_000 * 10**9  # header stamps as a real robot's: since 1970
LAG = 0.031  # the wheel stamps are 31 ms late
JOINTS = [
    "front_left_wheel_joint",
    "rear_left_wheel_joint",
    "rear_right_wheel_joint",
    "front_right_wheel_joint",
]


def motion(t):
    return np.column_stack(
        [
            0.5 * np.sin(0.6 * t) + 0.2 * np.sin(1.9 * t),
            0.3 * np.sin(0.45 * t + 1.0) + 0.1 * np.cos(2.1 * t),
            1.5 * np.sin(0.33 * t) + 0.2 * np.sin(1.2 * t) + 2.5,
        ]
    )  # |θ| > π


class Run:
    """A mecanum robot's motion: truth at 120 Hz, wheel angles at 100 Hz."""

    def __init__(self, duration=12.0):
        self.robot = presets.four_mecanum()
        fine = np.arange(0.0, duration + 1.0, 1e-3)
        pose = motion(fine)
        u = wheel_rates_from_truth(self.robot, fine, pose)
        angles = np.vstack([np.zeros(4), np.cumsum(0.5 * (u[1:] + u[:-1]) * 1e-3, axis=0)])
        self.fine, self.fine_pose, self.fine_angles = fine, pose, angles
        self.tt = np.arange(0.2, duration, 1 / 120)
        self.truth = resample(fine, pose, self.tt)
        self.tw = np.arange(0.2, duration, 1 / 100)
        self.angles = resample(fine, angles, self.tw)
        self.rates = resample(fine, u, self.tw)
        self.max_rate = np.abs(u).max()
        self.max_accel = np.abs(np.gradient(u, fine, axis=0)).max()


@pytest.fixture(scope="module")
def run():
    return Run()


def _ns(t):
    return EPOCH_NS + int(round(t * 1e9))


class Bag:
    """Write messages with rosbags' writers: kind 'ros1', 'sqlite3' or 'mcap'."""

    def __init__(self, path, kind):
        self.kind = kind
        self.ts = get_typestore(Stores.ROS1_NOETIC if kind == "ros1" else Stores.ROS2_HUMBLE)
        if kind == "ros1":  # rosbags' ROS 1 store has no tf2_msgs: its definition, as ROS's
            self.ts.register(
                get_types_from_msg(
                    "geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"
                )
            )
        if kind == "ros1":
            self.writer = Writer1(path)
        else:
            self.writer = Writer2(
                path,
                version=9,
                storage_plugin=(StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3),
            )
        self.conns = {}
        self.T = self.ts.types

    def __enter__(self):
        self.writer.open()
        return self

    def __exit__(self, *exc):
        self.writer.close()

    def header(self, t, frame=""):
        ns = 0 if t is None else _ns(t)
        stamp = self.T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        if self.kind == "ros1":
            return self.T["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id=frame)
        return self.T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def write(self, topic, msgtype, t_log, msg):
        if topic not in self.conns:
            self.conns[topic] = self.writer.add_connection(topic, msgtype, typestore=self.ts)
        data = (
            self.ts.serialize_ros1(msg, msgtype)
            if self.kind == "ros1"
            else self.ts.serialize_cdr(msg, msgtype)
        )
        self.writer.write(self.conns[topic], _ns(t_log), data)

    def quat(self, theta):
        return self.T["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(theta / 2), w=math.cos(theta / 2)
        )

    def pose(self, x, y, theta):
        T = self.T
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0), orientation=self.quat(theta)
        )

    def transform(self, t, parent, child, x, y, theta):
        T = self.T
        return T["geometry_msgs/msg/TransformStamped"](
            header=self.header(t, parent),
            child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](
                translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0),
                rotation=self.quat(theta),
            ),
        )

    def joint_states(
        self,
        run,
        topic="/joint_states",
        names=JOINTS,
        order=(3, 0, 2, 1),
        signs=(1, 1, 1, 1),
        velocity_only=False,
        zero_stamps=False,
    ):
        """Wheel joints in the order ``order`` (robot wheel indices), plus a steering joint."""
        js = self.T["sensor_msgs/msg/JointState"]
        for k, t in enumerate(run.tw):
            stamp_t = t + LAG
            pos = [signs[i] * run.angles[k, i] for i in order] + [0.1]
            vel = [signs[i] * run.rates[k, i] for i in order] + [0.0]
            self.write(
                topic,
                "sensor_msgs/msg/JointState",
                stamp_t + 0.002,
                js(
                    header=self.header(None if zero_stamps else stamp_t),
                    name=[names[i] for i in order] + ["caster_joint"],
                    position=np.array([] if velocity_only else pos, dtype=float),
                    velocity=np.array(vel, dtype=float),
                    effort=np.array([], dtype=float),
                ),
            )

    def truth(self, run, kind, topic):
        T = self.T
        for k, t in enumerate(run.tt):
            x, y, th = run.truth[k]
            if kind == "pose":
                msg = T["geometry_msgs/msg/PoseStamped"](
                    header=self.header(t, "world"), pose=self.pose(x, y, th)
                )
                msgtype = "geometry_msgs/msg/PoseStamped"
            elif kind == "odom":
                cov = np.zeros(36)
                twist = T["geometry_msgs/msg/Twist"](
                    linear=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                    angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                )
                msg = T["nav_msgs/msg/Odometry"](
                    header=self.header(t, "world"),
                    child_frame_id="robot",
                    pose=T["geometry_msgs/msg/PoseWithCovariance"](
                        pose=self.pose(x, y, th), covariance=cov
                    ),
                    twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov),
                )
                msgtype = "nav_msgs/msg/Odometry"
            else:  # tf: the mocap pose and the robot's own odometry, two frame pairs
                msg = T["tf2_msgs/msg/TFMessage"](
                    transforms=[
                        self.transform(t, "world", "robot", x, y, th),
                        self.transform(t, "odom", "base_link", 0.9 * x, 0.9 * y, th),
                    ]
                )
                msgtype = "tf2_msgs/msg/TFMessage"
            self.write(topic, msgtype, t + 0.001, msg)

    def imu(self, run, topic="/imu"):
        T = self.T
        rate = np.gradient(run.truth[:, 2], run.tt)
        for k, t in enumerate(run.tt[::2]):
            vec = T["geometry_msgs/msg/Vector3"]
            self.write(
                topic,
                "sensor_msgs/msg/Imu",
                t,
                T["sensor_msgs/msg/Imu"](
                    header=self.header(t + LAG, "imu"),
                    orientation=self.quat(run.truth[2 * k, 2]),
                    orientation_covariance=np.zeros(9),
                    angular_velocity=vec(x=0.0, y=0.0, z=rate[2 * k]),
                    angular_velocity_covariance=np.zeros(9),
                    linear_acceleration=vec(x=0.0, y=0.0, z=9.81),
                    linear_acceleration_covariance=np.zeros(9),
                ),
            )


def bag_path(tmp_path, kind):
    return tmp_path / ("run.bag" if kind == "ros1" else f"run_{kind}")


@pytest.fixture(scope="module")
def bags(run, tmp_path_factory):
    """One bag per storage, each with JointState, PoseStamped, Odometry, tf and Imu."""
    out = {}
    for kind in ("ros1", "sqlite3", "mcap"):
        path = bag_path(tmp_path_factory.mktemp(kind), kind)
        with Bag(path, kind) as bag:
            bag.joint_states(run)
            bag.truth(run, "pose", "/mocap/pose")
            bag.truth(run, "odom", "/mocap/odom")
            bag.truth(run, "tf", "/tf")
            bag.imu(run)
        out[kind] = path
    return out


TRUTHS = [("/mocap/pose", None), ("/mocap/odom", None), ("/tf", ("world", "robot"))]


@pytest.mark.parametrize("kind", ["ros1", "sqlite3", "mcap"])
@pytest.mark.parametrize("topic, frames", TRUTHS, ids=["PoseStamped", "Odometry", "tf"])
def test_bag_to_log(run, bags, kind, topic, frames):
    conv = bag_to_log(
        bags[kind], run.robot, wheels_topic="/joint_states", truth_topic=topic, truth_frames=frames
    )
    log = conv.log
    # the joints were found by their corner names and put in the robot's order
    assert conv.streams.joint_names == tuple(JOINTS)
    # the 31 ms lag is found to well below the 8.3 ms tracker period
    assert abs(conv.aligned.offset_applied + LAG) < 2e-4
    # on the truth's instants; the truth is the tracker's samples (yaw unwrapped beyond π)
    t_true = log.t + conv.aligned.t0 - conv.streams.truth_t[0] + run.tt[0]
    rows = np.rint((t_true - run.tt[0]) * 120).astype(int)
    np.testing.assert_allclose(t_true, run.tt[rows], atol=1e-9)  # stamps in ns
    np.testing.assert_allclose(log.truth, run.truth[rows], atol=1e-12)
    assert np.ptp(log.truth[:, 2]) > 2.0 and np.max(np.abs(log.truth[:, 2])) > math.pi
    # the wheel angles, interpolated from 100 Hz onto the truth's instants, match the motion's
    # to the linear interpolation error h²/8·max|ü| (h = 10 ms) and the offset's error times
    # the largest wheel rate
    expected = resample(run.fine, run.fine_angles, t_true)
    bound = 0.01**2 / 8 * run.max_accel + abs(conv.aligned.offset_applied + LAG) * run.max_rate
    np.testing.assert_allclose(log.angles, expected, atol=bound)
    assert any("wheels vs ground truth: time offset -3" in n for n in conv.notes)


def test_tracking_lost_dropped(run, tmp_path):
    """Poses of NaN (a tracker that lost the body) are dropped with a note; a quaternion that is
    not of unit norm is refused."""
    path = tmp_path / "lost"
    truth = run.truth.copy()
    run_lost = Run.__new__(Run)
    run_lost.__dict__.update(run.__dict__)
    truth[100:130] = np.nan
    run_lost.truth = truth
    with Bag(path, "mcap") as bag:
        bag.joint_states(run)
        bag.truth(run_lost, "pose", "/mocap/pose")
    s = read_bag_streams(path, run.robot, wheels_topic="/joint_states", truth_topic="/mocap/pose")
    assert s.truth.shape[0] == run.tt.size - 30 and np.all(np.isfinite(s.truth))
    assert any(
        "30 poses with NaN or a zero quaternion (tracking lost) dropped" in n for n in s.notes
    )
    bad = tmp_path / "scaled"
    with Bag(bad, "sqlite3") as b:
        b.quat = lambda th: b.T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=2.0)
        b.truth(run, "pose", "/mocap/pose")
        b.joint_states(run)
    with pytest.raises(
        ConfigError,
        match=r"/mocap/pose pose 1: the quaternion is not a unit "
        r"quaternion \(norm 2\)",
    ):
        read_bag_streams(bad, run.robot, wheels_topic="/joint_states", truth_topic="/mocap/pose")


def test_yaw_from_quaternion():
    th = np.linspace(-3.1, 3.1, 13)
    np.testing.assert_allclose(
        yaw_from_quaternion(0 * th, 0 * th, np.sin(th / 2), np.cos(th / 2)), th, atol=1e-15
    )
    # a pose rolled by 90° about x keeps its yaw (z-y-x order)
    r = math.pi / 4
    q = (
        math.sin(r) * math.cos(0.35),
        math.sin(r) * math.sin(0.35),
        math.cos(r) * math.sin(0.35),
        math.cos(r) * math.cos(0.35),
    )
    assert abs(float(yaw_from_quaternion(*q)) - 0.7) < 1e-12


def test_joint_map_flipped_and_gyro(run, tmp_path):
    """Joints with other names, wheel 3 mounted mirrored, an Imu; offset given, not fitted."""
    path = tmp_path / "named"
    names = ["m_a", "m_b", "m_c", "m_d"]
    with Bag(path, "mcap") as bag:
        bag.joint_states(run, names=names, signs=(1, 1, -1, 1))
        bag.truth(run, "pose", "/mocap/pose")
        bag.imu(run)
    jm = {"m_a": 1, "m_b": 2, "m_c": -3, "m_d": 4}
    conv = bag_to_log(
        path,
        run.robot,
        wheels_topic="/joint_states",
        truth_topic="/mocap/pose",
        gyro_topic="/imu",
        joint_map=jm,
        offset=-LAG,
    )
    assert conv.aligned.offset is None and conv.aligned.offset_applied == -LAG
    t_true = conv.log.t + conv.aligned.t0 - conv.streams.truth_t[0] + run.tt[0]
    expected = resample(run.fine, run.fine_angles, t_true)
    np.testing.assert_allclose(conv.log.angles, expected, atol=0.01**2 / 8 * run.max_accel)
    # the gyro, stamped on the robot's clock, shifted with the wheels onto the truth
    np.testing.assert_allclose(conv.log.gyro_theta, conv.log.truth[:, 2], atol=2e-3)
    assert conv.log.gyro_rate is not None
    # the same through the registry, the map as the command line gives it, offset fitted
    with pytest.warns(LogNote, match="time offset -3"):
        log = convert_log(
            "rosbag",
            path,
            robot=run.robot,
            wheels_topic="/joint_states",
            truth_topic="/mocap/pose",
            joint_map="m_a=1,m_b=2,m_c=-3,m_d=4",
        )
    fitted = bag_to_log(
        path, run.robot, wheels_topic="/joint_states", joint_map=jm, truth_topic="/mocap/pose"
    )
    np.testing.assert_array_equal(log.angles, fitted.log.angles)
    np.testing.assert_array_equal(log.truth, fitted.log.truth)


def test_other_publishers_on_the_topic(run, tmp_path):
    """An arm's joint states first and in between on /joint_states: skipped, counted."""
    path = tmp_path / "shared"
    with Bag(path, "mcap") as bag:
        js = bag.T["sensor_msgs/msg/JointState"]
        for t in run.tw[::10]:
            bag.write(
                "/joint_states",
                "sensor_msgs/msg/JointState",
                t - 0.001,
                js(
                    header=bag.header(t - 0.001),
                    name=["arm_shoulder", "arm_elbow"],
                    position=np.array([0.1, 0.2]),
                    velocity=np.array([0.0, 0.0]),
                    effort=np.array([], dtype=float),
                ),
            )
        bag.joint_states(run)
    s = read_bag_streams(path, run.robot, wheels_topic="/joint_states")
    assert s.wheel_t.size == run.tw.size
    assert any(f"{run.tw[::10].size} messages without every wheel joint" in n for n in s.notes)
    # only the arm: the first message's names are reported
    arm = tmp_path / "arm"
    with Bag(arm, "mcap") as bag:
        js = bag.T["sensor_msgs/msg/JointState"]
        for t in run.tw[:20]:
            bag.write(
                "/joint_states",
                "sensor_msgs/msg/JointState",
                t,
                js(
                    header=bag.header(t),
                    name=["arm_shoulder", "arm_elbow"],
                    position=np.array([0.1, 0.2]),
                    velocity=np.array([0.0, 0.0]),
                    effort=np.array([], dtype=float),
                ),
            )
    with pytest.raises(
        ConfigError,
        match=r"the joints of /joint_states \(arm_elbow, "
        r"arm_shoulder\) do not name the robot's wheel W1",
    ):
        read_bag_streams(arm, run.robot, wheels_topic="/joint_states")


def test_velocity_only_and_zero_stamps(run, tmp_path):
    path = tmp_path / "vel"
    with Bag(path, "sqlite3") as bag:
        bag.joint_states(run, velocity_only=True, zero_stamps=True)
    s = read_bag_streams(path, run.robot, wheels_topic="/joint_states")
    assert s.from_velocity and s.truth is None
    assert any("integrated" in n for n in s.notes)
    assert any("receive times" in n for n in s.notes)
    # the trapezoidal integral of the 100 Hz rates: close to the angles (second order)
    np.testing.assert_allclose(s.wheel_angles, run.angles - run.angles[0], atol=2e-3)
    # receive times: logged 2 ms after the (late) stamps
    np.testing.assert_allclose(np.diff(s.wheel_t), np.diff(run.tw), atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(lambda q: 0.1 < np.linalg.norm(q))
)
def test_yaw_matches_scipy(q):
    """The heading of any 3D rotation: scipy's intrinsic Z-Y-X (yaw, pitch, roll) yaw."""
    rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    q = np.asarray(q) / np.linalg.norm(q)
    x, y, z, w = q
    assume(abs(2 * (w * y - z * x)) < 0.999)  # pitch ±90°: no yaw (gimbal lock)
    yaw_ref = rotation.from_quat(q).as_euler("ZYX")[0]
    yaw = float(yaw_from_quaternion(*q))
    assert abs(math.remainder(yaw - yaw_ref, 2 * math.pi)) < 1e-9


def test_wheel_aliases():
    aliases = wheel_aliases(presets.four_mecanum())
    assert "front_left_wheel_joint" in aliases[0] and "fr" in aliases[3]
    assert "rear_right_wheel" in aliases[2] and "w3" in aliases[2]
    three = wheel_aliases(presets.three_omni())
    assert all("front_left" not in a for a in three) and "wheel_2_joint" in three[1]


# ---------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            dict(wheels_topic="/nope"),
            (
                r"no topic /nope \(the wheels\); the bag has /imu "
                r"\(sensor_msgs/msg/Imu\), /joint_states"
            ),
        ),
        (
            dict(wheels_topic="/imu"),
            (
                r"topic /imu is sensor_msgs/msg/Imu; the wheels must be "
                r"sensor_msgs/msg/JointState"
            ),
        ),
        (
            dict(wheels_topic="/joint_states", truth_topic="/joint_states"),
            "the ground truth must be geometry_msgs/msg/PoseStamped or",
        ),
        (
            dict(wheels_topic="/joint_states", truth_topic="/tf"),
            r"/tf holds 2 frame pairs \(odom->base_link, world->robot\): choose one",
        ),
        (
            dict(wheels_topic="/joint_states", truth_topic="/tf", truth_frames=("world", "x")),
            "no transform world -> x on /tf",
        ),
        (
            dict(wheels_topic="/joint_states", max_messages=100),
            "the chosen topics hold 1180 messages; the limit is 100",
        ),
        (
            dict(wheels_topic="/joint_states", joint_map={"front_left_wheel_joint": 5}),
            r"joint_map\[front_left_wheel_joint\] = 5: must be a wheel number 1..4",
        ),
        (
            dict(wheels_topic="/joint_states", joint_map={"a": 1, "b": 2, "c": 3, "d": -1}),
            "joint_map: wheel 1 is given twice",
        ),
        (
            dict(wheels_topic="/joint_states", joint_map={"a": 1, "b": 2, "c": 3, "d": 4}),
            "no message on /joint_states holds every joint of the joint map",
        ),
        (dict(wheels_topic="joint_states"), "must be a ROS topic name"),
    ],
    ids=[
        "missing-topic",
        "wrong-type",
        "truth-type",
        "tf-pairs",
        "tf-missing-pair",
        "too-many",
        "map-number",
        "map-twice",
        "map-names",
        "topic-name",
    ],
)
def test_bad_bag_options(run, bags, kwargs, match):
    with pytest.raises(ConfigError, match=match):
        read_bag_streams(bags["mcap"], run.robot, **kwargs)


def test_joint_names_not_matching_robot(run, bags):
    with pytest.raises(
        ConfigError,
        match=r"the joints of /joint_states \(caster_joint, "
        r"front_left_wheel_joint, .*do not name the robot's "
        r"wheel W1 at all: give a joint map",
    ):
        read_bag_streams(bags["ros1"], presets.three_omni(), wheels_topic="/joint_states")


@pytest.mark.parametrize(
    "content, name, match",
    [
        (b"#ROSBAG V2.0\nnot really", "fake.bag", "not a ROS bag that can be read"),
        (None, "missing.bag", "no such file or folder"),
        ("folder", "empty_folder", "a folder without metadata.yaml"),
    ],
    ids=["garbage", "missing", "folder"],
)
def test_not_a_bag(run, tmp_path, content, name, match):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content == "folder":
        path.mkdir()
    with pytest.raises(ConfigError, match=match):
        read_bag_streams(path, run.robot, wheels_topic="/joint_states")


@pytest.mark.parametrize("damage", ["cut-half", "cut-last-1%", "overwritten-at-30%"])
@pytest.mark.parametrize("kind", ["mcap", "sqlite3", "ros1"])
def test_damaged_bag(run, tmp_path, kind, damage):
    """A bag cut short (a recording killed mid-write, a partial copy) or with a damaged block:
    one line, whether the damage is found when the bag is opened or when a message is read."""
    dest = bag_path(tmp_path, kind)
    with Bag(dest, kind) as bag:  # only the two topics read: any damage is in them
        bag.joint_states(run)
        bag.truth(run, "pose", "/mocap/pose")
    store = (
        dest if kind == "ros1" else next(p for p in dest.iterdir() if p.suffix in (".mcap", ".db3"))
    )
    data = bytearray(store.read_bytes())
    if damage.startswith("cut"):
        data = data[: int(len(data) * (0.5 if damage == "cut-half" else 0.99))]
    else:
        i = int(len(data) * 0.3)
        data[i : i + 64] = b"\xff" * 64
    store.write_bytes(bytes(data))
    with pytest.raises(
        ConfigError,
        match=r"(not a ROS bag that can be read|a message that "
        r"cannot be read) \(\w+\)",
    ):
        read_bag_streams(dest, run.robot, wheels_topic="/joint_states", truth_topic="/mocap/pose")


def test_bag_size_cap(run, bags):
    with pytest.raises(ConfigError, match="the bag is .* bytes; the limit is 1000 bytes"):
        read_bag_streams(bags["sqlite3"], run.robot, wheels_topic="/joint_states", max_bytes=1000)


def test_registry_needs_robot(run, bags):
    with pytest.raises(ConfigError, match="--robot: the robot file is needed"):
        convert_log("rosbag", bags["mcap"], wheels_topic="/joint_states", robot=None)
    with pytest.raises(ConfigError, match="--wheels-topic: the JointState topic is needed"):
        convert_log("rosbag", bags["mcap"], robot=run.robot)
    with pytest.raises(ConfigError, match="--gyro-unit: not an option of --from rosbag"):
        convert_log("rosbag", bags["mcap"], wheels_topic="/joint_states", gyro_unit="deg")


def test_no_warning_without_notes(run, bags):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_bag_streams(
            bags["mcap"], run.robot, wheels_topic="/joint_states", truth_topic="/mocap/pose"
        )


# ------------------------------------------------------------------------- omnikin log convert


def _robot_file(tmp_path):
    from omnikin.formats.robot_yaml import write_robot_yaml

    return write_robot_yaml(presets.four_mecanum(), tmp_path / "mecanum.yaml")


def test_cli_convert(run, bags, tmp_path, capsys):
    from omnikin.cli import main
    from omnikin.formats.logs import read_log

    out = tmp_path / "run.csv"
    status = main(
        [
            "log",
            "convert",
            "--from",
            "rosbag",
            str(bags["sqlite3"]),
            "--robot",
            str(_robot_file(tmp_path)),
            "--wheels-topic",
            "/joint_states",
            "--truth-topic",
            "/tf",
            "--truth-frames",
            "world:robot",
            "--out",
            str(out),
        ]
    )
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "time offset -3" in captured.err and "wrote" in captured.out
    log = read_log(out)
    direct = bag_to_log(
        bags["sqlite3"],
        run.robot,
        wheels_topic="/joint_states",
        truth_topic="/tf",
        truth_frames=("world", "robot"),
    ).log
    np.testing.assert_allclose(log.angles, direct.angles, rtol=0, atol=1e-15)
    np.testing.assert_allclose(log.truth, direct.truth, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    "args, match",
    [
        (["--wheels-topic", "/nope"], "no topic /nope"),
        (
            ["--wheels-topic", "/joint_states", "--joint-map", "front_left_wheel_joint=9"],
            "must be a wheel number 1..4",
        ),
        (["--wheels-topic", "/joint_states", "--joint-map", "oops"], "expected JOINT=WHEEL"),
        (["--wheels-topic", "/joint_states", "--truth-topic", "/tf"], "choose one"),
        (["--wheels-topic", "/joint_states", "--truth-frames", "a"], "expected PARENT:CHILD"),
        (
            ["--wheels-topic", "/joint_states", "--time-offset", "soon"],
            "expected 'fit' or a number",
        ),
        (["--wheel-entries", "/x"], "--wheel-entries: not an option of --from rosbag"),
    ],
    ids=["topic", "map-number", "map-syntax", "tf-pairs", "frames", "offset", "wpilog-option"],
)
def test_cli_convert_bad(bags, tmp_path, capsys, args, match):
    from omnikin.cli import main

    out = tmp_path / "bad.csv"
    status = main(
        [
            "log",
            "convert",
            "--from",
            "rosbag",
            str(bags["mcap"]),
            "--robot",
            str(_robot_file(tmp_path)),
            *args,
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert status == 2 and match in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_another_publisher_last_on_the_topic(run, tmp_path):
    """An arm's joint state after the last wheel message: skipped, the wheel joints kept (the
    layout of the last message read was taken, and an unusable one was None: a TypeError)."""
    path = tmp_path / "arm_last"
    t_end = float(run.tw[-1]) + LAG + 0.01  # after the last wheel message (logged at t + LAG)
    with Bag(path, "mcap") as bag:
        bag.joint_states(run)
        js = bag.T["sensor_msgs/msg/JointState"]
        bag.write(
            "/joint_states",
            "sensor_msgs/msg/JointState",
            t_end,
            js(
                header=bag.header(t_end),
                name=["arm_shoulder", "arm_elbow"],
                position=np.array([0.1, 0.2]),
                velocity=np.array([0.0, 0.0]),
                effort=np.array([], dtype=float),
            ),
        )
    s = read_bag_streams(path, run.robot, wheels_topic="/joint_states")
    assert s.wheel_t.size == run.tw.size
    assert (
        s.joint_names
        == read_bag_streams(
            _wheels_only(run, tmp_path), run.robot, wheels_topic="/joint_states"
        ).joint_names
    )
    assert any("1 messages without every wheel joint" in n for n in s.notes)


def _wheels_only(run, tmp_path):
    path = tmp_path / "wheels_only"
    with Bag(path, "mcap") as bag:
        bag.joint_states(run)
    return path
