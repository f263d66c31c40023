"""Every argument check of the library's entry points, in one place and one error style.

Each check takes the error class of the layer that calls it: geometry and kinematics inputs
raise :class:`~omnikin.errors.GeometryError`, run settings :class:`~omnikin.errors.SimulationError`
and files :class:`~omnikin.errors.ConfigError` (the file layer adds the file and field), so the
same bad value gives the same message everywhere: ``name = value: must be a number``, ``must be
a finite number``, ``must be > 0``, ``must be >= 0 and < 1`` …
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping, Set

import numpy as np

from .errors import GeometryError, SimulationError

__all__ = [
    "show",
    "describe",
    "printable",
    "real_array",
    "number",
    "finite_array",
    "finite_values",
    "finite_angles",
    "decimal_number",
    "unordered",
    "refuse_unordered",
    "apart",
]


def show(value) -> str:
    """``repr(value)``, cut to 60 characters, for messages (an integer of hundreds of digits is
    described by its size: Python refuses to print more than 4300 digits)."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 13_000:
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def describe(value) -> str:
    """``value`` for a message that refuses it as the wrong kind: numbers, booleans and null are
    shown (:func:`show`); text, lists and mappings only by their type and size, so a message
    never quotes what a file holds where a number or a list was expected.

    >>> describe("sk-live-0123456789")
    'a string of 18 characters'
    >>> describe({"user": "root"}), describe([1, 2]), describe(True), describe(1e400)
    ('a mapping of 1 key', 'a list of 2 entries', 'True', 'inf')
    """
    if value is None or isinstance(value, (bool, int, float, np.bool_, np.integer, np.floating)):
        return show(value)
    if isinstance(value, (str, bytes)):
        return (
            f"a {'string' if isinstance(value, str) else 'byte string'} of {len(value)} "
            f"character{'' if len(value) == 1 else 's'}"
        )
    if isinstance(value, Mapping):
        return f"a mapping of {len(value)} key{'' if len(value) == 1 else 's'}"
    if isinstance(value, Set):
        return f"a set of {len(value)} entr{'y' if len(value) == 1 else 'ies'}"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)} entr{'y' if len(value) == 1 else 'ies'}"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if isinstance(value, Iterator):
        return f"a {type(value).__name__} (an iterator)"
    return f"a {type(value).__name__} object"


#: Collections that are never read as a vector: their order is not the caller's (a mapping's
#: keys, a set's hash order) or they are used up by reading (an iterator, a generator).  Text is
#: refused as "not real numbers" by every check below.
_UNORDERED = (Mapping, Set, Iterator)


def unordered(value) -> str | None:
    """Why ``value`` cannot stand for a vector, or ``None`` if it may: a mapping would be read by
    its keys (``{0: 1, 1: 2, 2: 3}`` as (0, 1, 2)), a set in hash order, and an iterator (a
    generator) has no length and is consumed by the first look.

    >>> unordered({0: 1.0, 1: 2.0, 2: 3.0})
    'a mapping is not a vector: pass a list, tuple or array'
    >>> unordered([1.0, 2.0]) is None
    True
    """
    if isinstance(value, _UNORDERED):
        kind = (
            "a mapping"
            if isinstance(value, Mapping)
            else "a set"
            if isinstance(value, Set)
            else "an iterator"
        )
        return f"{kind} is not a vector: pass a list, tuple or array"
    return None


def refuse_unordered(
    name: str,
    value,
    expected: str = "must be an array of real numbers",
    *,
    error: type[Exception] = GeometryError,
):
    """``value`` unchanged, or ``error`` naming ``name``, the kind and size of ``value`` (never
    its contents) and ``expected`` if it is a mapping, a set or an iterator (:func:`unordered`).

    >>> refuse_unordered("velocity", {0: 1.0, 1: 2.0, 2: 3.0})
    Traceback (most recent call last):
    ...
    omnikin.errors.GeometryError: velocity = a mapping of 3 keys: must be an array of real numbers (a mapping is not a vector: pass a list, tuple or array)
    """
    why = unordered(value)
    if why is not None:
        raise error(f"{name} = {describe(value)}: {expected} ({why})")
    return value


#: Scalars that are numbers to numpy but not real values here.
_NOT_REAL = (bool, np.bool_, complex, np.complexfloating)


def printable(text) -> str:
    r"""``str(text)`` with every non-printable character (terminal escapes, newlines, bidi
    controls) escaped as ``\x1b``, ``\n``, ``\u202e``: safe to print in a message.

    >>> printable("run\x1b[2J.csv")
    'run\\x1b[2J.csv'
    """
    text = str(text)
    return (
        text
        if text.isprintable()
        else "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    )


#: A number as text, the one syntax accepted wherever a number is read from text (command-line
#: options, CSV cells): ASCII digits, one optional dot and exponent; ``inf`` and ``nan`` are
#: recognised so that the caller can refuse them as not finite.  Python's ``float`` also takes
#: ``1_000``, ``0.2_5``, non-ASCII digits (``"١٢"``) and inner spaces of other kinds: never here.
_DECIMAL_TEXT = re.compile(
    r"[-+]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
    r"|inf|infinity|nan)",
    re.IGNORECASE,
)


def decimal_number(text, *, named: bool = True) -> float:
    """``text`` (a ``str``) as a float if it is written as a plain decimal number: ``12``,
    ``-0.5``, ``.5``, ``1e-3`` (surrounding spaces ignored); ``inf``/``nan`` give the non-finite
    floats, for the caller to refuse (with ``named=False`` they are not numbers).  Raises ``ValueError`` with the reason otherwise —
    ``1_000`` and ``0.2_5`` (which ``float`` accepts), ``0x10``, ``١٢``.

    >>> decimal_number(" 2.5e3 ")
    2500.0
    >>> decimal_number("1_000")
    Traceback (most recent call last):
    ...
    ValueError: '_' in a number is not accepted (write 1000, not 1_000)
    """
    if not isinstance(text, str):
        raise ValueError(f"expected text, got {describe(text)}")
    core = text.strip(" \t")
    if _DECIMAL_TEXT.fullmatch(core) and (named or not core.strip("+-").isalpha()):
        return float(core)
    if "_" in core and _DECIMAL_TEXT.fullmatch(core.replace("_", "")):
        raise ValueError("'_' in a number is not accepted (write 1000, not 1_000)")
    raise ValueError(
        "not a decimal number (digits, an optional '.', an optional exponent like e-3)"
    )


def number(
    name: str,
    value,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = True,
    high_open: bool = True,
    error: type[Exception] = SimulationError,
) -> float:
    """``value`` as a finite float, optionally within (low, high) — each end open unless
    ``low_open``/``high_open`` is False.  Text and booleans are refused.  Messages:
    ``must be a number``, ``must be a finite number``, ``must be > 0 and <= 1`` …

    >>> number("dt", 0.01, low=0.0)
    0.01
    >>> number("gain", -1, low=0.0)
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: gain = -1: must be > 0
    """
    if isinstance(value, (str, bytes, bool, np.bool_, complex, np.complexfloating)):
        raise error(f"{name} = {show(value)}: must be a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} = {show(value)}: must be a number") from None
    if not math.isfinite(v):
        raise error(f"{name} = {show(value)}: must be a finite number")
    bad_low = low is not None and (v <= low if low_open else v < low)
    bad_high = high is not None and (v >= high if high_open else v > high)
    if bad_low or bad_high:
        lo = "" if low is None else f"{'>' if low_open else '>='} {low:g}"
        hi = "" if high is None else f"{'<' if high_open else '<='} {high:g}"
        raise error(f"{name} = {show(value)}: must be {' and '.join(x for x in (lo, hi) if x)}")
    return v


def flag(name: str, value, *, error: type[Exception] = SimulationError) -> bool:
    """``value`` as a bool: only ``True``/``False`` (or numpy booleans); ``"False"``, ``0`` and
    ``None`` are refused, since ``bool("False")`` is true.

    >>> flag("anti_windup", "False")
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: anti_windup = 'False': must be True or False
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise error(f"{name} = {show(value)}: must be True or False")


def finite_array(
    name: str,
    value,
    size: int | None,
    what: str,
    *,
    axis: int = -1,
    error: type[Exception] = GeometryError,
) -> np.ndarray:
    """``value`` as a finite float array whose ``axis`` has length ``size`` (any length ≥ 1 for
    ``None``); ``what`` names one entry along that axis (``"wheel of the robot"``).  Mappings,
    sets, text and iterators are refused by their kind (:func:`unordered`)."""
    refuse_unordered(name, value, error=error)
    a = _reals(value)
    if a is None:
        raise error(f"{name} = {show(value)}: must be an array of real numbers")
    if a.ndim == 0 or not -a.ndim <= axis < a.ndim or (size is not None and a.shape[axis] != size):
        n = "n" if size is None else size
        expected = f"(..., {n})" if axis == -1 else f"length {n} along axis {axis}"
        raise error(f"{name} has shape {a.shape}: expected {expected}, one entry per {what}")
    if not np.all(np.isfinite(a)):
        raise error(f"{name} = {show(value)}: entries must be finite")
    return a


def real_array(value) -> np.ndarray | None:
    """``value`` as a float array if it holds only real numbers, else ``None`` (text, booleans
    — ``np.True_`` too —, complex numbers and mappings are never converted).

    >>> real_array([1, 2.5]), real_array([1j, 0]), real_array({"x": 1})
    (array([1. , 2.5]), None, None)
    """
    return _reals(value)


def _reals(value) -> np.ndarray | None:
    """``value`` as a float array if it holds only real numbers: text, booleans (``np.True_``
    too), complex numbers, mappings, sets and iterators are refused (None), never converted."""
    if isinstance(value, _UNORDERED + _NOT_REAL + (str, bytes)):
        return None
    try:
        raw = np.asarray(value)
        listed = isinstance(value, (list, tuple))  # [np.True_, 0, 0] becomes int64 here
        items = np.asarray(value, dtype=object).ravel().tolist() if listed else None
    except (TypeError, ValueError):
        return None
    if raw.dtype.kind == "O" or listed:
        items = raw.ravel().tolist() if items is None else items
        if any(isinstance(x, _UNORDERED + _NOT_REAL + (str, bytes)) for x in items):
            return None
    elif raw.dtype.kind not in "iuf":
        return None
    try:
        return np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        return None


def finite_values(
    name: str, value, what: str, unit: str, *, error: type[Exception] = GeometryError
) -> np.ndarray:
    """``value`` (a number or an array of any shape) as finite floats; text, booleans and
    complex numbers are refused, and so are mappings, sets and iterators (:func:`unordered`).
    ``what`` names one value (``"an angle"``), ``unit`` its unit."""
    refuse_unordered(name, value, f"must be {what} in {unit}", error=error)
    try:
        a = (
            None
            if isinstance(value, (str, bytes, bool, np.bool_, complex, np.complexfloating))
            else np.asarray(value)
        )
    except (TypeError, ValueError):
        a = None
    if a is not None and a.dtype.kind not in "iuf":
        try:
            a = None if a.dtype.kind in "cbSUV" else a.astype(float)
        except (TypeError, ValueError):
            a = None
    if a is None:
        raise error(f"{name} = {show(value)}: must be {what} in {unit}")
    a = a.astype(float, copy=False)
    if not np.all(np.isfinite(a)):
        raise error(f"{name} = {show(value)}: must be finite ({unit})")
    return a


def finite_angles(name: str, value, *, error: type[Exception] = GeometryError) -> np.ndarray:
    """``value`` as a finite float array of angles [rad] (text and booleans refused)."""
    return finite_values(name, value, "an angle", "radians", error=error)


def apart(values, target=None, start: int = 6) -> list[str]:
    """``values`` printed with the fewest significant digits (``start`` to 15) at which values that
    differ (from each other and from ``target``) print differently: a refusal never shows
    numbers that look equal.

    >>> apart([60.00000000001], 60.0), apart([60.0002], 60.0)
    (['60'], ['60.0002'])
    """
    vals = [float(v) for v in values] + ([float(target)] if target is not None else [])
    size = max(max(abs(v) for v in vals), 1e-300)
    for digits in range(start, 16):
        text = [f"{v:.{digits}g}" for v in vals]
        # values that differ by more than rounding noise (1e-12 of the largest) must print apart
        if all(
            a != b or abs(u - v) <= 1e-12 * size
            for u, a in zip(vals, text)
            for v, b in zip(vals, text)
        ):
            break
    return text[: len(values)]
