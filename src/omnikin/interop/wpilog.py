"""A WPILib data log (``.wpilog``, written by ``DataLogManager``, AdvantageKit or robotpy's
``DataLogWriter``) read as an omnikin wheel log, through robotpy's ``wpiutil.log.DataLogReader``
(``pip install robotpy-wpiutil``; ``robotpy-wpimath`` brings it).

Entries are chosen by name:

* **wheels** — one selector per wheel, in the robot's wheel order, each one of
  ``NAME`` (a ``double``, ``float`` or ``int64`` entry), ``NAME[k]`` (element k of a
  ``double[]`` / ``float[]`` / ``int64[]`` entry), or ``NAME.field`` (a numeric field of a
  ``struct:`` entry, e.g. ``/Drive/WheelPositions.frontLeft`` of a
  ``struct:MecanumDriveWheelPositions``); a leading ``-`` flips the sign (an encoder mounted
  mirrored).  A single array entry name stands for its elements 0..n−1.  ``wheel_unit`` says
  what they hold: ``"m"`` (wheel surface distance, WPILib's ``getDistance()`` and
  ``MecanumDriveWheelPositions``: divided by each wheel's radius), ``"rot"`` (rotations, as
  CTRE and REV motor controllers report) or ``"rad"``.
* **ground truth** (optional) — a ``struct:Pose2d`` entry (translation x, y [m], rotation
  [rad]) or a ``double[]`` of 3 (x, y, θ [rad], the legacy AdvantageScope pose array).
* **gyro** (optional) — a heading: a ``struct:Rotation2d`` entry [rad, CCW+] or a ``double``
  entry in ``gyro_unit`` (``"rad"`` or ``"deg"``); a leading ``-`` flips it (most FRC gyros'
  ``getAngle()`` is clockwise positive).

Time stamps are the records' [µs]; entries of one log share the robot's clock, but a pose from
a camera or a motion-capture system arrives late, so the offset between wheels and ground truth
is fitted as for ROS bags (:func:`omnikin.formats.align.align_streams`).  Bounded: the file's
size (:data:`MAX_WPILOG_BYTES`) and the records kept (:data:`MAX_RECORDS`).
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._checks import printable
from ..errors import ConfigError, MissingDependencyError, install_hint

__all__ = [
    "WpilogStreams",
    "read_wpilog_streams",
    "wpilog_to_log",
    "convert_wpilog",
    "MAX_WPILOG_BYTES",
    "MAX_RECORDS",
]

#: Largest .wpilog read [bytes].
MAX_WPILOG_BYTES = 2 * 1024**3
#: Most records kept from the chosen entries (all of them together).
MAX_RECORDS = 5_000_000

_SELECTOR = re.compile(r"^(-?)([^\[\].]*(?:\.[^\[\].]+)*?)(?:\[(\d{1,4})\]|\.([A-Za-z_]\w*))?$")
_PRIMITIVES = {
    "bool": "?",
    "char": "c",
    "int8": "b",
    "int16": "h",
    "int32": "i",
    "int64": "q",
    "uint8": "B",
    "uint16": "H",
    "uint32": "I",
    "uint64": "Q",
    "float": "f",
    "float32": "f",
    "double": "d",
    "float64": "d",
}


def _require_wpiutil():
    try:
        from wpiutil.log import DataLogReader
    except ImportError as exc:
        raise MissingDependencyError(
            f"reading .wpilog files needs robotpy's wpiutil, which cannot be imported ({exc}); "
            f"install it with: pip install robotpy-wpiutil (or {install_hint('logs')})"
        ) from None
    return DataLogReader


@dataclass(frozen=True)
class WpilogStreams:
    """The streams of a .wpilog on its own timestamps [s from the first record kept]:
    ``wheel_t`` (N,), ``wheel_angles`` (N, n) [rad]; ``truth_t``, ``truth`` (M, 3) or ``None``;
    ``gyro_t``, ``gyro_theta`` [rad, unwrapped] or ``None``; ``notes``."""

    wheel_t: np.ndarray
    wheel_angles: np.ndarray
    truth_t: np.ndarray | None
    truth: np.ndarray | None
    gyro_t: np.ndarray | None
    gyro_theta: np.ndarray | None
    notes: tuple[str, ...]


# ------------------------------------------------------------------------------ struct decoding
def _parse_schema(text: str, shown: str, type_name: str):
    """[(field, primitive code or nested type name, count)] of a struct schema (no enums or bit
    fields)."""
    fields = []
    for decl in filter(None, (d.strip() for d in text.split(";"))):
        m = re.fullmatch(
            r"(?:enum\s*\{[^}]*\}\s*)?([A-Za-z_]\w*)\s+([A-Za-z_]\w*)"
            r"\s*(?:\[\s*(\d{1,4})\s*\])?",
            decl,
        )
        if m is None:
            raise ConfigError(
                f"{shown}: struct {printable(type_name)}: a field declaration "
                f"that cannot be read (bit fields are not supported)"
            )
        kind, name, count = m.group(1), m.group(2), int(m.group(3) or 1)
        fields.append((name, _PRIMITIVES.get(kind, kind), count))
    return fields


class _Structs:
    def __init__(self, schemas: dict[str, str], shown: str) -> None:
        self.schemas = schemas
        self.shown = shown
        # type name -> ([(dotted field, struct code, offset)], size)
        self.layouts: dict[str, tuple[list[tuple[str, str, int]], int]] = {}

    def layout(self, type_name: str, depth: int = 0) -> tuple[list[tuple[str, str, int]], int]:
        """[(dotted field, struct code, offset)] of the numeric leaves, and the size."""
        if depth > 8:
            raise ConfigError(f"{self.shown}: struct {printable(type_name)}: nested too deeply")
        if type_name in self.layouts:
            return self.layouts[type_name]
        if type_name not in self.schemas:
            raise ConfigError(
                f"{self.shown}: no schema for struct {printable(type_name)} in the log"
            )
        leaves, offset = [], 0
        for name, kind, count in _parse_schema(self.schemas[type_name], self.shown, type_name):
            for j in range(count):
                label = name if count == 1 else f"{name}[{j}]"
                if len(kind) == 1:
                    leaves.append((label, kind, offset))
                    offset += struct.calcsize("<" + kind)
                else:
                    inner, size = self.layout(kind, depth + 1)
                    leaves += [(f"{label}.{f}", c, offset + o) for f, c, o in inner]
                    offset += size
        self.layouts[type_name] = (leaves, offset)
        return leaves, offset

    def decode(self, type_name: str, fields: list[str], data: bytes) -> list[float]:
        leaves, size = self.layout(type_name)
        if len(data) < size:
            raise ConfigError(
                f"{self.shown}: a struct:{printable(type_name)} record of "
                f"{len(data)} bytes; the schema needs {size}"
            )
        where = {f: (c, o) for f, c, o in leaves}
        out = []
        for f in fields:
            c, o = where[f]
            out.append(float(struct.unpack_from("<" + c, data, o)[0]))
        return out

    def column(self, type_name: str, field: str, blobs: list[bytes]) -> np.ndarray:
        """One field of every record, as floats (one numpy view over all the records)."""
        leaves, size = self.layout(type_name)
        code, offset = next((c, o) for f, c, o in leaves if f == field)
        lengths = {len(b) for b in blobs}
        if min(lengths) < size:
            raise ConfigError(
                f"{self.shown}: a struct:{printable(type_name)} record of "
                f"{min(lengths)} bytes; the schema needs {size}"
            )
        if len(lengths) != 1:
            return np.array([self.decode(type_name, [field], b)[0] for b in blobs])
        width = lengths.pop()
        raw = np.frombuffer(b"".join(blobs), dtype=np.uint8).reshape(len(blobs), width)
        itemsize = struct.calcsize("<" + code)
        cell = np.ascontiguousarray(raw[:, offset : offset + itemsize])
        dtype = np.dtype("?" if code == "?" else "S1" if code == "c" else "<" + code)
        if dtype.kind not in "biuf":
            raise ConfigError(
                f"{self.shown}: struct:{printable(type_name)}.{field} is not a number"
            )
        return cell.view(dtype).ravel().astype(float)

    def has(self, type_name: str, field: str) -> bool:
        return any(f == field for f, _, _ in self.layout(type_name)[0])


# ----------------------------------------------------------------------------------- reading
@dataclass
class _Want:
    """One value to extract per record of an entry."""

    entry: str
    index: int | None = None  # element of an array entry
    field: str | None = None  # leaf of a struct entry


def _selector(text: str, what: str):
    m = _SELECTOR.match(text.strip()) if isinstance(text, str) else None
    if m is None or not m.group(2) or len(text) > 200:
        raise ConfigError(
            f"{what} = {printable(text)[:60]!r}: expected an entry name, "
            f"NAME[k] or NAME.field (optionally with a leading '-')"
        )
    sign = -1.0 if m.group(1) else 1.0
    index = None if m.group(3) is None else int(m.group(3))
    return sign, _Want(m.group(2), index, m.group(4))


def _scan(path: Path, names: set[str], shown: str, max_records: int):
    """{entry name: (type, [(µs, value object)])} for the wanted entries; struct schemas."""
    DataLogReader = _require_wpiutil()
    if not path.is_file():
        raise ConfigError(
            f"{shown}: no such file" if not path.exists() else f"{shown}: not a regular file"
        )
    size = path.stat().st_size
    if size > MAX_WPILOG_BYTES:
        raise ConfigError(
            f"{shown}: the log is {size} bytes; the limit is {MAX_WPILOG_BYTES} bytes"
        )
    try:
        reader = DataLogReader(str(path))
        valid = reader.isValid()
    except Exception:  # robotpy raises what the C++ reader throws
        valid = False
    if not valid:
        raise ConfigError(f"{shown}: not a WPILib data log (.wpilog)")
    ids: dict[int, tuple[str, str]] = {}
    schemas: dict[str, str] = {}
    found: dict[str, tuple[str, list]] = {}
    all_entries: dict[str, str] = {}
    kept = 0
    for rec in reader:
        if rec.isControl():
            if rec.isStart():
                s = rec.getStartData()
                ids[s.entry] = (s.name, s.type)
                if len(all_entries) < 10_000:
                    all_entries.setdefault(s.name, s.type)
            elif rec.isFinish():
                ids.pop(rec.getFinishEntry(), None)
            continue
        entry = ids.get(rec.getEntry())
        if entry is None:
            continue
        name, typ = entry
        if typ == "structschema" and name.startswith("/.schema/struct:"):
            schemas[name[len("/.schema/struct:") :]] = bytes(rec.getRaw()).decode(
                "utf-8", "replace"
            )
            continue
        if name not in names:
            continue
        try:
            if typ == "double":
                value = rec.getDouble()
            elif typ == "float":
                value = rec.getFloat()
            elif typ == "int64":
                value = float(rec.getInteger())
            elif typ == "double[]":
                value = list(rec.getDoubleArray())
            elif typ == "float[]":
                value = list(rec.getFloatArray())
            elif typ == "int64[]":
                value = [float(v) for v in rec.getIntegerArray()]
            elif typ.startswith("struct:") and not typ.endswith("[]"):
                value = bytes(rec.getRaw())
            else:
                raise ConfigError(
                    f"{shown}: entry {printable(name)} is of type "
                    f"{printable(typ)}: expected a number, an array of numbers "
                    f"or a struct"
                )
        except (TypeError, ValueError):
            raise ConfigError(
                f"{shown}: entry {printable(name)}: a record that is not a {printable(typ)}"
            ) from None
        found.setdefault(name, (typ, []))[1].append((rec.getTimestamp(), value))
        kept += 1
        if kept > max_records:
            raise ConfigError(f"{shown}: more than {max_records} records in the chosen entries")
    missing = sorted(names - set(found))
    if missing and missing[0] in all_entries:
        raise ConfigError(
            f"{shown}: entry {printable(missing[0])} "
            f"({printable(all_entries[missing[0]])}) has no records (a log cut "
            f"short or damaged?)"
        )
    if missing:
        listed = sorted(n for n in all_entries if not n.startswith("/.schema/"))
        shown_list = ", ".join(printable(n) for n in listed[:12]) + (
            f" and {len(listed) - 12} more" if len(listed) > 12 else ""
        )
        raise ConfigError(
            f"{shown}: no records of entry {printable(missing[0])}; the log has "
            f"{shown_list or 'no entries'}"
        )
    return found, _Structs(schemas, shown)


def _series(found, structs, want: _Want, shown: str, what: str):
    """(µs stamps, values) of one selector."""
    typ, records = found[want.entry]
    label = printable(want.entry)
    stamps = np.array([r[0] for r in records], dtype=np.int64)
    if typ.startswith("struct:"):
        type_name = typ[len("struct:") :]
        if want.field is None or not structs.has(type_name, want.field):
            leaves = [f for f, _, _ in structs.layout(type_name)[0]]
            raise ConfigError(
                f"{shown}: {what}: entry {label} is a struct:"
                f"{printable(type_name)}: choose a field ({', '.join(leaves[:12])})"
            )
        values = structs.column(type_name, want.field, [r[1] for r in records])
    elif typ.endswith("[]"):
        if want.index is None:
            raise ConfigError(
                f"{shown}: {what}: entry {label} is an array: choose an element (NAME[k])"
            )
        short = [k for k, r in enumerate(records) if len(r[1]) <= want.index]
        if short:
            raise ConfigError(
                f"{shown}: {what}: entry {label} record {short[0] + 1} has "
                f"{len(records[short[0]][1])} elements; element {want.index} "
                f"was asked for"
            )
        values = np.array([r[1][want.index] for r in records], dtype=float)
    else:
        if want.index is not None or want.field is not None:
            raise ConfigError(f"{shown}: {what}: entry {label} is a single number ({typ})")
        values = np.array([r[1] for r in records], dtype=float)
    if not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ConfigError(f"{shown}: {what}: entry {label} record {bad + 1} is not finite")
    return _increasing(stamps, values, shown, label)


def _increasing(stamps, values, shown, label):
    order = np.argsort(stamps, kind="stable")
    stamps, values = stamps[order], values[order]
    keep = np.ones(stamps.size, bool)
    keep[1:] = stamps[1:] != stamps[:-1]  # a value logged twice in one cycle: the first
    stamps, values = stamps[keep], values[keep]
    if stamps.size < 2:
        raise ConfigError(f"{shown}: entry {label}: fewer than 2 records")
    return stamps, values


def read_wpilog_streams(
    path,
    robot,
    *,
    wheel_entries,
    wheel_unit: str = "m",
    truth_entry: str | None = None,
    gyro_entry: str | None = None,
    gyro_unit: str = "rad",
    max_records: int = MAX_RECORDS,
) -> WpilogStreams:
    """Read the wheel, ground-truth and gyro streams of a .wpilog (see the module's notes).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.wpilog`` file.
    robot : Robot
        The robot the log is of (wheel count; radii for ``wheel_unit="m"``).
    wheel_entries : str or sequence of str
        One selector per wheel in the robot's order (``NAME``, ``NAME[k]``, ``NAME.field``,
        optionally ``-`` first), or one array entry's name; a string may list them separated
        by commas.
    wheel_unit : {"m", "rot", "rad"}
        What the wheel entries hold: wheel surface distance [m], rotations, or radians.
    truth_entry : str, optional
        A ``struct:Pose2d`` or ``double[]`` (x, y, θ) entry.
    gyro_entry : str, optional
        A ``struct:Rotation2d`` or number entry (heading, ``gyro_unit``); ``-`` first flips it.
    gyro_unit : {"rad", "deg"}
        The unit of a number gyro entry.
    max_records : int
        Most records kept.

    Returns
    -------
    WpilogStreams

    Raises
    ------
    ConfigError
        Not a data log, too large, an entry missing or of the wrong type, the wrong number of
        wheel selectors, non-finite values, too many records.
    MissingDependencyError
        robotpy's ``wpiutil`` is not installed.
    """
    from ..kinematics.robot import Robot

    if not isinstance(robot, Robot):
        raise ConfigError("robot: must be an omnikin.Robot")
    if wheel_unit not in ("m", "rot", "rad"):
        raise ConfigError(f"wheel_unit = {wheel_unit!r}: must be 'm', 'rot' or 'rad'")
    if gyro_unit not in ("rad", "deg"):
        raise ConfigError(f"gyro_unit = {gyro_unit!r}: must be 'rad' or 'deg'")
    n = robot.n_wheels
    if isinstance(wheel_entries, str):
        wheel_entries = [s for s in wheel_entries.split(",") if s.strip()]
    wheel_entries = list(wheel_entries)
    selectors = [_selector(s, "wheel_entries") for s in wheel_entries]
    path = Path(path)
    shown = printable(path)
    truth_sel = None if truth_entry is None else _selector(truth_entry, "truth_entry")[1]
    gyro_sel = None if gyro_entry is None else _selector(gyro_entry, "gyro_entry")
    names = {w.entry for _, w in selectors}
    names |= {w.entry for w in ([truth_sel] if truth_sel else [])}
    names |= {gyro_sel[1].entry} if gyro_sel else set()
    found, structs = _scan(path, names, shown, max_records)
    if (
        len(selectors) == 1
        and found[selectors[0][1].entry][0].endswith("[]")
        and selectors[0][1].index is None
        and n > 1
    ):
        sign, w = selectors[0]
        selectors = [(sign, _Want(w.entry, k)) for k in range(n)]
    if len(selectors) != n:
        for i, (_, w) in enumerate(selectors):  # a selector of the wrong kind: say that first
            _series(found, structs, w, shown, f"wheel {i + 1}")
        raise ConfigError(
            f"wheel_entries: {len(selectors)} selector"
            f"{'' if len(selectors) == 1 else 's'} for a robot of {n} wheels "
            f"(one per wheel, in the robot's order)"
        )
    series = [
        _series(found, structs, w, shown, f"wheel {i + 1}") for i, (_, w) in enumerate(selectors)
    ]
    notes = []
    base = series[0][0]
    lo, hi = max(s[0][0] for s in series), min(s[0][-1] for s in series)
    base = base[(base >= lo) & (base <= hi)]
    if base.size < 2:
        raise ConfigError(f"{shown}: the wheel entries overlap in fewer than 2 records")
    if any(s[0].size != base.size or np.any(s[0] != base) for s in series[1:]):
        notes.append(
            "the wheel entries are not logged at the same instants: each is "
            "interpolated onto the first one's"
        )
    cols = []
    for (sign, _), (stamps, values), r in zip(selectors, series, robot.radii):
        v = np.interp(base.astype(float), stamps.astype(float), values) * sign
        cols.append(v / r if wheel_unit == "m" else v * 2.0 * math.pi if wheel_unit == "rot" else v)
    angles = np.column_stack(cols)
    truth_us = truth = None
    if truth_sel is not None:
        typ, records = found[truth_sel.entry]
        label = printable(truth_sel.entry)
        if typ == "struct:Pose2d":
            fields = ["translation.x", "translation.y", "rotation.value"]
            for f in fields:
                if not structs.has("Pose2d", f):
                    raise ConfigError(f"{shown}: the log's Pose2d schema has no field {f}")
            blobs = [r[1] for r in records]
            pose = np.column_stack([structs.column("Pose2d", f, blobs) for f in fields])
        elif typ == "double[]":
            bad = [k for k, r in enumerate(records) if len(r[1]) != 3]
            if bad:
                raise ConfigError(
                    f"{shown}: truth: entry {label} record {bad[0] + 1} has "
                    f"{len(records[bad[0]][1])} values; expected 3 (x, y, theta)"
                )
            pose = np.array([r[1] for r in records], dtype=float)
        else:
            raise ConfigError(
                f"{shown}: truth: entry {label} is {printable(typ)}; expected "
                f"struct:Pose2d or double[] (x, y, theta)"
            )
        stamps = np.array([r[0] for r in records], dtype=np.int64)
        lost = ~np.all(np.isfinite(pose), axis=1)  # a tracker that lost the robot
        if lost.all():
            raise ConfigError(f"{shown}: truth: entry {label}: no pose is finite")
        if lost.any():
            notes.append(
                f"{truth_sel.entry}: {int(lost.sum())} non-finite poses (tracking lost) dropped"
            )
            pose, stamps = pose[~lost], stamps[~lost]
        truth_us, pose = _increasing(stamps, pose, shown, label)
        pose[:, 2] = np.unwrap(pose[:, 2])
        truth = pose
    gyro_us = gyro = None
    if gyro_sel is not None:
        sign, w = gyro_sel
        typ = found[w.entry][0]
        if typ == "struct:Rotation2d":
            w = _Want(w.entry, None, w.field or "value")
            gyro_us, gyro = _series(found, structs, w, shown, "gyro")
        else:
            gyro_us, gyro = _series(found, structs, w, shown, "gyro")
            if gyro_unit == "deg":
                gyro = np.radians(gyro)
        gyro = np.unwrap(gyro * sign)
    origin = min(int(x[0]) for x in (base, truth_us, gyro_us) if x is not None)

    def seconds(us: np.ndarray) -> np.ndarray:
        return (us - origin).astype(float) * 1e-6

    return WpilogStreams(
        wheel_t=seconds(base),
        wheel_angles=angles,
        truth_t=None if truth_us is None else seconds(truth_us),
        truth=truth,
        gyro_t=None if gyro_us is None else seconds(gyro_us),
        gyro_theta=gyro,
        notes=tuple(notes),
    )


def wpilog_to_log(
    path,
    robot,
    *,
    wheel_entries,
    wheel_unit: str = "m",
    truth_entry: str | None = None,
    gyro_entry: str | None = None,
    gyro_unit: str = "rad",
    offset: float | str = "fit",
    onto: str = "truth",
    max_offset: float = 0.5,
    max_records: int = MAX_RECORDS,
):
    """A .wpilog as an omnikin :class:`~omnikin.formats.logs.WheelLog`:
    :func:`read_wpilog_streams`, then :func:`~omnikin.formats.align.align_streams`.

    Parameters
    ----------
    path, robot, wheel_entries, wheel_unit, truth_entry, gyro_entry, gyro_unit, max_records
        As :func:`read_wpilog_streams`.
    offset : "fit" or float
        ``"fit"``: the offset between wheels and ground truth fitted within ``±max_offset``
        [s] (a camera or tracker pose arrives late); or a number [s] added to the wheel and
        gyro stamps.  Without ground truth the offset is 0 unless given.
    onto : {"truth", "wheels"}
        The time base.
    max_offset : float
        Half-width [s] of the offset search.

    Returns
    -------
    (WheelLog, Aligned, tuple of str)
        The log (``t`` from 0 s), the alignment (offset applied, the fit) and the notes.

    Raises
    ------
    ConfigError
        As :func:`read_wpilog_streams`, and streams that do not overlap.
    MissingDependencyError
        robotpy's ``wpiutil`` is not installed.

    Examples
    --------
    >>> import math, tempfile, pathlib
    >>> import wpiutil, wpiutil.log
    >>> from omnikin import presets
    >>> robot = presets.three_omni()
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = str(pathlib.Path(folder) / "match.wpilog")
    ...     log = wpiutil.DataLogWriter(path)
    ...     wheels = wpiutil.log.DoubleArrayLogEntry(log, "/Drive/Rotations")
    ...     for k in range(100):                 # 50 Hz, every wheel 0.01 turn per cycle
    ...         wheels.append([0.01 * k] * 3, 1_000 + 20_000 * k)   # µs; 0 means "now"
    ...     log.flush(); log.stop()
    ...     out, aligned, notes = wpilog_to_log(path, robot, wheel_entries="/Drive/Rotations",
    ...                                         wheel_unit="rot")
    >>> out
    WheelLog('wpilog match.wpilog', 100 samples over 1.98 s, 3 wheels)
    >>> round(float(out.angles[-1, 0]), 12) == round(0.99 * 2 * math.pi, 12)
    True
    """
    from ..formats.align import streams_to_log

    s = read_wpilog_streams(
        path,
        robot,
        wheel_entries=wheel_entries,
        wheel_unit=wheel_unit,
        truth_entry=truth_entry,
        gyro_entry=gyro_entry,
        gyro_unit=gyro_unit,
        max_records=max_records,
    )
    return streams_to_log(
        s,
        robot,
        offset=offset,
        onto=onto,
        max_offset=max_offset,
        source=f"wpilog {Path(path).name}",
    )


def convert_wpilog(
    path,
    *,
    robot=None,
    wheel_entries=None,
    wheel_unit=None,
    truth_entry=None,
    gyro_entry=None,
    gyro_unit=None,
    time_offset=None,
    max_offset=None,
    onto=None,
):
    """The converter behind ``omnikin log convert --from wpilog LOG.wpilog --robot ROBOT.yaml
    --wheel-entries ...``: :func:`wpilog_to_log`'s log (``robot`` a Robot or a robot file;
    ``time_offset`` a number [s] or ``"fit"``)."""
    from ..formats.log_sources import emit_notes, parse_offset, resolve_robot

    robot = resolve_robot(robot)
    if wheel_entries is None:
        raise ConfigError(
            "--wheel-entries: the encoder entries are needed, one per wheel in the robot's order"
        )
    log, _, notes = wpilog_to_log(
        path,
        robot,
        wheel_entries=wheel_entries,
        wheel_unit=wheel_unit or "m",
        truth_entry=truth_entry,
        gyro_entry=gyro_entry,
        gyro_unit=gyro_unit or "rad",
        offset=parse_offset(time_offset),
        onto=onto or "truth",
        max_offset=0.5 if max_offset is None else max_offset,
    )
    emit_notes(notes)
    return log
