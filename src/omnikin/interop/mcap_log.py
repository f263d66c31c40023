"""A simulation as an MCAP file that Foxglove (and Lichtblick) open: the robot moving in 3D, its
target, the path, and every number on a plot.

Encoding: JSON messages with JSON-Schema schemas (MCAP's ``json`` / ``jsonschema`` profile).  The
well-known Foxglove schemas are recognised by name (``foxglove.FrameTransforms``,
``foxglove.PosesInFrame``, ``foxglove.SceneUpdate``), whatever the encoding; JSON needs nothing
beyond the ``mcap`` package (``pip install "omnikin[ros]"``), keeps every float exactly (Python
writes the shortest round-trip text) and can be read by any tool without generated classes.
Protobuf (``foxglove-schemas-protobuf``) would make the file about half as large but pulls in
``protobuf`` for a file the viewer reads just as well; the chunks are zstd-compressed instead.

Topics (:data:`MCAP_TOPICS`), log and publish time = simulation time (``start_time`` + t, in ns):

===================== ========================= ===============================================
topic                 schema                    what
===================== ========================= ===============================================
``/tf``               foxglove.FrameTransforms  world → base_link (robot pose) and world → target
                                                (reference pose), every logged sample
``/omnikin/state``    omnikin.State             x, y, θ, the reference, e = x − x*, saturation:
                                                the CSV's columns, for the Plot panel
``/omnikin/wheels``   omnikin.WheelSpeeds       wheel names W1..Wn and spin u [rad/s]
``/omnikin/modules``  omnikin.ModuleStates      a swerve run only: M1..Mn, spin [rad/s], angle
                                                [rad] before each step
``/omnikin/path``     foxglove.PosesInFrame     the robot's whole path (one message at t0)
``/omnikin/target_path`` foxglove.PosesInFrame  the reference path (one message at t0)
``/omnikin/scene``    foxglove.SceneUpdate      the robot drawn in base_link (body outline,
                                                wheels as boxes, drive arrows, roller lines,
                                                labels) and the target arrow, at t0, frame-locked
===================== ========================= ===============================================

A pose (x, y, θ) is a translation (x, y, 0) and the quaternion (0, 0, sin θ/2, cos θ/2).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import MissingDependencyError, SimulationError, install_hint
from ..files import atomic_path
from ..kinematics.robot import Robot
from ..formats.robot_yaml import robot_to_yaml
from .._checks import show

if TYPE_CHECKING:
    from ..kinematics.swerve import SwerveRobot

__all__ = [
    "McapUnavailableError",
    "MCAP_TOPICS",
    "ESTIMATE_TOPICS",
    "MODULE_TOPICS",
    "SCHEMAS",
    "write_mcap",
    "yaw_quaternion",
    "require_mcap",
]

#: Topics and their schema names.
MCAP_TOPICS = {
    "/tf": "foxglove.FrameTransforms",
    "/omnikin/state": "omnikin.State",
    "/omnikin/wheels": "omnikin.WheelSpeeds",
    "/omnikin/path": "foxglove.PosesInFrame",
    "/omnikin/target_path": "foxglove.PosesInFrame",
    "/omnikin/scene": "foxglove.SceneUpdate",
}
#: Most poses in one path message (longer runs are thinned evenly, the last pose kept).
MAX_PATH_POSES = 10_000


class McapUnavailableError(MissingDependencyError):
    """The ``mcap`` package is not installed (``pip install "omnikin[ros]"``)."""


# ------------------------------------------------------------------------------- JSON schemas
def _obj(title: str | None, **props) -> dict:
    schema = {"type": "object", "properties": props}
    if title:
        schema = {"title": title, **schema}
    return schema


def _array(items) -> dict:
    return {"type": "array", "items": items}


_NUM = {"type": "number"}
_INT = {"type": "integer"}
_STR = {"type": "string"}
_BOOL = {"type": "boolean"}
_NSEC = {"type": "integer", "minimum": 0, "maximum": 999_999_999}
_TIME = {
    "title": "time",
    "type": "object",
    "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": _NSEC},
}
_DURATION = {"title": "duration", "type": "object", "properties": {"sec": _INT, "nsec": _NSEC}}
_VEC3 = _obj("foxglove.Vector3", x=_NUM, y=_NUM, z=_NUM)
_POINT3 = _obj("foxglove.Point3", x=_NUM, y=_NUM, z=_NUM)
_QUAT = _obj("foxglove.Quaternion", x=_NUM, y=_NUM, z=_NUM, w=_NUM)
_POSE = _obj("foxglove.Pose", position=_VEC3, orientation=_QUAT)
_COLOR = _obj("foxglove.Color", r=_NUM, g=_NUM, b=_NUM, a=_NUM)
_FRAME_TRANSFORM = _obj(
    "foxglove.FrameTransform",
    timestamp=_TIME,
    parent_frame_id=_STR,
    child_frame_id=_STR,
    translation=_VEC3,
    rotation=_QUAT,
)
_ENTITY = _obj(
    "foxglove.SceneEntity",
    timestamp=_TIME,
    frame_id=_STR,
    id=_STR,
    lifetime=_DURATION,
    frame_locked=_BOOL,
    metadata=_array(_obj("foxglove.KeyValuePair", key=_STR, value=_STR)),
    arrows=_array(
        _obj(
            "foxglove.ArrowPrimitive",
            pose=_POSE,
            shaft_length=_NUM,
            shaft_diameter=_NUM,
            head_length=_NUM,
            head_diameter=_NUM,
            color=_COLOR,
        )
    ),
    cubes=_array(_obj("foxglove.CubePrimitive", pose=_POSE, size=_VEC3, color=_COLOR)),
    spheres=_array(_obj("foxglove.SpherePrimitive", pose=_POSE, size=_VEC3, color=_COLOR)),
    cylinders=_array(
        _obj(
            "foxglove.CylinderPrimitive",
            pose=_POSE,
            size=_VEC3,
            bottom_scale=_NUM,
            top_scale=_NUM,
            color=_COLOR,
        )
    ),
    lines=_array(
        _obj(
            "foxglove.LinePrimitive",
            type={
                "title": "foxglove.LineType",
                "type": "integer",
                "enum": [0, 1, 2],
                "description": "0 strip, 1 loop, 2 list",
            },
            pose=_POSE,
            thickness=_NUM,
            scale_invariant=_BOOL,
            points=_array(_POINT3),
            color=_COLOR,
            colors=_array(_COLOR),
            indices=_array({"type": "integer", "minimum": 0}),
        )
    ),
    triangles=_array(
        _obj(
            "foxglove.TriangleListPrimitive",
            pose=_POSE,
            points=_array(_POINT3),
            color=_COLOR,
            colors=_array(_COLOR),
            indices=_array({"type": "integer", "minimum": 0}),
        )
    ),
    texts=_array(
        _obj(
            "foxglove.TextPrimitive",
            pose=_POSE,
            billboard=_BOOL,
            font_size=_NUM,
            scale_invariant=_BOOL,
            color=_COLOR,
            text=_STR,
        )
    ),
    models=_array(
        _obj(
            "foxglove.ModelPrimitive",
            pose=_POSE,
            scale=_VEC3,
            color=_COLOR,
            override_color=_BOOL,
            url=_STR,
            media_type=_STR,
            data={"type": "string", "contentEncoding": "base64"},
        )
    ),
)

#: The JSON Schema of every schema name used (Foxglove's fields, our own types' fields).
SCHEMAS = {
    "foxglove.FrameTransforms": _obj(
        "foxglove.FrameTransforms", transforms=_array(_FRAME_TRANSFORM)
    ),
    "foxglove.PosesInFrame": _obj(
        "foxglove.PosesInFrame", timestamp=_TIME, frame_id=_STR, poses=_array(_POSE)
    ),
    "foxglove.SceneUpdate": _obj(
        "foxglove.SceneUpdate",
        deletions=_array(
            _obj(
                "foxglove.SceneEntityDeletion",
                timestamp=_TIME,
                type={"type": "integer", "enum": [0, 1]},
                id=_STR,
            )
        ),
        entities=_array(_ENTITY),
    ),
    "omnikin.State": _obj(
        "omnikin.State",
        timestamp=_TIME,
        t=_NUM,
        **{
            k: _NUM
            for k in (
                "x",
                "y",
                "theta",
                "x_ref",
                "y_ref",
                "theta_ref",
                "e_x",
                "e_y",
                "e_theta",
                "saturation",
            )
        },
    ),
    "omnikin.WheelSpeeds": _obj(
        "omnikin.WheelSpeeds", timestamp=_TIME, name=_array(_STR), velocity=_array(_NUM)
    ),
    "omnikin.Estimate": _obj(
        "omnikin.Estimate",
        timestamp=_TIME,
        t=_NUM,
        slip=_INT,
        covariance=_array(_NUM),
        **{
            k: _NUM
            for k in (
                "x",
                "y",
                "theta",
                "err_x",
                "err_y",
                "err_theta",
                "err_position",
                "std_x",
                "std_y",
                "std_theta",
            )
        },
    ),
}

#: Topics written only for a run with an estimator (``SimulationResult.estimate``): the pose the
#: controller saw, its error against the truth, its covariance (row-major 3×3, when the
#: estimator keeps one; its square roots as ``std_*``) and the slip detector's flag
#: (``omnikin.simulation.metrics.SLIP_CODES``); the estimate is also a ``/tf`` frame
#: ``<base_frame>_estimate``.
ESTIMATE_TOPICS = {"/omnikin/estimate": "omnikin.Estimate"}
#: The topic a swerve robot's run adds: module names M1..Mn, spin [rad/s], angle [rad].
MODULE_TOPICS = {"/omnikin/modules": "omnikin.ModuleStates"}
SCHEMAS["omnikin.ModuleStates"] = _obj(
    "omnikin.ModuleStates",
    timestamp=_TIME,
    name=_array(_STR),
    speed=_array(_NUM),
    angle=_array(_NUM),
)


# ----------------------------------------------------------------------------------- messages
def yaw_quaternion(theta: float) -> dict:
    """The rotation by θ about +z as a Foxglove quaternion (x, y, z, w)."""
    return {"x": 0.0, "y": 0.0, "z": math.sin(theta / 2.0), "w": math.cos(theta / 2.0)}


def _time(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _vec(x: float, y: float, z: float = 0.0) -> dict:
    return {"x": float(x), "y": float(y), "z": float(z)}


def _pose(x: float, y: float, theta: float, z: float = 0.0) -> dict:
    return {"position": _vec(x, y, z), "orientation": yaw_quaternion(float(theta))}


def _color(r: float, g: float, b: float, a: float = 1.0) -> dict:
    return {"r": r, "g": g, "b": b, "a": a}


def _entity(ns: int, frame: str, ident: str, **primitives) -> dict:
    entity = {
        "timestamp": _time(ns),
        "frame_id": frame,
        "id": ident,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": True,
        "metadata": [],
    }
    for kind in (
        "arrows",
        "cubes",
        "spheres",
        "cylinders",
        "lines",
        "triangles",
        "texts",
        "models",
    ):
        entity[kind] = primitives.pop(kind, [])
    if primitives:  # pragma: no cover - a typo in this module
        raise TypeError(f"unknown primitive kinds {sorted(primitives)}")
    return entity


def _outline_and_heading(pos, length: float, z: float) -> tuple[dict, dict]:
    """The body's outline through the wheels (by angle about the centre) and its heading
    arrow, as Foxglove line and arrow primitives in base_link."""
    order = np.argsort(np.arctan2(pos[:, 1], pos[:, 0]))
    outline = {
        "type": 1,
        "pose": _pose(0, 0, 0),
        "thickness": 0.02 * length,
        "scale_invariant": False,
        "points": [_vec(pos[i, 0], pos[i, 1], z) for i in order],
        "color": _color(0.85, 0.45, 0.1),
        "colors": [],
        "indices": [],
    }
    heading = {
        "pose": _pose(0, 0, 0, z),
        "shaft_length": 0.6 * length,
        "shaft_diameter": 0.03 * length,
        "head_length": 0.15 * length,
        "head_diameter": 0.08 * length,
        "color": _color(0.85, 0.45, 0.1),
    }
    return outline, heading


def _robot_entities(robot: Robot, ns: int, base_frame: str) -> list[dict]:
    pos = robot.positions
    length = max(robot.characteristic_length, 1e-3)
    r = robot.radii
    z = float(np.mean(r))
    outline, heading = _outline_and_heading(pos, length, z)
    body = _entity(ns, base_frame, "body", lines=[outline], arrows=[heading])
    entities = [body]
    for i, w in enumerate(robot.wheels):
        width = 0.5 * w.radius
        wheel = {
            "pose": _pose(w.x, w.y, w.alpha, w.radius),
            "size": _vec(2 * w.radius, width, 2 * w.radius),
            "color": _color(0.15, 0.15, 0.15, 0.9),
        }
        drive = {
            "pose": _pose(w.x, w.y, w.alpha, 2.05 * w.radius),
            "shaft_length": 1.5 * w.radius,
            "shaft_diameter": 0.15 * w.radius,
            "head_length": 0.5 * w.radius,
            "head_diameter": 0.35 * w.radius,
            "color": _color(0.2, 0.5, 0.95),
        }
        # the rollers' free-sliding direction: the wheel frame's y axis turned by β
        s = w.alpha + math.pi / 2 + w.beta
        dx, dy = math.cos(s) * w.radius, math.sin(s) * w.radius
        roller = {
            "type": 2,
            "pose": _pose(0, 0, 0),
            "thickness": 0.1 * w.radius,
            "scale_invariant": False,
            "points": [
                _vec(w.x - dx, w.y - dy, 2.02 * w.radius),
                _vec(w.x + dx, w.y + dy, 2.02 * w.radius),
            ],
            "color": _color(0.95, 0.85, 0.2),
            "colors": [],
            "indices": [],
        }
        label = {
            "pose": _pose(w.x, w.y, 0.0, 2.6 * w.radius),
            "billboard": True,
            "font_size": 14.0,
            "scale_invariant": True,
            "color": _color(1, 1, 1),
            "text": f"W{i + 1} ({w.kind}, beta {math.degrees(w.beta):.0f} deg)",
        }
        entities.append(
            _entity(
                ns,
                base_frame,
                f"wheel_{i + 1}",
                cubes=[wheel],
                arrows=[drive],
                lines=[roller],
                texts=[label],
            )
        )
    return entities


def _swerve_entities(robot, angles, ns: int, base_frame: str) -> list[dict]:
    """A swerve robot in base_link: the outline through the modules, a heading arrow, and each
    module as a wheel box at its angle at t0 with its drive arrow and label."""
    pos = robot.positions
    length = max(robot.characteristic_length, 1e-3)
    z = float(np.mean(robot.radii))
    outline, heading = _outline_and_heading(pos, length, z)
    entities = [_entity(ns, base_frame, "body", lines=[outline], arrows=[heading])]
    for i, m in enumerate(robot.modules):
        a = float(angles[i])
        wheel = {
            "pose": _pose(m.x, m.y, a, m.radius),
            "size": _vec(2 * m.radius, 0.5 * m.radius, 2 * m.radius),
            "color": _color(0.15, 0.15, 0.15, 0.9),
        }
        drive = {
            "pose": _pose(m.x, m.y, a, 2.05 * m.radius),
            "shaft_length": 1.5 * m.radius,
            "shaft_diameter": 0.15 * m.radius,
            "head_length": 0.5 * m.radius,
            "head_diameter": 0.35 * m.radius,
            "color": _color(0.2, 0.5, 0.95),
        }
        label = {
            "pose": _pose(m.x, m.y, 0.0, 2.6 * m.radius),
            "billboard": True,
            "font_size": 14.0,
            "scale_invariant": True,
            "color": _color(1, 1, 1),
            "text": f"M{i + 1} (swerve)",
        }
        entities.append(
            _entity(ns, base_frame, f"module_{i + 1}", cubes=[wheel], arrows=[drive], texts=[label])
        )
    return entities


def _target_entity(robot: Robot | SwerveRobot, ns: int, target_frame: str) -> dict:
    length = max(robot.characteristic_length, 1e-3)
    arrow = {
        "pose": _pose(0, 0, 0, 0.01 * length),
        "shaft_length": 0.6 * length,
        "shaft_diameter": 0.03 * length,
        "head_length": 0.15 * length,
        "head_diameter": 0.08 * length,
        "color": _color(0.2, 0.8, 0.3, 0.9),
    }
    ring = {
        "pose": _pose(0, 0, 0),
        "size": _vec(0.4 * length, 0.4 * length, 0.002),
        "color": _color(0.2, 0.8, 0.3, 0.4),
    }
    return _entity(ns, target_frame, "target", arrows=[arrow], spheres=[ring])


def _estimate_message(result, est, pose, i: int | np.integer, stamp: dict, t: float) -> dict:
    d = est[i] - pose[i]
    d_theta = float(np.angle(np.exp(1j * d[2])))
    cov = getattr(result, "estimate_covariance", None)
    c = None if cov is None else np.asarray(cov[i], dtype=float)
    slip = getattr(result, "slip", None)
    msg = {
        "timestamp": stamp,
        "t": t,
        "x": float(est[i, 0]),
        "y": float(est[i, 1]),
        "theta": float(est[i, 2]),
        "err_x": float(d[0]),
        "err_y": float(d[1]),
        "err_theta": d_theta,
        "err_position": float(math.hypot(d[0], d[1])),
        "slip": 0 if slip is None else int(slip[i]),
    }
    if c is not None and np.all(np.isfinite(c)):
        msg["covariance"] = [float(v) for v in c.ravel()]
        msg.update(
            std_x=float(math.sqrt(max(c[0, 0], 0.0))),
            std_y=float(math.sqrt(max(c[1, 1], 0.0))),
            std_theta=float(math.sqrt(max(c[2, 2], 0.0))),
        )
    return msg


def require_mcap():
    """``(Writer, CompressionType)`` of the ``mcap`` package, or :class:`McapUnavailableError`
    (call it before a long run whose result is to be logged)."""
    try:
        from mcap.writer import CompressionType, Writer
    except ImportError as exc:
        raise McapUnavailableError(
            f"writing MCAP needs the mcap package, which cannot be imported ({exc}); install "
            f"it with: {install_hint('ros')}"
        ) from None
    return Writer, CompressionType


def _dumps(message: dict) -> bytes:
    return json.dumps(message, separators=(",", ":"), allow_nan=False).encode("utf-8")


def write_mcap(
    result,
    path,
    *,
    every: int = 1,
    start_time: float = 0.0,
    world_frame: str = "world",
    base_frame: str = "base_link",
    target_frame: str = "target",
    compression: str = "zstd",
):
    """Write a :class:`~omnikin.SimulationResult` as an MCAP file (atomically).

    Parameters
    ----------
    result : SimulationResult
        The run (``omnikin.simulate(...)`` or ``Scenario.run()``).
    path : str or os.PathLike
        The ``.mcap`` file to write (replaced atomically: a half-written file never appears).
    every : int
        Log every ``every``-th sample (the last sample is always logged).
    start_time : float
        Time [s since the Unix epoch] of t = 0; default 0 (log times are the simulation time).
    world_frame, base_frame, target_frame : str
        Frame names of the world, the robot body and the target.
    compression : {"zstd", "lz4", "none"}
        Chunk compression.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    McapUnavailableError
        The ``mcap`` package is missing (``pip install "omnikin[ros]"``).
    SimulationError
        Bad settings (``every`` < 1, non-finite ``start_time``, bad frame names).

    Examples
    --------
    >>> import omnikin, tempfile, pathlib
    >>> from omnikin import presets
    >>> run = omnikin.simulate(presets.three_omni(), omnikin.ExponentialController(0.8),
    ...                        omnikin.StaticTarget((1.0, 0.5, 0.3)), (0.0, 0.0, 0.0),
    ...                        duration=1.0, dt=0.01)
    >>> from mcap.reader import make_reader
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     out = write_mcap(run, pathlib.Path(folder) / "run.mcap", every=10)
    ...     with open(out, "rb") as fh:
    ...         summary = make_reader(fh).get_summary()
    >>> sorted((c.topic, summary.statistics.channel_message_counts[i])   # 100 samples, every 10th
    ...        for i, c in summary.channels.items())[:3]                   # and the last
    [('/omnikin/path', 1), ('/omnikin/scene', 1), ('/omnikin/state', 11)]
    """
    from ..kinematics.swerve import SwerveRobot

    robot = getattr(result, "robot", None)
    # a swerve run: modules drawn at their angles, /omnikin/modules
    swerve = isinstance(robot, SwerveRobot)
    for attr in ("t", "pose", "reference", "error", "wheel_speeds", "saturation"):
        if not hasattr(result, attr):
            raise SimulationError(
                f"result = {type(result).__name__}: must be a SimulationResult (no {attr!r})"
            )
    if not isinstance(robot, (Robot, SwerveRobot)):
        raise SimulationError("result.robot: must be an omnikin.Robot")
    angles = np.empty((0, 0))  # a swerve run's module angles (K, n); used only for one
    if isinstance(robot, SwerveRobot):
        angles = np.asarray(getattr(result, "module_angles", None), dtype=float)
        if angles.shape != (np.shape(result.t)[0], robot.n_modules):
            raise SimulationError(
                "result.module_angles: a swerve run's module angles (K, n) are needed"
            )
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise SimulationError(f"every = {show(every)}: must be an integer >= 1")
    if (
        isinstance(start_time, bool)
        or not isinstance(start_time, (int, float))
        or not math.isfinite(start_time)
        or not 0 <= start_time < 1e10
    ):
        raise SimulationError(
            f"start_time = {show(start_time)}: must be a finite time >= 0 [s since 1970]"
        )
    for name, frame in (
        ("world_frame", world_frame),
        ("base_frame", base_frame),
        ("target_frame", target_frame),
    ):
        if not (isinstance(frame, str) and frame and frame.isprintable() and len(frame) <= 100):
            raise SimulationError(f"{name} = {show(frame)}: must be a short printable frame name")
    if len({world_frame, base_frame, target_frame}) != 3:
        raise SimulationError("world_frame, base_frame and target_frame must differ")
    codecs = {"zstd": "ZSTD", "lz4": "LZ4", "none": "NONE"}
    if compression not in codecs:
        raise SimulationError(
            f"compression = {show(compression)}: must be one of {', '.join(codecs)}"
        )
    writer_class, compression_type = require_mcap()

    t = np.asarray(result.t, dtype=float)
    pose = np.asarray(result.pose, dtype=float)
    ref = np.asarray(result.reference, dtype=float)
    err = np.asarray(result.error, dtype=float)
    u = np.asarray(result.wheel_speeds, dtype=float)
    sat = np.asarray(result.saturation, dtype=float)
    k = t.size
    if k == 0:
        raise SimulationError("result has no samples to log")
    for name, values in (
        ("t", t),
        ("pose", pose),
        ("reference", ref),
        ("error", err),
        ("wheel_speeds", u),
        ("saturation", sat),
    ):
        if values.shape[:1] != (k,) or not np.all(np.isfinite(values)):
            raise SimulationError(
                f"result.{name}: must hold {k} finite samples (a log never holds NaN)"
            )
    idx = np.arange(0, k, every)
    if idx[-1] != k - 1:
        idx = np.append(idx, k - 1)
    start_ns = int(round(start_time * 1e9))
    stamps = [start_ns + int(round(float(t[i]) * 1e9)) for i in idx]
    names = [f"{'M' if swerve else 'W'}{i + 1}" for i in range(robot.n_wheels)]
    path_idx = (
        idx
        if idx.size <= MAX_PATH_POSES
        else np.unique(np.append(np.linspace(0, k - 1, MAX_PATH_POSES).round().astype(int), k - 1))
    )

    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        writer = writer_class(fh, compression=getattr(compression_type, codecs[compression]))
        writer.start(profile="", library="omnikin")
        channels = {}
        est = getattr(result, "estimate", None)
        est = None if est is None else np.asarray(est, dtype=float)
        topics = (
            dict(MCAP_TOPICS)
            | (ESTIMATE_TOPICS if est is not None else {})
            | (MODULE_TOPICS if swerve else {})
        )
        for topic, schema_name in topics.items():
            schema_id = writer.register_schema(
                name=schema_name,
                encoding="jsonschema",
                data=json.dumps(SCHEMAS[schema_name], allow_nan=False).encode("utf-8"),
            )
            channels[topic] = writer.register_channel(
                topic=topic, message_encoding="json", schema_id=schema_id
            )

        def add(topic: str, ns: int, message: dict) -> None:
            writer.add_message(
                channel_id=channels[topic], log_time=ns, publish_time=ns, data=_dumps(message)
            )

        t0 = stamps[0]
        add(
            "/omnikin/scene",
            t0,
            {
                "deletions": [],
                "entities": (
                    (
                        _swerve_entities(robot, angles[0], t0, base_frame)
                        if swerve
                        else _robot_entities(robot, t0, base_frame)
                    )
                    + [_target_entity(robot, t0, target_frame)]
                ),
            },
        )
        for topic, data in (("/omnikin/path", pose), ("/omnikin/target_path", ref)):
            add(
                topic,
                t0,
                {
                    "timestamp": _time(t0),
                    "frame_id": world_frame,
                    "poses": [_pose(*data[i]) for i in path_idx],
                },
            )
        for i, ns in zip(idx, stamps):
            stamp = _time(ns)
            add(
                "/tf",
                ns,
                {
                    "transforms": [
                        {
                            "timestamp": stamp,
                            "parent_frame_id": world_frame,
                            "child_frame_id": base_frame,
                            "translation": _vec(pose[i, 0], pose[i, 1]),
                            "rotation": yaw_quaternion(float(pose[i, 2])),
                        },
                        {
                            "timestamp": stamp,
                            "parent_frame_id": world_frame,
                            "child_frame_id": target_frame,
                            "translation": _vec(ref[i, 0], ref[i, 1]),
                            "rotation": yaw_quaternion(float(ref[i, 2])),
                        },
                    ]
                },
            )
            add(
                "/omnikin/state",
                ns,
                {
                    "timestamp": stamp,
                    "t": float(t[i]),
                    "x": float(pose[i, 0]),
                    "y": float(pose[i, 1]),
                    "theta": float(pose[i, 2]),
                    "x_ref": float(ref[i, 0]),
                    "y_ref": float(ref[i, 1]),
                    "theta_ref": float(ref[i, 2]),
                    "e_x": float(err[i, 0]),
                    "e_y": float(err[i, 1]),
                    "e_theta": float(err[i, 2]),
                    "saturation": float(sat[i]),
                },
            )
            add(
                "/omnikin/wheels",
                ns,
                {"timestamp": stamp, "name": names, "velocity": [float(v) for v in u[i]]},
            )
            if swerve:
                add(
                    "/omnikin/modules",
                    ns,
                    {
                        "timestamp": stamp,
                        "name": names,
                        "speed": [float(v) for v in u[i]],
                        "angle": [float(v) for v in angles[i]],
                    },
                )
            if est is not None:
                add(
                    "/omnikin/estimate",
                    ns,
                    _estimate_message(result, est, pose, i, stamp, float(t[i])),
                )
                add(
                    "/tf",
                    ns,
                    {
                        "transforms": [
                            {
                                "timestamp": stamp,
                                "parent_frame_id": world_frame,
                                "child_frame_id": f"{base_frame}_estimate",
                                "translation": _vec(est[i, 0], est[i, 1]),
                                "rotation": yaw_quaternion(float(est[i, 2])),
                            }
                        ]
                    },
                )
        writer.add_metadata(
            "omnikin",
            {
                "robot": robot_to_yaml(robot),
                "controller": type(getattr(result, "controller", None)).__name__,
                "dt": repr(float(getattr(result, "dt", float("nan")))),
                "integrator": str(getattr(result, "integrator", "")),
                "samples_logged": str(len(idx)),
                "samples_in_run": str(k),
                "units": "m, rad, s; wheel spin rad/s; REP-103 frames (x forward, y left, z up)",
            },
        )
        writer.finish()
    return Path(path)
