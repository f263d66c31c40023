"""A closed stdout cuts what is printed, never what is done.

``omnikin study s.yaml --out o | head -1``: ``head`` exits after one line and the next write to
stdout fails with ``EPIPE`` (``BrokenPipeError``).  Raised inside the command it would stop the
work half-way; instead :class:`PipeSafeStdout`, which stands in for ``sys.stdout`` while a
command runs, sends the write and every later one (and Python's flush at exit) to the null
device and lets the command go on.  The files are written as without the pipe, and the exit
status is the command's own: 0 only for work done.
"""

from __future__ import annotations

import contextlib
import os
import sys

__all__ = ["PipeSafeStdout", "pipe_safe_stdout"]


def silence_stdout(stream=None) -> None:
    """Point file descriptor 1 (or ``stream``'s) at the null device: what is still buffered, and
    everything written later, goes nowhere instead of failing."""
    stream = sys.stdout if stream is None else stream
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, stream.fileno())
        finally:
            os.close(devnull)


class PipeSafeStdout:
    """``sys.stdout`` whose ``write`` and ``flush`` survive a reader that went away.

    The first ``BrokenPipeError`` silences the descriptor (:func:`silence_stdout`), sets
    :attr:`pipe_closed`, and the write counts as done; everything else is the wrapped stream's
    (click sees a text stream of the same encoding and writes through it).
    """

    def __init__(self, stream) -> None:
        self._stream = stream
        self.pipe_closed = False

    def _lost(self) -> None:
        self.pipe_closed = True
        silence_stdout(self._stream)
        with contextlib.suppress(OSError, ValueError):  # what was buffered: to the null device
            self._stream.flush()

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._lost()
            return len(text)

    def writelines(self, lines) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._lost()

    def __getattr__(self, name):
        return getattr(self._stream, name)


@contextlib.contextmanager
def pipe_safe_stdout():
    """``sys.stdout`` is a :class:`PipeSafeStdout` for the block (the previous one after it)."""
    previous = sys.stdout
    if previous is None or isinstance(previous, PipeSafeStdout):
        yield previous
        return
    safe = PipeSafeStdout(previous)
    sys.stdout = safe
    try:
        yield safe
    finally:
        safe.flush()
        if sys.stdout is safe:
            sys.stdout = previous
