"""Request bodies read as JSON with bounds: UTF-8 only, bounded nesting, no huge integers, no
NaN or Infinity.

Python's :func:`json.loads` turns a 5000-digit integer into an error that advises calling
``sys.set_int_max_str_digits()`` (and a 4000-digit one into seconds of work per number), and
reads ``NaN``, ``Infinity`` and ``1e999`` as floats that are not numbers.  Here integers of more
than :data:`MAX_INTEGER_DIGITS` digits and every non-finite number are refused with a message
that names the field, in the words the file validators use:

>>> parse_request(b'{"duration": NaN}')
Traceback (most recent call last):
...
omnikin.errors.ConfigError: page: duration = nan: must be a finite number
>>> parse_request(b'{"robot": {"wheels": [{"x": ' + b"1" * 5000 + b'}]}}')
Traceback (most recent call last):
...
omnikin.errors.ConfigError: page: robot.wheels[0].x = an integer of 5000 digits: numbers on the page have at most 30 digits
"""

from __future__ import annotations

import json
import math
import re

from ..errors import ConfigError

__all__ = ["parse_request", "MAX_INTEGER_DIGITS"]

#: The most digits an integer in a request may have (every number the page sends is < 1e10).
MAX_INTEGER_DIGITS = 30
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,40}$")


class _Refused:
    """A number that parsed but is refused, kept in place until its field is known."""

    __slots__ = ("shown", "why")

    def __init__(self, shown: str, why: str):
        self.shown, self.why = shown, why


def _int(text: str):
    digits = len(text) - (text[0] == "-")
    if digits > MAX_INTEGER_DIGITS:
        return _Refused(
            f"an integer of {digits} digits",
            f"numbers on the page have at most {MAX_INTEGER_DIGITS} digits",
        )
    return int(text)


def _float(text: str):
    v = float(text)
    if not math.isfinite(v):
        return _Refused(
            f"a number of {len(text)} characters that overflows a float", "must be a finite number"
        )
    return v


def _constant(name: str):
    # shown as the validators show the float (``nan``, ``inf``, ``-inf``)
    return _Refused(repr(float(name)), "must be a finite number")


def _find(value, path: str):
    """The first refused number in ``value`` and its field path, or None (iterative: the
    nesting is already bounded by the parser, but no recursion is needed)."""
    stack = [(value, path)]
    while stack:
        v, p = stack.pop()
        if isinstance(v, _Refused):
            return v, p
        if isinstance(v, dict):
            items = [
                (val, f"{p}.{k}" if p else k)
                if isinstance(k, str) and _KEY.match(k)
                else (val, f"{p}[?]")
                for k, val in v.items()
            ]
            stack.extend(reversed(items))
        elif isinstance(v, list):
            stack.extend(reversed([(val, f"{p}[{i}]") for i, val in enumerate(v)]))
    return None


def parse_request(raw: bytes, source: str = "page", rename=None):
    """The JSON value of a request body; :class:`~omnikin.ConfigError` naming ``source`` (and
    the field, for a refused number) for anything else.  ``rename(path)`` gives the field's name
    as the endpoint's validators call it (the analysis names a robot's fields from the robot:
    ``wheels[0].x``, not ``robot.wheels[0].x``)."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{source}: the request is not UTF-8 text (invalid byte at offset {exc.start})"
        ) from None
    try:
        value = json.loads(text, parse_int=_int, parse_float=_float, parse_constant=_constant)
    except RecursionError:
        raise ConfigError(f"{source}: the request is nested too deeply") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(
            f"{source}: the request is not valid JSON ({exc.msg} at line "
            f"{exc.lineno}, column {exc.colno})"
        ) from None
    except ValueError:  # defensive: no other ValueError is expected here
        raise ConfigError(f"{source}: the request is not valid JSON") from None
    bad = _find(value, "")
    if bad is not None:
        refused, path = bad
        if rename is not None:
            path = rename(path)
        where = f"{path} = " if path else "the request is "
        raise ConfigError(f"{source}: {where}{refused.shown}: {refused.why}")
    return value
