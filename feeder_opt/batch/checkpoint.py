"""The output file kept up to date from a batch's spool: lines streamed in order, or the file rewritten.

:class:`SpooledOutput` stores each record in the :class:`~feeder_opt.batch.spool.Spool`
as it arrives, then either writes the lines now in order to a stream or, when it is
time, rewrites the output file atomically from the spool (a checkpoint), at most once
per ``max(every, 10 x the last rewrite's duration)`` seconds.
:func:`~feeder_opt.batch.run_batch` also has it rewritten at once and at the end
(:meth:`SpooledOutput.write`), also when the run is interrupted, so the file on disk
is always complete.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from ..io.atomic import write_chunks_atomic
from .jobs import CSV_COLUMNS

if TYPE_CHECKING:
    from .spool import Spool

__all__ = ["SpooledOutput"]


class SpooledOutput:
    """The output file ``out`` (``fmt`` jsonl or csv), or ordered lines on ``stream``, from a :class:`Spool`.

    ``add(pos, entry)`` takes an ``_Entry`` of :mod:`feeder_opt.batch.records`.
    The file is rewritten atomically from the spool (streamed, never held in
    memory) at once, then as results arrive but at most once per
    ``max(every, 10 x the last rewrite's duration)`` seconds, so rewriting
    takes at most about a tenth of the run whatever the catalogue's size, and
    at the end.

    Parameters
    ----------
    spool : Spool
        Where the records are kept.
    n : int
        This run's (part, exit model) keys, positions ``0 .. n - 1``.
    out : str or None
        The output file; None streams JSON lines to ``stream`` in position order.
    fmt : str
        ``jsonl`` or ``csv`` (a CSV file starts with its header).
    stream : file
        A text stream, used only without ``out``.
    every : float
        The least time between two rewrites of ``out``, in seconds.
    """

    def __init__(self, spool: Spool, n: int, out: str | None, fmt: str, stream, every: float) -> None:
        self.spool, self.n, self.out, self.fmt, self.stream = spool, n, out, fmt, stream
        self.every, self.last, self.cost, self.next = every, time.monotonic(), 0.0, 0

    def add(self, pos: int, entry) -> None:
        """Spool ``entry`` at ``pos``; then stream what is now in order, or rewrite ``out`` when it is time.

        Parameters
        ----------
        pos : int
            The record's position in the output file.
        entry : _Entry
            The record's output line and what the summary needs.

        Returns
        -------
        None
            The record is spooled; the lines now in order are on ``stream``, or
            ``out`` was rewritten if it was time.

        Raises
        ------
        OutputError
            It was time to rewrite ``out`` and it cannot be written.
        """
        self.spool.add(pos, entry.source, entry.exit, entry.status, entry.n_fences, entry.seconds, entry.line,
                       entry.row)
        if self.out is None:
            while self.next < self.n and (line := self.spool.line(self.next)) is not None:
                self.stream.write(line.decode("utf-8"))
                self.next += 1
            self.stream.flush()
        elif time.monotonic() - self.last >= max(self.every, 10 * self.cost):
            self.write()

    def write(self) -> None:
        """Rewrite ``out`` from the spool now (nothing without ``out``).

        Returns
        -------
        None
            ``out`` holds every spooled record, in position order.

        Raises
        ------
        OutputError
            ``out`` cannot be written (:func:`~feeder_opt.io.atomic.write_chunks_atomic`).
        """
        if self.out is None:
            return
        t0 = time.monotonic()
        head = ",".join(CSV_COLUMNS) + "\n" if self.fmt == "csv" else ""
        write_chunks_atomic(self.out, self.spool.chunks(head.encode("utf-8")))
        self.last = time.monotonic()
        self.cost = self.last - t0
