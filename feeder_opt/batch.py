"""Batch design of part catalogues: :func:`design_many` and the engine of ``feeder-opt batch``.

Every (part, exit model) pair is one job, run in a pool of worker processes.
Nothing is lost: a part that cannot be read, that hits the time limit or that
raises anything at all becomes a record with ``"status": "error"`` and its
reason; a worker process that dies takes no other part with it (the parts it
shared the pool with are re-run one at a time, so the one that kills its worker
is found and recorded). This module is the batch's isolation boundary, the one
place besides the command line that turns any exception into a message.

:func:`run_batch` writes the records of a catalogue to a JSON-lines or CSV file,
sorted by source path and exit model, by rewriting a temporary file and renaming
it over the output every few seconds, so an interrupted run always leaves a
complete file that ``resume=True`` continues.

Examples
--------
>>> from feeder_opt import make_part
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]], name="rect")
>>> results = design_many([rect], exits="all", workers=2)  # a generator: results as they complete
>>> sorted((r.exit, r.status, r.n_fences) for r in results)
[('band', 'ok', 2), ('belt', 'ok', 2), ('fence', 'ok', 2)]

In a script, call it under ``if __name__ == "__main__":``: the worker processes
import the main module (Python's ``forkserver`` and ``spawn`` start methods).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import multiprocessing
import os
import signal
import sys
import time
from collections import Counter, deque
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field

from .errors import FeederError, ModelFormatError
from .geometry.polygon import Part
from .io.design_json import DESIGN_SCHEMA, design_to_json
from .io.jsonout import write_text_atomic
from .io.parts import SUPPORTED_SUFFIXES, read_part
from .mechanics.exits import EXIT_MODELS
from .search.design import shortest_feeder
from .search.model import FeederModel

__all__ = ["BatchResult", "BatchRun", "CSV_COLUMNS", "STATUSES", "default_workers", "design_many",
           "find_part_files", "run_batch", "summary_lines"]

STATUSES = ("ok", "infeasible", "error")
CSV_COLUMNS = ("source", "name", "exit", "status", "n_fences", "angles_deg", "final_orientation_deg",
               "margin_deg", "seconds", "error", "reason", "friction", "angle_min_deg", "angle_max_deg",
               "angle_step_deg", "max_fences")
_MODEL_COLUMNS = CSV_COLUMNS[-5:]
HARD_LIMIT_FACTOR, HARD_LIMIT_GRACE = 2.0, 10.0  # a worker's own alarm: 2 x time limit + 10 s
_IN_WORKER = False


# ----------------------------------------------------------------------------- jobs and results
@dataclass(frozen=True)
class _Settings:
    model: FeederModel
    robust: bool = False
    uncertainty: object = None
    cap: int = 50


@dataclass(frozen=True)
class _Job:
    index: int  # position of the part in the input
    item: object  # a path (str) or a Part
    exit: str

    @property
    def source(self) -> str | None:
        return self.item.source if isinstance(self.item, Part) else self.item

    @property
    def label(self) -> str:
        return self.item.label if isinstance(self.item, Part) else self.item


@dataclass(frozen=True, eq=False)
class BatchResult:
    """One part under one exit model.

    Attributes
    ----------
    index : int
        Position of the part in the input (parts found under a folder count in sorted order).
    source : str or None
        The part file (None for a :class:`~feeder_opt.Part` given without one).
    name, exit, status : str
        ``status`` is ``ok``, ``infeasible`` or ``error``.
    error : str or None
        The one-line message of an error.
    seconds : float
        Wall time of the job in its worker (read, design, tune, JSON).
    record : dict
        The design JSON plus ``status``, ``error`` (errors only) and ``seconds``.
    """

    index: int
    source: str | None
    name: str
    exit: str
    status: str
    error: str | None
    seconds: float
    record: dict = field(repr=False)

    @property
    def n_fences(self) -> int | None:
        return self.record.get("n_fences")


def _stem(label: str) -> str:
    return os.path.splitext(os.path.basename(label))[0]


def _error_record(job: _Job, model: FeederModel, part, message: str) -> dict:
    name = part.name if part is not None else _stem(job.label)
    return {"schema": DESIGN_SCHEMA, "part": {"name": name, "source": job.source}, "model": model.to_json(),
            "feasible": None, "n_fences": None, "fences": [], "final": None, "status": "error", "error": message}


def _design_record(part: Part, model: FeederModel, settings: _Settings) -> dict:
    """Mirror of ``feeder-opt design``: the shortest feeder, or the most robust of them."""
    if settings.robust:
        from .robust import most_robust_feeder

        best, _, _ = most_robust_feeder(part, model, settings.uncertainty, cap=settings.cap)
        design, robust = best.design, (best if best.design.feasible else None)
    else:
        design, robust = shortest_feeder(part, model), None
    record = design_to_json(design, robust=robust)
    record["status"] = "ok" if design.feasible else "infeasible"
    return record


class _HardTimeout(BaseException):
    """Raised by a worker's alarm (a BaseException, so no ``except Exception`` swallows it)."""


@contextlib.contextmanager
def _hard_limit(limit: float | None):
    """In a worker process, stop whatever runs after ``2 x limit + 10`` seconds."""
    if not (_IN_WORKER and limit and hasattr(signal, "setitimer")):
        yield
        return
    seconds = HARD_LIMIT_FACTOR * limit + HARD_LIMIT_GRACE

    def alarm(signum, frame):
        raise _HardTimeout(seconds)

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _design_job(job: _Job, settings: _Settings) -> dict:
    """Run in a worker: one part under one exit model, always a record."""
    t0 = time.perf_counter()
    model = settings.model.replace(exit=job.exit)
    part = None
    try:
        with _hard_limit(model.time_limit):
            part = job.item if isinstance(job.item, Part) else read_part(job.item)
            record = _design_record(part, model, settings)
            json.dumps(record, allow_nan=False)  # a record that cannot be written is an error now
    except _HardTimeout as e:
        record = _error_record(job, model, part, f"{job.label}: stopped at the hard time limit ({e.args[0]:g} s)")
    except FeederError as e:
        record = _error_record(job, model, part, " ".join(str(e).split()))
    except Exception as e:  # noqa: BLE001 -- the batch boundary: one part's bug must not end the batch
        record = _error_record(job, model, part, f"{job.label}: internal error ({type(e).__name__}: {e})")
    record["seconds"] = round(time.perf_counter() - t0, 6)
    return record


def _result(job: _Job, record: dict) -> BatchResult:
    return BatchResult(index=job.index, source=job.source, name=record["part"]["name"], exit=job.exit,
                       status=record["status"], error=record.get("error"), seconds=record.get("seconds", 0.0),
                       record=record)


# ----------------------------------------------------------------------------- the pool
def _init_worker(robust: bool) -> None:
    global _IN_WORKER
    _IN_WORKER = True
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops the workers
    if robust:  # import the solvers once per worker, not inside the first part's time
        with contextlib.suppress(ImportError):
            import cvxpy  # noqa: F401


def _context():
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")  # no fork() of a threaded parent; cheap workers
        ctx.set_forkserver_preload(["feeder_opt.batch"])
        return ctx
    return multiprocessing.get_context()


def _new_pool(workers: int, settings: _Settings) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers, mp_context=_context(), initializer=_init_worker,
                               initargs=(settings.robust,))


def _processes(pool) -> list:
    return list((getattr(pool, "_processes", None) or {}).values())  # private: the executor cannot kill


def _close_pool(pool, *, kill: bool) -> None:
    procs = _processes(pool) if kill else []
    pool.shutdown(wait=not kill, cancel_futures=True)
    for p in procs:
        p.terminate()
    for p in procs:
        p.join(2)


def _outcome(fut, job: _Job, settings: _Settings):
    """A result, or None when the pool broke under the job."""
    exc = fut.exception()
    if isinstance(exc, BrokenProcessPool):
        return None
    if exc is not None:  # e.g. a part that cannot be pickled
        model = settings.model.replace(exit=job.exit)
        return _result(job, _error_record(job, model, None, f"{job.label}: internal error ({type(exc).__name__}: {exc})"))
    return _result(job, fut.result())


def _collect(running: dict, settings: _Settings, lost: list):
    """Yield the results of the finished jobs in ``running`` (removing them); broken ones go to ``lost``."""
    for fut in [f for f in running if f.done()]:
        job = running.pop(fut)
        res = _outcome(fut, job, settings)
        if res is None:
            lost.append(job)
        else:
            yield res


def _run_pool(queue: deque, settings: _Settings, workers: int, lost: list):
    """Run jobs from ``queue`` until it is empty or the pool breaks (its jobs then go to ``lost``)."""
    pool, running, clean = _new_pool(workers, settings), {}, False
    try:
        while (queue or running) and not lost:
            while queue and len(running) < 2 * workers:
                job = queue.popleft()
                try:
                    running[pool.submit(_design_job, job, settings)] = job
                except BrokenProcessPool:
                    lost.append(job)
                    break
            if running:
                wait(running, return_when=FIRST_COMPLETED)
            yield from _collect(running, settings, lost)
        if lost:
            wait(running)  # a broken pool fails every job it still holds
            yield from _collect(running, settings, lost)
        clean = not lost
    finally:
        _close_pool(pool, kill=not clean)


def _death(procs) -> str:
    codes = [p.exitcode for p in procs if p.exitcode not in (None, 0)]
    if codes and codes[0] < 0:
        with contextlib.suppress(ValueError):
            return f" (killed by {signal.Signals(-codes[0]).name})"
        return f" (killed by signal {-codes[0]})"
    return f" (exit code {codes[0]})" if codes else ""


def _run_alone(job: _Job, settings: _Settings) -> BatchResult:
    pool, clean = _new_pool(1, settings), False
    try:
        fut = pool.submit(_design_job, job, settings)
        procs = _processes(pool)
        wait([fut])
        res = _outcome(fut, job, settings)
        clean = True
    finally:
        _close_pool(pool, kill=not clean)
    if res is None:
        message = f"{job.label}: the worker process died while designing this part{_death(procs)}"
        res = _result(job, _error_record(job, settings.model.replace(exit=job.exit), None, message))
    return res


def _execute(jobs, settings: _Settings, workers: int):
    queue = deque(jobs)
    while queue:
        lost = []
        yield from _run_pool(queue, settings, workers, lost)
        for job in sorted(lost, key=lambda j: (j.index, EXIT_MODELS.index(j.exit))):
            yield _run_alone(job, settings)  # the one that kills its worker again is the culprit


# ----------------------------------------------------------------------------- inputs
def _path_key(path: str):
    return tuple(os.path.normpath(path).split(os.sep))


def find_part_files(paths) -> list[str]:
    """The part files under ``paths``, sorted, each once.

    Folders are searched recursively for files ending in one of
    :data:`~feeder_opt.io.parts.SUPPORTED_SUFFIXES` (entries starting with ``.``
    are skipped); a file given explicitly is kept whatever its suffix, so that
    reading it reports what is wrong with it.
    """
    found = {}
    for p in paths:
        p = os.fspath(p)
        if os.path.isdir(p):
            for root, dirs, files in os.walk(p):
                dirs[:] = [d for d in dirs if not d.startswith(".")]
                for f in files:
                    if not f.startswith(".") and os.path.splitext(f)[1].lower() in SUPPORTED_SUFFIXES:
                        path = os.path.normpath(os.path.join(root, f))
                        found.setdefault(os.path.abspath(path), path)
        else:
            found.setdefault(os.path.abspath(p), os.path.normpath(p))
    return sorted(found.values(), key=_path_key)


def _exits(exits, model: FeederModel) -> tuple:
    if exits is None:
        return (model.exit,)
    exits = (exits,) if isinstance(exits, str) else tuple(exits)
    if "all" in exits:
        return EXIT_MODELS
    for e in exits:
        if e not in EXIT_MODELS:
            raise ValueError(f"'{e}' is not a valid exit model, must be one of {', '.join(EXIT_MODELS)} or all")
    return tuple(e for e in EXIT_MODELS if e in exits)


def _items(paths_or_parts) -> list:
    if isinstance(paths_or_parts, (str, os.PathLike, Part)):
        paths_or_parts = [paths_or_parts]
    items = []
    for x in paths_or_parts:
        items.extend([x] if isinstance(x, Part) else find_part_files([x]))
    return items


def default_workers() -> int:
    """The cores this process may use."""
    if hasattr(os, "process_cpu_count"):
        return os.process_cpu_count() or 1
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0)) or 1
    return os.cpu_count() or 1


def _prepare(model, exits, workers, robust, uncertainty, cap):
    model = model or FeederModel()
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return _Settings(model, bool(robust), uncertainty, cap), _exits(exits, model), workers or default_workers()


def design_many(paths_or_parts, model: FeederModel | None = None, *, exits=None, workers: int | None = None,
                robust: bool = False, uncertainty=None, cap: int = 50):
    """Design many parts in parallel; yield a :class:`BatchResult` per (part, exit model) as each completes.

    Parameters
    ----------
    paths_or_parts : iterable of str, PathLike or Part
        Part files, folders (searched with :func:`find_part_files`) and parts.
    model : FeederModel, optional
        Applied to every part; ``model.time_limit`` limits each search.
    exits : str or sequence of str, optional
        Exit models to design under (``"all"`` for all three); default ``model.exit``.
    workers : int, optional
        Worker processes (default: every core).
    robust, uncertainty, cap
        As ``feeder-opt design --robust``: the most robust of at most ``cap`` shortest designs.

    Results come in completion order; ``BatchResult.index`` is the part's input
    position. Closing the generator early stops the workers.
    """
    settings, exits, workers = _prepare(model, exits, workers, robust, uncertainty, cap)
    jobs = [_Job(i, item, e) for i, item in enumerate(_items(paths_or_parts)) for e in exits]
    return _execute(jobs, settings, max(1, min(workers, len(jobs))))


# ----------------------------------------------------------------------------- output files
@dataclass(frozen=True)
class _Entry:
    """One line of the output file, with what the summary needs."""

    source: str
    exit: str
    status: str
    n_fences: int | None
    seconds: float | None
    line: str


def _num(x) -> str:
    return "" if x is None else repr(float(x)) if isinstance(x, float) else str(x)


def _csv_row(record: dict) -> dict:
    part, model = record.get("part") or {}, record.get("model") or {}
    final, robust = record.get("final") or {}, record.get("robust") or {}
    row = {"source": part.get("source") or "", "name": part.get("name", ""), "exit": model.get("exit", ""),
           "status": record["status"], "n_fences": _num(record.get("n_fences")),
           "angles_deg": ";".join(_num(f["angle_deg"]) for f in record.get("fences") or []),
           "final_orientation_deg": _num(final.get("orientation_deg")), "margin_deg": _num(robust.get("margin_deg")),
           "seconds": _num(record.get("seconds")), "error": record.get("error") or "",
           "reason": record.get("reason") or ""}
    row.update({c: _num(model.get(c)) for c in _MODEL_COLUMNS})
    return row


def _csv_text(row: dict) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([row[c] for c in CSV_COLUMNS])
    return buf.getvalue()


def _entry(record: dict, fmt: str) -> _Entry:
    line = json.dumps(record, allow_nan=False) + "\n" if fmt == "jsonl" else _csv_text(_csv_row(record))
    return _Entry(os.path.normpath(record["part"]["source"] or record["part"]["name"]), record["model"]["exit"],
                  record["status"], record.get("n_fences"), record.get("seconds"), line)


def _format_of(path: str) -> str:
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".jsonl", ".csv"):
        raise ValueError(f"'{path}' is not a valid batch output, must end in .jsonl or .csv")
    return ext[1:]


def _read_jsonl(path: str, text: str, model_of) -> dict:
    out = {}
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            key = (os.path.normpath(rec["part"]["source"] or rec["part"]["name"]), rec["model"]["exit"])
            ok = rec["status"] in STATUSES
        except (json.JSONDecodeError, KeyError, TypeError):
            ok = False
        if not ok:
            raise ModelFormatError(f"{path}: line {n} is not a feeder-opt batch record")
        _check_model(path, n, rec["model"], model_of(key[1]))
        out[key] = _Entry(key[0], key[1], rec["status"], rec.get("n_fences"), rec.get("seconds"), line + "\n")
    return out


def _read_csv(path: str, text: str, model_of) -> dict:
    rows = csv.DictReader(io.StringIO(text))
    if tuple(rows.fieldnames or ()) != CSV_COLUMNS:
        raise ModelFormatError(f"{path}: not a feeder-opt batch CSV, expected the header {','.join(CSV_COLUMNS)}")
    out = {}
    for n, row in enumerate(rows, 2):
        if row["status"] not in STATUSES or None in row.values():
            raise ModelFormatError(f"{path}: line {n} is not a feeder-opt batch record")
        _check_model(path, n, row, {c: _num(v) for c, v in model_of(row["exit"]).items()})
        key = (os.path.normpath(row["source"] or row["name"]), row["exit"])
        out[key] = _Entry(key[0], key[1], row["status"], int(row["n_fences"]) if row["n_fences"] else None,
                          float(row["seconds"]) if row["seconds"] else None, _csv_text(row))
    return out


def _check_model(path: str, n: int, got: dict, want: dict) -> None:
    for key, value in want.items():
        if key != "exit" and got.get(key) != value:
            raise ModelFormatError(f"{path}: line {n} was designed with {key} {got.get(key)}, not {value}; "
                                   f"run without --resume to start afresh")


def _read_existing(path: str, fmt: str, model: FeederModel) -> dict:
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            text = fh.read()
    except FileNotFoundError:
        return {}
    except (OSError, UnicodeDecodeError) as e:
        raise ModelFormatError(f"{path}: cannot read ({getattr(e, 'strerror', None) or e})") from None
    model_of = lambda e: model.replace(exit=e).to_json() if e in EXIT_MODELS else {"exit": None}  # noqa: E731
    return (_read_jsonl if fmt == "jsonl" else _read_csv)(path, text, model_of)


# ----------------------------------------------------------------------------- the batch
@dataclass
class BatchRun:
    """What :func:`run_batch` did: the final records in file order and counts."""

    entries: list
    designed: int = 0
    skipped: int = 0
    dropped: int = 0
    seconds: float = 0.0
    workers: int = 0
    out: str | None = None
    exits: tuple = ()

    @property
    def counts(self) -> Counter:
        return Counter(e.status for e in self.entries)

    @property
    def exit_code(self) -> int:
        """0 when no record is an error, else 1."""
        return 1 if self.counts["error"] else 0


class _Output:
    """The output file (rewritten atomically now and then) or ordered lines on a stream."""

    def __init__(self, keys, out, fmt, existing, stream, every):
        self.keys, self.out, self.fmt, self.stream = keys, out, fmt, stream
        self.entries = {k: existing[k] for k in keys if k in existing}
        self.every, self.last, self.cost, self.next = every, time.monotonic(), 0.0, 0

    def add(self, key, entry) -> None:
        self.entries[key] = entry
        if self.out is None:
            while self.next < len(self.keys) and self.keys[self.next] in self.entries:
                self.stream.write(self.entries[self.keys[self.next]].line)
                self.next += 1
            self.stream.flush()
        elif time.monotonic() - self.last >= max(self.every, 10 * self.cost):
            self.write()

    def write(self) -> None:
        if self.out is None:
            return
        t0 = time.monotonic()
        head = ",".join(CSV_COLUMNS) + "\n" if self.fmt == "csv" else ""
        write_text_atomic(self.out, head + "".join(self.entries[k].line for k in self.keys if k in self.entries))
        self.last = time.monotonic()
        self.cost = self.last - t0

    def ordered(self) -> list:
        return [self.entries[k] for k in self.keys if k in self.entries]


def run_batch(paths, model: FeederModel | None = None, *, out: str | None = None, resume: bool = False,
              exits=None, workers: int | None = None, robust: bool = False, uncertainty=None, cap: int = 50,
              checkpoint_seconds: float = 2.0, on_result=None, stream=None) -> BatchRun:
    """Design every part file under ``paths`` and write one record per (part, exit model).

    ``out`` ends in ``.jsonl`` or ``.csv``; without it, JSON lines go to ``stream``
    (default stdout) in file order as soon as they are known. The file is rewritten
    atomically at least every ``checkpoint_seconds`` and at the end, also when the
    run is interrupted (KeyboardInterrupt propagates after the write).
    With ``resume``, records already in ``out`` for these parts are kept and not
    redone; records of other parts are dropped. ``on_result(result, done, total)``
    is called once with ``result=None, done=0`` and then after each new record
    (for a progress bar).

    Raises
    ------
    ModelFormatError
        ``resume`` and ``out`` holds records that are not batch records or were
        designed with other options.
    OutputError
        ``out`` cannot be written.
    """
    t0 = time.perf_counter()
    settings, exits, workers = _prepare(model, exits, workers, robust, uncertainty, cap)
    fmt = _format_of(out) if out is not None else "jsonl"
    if resume and out is None:
        raise ValueError("resume needs an output file")
    files = find_part_files(paths)
    jobs = [_Job(i, f, e) for i, f in enumerate(files) for e in exits]
    keys = [(j.item, j.exit) for j in jobs]
    existing = _read_existing(out, fmt, settings.model) if resume else {}
    output = _Output(keys, out, fmt, existing, stream or sys.stdout, checkpoint_seconds)
    todo = [j for j, k in zip(jobs, keys) if k not in output.entries]
    run = BatchRun([], skipped=len(jobs) - len(todo), dropped=len(set(existing) - set(keys)),
                   workers=max(1, min(workers, len(todo))), out=out, exits=exits)
    output.write()  # at once: an unwritable --out fails before any work, a resumed file is tidied
    if on_result is not None:
        on_result(None, 0, len(todo))
    try:
        with contextlib.closing(_execute(todo, settings, run.workers)) as results:
            for res in results:
                output.add((res.source, res.exit), _entry(res.record, fmt))
                run.designed += 1
                if on_result is not None:
                    on_result(res, run.designed, len(todo))
    finally:
        output.write()
        run.entries, run.seconds = output.ordered(), time.perf_counter() - t0
    return run


# ----------------------------------------------------------------------------- the summary
def _histogram(entries, exits) -> list[str]:
    counts = {e: Counter() for e in exits}
    for x in entries:
        counts.setdefault(x.exit, Counter())[x.n_fences if x.status == "ok" else x.status] += 1
    fences = sorted({k for c in counts.values() for k in c if isinstance(k, int)})
    cols = [*fences, "infeasible", "error"]
    head = ["exit", *(str(c) for c in cols)]
    rows = [[e, *(str(counts[e][c]) for c in cols)] for e in counts if counts[e]]
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    fmt = lambda r: "  " + "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))  # noqa: E731
    return ["parts by number of fences:", fmt(head), *map(fmt, rows)]


def summary_lines(run: BatchRun, *, slowest: int = 5) -> list[str]:
    """The closing summary: parts by status, fence-count histogram per exit model, slowest parts."""
    n, c = len(run.entries), run.counts
    parts = len({e.source for e in run.entries})
    rate = f", {run.designed / run.seconds:.1f}/s" if run.designed and run.seconds > 0 else ""
    lines = [f"batch: {parts} part{'s' if parts != 1 else ''}, {n} record{'s' if n != 1 else ''} "
             f"({', '.join(run.exits)}); {run.designed} designed in {run.seconds:.1f} s with "
             f"{run.workers} worker{'s' if run.workers != 1 else ''}{rate}"]
    if run.skipped:
        lines.append(f"resumed: {run.skipped} record{'s' if run.skipped != 1 else ''} kept from {run.out}"
                     + (f", {run.dropped} of other parts dropped" if run.dropped else ""))
    lines.append("status: " + ", ".join(f"{c[s]} {s}" for s in STATUSES))
    if n:
        lines += _histogram(run.entries, run.exits)
    timed = sorted((e for e in run.entries if e.seconds is not None), key=lambda e: -e.seconds)[:slowest]
    if timed:
        lines += ["slowest:", *(f"  {e.seconds:8.2f} s  {e.source} ({e.exit})" for e in timed)]
    return lines
