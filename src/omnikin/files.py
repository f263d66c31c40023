"""Reading data files safely and writing results atomically.

* :func:`read_yaml` — size-limited, UTF-8 only, safe YAML (no object-building tags) that also
  refuses aliases (no alias bombs), duplicate keys, deep nesting and more than
  :data:`MAX_NODES` values; numbers are read as in YAML 1.2.  A file is data.  libyaml scans
  the text when PyYAML has it (the checks are the same without it), so refusing any file within
  the size limit takes well under a second (docs/hardening.md).
* :func:`atomic_write_text`, :func:`atomic_write_bytes`, :func:`atomic_path` — write to a temporary
  name in the destination folder, flush and fsync, then ``os.replace`` it into place, so an existing
  result is never left half-written, even when the process is killed mid-write.
* :func:`recording_reads` — while it is active, every file opened by :func:`open_regular` (and so
  by :func:`read_regular` and :func:`read_yaml`) is recorded with its device, inode and, when read
  whole, the SHA-256 of the bytes read; an atomic write onto a recorded file is refused.  The
  CLI checks its outputs against this record before any work (an output never overwrites an
  input), and a study fingerprints the content of the files it read.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import re
import signal
import stat
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver

from ._checks import printable
from ._reads import (
    FileRead,
    ReadLog,
    note_read,
    read_input,
    reads_in_progress,
    recording,
    recording_reads,
)
from .errors import ConfigError

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_NESTING",
    "MAX_NODES",
    "MAX_INTEGER_DIGITS",
    "read_yaml",
    "parse_yaml",
    "open_regular",
    "read_regular",
    "atomic_write_text",
    "atomic_paths",
    "errors_name",
    "json_text",
    "write_json",
    "json_safe",
    "atomic_write_bytes",
    "atomic_path",
    "FileRead",
    "ReadLog",
    "recording_reads",
    "reads_in_progress",
    "read_input",
]

#: Robot and scenario files larger than this are refused before parsing.
MAX_FILE_BYTES = 1_000_000
#: Deepest nesting of mappings/lists accepted in a file.
MAX_NESTING = 32
#: Most values (scalars, lists and mappings, keys included) accepted in a file: a robot of 64
#: wheels has about a thousand.  Bounds the time and memory of parsing whatever the file holds.
MAX_NODES = 20_000
#: Longest integer literal accepted (digits): Python refuses to convert more than 4300 (a
#: shorter one too large for a float is refused later as "must be a finite number of sensible
#: size").
MAX_INTEGER_DIGITS = 4000


#: Explicit tags a data file may carry: the plain YAML types, nothing that builds objects.
ALLOWED_TAGS = frozenset(
    f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq", "map")
)


#: Numbers as YAML 1.2 reads them: decimal integers, and decimals with a dot or an exponent
#: (``1e-3`` is a float, PyYAML's YAML 1.1 default reads it as a string).  The YAML 1.1 forms
#: that silently change a value — octal ``017`` (= 15), sexagesimal ``1:30`` (= 90) — are left as
#: strings, so that they are refused as "must be a number" instead of misread.
_INT = re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$")
_FLOAT = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+\.[0-9]*|[0-9]+(?=[eE]))"
    r"(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
)
#: A plain scalar that is a number with ``_`` in it (``1_000``, ``0.2_5``): YAML 1.1 (PyYAML's
#: default) reads 1000 and 0.25, YAML 1.2 a string.  Neither reading is safe, so such a scalar
#: is refused wherever it stands (quote it if it is text).
_UNDERSCORE_NUMBER = re.compile(
    r"^[-+]?(?=[0-9_.]*[0-9])(?=[^_]*_)[0-9_]*\.?[0-9_]*"
    r"(?:[eE][-+]?[0-9_]+)?$"
)
_UNDERSCORE_TAG = "tag:omnikin:underscore-number"
_NUMBER_TAGS = ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float", "tag:yaml.org,2002:timestamp")


def _implicit_resolvers() -> dict:
    table = {
        k: [(tag, rx) for tag, rx in v if tag not in _NUMBER_TAGS]
        for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    for first in "-+0123456789":
        table.setdefault(first, []).extend(
            [
                ("tag:yaml.org,2002:int", _INT),
                ("tag:yaml.org,2002:float", _FLOAT),
                (_UNDERSCORE_TAG, _UNDERSCORE_NUMBER),
            ]
        )
    table.setdefault(".", []).extend(
        [("tag:yaml.org,2002:float", _FLOAT), (_UNDERSCORE_TAG, _UNDERSCORE_NUMBER)]
    )
    return {k: v for k, v in table.items() if v}


if TYPE_CHECKING:
    from yaml.parser import Parser

    class _LoaderParts(Parser, Composer, SafeConstructor):
        """What :class:`_Strict` uses of the loaders it is mixed into (for the type checker:
        at run time the mixin's base is ``object``)."""

else:
    _LoaderParts = object


class _Strict(_LoaderParts):
    """The checks shared by the strict loaders: no aliases, no explicit object tags, no
    timestamps, no duplicate keys, at most :data:`MAX_NESTING` levels and :data:`MAX_NODES`
    values."""

    def _start(self) -> None:
        self._depth = 0
        self._nodes = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.MarkedYAMLError(
                None,
                None,
                f"aliases (*{event.anchor}) are not accepted: write the value out",
                event.start_mark,
            )
        event = self.peek_event()
        tag = getattr(event, "tag", None)
        if tag not in (None, "!") and tag not in ALLOWED_TAGS:
            raise yaml.MarkedYAMLError(
                None,
                None,
                f"the tag {tag!r} is not accepted: files are plain data",
                event.start_mark,
            )
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise yaml.MarkedYAMLError(
                None,
                None,
                f"more than {MAX_NODES} values (list entries, keys and values); a "
                f"robot or scenario file needs far fewer",
                event.start_mark,
            )
        self._depth += 1
        try:
            if self._depth > MAX_NESTING:
                raise yaml.MarkedYAMLError(
                    None, None, f"nesting deeper than {MAX_NESTING} levels", event.start_mark
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    # dates stay strings: a timestamp is never a valid value here, and "must be a number" beats
    # a datetime object in an error message; numbers as in YAML 1.2 (see _FLOAT)
    yaml_implicit_resolvers = _implicit_resolvers()

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    raise yaml.MarkedYAMLError(
                        None, None, "a mapping key must be a plain value", key_node.start_mark
                    ) from None
                if key in seen:
                    raise yaml.MarkedYAMLError(
                        None,
                        None,
                        f"duplicate key {key!r} (first at line {seen[key]})",
                        key_node.start_mark,
                    )
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


class _StrictLoader(_Strict, yaml.SafeLoader):
    """The pure-Python strict loader (used when PyYAML is built without libyaml)."""

    def __init__(self, stream):
        yaml.SafeLoader.__init__(self, stream)
        self._start()


def _libyaml_loader() -> type[_Strict] | None:
    """The strict loader on libyaml's events, or None when PyYAML is built without libyaml."""
    try:
        # (the PyYAML stubs keep CParser in yaml._yaml; yaml.cyaml re-exports it at run time)
        from yaml.cyaml import CParser  # pyright: ignore[reportAttributeAccessIssue]
    except ImportError:  # pragma: no cover - PyYAML without libyaml
        return None

    class _StrictCLoader(_Strict, Composer, CParser, SafeConstructor, Resolver):
        """The same checks on libyaml's events (30-200 times faster than the pure-Python
        scanner): the nodes are still composed here, one event at a time."""

        def __init__(self, stream):
            CParser.__init__(self, stream)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)
            Composer.__init__(self)
            self._start()

    return _StrictCLoader


#: The loader parse_yaml uses: libyaml's when PyYAML has it, else the pure-Python one.
_StrictCLoader: type[_Strict] = _libyaml_loader() or _StrictLoader


def _construct_int(loader, node):
    digits = sum(c.isdigit() for c in node.value)
    if digits > MAX_INTEGER_DIGITS:
        raise yaml.MarkedYAMLError(
            None,
            None,
            f"an integer of {digits} digits is not accepted (at most "
            f"{MAX_INTEGER_DIGITS}): numbers must be of sensible size",
            node.start_mark,
        )
    return SafeConstructor.construct_yaml_int(loader, node)


def _refuse_underscore_number(loader, node):
    raise yaml.MarkedYAMLError(
        None,
        None,
        "a number with '_' in it is not accepted (YAML 1.1 reads 1_000 as 1000, "
        "YAML 1.2 as text): write 1000, or quote it if it is text",
        node.start_mark,
    )


for _loader in {_StrictLoader, _StrictCLoader}:
    _loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
    _loader.add_constructor(_UNDERSCORE_TAG, _refuse_underscore_number)


def parse_yaml(text: str, source: str = "<string>"):
    """Parse YAML text with the strict safe loader; errors name ``source`` and the line."""
    source = printable(source)
    try:
        # (yaml.load takes any loader class; the stubs name only PyYAML's own)
        return yaml.load(text, Loader=_StrictCLoader)  # pyright: ignore[reportArgumentType]
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        what = printable(" ".join(str(p) for p in (exc.context, exc.problem) if p))
        raise ConfigError(f"{source}: {where}{what}") from None
    except yaml.reader.ReaderError as exc:  # characters YAML does not allow (NUL, ESC, ...)
        char = exc.character if isinstance(exc.character, int) else ord(exc.character[:1] or " ")
        raise ConfigError(
            f"{source}: character #x{char:04x} at offset {exc.position} is not "
            f"accepted: {exc.reason}"
        ) from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{source}: not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise ConfigError(f"{source}: nesting too deep") from None
    except UnicodeError:  # lone surrogates in a str given to parse_yaml directly
        raise ConfigError(f"{source}: not valid Unicode text") from None


def open_regular(path, max_bytes: int, what: str = "file"):
    """Open ``path`` for binary reading only if it is a regular file of at most ``max_bytes``.

    The file is opened without blocking (a FIFO, a terminal or a device never makes this wait)
    and its kind and size are checked on the open descriptor (``fstat``), so a path swapped
    between a check and the open, or ``/dev/stdin``, gets the same checks.  Errors are
    :class:`~omnikin.errors.ConfigError` naming the path: ``not a regular file``, ``file is N
    bytes; the limit is M bytes``, ``cannot read: <reason>``.  Callers still read at most
    ``max_bytes + 1`` bytes (a file may grow while it is read).
    """
    shown = printable(path)
    flags = (
        os.O_RDONLY
        | getattr(os, "O_NONBLOCK", 0)
        | getattr(os, "O_NOCTTY", 0)
        | getattr(os, "O_CLOEXEC", 0)
    )
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise ConfigError(f"{shown}: cannot read: {exc.strerror or exc}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ConfigError(f"{shown}: not a regular file")
        if st.st_size > max_bytes:
            raise ConfigError(
                f"{shown}: {what} is {st.st_size} bytes; the limit is {max_bytes} bytes"
            )
        os.set_blocking(fd, True)
        note_read(path, st)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` (see :func:`open_regular`)."""
    with open_regular(path, max_bytes, what) as fh:
        try:
            raw = fh.read(max_bytes + 1)
        except OSError as exc:
            raise ConfigError(f"{printable(path)}: cannot read: {exc.strerror or exc}") from None
        if recording():
            note_read(path, os.fstat(fh.fileno()), hashlib.sha256(raw).hexdigest())
    if len(raw) > max_bytes:
        raise ConfigError(
            f"{printable(path)}: {what} is larger than the limit of {max_bytes} bytes"
        )
    return raw


def read_yaml(path, *, max_bytes: int = MAX_FILE_BYTES):
    """Read and parse a YAML data file; kind and size are checked before anything is read."""
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"path = {describe_path(path)}: expected a file name")
    p = Path(path)
    raw = read_regular(p, max_bytes)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{printable(p)}: not UTF-8 text (invalid byte at offset {exc.start})"
        ) from None
    return parse_yaml(text, str(p))


def describe_path(value) -> str:
    return (
        f"a {type(value).__name__} object" if not isinstance(value, (int, float)) else repr(value)
    )


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path beside ``path``; on success it is renamed onto ``path``.

    On any exception the temporary file is removed and ``path`` is untouched.  ``suffix`` defaults
    to the destination's, so writers that pick a format from the file name (matplotlib, Pillow)
    still do.  A system error (disk full, permissions) is raised as an ``OSError`` naming
    ``path``, not the hidden temporary file.
    """
    with atomic_paths(path, suffixes=None if suffix is None else (suffix,)) as (tmp,):
        yield tmp


@contextlib.contextmanager
def atomic_paths(*paths, suffixes=None):
    """Yield one temporary path beside each of ``paths``; when the block succeeds every file is
    flushed to disk first, then all are renamed into place, so a failure anywhere while writing
    (disk full, an error, Ctrl-C, SIGTERM) leaves every old output as it was — a CSV and its
    JSON are never left mismatched by a failed write.  Errors name the real destination."""
    dests = [Path(p) for p in paths]
    if recording():
        for dest in dests:
            hit = read_input(dest)
            if hit is not None:
                raise ConfigError(
                    f"{printable(dest)}: would overwrite an input of this command "
                    f"({printable(hit.path)})"
                )
    temps: list[str] = []
    current = dests[0] if dests else None
    try:
        for i, dest in enumerate(dests):
            current = dest
            dest.parent.mkdir(parents=True, exist_ok=True)
            sfx = (suffixes[i] if suffixes else None) or dest.suffix or ".tmp"
            _new_temporary(temps, prefix=f".{dest.name}.", suffix=sfx, dir=dest.parent)
        current = dests[0] if len(dests) == 1 else Path(", ".join(map(str, dests)))
        yield [Path(t) for t in temps]
        for dest, tmp in zip(dests, temps):
            current = dest
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            os.chmod(tmp, 0o644)
        for dest, tmp in zip(dests, temps):
            current = dest
            os.replace(tmp, dest)
            temps[temps.index(tmp)] = ""
    except OSError as exc:
        _remove(temps)
        name = None if exc.filename is None else str(exc.filename)
        if name is not None and name not in temps:
            raise
        real = current if name is None else dests[temps.index(name)]
        raise OSError(exc.errno, exc.strerror or str(exc), str(real)) from None
    except BaseException:
        _remove(temps)
        raise


@contextlib.contextmanager
def errors_name(path):
    """Give ``path`` to an ``OSError`` raised without a file name (a write to an open file that
    fills the disk), so that :func:`atomic_paths` can name the real destination."""
    try:
        yield
    except OSError as exc:
        if exc.filename is not None:
            raise
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None


def _new_temporary(temps: list, **where) -> None:
    """Create a temporary file and record it in ``temps`` with SIGINT, SIGTERM and SIGHUP held
    back meanwhile, so a signal can never leave a file that the clean-up does not know."""
    block = getattr(signal, "pthread_sigmask", None)
    held = {getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)}
    old = block(signal.SIG_BLOCK, held) if block is not None else None
    try:
        fd, tmp = tempfile.mkstemp(**where)
        os.close(fd)
        temps.append(tmp)
    finally:
        if block is not None:
            block(signal.SIG_SETMASK, old)


def _remove(temps) -> None:
    for tmp in temps:
        if tmp:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file + fsync + rename)."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def atomic_write_text(path, text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def json_safe(value):
    """``value`` with every non-finite float (and numpy float) replaced by ``None``, tuples by
    lists, numpy scalars and arrays by Python numbers and lists, recursively: strict JSON has no
    ``inf`` or ``NaN``.  What a ``null`` means is the field's to say (docs/hardening.md: an
    unreached settling time, a ratio with nothing to compare).

    >>> json_safe({"settling_time": float("inf"), "final": (0.5, float("nan"))})
    {'settling_time': None, 'final': [0.5, None]}
    """
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def json_text(data, *, indent: int | None = 2) -> str:
    """``data`` as strict JSON text (non-finite floats as ``null``, never ``NaN`` or
    ``Infinity``), indented, with one final newline: the one JSON writer of omnikin (files,
    ``--json`` output, manifests, reports)."""
    return json.dumps(json_safe(data), indent=indent, allow_nan=False) + "\n"


def write_json(path, data) -> Path:
    """Write ``data`` as indented strict JSON (non-finite floats as ``null``), atomically."""
    return atomic_write_text(path, json_text(data))
