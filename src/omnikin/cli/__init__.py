"""The ``omnikin`` command line: parse → call the library → print or save.

Commands are loaded lazily (``omnikin --help`` imports no plotting or physics code).  Every
:class:`~omnikin.OmnikinError` becomes one line on stderr and exit status 2; an unexpected error
exits 1 with a short message and the hint to rerun with ``--debug`` (which shows the traceback).
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import signal
import sys
import threading
import warnings

import click

from .._reads import recording_reads
from ._pipe import pipe_safe_stdout
from ..errors import OmnikinError
from .._checks import printable
from ._common import echo

__all__ = ["main", "cli"]

#: command name → (module, attribute, one-line help).  Modules live beside this file.
COMMANDS = {
    "check": (
        "check",
        "check",
        "Describe a robot file: wheels, rank, conditioning, G(θ); draw it.",
    ),
    "simulate": ("simulate", "simulate", "Run a scenario file; write CSV and metrics JSON."),
    "reproduce": ("reproduce", "reproduce", "Reproduce the paper's Figures 7-12 and a report."),
    "plot": ("plot", "plot", "Re-plot a saved simulation CSV as the three panels."),
    "animate": ("animate", "animate", "Animate a scenario as a GIF or MP4."),
    "sweep": ("sweep", "sweep", "Sweep controller gains over a scenario (batch engine)."),
    "bench": ("bench", "bench", "Run the benchmarks and print a table of ratios."),
    "physics": ("physics", "physics", "Validate the kinematics on a MuJoCo roller-level model."),
    "import-urdf": ("import_urdf", "import_urdf", "Make a robot file from a URDF (or xacro) file."),
    "import-ros2": (
        "import_ros2",
        "import_ros2",
        "Make a robot file from ros2 controller parameters.",
    ),
    "export": (
        "export",
        "export",
        "Export a robot file: ros2 (ros2_control parameters), wpilib, c.",
    ),
    "compare": ("compare", "compare", "Run one scenario with several controllers; table + figure."),
    "limits": ("limits", "limits", "Top speeds of a robot under a wheel speed limit (exact)."),
    "drivetrain": (
        "drivetrain",
        "drivetrain",
        "Top speed, acceleration, sprints, current draw from motors, mass, friction.",
    ),
    "sysid": (
        "sysid",
        "sysid",
        "Fit k_S, k_V, k_A per wheel from logged SysId tests (speeds, voltages).",
    ),
    "ik": ("ik", "ik", "Wheel speeds for a velocity or body twist (inverse kinematics)."),
    "fk": ("fk", "fk", "Body twist and residual for wheel speeds (forward kinematics)."),
    "study": ("study", "study", "Run a design/robustness study (Dask or in-process), resumable."),
    "serve": ("serve", "serve", "Serve the robot designer page in the browser (omnikin[web])."),
    "examples": ("examples", "examples", "Copy the example robots, scenarios and studies out."),
    "log": ("log", "log", "Robot logs: convert recorded logs into omnikin's log CSV."),
    "odometry": ("odometry", "odometry", "Dead-reckon logs against their ground truth."),
    "calibrate": ("calibrate", "calibrate", "Calibrate a robot file from logs with ground truth."),
}


class _LazyGroup(click.Group):
    def list_commands(self, ctx):
        return sorted(name for name, spec in COMMANDS.items() if self._exists(spec[0]))

    @staticmethod
    def _exists(module: str) -> bool:
        return importlib.util.find_spec(f"{__name__}.{module}") is not None

    def get_command(self, ctx, name):
        spec = COMMANDS.get(name)
        if spec is None or not self._exists(spec[0]):
            return None
        return getattr(importlib.import_module(f"{__name__}.{spec[0]}"), spec[1])

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except BrokenPipeError:  # not stdout's (that one never raises: cli._pipe)
            raise PipeClosed() from None

    def format_commands(self, ctx, formatter):
        rows = [(n, COMMANDS[n][2]) for n in self.list_commands(ctx)]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


@click.group(
    cls=_LazyGroup,
    context_settings={"help_option_names": ["-h", "--help"]},
    invoke_without_command=True,
)
@click.version_option(package_name="omnikin")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
@click.pass_context
def cli(ctx: click.Context, debug: bool) -> None:
    """omnikin: kinematics, control and simulation of omni/mecanum robots."""
    if ctx.invoked_subcommand is None:  # bare ``omnikin``: the normal help, exit 0
        echo(ctx.get_help())


def _one_line(text) -> str:
    """``text`` on one line, whitespace collapsed, control characters escaped (``\\x1b``)."""
    return printable(" ".join(str(text).split()))


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    echo(f"omnikin: warning: {_one_line(message)}", err=True)


def _debug_warning(message, category, filename, lineno, file=None, line=None):
    """With ``--debug``: the warning's class and source line too, escaped all the same."""
    echo(
        f"omnikin: warning: {category.__name__}: {_one_line(message)} ({_one_line(filename)}:"
        f"{lineno})",
        err=True,
    )


class PipeClosed(Exception):
    """A pipe the command wrote to (not stdout: :mod:`omnikin.cli._pipe`) closed under it."""


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP arrived: raised where the program is, so that every temporary file is
    removed on the way out exactly as for Ctrl-C (SIGINT)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, _frame):
    raise Terminated(signum)


@contextlib.contextmanager
def _clean_exit_on_signals():
    """SIGTERM and SIGHUP raise :class:`Terminated` for the command's duration (main thread
    only; the previous handlers come back afterwards)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    for name in ("SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is not None:
            previous[sig] = signal.signal(sig, _terminate)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def main(argv=None) -> int:
    """Entry point of the ``omnikin`` console script; returns the exit status.

    A closed stdout (``| head``) cuts what is printed, never what is done: the rest of the
    output goes to the null device and the command runs to its end, files written, with its
    own exit status (:mod:`omnikin.cli._pipe`).  Another pipe closing under the command is an
    error (status 2: the work was not done).  SIGTERM and SIGHUP end it like Ctrl-C, temporary
    files removed, with status 128 + the signal number.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args
    try:
        with pipe_safe_stdout(), _clean_exit_on_signals(), recording_reads():
            return _main(args, debug)  # recording_reads: outputs never overwrite these
    except (BrokenPipeError, PipeClosed):
        with contextlib.suppress(OSError):
            echo(
                "omnikin: error: a pipe closed before the command finished: its work is not done",
                err=True,
            )
        return 2
    except Terminated as exc:
        with contextlib.suppress(OSError):
            echo(f"omnikin: terminated ({signal.Signals(exc.signum).name})", err=True)
        return 128 + exc.signum


def _main(args, debug: bool) -> int:
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _debug_warning if debug else _one_line_warning
            # without standalone mode click returns the code of ``click.exceptions.Exit``
            # (``physics`` exits 1 on a failed check) instead of raising it
            status = cli.main(args=args, prog_name="omnikin", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return int(exc.exit_code or 0)
    except (BrokenPipeError, PipeClosed):
        raise
    except click.exceptions.Abort as exc:
        if isinstance(exc.__cause__, Terminated):
            raise exc.__cause__ from None
        echo("omnikin: aborted", err=True)
        return 130
    except click.UsageError as exc:
        hint = (
            f" (see 'omnikin {exc.ctx.command_path.split(' ', 1)[-1]} --help')"
            if (exc.ctx is not None and " " in exc.ctx.command_path)
            else " (see 'omnikin --help')"
        )
        echo(f"omnikin: error: {_one_line(exc.format_message())}{hint}", err=True)
        return 2
    except click.ClickException as exc:
        echo(f"omnikin: error: {_one_line(exc.format_message())}", err=True)
        return 2
    except OmnikinError as exc:
        if debug:
            raise
        echo(f"omnikin: error: {_one_line(exc)}", err=True)
        return 2
    except OSError as exc:  # the system refused a read or a write (disk full, permissions)
        if debug:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        echo(f"omnikin: error: {_one_line(where + (exc.strerror or str(exc)))}", err=True)
        return 2
    except KeyboardInterrupt as exc:
        if isinstance(exc, Terminated):
            raise
        echo("omnikin: interrupted", err=True)
        return 130
    except Exception as exc:
        if debug:
            raise
        text = _one_line(exc)
        text = text if len(text) <= 200 else text[:197] + "..."
        echo(
            f"omnikin: internal error: {type(exc).__name__}: {text} "
            f"(rerun with --debug for the traceback)",
            err=True,
        )
        return 1
    return status if isinstance(status, int) else 0


def run() -> None:  # console-script target
    sys.exit(main())
