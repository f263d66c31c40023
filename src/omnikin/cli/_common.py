"""Helpers shared by the CLI commands."""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

import click

from .._checks import printable, show
from ..errors import ConfigError

#: Scenario stems whose ``simulate`` outputs would take another command's output names
#: (``sweep`` writes ``x.sweep.csv`` and ``x.sweep.png``; ``simulate`` writes ``*.metrics.json``).
RESERVED_STEMS = (".sweep", ".metrics")

#: Runs with at least this many steps show a progress bar (on a terminal only).
PROGRESS_MIN_STEPS = 20_000


def echo(message="", *, err: bool = False, nl: bool = True) -> None:
    r"""``click.echo`` for every line the CLI prints: control characters (terminal escapes such
    as ``ESC ]0;…BEL``, carriage returns, bidi overrides, U+2028) are escaped as ``\x1b``,
    ``\r``, ``\u202e``, so nothing a file holds — a robot, wheel or scenario name, a path, an
    error message quoting a value — can drive the terminal.  Newlines separate lines as usual.
    """
    text = str(message)
    if not text.replace("\n", "").isprintable():
        text = "\n".join(printable(line) for line in text.split("\n"))
    click.echo(text, err=err, nl=nl)


def output_path(out_dir: str | Path, name: str) -> Path:
    """``out_dir/name``, refusing names that would leave ``out_dir`` (``..``, absolute, slashes)."""
    base = Path(out_dir)
    candidate = Path(name)
    if candidate.is_absolute() or len(candidate.parts) != 1 or name in ("", ".", ".."):
        raise ConfigError(f"output name {show(name)}: must be a plain file name inside {base}")
    try:
        resolved = (base / candidate).resolve()
        inside = resolved.parent == base.resolve()
    except (RuntimeError, OSError):  # a symlink loop (Python raises RuntimeError)
        raise ConfigError(
            f"{printable(base / candidate)}: a symbolic link loop: not a usable output path"
        ) from None
    if not inside:
        raise ConfigError(f"output name {name!r}: would be written outside {base}")
    return base / candidate


def _identity(path):
    """(device, inode) of an existing ``path`` (symbolic links followed), else ``None``."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return st.st_dev, st.st_ino


def check_output_files(outputs, inputs=(), option: str = "--out") -> None:
    """Refuse, before any work, outputs that would overwrite an input of the command
    (``simulate run.csv --out .``), two outputs that are one file, an output that is a
    dangling symbolic link, a symlink loop or a folder, or a file that cannot be replaced.

    The inputs are ``inputs`` and every file the command has read so far (the CLI records
    them: :func:`omnikin.files.recording_reads`), such as the robot file and the recorded
    path a scenario names.  An output is the same file as an input when it has its device
    and inode (a hard link, a symbolic link, ``./x`` for ``x``), or, if it does not exist
    yet, the same resolved name.  Call it after the inputs are loaded and before any work.
    """
    from ..files import reads_in_progress

    ins = {}  # resolved name -> shown name
    ids = {}  # (device, inode) -> shown name
    for f in reads_in_progress():
        ins.setdefault(f.real, f.path)
        ids.setdefault((f.device, f.inode), f.path)
    for p in inputs:
        with contextlib.suppress(OSError, RuntimeError, ValueError):
            ins[os.path.realpath(p)] = p
        key = _identity(p)
        if key is not None:
            ids[key] = p
    seen = {}
    seen_ids = {}
    for out in outputs:
        if out is None:
            continue
        shown = printable(out)
        try:
            real = os.path.realpath(out, strict=False)
        except (OSError, RuntimeError):
            raise ConfigError(f"{option} {shown}: a symbolic link loop") from None
        if os.path.islink(out) and not os.path.exists(out):
            raise ConfigError(
                f"{option} {shown}: a symbolic link to a missing file (or a "
                f"loop): remove it or choose another --out"
            )
        key = _identity(out)
        hit = ids.get(key) if key is not None else None
        hit = ins.get(real) if hit is None else hit
        if hit is not None:
            raise ConfigError(
                f"{option} {shown}: would overwrite the input "
                f"{printable(hit)}: choose another {option}"
            )
        twin = seen_ids.get(key) if key is not None else None
        twin = seen.get(real) if twin is None else twin
        if twin is not None:
            raise ConfigError(f"{option} {shown}: the same file as {printable(twin)}")
        seen[real] = out
        if key is not None:
            seen_ids[key] = out
        if os.path.isdir(out):
            raise ConfigError(f"{option} {shown}: is a folder, not a file")
        if os.path.exists(out) and not os.access(os.path.dirname(real) or ".", os.W_OK):
            raise ConfigError(f"{option} {shown}: its folder is not writable")


def check_inputs_outside(folder, option: str = "--out") -> None:
    """Refuse, before any work, an output ``folder`` whose files the command writes by names of
    its own (a study's chunk files) when an input of the command lies inside it."""
    from ..files import reads_in_progress

    try:
        base = os.path.realpath(folder)
    except (OSError, RuntimeError, ValueError):
        return
    for f in reads_in_progress():
        if os.path.commonpath([base, f.real]) == base:
            raise ConfigError(
                f"{option} {printable(folder)}: holds the input {printable(f.path)}, "
                f"which the command could overwrite: choose another --out"
            )


def check_output_dir(out: str | Path, option: str = "--out", *, file: bool = False) -> Path:
    """Refuse, before any work, an output folder (or, with ``file=True``, the folder of an output
    file) that cannot be created or written: its nearest existing ancestor must be a writable
    folder.  Nothing is created here."""
    base = Path(out)
    probe = (base.parent if file else base).absolute()
    if file:
        check_output_files([base], option=option)
    while not probe.exists() and probe != probe.parent:
        if probe.is_symlink():  # dangling, or a loop: mkdir would fail after the work
            raise ConfigError(
                f"{option} {printable(base)}: {printable(probe)} is a symbolic "
                f"link to nothing (or a loop)"
            )
        probe = probe.parent
    if not probe.is_dir():
        raise ConfigError(f"{option} {printable(base)}: {printable(probe)} is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ConfigError(f"{option} {printable(base)}: {printable(probe)} is not writable")
    return base


@contextlib.contextmanager
def progress_bar(label: str, total_steps: int):
    """A click progress bar on stderr when it is a terminal and the run is long; else nothing.

    Yields a ``progress(k, K)`` callback (or ``None``).
    """
    if total_steps < PROGRESS_MIN_STEPS or not sys.stderr.isatty():
        yield None
        return
    with click.progressbar(length=total_steps, label=label, file=sys.stderr) as bar:
        done = [0]

        def update(k, _total):
            bar.update(k - done[0])
            done[0] = k

        yield update


def use_agg_backend() -> None:
    """Non-interactive matplotlib backend for the CLI (no window, no display needed), and the
    CLI's own settings for the rest of the command: matplotlib's defaults, whatever a local
    ``matplotlibrc`` or ``MPLBACKEND`` says (no ``text.usetex``, no LaTeX run), and no maths
    text (``$...$`` in a name, a file name or ``--title`` is printed as written)."""
    if "matplotlib" not in sys.modules:  # an unknown MPLBACKEND breaks the import itself
        os.environ["MPLBACKEND"] = "Agg"
    import warnings

    with warnings.catch_warnings():  # a local matplotlibrc's bad lines: ignored
        warnings.simplefilter("ignore")
        import matplotlib

    matplotlib.use("Agg", force=True)
    settings = matplotlib.rc_context()
    ctx = click.get_current_context(silent=True)
    if ctx is not None:  # restored when the command ends
        ctx.with_resource(settings)
    else:
        settings.__enter__()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        matplotlib.rcdefaults()
    matplotlib.rcParams.update({"text.usetex": False, "text.parse_math": False})


def warn_target_demand(scenario, label: str) -> None:
    """One line on stderr when the scenario's target needs more than its wheel limits (the run
    still happens: every controller reports the limited steps)."""
    demand = scenario.wheel_demand
    if demand is not None and not demand.within_limits:
        echo(
            f"omnikin: warning: {printable(label)}: {demand.message()}; no controller can "
            f"follow it there (the run marks those steps: saturation, controller flags)",
            err=True,
        )
