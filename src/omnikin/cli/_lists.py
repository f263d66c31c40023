"""Numbers on the command line: one number (``--vx 0.5``), comma-separated lists
(``--wheel-speeds 1,2,3``), and the check that what a command prints from them is finite."""

from __future__ import annotations

import math
import re

import click
import numpy as np

from .._checks import decimal_number, printable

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
            v = decimal_number(p)
        except ValueError as exc:
            raise click.BadParameter(
                f"entry {i + 1} ({printable(p[:20])!r}) is not a number: {exc}", param_hint=option
            ) from None
        if not math.isfinite(v):
            raise click.BadParameter(
                f"entry {i + 1} ({p[:20]!r}) must be finite", param_hint=option
            )
        out.append(v)
    return out


def scalar_or_list(text: str, option: str):
    """One number, or one per wheel: a float or a list of floats."""
    values = number_list(text, option)
    return values[0] if len(values) == 1 else values


class Number(click.ParamType):
    """A click option type for one number written in decimal (``2.5``, ``-1e-3``): unlike
    ``type=float`` it refuses ``1_000``, ``0.2_5`` and non-ASCII digits, which ``float`` reads.
    ``low``/``high`` bound it (inclusive), as ``click.FloatRange`` does."""

    name = "float"

    def __init__(self, low: float | None = None, high: float | None = None) -> None:
        self.low, self.high = low, high

    def convert(self, value, param, ctx):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            v = float(value)
        else:
            try:
                v = decimal_number(str(value))
            except ValueError as exc:
                self.fail(f"{printable(str(value)[:20])!r} is not a number: {exc}", param, ctx)
        bounded = self.low is not None or self.high is not None
        if bounded and not math.isfinite(v):
            self.fail(f"{v!r}: must be a finite number", param, ctx)
        if (self.low is not None and v < self.low) or (self.high is not None and v > self.high):
            lo = "" if self.low is None else f">= {self.low:g}"
            hi = "" if self.high is None else f"<= {self.high:g}"
            self.fail(
                f"{v:g} is not in the range {' and '.join(x for x in (lo, hi) if x)}", param, ctx
            )
        return v


#: ``type=NUMBER`` for an option taking one decimal number.
NUMBER = Number()

_WHOLE = re.compile(r"[-+]?[0-9]{1,30}")


class Whole(click.ParamType):
    """A click option type for a whole number in decimal digits, within [low, high]: unlike
    ``type=int``/``click.IntRange`` it refuses ``1_000`` and non-ASCII digits."""

    name = "integer"

    def __init__(self, low: int | None = None, high: int | None = None) -> None:
        self.low, self.high = low, high

    def convert(self, value, param, ctx):
        if isinstance(value, int) and not isinstance(value, bool):
            v = value
        else:
            text = str(value).strip(" \t")
            if not _WHOLE.fullmatch(text):
                why = (
                    "'_' in a number is not accepted"
                    if "_" in text
                    else "must be a whole number in decimal digits"
                )
                self.fail(f"{printable(text[:20])!r}: {why}", param, ctx)
            v = int(text)
        if (self.low is not None and v < self.low) or (self.high is not None and v > self.high):
            lo = "" if self.low is None else f">= {self.low}"
            hi = "" if self.high is None else f"<= {self.high}"
            self.fail(
                f"{v} is not in the range {' and '.join(x for x in (lo, hi) if x)}", param, ctx
            )
        return v


def refuse_overflow(options: str, results: dict) -> None:
    """A usage error naming ``options`` if any of ``results`` (what → array or number) is not
    finite: finite inputs whose results overflow the floating-point range (``ik --vx 1e308``)
    are refused rather than printed as ``inf`` or ``nan``."""
    for what, value in results.items():
        if not np.all(np.isfinite(np.asarray(value, dtype=float))):
            raise click.BadParameter(
                f"the {what} overflow the floating-point range (beyond "
                f"1.8e308): give smaller values",
                param_hint=options,
            )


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
            v = decimal_number(number) * units[unit]
        except ValueError:
            raise click.BadParameter(
                f"entry {i + 1} ({p[:20]!r}) is not {what}: give a number in "
                f"{', '.join(u for u in units if u)} ({example}); a bare number is "
                f"{next(u for u in units if u)}",
                param_hint=option,
            ) from None
        if not math.isfinite(v):
            raise click.BadParameter(
                f"entry {i + 1} ({p[:20]!r}) must be finite", param_hint=option
            )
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
    values = quantity_list(
        text, option, ACCELERATION_UNITS, "a wheel acceleration", "300 or 3000rpm/s"
    )
    return values[0] if len(values) == 1 else values
