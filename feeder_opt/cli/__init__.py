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

import functools
import importlib
from typing import NoReturn

import click

from .. import __version__
from ..errors import FeederError

__all__ = ["main", "report_errors", "fail", "exit_with", "EXIT_OK", "EXIT_INVALID", "EXIT_USAGE", "EXIT_NO_FEEDER"]

EXIT_OK = 0
EXIT_INVALID = 1
EXIT_USAGE = 2
EXIT_NO_FEEDER = 3

CONTEXT_SETTINGS = {"help_option_names": ["-h", "--help"]}

_COMMANDS = ("analyze", "design", "batch", "report", "simulate")


def fail(error: BaseException | str, code: int = EXIT_INVALID) -> NoReturn:
    """Print ``error: <message>`` (one line) on stderr and exit with ``code``."""
    message = " ".join(str(error).split("\n")).strip() or type(error).__name__
    click.echo(f"error: {message}", err=True)
    raise click.exceptions.Exit(code)


def exit_with(code: int) -> NoReturn:
    """Leave a command with exit code ``code`` (after it printed its output)."""
    raise click.exceptions.Exit(code)


def report_errors(callback):
    """Decorate a command callback: a :class:`FeederError` becomes ``error: ...`` and exit 1."""

    @functools.wraps(callback)
    def wrapper(*args, **kwargs):
        try:
            return callback(*args, **kwargs)
        except FeederError as e:
            fail(e)

    return wrapper


@click.group(context_settings=CONTEXT_SETTINGS)
@click.version_option(__version__, "--version", prog_name="feeder-opt", message="%(prog)s %(version)s")
def main() -> None:
    """Design the shortest sensorless fence parts feeder for a polygonal part.

    Parts are JSON files (see models/README.md). Angles are degrees; human
    output goes to stdout, JSON to --json FILE (or - for stdout), logs to stderr.
    """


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
