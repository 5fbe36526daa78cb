"""The batch run: :func:`run_batch` writes a catalogue's records to a file; the closing summary.

:func:`run_batch` designs every part file under the paths given into JSON lines or CSV,
spooled to disk and checkpointed atomically (:mod:`feeder_opt.batch.checkpoint`),
continues a file with ``--resume``, and writes the report index; :func:`summary_lines`
is the terminal's closing summary. The records' file formats, and reading an output
file back for ``--resume``, are :mod:`feeder_opt.batch.records`.
"""

from __future__ import annotations

import contextlib
import heapq
import os
import sys
import time
from collections import Counter
from dataclasses import dataclass, replace

from ..errors import InvalidArgumentError
from ..io.atomic import exclusive_lock
from ..report.histogram import fence_histogram
from ..search.model import FeederModel
from .jobs import STATUSES
from .checkpoint import SpooledOutput as _Output
from .spool import Spool
from .inputs import (
    SpooledJobs,
    _prepare,
    find_part_files,
    make_jobs,
    walk_part_files,
)
from .pool import _run_jobs
from .records import _entry, _format_of, _read_existing
from .records import (  # noqa: F401 -- importable from here as before the split (tests use _Entry, _csv_row)
    _OLDEST_CSV,
    _Entry,
    _check_model,
    _check_read,
    _csv_row,
    _csv_text,
    _num,
    _numbers,
    _read_csv,
    _read_jsonl,
)

__all__ = ["BatchRun", "run_batch", "summary_lines"]

# ----------------------------------------------------------------------------- the batch
@dataclass
class BatchRun:
    """What :func:`run_batch` did: the final records in file order and counts.

    ``entries`` is a sequence of this run's records in file order; from
    :func:`run_batch` it is read from the run's spool on disk when iterated
    (see :mod:`feeder_opt.batch.spool`), not a list in memory.

    Attributes
    ----------
    entries : sequence
        The records of this run's parts in file order (each with ``source``,
        ``exit``, ``status``, ``n_fences``, ``seconds``, its output line and CSV row).
    designed : int
        Records designed by this run.
    skipped : int
        Records of this run's parts kept from ``out`` by ``resume``, not redone.
    dropped : int
        Always 0 (kept for callers).
    kept_other : int
        Records of other parts or exit models kept in ``out`` by ``resume``.
    seconds : float
        Wall time of the whole run.
    workers : int
        Worker processes used (the cluster's threads with a Dask client).
    out : str or None
        The output file, None when the records went to a stream.
    exits : tuple of str
        The exit models designed for.
    """

    entries: list
    designed: int = 0
    skipped: int = 0
    dropped: int = 0  # always 0: resume keeps what it does not redo (the field stays for callers)
    kept_other: int = 0  # records of other parts or exit models kept in --out by resume
    seconds: float = 0.0
    workers: int = 0
    out: str | None = None
    exits: tuple = ()

    @property
    def counts(self) -> Counter:
        """Records per status (the spool counts them without reading every record)."""
        counted = getattr(self.entries, "status_counts", None)  # the spool counts without reading every record
        return Counter(counted() if counted is not None else (e.status for e in self.entries))

    @property
    def parts(self) -> int:
        """How many part files the entries are of."""
        n_parts = getattr(self.entries, "n_parts", None)  # the spool counts them without a set in memory
        return n_parts() if n_parts is not None else len({e.source for e in self.entries})

    @property
    def exit_code(self) -> int:
        """0 when no record is an error, else 1."""
        return 1 if self.counts["error"] else 0


def run_batch(paths, model: FeederModel | None = None, *, out: str | None = None, resume: bool = False,
              exits=None, workers: int | None = None, robust: bool = False, uncertainty=None, cap: int = 50,
              checkpoint_seconds: float = 2.0, on_result=None, stream=None, reports=None,
              symmetry_tol: float | None = None, cad_options: dict | None = None, client=None) -> BatchRun:
    """Design every part file under ``paths`` and write one record per (part, exit model).

    ``out`` ends in ``.jsonl`` or ``.csv``; without it, JSON lines go to ``stream``
    (default stdout) in file order as soon as they are known. The records are
    spooled to disk (:mod:`feeder_opt.batch.spool`), not kept in memory; the file
    is rewritten atomically from the spool at once, as results arrive but at most
    once per ``max(checkpoint_seconds, 10 x the last rewrite's duration)``, and at
    the end, also when the run is interrupted (KeyboardInterrupt propagates after
    the write).
    With ``resume``, records already in ``out`` for these parts are kept and not
    redone; records of other parts or exit models are kept as they were, after
    this run's (resume never drops a record it did not recompute). ``on_result(result, done, total)``
    is called once with ``result=None, done=0`` and then after each new record
    (for a progress bar). With ``reports`` (a folder, created if needed) every
    designed part also gets an HTML report there, and ``index.html`` in it lists
    every record with a link to its report (written at the end, also when
    interrupted; resumed records keep the reports they had). ``symmetry_tol``
    is that of :func:`~feeder_opt.make_part` for every part; ``cad_options``
    (``chord_tol``, ``layer``, ``element``) go to :func:`~feeder_opt.read_part`
    for every DXF and SVG part. With ``client`` (a ``distributed.Client``) the
    parts are designed on its Dask cluster (see :mod:`feeder_opt.batch.dask_pool`):
    the same records, ``workers`` ignored.

    Parameters
    ----------
    paths : iterable of str or PathLike
        Part files (JSON, DXF, SVG) and folders searched for them.
    model : FeederModel, optional
        The feeder model of every design (default ``FeederModel()``).
    out : str, optional
        The output file (``.jsonl`` or ``.csv``); None streams JSON lines to ``stream``.
    resume : bool
        Keep the records already in ``out`` for these parts and design only the rest.
    exits : str or sequence of str, optional
        The exit models to design for, ``"all"`` for every one (default: the model's own).
    workers : int, optional
        Processes of the local pool (default: the CPUs this process may use).
    robust : bool
        Tune every design's fence angles for margin (:func:`~feeder_opt.robust.most_robust_feeder`).
    uncertainty : Uncertainty, optional
        The uncertainty the robust tuning assumes.
    cap : int
        The most designs per part compared by the robust tuning.
    checkpoint_seconds : float
        The least time between two rewrites of ``out``.
    on_result : callable, optional
        ``on_result(result, done, total)``: progress, once at the start and after each record.
    stream : file, optional
        Where JSON lines go without ``out`` (default stdout).
    reports : str, optional
        A folder for one HTML report per designed part and ``index.html``.
    symmetry_tol : float, optional
        Passed to :func:`~feeder_opt.make_part` for every part.
    cad_options : dict, optional
        ``chord_tol``, ``layer``, ``element`` for DXF and SVG parts.
    client : distributed.Client, optional
        Design on this Dask cluster instead of the local pool.

    Returns
    -------
    BatchRun
        The records (read from the spool on demand), their counts and the run's time.

    Raises
    ------
    ValueError
        ``out`` does not end in ``.jsonl`` or ``.csv``, ``resume`` without
        ``out``, or a bad ``workers``, exit model or ``symmetry_tol`` (as
        :func:`~feeder_opt.batch.design_many`).
    ClusterError
        With ``client``: its workers cannot run this feeder-opt, or the
        scheduler is lost during the run (the records so far are written).
    ModelFormatError
        ``resume`` and ``out`` holds records that are not batch records or were
        designed with other options.
    OutputError
        ``out`` cannot be written, or another run is writing it (an exclusive
        lock on ``.<name>.lock`` beside it is held for the whole run).
    """
    t0 = time.perf_counter()
    fmt = _format_of(out) if out is not None else "jsonl"
    if resume and out is None:
        raise InvalidArgumentError("resume needs an output file")
    settings, exits, workers = _prepare(model, exits, workers, robust, uncertainty, cap, reports, symmetry_tol)
    settings = replace(settings, read_options=tuple(sorted((cad_options or {}).items())))
    if client is not None:
        from .dask_pool import cluster_threads

        workers = cluster_threads(client)
    spool = Spool()
    try:
        if settings.reports is None:  # the file list in the spool too, jobs made as they are sent
            jobs: SpooledJobs | list = SpooledJobs(spool, spool.add_files(walk_part_files(paths)), exits)
        else:  # report names need every file's name at once
            jobs = make_jobs(find_part_files(paths), exits, True)
        with exclusive_lock(out) if out is not None else contextlib.nullcontext():
            return _run_locked(t0, fmt, resume, settings, exits, workers, spool, jobs, out, stream,
                               checkpoint_seconds, on_result, client)
    except BaseException:
        spool.close()
        raise


def _load(spool: Spool, jobs, out, fmt, settings, resume: bool) -> None:
    """Give this run's keys positions ``0 .. len(jobs) - 1`` and, with ``resume``, spool the kept records."""
    spool.add_keys((j.item, j.exit) for j in jobs)
    if resume:
        with spool.transaction():
            for key, e in _read_existing(out, fmt, settings.model, settings.symmetry_tol, settings.read_options):
                spool.add_keys([key])  # another part's record: the next position after this run's, once
                pos = spool.position(*key)
                assert pos is not None  # just added
                spool.add(pos, key[0], key[1], e.status, e.n_fences, e.seconds, e.line, e.row)


def _run_locked(t0, fmt, resume, settings, exits, workers, spool, jobs, out, stream, checkpoint_seconds, on_result,
                client):
    _load(spool, jobs, out, fmt, settings, resume)
    n = len(jobs)
    output = _Output(spool, n, out, fmt, stream or sys.stdout, checkpoint_seconds)
    skipped = spool.count(0, n)
    todo = (j for i, j in enumerate(jobs) if not spool.has(i))  # lazily: the spool is asked, not a set
    run = BatchRun([], skipped=skipped, kept_other=spool.count(n), workers=max(1, min(workers, n - skipped)),
                   out=out, exits=exits)
    output.write()  # at once: an unwritable --out fails before any work, a resumed file is tidied
    if on_result is not None:
        on_result(None, 0, n - skipped)
    try:
        with contextlib.closing(_run_jobs(todo, settings, run.workers, client)) as results:
            for res in results:
                output.add(res.index * len(exits) + exits.index(res.exit), _entry(res.record, fmt))  # make_jobs' order
                run.designed += 1
                if on_result is not None:
                    on_result(res, run.designed, n - skipped)
    finally:
        output.write()
        run.entries, run.seconds = spool.entries(n), time.perf_counter() - t0
        if settings.reports is not None:
            _write_index(run, settings, jobs, interrupted=sys.exc_info()[0] is not None)
    return run


def _write_index(run: BatchRun, settings, jobs, *, interrupted: bool) -> None:
    """``index.html`` in the report folder; while an exception unwinds, a failure here stays quiet."""
    from ..report.catalogue import write_catalogue

    names = {(os.path.normpath(j.source or ""), j.exit): j.report for j in jobs}
    links = {}
    for e in run.entries:
        name = names.get((e.source, e.exit))
        if name and os.path.isfile(os.path.join(settings.reports, name)):
            links[(e.source, e.exit)] = name
    try:
        write_catalogue(os.path.join(settings.reports, "index.html"), run, links, settings.model,
                        interrupted=interrupted)
    except Exception:  # noqa: BLE001 -- never mask the interruption that is unwinding
        if not interrupted:
            raise


# ----------------------------------------------------------------------------- the summary
def _histogram(entries, exits) -> list[str]:
    cols, hist = fence_histogram(entries, exits)
    head = ["exit", *(str(c) for c in cols)]
    rows = [[e, *map(str, row)] for e, row in hist]
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    fmt = lambda r: "  " + "  ".join(c.ljust(w) if i == 0 else c.rjust(w)  # noqa: E731
                                     for i, (c, w) in enumerate(zip(r, widths, strict=True)))
    return ["parts by number of fences:", fmt(head), *map(fmt, rows)]


def summary_lines(run: BatchRun, *, slowest: int = 5) -> list[str]:
    """The closing summary: parts by status, fence-count histogram per exit model, slowest parts.

    Parameters
    ----------
    run : BatchRun
        A finished (or interrupted) batch run.
    slowest : int
        How many of the slowest parts to list.

    Returns
    -------
    list of str
        The summary's lines, for the terminal.
    """
    n, c = len(run.entries), run.counts
    parts = run.parts
    rate = f", {run.designed / run.seconds:.1f}/s" if run.designed and run.seconds > 0 else ""
    lines = [f"batch: {parts} part{'s' if parts != 1 else ''}, {n} record{'s' if n != 1 else ''} "
             f"({', '.join(run.exits)}); {run.designed} designed in {run.seconds:.1f} s with "
             f"{run.workers} worker{'s' if run.workers != 1 else ''}{rate}"]
    if run.skipped or run.kept_other:
        lines.append(f"resumed: {run.skipped} record{'s' if run.skipped != 1 else ''} kept from {run.out}"
                     + (f", and {run.kept_other} of other parts or exit models kept as they were"
                        if run.kept_other else ""))
    lines.append("status: " + ", ".join(f"{c[s]} {s}" for s in STATUSES))
    if n:
        lines += _histogram(run.entries, run.exits)
    timed = heapq.nsmallest(slowest, (e for e in run.entries if e.seconds is not None), key=lambda e: -e.seconds)
    if timed:
        lines += ["slowest:", *(f"  {e.seconds:8.2f} s  {e.source} ({e.exit})" for e in timed)]
    return lines

