"""Guards the commands share: an output that is an input is a usage error (exit 2)."""

from __future__ import annotations

import click

from ..io.atomic import output_clash
from ..io.safe_text import printable

__all__ = ["refuse_overwriting_inputs", "shown"]


def refuse_overwriting_inputs(outputs: dict, inputs) -> None:
    """Raise a usage error when an output in ``outputs`` (option name -> path) is one of ``inputs``.

    Same file means same device and inode, so links to an input are caught;
    two outputs naming one file are refused the same way.
    """
    clash = output_clash(outputs, inputs)
    if clash is not None:
        name, path = clash
        raise click.UsageError(f"{name} {printable(outputs[name])} is the same file as {printable(path)}, "
                               f"which this run reads or writes; refusing to overwrite it")


def shown(text) -> str:
    """``text`` for a rich console: control characters escaped (:func:`printable`), rich markup escaped."""
    from rich.markup import escape

    return escape(printable(text))
