"""The files a command has read: a record that its outputs are checked against.

While :func:`recording_reads` is active, :func:`omnikin.files.open_regular` (and so
:func:`~omnikin.files.read_regular` and :func:`~omnikin.files.read_yaml`, which robot,
scenario, study and ros2 parameter files, recorded paths and result CSVs go through; a URDF is
read by ``interop.urdf`` itself, and the CLI names it as an input) records each file it opens:
the name, the resolved name, device and inode, and the SHA-256 of the bytes when the file is read
whole.  The CLI runs every command inside one (``omnikin.cli.main``) and refuses, before any
work, an output that is one of these files; :func:`omnikin.files.atomic_paths` refuses to replace
one whatever the caller checked; a study fingerprints the digests (docs/hardening.md).

No numpy or yaml here: the CLI imports this module before any command.
"""

from __future__ import annotations

import contextlib
import os
import threading
from dataclasses import dataclass

__all__ = [
    "FileRead",
    "ReadLog",
    "note_read",
    "read_input",
    "reads_in_progress",
    "recording",
    "recording_reads",
]


@dataclass(frozen=True)
class FileRead:
    """A file read while a :class:`ReadLog` was active.

    Attributes
    ----------
    path : the name it was opened by
    real : that name with every symbolic link resolved (``os.path.realpath``)
    device, inode : ``st_dev`` and ``st_ino`` of the open file (hard links share them)
    sha256 : hex SHA-256 of the bytes read when the file was read whole, else ``None``
    """

    path: str
    real: str
    device: int
    inode: int
    sha256: str | None = None


class ReadLog:
    """The files read while it was active (see :func:`recording_reads`), in the order of their
    first read; a file read twice is one entry (the last digest wins)."""

    def __init__(self) -> None:
        self._files: dict[tuple[int, int], FileRead] = {}

    def _add(self, entry: FileRead) -> None:
        key = (entry.device, entry.inode)
        if key in self._files and entry.sha256 is None:
            return
        self._files[key] = entry

    @property
    def files(self) -> tuple[FileRead, ...]:
        return tuple(self._files.values())

    def match(self, path) -> FileRead | None:
        """The recorded file that ``path`` names: the same inode (a hard link, a symbolic link,
        another spelling of the name), or, for a path that does not exist yet, the same
        resolved name (also for a file replaced since it was read).  ``None`` if ``path``
        names none of them."""
        try:
            st = os.stat(path)
        except (OSError, ValueError):
            st = None
        if st is not None:
            hit = self._files.get((st.st_dev, st.st_ino))
            if hit is not None:
                return hit
        try:
            real = os.path.realpath(path)
        except (OSError, ValueError, RuntimeError):
            return None
        return next((f for f in self._files.values() if f.real == real), None)


_LOGS: list[ReadLog] = []
_LOGS_LOCK = threading.Lock()


@contextlib.contextmanager
def recording_reads():
    """Record every file read (by :func:`open_regular`, :func:`read_regular`, :func:`read_yaml`)
    in this process while the block runs; yields the :class:`ReadLog`.

    Meanwhile :func:`atomic_paths` (and every atomic writer) refuses to replace a recorded file:
    a command never writes over what it read.  Logs nest; each sees the reads of its block.

    >>> import tempfile, pathlib
    >>> from omnikin.errors import ConfigError
    >>> from omnikin.files import atomic_write_text, read_yaml
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> (folder / "r.yaml").write_text("a: 1\\n")
    5
    >>> with recording_reads() as log:
    ...     data = read_yaml(folder / "r.yaml")
    ...     try:
    ...         atomic_write_text(folder / "r.yaml", "a: 2\\n")
    ...     except ConfigError as exc:
    ...         print(str(exc).replace(str(folder), "DIR"))
    DIR/r.yaml: would overwrite an input of this command (DIR/r.yaml)
    >>> [f.path == str(folder / "r.yaml") for f in log.files]
    [True]
    """
    log = ReadLog()
    with _LOGS_LOCK:
        _LOGS.append(log)
    try:
        yield log
    finally:
        with _LOGS_LOCK:
            _LOGS.remove(log)


def reads_in_progress() -> tuple[FileRead, ...]:
    """Every file recorded by the active :func:`recording_reads` blocks (none outside them)."""
    with _LOGS_LOCK:
        logs = list(_LOGS)
    seen: dict[tuple[int, int], FileRead] = {}
    for log in logs:
        for f in log.files:
            seen.setdefault((f.device, f.inode), f)
    return tuple(seen.values())


def read_input(path) -> FileRead | None:
    """The file read in an active :func:`recording_reads` block that ``path`` names (the same
    inode, else the same resolved name), else ``None``."""
    with _LOGS_LOCK:
        logs = list(_LOGS)
    for log in logs:
        hit = log.match(path)
        if hit is not None:
            return hit
    return None


def recording() -> bool:
    """Whether a :func:`recording_reads` block is active (a cheap test before any hashing)."""
    return bool(_LOGS)


def note_read(path, st, digest: str | None = None) -> None:
    """Record that ``path`` (``os.stat_result`` ``st`` of the open file) was read, with the
    SHA-256 ``digest`` of its bytes when it was read whole; nothing outside a block."""
    with _LOGS_LOCK:
        logs = list(_LOGS)
    if not logs:
        return
    try:
        real = os.path.realpath(path)
    except (OSError, ValueError, RuntimeError):
        real = os.path.abspath(path)
    entry = FileRead(str(path), real, st.st_dev, st.st_ino, digest)
    with _LOGS_LOCK:
        for log in logs:
            log._add(entry)
