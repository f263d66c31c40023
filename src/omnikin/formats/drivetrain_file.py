"""The ``drivetrain:`` section of a robot file → :class:`~omnikin.motors.drivetrain.Drivetrain`.

Schema (every key but ``motor`` and ``mass`` optional; SI units)::

    drivetrain:
      motor: kraken-x60          # a catalogue name (omnikin.motors.catalogue)
      gearing: 6.75              # motor turns per wheel turn, > 0
      motors_per_wheel: 1
      efficiency: 0.97           # (0, 1]
      current_limit: 60          # A per motor
      current_limit_kind: stator # stator | supply
      battery_voltage: 12.0      # V, open circuit
      battery_resistance: 0.015  # ohm
      mass: 55                   # kg
      moment_of_inertia: 4.5     # kg m^2 about the centre of mass (default: footprint plate)
      wheel_inertia: 0.0012      # kg m^2 per wheel (one number or one per wheel)
      mu: 1.1                    # (0, 3]
      com_offset: {x: 0.0, y: 0.0}
      com_height: 0.0            # m above the floor: load transfer under acceleration
      rolling_resistance: 0.0

Unknown keys are errors; every message names the file and the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..errors import ConfigError
from ..files import read_yaml
from .robot_file import robot_from_mapping
from .schema import Field

__all__ = ["DRIVETRAIN_KEYS", "check_section", "drivetrain_from_mapping", "load_drivetrain"]

DRIVETRAIN_KEYS = (
    "motor",
    "gearing",
    "motors_per_wheel",
    "efficiency",
    "current_limit",
    "current_limit_kind",
    "battery_voltage",
    "battery_resistance",
    "mass",
    "moment_of_inertia",
    "wheel_inertia",
    "mu",
    "com_offset",
    "com_height",
    "rolling_resistance",
)


def _settings(section, f: Field) -> dict:
    """The section's values checked for type and range, as Drivetrain keyword arguments."""
    from ..motors.catalogue import MOTORS, motor_spec
    from ..motors.drivetrain import CURRENT_LIMIT_KINDS, check_mass, check_mu

    m = f.mapping(section, optional=DRIVETRAIN_KEYS)
    out: dict = {}
    if "motor" in m:
        name = (f / "motor").string(m["motor"], max_len=80)
        try:
            out["motor"] = motor_spec(name).name
        except ConfigError as exc:
            raise (f / "motor").fail(f"{exc.args[0]}") from None
        assert out["motor"] in MOTORS
    if "mass" in m:
        fm = f / "mass"
        value = fm.number(m["mass"], positive=True, limit=1e12)
        try:
            out["mass"] = check_mass("mass", value)
        except ConfigError as exc:
            raise fm.error(m["mass"], exc.args[0].split(": ", 1)[1]) from None
    if "gearing" in m:
        out["gearing"] = (f / "gearing").number(m["gearing"], positive=True, maximum=1e4)
    if "motors_per_wheel" in m:
        k = m["motors_per_wheel"]
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= 16:
            raise (f / "motors_per_wheel").error(k, "must be a whole number from 1 to 16")
        out["motors_per_wheel"] = k
    if "efficiency" in m:
        fe = f / "efficiency"
        e = fe.number(m["efficiency"], positive=True)
        if e > 1:
            raise fe.error(m["efficiency"], "must be > 0 and <= 1 (a fraction; 97 % is 0.97)")
        out["efficiency"] = e
    if "current_limit" in m:
        out["current_limit"] = (f / "current_limit").number(
            m["current_limit"], positive=True, maximum=1e4
        )
    if "current_limit_kind" in m:
        out["current_limit_kind"] = (f / "current_limit_kind").string(
            m["current_limit_kind"], choices=CURRENT_LIMIT_KINDS
        )
    if "battery_voltage" in m:
        out["battery_voltage"] = (f / "battery_voltage").number(
            m["battery_voltage"], positive=True, maximum=1000
        )
    if "battery_resistance" in m:
        out["battery_resistance"] = (f / "battery_resistance").number(
            m["battery_resistance"], nonnegative=True, maximum=10
        )
    if "moment_of_inertia" in m:
        out["moment_of_inertia"] = (f / "moment_of_inertia").number(
            m["moment_of_inertia"], positive=True, maximum=1e6
        )
    if "wheel_inertia" in m:
        fw = f / "wheel_inertia"
        raw = m["wheel_inertia"]
        if isinstance(raw, list):
            out["wheel_inertia"] = [
                (fw / i).number(v, nonnegative=True, maximum=1e3)
                for i, v in enumerate(fw.sequence(raw, min_len=1, max_len=64))
            ]
        else:
            out["wheel_inertia"] = fw.number(raw, nonnegative=True, maximum=1e3)
    if "mu" in m:
        fmu = f / "mu"
        mu = fmu.number(m["mu"])
        try:
            out["mu"] = check_mu("mu", mu)
        except ConfigError:
            raise fmu.error(m["mu"], "must be > 0 and <= 3 (a friction coefficient)") from None
    if "com_offset" in m:
        fc = f / "com_offset"
        c = fc.mapping(m["com_offset"], required=("x", "y"))
        out["com_offset"] = (
            (fc / "x").number(c["x"], limit=100),
            (fc / "y").number(c["y"], limit=100),
        )
    if "com_height" in m:
        out["com_height"] = (f / "com_height").number(m["com_height"], nonnegative=True, maximum=10)
    if "rolling_resistance" in m:
        out["rolling_resistance"] = (f / "rolling_resistance").number(
            m["rolling_resistance"], nonnegative=True, maximum=1
        )
    return out


def check_section(section, field: Field) -> None:
    """Check a ``drivetrain:`` section's keys and values without building anything (what
    :func:`~omnikin.formats.robot_file.robot_from_mapping` does with it)."""
    _settings(section, field)


def drivetrain_from_mapping(
    robot, section, source: str = "<robot>", overrides=None, field: Field | None = None
):
    """A :class:`~omnikin.motors.drivetrain.Drivetrain` from a robot and the contents of its
    ``drivetrain:`` section (``None``: no section), with ``overrides`` (the same keys, already
    checked, e.g. from the command line) taking precedence.

    Raises
    ------
    ConfigError
        A value outside its range, an unknown key or motor, or no motor or mass at all.
    """
    from ..motors.battery import Battery
    from ..motors.dc_motor import DCMotor
    from ..motors.drivetrain import Drivetrain

    f = field or Field(source, "drivetrain")
    values = {} if section is None else _settings(section, f)
    values.update({k: v for k, v in (overrides or {}).items() if v is not None})
    for key in ("motor", "mass"):
        if key not in values:
            raise f.fail(
                f"missing {key!r}: give it in the robot file's drivetrain: section "
                f"or on the command line (--{key})"
            )
    battery = Battery(
        values.pop("battery_voltage", Battery().voltage),
        values.pop("battery_resistance", Battery().resistance),
    )
    motor = DCMotor.from_name(values.pop("motor"))
    try:
        return Drivetrain(robot, motor, battery=battery, **values)
    except ConfigError as exc:
        raise f.fail(exc.args[0]) from None


def load_drivetrain(path, overrides=None):
    """Read a robot file with its ``drivetrain:`` section (overridden key by key by
    ``overrides``) → ``(robot, drivetrain)``."""
    data = read_yaml(path)
    source = str(Path(path))
    robot = robot_from_mapping(data, source)
    section = data.get("drivetrain") if isinstance(data, Mapping) else None
    return robot, drivetrain_from_mapping(robot, section, source, overrides)


def check_overrides(overrides: dict, source: str = "command line") -> dict:
    """Command-line values checked as the file's would be (``--mass 120`` in lb says so)."""
    f = Field(source)
    given = {k: v for k, v in overrides.items() if v is not None}
    return _settings(given, f) if given else {}


__all__.append("check_overrides")
