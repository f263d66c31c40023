"""omnikin's log CSV: a robot's wheel angles over time, with ground truth and a gyro if recorded.

The file is UTF-8 text, comma-separated, with one header row and one sample per row::

    t,angle_1,angle_2,angle_3,x_true,y_true,theta_true
    0.00,0.0,0.0,0.0,1.204,0.311,0.0213
    0.04,0.0123,-0.0061,0.0049,1.206,0.312,0.0215
    ...

Columns (any order; names exact, lower case):

``t``
    Time [s], strictly increasing.  Required.
``angle_1 … angle_n``
    Cumulative wheel angle [rad] of wheels W1 … Wn, the robot's wheel order, positive when the
    wheel drives its centre along +α_i (the robot file's convention).  Or instead:
``count_1 … count_n``
    Cumulative encoder counts; turned into angles by 2π·count / counts-per-revolution (one number
    for every wheel, or one per wheel), given by the caller (``--counts-per-revolution``) or the
    robot file's ``counts_per_revolution``.
``x_true, y_true, theta_true``
    Optional ground truth [m, m, rad]: the world pose of the tracked body (all three or none).
    ``theta_true`` may be wrapped to (−π, π]; it is unwrapped on reading.
``gyro_theta``, ``gyro_rate``
    Optional gyro heading [rad] (unwrapped on reading) and yaw rate [rad/s].
``speed_1 … speed_n``, ``voltage_1 … voltage_n``, ``current_1 … current_n``
    Optional wheel speeds [rad/s] as the motor controllers measure them, the voltage [V]
    each wheel's motors were commanded, held from the sample's time to the next, and the
    wheel's measured motor current [A] (summed over its motors, signed as its speed): what
    ``omnikin sysid`` fits k_S, k_V, k_A from; each family for every wheel or for none.
``steer_1 … steer_n``
    A swerve robot's module angles [rad] (its absolute steering encoders), counter-clockwise
    from the body x axis; ``angle_i`` is then module i's drive wheel, positive when it rolls
    its contact along the module's direction.  What ``omnikin odometry`` dead-reckons a swerve
    robot from.

Rows are counted from 1 at the first sample (the header is not a row; blank lines are skipped
and not counted).  Every cell is a decimal number; NaN and infinities are refused.  Reading is
bounded (:data:`MAX_LOG_BYTES`, :data:`MAX_LOG_ROWS`) and vectorised (numpy's C parser), so a
log of millions of samples reads in seconds.  Errors are one line naming the file, the row or
column and what was expected, never a cell's contents.

>>> import numpy as np, tempfile, os
>>> log = WheelLog(t=np.array([0.0, 0.1, 0.2]), angles=np.zeros((3, 3)), source="demo")
>>> log.n_wheels, len(log), log.truth is None
(3, 3, True)
>>> path = os.path.join(tempfile.mkdtemp(), "run.csv")
>>> _ = write_log(path, log)
>>> read_log(path, n_wheels=3).angles.shape
(3, 3)
"""

from __future__ import annotations

import io
import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .._arrays import readonly
from .._checks import printable, show
from ..errors import ConfigError
from ..files import atomic_path, open_regular

__all__ = [
    "WheelLog",
    "read_log",
    "write_log",
    "write_table",
    "log_columns",
    "counts_to_angles",
    "MAX_LOG_BYTES",
    "MAX_LOG_ROWS",
    "MAX_LOG_WHEELS",
    "TRUTH_COLUMNS",
]

#: Log files larger than this are refused before they are read (10 million rows of 8 columns).
MAX_LOG_BYTES = 2_000_000_000
#: The most samples a log may have.
MAX_LOG_ROWS = 10_000_000
#: The most wheel columns a log may have (robot files allow 64 wheels).
MAX_LOG_WHEELS = 64
#: The ground-truth columns, in order.
TRUTH_COLUMNS = ("x_true", "y_true", "theta_true")
GYRO_COLUMNS = ("gyro_theta", "gyro_rate")
#: Optional per-wheel columns <name>_1 .. <name>_n → WheelLog field.
WHEEL_EXTRA = {
    "speed": "speeds",
    "voltage": "voltages",
    "current": "currents",
    "steer": "steering",
}
_EXTRA_COLUMN = re.compile(r"^(speed|voltage|current|steer)_([1-9][0-9]{0,2})$")
_WHEEL_COLUMN = re.compile(r"^(angle|count)_([1-9][0-9]{0,2})$")
_CONVERT = re.compile(r"at row (\d+), column (\d+)")
_CHANGED = re.compile(r"changed from (\d+) to (\d+) at row (\d+)")


def _vector(source: str, name: str, value, shape) -> np.ndarray:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(
            f"{source}: {name} = {show(value)}: must be an array of numbers"
        ) from None
    if a.shape != shape:
        raise ConfigError(f"{source}: {name} has shape {a.shape}: expected {shape}")
    return a


def _first_bad(mask: np.ndarray) -> int:
    return int(np.argmax(mask.reshape(mask.shape[0], -1).any(axis=1)))


@dataclass(frozen=True, eq=False)
class WheelLog:
    """A robot's wheel angles over time, with optional ground truth and gyro (read-only arrays).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], strictly increasing, N ≥ 2.
    angles : array_like, shape (N, n)
        Cumulative wheel angles [rad] in the robot's wheel order, positive along +α_i.
    truth : array_like, shape (N, 3), optional
        Ground truth (x_true, y_true, theta_true) [m, m, rad], θ unwrapped.
    gyro_theta : array_like, shape (N,), optional
        Gyro heading [rad], unwrapped.
    gyro_rate : array_like, shape (N,), optional
        Gyro yaw rate [rad/s].
    speeds : array_like, shape (N, n), optional
        Measured wheel speeds [rad/s] (columns ``speed_<i>``).
    voltages : array_like, shape (N, n), optional
        Commanded wheel motor voltages [V], held until the next sample (``voltage_<i>``).
    currents : array_like, shape (N, n), optional
        Measured motor current of each wheel [A], the sum over the wheel's motors, signed as the
        wheel's speed (``current_<i>``).
    steering : array_like, shape (N, n), optional
        A swerve robot's module angles [rad] (``steer_<i>``).
    source : str
        Where the log came from (a file name), for messages.

    Raises
    ------
    ConfigError
        Wrong shapes, non-finite values or times that do not increase strictly; the message
        names ``source``, the column and the row (counted from 1).

    Examples
    --------
    >>> log = WheelLog(t=[0.0, 1.0], angles=[[0, 0, 0], [1, 2, 3]])
    >>> log.angle_increments().tolist()
    [[1.0, 2.0, 3.0]]
    """

    t: np.ndarray
    angles: np.ndarray
    truth: np.ndarray | None = None
    gyro_theta: np.ndarray | None = None
    gyro_rate: np.ndarray | None = None
    source: str = "<log>"
    speeds: np.ndarray | None = None
    voltages: np.ndarray | None = None
    currents: np.ndarray | None = None
    steering: np.ndarray | None = None

    def __post_init__(self) -> None:
        src = printable(self.source)
        object.__setattr__(self, "source", src)
        t = (
            np.array(self.t, dtype=float)
            if not isinstance(self.t, np.ndarray)
            else self.t.astype(float, copy=True)
        )
        if t.ndim != 1 or t.shape[0] < 2:
            raise ConfigError(f"{src}: t has shape {t.shape}: expected (N,) with N >= 2 samples")
        n = t.shape[0]
        if n > MAX_LOG_ROWS:
            raise ConfigError(f"{src}: {n} samples; at most {MAX_LOG_ROWS} are accepted")
        try:
            angles = np.array(self.angles, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(
                f"{src}: angles = {show(self.angles)}: must be an array of numbers"
            ) from None
        if angles.ndim != 2 or angles.shape[0] != n or not 1 <= angles.shape[1] <= MAX_LOG_WHEELS:
            raise ConfigError(
                f"{src}: angles has shape {angles.shape}: expected ({n}, n) with "
                f"1 <= n <= {MAX_LOG_WHEELS} wheels"
            )
        fields = {"t": t, "angles": angles}
        names = {"t": ["t"], "angles": [f"angle_{i + 1}" for i in range(angles.shape[1])]}
        if self.truth is not None:
            fields["truth"] = _vector(src, "truth", self.truth, (n, 3))
            names["truth"] = list(TRUTH_COLUMNS)
        for name in GYRO_COLUMNS:
            if getattr(self, name) is not None:
                fields[name] = _vector(src, name, getattr(self, name), (n,))
                names[name] = [name]
        for col, name in WHEEL_EXTRA.items():
            if getattr(self, name) is not None:
                fields[name] = _vector(src, name, getattr(self, name), angles.shape)
                names[name] = [f"{col}_{i + 1}" for i in range(angles.shape[1])]
        for key, a in fields.items():
            bad = ~np.isfinite(a)
            if bad.any():
                row = _first_bad(bad)
                col = names[key][int(np.argmax(bad[row])) if a.ndim == 2 else 0]
                raise ConfigError(
                    f"{src}: row {row + 1}, column {col}: "
                    f"{'NaN' if np.isnan(a).any() else 'infinite'}; every sample "
                    f"must be a finite number"
                )
        steps = np.diff(t)
        if not np.all(steps > 0):
            k = int(np.argmax(~(steps > 0)))
            raise ConfigError(
                f"{src}: row {k + 2}, column t: t = {float(t[k + 1])!r} s does not "
                f"increase (row {k + 1}: t = {float(t[k])!r} s); times must "
                f"increase strictly"
            )
        for key, a in fields.items():
            object.__setattr__(self, key, readonly(a))

    # ------------------------------------------------------------------------ properties
    @property
    def n_wheels(self) -> int:
        """Number of wheel columns n."""
        return int(self.angles.shape[1])

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def has_truth(self) -> bool:
        """True when the log carries ground truth (x_true, y_true, theta_true)."""
        return self.truth is not None

    @property
    def duration(self) -> float:
        """t[-1] − t[0] [s]."""
        return float(self.t[-1] - self.t[0])

    def angle_increments(self) -> np.ndarray:
        """Δφ_k = φ_{k+1} − φ_k [rad], shape (N − 1, n): how far each wheel turned per interval."""
        return np.diff(self.angles, axis=0)

    def require_truth(self, why: str = "this needs ground truth") -> np.ndarray:
        """The ground truth (N, 3), or a :class:`ConfigError` naming the file and the columns."""
        if self.truth is None:
            raise ConfigError(
                f"{self.source}: no ground-truth columns ({', '.join(TRUTH_COLUMNS)}): {why}"
            )
        return self.truth

    def require_wheels(self, n_wheels: int) -> WheelLog:
        """``self`` if it has ``n_wheels`` wheel columns, else a :class:`ConfigError`."""
        if self.n_wheels != n_wheels:
            raise ConfigError(
                f"{self.source}: {self.n_wheels} wheel columns (angle_1 .. angle_"
                f"{self.n_wheels}), but the robot has {n_wheels} wheels: expected "
                f"angle_1 .. angle_{n_wheels} (or count_1 .. count_{n_wheels})"
            )
        return self

    def slice(self, start: int = 0, stop: int | None = None) -> WheelLog:
        """The samples ``start:stop`` as a new log (same source)."""
        sl = slice(start, stop)
        return replace(
            self,
            t=self.t[sl],
            angles=self.angles[sl],
            truth=None if self.truth is None else self.truth[sl],
            gyro_theta=None if self.gyro_theta is None else self.gyro_theta[sl],
            gyro_rate=None if self.gyro_rate is None else self.gyro_rate[sl],
            speeds=None if self.speeds is None else self.speeds[sl],
            voltages=None if self.voltages is None else self.voltages[sl],
            currents=None if self.currents is None else self.currents[sl],
            steering=None if self.steering is None else self.steering[sl],
        )

    def __repr__(self) -> str:
        extra = [
            name
            for name in (
                "truth",
                "gyro_theta",
                "gyro_rate",
                "speeds",
                "voltages",
                "currents",
                "steering",
            )
            if getattr(self, name) is not None
        ]
        return (
            f"WheelLog({self.source!r}, {len(self)} samples over {self.duration:.6g} s, "
            f"{self.n_wheels} wheels{', ' + ', '.join(extra) if extra else ''})"
        )


def log_columns(log: WheelLog) -> list[str]:
    """The header :func:`write_log` writes for ``log``."""
    cols = ["t"] + [f"angle_{i + 1}" for i in range(log.n_wheels)]
    if log.truth is not None:
        cols += list(TRUTH_COLUMNS)
    cols += [name for name in GYRO_COLUMNS if getattr(log, name) is not None]
    for col, name in WHEEL_EXTRA.items():
        if getattr(log, name) is not None:
            cols += [f"{col}_{i + 1}" for i in range(log.n_wheels)]
    return cols


def counts_to_angles(
    counts: np.ndarray, counts_per_revolution, source: str = "<log>"
) -> np.ndarray:
    """Cumulative encoder counts (N, n) → cumulative wheel angles [rad]: 2π·count / cpr.

    ``counts_per_revolution`` is one positive number or one per wheel.

    >>> counts_to_angles(np.array([[0.0, 0.0, 0.0], [512.0, -1024.0, 0.0]]), 1024).round(6).tolist()
    [[0.0, 0.0, 0.0], [3.141593, -6.283185, 0.0]]
    """
    n = counts.shape[1]
    cpr = (
        np.array(counts_per_revolution, dtype=float)
        if not isinstance(counts_per_revolution, (str, bytes, bool))
        else np.array(np.nan)
    )
    if cpr.ndim == 0:
        cpr = np.full(n, float(cpr))
    if cpr.shape != (n,) or not np.all(np.isfinite(cpr)) or np.any(cpr <= 0):
        raise ConfigError(
            f"{source}: counts_per_revolution = {show(counts_per_revolution)}: "
            f"must be one positive number or {n} (one per wheel)"
        )
    return counts * (2.0 * math.pi / cpr)


def _header(source: str, line: str, n_wheels: int | None) -> tuple[list[str], str, int]:
    cols = [c.strip() for c in line.rstrip("\r\n").split(",")]
    seen: set[str] = set()
    kinds: set[str] = set()
    wheel_idx: list[int] = []
    allowed = ("t", "angle_<i>", "count_<i>") + TRUTH_COLUMNS + GYRO_COLUMNS
    allowed += ("speed_<i>", "voltage_<i>", "current_<i>", "steer_<i>")
    extra: dict[str, list[int]] = {}
    for j, name in enumerate(cols):
        # a column is named by its position: a header is a file's contents, never echoed
        if name in seen:
            raise ConfigError(f"{source}: header, column {j + 1}: a second column of the same name")
        seen.add(name)
        m = _WHEEL_COLUMN.match(name)
        if m:
            kinds.add(m.group(1))
            wheel_idx.append(int(m.group(2)))
        elif e := _EXTRA_COLUMN.match(name):
            extra.setdefault(e.group(1), []).append(int(e.group(2)))
        elif name not in ("t",) + TRUTH_COLUMNS + GYRO_COLUMNS:
            raise ConfigError(
                f"{source}: header, column {j + 1}: unknown column name; expected "
                f"{', '.join(allowed)} (a header row is required)"
            )
    if "t" not in seen:
        raise ConfigError(
            f"{source}: header: no column t (time [s]); expected a header row "
            f"with t, angle_1 .. angle_n (or count_1 .. count_n)"
        )
    if len(kinds) > 1:
        raise ConfigError(f"{source}: header: both angle_<i> and count_<i> columns; give one kind")
    if not kinds:
        raise ConfigError(
            f"{source}: header: no wheel columns; expected angle_1 .. angle_n "
            f"[rad] or count_1 .. count_n"
        )
    kind = kinds.pop()
    n = len(wheel_idx)
    if sorted(wheel_idx) != list(range(1, n + 1)):
        missing = sorted(set(range(1, max(wheel_idx) + 1)) - set(wheel_idx))
        raise ConfigError(
            f"{source}: header: {kind}_{missing[0]} is missing; expected "
            f"{kind}_1 .. {kind}_{max(wheel_idx)} without gaps"
        )
    if n_wheels is not None and n != n_wheels:
        raise ConfigError(
            f"{source}: header: {n} wheel columns ({kind}_1 .. {kind}_{n}), but "
            f"the robot has {n_wheels} wheels: expected {kind}_1 .. "
            f"{kind}_{n_wheels}"
        )
    for col, idx in extra.items():
        if sorted(idx) != list(range(1, n + 1)):
            missing = sorted(set(range(1, n + 1)) - set(idx))
            what = f"{col}_{missing[0]} is missing" if missing else f"more {col} than wheels"
            raise ConfigError(
                f"{source}: header: {what}; expected {col}_1 .. {col}_{n} (one per wheel) or none"
            )
    truth = [c for c in TRUTH_COLUMNS if c in seen]
    if truth and len(truth) != 3:
        lacking = [c for c in TRUTH_COLUMNS if c not in seen]
        raise ConfigError(
            f"{source}: header: ground truth needs {', '.join(TRUTH_COLUMNS)}; "
            f"{', '.join(lacking)} missing"
        )
    return cols, kind, n


def read_log(path, *, n_wheels: int | None = None, counts_per_revolution=None) -> WheelLog:
    """Read an omnikin log CSV (see the module docstring) into a :class:`WheelLog`.

    Parameters
    ----------
    path : str or os.PathLike
        The log file: a regular file of at most :data:`MAX_LOG_BYTES` bytes.
    n_wheels : int, optional
        The robot's wheel count; the log must have exactly that many wheel columns.
    counts_per_revolution : float or sequence of float, optional
        Encoder counts per wheel revolution (one for all wheels or one per wheel), required when
        the log has ``count_<i>`` columns instead of ``angle_<i>``.

    Returns
    -------
    WheelLog
        Angles in rad, ``theta_true`` and ``gyro_theta`` unwrapped; ``source`` is the path.

    Raises
    ------
    ConfigError
        Unreadable or too large file, a bad header, a wheel count other than ``n_wheels``, a cell
        that is not a number, NaN, a row of the wrong length, times that do not increase, counts
        without ``counts_per_revolution``: one line naming the file, the column or row and what
        was expected.
    """
    if (
        isinstance(path, bool)
        or not isinstance(path, (str, Path))
        and not hasattr(path, "__fspath__")
    ):
        raise ConfigError(f"path = {show(path)}: expected a file name")
    source = printable(path)
    if n_wheels is not None and (
        isinstance(n_wheels, bool)
        or not isinstance(n_wheels, int)
        or not 1 <= n_wheels <= MAX_LOG_WHEELS
    ):
        raise ConfigError(f"n_wheels = {show(n_wheels)}: must be an integer 1 .. {MAX_LOG_WHEELS}")
    with open_regular(path, MAX_LOG_BYTES, "log") as raw:
        text = io.TextIOWrapper(raw, encoding="utf-8-sig", newline="")
        cols: list[str] = []
        try:
            first = text.readline(100_000)
            if not first.strip():
                raise ConfigError(
                    f"{source}: empty log: expected a header row (t, angle_1 .. "
                    f"angle_n, ...) and samples"
                )
            cols, kind, n = _header(source, first, n_wheels)
            if kind == "count" and counts_per_revolution is None:
                raise ConfigError(
                    f"{source}: header: count_1 .. count_{n} columns need the "
                    f"encoder counts per wheel revolution "
                    f"(--counts-per-revolution, or counts_per_revolution in the "
                    f"robot file)"
                )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                data = np.loadtxt(
                    text,
                    delimiter=",",
                    comments=None,
                    dtype=float,
                    ndmin=2,
                    max_rows=MAX_LOG_ROWS + 1,
                    encoding=None,
                )
        except ConfigError:
            raise
        except UnicodeDecodeError as exc:
            raise ConfigError(
                f"{source}: not UTF-8 text (invalid byte at offset {exc.start} of a block)"
            ) from None
        except ValueError as exc:
            raise _parse_error(source, str(exc), cols) from None
        except OSError as exc:
            raise ConfigError(f"{source}: cannot read: {exc.strerror or exc}") from None
        finally:
            text.detach()
    if data.shape[0] > MAX_LOG_ROWS:
        raise ConfigError(f"{source}: more than {MAX_LOG_ROWS} samples; split the log")
    if data.shape[0] < 2:
        raise ConfigError(
            f"{source}: {data.shape[0]} sample(s): a log needs at least 2 rows after the header"
        )
    if data.shape[1] != len(cols):
        raise ConfigError(
            f"{source}: row 1: {data.shape[1]} values, but the header has {len(cols)} columns"
        )
    index = {c: j for j, c in enumerate(cols)}
    wheels = data[:, [index[f"{kind}_{i + 1}"] for i in range(n)]]
    bad = ~np.isfinite(data)
    if bad.any():
        row = _first_bad(bad)
        col = cols[int(np.argmax(bad[row]))]
        raise ConfigError(
            f"{source}: row {row + 1}, column {col}: "
            f"{'NaN' if np.isnan(data[row]).any() else 'infinite'}; every sample "
            f"must be a finite number"
        )
    if kind == "count":
        wheels = counts_to_angles(wheels, counts_per_revolution, source)
    truth = None
    if "x_true" in index:
        truth = data[:, [index[c] for c in TRUTH_COLUMNS]]
        truth[:, 2] = np.unwrap(truth[:, 2])
    gyro_theta = np.unwrap(data[:, index["gyro_theta"]]) if "gyro_theta" in index else None
    gyro_rate = data[:, index["gyro_rate"]] if "gyro_rate" in index else None
    extra = {
        name: data[:, [index[f"{col}_{i + 1}"] for i in range(n)]]
        for col, name in WHEEL_EXTRA.items()
        if f"{col}_1" in index
    }
    return WheelLog(
        t=data[:, index["t"]],
        angles=wheels,
        truth=truth,
        gyro_theta=gyro_theta,
        gyro_rate=gyro_rate,
        source=source,
        **extra,
    )


def _parse_error(source: str, message: str, cols: Sequence[str]) -> ConfigError:
    m = _CONVERT.search(message)
    if m:  # numpy counts these rows from 0
        row, col = int(m.group(1)) + 1, int(m.group(2))
        name = cols[col - 1] if 1 <= col <= len(cols) else f"#{col}"
        return ConfigError(f"{source}: row {row}, column {name}: not a decimal number")
    m = _CHANGED.search(message)
    if m:  # ... and these from 1
        return ConfigError(
            f"{source}: row {int(m.group(3))}: {m.group(2)} values, but the "
            f"header has {len(cols)} columns"
        )
    return ConfigError(f"{source}: not a log CSV of numbers with the header's {len(cols)} columns")


def write_log(path, log: WheelLog) -> Path:
    """Write ``log`` as an omnikin log CSV (angles, not counts), atomically (temporary file and
    rename: an existing file is never left half-written).  Numbers are written with 17
    significant digits, so :func:`read_log` gives back the same floats.

    Returns the path.
    """
    if not isinstance(log, WheelLog):
        raise ConfigError(f"log = {show(log)}: must be an omnikin WheelLog")
    blocks = [log.t[:, None], log.angles]
    if log.truth is not None:
        blocks.append(log.truth)
    blocks += [
        getattr(log, name)[:, None] for name in GYRO_COLUMNS if getattr(log, name) is not None
    ]
    blocks += [getattr(log, n) for n in WHEEL_EXTRA.values() if getattr(log, n) is not None]
    data = np.hstack(blocks)
    with atomic_path(path) as tmp:
        write_table(tmp, log_columns(log), data)
    return Path(path)


def write_table(path, columns: Sequence[str], data: np.ndarray) -> Path:
    """Write a CSV of named columns (17 significant digits) to ``path`` — a plain file write,
    for callers that already hold a temporary path (:func:`omnikin.files.atomic_paths`)."""
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(",".join(columns) + "\n")
        step = 200_000
        for k in range(0, data.shape[0], step):
            np.savetxt(fh, data[k : k + step], fmt="%.17g", delimiter=",")
    return Path(path)
