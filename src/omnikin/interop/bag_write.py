"""A simulation as a ROS 2 bag (rosbag2 folder, MCAP storage by default) that ``ros2 bag play``
replays and Foxglove opens, written with the ``rosbags`` package (``pip install
"omnikin[logs]"``) — no ROS install.

Topics (:data:`BAG_TOPICS`); every message stamped, and logged, at ``start_time`` + t:

================ ============================ =====================================================
topic            type                         what
================ ============================ =====================================================
``/odom``        ``nav_msgs/msg/Odometry``    the robot's pose in ``odom`` (child ``base_link``);
                                              twist in ``base_link``: the constant body twist that
                                              takes this sample's pose to the next (SE(2) log)
``/joint_states`` ``sensor_msgs/msg/JointState`` wheel joints ``W1..Wn`` (or ``joint_names``):
                                              ``position`` the cumulative wheel angle [rad] (the
                                              command integrated, held over each step: what the
                                              ``exact`` integrator drives), ``velocity`` u [rad/s]
``/tf``          ``tf2_msgs/msg/TFMessage``   ``odom`` → ``base_link`` (the pose) and ``odom`` →
                                              ``target`` (the reference)
``/tf_static``   ``tf2_msgs/msg/TFMessage``   ``base_link`` → ``W1_link`` … (wheel centre, yaw α_i),
                                              once, QoS durability *transient local* (as
                                              robot_state_publisher offers it)
``/cmd_vel``     ``geometry_msgs/msg/Twist``  the commanded body twist G_b†·u (v_x, v_y, ω)
================ ============================ =====================================================

For a swerve run (a :class:`~omnikin.kinematics.swerve.SwerveRobot`'s result, with its
``module_angles`` and ``command``) the joints are each module's drive and steering joint,
``M1_drive..Mn_drive`` then ``M1_steer..Mn_steer`` (or ``<name>_drive``/``<name>_steer`` for the
``joint_names``): a drive joint's ``velocity`` is the module's commanded spin |u_i| signed by the
way the module points after the step, s_i = sign(u_i·(cos a_i, sin a_i))·|u_i| (what its motor
is asked to turn, flips included), its ``position`` that integrated; a steering joint's
``position`` is the module angle a_i [rad] before the step and its ``velocity`` the turn to the
next sample per second.  ``/tf_static`` places ``Mi_link`` at each steering axis (yaw 0: the
module's angle is its joint), and ``/cmd_vel`` is the command's least-squares body twist.

The robot file is kept in the bag's ``custom_data`` (``omnikin.robot``).
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .._checks import printable
from ..errors import ConfigError, SimulationError
from .bags import require_rosbags

__all__ = ["BAG_TOPICS", "write_bag", "check_bag_output", "staged_bag"]

#: Topics written and their message types.
BAG_TOPICS = {
    "/odom": "nav_msgs/msg/Odometry",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/cmd_vel": "geometry_msgs/msg/Twist",
}
_BAG_FILES = (".mcap", ".db3", ".yaml")


def _is_bag_folder(path: Path) -> bool:
    """A rosbag2 folder as a writer leaves it: metadata.yaml and storage files, nothing else."""
    if not (path.is_dir() and not path.is_symlink() and (path / "metadata.yaml").is_file()):
        return False
    with os.scandir(path) as entries:
        for k, e in enumerate(entries):
            if k > 1000 or not e.is_file(follow_symlinks=False) or not e.name.endswith(_BAG_FILES):
                return False
    return True


def check_bag_output(path, option: str = "--log") -> Path:
    """Refuse, before any work, a bag output that cannot be written: an existing path that is
    not a rosbag2 folder (a bag folder is replaced, anything else never), or a folder that
    cannot be created."""
    p = Path(path)
    shown = printable(p)
    if p.is_symlink():
        raise ConfigError(f"{option} {shown}: a symbolic link: give the bag folder itself")
    if p.exists() and not _is_bag_folder(p):
        raise ConfigError(
            f"{option} {shown}: exists and is not a rosbag2 folder (metadata.yaml "
            f"and .mcap/.db3 files): it would not be replaced; choose another name"
        )
    probe = p.absolute().parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise ConfigError(f"{option} {shown}: {printable(probe)} is not a writable folder")
    return p


@contextlib.contextmanager
def staged_bag(path):
    """Yield a path (not yet existing) in a temporary folder beside ``path`` to write a bag
    into; when the block succeeds the bag folder is moved onto ``path`` (an old bag folder there
    is replaced), on any error it is removed and ``path`` is untouched."""
    dest = check_bag_output(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{dest.name}.", dir=dest.parent))
    try:
        yield stage / dest.name
        built = stage / dest.name
        if not (built / "metadata.yaml").is_file():
            raise SimulationError(f"{printable(dest)}: the bag was not written")
        if dest.exists():
            os.rename(dest, stage / ".old")
        os.rename(built, dest)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _se2_log_twists(t: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Body twists (v_x, v_y, ω): the constant twist taking pose k to pose k+1 in t[k+1] − t[k]
    (the last sample repeats the one before)."""
    dt = np.diff(t)
    dth = np.diff(pose[:, 2])
    c, s = np.cos(pose[:-1, 2]), np.sin(pose[:-1, 2])
    dx, dy = np.diff(pose[:, 0]), np.diff(pose[:, 1])
    bx, by = c * dx + s * dy, -s * dx + c * dy  # displacement in the body frame at k
    small = np.abs(dth) < 1e-6
    safe = np.where(small, 1.0, dth)
    a = np.where(small, 1.0 - dth**2 / 6.0, np.sin(safe) / safe)  # sin φ/φ
    b = np.where(small, dth / 2.0 - dth**3 / 24.0, (1.0 - np.cos(safe)) / safe)
    det = a * a + b * b  # V = [[a, −b], [b, a]]
    vx = (a * bx + b * by) / det / dt
    vy = (-b * bx + a * by) / det / dt
    out = np.column_stack([vx, vy, dth / dt])
    return np.vstack([out, out[-1:]]) if out.size else np.zeros((1, 3))


def write_bag(
    result,
    path,
    *,
    storage: str = "mcap",
    every: int = 1,
    start_time: float = 0.0,
    world_frame: str = "odom",
    base_frame: str = "base_link",
    target_frame: str = "target",
    joint_names=None,
) -> Path:
    """Write a :class:`~omnikin.SimulationResult` as a rosbag2 bag folder (see the module's
    table of topics).

    Parameters
    ----------
    result : SimulationResult
        The run.
    path : str or os.PathLike
        The bag folder to create; it must not exist (``rosbags`` never overwrites; the CLI
        writes through :func:`staged_bag`, which replaces an old bag atomically).
    storage : {"mcap", "sqlite3"}
        The storage plugin.
    every : int
        Log every ``every``-th sample (the last one always).
    start_time : float
        Time [s since the Unix epoch] of t = 0.
    world_frame, base_frame, target_frame : str
        Frame ids.
    joint_names : sequence of str, optional
        The wheel joints in the robot's order; default ``W1..Wn`` (a swerve robot: the module
        names, default ``M1..Mn``, each with a ``_drive`` and a ``_steer`` joint).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    SimulationError
        Bad settings or a result with non-finite samples.
    MissingDependencyError
        ``rosbags`` is not installed.

    Examples
    --------
    >>> import omnikin, tempfile, pathlib
    >>> from omnikin import presets
    >>> run = omnikin.simulate(presets.three_omni(), omnikin.ExponentialController(0.8),
    ...                        omnikin.StaticTarget((1.0, 0.5, 0.3)), (0.0, 0.0, 0.0),
    ...                        duration=1.0, dt=0.01)
    >>> from rosbags.highlevel import AnyReader
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     out = write_bag(run, pathlib.Path(folder) / "run", every=10)
    ...     with AnyReader([out]) as bag:
    ...         counts = sorted((c.topic, c.msgcount) for c in bag.connections)
    >>> counts
    [('/cmd_vel', 11), ('/joint_states', 11), ('/odom', 11), ('/tf', 11), ('/tf_static', 1)]
    """
    from ..kinematics.robot import Robot
    from ..kinematics.swerve import SwerveRobot
    from ..formats.robot_yaml import robot_to_yaml

    robot = getattr(result, "robot", None)
    swerve = isinstance(robot, SwerveRobot)
    if not isinstance(robot, (Robot, SwerveRobot)):
        raise SimulationError("result.robot: must be an omnikin.Robot (a run, not a CSV read back)")
    if storage not in ("mcap", "sqlite3"):
        raise SimulationError(f"storage = {storage!r}: must be 'mcap' or 'sqlite3'")
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise SimulationError(f"every = {every!r}: must be an integer >= 1")
    if (
        isinstance(start_time, bool)
        or not isinstance(start_time, (int, float))
        or not math.isfinite(start_time)
        or not 0 <= start_time < 1e10
    ):
        raise SimulationError(
            f"start_time = {start_time!r}: must be a finite time >= 0 [s since 1970]"
        )
    n = robot.n_wheels
    prefix = "M" if swerve else "W"
    names = [f"{prefix}{i + 1}" for i in range(n)] if joint_names is None else list(joint_names)
    frames = (world_frame, base_frame, target_frame)
    for name in names + list(frames):
        if not (isinstance(name, str) and name and name.isprintable() and len(name) <= 100):
            raise SimulationError(f"{name!r}: frame and joint names must be short printable names")
    if len(names) != n or len(set(names)) != n:
        raise SimulationError(f"joint_names: expected {n} different names, one per wheel")
    if len(set(frames)) != 3 or set(frames) & {f"{j}_link" for j in names}:
        raise SimulationError(
            "world_frame, base_frame, target_frame and the wheel links must differ"
        )
    t = np.asarray(result.t, dtype=float)
    pose = np.asarray(result.pose, dtype=float)
    ref = np.asarray(result.reference, dtype=float)
    u = np.asarray(result.wheel_speeds, dtype=float)
    k = t.size
    if k == 0:
        raise SimulationError("result has no samples to log")
    checked = [("t", t), ("pose", pose), ("reference", ref), ("wheel_speeds", u)]
    if swerve:
        assert isinstance(robot, SwerveRobot)
        module_angles = np.asarray(getattr(result, "module_angles", None), dtype=float)
        command = np.asarray(getattr(result, "command", None), dtype=float)
        checked += [("module_angles", module_angles), ("command", command)]
        if module_angles.shape != (k, n) or command.shape != (k, 2 * n):
            raise SimulationError(
                "result: a swerve run's module_angles (K, n) and command (K, 2n) are needed"
            )
    for label, values in checked:
        if values.shape[:1] != (k,) or not np.all(np.isfinite(values)):
            raise SimulationError(f"result.{label}: must hold {k} finite samples")
    require_rosbags()
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Vector3, Quaternion = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
    Point, Pose = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Pose"]
    Twist, Transform = T["geometry_msgs/msg/Twist"], T["geometry_msgs/msg/Transform"]
    TransformStamped, TFMessage = (
        T["geometry_msgs/msg/TransformStamped"],
        T["tf2_msgs/msg/TFMessage"],
    )
    PoseCov, TwistCov = (
        T["geometry_msgs/msg/PoseWithCovariance"],
        T["geometry_msgs/msg/TwistWithCovariance"],
    )
    Odometry, JointState = T["nav_msgs/msg/Odometry"], T["sensor_msgs/msg/JointState"]

    idx = np.arange(0, k, every)
    if idx[-1] != k - 1:
        idx = np.append(idx, k - 1)
    dt_steps = np.diff(t, append=t[-1])
    twist = _se2_log_twists(t, pose)
    if swerve:
        joints, velocity, positions, cmd, links = _swerve_joints(
            robot, names, t, module_angles, command
        )
    else:
        joints, velocity = names, u
        positions = np.vstack([np.zeros(n), np.cumsum(u[:-1] * dt_steps[:-1, None], axis=0)])
        cmd = robot.body_twist(u)
        links = [(f"{name}_link", w.x, w.y, w.alpha) for name, w in zip(names, robot.wheels)]
    start_ns = int(round(start_time * 1e9))
    zero36 = np.zeros(36)

    def stamp(ns):
        return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def quat(theta):
        return Quaternion(x=0.0, y=0.0, z=math.sin(theta / 2.0), w=math.cos(theta / 2.0))

    def transform(ns, parent, child, x, y, theta):
        return TransformStamped(
            header=Header(stamp=stamp(ns), frame_id=parent),
            child_frame_id=child,
            transform=Transform(
                translation=Vector3(x=float(x), y=float(y), z=0.0), rotation=quat(float(theta))
            ),
        )

    def vec(x, y=0.0, z=0.0):
        return Vector3(x=float(x), y=float(y), z=float(z))

    seconds = QosTime(sec=0, nsec=0)

    def qos(durability, depth):
        return Qos(
            history=QosHistory.KEEP_LAST,
            depth=depth,
            reliability=QosReliability.RELIABLE,
            durability=durability,
            deadline=seconds,
            lifespan=seconds,
            liveliness=QosLiveliness.AUTOMATIC,
            liveliness_lease_duration=seconds,
            avoid_ros_namespace_conventions=False,
        )

    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    writer = Writer(Path(path), version=8, storage_plugin=plugin)
    writer.set_custom_data("omnikin.robot", robot_to_yaml(robot))
    writer.set_custom_data(
        "omnikin.units",
        "m, rad, s; REP-103 frames (x forward, y left, z up); joint position rad, velocity rad/s",
    )
    with writer:
        conn = {}
        for topic, msgtype in BAG_TOPICS.items():
            durable = topic == "/tf_static"
            conn[topic] = writer.add_connection(
                topic,
                msgtype,
                typestore=ts,
                offered_qos_profiles=[
                    qos(
                        QosDurability.TRANSIENT_LOCAL if durable else QosDurability.VOLATILE,
                        1 if durable else 100,
                    )
                ],
            )

        def put(topic, ns, msg):
            writer.write(conn[topic], ns, ts.serialize_cdr(msg, BAG_TOPICS[topic]))

        t0 = start_ns + int(round(float(t[0]) * 1e9))
        put(
            "/tf_static",
            t0,
            TFMessage(
                transforms=[transform(t0, base_frame, link, x, y, yaw) for link, x, y, yaw in links]
            ),
        )
        for i in idx:
            ns = start_ns + int(round(float(t[i]) * 1e9))
            x, y, th = (float(v) for v in pose[i])
            header = Header(stamp=stamp(ns), frame_id=world_frame)
            put(
                "/odom",
                ns,
                Odometry(
                    header=header,
                    child_frame_id=base_frame,
                    pose=PoseCov(
                        pose=Pose(position=Point(x=x, y=y, z=0.0), orientation=quat(th)),
                        covariance=zero36,
                    ),
                    twist=TwistCov(
                        twist=Twist(
                            linear=vec(twist[i, 0], twist[i, 1]), angular=vec(0.0, 0.0, twist[i, 2])
                        ),
                        covariance=zero36,
                    ),
                ),
            )
            put(
                "/joint_states",
                ns,
                JointState(
                    header=Header(stamp=stamp(ns), frame_id=""),
                    name=joints,
                    position=np.array(positions[i], dtype=np.float64),
                    velocity=np.array(velocity[i], dtype=np.float64),
                    effort=np.zeros(0),
                ),
            )
            put(
                "/tf",
                ns,
                TFMessage(
                    transforms=[
                        transform(ns, world_frame, base_frame, x, y, th),
                        transform(ns, world_frame, target_frame, *ref[i]),
                    ]
                ),
            )
            put(
                "/cmd_vel",
                ns,
                Twist(linear=vec(cmd[i, 0], cmd[i, 1]), angular=vec(0.0, 0.0, cmd[i, 2])),
            )
    return Path(path)


def _swerve_joints(robot, names, t, module_angles, command):
    """A swerve run's joints (module documentation): (joint names, velocities (K, 2n),
    positions (K, 2n), the command's body twist (K, 3), the module links of /tf_static)."""
    from ..kinematics.swerve_command import SwerveCommandModel

    k, n = module_angles.shape
    pairs = command.reshape(k, n, 2)
    after = np.vstack([module_angles[1:], module_angles[-1:]])  # where each points after
    along = pairs[..., 0] * np.cos(after) + pairs[..., 1] * np.sin(after)
    spin = np.sign(along) * np.hypot(pairs[..., 0], pairs[..., 1])
    dt = np.diff(t)
    drive = np.vstack([np.zeros(n), np.cumsum(spin[:-1] * dt[:, None], axis=0)])
    turn = np.remainder(np.diff(module_angles, axis=0) + math.pi, 2 * math.pi) - math.pi
    steer_rate = np.vstack([turn / dt[:, None], np.zeros((1, n))]) if k > 1 else np.zeros((1, n))
    joints = [f"{m}_drive" for m in names] + [f"{m}_steer" for m in names]
    velocity = np.hstack([spin, steer_rate])
    positions = np.hstack([drive, module_angles])
    cmd = SwerveCommandModel(robot).body_twist(command)
    links = [(f"{m}_link", mod.x, mod.y, 0.0) for m, mod in zip(names, robot.modules)]
    return joints, velocity, positions, cmd, links
