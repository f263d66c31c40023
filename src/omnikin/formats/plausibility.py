"""Unit slips in robot and scenario files: values that are valid numbers but implausible in their
unit (a wheel radius of 76.2 m that was 76.2 mm, wheels 150 m from the centre, ``theta_rad: 90``).

A value implausible for its unit gives an :class:`~omnikin.errors.ImplausibleValueWarning` that
says what it would be in the likely unit; a value no wheeled robot can have is refused with a
:class:`~omnikin.errors.ConfigError`.  The functions take the file layer's field (anything with
``fail(message)`` and a printable ``source``/``path``, e.g. :class:`omnikin.formats.schema.Field`).
"""

from __future__ import annotations

import math
import warnings

from ..errors import ImplausibleValueWarning

__all__ = [
    "RADIUS_PLAUSIBLE",
    "RADIUS_ABSURD",
    "DISTANCE_PLAUSIBLE",
    "check_wheel_radius",
    "check_wheel_lengths",
    "check_radians",
    "likely_metres",
]

#: Wheel radii outside this range [m] warn (5 mm to 1 m covers hobby to industrial wheels).
RADIUS_PLAUSIBLE = (0.005, 1.0)
#: Wheel radii above this [m] are refused: no wheeled robot has them.
RADIUS_ABSURD = 100.0
#: Wheel centres farther than this from the body origin [m] warn.
DISTANCE_PLAUSIBLE = 5.0
#: Lengths typed in other units, and the typical metre value each kind is compared with.
_UNITS = (("millimetres", 1e-3), ("centimetres", 1e-2))


def likely_metres(value: float, plausible: tuple[float, float], typical: float):
    """``(unit name, value in metres)`` if ``value`` read as mm or cm lands in ``plausible`` (the
    reading closest to ``typical`` on a log scale), else ``None``.

    >>> likely_metres(76.2, (0.005, 1.0), 0.05)
    ('millimetres', 0.0762)
    >>> likely_metres(3.0, (0.005, 1.0), 0.05)
    ('centimetres', 0.03)
    """
    options = [
        (abs(math.log(value * f / typical)), unit, value * f)
        for unit, f in _UNITS
        if plausible[0] <= value * f <= plausible[1]
    ]
    if not options:
        return None
    _, unit, metres = min(options)
    return unit, float(f"{metres:.6g}")


def _warn(error) -> None:
    warnings.warn(error.args[0], ImplausibleValueWarning, stacklevel=4)


def _which(indices, n) -> str:
    return "every wheel" if len(indices) == n else ", ".join(f"W{i + 1}" for i in indices)


def check_wheel_radius(field, radius: float) -> float:
    """Refuse a radius above :data:`RADIUS_ABSURD` (no wheeled robot has one)."""
    if radius > RADIUS_ABSURD:
        raise field.error(
            radius, f"no wheel has a radius above {RADIUS_ABSURD:g} m (lengths are in metres)"
        )
    return radius


def check_wheel_lengths(field, radii, positions) -> None:
    """One warning for the radii outside :data:`RADIUS_PLAUSIBLE` and one for the wheel centres
    farther than :data:`DISTANCE_PLAUSIBLE` from the body origin, each naming the wheels and
    what the values would be in the likely unit.  ``field`` is the robot's place in its file.
    """
    n = len(radii)
    lo, hi = RADIUS_PLAUSIBLE
    big = [i for i, r in enumerate(radii) if r > hi]
    small = [i for i, r in enumerate(radii) if r < lo]
    for bad in (big, small):
        if not bad:
            continue
        r = float(radii[bad[0]])
        guess = likely_metres(r, RADIUS_PLAUSIBLE, 0.05) if r > hi else None
        hint = "" if guess is None else f"; in {guess[0]} {r:g} is {guess[1]:g} m"
        _warn(
            field.fail(
                f"wheel radius {r:g} m ({_which(bad, n)}) is implausible (expected "
                f"{lo:g} to {hi:g} m; lengths are in metres){hint}"
            )
        )
    dist = [math.hypot(x, y) for x, y in positions]
    far = [i for i, d in enumerate(dist) if d > DISTANCE_PLAUSIBLE]
    if far:
        j = max(far, key=lambda i: dist[i])
        d, (x, y) = dist[j], positions[j]
        guess = likely_metres(d, (0.01, DISTANCE_PLAUSIBLE), 0.3)
        hint = (
            ""
            if guess is None
            else f"; in {guess[0]} W{j + 1} would be at ({x * guess[1] / d:.6g}, "
            f"{y * guess[1] / d:.6g}) m"
        )
        _warn(
            field.fail(
                f"wheel centres up to {d:g} m from the body origin ({_which(far, n)}) "
                f"are implausible for a wheeled robot (lengths are in metres){hint}"
            )
        )


def check_radians(field, value: float, base: str) -> None:
    """Warn when an angle given in radians is more than a full turn (degrees typed as radians)."""
    if abs(value) > 2 * math.pi:
        _warn(
            field.error(
                value,
                f"{value:g} rad is {abs(value) / (2 * math.pi):.3g} turns; if "
                f"it is in degrees, write {base}_deg: {value:g} "
                f"({math.radians(value):.4g} rad)",
            )
        )
