"""A recorded path as a target: samples (t, x, y, θ) from a CSV file, interpolated.

The file is UTF-8 text with the header ``t,x,y,theta`` (in that order; times in seconds, lengths
in metres, θ in radians) and one sample per line.  ``t`` must increase strictly.  x, y and θ are
joined by C² cubic splines in t (scipy ``CubicSpline``, not-a-knot ends) and the velocity is the
splines' derivative.  θ is unwrapped first (a recorded heading wrapped to (−π, π] jumps by 2π;
consecutive samples are taken to differ by less than π).  Before the first sample the target holds
the first pose, after the last the last one, at rest.

The reader is bounded: the path must be a regular file of at most :data:`MAX_CSV_BYTES` bytes and
:data:`MAX_SAMPLES` samples; cells are read as decimal numbers only.  Errors name the file and the
line, never the contents of a line that is not ours.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._arrays import readonly
from .._checks import decimal_number
from ..errors import ConfigError, SimulationError
from .._checks import show

__all__ = [
    "RecordedTarget",
    "read_recorded_csv",
    "parse_recorded_csv",
    "MAX_CSV_BYTES",
    "MAX_SAMPLES",
    "CSV_COLUMNS",
]

#: Recorded-path files larger than this are refused before they are read.
MAX_CSV_BYTES = 20_000_000
#: The most samples a recorded path may have.
MAX_SAMPLES = 500_000
#: The header of a recorded-path file.
CSV_COLUMNS = ("t", "x", "y", "theta")


def _read_text(path) -> tuple[str, str]:
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"path = {show(path)}: expected a file name")
    p = Path(path)
    try:
        if not p.is_file():
            raise ConfigError(f"{p}: not a regular file" if p.exists() else f"{p}: no such file")
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read: {exc.strerror or exc}") from None
    from ..files import read_regular  # checked again on the open file; recorded as read

    raw = read_regular(p, MAX_CSV_BYTES)
    try:
        return str(p), raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: not UTF-8 text (invalid byte at offset {exc.start})") from None


def read_recorded_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """(t (K,), pose (K, 3)) from a ``t,x,y,theta`` CSV file; raises :class:`~omnikin.ConfigError`."""
    name, text = _read_text(path)
    return parse_recorded_csv(text, name)


def parse_recorded_csv(text: str, name: str = "<recorded path>") -> tuple[np.ndarray, np.ndarray]:
    """(t (K,), pose (K, 3)) from the text of a ``t,x,y,theta`` CSV file (its contents, e.g. an
    upload); errors name ``name`` and the line.

    >>> t, pose = parse_recorded_csv("t,x,y,theta\\n0,0,0,0\\n1,2,0,0\\n")
    >>> t.tolist(), pose[1].tolist()
    ([0.0, 1.0], [2.0, 0.0, 0.0])
    """
    if len(text) > MAX_CSV_BYTES:
        raise ConfigError(f"{name}: larger than the limit of {MAX_CSV_BYTES} bytes")
    lines = text.splitlines()
    header = [c.strip() for c in lines[0].split(",")] if lines else []
    if tuple(header) != CSV_COLUMNS:
        raise ConfigError(
            f"{name}: line 1: expected the header {','.join(CSV_COLUMNS)} "
            f"(a recorded path: t [s], x [m], y [m], theta [rad])"
        )
    rows = []
    for lineno, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = [c.strip() for c in line.split(",")]
        if len(cells) != 4:
            raise ConfigError(
                f"{name}: line {lineno}: expected 4 values (t,x,y,theta), found {len(cells)}"
            )
        row = []
        for col, cell in zip(CSV_COLUMNS, cells):
            try:
                v = decimal_number(cell, named=False)
            except ValueError as exc:
                raise ConfigError(f"{name}: line {lineno}, column {col}: {exc}") from None
            if not math.isfinite(v) or abs(v) > 1e9:
                raise ConfigError(
                    f"{name}: line {lineno}, column {col}: must be a finite number "
                    f"of at most 1e9 in magnitude"
                )
            row.append(v)
        rows.append(row)
        if len(rows) > MAX_SAMPLES:
            raise ConfigError(f"{name}: more than {MAX_SAMPLES} samples")
    if len(rows) < 2:
        raise ConfigError(f"{name}: {len(rows)} sample(s): a recorded path needs at least 2")
    data = np.array(rows)
    t = data[:, 0]
    bad = np.diff(t) <= 0
    if bad.any():
        k = int(np.argmax(bad))
        # line numbers of the two samples, counting blank lines out
        lineno = [i for i, ln in enumerate(lines[1:], start=2) if ln.strip()]
        raise ConfigError(
            f"{name}: line {lineno[k + 1]}: t = {float(t[k + 1])!r} s does not "
            f"increase (previous sample t = {float(t[k])!r} s); times must "
            f"increase strictly"
        )
    return t, data[:, 1:]


@dataclass(frozen=True, eq=False)
class RecordedTarget:
    """A recorded path (t, x, y, θ) as a target for :func:`omnikin.simulate`.

    ``t`` (K,) [s] strictly increasing, ``pose`` (K, 3) world poses; θ is unwrapped.  Build from
    arrays or with :meth:`from_csv`.

    >>> target = RecordedTarget([0.0, 1.0, 2.0], [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    >>> pose, velocity = target.evaluate([0.5, 3.0])
    >>> pose[:, 0].round(12).tolist(), velocity[:, 0].round(12).tolist()
    ([0.5, 2.0], [1.0, 0.0])

    Attributes
    ----------
    t : ndarray, shape (K,)
        Sample times [s], increasing.
    pose : ndarray, shape (K, 3)
        The recorded poses (x, y, θ) [m, m, rad], θ continuous.
    """

    t: np.ndarray
    pose: np.ndarray
    source: str | None = None
    is_static: bool = False
    if TYPE_CHECKING:
        # set in __post_init__; declared for the type checker only, so that it is no field at
        # run time (not in fields(), asdict() or replace())
        _spline: Callable[..., np.ndarray] = field(init=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline

        try:
            t = np.asarray(self.t, dtype=float)
            p = np.asarray(self.pose, dtype=float)
        except (TypeError, ValueError):
            raise SimulationError("t and pose must be arrays of numbers") from None
        if t.ndim != 1 or t.size < 2 or p.shape != (t.size, 3):
            raise SimulationError(
                f"t has shape {t.shape} and pose {p.shape}: expected (K,) and (K, 3) with K >= 2"
            )
        bad = ~(np.isfinite(t) & np.all(np.isfinite(p), axis=1))
        if bad.any():
            raise SimulationError(f"sample {int(np.argmax(bad))} is not finite")
        dec = np.diff(t) <= 0
        if dec.any():
            k = int(np.argmax(dec)) + 1
            raise SimulationError(
                f"t[{k}] = {float(t[k])!r}: times must increase strictly "
                f"(t[{k - 1}] = {float(t[k - 1])!r})"
            )
        p = p.copy()
        p[:, 2] = np.unwrap(p[:, 2])
        object.__setattr__(self, "t", readonly(t, copy=True))
        object.__setattr__(self, "pose", readonly(p, copy=True))
        object.__setattr__(self, "_spline", CubicSpline(t, p, axis=0))

    @classmethod
    def from_csv(cls, path) -> RecordedTarget:
        """Read a ``t,x,y,theta`` file (see the module docs); :class:`~omnikin.ConfigError`."""
        t, pose = read_recorded_csv(path)
        return cls(t, pose, source=str(path))

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray]:
        """t (K,) [s] → (pose (K, 3), world velocity (K, 3)): the :class:`omnikin.Target` protocol."""
        try:
            q = None if isinstance(t, (str, bytes)) else np.atleast_1d(np.asarray(t, dtype=float))
        except (TypeError, ValueError):
            q = None
        if q is None or q.ndim != 1:
            raise SimulationError("t must be a 1-D array of times [s]")
        if not np.all(np.isfinite(q)):
            raise SimulationError(f"t[{int(np.argmax(~np.isfinite(q)))}]: times must be finite")
        tc = np.clip(q, self.t[0], self.t[-1])
        sp = self._spline
        inside = ((q >= self.t[0]) & (q <= self.t[-1]))[:, None]
        return sp(tc), np.where(inside, sp(tc, 1), 0.0)
