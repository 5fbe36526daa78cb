"""A batch's records on disk, not in memory: an SQLite spool in the temporary folder.

Every record of a run (the kept ones of ``--resume`` and the new ones as they
arrive, in any order) is one row of the spool, keyed by its position in the
output file; the output is then written by streaming the rows in that order
(:meth:`Spool.chunks`), so the client holds a few pages of the spool, never the
catalogue's records. Positions ``0 .. n - 1`` are this run's (part, exit model)
pairs in input order; records of other parts kept by ``--resume`` follow, in the
order they had. A position holds one record: a new one replaces a kept one, so
no record is written twice.

The spool is a file in the temporary folder (:func:`tempfile.gettempdir`,
``$TMPDIR``), about the size of the output file, unlinked as soon as it is
open (no journal: nothing else is written beside it), so its space is freed
when the :class:`Spool` is closed or collected, or the process ends in any way (its :class:`SpooledEntries` keep it
alive for the closing summary). It is scratch: the output file is the durable
copy (see :mod:`feeder_opt.batch.checkpoint` for how often it is rewritten).

>>> s = Spool()
>>> s.add_keys([("a.json", "band"), ("b.json", "band")])
>>> s.add(1, "b.json", "band", "ok", 1, 0.5, "B\\n", {"name": "b"})
>>> s.add(0, "a.json", "band", "error", None, None, "A\\n", {"name": "a"})
>>> b"".join(s.chunks()).decode(), s.position("b.json", "band"), s.position("c.json", "band")
('A\\nB\\n', 1, None)
>>> [e.status for e in s.entries(2)], s.entries(2).n_parts(), s.entries(2).status_counts()
(['error', 'ok'], 2, {'error': 1, 'ok': 1})
>>> s.close()
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sqlite3
import tempfile
import weakref
from collections.abc import Iterable, Iterator, Sequence

from .checkpoint import SpooledOutput
from .inputs import SpooledJobs
from .records import _Entry

__all__ = ["Spool", "SpooledEntries", "SpooledJobs", "SpooledOutput", "CHUNK_BYTES"]

CHUNK_BYTES = 1 << 20  # the output is written in pieces of about this size

_SCHEMA = """
CREATE TABLE keys (source BLOB, exit TEXT, pos INTEGER, PRIMARY KEY (source, exit)) WITHOUT ROWID;
CREATE TABLE files (absolute BLOB PRIMARY KEY, sortkey BLOB, path BLOB) WITHOUT ROWID;
CREATE INDEX files_order ON files (sortkey);
CREATE TABLE rec (pos INTEGER PRIMARY KEY, source BLOB, exit TEXT, status TEXT, n_fences INTEGER,
                  seconds REAL, line BLOB, row TEXT);
"""


def _b(text: str) -> bytes:
    return text.encode("utf-8", "surrogatepass")  # a path of undecodable bytes round-trips


def _s(data: bytes) -> str:
    return data.decode("utf-8", "surrogatepass")


def _cleanup(db: sqlite3.Connection, folder: str) -> None:
    db.close()
    shutil.rmtree(folder, ignore_errors=True)


class Spool:
    """The records of one batch run, by position in the output file (see the module docstring).

    Attributes
    ----------
    folder : str
        The temporary folder the spool's file was made in (removed at once).
    db : sqlite3.Connection
        The open spool (its file already unlinked).
    n_keys : int
        Positions given to keys so far (:meth:`add_keys`).
    """

    def __init__(self) -> None:
        self.folder = tempfile.mkdtemp(prefix="feeder-opt-spool-")
        self.db = sqlite3.connect(os.path.join(self.folder, "records.sqlite"), isolation_level=None,
                                  check_same_thread=False)  # used by one thread; collected by whichever runs the GC
        self.db.executescript("PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF; PRAGMA temp_store=FILE;" + _SCHEMA)
        os.unlink(os.path.join(self.folder, "records.sqlite"))  # open, without a name: even a SIGKILL leaves nothing
        os.rmdir(self.folder)
        self.n_keys = 0
        self._close = weakref.finalize(self, _cleanup, self.db, self.folder)

    def close(self) -> None:
        """Remove the spool (also done when it is collected).

        Returns
        -------
        None
            Closing again does nothing.
        """
        self._close()

    def add_keys(self, keys: Iterable[tuple[str, str]]) -> None:
        """Give ``(source, exit)`` keys the next positions, in order; a key seen before keeps its own.

        Parameters
        ----------
        keys : iterable of tuple of (str, str)
            A part's source (normalised path, or name) and an exit model.

        Returns
        -------
        None
            :attr:`n_keys` counts the positions given so far.
        """
        with self.transaction():
            for source, exit in keys:
                cur = self.db.execute("INSERT OR IGNORE INTO keys VALUES (?, ?, ?)", (_b(source), exit, self.n_keys))
                self.n_keys += cur.rowcount

    @contextlib.contextmanager
    def transaction(self) -> Iterator[None]:
        """Many inserts as one transaction (each insert is its own otherwise); inside another, nothing more.

        Yields
        ------
        None
            While the transaction is open; it is committed on leaving, also
            when the block raises (what was stored is kept).
        """
        if self.db.in_transaction:
            yield
            return
        self.db.execute("BEGIN")
        try:
            yield
        finally:
            self.db.execute("COMMIT")  # also after an error: what was stored is kept, as single inserts would be

    def add_files(self, found: Iterable[tuple[str, str]]) -> int:
        """Store ``(absolute path, path)`` pairs, the first path of each absolute one; how many files there are.

        :meth:`files` then gives them in :func:`~feeder_opt.batch.find_part_files`'
        order (by path components), from the disk.

        Parameters
        ----------
        found : iterable of tuple of (str, str)
            ``(absolute path, path)`` pairs, as
            :func:`~feeder_opt.batch.inputs.walk_part_files` yields them.

        Returns
        -------
        int
            The number of distinct files stored now (by absolute path).
        """
        with self.transaction():
            for absolute, path in found:
                key = b"\0".join(_b(c) for c in path.split(os.sep))  # UTF-8 keeps code-point order; NUL sorts first
                self.db.execute("INSERT OR IGNORE INTO files VALUES (?, ?, ?)", (_b(absolute), key, _b(path)))
        return self.db.execute("SELECT COUNT(*) FROM files").fetchone()[0]

    def files(self) -> Iterator[str]:
        """The stored paths, sorted as :func:`~feeder_opt.batch.find_part_files` sorts them.

        Yields
        ------
        str
            Each stored file's path, once.
        """
        for (path,) in self.db.execute("SELECT path FROM files ORDER BY sortkey"):
            yield _s(path)

    def position(self, source: str, exit: str) -> int | None:
        """The position of a key, or None when it has none.

        Parameters
        ----------
        source : str
            The part's source (normalised path, or name).
        exit : str
            The exit model.

        Returns
        -------
        int or None
            The key's position in the output file (from :meth:`add_keys`).
        """
        row = self.db.execute("SELECT pos FROM keys WHERE source = ? AND exit = ?", (_b(source), exit)).fetchone()
        return None if row is None else row[0]

    def add(self, pos: int, source: str, exit: str, status: str, n_fences: int | None, seconds: float | None,
            line: str, row: dict) -> None:
        """Store the record at ``pos`` (replacing the one there): its output line and what the summary needs.

        Parameters
        ----------
        pos : int
            Its position in the output file.
        source : str
            The part's source (normalised path, or name).
        exit : str
            The exit model.
        status : str
            ``ok``, ``infeasible`` or ``error``.
        n_fences : int or None
            The design's number of fences (None: no feeder, or an error).
        seconds : float or None
            Wall time of the job, in seconds.
        line : str
            The record's line of the output file, newline included.
        row : dict
            The record as its CSV row (column name to text).

        Returns
        -------
        None
        """
        self.db.execute("INSERT OR REPLACE INTO rec VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                        (pos, _b(source), exit, status, n_fences, seconds, line.encode("utf-8"), json.dumps(row)))

    def has(self, pos: int) -> bool:
        """Whether a record is stored at ``pos``.

        Parameters
        ----------
        pos : int
            The position asked about (as :meth:`position` gives it).

        Returns
        -------
        bool
            True when :meth:`add` stored a record there.
        """
        return self.db.execute("SELECT 1 FROM rec WHERE pos = ?", (pos,)).fetchone() is not None

    def line(self, pos: int) -> bytes | None:
        """The output line stored at ``pos`` (UTF-8), or None.

        Parameters
        ----------
        pos : int
            A position in the output file.

        Returns
        -------
        bytes or None
            The line, newline included; None when no record is stored there.
        """
        row = self.db.execute("SELECT line FROM rec WHERE pos = ?", (pos,)).fetchone()
        return None if row is None else row[0]

    def count(self, lo: int = 0, hi: int | None = None) -> int:
        """How many records are stored at positions ``lo <= pos < hi``.

        Parameters
        ----------
        lo : int
            The first position counted.
        hi : int, optional
            The position after the last one counted (None: no bound).

        Returns
        -------
        int
        """
        hi = 2**62 if hi is None else hi
        return self.db.execute("SELECT COUNT(*) FROM rec WHERE pos >= ? AND pos < ?", (lo, hi)).fetchone()[0]

    def chunks(self, head: bytes = b"") -> Iterator[bytes]:
        """``head``, then every stored line in position order, in pieces of about :data:`CHUNK_BYTES`.

        Parameters
        ----------
        head : bytes
            Written first (a CSV header, or nothing).

        Yields
        ------
        bytes
            Whole lines, about :data:`CHUNK_BYTES` at a time (the last piece
            may be shorter or empty); their concatenation is the output file.
        """
        piece, size = [head], len(head)
        for (line,) in self.db.execute("SELECT line FROM rec ORDER BY pos"):
            piece.append(line)
            size += len(line)
            if size >= CHUNK_BYTES:
                yield b"".join(piece)
                piece, size = [], 0
        yield b"".join(piece)

    def entries(self, n: int) -> SpooledEntries:
        """The records at positions below ``n`` (this run's parts), as a read-only sequence.

        Parameters
        ----------
        n : int
            The number of this run's (part, exit model) keys.

        Returns
        -------
        SpooledEntries
            Read from this spool when accessed; holding it keeps the spool open.
        """
        return SpooledEntries(self, n)


class SpooledEntries(Sequence):
    """The records of a run's own parts in file order, read from the spool when asked for.

    Each item is an ``_Entry`` of :mod:`feeder_opt.batch.records`, built anew at
    each access. Holding this object keeps the spool.

    Parameters
    ----------
    spool : Spool
        Where the records are.
    n : int
        Positions below ``n`` are this run's (part, exit model) keys.
    """

    def __init__(self, spool: Spool, n: int) -> None:
        self.spool, self.n = spool, n
        self._len = spool.count(0, n)

    def __len__(self) -> int:
        return self._len

    def _select(self, tail: str, args: tuple) -> Iterator:
        sql = f"SELECT source, exit, status, n_fences, seconds, line, row FROM rec WHERE pos < ? ORDER BY pos {tail}"
        for source, exit, status, n_fences, seconds, line, row in self.spool.db.execute(sql, (self.n, *args)):
            yield _Entry(_s(source), exit, status, n_fences, seconds, line.decode("utf-8"), json.loads(row))

    def __iter__(self) -> Iterator:
        return self._select("", ())

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError("entry index out of range")
        return next(self._select("LIMIT 1 OFFSET ?", (i,)))

    def status_counts(self) -> dict:
        """How many entries have each status.

        Returns
        -------
        dict
            Status (``ok``, ``infeasible``, ``error``) to count; statuses with no entry are left out.
        """
        sql = "SELECT status, COUNT(*) FROM rec WHERE pos < ? GROUP BY status"
        return dict(self.spool.db.execute(sql, (self.n,)).fetchall())

    def n_parts(self) -> int:
        """How many distinct part files the entries are of.

        Returns
        -------
        int
        """
        sql = "SELECT COUNT(DISTINCT source) FROM rec WHERE pos < ?"
        return self.spool.db.execute(sql, (self.n,)).fetchone()[0]
