"""The ``feeder-opt`` command line: a thin click group over the library.

Each command lives in its own module ``feeder_opt.cli.<name>`` listed in
:data:`_COMMANDS`, and exposes a click command as the module attribute
``command`` (or several as ``commands``). Modules that do not exist yet are
skipped, so a command is added by adding its module, without editing this file.

Library errors become messages here, at the edge, and nowhere else: wrap a
command's callback in :func:`report_errors` and any :class:`FeederError`
becomes ``error: <message>`` on stderr and exit code 1. Usage errors exit
with 2 (click), and a command may exit with its own code through
:func:`exit_with` (``design`` exits 3 when no feeder exists).
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import signal
from typing import NoReturn

import click

from .. import __version__
from ..errors import FeederError
from ..io.atomic import STDOUT_LABEL, WRITE_ERRNOS, flush_stdout
from ..io.safe_text import printable

__all__ = ["main", "run", "stop_once", "report_errors", "fail", "exit_with", "EXIT_OK", "EXIT_INVALID", "EXIT_USAGE", "EXIT_NO_FEEDER",
           "EXIT_INTERRUPTED"]

EXIT_OK = 0
EXIT_INVALID = 1
EXIT_USAGE = 2
EXIT_NO_FEEDER = 3
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report it

CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"]}

_COMMANDS = ("analyze", "design", "batch", "report", "layout", "simulate")


def fail(error: BaseException | str, code: int = EXIT_INVALID) -> NoReturn:
    """Print ``error: <message>`` (one line, control characters escaped) on stderr and exit with ``code``.

    Parameters
    ----------
    error : BaseException or str
        The error (its message is printed) or the message itself.
    code : int, optional
        The exit code.

    Returns
    -------
    NoReturn
        Never returns: raises ``click.exceptions.Exit``.
    """
    message = printable(" ".join(str(error).split("\n")).strip() or type(error).__name__)
    click.echo(f"error: {message}", err=True)
    raise click.exceptions.Exit(code)


def exit_with(code: int) -> NoReturn:
    """Leave a command with exit code ``code`` (after it printed its output).

    Parameters
    ----------
    code : int
        The exit code (``EXIT_NO_FEEDER``, ...).

    Returns
    -------
    NoReturn
        Never returns: raises ``click.exceptions.Exit``.
    """
    raise click.exceptions.Exit(code)


def stop_once(signum, frame) -> NoReturn:
    """Signal handler: the first Ctrl-C (or, in a batch, SIGTERM) stops the command; later ones are ignored.

    The first signal raises :class:`KeyboardInterrupt`, which :func:`report_errors`
    (and ``batch``, which first writes the records done so far) turns into
    ``interrupted`` and exit 130. A second one while the command stops used to
    cut that short: a traceback, ``Aborted!`` with exit 1, or the process killed
    by the signal (exit -2) after ``interrupted``, depending on when it came. So
    this handler ignores both signals that it handles from then on; the stop
    itself is short (a local batch terminates its workers), and SIGKILL or
    Ctrl-\\ (SIGQUIT) still end the process at once.

    Parameters
    ----------
    signum : int
        The signal's number (unused: SIGINT and SIGTERM stop alike).
    frame : frame or None
        The interrupted frame (unused).

    Returns
    -------
    NoReturn
        Never returns: raises ``KeyboardInterrupt``.
    """
    for sig in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(sig) is stop_once:
            signal.signal(sig, signal.SIG_IGN)
    raise KeyboardInterrupt


def report_errors(callback):
    """Decorate a command callback: a :class:`FeederError` becomes ``error: ...`` and exit 1.

    Also: Ctrl-C exits 130 (``interrupted``), and standard output that cannot
    take the output (a full disk, a closed pipe) is ``error: <stdout>: ...``, exit 1.

    Parameters
    ----------
    callback : callable
        A click command's callback.

    Returns
    -------
    callable
        The wrapped callback (same signature, ``functools.wraps``).
    """

    @functools.wraps(callback)
    def wrapper(*args, **kwargs):
        try:
            try:
                result = callback(*args, **kwargs)
            except click.exceptions.Exit:
                flush_stdout()
                raise
            flush_stdout()
            return result
        except FeederError as e:
            fail(e)
        except ModuleNotFoundError as e:  # an optional package (robust tuning, simulation, ...) is missing
            from ..extras import missing_extra

            if (missing := missing_extra(e)) is None:
                raise
            fail(missing)
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            raise click.exceptions.Exit(EXIT_INTERRUPTED) from None
        except OSError as e:
            if e.errno not in WRITE_ERRNOS:
                raise
            with contextlib.suppress(FeederError):
                flush_stdout()  # points stdout at /dev/null when it is what failed
            fail(f"{STDOUT_LABEL}: cannot write ({e.strerror or e})")

    return wrapper


@click.group(context_settings=CONTEXT_SETTINGS)
@click.version_option(__version__, "--version", prog_name="feeder-opt", message="%(prog)s %(version)s")
def main() -> None:
    """Design the shortest sensorless fence parts feeder for a polygonal part.

    Parts are JSON, DXF or SVG files (see models/README.md); the model (frames,
    push functions, exit models, fence length) is docs/model.md. Angles are
    degrees; human output goes to stdout, JSON to --json FILE (or - for
    stdout), logs to stderr.
    """


def run() -> None:
    """Run the ``feeder-opt`` program (its console script and ``python -m feeder_opt``).

    The same as :data:`main`, with Ctrl-C handled by :func:`stop_once` for the
    whole life of the process (a process started with SIGINT ignored, as by
    ``nohup`` or ``&``, keeps ignoring it). :data:`main` itself installs no
    handler, so calling it in-process (click's ``CliRunner``) leaves the
    caller's signals alone.

    Returns
    -------
    None
        Never returns normally: click's standalone mode ends the process with the
        command's exit code (``SystemExit``).
    """
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, stop_once)
    main(prog_name="feeder-opt")


def _register(group: click.Group, names=_COMMANDS) -> None:
    for name in names:
        modname = f"{__name__}.{name}"
        try:
            module = importlib.import_module(modname)
        except ModuleNotFoundError as e:
            if e.name == modname:
                continue  # that command is not written yet
            raise
        commands = getattr(module, "commands", None) or (
            (module.command,) if isinstance(getattr(module, "command", None), click.Command) else ())
        for cmd in commands:
            if cmd.name not in group.commands:
                group.add_command(cmd)


_register(main)
