"""The motors users have, by name: data-sheet numbers and where they come from.

FRC motors carry the numbers of WPILib's ``DCMotor`` factories (allwpilib
``wpimath/src/main/native/include/wpi/math/system/DCMotor.hpp``, which cites the vendors' pages
below), so that ``DCMotor.from_name("kraken-x60")`` equals
``wpimath.system.plant.DCMotor.krakenX60(1)`` to the last bit.  Hobby gear motors carry their
vendors' data-sheet numbers at the gearbox output shaft (the gearbox is then already inside
the "motor": use ``gearing: 1`` unless there is a further reduction).

Speeds are given as on the data sheets, in rpm, and converted as rpm·2π/60 (WPILib's
conversion gives the same double).  Torques in kg·cm are converted with g = 9.80665 m/s².
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass

from ..errors import ConfigError

__all__ = ["KGF_CM", "MOTORS", "MotorSpec", "motor_names", "motor_spec"]

#: A refused name is quoted only if it looks like a motor name.
_NAME_LIKE = re.compile(r"[A-Za-z0-9 _.-]{1,24}")

#: One kilogram-force centimetre in newton metres.
KGF_CM = 9.80665e-2


@dataclass(frozen=True, slots=True)
class MotorSpec:
    """One catalogue entry: the data-sheet numbers at ``nominal_voltage``, SI units."""

    name: str
    nominal_voltage: float  # V
    stall_torque: float  # N·m
    stall_current: float  # A
    free_current: float  # A
    free_speed_rpm: float  # rpm, as on the data sheet
    source: str
    wpilib: str | None = None  # the robotpy-wpimath factory with the same numbers

    @property
    def free_speed(self) -> float:
        """ω_free [rad/s]."""
        return self.free_speed_rpm * 2 * math.pi / 60


_CTRE_DYNO = "CTR Electronics dynamometer data, motors.ctr-electronics.com/dyno (WPILib)"
_GOBILDA = (
    "goBILDA 5203 Series Yellow Jacket planetary gear motor {sku} product page "
    "(12 V, RS-555 motor; output shaft)"
)

_ENTRIES = (
    # name, V, stall torque N·m, stall A, free A, free rpm, source, robotpy factory
    ("cim", 12, 2.42, 133, 2.7, 5310, "VEX/AndyMark CIM data sheet (WPILib)", "CIM"),
    ("mini-cim", 12, 1.41, 89, 3, 5840, "VEX MiniCIM data sheet (WPILib)", "miniCIM"),
    ("775pro", 12, 0.71, 134, 0.7, 18730, "VEX 775pro data sheet (WPILib)", "vex775Pro"),
    ("bag", 12, 0.43, 53, 1.8, 13180, "VEX BAG motor data sheet (WPILib)", "bag"),
    (
        "andymark-rs775-125",
        12,
        0.28,
        18,
        1.6,
        5800,
        "AndyMark RS775-125 data sheet (WPILib)",
        "RS775_125",
    ),
    (
        "banebots-rs775",
        12,
        0.72,
        97,
        2.7,
        13050,
        "BaneBots RS-775 data sheet (WPILib)",
        "banebotsRS775",
    ),
    (
        "andymark-9015",
        12,
        0.36,
        71,
        3.7,
        14270,
        "AndyMark 9015 data sheet (WPILib)",
        "andymark9015",
    ),
    (
        "banebots-rs550",
        12,
        0.38,
        84,
        0.4,
        19000,
        "BaneBots RS-550 data sheet (WPILib)",
        "banebotsRS550",
    ),
    ("neo", 12, 2.6, 105, 1.8, 5676, "REV Robotics NEO (REV-21-1650) data sheet (WPILib)", "NEO"),
    (
        "neo-550",
        12,
        0.97,
        100,
        1.4,
        11000,
        "REV Robotics NEO 550 (REV-21-1651) data sheet (WPILib)",
        "NEO550",
    ),
    (
        "neo-vortex",
        12,
        3.60,
        211,
        3.615,
        6784,
        "REV Robotics NEO Vortex, revrobotics.com/next-generation-spark-neo (WPILib)",
        "neoVortex",
    ),
    (
        "falcon-500",
        12,
        4.69,
        257,
        1.5,
        6380,
        "CTR Electronics Falcon 500 (Talon FX) data sheet (WPILib)",
        "falcon500",
    ),
    (
        "falcon-500-foc",
        12,
        5.84,
        304,
        1.5,
        6080,
        "store.ctr-electronics.com/falcon-500-powered-by-talon-fx (FOC) (WPILib)",
        "falcon500FOC",
    ),
    (
        "kraken-x60",
        12,
        7.09,
        366,
        2,
        6000,
        "store.ctr-electronics.com/announcing-kraken-x60 (WPILib)",
        "krakenX60",
    ),
    (
        "kraken-x60-foc",
        12,
        9.37,
        483,
        2,
        5800,
        "store.ctr-electronics.com/announcing-kraken-x60 (FOC) (WPILib)",
        "krakenX60FOC",
    ),
    ("kraken-x44", 12, 4.11, 279, 2, 7758, _CTRE_DYNO, "krakenX44"),
    ("kraken-x44-foc", 12, 5.01, 329, 2, 7368, _CTRE_DYNO + " (FOC)", "krakenX44FOC"),
    ("minion", 12, 3.17, 211, 2, 7704, _CTRE_DYNO, "minion"),
    (
        "romi",
        4.5,
        0.1765,
        1.25,
        0.13,
        150,
        "Pololu 1520 (Romi / TI-RSLK MAX gear motor), pololu.com/product/1520/specs (WPILib)",
        "romiBuiltIn",
    ),
    # hobby gear motors: numbers at the gearbox output, 12 V
    (
        "gobilda-5203-1150",
        12,
        7.9 * KGF_CM,
        9.2,
        0.25,
        1150,
        _GOBILDA.format(sku="5203-2402-0005 (5.2:1, 1150 rpm, 7.9 kg·cm, 9.2 A, 0.25 A)"),
        None,
    ),
    (
        "gobilda-5203-435",
        12,
        18.7 * KGF_CM,
        9.2,
        0.25,
        435,
        _GOBILDA.format(sku="5203-2402-0014 (13.7:1, 435 rpm, 18.7 kg·cm, 9.2 A, 0.25 A)"),
        None,
    ),
    (
        "gobilda-5203-312",
        12,
        24.3 * KGF_CM,
        9.2,
        0.25,
        312,
        _GOBILDA.format(sku="5203-2402-0019 (19.2:1, 312 rpm, 24.3 kg·cm, 9.2 A, 0.25 A)"),
        None,
    ),
    (
        "gobilda-5203-223",
        12,
        38.0 * KGF_CM,
        9.2,
        0.25,
        223,
        _GOBILDA.format(sku="5203-2402-0027 (26.9:1, 223 rpm, 38.0 kg·cm, 9.2 A, 0.25 A)"),
        None,
    ),
)

#: name → :class:`MotorSpec`, in the order above.
MOTORS = {
    e[0]: MotorSpec(
        e[0], float(e[1]), float(e[2]), float(e[3]), float(e[4]), float(e[5]), e[6], e[7]
    )
    for e in _ENTRIES
}

#: Other spellings users type (WPILib's own factory names in lower case among them).
_ALIASES = {
    "minicim": "mini-cim",
    "vex775pro": "775pro",
    "vex-775pro": "775pro",
    "neo550": "neo-550",
    "neovortex": "neo-vortex",
    "vortex": "neo-vortex",
    "falcon500": "falcon-500",
    "falcon500foc": "falcon-500-foc",
    "krakenx60": "kraken-x60",
    "krakenx60foc": "kraken-x60-foc",
    "krakenx44": "kraken-x44",
    "krakenx44foc": "kraken-x44-foc",
    "romibuiltin": "romi",
    "rs775-125": "andymark-rs775-125",
}


def motor_names() -> tuple[str, ...]:
    """Every catalogue name, in catalogue order."""
    return tuple(MOTORS)


def motor_spec(name) -> MotorSpec:
    """The catalogue entry of ``name`` (case and ``_``/``-`` are ignored).

    Raises
    ------
    ConfigError
        An unknown name: the message lists the known ones (and the closest, if any).
    """
    if not isinstance(name, str):
        raise ConfigError(
            f"motor = {type(name).__name__}: must be a motor name (one of {', '.join(MOTORS)})"
        )
    key = name.strip().lower().replace("_", "-").replace(" ", "-")
    key = _ALIASES.get(key.replace("-", ""), _ALIASES.get(key, key))
    if key in MOTORS:
        return MOTORS[key]
    close = difflib.get_close_matches(key, list(MOTORS), n=1, cutoff=0.7)
    hint = f" (did you mean {close[0]}?)" if close else ""
    # quoted only if it looks like a mistyped motor name: nothing else a file holds is echoed
    shown = repr(name) if _NAME_LIKE.fullmatch(name) else f"(a name of {len(name)} characters)"
    raise ConfigError(f"unknown motor {shown}{hint}; known motors: {', '.join(MOTORS)}")
