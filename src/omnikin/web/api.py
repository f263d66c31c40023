"""What the designer page asks for, computed with the library: plain JSON-ready data in and out.

Nothing here knows about HTTP (see :mod:`omnikin.web.app` for the server), and nothing here has
a second implementation of the kinematics: every number comes from :class:`~omnikin.Robot`,
:func:`omnikin.simulate` and :func:`omnikin.feasible_region`.

Everything the page sends is checked exactly like a robot or scenario file: a robot goes
through :func:`omnikin.robot_from_mapping`, a drive through
:func:`omnikin.formats.scenario.scenario_from_mapping`, an uploaded file through the strict YAML reader
with its size cap.  The page can never name a file: a scenario's ``robot:`` must be an inline
mapping, and a recorded path is sent as its contents (``target: {type: recorded,
content_base64: ...}``), never as ``file:``.  The cost of a drive — steps × wheels and the
controller's own work per step (:func:`omnikin.control.work.step_work`: MPC iterations × horizon
× wheels, the decoupled law's window) — is bounded before it starts, and a drive that still runs
longer than :data:`DRIVE_SECONDS` is stopped.  Errors are
:class:`~omnikin.OmnikinError` s whose one-line messages name the field; :func:`error_report`
turns one into ``{"message", "field", "wheels"}`` for the page to show beside that field.

>>> report = analyse({"robot": {"preset": "three_omni"}, "theta_deg": 0,
...                   "twist": {"vx": 0.0, "vy": 0.0, "omega": 1.0}})
>>> report["rank"], [round(u, 12) for u in report["wheel_speeds"]["u"]]
(3, [10.0, 10.0, 10.0])
"""

from __future__ import annotations

import base64
import binascii
import dataclasses
import math
import re
import time
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import yaml

from ..formats.robot_file import MAX_WHEELS, robot_from_mapping
from ..control.limits import saturation_scale
from ..errors import ConfigError, GeometryError, OmnikinError, SimulationError
from ..files import MAX_FILE_BYTES, json_safe, parse_yaml
from ..kinematics.feasibility import SPEED_LIMIT_RANGE, feasible_region
from ..kinematics.robot import RANK_TOLERANCE, Robot, describe_lost_motion
from ..kinematics.swerve import SwerveRobot
from ..simulation.swerve_result import SwerveSimulationResult
from ..kinematics.wheel import Wheel
from ..kinematics.presets import PRESETS
from ..formats.schema import Field

__all__ = [
    "SOURCE",
    "MAX_WHEELS",
    "MAX_BODY_BYTES",
    "MAX_DRIVE_STEPS",
    "MAX_DRIVE_WHEEL_STEPS",
    "MAX_FRAMES",
    "MAX_DRIVE_WORK",
    "MAX_STEP_WORK",
    "MAX_PAGE_WAYPOINTS",
    "DRIVE_SECONDS",
    "MAX_UPLOAD_BYTES",
    "MAX_WHEEL_SPEED_LIMIT",
    "analyse",
    "drive",
    "robot_yaml",
    "scenario_yaml",
    "read_upload",
    "upload",
    "presets",
    "robot_table",
    "error_report",
    "field_of",
    "strict_json",
]

#: The name page-sent data carries in error messages (where a file's name would be).
SOURCE = "page"
#: The largest file the page may upload (a robot file or a recorded path), as decoded: the
#: robot-file limit of the strict reader [bytes].
MAX_UPLOAD_BYTES = MAX_FILE_BYTES
#: The largest request accepted [bytes]: an upload's base64 text (4/3 of the file) and its JSON.
MAX_BODY_BYTES = 4 * ((MAX_UPLOAD_BYTES + 2) // 3) + 4096
#: A drive may have at most this many steps (duration / dt) ...
MAX_DRIVE_STEPS = 20_000
#: ... and at most this many wheel-steps (steps × wheels): about a second of work.
MAX_DRIVE_WHEEL_STEPS = 400_000
#: ... and at most this much controller work (steps × :func:`omnikin.control.work.step_work`
#: units, 50-100 ns each measured: a few seconds at worst, e.g. the MPC's default horizon 20 and
#: max_iter 500 on 4 wheels for 300 steps, every step at its iteration limit).
MAX_DRIVE_WORK = 200_000_000
#: ... and at most this much in one step (one OSQP solve holds the interpreter for its length:
#: well under a second, so that Ctrl-C and other requests are served).
MAX_STEP_WORK = 10_000_000
#: The most waypoints a drive on the page may list (timing them is ~0.4 ms a point, before the
#: run's clock starts; scenario files allow 10 000).
MAX_PAGE_WAYPOINTS = 2_000
#: A drive still running after this many seconds (wall clock) is stopped and refused.
DRIVE_SECONDS = 20.0
#: A drive's path is sent back with at most this many frames (the animation's).
MAX_FRAMES = 600
#: The largest wheel-speed limit the page may ask for [rad/s].
MAX_WHEEL_SPEED_LIMIT = 1e6
#: Directions sampled for the top-speed-per-direction curve.
DIRECTIONS = 72

_FIELD = re.compile(r"^((?:[A-Za-z_]\w*|\[\d+\])(?:\.[A-Za-z_]\w*|\[\d+\])*)(?: = |: )")
_WHEEL_REF = re.compile(r"\bW(\d+)\b")
_RECORDED_KEYS = ("type", "content_base64")
_SCENARIO_KEYS = (
    "name",
    "robot",
    "controller",
    "target",
    "initial_pose",
    "duration",
    "dt",
    "integrator",
    "wheel_speed_limit",
    "motor_time_constant",
)


# ------------------------------------------------------------------------------------ errors
def field_of(message: str, source: str = SOURCE) -> str | None:
    """The field path an error message names (``wheels[2].radius``), or None.

    >>> field_of("page: wheels[2].radius = -0.05: must be > 0")
    'wheels[2].radius'
    >>> field_of("page: wheels W1 and W2 are both at (0, 0) m") is None
    True
    """
    prefix = f"{source}: "
    if not message.startswith(prefix):
        return None
    m = _FIELD.match(message[len(prefix) :])
    return None if m is None else m.group(1)


def error_report(exc: OmnikinError) -> dict:
    """``{"message", "field", "wheels", "kind"}`` for the page: the field to mark (or None) and the
    wheel rows (0-based) the message names.

    >>> error_report(ConfigError("page: wheels[1].x = 'a': must be a number"))["field"]
    'wheels[1].x'
    """
    message = str(exc)
    field = field_of(message)
    wheels = sorted({int(n) - 1 for n in _WHEEL_REF.findall(message) if 0 < int(n) <= MAX_WHEELS})
    if field is not None:
        m = re.match(r"^(?:robot\.)?wheels\[(\d+)\]", field)
        if m:
            wheels = sorted(set(wheels) | {int(m.group(1))})
    return {"message": message, "field": field, "wheels": wheels, "kind": type(exc).__name__}


def strict_json(value):
    """``value`` with every non-finite float replaced by None (JSON has no NaN or infinity).

    >>> strict_json({"a": [1.0, float("inf"), (float("nan"), 2)], "b": "x"})
    {'a': [1.0, None, [None, 2]], 'b': 'x'}
    """
    return json_safe(value)


# ------------------------------------------------------------------------------------ robots
def _nice(v: float) -> float:
    """``v`` rounded to 12 significant digits (149.99999999999997 → 150.0) for the page."""
    return float(f"{round(v, 12):.12g}") + 0.0  # + 0.0: no -0.0


def robot_table(robot: Robot) -> dict:
    """A robot as the mapping of a robot file (degrees for the angles), for the wheel table.

    >>> robot_table(PRESETS["four_mecanum"]())["wheels"][0]
    {'x': 0.25, 'y': 0.1, 'alpha_deg': 0.0, 'beta_deg': -45.0, 'radius': 0.05}
    """
    return _table(robot.wheels, robot.name)


def _table(wheels, name: str | None = None) -> dict:
    out = {
        "wheels": [
            {
                "x": _nice(w.x),
                "y": _nice(w.y),
                "alpha_deg": _nice(w.alpha_deg),
                "beta_deg": _nice(w.beta_deg),
                "radius": _nice(w.radius),
            }
            for w in wheels
        ]
    }
    return out if name is None else {"name": name, **out}


def _robot(data) -> Robot:
    """A robot from page data, exactly as from a robot file (errors name ``page: wheels[i]...``)."""
    return robot_from_mapping(data, SOURCE)


def _raw_wheels(data) -> list[Wheel] | None:
    """The wheels of a robot mapping whose every field was valid (the robot itself was refused,
    e.g. rank < 3), to draw it and show its rank; None if any wheel is not a valid wheel."""
    try:
        wheels = []
        for w in data["wheels"]:
            a = math.radians(w["alpha_deg"]) if "alpha_deg" in w else w["alpha_rad"]
            b = math.radians(w["beta_deg"]) if "beta_deg" in w else w["beta_rad"]
            wheels.append(
                Wheel(float(w["x"]), float(w["y"]), float(a), float(b), float(w["radius"]))
            )
        return wheels
    except (KeyError, TypeError, ValueError, OmnikinError):
        return None


def _drawing(wheels) -> dict:
    """Top view in body coordinates [m]: each wheel's outline (a 2r × 0.7r rectangle along α),
    its roller lines (along the free-sliding direction α + 90° + β) and drive arrow."""
    out = []
    for w in wheels:
        c = np.array([w.x, w.y])
        d = np.array([math.cos(w.alpha), math.sin(w.alpha)])  # drive direction
        n = np.array([-d[1], d[0]])
        half_l, half_w = w.radius, 0.35 * w.radius
        corners = [
            c + sx * half_l * d + sy * half_w * n for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
        ]
        slide = w.alpha + math.pi / 2 + w.beta
        s = np.array([math.cos(slide), math.sin(slide)])
        rollers = []
        for k in (-0.6, -0.2, 0.2, 0.6):
            m = c + k * half_l * d
            # a roller line inside the outline: its length along the slide direction, clipped so
            # that its component across the wheel stays within the wheel's width
            across = abs(float(s @ n)) or 1e-12
            half = min(0.9 * half_w / across, 0.45 * half_l)
            rollers.append([(m - half * s).tolist(), (m + half * s).tolist()])
        out.append(
            {
                "outline": [p.tolist() for p in corners],
                "rollers": rollers,
                "arrow": [c.tolist(), (c + 1.6 * half_l * d).tolist()],
                "center": c.tolist(),
                "kind": w.kind,
            }
        )
    pts = np.array([p for item in out for p in item["outline"]] + [[0.0, 0.0]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return {"wheels": out, "bounds": [lo.tolist(), hi.tolist()]}


def _swerve_drawing(robot) -> dict:
    """A swerve robot's top view for a drive: no fixed wheels; the body outline (the modules'
    hull grown by a wheel radius) and each module's centre and radius (the page draws its wheel
    at the run's module angle of the frame)."""
    from ..figures.robot import robot_outline

    pos, radii = robot.positions, robot.radii
    outline = robot_outline(robot)
    reach = np.concatenate([pos - radii[:, None], pos + radii[:, None], outline, [[0.0, 0.0]]])
    return {
        "wheels": [],
        "outline": outline.tolist(),
        "modules": [{"center": p.tolist(), "radius": float(r)} for p, r in zip(pos, radii)],
        "bounds": [reach.min(axis=0).tolist(), reach.max(axis=0).tolist()],
    }


def _rank_of(wheels) -> dict:
    """Rank, singular values and lost motions of the stacked wheel rows of Eq.25 (θ = 0)."""
    gb = np.stack([w.body_row() for w in wheels])
    u, sv, vt = np.linalg.svd(gb, full_matrices=False)
    lost = sv < RANK_TOLERANCE * sv[0]
    return {
        "rank": int((~lost).sum()),
        "singular_values": sv.tolist(),
        "condition_number": None if lost.any() else float(sv[0] / sv[-1]),
        "lost_motions": [describe_lost_motion(v) for v in vt[lost]],
    }


# ------------------------------------------------------------------------------- page numbers
def _number(f: Field, data: Mapping, key: str, default: float, **kw) -> float:
    return default if data.get(key) is None else (f / key).number(data[key], **kw)


def _feasible(robot: Robot, limit: float, omega: float) -> dict:
    """The feasible-speed region under ``limit`` (:func:`omnikin.feasible_region`): the exact
    translation polygon at yaw rate ``omega``, the top speed per direction (ω = 0), the top spin,
    the fastest and slowest directions of travel."""
    region = feasible_region(robot, limit)
    angles = np.linspace(0.0, 2 * math.pi, DIRECTIONS, endpoint=False)
    fast, slow = region.fastest_direction(), region.slowest_direction()
    return {
        "omega": omega,
        "polygon": region.translation_polygon(omega=omega).tolist(),
        "polygon_at_rest": region.translation_polygon(0.0).tolist(),
        "directions_deg": np.degrees(angles).tolist(),
        "top_speed": np.asarray(region.top_speed(angles)).tolist(),
        "top_spin": region.max_rotation_rate,
        "fastest": {"speed": fast.speed, "angle_deg": fast.angle_deg},
        "slowest": {"speed": slow.speed, "angle_deg": slow.angle_deg},
        "n_vertices": int(region.vertices.shape[0]),
    }


def analyse(data) -> dict:
    """Everything the page's panels show for one design, in one call.

    ``data``: ``{"robot": <robot-file mapping>, "theta_deg": θ, "twist": {"vx", "vy", "omega"}
    (body frame, m/s and rad/s), "wheel_speed_limit": u_max}`` (all but ``robot`` optional).

    Returns the wheel table, a top-view drawing, rank, condition number, singular values,
    warnings, G(θ), the wheel speeds u = G_b·twist with the limit's scale factor, the top speed
    of the twist's direction and the feasible-speed region.  A robot refused as not
    omnidirectional (or with two wheels in one place) raises :class:`~omnikin.GeometryError`
    with ``.report`` holding the drawing and the rank (the page still draws it).
    """
    f = Field(SOURCE)
    m = f.mapping(data, required=("robot",), optional=("theta_deg", "twist", "wheel_speed_limit"))
    theta_deg = _number(f, m, "theta_deg", 0.0, limit=1e6)
    tw = {} if m.get("twist") is None else m["twist"]
    ft = f / "twist"
    ft.mapping(tw, optional=("vx", "vy", "omega"))
    twist = np.array([_number(ft, tw, k, 0.0, limit=1e3) for k in ("vx", "vy", "omega")])
    limit = _number(f, m, "wheel_speed_limit", 60.0, positive=True, limit=MAX_WHEEL_SPEED_LIMIT)
    lo, hi = SPEED_LIMIT_RANGE  # the feasible region's own range (qhull stays sane)
    if not lo <= limit <= hi:
        raise (f / "wheel_speed_limit").error(limit, f"must be between {lo:g} and {hi:g} rad/s")
    raw = m["robot"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            robot = _robot(raw)
        except GeometryError as exc:
            wheels = _raw_wheels(raw) if field_of(str(exc)) is None else None
            if wheels is not None and len(wheels) >= 3:
                report = {"drawing": _drawing(wheels), **_rank_of(wheels)}
                err = GeometryError(str(exc))
                err.report = report
                raise err from None
            raise
    out = {
        "robot": robot_table(robot),
        "n_wheels": robot.n_wheels,
        "drawing": _drawing(robot.wheels),
        "rank": robot.rank,
        "condition_number": robot.condition_number,
        "singular_values": robot.singular_values.tolist(),
        "controllable": robot.rank == 3,  # Eq.30 with A = 0: rank [B, AB, A²B] = rank G†
        "warnings": [" ".join(str(w.message).split()) for w in caught],
        "characteristic_length": robot.characteristic_length,
        "theta_deg": theta_deg,
        "G": robot.inverse_jacobian(math.radians(theta_deg)).tolist(),
    }
    u = robot.body_wheel_speeds(twist)
    scale = saturation_scale(u, limit) if np.any(u) else 1.0
    peak = float(np.max(np.abs(u)))
    region = _feasible(robot, limit, float(twist[2]))
    # the factor by which this twist may grow before a wheel reaches the limit (≥ 1: feasible)
    twist_scale = float(robot.max_speed(twist, limit)) if np.any(twist) else None
    out["wheel_speeds"] = {
        "twist": twist.tolist(),
        "u": u.tolist(),
        "limit": limit,
        "peak": peak,
        "scale": float(scale),
        "within_limit": peak <= limit,
        "twist_scale_to_limit": twist_scale,
    }
    out["feasible"] = region
    return out


# --------------------------------------------------------------------------------- scenarios
def _check_drive_cost(m: Mapping, f: Field) -> None:
    """Refuse a drive whose steps, wheel-steps or controller work exceed the caps, before
    anything but the controller's settings (a frozen dataclass) is built."""
    from ..control.work import step_work
    from ..formats.scenario import controller_from_mapping

    duration = (f / "duration").number(m["duration"], positive=True, limit=1e6)
    dt = (f / "dt").number(m["dt"], positive=True, limit=1e3)
    steps = duration / dt
    raw = m["robot"]
    if not isinstance(raw, Mapping):
        raise (f / "robot").fail("must be an inline robot mapping (the page cannot name files)")
    wheels = raw.get("wheels")
    preset = raw.get("preset")
    if isinstance(wheels, list):  # a swerve module's command has two components
        n = sum(2 if isinstance(w, Mapping) and w.get("type") == "swerve" else 1 for w in wheels)
    elif isinstance(preset, str) and preset in PRESETS:
        n = PRESETS[preset]().n_wheels
    else:
        n = 6  # presets have at most 6 wheels
    if steps > MAX_DRIVE_STEPS:
        raise (f / "dt").fail(
            f"duration/dt = {steps:.6g} steps; a drive on the page may have at "
            f"most {MAX_DRIVE_STEPS} (raise dt or shorten the duration)"
        )
    if steps * n > MAX_DRIVE_WHEEL_STEPS:
        raise (f / "dt").fail(
            f"{steps:.6g} steps × {n} wheels = {steps * n:.6g} wheel-steps; a "
            f"drive on the page may have at most {MAX_DRIVE_WHEEL_STEPS}"
        )
    fc = f / "controller"
    controller = controller_from_mapping(m["controller"], fc)
    per_step = step_work(controller, n, dt)
    if per_step is None:  # only registered laws get here; refuse the unknown
        raise fc.fail("the work of this controller cannot be bounded before the run")
    kind = m["controller"]["type"]
    settings = {"mpc": ("horizon", "max_iter"), "decoupled": ("heading_window",)}.get(kind, ())
    shown = "".join(f"controller.{k} = {getattr(controller, k):g}, " for k in settings)
    advice = " or ".join(f"controller.{k}" for k in settings)
    work = math.ceil(steps) * per_step
    if per_step > MAX_STEP_WORK:
        raise fc.fail(
            f"one step is {per_step:.3g} work units ({shown}{n} wheels); a step on the "
            f"page may do at most {MAX_STEP_WORK:.3g}: lower {advice or 'the work'}"
        )
    if work > MAX_DRIVE_WORK:
        raise fc.fail(
            f"{math.ceil(steps)} steps (duration/dt) × {per_step:.3g} work units per "
            f"step ({shown}{n} wheels) = {work:.3g} units; a drive on the page may do "
            f"at most {MAX_DRIVE_WORK:.3g}: {'lower ' + advice + ', ' if advice else ''}raise "
            f"dt or shorten the duration"
        )


def _recorded_target(raw: Mapping, f: Field):
    """A recorded path sent by the page as its contents (never a file name)."""
    from ..planning.recorded import RecordedTarget, parse_recorded_csv

    if "file" in raw:
        raise (f / "file").fail(
            "the page cannot name files: upload the recorded path's contents instead "
            "(target: {type: recorded, content_base64: <the t,x,y,theta CSV, base64>})"
        )
    m = f.mapping(raw, required=_RECORDED_KEYS)
    data = _decode_base64(m["content_base64"], f / "content_base64")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise (f / "content_base64").fail(
            f"not UTF-8 text (invalid byte at offset {exc.start})"
        ) from None
    t, pose = parse_recorded_csv(text, f"{f.source}: {f.path}")
    return RecordedTarget(t, pose, source=f"{f.source} upload")


def _scenario(data):
    """A :class:`~omnikin.Scenario` from page data: the scenario-file schema with an inline robot
    and any recorded path as its contents, its cost bounded first."""
    from ..formats.scenario import scenario_from_mapping

    f = Field(SOURCE)
    m = f.mapping(
        data,
        required=("robot", "controller", "target", "initial_pose", "duration", "dt"),
        optional=_SCENARIO_KEYS,
    )
    _check_drive_cost(m, f)
    target = m["target"]
    if (
        isinstance(target, Mapping)
        and target.get("type") == "waypoints"
        and isinstance(target.get("points"), list)
        and len(target["points"]) > MAX_PAGE_WAYPOINTS
    ):
        raise (f / "target" / "points").fail(
            f"has {len(target['points'])} entries; a drive on "
            f"the page may have at most {MAX_PAGE_WAYPOINTS}"
        )
    recorded = None
    if isinstance(target, Mapping) and target.get("type") == "recorded":
        recorded = _recorded_target(target, f / "target")
        m = {**m, "target": {"type": "static", "x": 0, "y": 0}}  # replaced below
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the analysis panel shows conditioning warnings
        scenario = scenario_from_mapping(m, SOURCE, base_dir=None, swerve=True)
    if recorded is not None:  # a cubic spline of finite samples: finite everywhere
        scenario = dataclasses.replace(scenario, target=recorded)
    return scenario


def _frames(k: int) -> np.ndarray:
    return np.unique(np.linspace(0, k - 1, min(k, MAX_FRAMES)).round().astype(int))


def drive(data, time_limit: float | None = None, cancel=None) -> dict:
    """Run a scenario sent by the page with :func:`omnikin.simulate`.

    ``data`` is a scenario-file mapping whose ``robot`` is an inline robot mapping.  Returns the
    path (at most :data:`MAX_FRAMES` frames: t, pose, reference, peak |u| per frame) and the
    metrics.  ``time_limit`` [s]: a drive still running after it (wall clock, counted from the
    call) is stopped at its next progress report (every 1 % of the steps) with a
    :class:`~omnikin.SimulationError`; so is a drive for which ``cancel()`` (a callable, e.g.
    ``threading.Event.is_set``) turns true — the server stopping.

    >>> r = drive({"robot": {"preset": "three_omni"}, "controller": {"type": "exponential",
    ...            "gain": 0.8}, "target": {"type": "static", "x": 1, "y": 0},
    ...            "initial_pose": {"x": 0, "y": 0}, "duration": 12, "dt": 0.01})
    >>> r["steps"], round(r["metrics"]["settling_time"], 2)
    (1200, 4.88)
    """
    started = time.monotonic()
    scenario = _scenario(data)
    progress: Callable[[int, int], None] | None = None
    if time_limit is not None or cancel is not None:

        def check(k: int, k_steps: int) -> None:
            if cancel is not None and cancel():
                raise SimulationError(
                    f"{SOURCE}: the drive was stopped at step {k}: the server is stopping"
                )
            if time_limit is not None and time.monotonic() - started > time_limit:
                raise SimulationError(
                    f"{SOURCE}: the drive was stopped at step {k} of {k_steps}: it ran longer "
                    f"than {time_limit:g} s (raise dt, shorten the duration or lighten the "
                    f"controller)"
                )

        progress = check
        progress(0, 0)
    result = scenario.run(progress=progress)
    assert result.saturation is not None  # a run's result (only a CSV read back lacks it)
    idx = _frames(result.t.size)
    metrics = result.metrics()
    peak = np.max(np.abs(result.wheel_speeds), axis=1)

    def finite(v):
        v = float(v)
        return v if math.isfinite(v) else None

    swerve = isinstance(scenario.robot, SwerveRobot)
    extra = {}
    if isinstance(result, SwerveSimulationResult):  # each module's angle at the frames
        extra["module_angles"] = np.asarray(result.module_angles)[idx].tolist()
    return {
        **extra,
        "steps": int(result.t.size),
        "n_wheels": scenario.robot.n_wheels,
        "t": result.t[idx].tolist(),
        "pose": result.pose[idx].tolist(),
        "reference": result.reference[idx].tolist(),
        "peak_u": peak[idx].tolist(),
        "saturation": result.saturation[idx].tolist(),
        "wheel_speed_limit": scenario.wheel_speed_limit,
        "drawing": (_swerve_drawing(scenario.robot) if swerve else _drawing(scenario.robot.wheels)),
        "metrics": {
            "settling_time": finite(metrics.settling_time),
            "overshoot": finite(metrics.overshoot),
            "iae": finite(metrics.iae),
            "peak_wheel_speed": finite(metrics.peak_wheel_speed),
            "final_error": [finite(e) for e in metrics.final_error],
        },
    }


# ----------------------------------------------------------------------------- files in/out
_HEADER_ROBOT = (
    "# omnikin robot file, written by the designer page (omnikin serve)\n"
    "# lengths in metres, angles in degrees (README, Robot files)\n"
)
_HEADER_SCENARIO = (
    "# omnikin scenario file, written by the designer page (omnikin serve)\n"
    "# run it with: omnikin simulate THIS_FILE --out out\n"
)


def _dump(mapping) -> str:
    return yaml.safe_dump(
        mapping, sort_keys=False, default_flow_style=None, allow_unicode=True, width=100
    )


def robot_yaml(data) -> str:
    """The robot file of a design (validated first), as YAML text the strict reader reads back.

    >>> text = robot_yaml({"preset": "three_omni"})
    >>> back = robot_from_mapping(parse_yaml(text))
    >>> bool(np.allclose(back.body_jacobian, PRESETS["three_omni"]().body_jacobian, atol=1e-12))
    True
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = _robot(data)
    return _HEADER_ROBOT + _dump(robot_table(robot))


def scenario_yaml(data) -> str:
    """A scenario file of a drive (validated and cost-checked first), robot inline.  A recorded
    path uploaded to the page is named ``recorded.csv`` (scenario files name their CSV file):
    the header says to save the path beside the scenario under that name."""
    scenario = _scenario(data)
    m = dict(data)
    if isinstance(scenario.robot, SwerveRobot):
        from .swerve_api import swerve_table

        m["robot"] = swerve_table(scenario.robot)
    else:
        m["robot"] = robot_table(scenario.robot)
    header = _HEADER_SCENARIO
    if isinstance(m.get("target"), Mapping) and m["target"].get("type") == "recorded":
        m["target"] = {"type": "recorded", "file": "recorded.csv"}
        header += (
            "# the recorded path uploaded to the page: save it as recorded.csv beside this file\n"
        )
    return header + _dump(m)


def _decode_base64(value, f: Field) -> bytes:
    text = f.string(value, max_len=MAX_BODY_BYTES)
    if len(text) > 4 * ((MAX_UPLOAD_BYTES + 2) // 3):
        raise f.fail(
            f"the file is about {len(text) * 3 // 4} bytes; the limit is {MAX_UPLOAD_BYTES} bytes"
        )
    try:
        return base64.b64decode(text, validate=True)
    except (binascii.Error, ValueError):
        raise f.fail("must be the file's contents in base64") from None


def upload(data) -> dict:
    """A robot file uploaded by the page, ``{"content_base64": <its bytes in base64>}`` → its
    wheel table (:func:`read_upload`).  The page sends the file's contents, never its name.

    >>> file = base64.b64encode(b"preset: three_omni").decode()
    >>> len(upload({"content_base64": file})["robot"]["wheels"])
    3
    """
    f = Field("upload")
    m = f.mapping(data, required=("content_base64",))
    return read_upload(_decode_base64(m["content_base64"], f / "content_base64"))


def _swerve_file(data) -> bool:
    """Whether ``data`` is a robot mapping whose every wheel is a swerve module."""
    wheels = data.get("wheels") if isinstance(data, Mapping) else None
    return (
        isinstance(wheels, list)
        and bool(wheels)
        and all(isinstance(w, Mapping) and w.get("type") == "swerve" for w in wheels)
    )


def read_upload(raw: bytes, size: int | None = None) -> dict:
    """A robot file uploaded by the page → its wheel table (the strict reader's rules), or, for
    a robot of swerve modules, ``{"swerve_robot": ...}`` for the swerve panel.

    ``raw`` is the file's first bytes (at most :data:`MAX_UPLOAD_BYTES` + 1 are needed) and
    ``size`` its full size if known.  A robot file that parses but describes a robot the library
    refuses (rank < 3) is returned with ``"error"`` so that the page can show and fix it.
    """
    total = len(raw) if size is None else size
    if total > MAX_UPLOAD_BYTES or len(raw) > MAX_UPLOAD_BYTES:
        raise ConfigError(f"upload: file is {total} bytes; the limit is {MAX_UPLOAD_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"upload: not UTF-8 text (invalid byte at offset {exc.start})") from None
    data = parse_yaml(text, "upload")
    if _swerve_file(data):  # the swerve panel's robot
        from .swerve_api import swerve_robot, swerve_table

        return {"swerve_robot": swerve_table(swerve_robot(data, Field("upload"), "upload"))}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return {"robot": robot_table(robot_from_mapping(data, "upload"))}
        except GeometryError as exc:
            # every field was valid (the robot itself was refused): load the table to fix it
            wheels = _raw_wheels(data) if field_of(str(exc), "upload") is None else None
            if wheels is None:
                raise
            name = data.get("name") if isinstance(data.get("name"), str) else None
            return {"robot": _table(wheels, name), "error": str(exc)}


def presets(examples_dir: Path | None = None) -> list[dict]:
    """The robots the page offers: the paper's presets and the robot files of ``examples_dir``
    (read with the strict reader; a file that fails is left out)."""
    from ..formats.robot_file import load_robot

    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, factory in PRESETS.items():
            out.append(
                {"id": f"preset:{name}", "label": f"paper: {name}", "robot": robot_table(factory())}
            )
        if examples_dir is not None and Path(examples_dir).is_dir():
            for path in sorted(Path(examples_dir).glob("*.yaml")):
                try:
                    robot = load_robot(path)
                except OmnikinError:
                    continue
                out.append(
                    {
                        "id": f"example:{path.stem}",
                        "label": f"example: {path.name}",
                        "robot": robot_table(robot),
                    }
                )
    return out
