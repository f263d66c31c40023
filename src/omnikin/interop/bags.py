"""A real robot's ROS bag read as an omnikin wheel log: rosbag1 (``.bag``) and rosbag2 (a folder
with ``metadata.yaml``, sqlite3 or MCAP storage, or one ``.db3`` / ``.mcap`` file), through the
``rosbags`` package (``pip install "omnikin[logs]"``) — no ROS install.

What is read
------------
* **Wheels** — one ``sensor_msgs/msg/JointState`` topic: ``position`` [rad], cumulative; the
  joints are put in the robot's wheel order by an explicit map (``{"front_left_wheel_joint": 1,
  "rear_left_wheel_joint": -2, ...}``: wheel number 1..n, negative when the joint's positive
  sense is the wheel's negative spin) or, without one, by matching the joint names to the
  robot's wheels (``W1``, ``wheel_1``, ``wheel_1_joint`` …, and for a robot with one wheel per
  quadrant ``front_left_wheel_joint``, ``fl_wheel`` …).  Other joints are ignored; messages that
  lack a wheel joint (another publisher on the topic) are skipped (counted in the notes).  A JointState without positions but
  with ``velocity`` [rad/s] is integrated (trapezoidal rule) — the notes say so, since
  integrated velocities drift where positions would not.
* **Ground truth** (optional) — ``geometry_msgs/msg/PoseStamped``,
  ``geometry_msgs/msg/PoseWithCovarianceStamped``, ``geometry_msgs/msg/TransformStamped``,
  ``nav_msgs/msg/Odometry`` or ``tf2_msgs/msg/TFMessage`` (``/tf``: the transforms from one
  parent frame to one child frame, chosen by ``truth_frames``; chains are not composed).  The
  quaternion's yaw, ``atan2(2(wz + xy), 1 − 2(y² + z²))``, unwrapped.
* **Gyro** (optional) — ``sensor_msgs/msg/Imu``: ``angular_velocity.z`` [rad/s], and the yaw of
  ``orientation`` (unwrapped) unless ``orientation_covariance[0] == -1`` (ROS: no orientation).

Times are the messages' header stamps (when the measurement was taken), or the bag's receive
times where a topic's header stamps are all zero (the notes say so).  The streams are then put
on one time base by :func:`omnikin.formats.align.align_streams` (a fitted clock offset between
the wheels and the ground truth, wheel angles interpolated onto the truth's timestamps).

Bounded: the bag's size (:data:`MAX_BAG_BYTES`) and the number of messages read
(:data:`MAX_MESSAGES`, counted from the bag's index before anything is read).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._checks import printable
from ..errors import ConfigError, MissingDependencyError, install_hint

__all__ = [
    "BagStreams",
    "BagConversion",
    "read_bag_streams",
    "bag_to_log",
    "convert_rosbag",
    "wheel_aliases",
    "yaw_from_quaternion",
    "require_rosbags",
    "MAX_BAG_BYTES",
    "MAX_MESSAGES",
    "JOINT_STATE",
    "TRUTH_TYPES",
    "IMU",
]

#: Largest bag read [bytes] (a rosbag2 folder: the sum of its files).
MAX_BAG_BYTES = 8 * 1024**3
#: Most messages read from the chosen topics (all of them together): about 2.5 min of reading
#: at the ~13 000 messages per second rosbags deserialises.
MAX_MESSAGES = 2_000_000

JOINT_STATE = "sensor_msgs/msg/JointState"
IMU = "sensor_msgs/msg/Imu"
#: Message types accepted as ground truth.
TRUTH_TYPES = (
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "geometry_msgs/msg/TransformStamped",
    "nav_msgs/msg/Odometry",
    "tf2_msgs/msg/TFMessage",
)
_NAME = re.compile(r"^[A-Za-z0-9_./:~-]{1,80}$")
#: Joint names of the numbered wheel forms of :func:`wheel_aliases` (w3, wheel_3_joint, ...).
_NUMBERED = re.compile(r"^(w|wheel_?|joint_)(\d{1,4})(_joint)?$", re.IGNORECASE)


def require_rosbags():
    """The ``rosbags`` package, or :class:`~omnikin.errors.MissingDependencyError`."""
    try:
        import rosbags.highlevel
        import rosbags.rosbag2
        import rosbags.typesys
    except ImportError as exc:
        raise MissingDependencyError(
            f"reading or writing ROS bags needs the rosbags package, which cannot be imported "
            f"({exc}); install it with: {install_hint('logs')}"
        ) from None
    import rosbags

    return rosbags


def yaw_from_quaternion(x, y, z, w) -> np.ndarray:
    """Yaw [rad] of unit quaternions (x, y, z, w), in (−π, π] (``atan2(2(wz + xy), 1 − 2(y² +
    z²))``, the z-y-x convention of REP-103).

    >>> round(float(yaw_from_quaternion(0.0, 0.0, math.sin(0.6), math.cos(0.6))), 12)
    1.2
    """
    x, y, z, w = (np.asarray(v, dtype=float) for v in (x, y, z, w))
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wheel_aliases(robot) -> list[set[str]]:
    """The joint names (lower case) taken to mean each wheel of ``robot`` when no joint map is
    given: ``w1``, ``wheel_1``, ``wheel1``, ``wheel_1_joint``, ``wheel1_joint``, ``joint_1``;
    and, when every wheel sits in its own quadrant of the body frame, the corner's names
    (``front_left_wheel_joint``, ``front_left_wheel``, ``front_left``, ``fl_wheel_joint``,
    ``fl_wheel``, ``fl``).

    >>> from omnikin import presets
    >>> sorted(wheel_aliases(presets.four_mecanum())[1])[:3]
    ['joint_2', 'rear_left', 'rear_left_wheel']
    """
    out = []
    for i in range(1, robot.n_wheels + 1):
        out.append(
            {
                f"w{i}",
                f"wheel_{i}",
                f"wheel{i}",
                f"wheel_{i}_joint",
                f"wheel{i}_joint",
                f"joint_{i}",
            }
        )
    corners = []
    for w in robot.wheels:
        if abs(w.x) < 1e-9 or abs(w.y) < 1e-9:
            corners = []
            break
        corners.append(("front" if w.x > 0 else "rear", "left" if w.y > 0 else "right"))
    if corners and len(set(corners)) == len(corners):
        for aliases, (fr, lr) in zip(out, corners):
            for stem in (f"{fr}_{lr}", f"{fr[0]}{lr[0]}"):
                aliases.update({f"{stem}_wheel_joint", f"{stem}_wheel", stem})
    return out


@dataclass(frozen=True)
class BagStreams:
    """The streams of a bag, each on its own timestamps [s, the bag's clock].

    ``wheel_t`` (N,), ``wheel_angles`` (N, n) [rad, robot order, signs applied],
    ``joint_names`` the joints used (robot order), ``from_velocity`` whether the angles were
    integrated from ``velocity``; ``truth_t`` (M,), ``truth`` (M, 3) [m, m, rad unwrapped] or
    ``None``; ``gyro_t``, ``gyro_rate`` [rad/s], ``gyro_theta`` [rad] or ``None``; ``notes``
    what the reader had to decide."""

    wheel_t: np.ndarray
    wheel_angles: np.ndarray
    joint_names: tuple[str, ...]
    from_velocity: bool
    truth_t: np.ndarray | None
    truth: np.ndarray | None
    gyro_t: np.ndarray | None
    gyro_rate: np.ndarray | None
    gyro_theta: np.ndarray | None
    notes: tuple[str, ...]


@dataclass(frozen=True)
class BagConversion:
    """A bag converted: ``log`` (:class:`~omnikin.formats.logs.WheelLog`), ``streams`` (what was
    read), ``aligned`` (:class:`~omnikin.formats.align.Aligned`: the offset applied and, when
    fitted, the fit) and ``notes``."""

    log: object
    streams: BagStreams
    aligned: object
    notes: tuple[str, ...]


# ------------------------------------------------------------------------------- bag opening
def _bag_size(path: Path) -> int:
    if path.is_dir():
        total = 0
        with os.scandir(path) as entries:
            for k, entry in enumerate(entries):
                if k > 10_000:
                    raise ConfigError(
                        f"{printable(path)}: more than 10000 entries: not a bag folder"
                    )
                if entry.is_file(follow_symlinks=False):
                    total += entry.stat(follow_symlinks=False).st_size
        return total
    return path.stat().st_size


def _open_reader(path: Path, max_bytes: int):
    require_rosbags()
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Reader as Reader2
    from rosbags.typesys import Stores, get_typestore

    shown = printable(path)
    if not path.exists():
        raise ConfigError(f"{shown}: no such file or folder")
    if not (path.is_dir() or path.is_file()):
        raise ConfigError(f"{shown}: not a regular file or a folder")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise ConfigError(f"{shown}: a folder without metadata.yaml: not a rosbag2 bag")
    size = _bag_size(path)
    if size > max_bytes:
        raise ConfigError(f"{shown}: the bag is {size} bytes; the limit is {max_bytes} bytes")
    reader = AnyReader([path], default_typestore=get_typestore(Stores.LATEST))
    if path.is_dir() and not reader.is2:
        # AnyReader takes every name ending in .bag for rosbag1; a folder is a rosbag2 bag
        # (``simulate --log run.bag`` writes one)
        reader.is2 = True
        reader.readers = [Reader2(path)]
    try:
        reader.open()
    except Exception as exc:  # rosbags raises many kinds; none of them is ours
        raise ConfigError(
            f"{shown}: not a ROS bag that can be read ({type(exc).__name__})"
        ) from None
    return reader


def _is_reader_error(exc: BaseException) -> bool:
    """An error of rosbags (or of the decompression and struct unpacking under it) reading a
    damaged bag, as opposed to one of ours."""
    if isinstance(exc, (ConfigError, MemoryError)):
        return False
    module = type(exc).__module__ or ""
    return module.startswith(("rosbags", "backports", "compression", "zstd", "lz4")) or isinstance(
        exc, (struct.error, EOFError, UnicodeDecodeError, IndexError, OSError)
    )


def _listing(names, limit: int = 12) -> str:
    names = sorted(names)
    shown = [printable(n)[:100] for n in names[:limit]]
    more = len(names) - len(shown)
    return ", ".join(shown) + (f" and {more} more" if more > 0 else "") if names else "none"


def _connections(reader, topic: str, types, what: str, shown: str):
    conns = [c for c in reader.connections if c.topic == topic]
    if not conns:
        topics = {f"{c.topic} ({c.msgtype})" for c in reader.connections}
        raise ConfigError(
            f"{shown}: no topic {printable(topic)} ({what}); the bag has {_listing(topics)}"
        )
    bad = {c.msgtype for c in conns if c.msgtype not in types}
    if bad:
        raise ConfigError(
            f"{shown}: topic {printable(topic)} is {_listing(bad)}; {what} must be "
            f"{' or '.join(types)}"
        )
    return conns


def _stamp(header, log_ns: int) -> tuple[int, int]:
    s = header.stamp
    return int(s.sec) * 1_000_000_000 + int(s.nanosec), log_ns


def _times(stamps: list[tuple[int, int]], topic: str, notes: list) -> np.ndarray:
    """Header stamps in ns (bag receive times if the header stamps are all zero) → seconds."""
    arr = np.asarray(stamps, dtype=np.int64).reshape(-1, 2)
    if np.all(arr[:, 0] == 0):
        notes.append(f"{topic}: header stamps are all zero: the bag's receive times are used")
        ns = arr[:, 1]
    else:
        ns = arr[:, 0]
    return ns


def _sorted_unique(ns: np.ndarray, values: list[np.ndarray], topic: str, notes: list):
    order = np.argsort(ns, kind="stable")
    ns = ns[order]
    keep = np.ones(ns.size, bool)
    keep[1:] = ns[1:] != ns[:-1]
    if not keep.all():
        notes.append(f"{topic}: {int((~keep).sum())} messages with a repeated timestamp dropped")
    if np.any(order != np.arange(order.size)):
        notes.append(f"{topic}: messages not in time order: sorted by stamp")
    return ns[keep], [v[order][keep] for v in values]


def _wheel_columns(names: tuple[str, ...], robot, joint_map, shown: str, topic: str):
    """(column index in the message, sign) per robot wheel, from the joint map or the names."""
    n = robot.n_wheels
    if joint_map is not None:
        if not isinstance(joint_map, dict) or not joint_map:
            raise ConfigError(
                "joint_map: must map joint names to wheel numbers 1..n (negative "
                "for a flipped joint)"
            )
        slots = {}
        for name, k in joint_map.items():
            if isinstance(k, bool) or not isinstance(k, int) or not 1 <= abs(k) <= n:
                raise ConfigError(
                    f"joint_map[{printable(name)}] = {k!r}: must be a wheel "
                    f"number 1..{n} (negative for a flipped joint)"
                )
            if abs(k) in slots:
                raise ConfigError(f"joint_map: wheel {abs(k)} is given twice")
            slots[abs(k)] = (name, -1.0 if k < 0 else 1.0)
        missing = [i for i in range(1, n + 1) if i not in slots]
        if missing:
            raise ConfigError(
                f"joint_map: no joint for wheel{'s' if len(missing) > 1 else ''} "
                f"{', '.join(map(str, missing))} (the robot has {n} wheels)"
            )
        wanted = [slots[i] for i in range(1, n + 1)]
    else:
        aliases = wheel_aliases(robot)
        wanted = []
        for i, alias in enumerate(aliases):
            hits = [s for s in names if s.lower() in alias]
            if len(hits) != 1:
                raise ConfigError(
                    f"{shown}: the joints of {printable(topic)} ({_listing(names)}) do not name "
                    f"the robot's wheel W{i + 1} {'once' if hits else 'at all'}: give a joint "
                    f"map (--joint-map NAME=1,NAME=2,...; -k for a flipped joint)"
                )
            wanted.append((hits[0], 1.0))
        beyond = sorted(
            int(m.group(2)) for m in map(_NUMBERED.match, names) if m and int(m.group(2)) > n
        )
        if beyond:
            raise ConfigError(
                f"{shown}: the joints of {printable(topic)} name wheel "
                f"{beyond[0]} but the robot has {n} wheels: is it the right robot "
                f"file? (give a joint map to use some of the joints)"
            )
    return wanted


def _read_joint_states(reader, conns, robot, joint_map, shown, topic, notes, max_messages):
    stamps, rows, speeds = [], [], []
    wheel_joints: tuple[str, ...] = ()  # the wheel joints of the last message used
    skipped = 0
    first_error = None
    layouts: dict[tuple, tuple | None] = {}  # joint names → columns, or None: not usable
    mapped = None if joint_map is None else _wheel_columns((), robot, joint_map, shown, topic)
    for conn, log_ns, raw in reader.messages(connections=conns):
        msg = reader.deserialize(raw, conn.msgtype)
        names = tuple(msg.name)
        if names not in layouts:
            if len(layouts) > 1000:
                raise ConfigError(
                    f"{shown}: {printable(topic)}: more than 1000 different sets of joint names"
                )
            try:  # several publishers may share the topic (an arm's joints, casters)
                wanted = (
                    mapped
                    if mapped is not None
                    else _wheel_columns(names, robot, None, shown, topic)
                )
                index = {s: j for j, s in enumerate(names)}
                if any(w[0] not in index for w in wanted):
                    raise ConfigError("not every wheel joint")
                layouts[names] = (
                    names,
                    np.array([index[w[0]] for w in wanted]),
                    np.array([w[1] for w in wanted]),
                    tuple(w[0] for w in wanted),
                )
            except ConfigError as exc:
                first_error = first_error or exc
                layouts[names] = None
        layout = layouts[names]
        if layout is None:
            skipped += 1
            continue
        _, cols, signs, joints = layout
        pos = np.asarray(msg.position, dtype=float)
        vel = np.asarray(msg.velocity, dtype=float)
        if pos.size == len(names):
            rows.append(pos[cols] * signs)
            speeds.append(None)
        elif vel.size == len(names):
            rows.append(None)
            speeds.append(vel[cols] * signs)
        else:
            skipped += 1
            continue
        stamps.append(_stamp(msg.header, log_ns))
        wheel_joints = joints
        if len(stamps) > max_messages:
            raise ConfigError(f"{shown}: more than {max_messages} messages on {printable(topic)}")
    if not stamps:
        if joint_map is None and first_error is not None:
            raise first_error
        if joint_map is not None:
            raise ConfigError(
                f"{shown}: no message on {printable(topic)} holds every joint of the joint map"
            )
        raise ConfigError(
            f"{shown}: no JointState message on {printable(topic)} holds the robot's wheel joints"
        )
    if skipped:
        notes.append(
            f"{topic}: {skipped} messages without every wheel joint (or with neither "
            f"positions nor velocities for them) skipped"
        )
    ns = _times(stamps, topic, notes)
    has_pos = np.array([r is not None for r in rows])
    from_velocity = not has_pos.any()
    if has_pos.any() and not has_pos.all():
        notes.append(f"{topic}: {int((~has_pos).sum())} messages without positions skipped")
        ns = ns[has_pos]
        rows = [r for r in rows if r is not None]
    if from_velocity:
        values = np.asarray(speeds, dtype=float)
    else:
        values = np.asarray(rows, dtype=float)
    if not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(values), axis=1))[0])
        raise ConfigError(
            f"{shown}: {printable(topic)} message {bad}: a wheel "
            f"{'velocity' if from_velocity else 'position'} is not finite"
        )
    ns, (values,) = _sorted_unique(ns, [values], topic, notes)
    t = ns.astype(float) * 1e-9
    if from_velocity:
        notes.append(
            f"{topic}: no positions, only velocities: wheel angles integrated from "
            f"them (trapezoidal rule; they drift where encoder positions would not)"
        )
        values = np.vstack(
            [
                np.zeros(values.shape[1]),
                np.cumsum(0.5 * (values[1:] + values[:-1]) * np.diff(t)[:, None], axis=0),
            ]
        )
    return ns, values, wheel_joints, from_velocity


def _pose_of(msg, msgtype):
    if msgtype == "nav_msgs/msg/Odometry" or msgtype.endswith("PoseWithCovarianceStamped"):
        p = msg.pose.pose
        return p.position, p.orientation
    if msgtype == "geometry_msgs/msg/PoseStamped":
        return msg.pose.position, msg.pose.orientation
    return msg.transform.translation, msg.transform.rotation  # TransformStamped


def _read_truth(reader, conns, frames, shown, topic, notes, max_messages):
    by_pair: dict[tuple[str, str], list] = {}
    count = 0
    for conn, log_ns, raw in reader.messages(connections=conns):
        msg = reader.deserialize(raw, conn.msgtype)
        items = list(msg.transforms) if conn.msgtype == "tf2_msgs/msg/TFMessage" else [msg]
        for m in items:
            if conn.msgtype in (
                "tf2_msgs/msg/TFMessage",
                "geometry_msgs/msg/TransformStamped",
                "nav_msgs/msg/Odometry",
            ):
                pair = (m.header.frame_id.lstrip("/"), m.child_frame_id.lstrip("/"))
            else:
                pair = (m.header.frame_id.lstrip("/"), "")
            if (
                frames is not None
                and conn.msgtype in ("tf2_msgs/msg/TFMessage", "geometry_msgs/msg/TransformStamped")
                and pair != frames
            ):
                continue
            p, q = _pose_of(
                m,
                conn.msgtype
                if conn.msgtype != "tf2_msgs/msg/TFMessage"
                else "geometry_msgs/msg/TransformStamped",
            )
            by_pair.setdefault(pair, []).append(
                (_stamp(m.header, log_ns), (p.x, p.y, q.x, q.y, q.z, q.w))
            )
            count += 1
            if count > max_messages:
                raise ConfigError(f"{shown}: more than {max_messages} poses on {printable(topic)}")
    if not by_pair:
        what = (
            f"no transform {printable(frames[0])} -> {printable(frames[1])}"
            if frames is not None
            else "no pose"
        )
        raise ConfigError(f"{shown}: {what} on {printable(topic)}")
    if len(by_pair) > 1:
        pairs = {f"{a}->{b}" for a, b in by_pair}
        raise ConfigError(
            f"{shown}: {printable(topic)} holds {len(by_pair)} frame pairs "
            f"({_listing(pairs)}): choose one (--truth-frames PARENT:CHILD)"
        )
    ((pair, samples),) = by_pair.items()
    ns = _times([s for s, _ in samples], topic, notes)
    v = np.asarray([x for _, x in samples], dtype=float)
    # a tracker that loses the body publishes NaN or a zero quaternion: those samples are dropped
    with np.errstate(invalid="ignore"):
        lost = ~np.all(np.isfinite(v), axis=1) | (np.linalg.norm(v[:, 2:6], axis=1) < 1e-6)
    if lost.all():
        raise ConfigError(f"{shown}: no pose on {printable(topic)} is finite")
    if lost.any():
        notes.append(
            f"{topic}: {int(lost.sum())} poses with NaN or a zero quaternion (tracking "
            f"lost) dropped"
        )
        ns, v = ns[~lost], v[~lost]
    ns, (v,) = _sorted_unique(ns, [v], topic, notes)
    norm = np.linalg.norm(v[:, 2:6], axis=1)
    if np.any(np.abs(norm - 1.0) > 1e-3):
        bad = int(np.argmax(np.abs(norm - 1)))
        raise ConfigError(
            f"{shown}: {printable(topic)} pose {bad + 1}: the quaternion is not a "
            f"unit quaternion (norm {norm[bad]:.4g})"
        )
    # the angle between the body's z axis and the world's: 2·asin|(q_x, q_y)|
    tilt = 2.0 * np.arcsin(np.minimum(1.0, np.hypot(v[:, 2], v[:, 3])))
    if np.any(tilt > math.radians(10.0)):
        notes.append(
            f"{topic}: the body is tilted by more than 10 degrees in some poses: the "
            f"yaw of a 3D pose is used as the heading"
        )
    theta = np.unwrap(yaw_from_quaternion(*v[:, 2:6].T))
    return ns, np.column_stack([v[:, 0], v[:, 1], theta]), pair


def _read_imu(reader, conns, shown, topic, notes, max_messages):
    stamps, rate, quat, has_orientation = [], [], [], True
    for conn, log_ns, raw in reader.messages(connections=conns):
        msg = reader.deserialize(raw, conn.msgtype)
        stamps.append(_stamp(msg.header, log_ns))
        rate.append(float(msg.angular_velocity.z))
        o = msg.orientation
        quat.append((o.x, o.y, o.z, o.w))
        if float(np.asarray(msg.orientation_covariance)[0]) == -1.0:
            has_orientation = False
        if len(stamps) > max_messages:
            raise ConfigError(f"{shown}: more than {max_messages} messages on {printable(topic)}")
    if len(stamps) < 2:
        raise ConfigError(f"{shown}: fewer than 2 Imu messages on {printable(topic)}")
    ns = _times(stamps, topic, notes)
    rate = np.asarray(rate)
    quat = np.asarray(quat, dtype=float)
    if not (np.all(np.isfinite(rate)) and np.all(np.isfinite(quat))):
        raise ConfigError(f"{shown}: an Imu message on {printable(topic)} is not finite")
    ns, (rate, quat) = _sorted_unique(ns, [rate, quat], topic, notes)
    theta = None
    if has_orientation and np.all(np.abs(np.linalg.norm(quat, axis=1) - 1.0) < 1e-3):
        theta = np.unwrap(yaw_from_quaternion(*quat.T))
    else:
        notes.append(
            f"{topic}: no orientation (covariance[0] = -1 or not unit quaternions): "
            f"only the rate is used"
        )
    return ns, rate, theta


def read_bag_streams(
    path,
    robot,
    *,
    wheels_topic: str,
    truth_topic: str | None = None,
    truth_frames: tuple[str, str] | None = None,
    gyro_topic: str | None = None,
    joint_map: dict | None = None,
    max_messages: int = MAX_MESSAGES,
    max_bytes: int = MAX_BAG_BYTES,
) -> BagStreams:
    """Read the wheel, ground-truth and gyro streams of a bag (each on its own timestamps).

    Parameters
    ----------
    path : str or os.PathLike
        A rosbag1 file, a rosbag2 folder, or a rosbag2 ``.db3`` / ``.mcap`` file.
    robot : Robot
        The robot the log is of (wheel count; wheel names for matching joint names).
    wheels_topic : str
        The ``sensor_msgs/msg/JointState`` topic.
    truth_topic : str, optional
        The ground-truth topic (see :data:`TRUTH_TYPES`).
    truth_frames : (str, str), optional
        ``(parent, child)`` frame ids of the transforms to use on a ``/tf`` topic (needed when
        it holds more than one pair).
    gyro_topic : str, optional
        A ``sensor_msgs/msg/Imu`` topic.
    joint_map : dict, optional
        Joint name → wheel number 1..n (``-k``: the joint's positive sense is wheel k's negative
        spin).  Default: the joint names matched to the robot's wheels (:func:`wheel_aliases`).
    max_messages, max_bytes : int
        Bounds: messages on the chosen topics (from the bag's index, before reading) and the
        bag's size.

    Returns
    -------
    BagStreams

    Raises
    ------
    ConfigError
        A file that is not a readable bag, too large, a topic missing or of the wrong type,
        joint names that do not match the robot, too many messages, non-finite values.
    MissingDependencyError
        ``rosbags`` is not installed (``pip install "omnikin[logs]"``).
    """
    from ..kinematics.robot import Robot

    if not isinstance(robot, Robot):
        raise ConfigError("robot: must be an omnikin.Robot")
    for name, topic in (
        ("wheels_topic", wheels_topic),
        ("truth_topic", truth_topic),
        ("gyro_topic", gyro_topic),
    ):
        if topic is not None and not (
            isinstance(topic, str) and topic.startswith("/") and _NAME.match(topic)
        ):
            raise ConfigError(f"{name} = {topic!r}: must be a ROS topic name such as /joint_states")
    if truth_frames is not None:
        if not (
            isinstance(truth_frames, tuple)
            and len(truth_frames) == 2
            and all(isinstance(f, str) and f and _NAME.match(f) for f in truth_frames)
        ):
            raise ConfigError(f"truth_frames = {truth_frames!r}: must be (parent, child) frame ids")
        parent, child = truth_frames
        truth_frames = (parent.lstrip("/"), child.lstrip("/"))
    path = Path(path)
    shown = printable(path)
    notes: list[str] = []
    reader = _open_reader(path, max_bytes)
    try:
        wconns = _connections(reader, wheels_topic, (JOINT_STATE,), "the wheels", shown)
        tconns = (
            None
            if truth_topic is None
            else _connections(reader, truth_topic, TRUTH_TYPES, "the ground truth", shown)
        )
        gconns = (
            None
            if gyro_topic is None
            else _connections(reader, gyro_topic, (IMU,), "the gyro", shown)
        )
        total = sum(c.msgcount for cs in (wconns, tconns, gconns) if cs for c in cs)
        if total > max_messages:
            raise ConfigError(
                f"{shown}: the chosen topics hold {total} messages; the limit is {max_messages}"
            )
        wns, angles, used, from_velocity = _read_joint_states(
            reader, wconns, robot, joint_map, shown, wheels_topic, notes, max_messages
        )
        if wns.size < 2:
            raise ConfigError(f"{shown}: fewer than 2 wheel samples on {printable(wheels_topic)}")
        truth_t = truth = None
        if tconns is not None:
            tns, truth, _ = _read_truth(
                reader, tconns, truth_frames, shown, truth_topic, notes, max_messages
            )
            if tns.size < 2:
                raise ConfigError(f"{shown}: fewer than 2 poses on {printable(truth_topic)}")
            truth_t = tns
        gyro_t = rate = theta = None
        if gconns is not None:
            gyro_t, rate, theta = _read_imu(reader, gconns, shown, gyro_topic, notes, max_messages)
    except Exception as exc:
        if not _is_reader_error(exc):
            raise
        raise ConfigError(
            f"{shown}: a message that cannot be read ({type(exc).__name__}): a "
            f"truncated or damaged bag?"
        ) from None
    finally:
        with contextlib.suppress(Exception):
            reader.close()
    # one origin for every stream (ns integers first: epoch times lose precision as floats)
    origin = min(int(x[0]) for x in (wns, truth_t, gyro_t) if x is not None)

    def seconds(ns: np.ndarray) -> np.ndarray:
        return (ns - origin).astype(float) * 1e-9

    return BagStreams(
        wheel_t=seconds(wns),
        wheel_angles=angles,
        joint_names=tuple(used),
        from_velocity=from_velocity,
        truth_t=None if truth_t is None else seconds(truth_t),
        truth=truth,
        gyro_t=None if gyro_t is None else seconds(gyro_t),
        gyro_rate=rate,
        gyro_theta=theta,
        notes=tuple(notes),
    )


def bag_to_log(
    path,
    robot,
    *,
    wheels_topic: str,
    truth_topic: str | None = None,
    truth_frames: tuple[str, str] | None = None,
    gyro_topic: str | None = None,
    joint_map: dict | None = None,
    offset: float | str = "fit",
    onto: str = "truth",
    max_offset: float = 0.5,
    max_messages: int = MAX_MESSAGES,
    max_bytes: int = MAX_BAG_BYTES,
) -> BagConversion:
    """A bag as an omnikin :class:`~omnikin.formats.logs.WheelLog`: :func:`read_bag_streams`,
    then :func:`~omnikin.formats.align.align_streams`.

    Parameters
    ----------
    path, robot, wheels_topic, truth_topic, truth_frames, gyro_topic, joint_map, max_messages, \
max_bytes
        As :func:`read_bag_streams`.
    offset : "fit" or float
        ``"fit"``: the clock offset between wheels and ground truth fitted within
        ``±max_offset`` [s]; or a number [s] added to the wheel and gyro stamps.  Without
        ground truth the offset is 0 unless given.
    onto : {"truth", "wheels"}
        The time base: the ground truth's instants (wheel angles interpolated onto them) or the
        wheels'.
    max_offset : float
        Half-width [s] of the offset search.

    Returns
    -------
    BagConversion
        ``.log`` the wheel log (``t`` from 0 s), ``.aligned`` the offset applied (and the fit),
        ``.streams`` what was read, ``.notes`` what the reader decided.

    Raises
    ------
    ConfigError
        As :func:`read_bag_streams`, and streams that do not overlap or an offset at the edge
        of the range searched.
    MissingDependencyError
        ``rosbags`` is not installed.

    Examples
    --------
    A simulated run written as a ROS 2 bag and read back:

    >>> import omnikin, tempfile, pathlib
    >>> from omnikin import presets
    >>> from omnikin.interop.bag_write import write_bag
    >>> robot = presets.four_mecanum()
    >>> run = omnikin.simulate(robot, omnikin.ExponentialController(0.8),
    ...                        omnikin.StaticTarget((1.0, 0.5, 0.3)), (0.0, 0.0, 0.0),
    ...                        duration=2.0, dt=0.01)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     bag = write_bag(run, pathlib.Path(folder) / "run.bag")
    ...     conv = bag_to_log(bag, robot, wheels_topic="/joint_states", truth_topic="/odom",
    ...                       offset=0.0)
    >>> conv.log
    WheelLog('rosbag run.bag', 200 samples over 1.99 s, 4 wheels, truth)
    >>> bool(abs(conv.log.truth - run.pose).max() < 1e-12)
    True
    """
    from ..formats.align import streams_to_log

    s = read_bag_streams(
        path,
        robot,
        wheels_topic=wheels_topic,
        truth_topic=truth_topic,
        truth_frames=truth_frames,
        gyro_topic=gyro_topic,
        joint_map=joint_map,
        max_messages=max_messages,
        max_bytes=max_bytes,
    )
    log, a, notes = streams_to_log(
        s,
        robot,
        offset=offset,
        onto=onto,
        max_offset=max_offset,
        source=f"rosbag {Path(path).name}",
    )
    return BagConversion(log=log, streams=s, aligned=a, notes=notes)


def convert_rosbag(
    path,
    *,
    robot=None,
    wheels_topic=None,
    truth_topic=None,
    truth_frames=None,
    gyro_topic=None,
    joint_map=None,
    time_offset=None,
    max_offset=None,
    onto=None,
):
    """The converter behind ``omnikin log convert --from rosbag BAG --robot ROBOT.yaml
    --wheels-topic /joint_states [--truth-topic /mocap/pose] ...``: :func:`bag_to_log`'s log
    (``robot`` a Robot or a robot file; ``joint_map`` a mapping or ``"NAME=1,NAME=-2,..."``;
    ``truth_frames`` ``"PARENT:CHILD"``; ``time_offset`` ``"fit"`` or seconds).  The notes are
    issued as :class:`~omnikin.formats.log_sources.LogNote` warnings."""
    from ..formats.log_sources import (
        emit_notes,
        parse_frames,
        parse_joint_map,
        parse_offset,
        resolve_robot,
    )

    robot = resolve_robot(robot)
    if wheels_topic is None:
        raise ConfigError("--wheels-topic: the JointState topic is needed (e.g. /joint_states)")
    conv = bag_to_log(
        path,
        robot,
        wheels_topic=wheels_topic,
        truth_topic=truth_topic,
        truth_frames=parse_frames(truth_frames),
        gyro_topic=gyro_topic,
        joint_map=parse_joint_map(joint_map),
        offset=parse_offset(time_offset),
        onto=onto or "truth",
        max_offset=0.5 if max_offset is None else max_offset,
    )
    emit_notes(conv.notes)
    return conv.log
