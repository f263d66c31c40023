"""Parsing comma-separated numbers on the command line (``--wheel-speeds 1,2,3``)."""

from __future__ import annotations

import math

import click

#: The most values one list option accepts (robot files have at most 64 wheels).
MAX_VALUES = 1024


def number_list(text: str, option: str) -> list[float]:
    """``"1, 2.5,-3"`` → [1.0, 2.5, -3.0]; a bad entry is a usage error naming the option."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) > MAX_VALUES:
        raise click.BadParameter(f"{len(parts)} values: at most {MAX_VALUES}", param_hint=option)
    out = []
    for i, p in enumerate(parts):
        try:
            v = float(p)
        except ValueError:
            raise click.BadParameter(f"entry {i + 1} ({p[:20]!r}) is not a number",
                                     param_hint=option) from None
        if not math.isfinite(v):
            raise click.BadParameter(f"entry {i + 1} ({p!r}) must be finite", param_hint=option)
        out.append(v)
    return out


def scalar_or_list(text: str, option: str):
    """One number, or one per wheel: a float or a list of floats."""
    values = number_list(text, option)
    return values[0] if len(values) == 1 else values


#: Units a wheel speed may be given in on the command line → factor to rad/s (at the wheel).
SPEED_UNITS = {"": 1.0, "rad/s": 1.0, "rpm": 2.0 * math.pi / 60.0, "rps": 2.0 * math.pi}
#: The same for wheel accelerations → rad/s².
ACCELERATION_UNITS = {"": 1.0, "rad/s^2": 1.0, "rad/s2": 1.0, "rpm/s": 2.0 * math.pi / 60.0}


def quantity_list(text: str, option: str, units: dict, what: str, example: str) -> list[float]:
    """``"500rpm"``, ``"60"``, ``"60,55rpm,1rps"`` → values in SI (``units`` maps a suffix, case
    and spaces ignored, to its factor); a bad entry is a usage error naming the option."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) > MAX_VALUES:
        raise click.BadParameter(f"{len(parts)} values: at most {MAX_VALUES}", param_hint=option)
    out = []
    suffixes = sorted((u for u in units if u), key=len, reverse=True)
    for i, p in enumerate(parts):
        low = p.lower().replace(" ", "")
        unit = next((u for u in suffixes if low.endswith(u)), "")
        number = low[: len(low) - len(unit)] if unit else low
        try:
            if "_" in number:
                raise ValueError
            v = float(number) * units[unit]
        except ValueError:
            raise click.BadParameter(
                f"entry {i + 1} ({p[:20]!r}) is not {what}: give a number in "
                f"{', '.join(u for u in units if u)} ({example}); a bare number is "
                f"{next(u for u in units if u)}", param_hint=option) from None
        if not math.isfinite(v):
            raise click.BadParameter(f"entry {i + 1} ({p[:20]!r}) must be finite",
                                     param_hint=option)
        out.append(v)
    return out


def wheel_speed_limit(text: str, option: str = "--wheel-speed-limit"):
    """A wheel speed limit [rad/s] from ``60``, ``500rpm``, ``8.3rps`` or one per wheel.

    >>> round(wheel_speed_limit("500rpm"), 6)
    52.359878
    """
    values = quantity_list(text, option, SPEED_UNITS, "a wheel speed", "60 or 500rpm")
    return values[0] if len(values) == 1 else values


def wheel_acceleration_limit(text: str, option: str = "--wheel-acceleration-limit"):
    """A wheel acceleration limit [rad/s²] from ``300``, ``3000rpm/s`` or one per wheel."""
    values = quantity_list(text, option, ACCELERATION_UNITS, "a wheel acceleration",
                           "300 or 3000rpm/s")
    return values[0] if len(values) == 1 else values
