"""The names a study may vary, how a case's values are drawn, and how they change a scenario.

Parameter names (``wheels[i]`` counts from 0, like the error messages of robot files)::

    wheels[i].x  wheels[i].y  wheels[i].alpha_deg  wheels[i].beta_deg  wheels[i].radius
    wheels[*].<field>      every wheel at once, wheel i getting signs[i]·value
    controller.gain        (model-based law, λ)  controller.kp  controller.ki   (P-I law)
    controller.<field>     any number of another registered law (controller.horizon of MPC)
    initial_pose.x  initial_pose.y  initial_pose.theta_deg
    target.x  target.y  target.theta_deg                    (static targets only)
    wheel_speed_limit  motor_time_constant
    sensors.*  estimator.*  slip_detector.*  slip.*  latency   (:mod:`omnikin.study.sensing`)

A new family is one entry of :data:`FAMILIES` and its locator: nothing else reads names.

Values: ``{grid: [a, b, ...]}``, ``{linspace: [a, b, n]}`` (every value is a case axis),
``{uniform: [a, b]}``, ``{normal: [mu, sigma]}`` (drawn ``samples`` times from ``seed``).
"""

from __future__ import annotations

import dataclasses
import math
import re
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import GeometryError, OmnikinError
from ..kinematics.robot import Robot
from ..kinematics.wheel import Wheel
from ..formats.schema import Field
from .sensing import INTEGER_NAMES, SENSING_FAMILIES, check_sensing_values, locate_sensing

if TYPE_CHECKING:
    from ..kinematics.swerve import SwerveRobot

__all__ = [
    "WHEEL_FIELDS",
    "POSE_FIELDS",
    "FAMILIES",
    "RESERVED",
    "MAX_GRID",
    "Parameter",
    "parse_parameter",
    "random_draws",
    "case_robot",
    "case_pose",
    "is_geometry",
    "is_grouping",
    "controller_fields",
]

#: Wheel fields a study may vary (robot-file names; degrees where the name says so).
WHEEL_FIELDS = ("x", "y", "alpha_deg", "beta_deg", "radius")
#: Pose fields of ``initial_pose.*`` and ``target.*``.
POSE_FIELDS = ("x", "y", "theta_deg")
#: Family → the names it accepts (for messages).
FAMILIES = {
    "wheels": "wheels[i].<field> or wheels[*].<field>, field one of " + ", ".join(WHEEL_FIELDS),
    "controller": "controller.gain (model-based), controller.kp, controller.ki (P-I), "
    "controller.<number field> (other laws)",
    "initial_pose": "initial_pose." + "|".join(POSE_FIELDS),
    "target": "target." + "|".join(POSE_FIELDS) + " (static targets)",
    "wheel_speed_limit": "wheel_speed_limit [rad/s]",
    "motor_time_constant": "motor_time_constant [s]",
    "steering_rate_limit": "steering_rate_limit [rad/s] (swerve robots)",
    **SENSING_FAMILIES,
}
#: Names that are no family but read like one: the family to use instead.
RESERVED = {
    "sensor_noise": "sensors.<sensor>.<field> (the scenario's keys, e.g. "
    "sensors.encoders.noise, sensors.pose.noise.x)"
}
#: The most values of one grid axis.
MAX_GRID = 100_000

_WHEEL = re.compile(r"^wheels\[(\*|0|[1-9][0-9]{0,2})\]\.([a-z_]+)$")
_DOTTED = re.compile(r"^(controller|initial_pose|target)\.([a-z_]+)$")
_KINDS = ("grid", "linspace", "uniform", "normal")


@dataclass(frozen=True)
class Parameter:
    """One varied quantity of a study.

    Attributes
    ----------
    name : the name as written (``wheels[*].beta_deg``), also its column in the table
    family : ``wheels``, ``controller``, ``initial_pose``, ``target``, or the name itself
    field : the field within the family (``beta_deg``, ``gain``, ``x``), or the name itself
    index : wheel index (0-based) for ``wheels[i]``, ``None`` for ``wheels[*]`` and others
    signs : for ``wheels[*]``: wheel i gets ``signs[i] * value`` (default all +1)
    kind : ``grid`` (``linspace`` becomes a grid), ``uniform`` or ``normal``
    values : the grid values (``kind == "grid"``)
    args : (a, b) of ``uniform`` or (mu, sigma) of ``normal``
    integer : the quantity takes whole numbers (grid values only)
    """

    name: str
    family: str
    field: str
    index: int | None
    signs: tuple[float, ...] | None
    kind: str
    values: tuple[float, ...] = ()
    args: tuple[float, float] = (0.0, 0.0)
    integer: bool = False

    @property
    def is_random(self) -> bool:
        return self.kind != "grid"


def is_geometry(p: Parameter) -> bool:
    """Whether ``p`` changes the robot (cases differing in it are different robots)."""
    return p.family == "wheels"


def is_grouping(p: Parameter) -> bool:
    """Whether cases differing in ``p`` need their own batch on the ideal plant: the robot, the
    settings :func:`omnikin.simulate_batch` takes once, and whole-number controller fields
    (per-run gains are numbers)."""
    return (
        is_geometry(p)
        or p.family in ("wheel_speed_limit", "motor_time_constant", "steering_rate_limit")
        or (p.family == "controller" and p.integer)
    )


def controller_fields(controller) -> dict[str, bool]:
    """The controller fields a study may vary → whether each takes whole numbers: the gains of
    the batch kernels' law (``gain``; ``kp``, ``ki``), or every ``float``/``int`` field of another
    dataclass law (an optional ``float | None`` one too: a study gives it numbers)."""
    law = getattr(controller, "kernel_law", None)
    if law is not None:
        return {n: False for n in law.gain_names}
    out = {}
    for x in dataclasses.fields(controller) if dataclasses.is_dataclass(controller) else ():
        kind = x.type if isinstance(x.type, str) else getattr(x.type, "__name__", "")
        if kind in ("float", "int", "float | None"):
            out[x.name] = kind == "int"
    return out


def _known_names() -> str:
    return "; ".join(FAMILIES.values())


def _locate(
    name: str,
    f: Field,
    robot: Robot | SwerveRobot,
    controller,
    static_target: bool,
    scenario,
    plant: str,
):
    """(family, field, index) of a parameter name, or a ConfigError saying what is accepted."""
    head = name.split(".", 1)[0].split("[", 1)[0]
    if head in RESERVED:
        return f.fail(
            f"{head}: {head.replace('_', ' ')} is varied by its scenario key: "
            f"{RESERVED[head]}; accepted: {_known_names()}"
        )
    if scenario is not None:
        where = locate_sensing(name, f, scenario, plant)
        if where is not None:
            return where
    m = _WHEEL.match(name)
    if m:
        which, field = m.groups()
        if field not in WHEEL_FIELDS:
            return f.fail(
                f"unknown wheel field {field!r}; expected one of: {', '.join(WHEEL_FIELDS)}"
            )
        if which == "*":
            return ("wheels", field, None)
        i = int(which)
        if i >= robot.n_wheels:
            return f.fail(
                f"the base robot has {robot.n_wheels} wheels (wheels[0] .. "
                f"wheels[{robot.n_wheels - 1}])"
            )
        return ("wheels", field, i)
    m = _DOTTED.match(name)
    if m:
        family, field = m.groups()
        if family == "controller":
            fields = controller_fields(controller)
            if getattr(controller, "kernel_law", None) is None:
                if field not in fields:
                    return f.fail(
                        f"the base scenario's controller ({type(controller).__name__})"
                        f" has no number field {field!r}; expected one of: "
                        f"{', '.join(f'controller.{n}' for n in fields)}"
                    )
                return (family, field, None)
            if field not in ("gain", "kp", "ki"):
                return f.fail(
                    "unknown controller gain; expected controller.gain, controller.kp "
                    "or controller.ki"
                )
            if field not in fields:
                kind = (
                    "model-based (controller.gain)"
                    if tuple(fields) == ("gain",)
                    else "P-I (controller.kp, controller.ki)"
                )
                return f.fail(f"the base scenario's controller is {kind}")
            return (family, field, None)
        if field not in POSE_FIELDS:
            return f.fail(
                f"unknown {family} field; expected one of: "
                f"{', '.join(f'{family}.{p}' for p in POSE_FIELDS)}"
            )
        if family == "target" and not static_target:
            return f.fail("target.* varies a static target; the base scenario's target moves")
        return (family, field, None)
    if name in ("wheel_speed_limit", "motor_time_constant"):
        return (name, name, None)
    if name == "steering_rate_limit":  # study/swerve.py
        from ..kinematics.swerve import is_swerve

        if not is_swerve(robot):
            return f.fail("only for a robot of swerve modules (type: swerve)")
        return (name, name, None)
    return f.fail(f"unknown parameter; accepted: {_known_names()}")


def parse_parameter(
    name,
    spec,
    f: Field,
    *,
    robot: Robot | SwerveRobot,
    controller,
    static_target: bool,
    scenario=None,
    base_data: Mapping | None = None,
    plant: str = "ideal",
) -> Parameter:
    """One entry of ``parameters:`` (``name: {grid: [...]}`` etc.) → :class:`Parameter`.

    ``scenario`` and ``base_data`` (the base scenario and its plain data) enable the sensing
    families; each value of a sensing parameter is checked with the scenario's own rules."""
    if not isinstance(name, str) or not name.isprintable() or len(name) > 80:
        raise f.error(name, "must be a parameter name (text)")
    where = _locate(name, f, robot, controller, static_target, scenario, plant)
    if not isinstance(where, tuple):
        raise where
    from ..kinematics.swerve import is_swerve

    if is_swerve(robot):  # what a swerve study varies: study/swerve.py
        from .swerve import refusal

        why = refusal(where[0], plant, where[1])
        if why is not None:
            raise f.fail(why)
    if scenario is not None and getattr(scenario, "drivetrain", None) is not None:
        from .drivetrain import refusal as drivetrain_refusal

        why = drivetrain_refusal(where[0], plant, where[0] in SENSING_FAMILIES)
        if why is not None:
            raise f.fail(why)
    p = _parse_values(name, spec, f, robot, where)
    if p.family == "controller" and controller_fields(controller)[p.field]:
        p = dataclasses.replace(p, integer=True)
        if p.is_random:
            raise f.fail("takes whole numbers: give a grid (or linspace) of them")
        for i, v in enumerate(p.values):
            if v != math.floor(v):
                raise (f / "grid" / i).error(v, "must be a whole number")
    if p.family == "controller" and getattr(controller, "kernel_law", None) is None:
        for v in dict.fromkeys(
            p.values if not p.is_random else (p.args if p.kind == "uniform" else ())
        ):
            try:  # the law's own checks of the value
                dataclasses.replace(controller, **{p.field: int(v) if p.integer else v})
            except OmnikinError as exc:
                raise f.fail(f"the value {v:g} is refused: {exc}") from None
    if scenario is not None and (p.family, p.field) in INTEGER_NAMES:
        p = dataclasses.replace(p, integer=True)
    if scenario is not None and p.family in SENSING_FAMILIES:
        assert base_data is not None  # given with the scenario (study_from_mapping)
        check_sensing_values(p, f, base_data, robot, scenario.dt)
    return p


def _parse_values(name, spec, f: Field, robot: Robot | SwerveRobot, where) -> Parameter:
    family, field, index = where
    optional = _KINDS + (("signs",) if family == "wheels" and index is None else ())
    m = f.mapping(spec, optional=optional)
    kinds = [k for k in _KINDS if k in m]
    if len(kinds) != 1:
        raise f.fail(
            f"give exactly one of {', '.join(_KINDS)}"
            + ("" if not kinds else f" (found {', '.join(kinds)})")
        )
    kind = kinds[0]
    fk = f / kind
    signs = None
    if "signs" in m:
        if field == "radius":
            raise (f / "signs").fail("a radius takes no signs (it must stay > 0)")
        raw = (f / "signs").sequence(m["signs"], min_len=robot.n_wheels, max_len=robot.n_wheels)
        signs = tuple((f / "signs" / i).number(s) for i, s in enumerate(raw))
        for i, s in enumerate(signs):
            if s not in (-1.0, 1.0):
                raise (f / "signs" / i).error(raw[i], "must be 1 or -1")
    elif family == "wheels" and index is None:
        signs = (1.0,) * robot.n_wheels
    if kind == "grid":
        raw = fk.sequence(m[kind], min_len=1, max_len=MAX_GRID)
        values = tuple(_value(fk / i, v, field) for i, v in enumerate(raw))
        seen = {}
        for i, v in enumerate(values):
            if v in seen:
                raise (fk / i).error(
                    raw[i], f"repeats {fk.path}[{seen[v]}]: a grid lists each value once"
                )
            seen[v] = i
        return Parameter(name, family, field, index, signs, "grid", values=values)
    if kind == "linspace":
        raw = fk.sequence(m[kind], min_len=3, max_len=3)
        a, b = (_value(fk / i, raw[i], field) for i in (0, 1))
        n = raw[2]
        if isinstance(n, bool) or not isinstance(n, int):
            raise (fk / 2).error(n, "must be a whole number of values")
        if not 1 <= n <= MAX_GRID:
            raise (fk / 2).error(n, f"must be between 1 and {MAX_GRID}")
        if n == 1 and a != b:
            raise (fk / 2).error(n, f"one value cannot span {a:g} to {b:g}")
        if n > 1 and a == b:
            raise fk.fail(f"{n} values from {a:g} to {b:g} are all equal")
        values = tuple(float(v) for v in np.linspace(a, b, n))
        return Parameter(name, family, field, index, signs, "grid", values=values)
    raw = fk.sequence(m[kind], min_len=2, max_len=2)
    a, b = ((fk / i).number(raw[i], limit=1e6) for i in (0, 1))
    if kind == "uniform" and not a < b:
        raise fk.fail(f"[low, high] = [{a:g}, {b:g}]: low must be below high")
    if kind == "normal" and not b > 0:
        raise (fk / 1).error(raw[1], "sigma must be > 0")
    return Parameter(name, family, field, index, signs, kind, args=(a, b))


def _value(f: Field, v, field: str) -> float:
    x = f.number(v, limit=1e6)
    positive = ("radius", "wheel_speed_limit", "motor_time_constant", "gain", "kp")
    if field in positive + ("steering_rate_limit",) and x <= 0:
        raise f.error(v, "must be > 0")
    if field == "ki" and x < 0:
        raise f.error(v, "must be >= 0")
    return 0.0 if x == 0 else x  # -0.0 and 0.0 are one case


def random_draws(p: Parameter, seed: int, samples: int) -> np.ndarray:
    """``samples`` draws of a random parameter: its own stream of ``seed``, keyed by its name.

    A parameter's draws depend only on (seed, name, distribution): adding, removing or
    reordering other parameters does not change them.

    >>> p = Parameter("controller.gain", "controller", "gain", None, None, "uniform",
    ...               args=(0.5, 1.5))
    >>> bool(np.all(random_draws(p, 7, 4) == random_draws(p, 7, 4)))
    True
    """
    key = zlib.crc32(p.name.encode("utf-8"))
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(key,)))
    a, b = p.args
    x = rng.uniform(a, b, samples) if p.kind == "uniform" else rng.normal(a, b, samples)
    return x + 0.0  # -0.0 → 0.0


# ----------------------------------------------------------------------------- applying a case
def case_robot(
    base: Robot | SwerveRobot, params: Mapping[str, float], parameters
) -> Robot | SwerveRobot:
    """The base robot with the case's wheel values; raises :class:`~omnikin.GeometryError`."""
    from ..kinematics.swerve import is_swerve

    if is_swerve(base):  # its steering rate limit: study/swerve.py
        from .swerve import swerve_case_robot

        return swerve_case_robot(base, params, parameters)
    rows = [
        {"x": w.x, "y": w.y, "alpha": w.alpha, "beta": w.beta, "radius": w.radius}
        for w in base.wheels
    ]
    changed = False
    for p in parameters:
        if p.family != "wheels" or p.name not in params:
            continue
        changed = True
        value = float(params[p.name])
        targets = range(base.n_wheels) if p.index is None else (p.index,)
        key = p.field.removesuffix("_deg")
        for i in targets:
            v = value * (1.0 if p.signs is None else p.signs[i])
            rows[i][key] = math.radians(v) if p.field.endswith("_deg") else v
    if not changed:
        return base
    wheels = []
    for i, r in enumerate(rows):
        try:
            wheels.append(Wheel(r["x"], r["y"], r["alpha"], r["beta"], r["radius"]))
        except GeometryError as exc:
            raise GeometryError(f"wheels[{i}]: {exc}") from None
    return Robot(wheels, name=base.name)


def case_pose(base, params: Mapping[str, float], family: str) -> tuple[float, float, float]:
    """``initial_pose`` or ``target`` (x, y, θ [rad]) with the case's values of that family."""
    x, y, th = (float(v) for v in base)
    x = float(params.get(f"{family}.x", x))
    y = float(params.get(f"{family}.y", y))
    if f"{family}.theta_deg" in params:
        th = math.radians(float(params[f"{family}.theta_deg"]))
    return (x, y, th)
