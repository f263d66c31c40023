"""Checks for values read from files: one error style, naming the file, field, value and what was
expected (``robot.yaml: wheels[2].radius = -0.05: must be > 0``)."""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Mapping
from typing import Literal, overload

from .._checks import describe, printable, show
from ..errors import ConfigError

__all__ = ["Field"]


#: A wrong choice is quoted only if it looks like a mistyped name (``rk4``, ``five_omni``):
#: lowercase letters, digits and ``_``, at most 16 — anything else is described by its length.
_CHOICE_LIKE = re.compile(r"[a-z0-9_]{1,16}")


class Field:
    """A place in a parsed file: the file name and the path to a value inside it."""

    __slots__ = ("source", "path")

    def __init__(self, source: str, path: str = "") -> None:
        self.source = printable(source)  # a file name may hold terminal escapes
        self.path = path

    def __truediv__(self, key) -> Field:
        if isinstance(key, int):
            return Field(self.source, f"{self.path}[{key}]")
        return Field(self.source, f"{self.path}.{key}" if self.path else str(key))

    def error(self, value, expected: str, *, quote: bool = False) -> ConfigError:
        """``file: path = value: expected``.  The value is quoted only when ``quote`` is set or
        the message is about a string's content (an expression's syntax: the field takes
        text), escaped and cut to 60 characters, or when it is a number, a boolean or null;
        text, lists and mappings are otherwise described by type and size (``a string of 24
        characters``), so nothing a file holds in the wrong place reaches a message."""
        # a string refused for what it says (an expression's error, not "must be ...": the
        # field takes text) is quoted, cut to 60 characters and escaped (show() is repr)
        quote = quote or isinstance(value, str) and not expected.startswith("must be")
        shown = show(value) if quote and isinstance(value, str) else describe(value)
        where = f"{self.path} = {shown}: " if self.path else ""
        return ConfigError(f"{self.source}: {where}{expected}")

    def fail(self, message: str) -> ConfigError:
        where = f"{self.path}: " if self.path else ""
        return ConfigError(f"{self.source}: {where}{message}")

    # ----------------------------------------------------------------------- shapes
    def mapping(self, value, *, required=(), optional=()) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.error(value, "must be a mapping (key: value)")
        allowed = set(required) | set(optional)
        for key in value:
            if not isinstance(key, str) or key not in allowed:
                # a key is shown as written only if it is short printable text (no escapes)
                shown = (
                    key
                    if isinstance(key, str) and key.isprintable() and len(key) <= 60
                    else show(key)
                )
                raise (self / shown).fail(
                    f"unknown key; expected one of: {', '.join(sorted(allowed))}"
                )
        for key in required:
            if key not in value:
                raise self.fail(f"missing required key {key!r}")
        return value

    def sequence(self, value, *, min_len: int = 0, max_len: int | None = None) -> list:
        if not isinstance(value, list):
            raise self.error(value, "must be a list")
        if len(value) < min_len:
            raise self.error(value, f"must have at least {min_len} entries, has {len(value)}")
        if max_len is not None and len(value) > max_len:
            raise self.fail(f"has {len(value)} entries; at most {max_len} are accepted")
        return value

    def number(
        self,
        value,
        *,
        positive: bool = False,
        nonnegative: bool = False,
        minimum: float | None = None,
        maximum: float | None = None,
        limit: float = 1e9,
    ) -> float:
        """A finite real number (YAML ``true`` is not a number); ``limit`` bounds |value|."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(value, "must be a number")
        try:
            v = float(value)
        except OverflowError:
            raise self.error(value, "must be a finite number of sensible size") from None
        if not math.isfinite(v):
            raise self.error(value, "must be a finite number")
        if abs(v) > limit:
            raise self.error(value, f"must be at most {limit:g} in magnitude")
        if positive and v <= 0:
            raise self.error(value, "must be > 0")
        if nonnegative and v < 0:
            raise self.error(value, "must be >= 0")
        if minimum is not None and v < minimum:
            raise self.error(value, f"must be >= {minimum:g}")
        if maximum is not None and v > maximum:
            raise self.error(value, f"must be <= {maximum:g}")
        return v

    def string(self, value, *, choices=None, max_len: int = 2000) -> str:
        if not isinstance(value, str):
            raise self.error(value, "must be a string")
        if len(value) > max_len:
            raise self.fail(f"string of {len(value)} characters; at most {max_len} are accepted")
        if not value.isprintable():  # terminal escapes, newlines, lone surrogates
            raise self.error(value, "must be printable text (no control characters)", quote=True)
        if choices is not None and value not in choices:  # a typo is answered, not quoted
            close = difflib.get_close_matches(value, choices, n=1, cutoff=0.75)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise self.error(
                value,
                f"must be one of: {', '.join(choices)}{hint}",
                quote=bool(_CHOICE_LIKE.fullmatch(value)),
            )
        return value

    def boolean(self, value) -> bool:
        if not isinstance(value, bool):
            raise self.error(value, "must be true or false")
        return value

    @overload
    def angle(
        self,
        mapping: Mapping,
        base: str,
        *,
        required: Literal[True] = True,
        default: float | None = None,
    ) -> float: ...
    @overload
    def angle(
        self, mapping: Mapping, base: str, *, required: bool = True, default: float
    ) -> float: ...
    @overload
    def angle(
        self, mapping: Mapping, base: str, *, required: bool = True, default: None = None
    ) -> float | None: ...
    def angle(
        self, mapping: Mapping, base: str, *, required: bool = True, default: float | None = None
    ) -> float | None:
        """Exactly one of ``{base}_deg`` / ``{base}_rad``; returns radians."""
        keys = [k for k in (f"{base}_deg", f"{base}_rad") if k in mapping]
        if len(keys) > 1:
            raise self.fail(f"give {base}_deg or {base}_rad, not both")
        if not keys:
            if required:
                raise self.fail(f"missing required key {base}_deg (or {base}_rad)")
            return default
        v = (self / keys[0]).number(mapping[keys[0]], limit=1e6)
        if keys[0].endswith("_deg"):
            return math.radians(v)
        from .plausibility import check_radians  # a unit slip (theta_rad: 90) warns

        check_radians(self / keys[0], v, base)
        return v

    def pose(self, value) -> tuple[float, float, float]:
        """A pose mapping ``{x, y, theta_deg | theta_rad}`` in metres and an angle."""
        m = self.mapping(value, required=("x", "y"), optional=("theta_deg", "theta_rad"))
        theta = self.angle(m, "theta", required=False, default=0.0)
        return ((self / "x").number(m["x"]), (self / "y").number(m["y"]), theta)
