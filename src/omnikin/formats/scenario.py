"""Scenario files (YAML): a robot, a controller, a target, an initial pose and the run settings.

Schema (README, "Scenario files")::

    name: three-omni, static target, model-based law      # optional
    robot: ../robots/three_omni.yaml    # a robot file (relative to this file) or an inline robot
                                        # mapping (wheels: [...] or preset: ...)
    controller: {type: exponential, gain: 0.8}            # or {type: pi, kp: 0.8, ki: 0.4}
                                        # optional: wrap_heading (true), anti_windup (pi, true)
    target: {type: static, x: 7.5, y: 8.0, theta_deg: 170}
        # or {type: trajectory, x: "2*cos(2*pi*t)", y: "2*sin(2*pi*t)"}  (optional theta: "...")
        # or {type: paper, name: three_omni}
        # or {type: waypoints, points: [{x, y, theta_deg}, ...]}  (timed by the wheel limits)
        # or {type: recorded, file: path.csv}                     (columns t,x,y,theta)
    initial_pose: {x: 0.2, y: 0.2, theta_deg: -90}
    duration: 12            # s
    dt: 0.01                # s
    integrator: exact       # exact | euler             (optional, default exact)
    wheel_speed_limit: 60   # rad/s                     (optional)
    wheel_acceleration_limit: 3000   # rad/s²           (optional)
    motor_time_constant: 0.05   # s                     (optional)

    # sensing (optional; docs/estimation.md): the controller then sees the estimate
    sensors:
      encoders: {counts_per_revolution: 2048, noise: 0.0}     # rad per sample (random walk)
      gyro: {noise_density: 1.0e-3, bias: 0.0, bias_drift: 0.0}
      pose: {rate: 10, noise: {x: 0.01, y: 0.01, theta: 0.005}, latency: 0.05}
    estimator: {type: ekf}          # odometry | gyro_odometry | ekf (+ the filter's settings)
    slip_detector: {threshold: 0.15, hold_time: 0.05, window: 0.1}
    slip:                           # plant imperfections
      traction_limit: 200           # rad/s² (one number or one per wheel)
      events: [{wheel: 2, start: 3.0, duration: 0.5, fraction: 0.2}]
    latency: 1                      # command latency, whole control steps
    seed: 0                         # of the sensor noise
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, overload

from .robot_file import load_robot, robot_from_mapping
from ..control.registry import CONTROLLERS as _CONTROLLER_REGISTRY
from ..errors import ConfigError, ExpressionError, OmnikinError, OmnikinWarning, SimulationError
from ..targets.expressions import MAX_LITERAL, check_target_between_samples, parse_expression
from ..files import read_yaml
from ..kinematics.robot import Robot
from .schema import Field
from ..simulation.plant import INTEGRATORS, PlantImperfections
from ..simulation.settings import RunSettings, run_settings
from ..targets.registry import PLANNED, TARGETS, target_names
from ..targets import (
    PAPER_MOVING_TARGETS,
    PrintedPaperTarget,
    StaticTarget,
    TrajectoryTarget,
    paper_moving_target,
    wheel_demand,
)

if TYPE_CHECKING:
    from ..control.controller import Controller
    from ..kinematics.swerve import SwerveRobot
    from ..sensing.sensors import Sensors
    from ..sensing.slip import SlipDetector
    from ..targets.base import Target
    from ..motors.drivetrain import Drivetrain
    from .scenario_drivetrain import DrivetrainLimits

__all__ = [
    "Scenario",
    "load_scenario",
    "scenario_from_mapping",
    "controller_from_mapping",
    "target_from_mapping",
    "sensing_from_mapping",
    "robot_from_field",
    "settings_from_mapping",
    "CONTROLLERS",
]

_KEYS = (
    "name",
    "robot",
    "controller",
    "target",
    "initial_pose",
    "duration",
    "dt",
    "integrator",
    "wheel_speed_limit",
    "wheel_acceleration_limit",
    "motor_time_constant",
)
_SENSING_KEYS = ("sensors", "estimator", "slip_detector", "slip", "latency", "seed")
_SWERVE_KEYS = ("steering_rate_limit",)  # formats/swerve_scenario.py (issue 22)


class _FromSettings:
    """The default of :class:`Scenario`'s setting keywords: not given (None is a value)."""

    def __repr__(self) -> str:
        return "<from settings>"


_FROM_SETTINGS: Any = _FromSettings()


@dataclass(frozen=True, init=False)
class Scenario:
    """Everything :func:`omnikin.simulate` needs for one run.

    Parameters
    ----------
    robot : Robot
    controller : Controller
    target : Target
    initial_pose : (x, y, θ)
        [m, m, rad].
    duration, dt : float
        [s]: the keyword form of ``settings`` (with the four below).
    integrator, wheel_speed_limit, motor_time_constant, wheel_acceleration_limit
        As :class:`omnikin.RunSettings`.
    name : str or None
    sensors, estimator, slip_detector, imperfections
        As the keyword arguments of :func:`omnikin.simulate`.
    settings : RunSettings or None
        The run settings as one checked value (instead of ``duration``, ``dt``, …).  They are
        the scenario's ``settings`` attribute either way; ``duration``, ``dt``, ``integrator``
        and the limits stay readable as attributes, and ``dataclasses.replace(scenario,
        dt=0.005)`` makes new settings.

    Examples
    --------
    >>> import omnikin
    >>> sc = Scenario(omnikin.presets.three_omni(), omnikin.ExponentialController(0.8),
    ...               omnikin.StaticTarget((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0), 1.0, 0.01)
    >>> sc.run().t.size
    100
    >>> sc.settings
    RunSettings(duration=1.0, dt=0.01, integrator='exact', wheel_speed_limit=None, wheel_acceleration_limit=None, motor_time_constant=None)
    """

    robot: Robot | SwerveRobot
    controller: Controller
    target: Target
    initial_pose: tuple
    settings: RunSettings
    name: str | None = None
    sensors: Sensors | None = None
    estimator: object = None
    slip_detector: SlipDetector | None = None
    imperfections: PlantImperfections | None = None
    drivetrain: Drivetrain | None = (
        None  # robot file's drivetrain: (formats/scenario_drivetrain.py)
    )
    drivetrain_limits: DrivetrainLimits | None = None

    def __init__(
        self,
        robot,
        controller,
        target,
        initial_pose,
        duration: float | None = _FROM_SETTINGS,
        dt: float | None = _FROM_SETTINGS,
        integrator: str = _FROM_SETTINGS,
        wheel_speed_limit: float | None = _FROM_SETTINGS,
        motor_time_constant: float | None = _FROM_SETTINGS,
        name: str | None = None,
        wheel_acceleration_limit: float | None = _FROM_SETTINGS,
        sensors=None,
        estimator=None,
        slip_detector=None,
        imperfections=None,
        drivetrain=None,
        drivetrain_limits=None,
        *,
        settings: RunSettings | None = None,
    ) -> None:
        keywords = {
            "duration": duration,
            "dt": dt,
            "integrator": integrator,
            "wheel_speed_limit": wheel_speed_limit,
            "wheel_acceleration_limit": wheel_acceleration_limit,
            "motor_time_constant": motor_time_constant,
        }
        given = {k: v for k, v in keywords.items() if v is not _FROM_SETTINGS}
        if settings is None:  # the keyword form
            settings = run_settings(None, **{"duration": None, "dt": None, **given})
        else:  # settings, possibly with changes (dataclasses.replace(scenario, dt=...))
            settings = run_settings(settings)
            if given:
                settings = replace(settings, **given)
        for key, value in (
            ("robot", robot),
            ("controller", controller),
            ("target", target),
            ("initial_pose", initial_pose),
            ("settings", settings),
            ("name", name),
            ("sensors", sensors),
            ("estimator", estimator),
            ("slip_detector", slip_detector),
            ("imperfections", imperfections),
            ("drivetrain", drivetrain),
            ("drivetrain_limits", drivetrain_limits),
        ):
            object.__setattr__(self, key, value)

    @property
    def duration(self) -> float:
        """Length of the run [s] (``settings.duration``)."""
        return self.settings.duration

    @property
    def dt(self) -> float:
        """Control period [s] (``settings.dt``)."""
        return self.settings.dt

    @property
    def integrator(self) -> str:
        """``settings.integrator``."""
        return self.settings.integrator

    @property
    def wheel_speed_limit(self) -> float | None:
        """u_max [rad/s] (``settings.wheel_speed_limit``)."""
        return self.settings.wheel_speed_limit

    @property
    def wheel_acceleration_limit(self) -> float | None:
        """a_max [rad/s²] (``settings.wheel_acceleration_limit``)."""
        return self.settings.wheel_acceleration_limit

    @property
    def motor_time_constant(self) -> float | None:
        """τ [s] (``settings.motor_time_constant``)."""
        return self.settings.motor_time_constant

    def run(self, progress=None):
        """Simulate the scenario; returns a :class:`~omnikin.simulation.SimulationResult`."""
        from ..simulation.simulate import simulate

        return simulate(
            self.robot,
            self.controller,
            self.target,
            self.initial_pose,
            settings=self.settings,
            progress=progress,
            sensors=self.sensors,
            estimator=self.estimator,
            slip_detector=self.slip_detector,
            imperfections=self.imperfections,
            drivetrain=self.drivetrain,
        )

    def with_controller(self, controller) -> Scenario:
        return replace(self, controller=controller)

    @functools.cached_property
    def wheel_demand(self):
        """What following the target exactly asks of the wheels over the run, against the
        scenario's limits (:func:`omnikin.targets.wheel_demand`); ``None`` without limits.
        Computed once per scenario (the CLI warns with it before the run, the comparison keeps
        it)."""
        if self.wheel_speed_limit is None and self.wheel_acceleration_limit is None:
            return None
        from .swerve_scenario import demand_model

        return wheel_demand(
            demand_model(self.robot),
            self.target,
            self.settings.time_grid(),
            wheel_speed_limit=self.wheel_speed_limit,
            wheel_acceleration_limit=self.wheel_acceleration_limit,
        )


#: ``controller: {type: NAME, ...}`` in scenario files → the controller class: the one registry
#: of laws, :data:`omnikin.control.registry.CONTROLLERS` (add a law with
#: :func:`omnikin.control.registry.register_controller`).
CONTROLLERS = _CONTROLLER_REGISTRY


def controller_from_mapping(data, f: Field):
    """A controller from the parsed ``controller:`` mapping of a scenario file:
    ``{type: exponential, gain}`` or ``{type: pi, kp, ki}`` (+ ``wrap_heading``, and
    ``anti_windup`` for P-I), or any other type registered in :data:`CONTROLLERS`.

    >>> controller_from_mapping({"type": "pi", "kp": 0.8, "ki": 0.4}, Field("s.yaml", "controller"))
    PIController(kp=0.8, ki=0.4, wrap_heading=True, anti_windup=True)
    """
    if not isinstance(data, Mapping):
        raise f.error(data, f"must be a mapping with a 'type' key ({', '.join(CONTROLLERS)})")
    if "type" not in data:
        raise f.fail(f"missing required key 'type' ({', '.join(CONTROLLERS)})")
    cls = CONTROLLERS[(f / "type").string(data["type"], choices=tuple(CONTROLLERS))]
    m, values = _fields_from_mapping(cls, data, f, ("type",))
    try:
        return cls(**values)
    except SimulationError as exc:  # the class's own check: name the field it names
        msg = str(exc)
        for name in values:
            if msg.startswith(f"{name} = "):
                raise (f / name).error(m[name], msg.split(": ", 1)[1]) from None
        raise f.fail(msg) from None


def _fields_from_mapping(cls, data, f: Field, extra: tuple = ()):
    """The init fields of dataclass ``cls`` read from mapping ``data`` by their annotated type:
    bool, int, float; a field annotated ``Controller`` is a nested ``{type: ...}`` law; a field
    whose default factory is a dataclass (e.g. a limiter) is a nested mapping of that class's
    fields.  Returns (the checked mapping, the values given)."""
    fields = [x for x in dataclasses.fields(cls) if x.init]
    required = tuple(
        x.name
        for x in fields
        if x.default is dataclasses.MISSING and x.default_factory is dataclasses.MISSING
    )
    m = f.mapping(data, required=extra + required, optional=extra + tuple(x.name for x in fields))
    values = _typed_values(m, f, [(x.name, x.type) for x in fields if not _nested(x)])
    for x in fields:
        if x.name in m and _nested(x):
            g = f / x.name
            if _kind(x.type) == "Controller":
                values[x.name] = controller_from_mapping(m[x.name], g)
            else:
                values[x.name] = _dataclass_from_mapping(x.default_factory, m[x.name], g)
    return m, values


def _nested(x: dataclasses.Field) -> bool:
    """Whether field ``x`` is read as a nested mapping: a law (annotated ``Controller``) or a
    settings dataclass (its default factory, e.g. a limiter)."""
    factory = x.default_factory
    return _kind(x.type) == "Controller" or (
        isinstance(factory, type) and dataclasses.is_dataclass(factory)
    )


def _kind(annotation) -> str:
    return annotation if isinstance(annotation, str) else getattr(annotation, "__name__", "")


def _dataclass_from_mapping(cls, data, f: Field):
    """A nested settings dataclass (a limiter, its axes) from its mapping, errors named by
    field."""
    m, values = _fields_from_mapping(cls, data, f)
    try:
        return cls(**values)
    except SimulationError as exc:
        msg = str(exc)
        for name in values:
            if msg.startswith(f"{name} = "):
                raise (f / name).error(m[name], msg.split(": ", 1)[1]) from None
        raise f.fail(msg) from None


def _typed_values(m, f: Field, params) -> dict:
    """The values in mapping ``m`` of the ``(name, annotation)`` pairs ``params``, read by the
    annotated type (``bool``, ``int``, ``float``; anything else as parsed)."""
    values = {}
    for name, annotation in params:
        if name not in m:
            continue
        kind = _kind(annotation)
        g = f / name
        if kind == "bool":
            values[name] = g.boolean(m[name])
        elif kind == "int":
            v = g.number(m[name], limit=1e9)
            if v != int(v) or isinstance(m[name], float):
                raise g.error(m[name], "must be a whole number")
            values[name] = int(v)
        elif kind == "float" or (kind == "float | None" and m[name] is not None):
            values[name] = g.number(m[name], limit=1e6)
        elif kind == "str":
            values[name] = g.string(m[name])
        else:
            values[name] = m[name]
    return values


_TARGET_TYPES = ("static", "trajectory", "paper")


def _registered_target(kind: str, data, field: Field):
    """A target of a type registered with :func:`omnikin.targets.registry.register_target`: its
    factory called with the mapping's keys (its parameters), the result checked."""
    factory: Any = TARGETS[kind]
    is_dataclass_type = isinstance(factory, type) and dataclasses.is_dataclass(factory)
    if is_dataclass_type:
        params = [
            (
                x.name,
                x.type,
                x.default is dataclasses.MISSING and x.default_factory is dataclasses.MISSING,
            )
            for x in dataclasses.fields(factory)
            if x.init
        ]
    else:
        try:
            sig = inspect.signature(factory)
        except (TypeError, ValueError):
            sig = None
        params = (
            []
            if sig is None
            else [
                (p.name, p.annotation, p.default is inspect.Parameter.empty)
                for p in sig.parameters.values()
                if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
            ]
        )
    required = tuple(name for name, _, needed in params if needed)
    m = field.mapping(
        data, required=("type",) + required, optional=("type",) + tuple(p[0] for p in params)
    )
    values = _typed_values(m, field, [(name, annotation) for name, annotation, _ in params])
    try:
        target: Any = factory(**values)
    except (OmnikinError, ValueError) as exc:
        raise field.fail(f"type {kind!r}: {exc}") from None
    if not callable(getattr(target, "evaluate", None)):
        raise field.fail(
            f"type {kind!r}: the registered factory returned a {type(target).__name__}, "
            f"not a target with evaluate(t)"
        )
    return target


def target_from_mapping(data, field: Field):
    """A target from the parsed ``target:`` mapping of a scenario file.

    Accepted forms (lengths in metres, times in seconds; unknown keys are errors)::

        {type: static, x: 1.0, y: 2.0, theta_deg: 90}     # or theta_rad; default 0
        {type: trajectory, x: "2*cos(2*pi*t)", y: "2*sin(2*pi*t)"}   # optional theta: "..."
        {type: paper, name: three_omni}                   # optional formulas: corrected|printed
        {type: NAME, ...}             # a type registered with omnikin.targets.register_target

    Errors name the file and field: ``scenario.yaml: target.x = '__import__(...)': __import__ is
    not an allowed function (column 1); ...``.

    >>> target_from_mapping({"type": "paper", "name": "six_omni"}, Field("s.yaml", "target")).name
    'six_omni'
    """
    names = target_names()
    if not isinstance(data, Mapping):
        raise field.error(data, f"must be a mapping with a 'type' key ({', '.join(names)})")
    if "type" not in data:
        raise field.fail(f"missing required key 'type' ({', '.join(names)})")
    kind = (field / "type").string(data["type"], choices=names)
    if kind in PLANNED:
        raise (field / "type").fail(
            f"{kind!r} targets are planned from the robot's wheel limits: give them in a "
            f"scenario file (with wheel_speed_limit)"
        )
    if kind not in _TARGET_TYPES:
        return _registered_target(kind, data, field)
    if kind == "static":
        m = field.mapping(data, required=("type", "x", "y"), optional=("theta_deg", "theta_rad"))
        theta = field.angle(m, "theta", required=False, default=0.0)
        return StaticTarget(
            (
                (field / "x").number(m["x"], limit=1e6),
                (field / "y").number(m["y"], limit=1e6),
                theta,
            )
        )
    if kind == "trajectory":
        m = field.mapping(data, required=("type", "x", "y"), optional=("theta",))
        parsed = {}
        for key in ("x", "y", "theta"):
            if key not in m:
                continue
            f = field / key
            value = m[key]
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                f.number(value, limit=MAX_LITERAL)  # inf, nan: "must be a finite number"
                text = repr(value)
            elif isinstance(value, str):
                text = value
            else:
                raise f.error(value, "must be an expression in t (a string) or a number")
            try:
                parsed[key] = parse_expression(text)
            except ExpressionError as exc:
                raise ExpressionError(f.error(value, str(exc)).args[0]) from None
        return TrajectoryTarget(parsed["x"], parsed["y"], parsed.get("theta"))
    m = field.mapping(data, required=("type", "name"), optional=("formulas",))
    name = (field / "name").string(m["name"], choices=tuple(PAPER_MOVING_TARGETS))
    formulas = (
        "corrected"
        if "formulas" not in m
        else (field / "formulas").string(m["formulas"], choices=("corrected", "printed"))
    )
    return paper_moving_target(name) if formulas == "corrected" else PrintedPaperTarget(name)


@overload
def robot_from_field(
    raw, f: Field, base_dir: Path | None = None, *, swerve: Literal[False] = False
) -> Robot: ...
@overload
def robot_from_field(
    raw, f: Field, base_dir: Path | None = None, *, swerve: bool
) -> Robot | SwerveRobot: ...
def robot_from_field(
    raw, f: Field, base_dir: Path | None = None, *, swerve: bool = False
) -> Robot | SwerveRobot:
    """The ``robot:`` of a scenario (or study) file: a robot file path (relative to
    ``base_dir``) or an inline robot mapping; errors name the file that names it.
    ``swerve=True`` accepts a robot of swerve modules (a ``SwerveRobot``)."""
    if isinstance(raw, str):
        path = Path(f.string(raw))
        if not path.is_absolute():
            path = (base_dir or Path(".")) / path
        try:
            return load_robot(path, swerve=swerve)
        except OmnikinError as exc:
            raise type(exc)(f"{f.source}: robot: {exc}") from None
    if isinstance(raw, Mapping):
        return robot_from_mapping(raw, f.source, f, swerve=swerve)
    raise f.error(raw, "must be a robot file path or a robot mapping")


def settings_from_mapping(m, f: Field) -> RunSettings:
    """The :class:`~omnikin.RunSettings` of a scenario mapping ``m`` (``duration``, ``dt``,
    ``integrator``, ``wheel_speed_limit``, ``wheel_acceleration_limit``,
    ``motor_time_constant``): each key read as the file's number, then checked once together
    (too many steps is named at ``dt``).

    >>> settings_from_mapping({"duration": 2, "dt": 0.01, "wheel_speed_limit": 30},
    ...                       Field("s.yaml")).wheel_speed_limit
    30.0
    """
    duration = (f / "duration").number(m["duration"], positive=True, limit=1e6)
    dt = (f / "dt").number(m["dt"], positive=True, limit=1e3)
    if dt > duration:
        raise (f / "dt").error(m["dt"], f"must not exceed duration ({duration:g} s)")
    integrator = (
        "exact"
        if "integrator" not in m
        else (f / "integrator").string(m["integrator"], choices=INTEGRATORS)
    )
    optional = {}
    for key in ("wheel_speed_limit", "wheel_acceleration_limit", "motor_time_constant"):
        raw = m.get(key)
        optional[key] = None if raw is None else (f / key).number(raw, positive=True)
    try:
        return RunSettings(duration, dt, integrator, **optional)
    except SimulationError as exc:  # the fields are valid one by one: too many steps is left
        raise (f / "dt").fail(str(exc)) from None


def scenario_from_mapping(
    data, source: str = "<scenario>", base_dir: Path | None = None, *, swerve: bool = False
) -> Scenario:
    """Build a :class:`Scenario` from parsed YAML; robot paths are relative to ``base_dir``.
    ``swerve=True`` accepts a robot of swerve modules (:mod:`omnikin.formats.swerve_scenario`;
    refused otherwise, naming the field, as :func:`load_robot` does)."""
    f = Field(source)
    if isinstance(data, Mapping) and "robot" not in data and {"wheels", "preset"} & set(data):
        raise f.fail(
            "this is a robot file (it has "
            f"{'wheels' if 'wheels' in data else 'preset'}), not a scenario file: describe "
            "it with 'omnikin check', or name it as robot: in a scenario file (see "
            "examples/scenarios/)"
        )
    m = f.mapping(
        data,
        required=("robot", "controller", "target", "initial_pose", "duration", "dt"),
        optional=_KEYS + _SENSING_KEYS + _SWERVE_KEYS,
    )
    robot = robot_from_field(m["robot"], f / "robot", base_dir, swerve=swerve)
    from ..kinematics.swerve import is_swerve
    from .swerve_scenario import check_swerve_scenario, command_model, swerve_robot_for

    check_swerve_scenario(m, f, is_swerve(robot))
    if is_swerve(robot):
        from .scenario_drivetrain import drivetrain_section

        section, where = drivetrain_section(m["robot"], f, base_dir)
        if section is not None:
            raise where.fail(
                "not modelled for a swerve robot (the swerve plant has its steering rate, "
                "wheel speed and acceleration limits; see docs/swerve.md)"
            )
        robot = swerve_robot_for(robot, m, f)
        drive, drive_limits = None, None
    else:  # a robot with a drivetrain: section drives its motors; its limits replace the hand-set
        from .scenario_drivetrain import scenario_drivetrain

        drive, drive_limits = scenario_drivetrain(m, robot, f, base_dir)
    if drive is not None:
        assert drive_limits is not None  # scenario_drivetrain gives both or neither
        m = {
            **m,
            "wheel_speed_limit": drive_limits.wheel_speed_limit,
            "wheel_acceleration_limit": drive_limits.wheel_acceleration_limit,
        }
    controller = controller_from_mapping(m["controller"], f / "controller")
    settings = settings_from_mapping(m, f)
    # -- planning targets (waypoints, recorded; issue 11) --
    from ..planning import PLANNING_TARGET_TYPES, target_from_planning_mapping

    if isinstance(m["target"], Mapping) and m["target"].get("type") in PLANNING_TARGET_TYPES:
        target = target_from_planning_mapping(
            m["target"],
            f / "target",
            robot,
            settings.wheel_speed_limit,
            settings.wheel_acceleration_limit,
            base_dir,
        )
    else:
        target = target_from_mapping(m["target"], f / "target")
    # -- end planning targets --
    pose = (f / "initial_pose").pose(m["initial_pose"])
    name = None if m.get("name") is None else (f / "name").string(m["name"], max_len=200)
    sensing = sensing_from_mapping(m, f, robot, settings.dt)
    scenario = Scenario(
        robot=robot,
        controller=controller,
        target=target,
        initial_pose=pose,
        settings=settings,
        name=name,
        **sensing,
        drivetrain=drive,
        drivetrain_limits=drive_limits,
    )
    dt = settings.dt
    try:
        with warnings.catch_warnings():  # the run warns (once) about a gain*dt above 1
            warnings.simplefilter("ignore", OmnikinWarning)
            controller.start(
                command_model(robot), dt
            )  # the gain-vs-dt stability check of the paper's laws
    except SimulationError as exc:
        raise (f / "controller").fail(str(exc)) from None
    try:  # a target undefined somewhere in the run (1/(t - 0.5), tan(t)) is refused here
        t = settings.time_grid()
        target.evaluate(t)
        check_target_between_samples(target, t[0], t[-1], error=SimulationError)
    except SimulationError as exc:
        raise (f / "target").fail(str(exc)) from None
    return scenario


# ------------------------------------------------------------------ sensing keys (issue 13)
def _built(f: Field, prefix: str, make, *args, **kwargs):
    """``make(...)``; its SimulationError (``name = value: why``, the name relative to the
    section) as a ConfigError naming the file and ``prefix`` + name."""
    try:
        return make(*args, **kwargs)
    except SimulationError as exc:
        raise ConfigError(f"{f.source}: {prefix}{exc}") from None


def _floats(cls, data, f: Field, *, skip=()) -> dict:
    """The float fields of dataclass ``cls`` given in mapping ``data`` (unknown keys refused)."""
    names = tuple(x.name for x in dataclasses.fields(cls) if x.name not in skip)
    m = f.mapping(data, optional=names + tuple(skip))
    return {k: (f / k).number(m[k], limit=1e12) for k in names if k in m}


def _whole(g: Field, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise g.error(value, f"must be a whole number >= {low}")
    return value


def sensing_from_mapping(m, f: Field, robot, dt: float) -> dict:
    """The sensing parts of a scenario mapping ``m`` (keys ``sensors``, ``estimator``,
    ``slip_detector``, ``slip``, ``latency``, ``seed``) as keyword arguments of
    :class:`Scenario`; errors name the file and the field.  ``robot`` is a
    :class:`~omnikin.Robot` or a :class:`~omnikin.kinematics.swerve.SwerveRobot` (slip events
    name its modules; :mod:`omnikin.sensing.swerve` runs the estimator)."""
    from ..kinematics.swerve import is_swerve
    from ..sensing import ESTIMATORS, Gyro, PoseSensor, Sensors, SlipDetector, WheelEncoders
    from ..simulation.plant import PlantImperfections, SlipEvent

    swerve = is_swerve(robot)
    out = {}
    sensors = None
    if "sensors" in m:
        g = f / "sensors"
        sm = g.mapping(m["sensors"], optional=("encoders", "gyro", "pose"))
        parts = {}
        if "encoders" in sm:
            ge = g / "encoders"
            em = ge.mapping(sm["encoders"], optional=("counts_per_revolution", "noise"))
            kw = {}
            if "counts_per_revolution" in em:
                cpr = em["counts_per_revolution"]
                kw["counts_per_revolution"] = (
                    None if cpr is None else _whole(ge / "counts_per_revolution", cpr, 1)
                )
            if "noise" in em:
                kw["noise"] = (ge / "noise").number(em["noise"], nonnegative=True)
            parts["encoders"] = _built(f, "sensors.", WheelEncoders, **kw)
        if "gyro" in sm:
            kw = _floats(Gyro, sm["gyro"], g / "gyro")
            for k in ("noise_density", "bias_drift"):
                if k in kw and kw[k] < 0:
                    raise (g / "gyro" / k).error(kw[k], "must be >= 0")
            parts["gyro"] = _built(f, "sensors.", Gyro, **kw)
        if "pose" in sm:
            gp = g / "pose"
            pm = gp.mapping(sm["pose"], optional=("rate", "noise", "latency"))
            pose_kw: dict[str, float | tuple[float, ...]] = {
                k: (gp / k).number(pm[k], nonnegative=True) for k in ("rate", "latency") if k in pm
            }
            if "rate" in pose_kw and pose_kw["rate"] == 0:
                raise (gp / "rate").error(pm["rate"], "must be > 0")
            if "noise" in pm:
                gn = gp / "noise"
                nm = gn.mapping(pm["noise"], required=("x", "y", "theta"))
                pose_kw["noise"] = tuple(
                    (gn / k).number(nm[k], nonnegative=True) for k in ("x", "y", "theta")
                )
            pose = _built(f, "sensors.", PoseSensor, **pose_kw)
            if pose.rate > 1.0 / dt * (1.0 + 1e-9):
                raise (gp / "rate").error(
                    pm["rate"], f"must not exceed the control rate 1/dt = {1.0 / dt:g} Hz"
                )
            parts["pose"] = pose
        seed = 0 if m.get("seed") is None else _whole(f / "seed", m["seed"], 0)
        sensors = Sensors(**parts, seed=seed)
    elif m.get("seed") is not None:
        raise (f / "seed").fail("a seed needs sensors (the key 'sensors:')")
    estimator = None
    if "estimator" in m:
        g = f / "estimator"
        data = m["estimator"]
        if not isinstance(data, Mapping) or "type" not in data:
            raise g.error(data, f"must be a mapping with a 'type' key ({', '.join(ESTIMATORS)})")
        cls = ESTIMATORS[(g / "type").string(data["type"], choices=tuple(ESTIMATORS))]
        kw = _floats(cls, data, g, skip=("type",))
        kw.pop("type", None)
        estimator = _built(f, "", cls, **kw)
        if sensors is None:
            raise g.fail("needs sensors (the key 'sensors:', at least {} for the encoders)")
        try:
            if not swerve:  # a swerve robot's estimator is checked with its loop, below
                estimator.start(robot, dt, (0.0, 0.0, 0.0), sensors)
        except SimulationError as exc:
            raise g.fail(str(exc)) from None
    detector = None
    if "slip_detector" in m:
        g = f / "slip_detector"
        detector = _built(f, "", SlipDetector, **_floats(SlipDetector, m["slip_detector"], g))
        if estimator is None:
            raise g.fail("needs an estimator (the key 'estimator:') and sensors")
        try:
            if not swerve:
                detector.start(robot, dt)
        except SimulationError as exc:
            raise g.fail(str(exc)) from None
    imp = {}
    if "slip" in m:
        g = f / "slip"
        sm = g.mapping(m["slip"], optional=("traction_limit", "events"))
        if "traction_limit" in sm:
            tl = sm["traction_limit"]
            if isinstance(tl, list):
                g.sequence(tl, min_len=1, max_len=robot.n_wheels)
                imp["traction_limit"] = tuple(
                    (g / "traction_limit" / i).number(v, positive=True) for i, v in enumerate(tl)
                )
            else:
                imp["traction_limit"] = (g / "traction_limit").number(tl, positive=True)
        events = []
        for i, ev in enumerate((g / "events").sequence(sm.get("events", []), max_len=10000)):
            ge = g / "events" / i
            em = ge.mapping(ev, required=("wheel", "start", "duration", "fraction"))
            wheel = _whole(ge / "wheel", em["wheel"], 1)
            if wheel > robot.n_wheels:
                raise (ge / "wheel").error(wheel, f"the robot has {robot.n_wheels} wheels")
            vals = {k: (ge / k).number(em[k]) for k in ("start", "duration", "fraction")}
            events.append(_built(f, "", SlipEvent, wheel, **vals))
        imp["slip_events"] = tuple(events)
    if m.get("latency") is not None:
        imp["latency_steps"] = _whole(f / "latency", m["latency"], 0)
    if imp:
        out["imperfections"] = _built(f, "", PlantImperfections, **imp)
        out["imperfections"].check(robot.n_wheels)
    if swerve and estimator is not None:  # the swerve sensing loop checks what it is given
        from ..sensing.swerve import SwerveSensingLoop
        from .swerve_scenario import command_model

        try:
            SwerveSensingLoop(
                command_model(robot), dt, (0.0, 0.0, 0.0), sensors, estimator, detector
            )
        except SimulationError as exc:
            raise (f / "estimator").fail(str(exc)) from None
    out.update(sensors=sensors, estimator=estimator, slip_detector=detector)
    return out


def load_scenario(path, *, swerve: bool = False) -> Scenario:
    """Read a scenario file (safe YAML).

    Parameters
    ----------
    path : str or path-like
        The scenario file: robot, controller, target, initial pose, duration, dt, limits,
        sensing (docs/robot-files.md).
    swerve : bool
        Accept a robot of swerve modules (it runs on the ideal swerve plant; docs/swerve.md).

    Returns
    -------
    Scenario
        Ready to :meth:`~Scenario.run`.

    Raises
    ------
    ConfigError
        A file that cannot be read or does not follow the schema (naming the file and field).

    Examples
    --------
    >>> from omnikin.data import example_path
    >>> sc = load_scenario(example_path("scenarios") / "fig07_three_omni_static_model.yaml")
    >>> sc.controller, sc.dt
    (ExponentialController(gain=0.8, wrap_heading=True), 0.01)"""
    data = read_yaml(path)  # checks the path's type first
    p = Path(path)
    return scenario_from_mapping(data, str(p), p.parent, swerve=swerve)
