"""The worker pool: parallel jobs, a worker that dies costs only its own part; and design_many.

The batch's inputs (part files, settings, jobs) are made by :mod:`feeder_opt.batch.inputs`;
they are importable from here too, as before.
"""

from __future__ import annotations

import contextlib
import importlib
import itertools
import multiprocessing
import os
import signal
from collections import deque
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from ..mechanics.exits import EXIT_MODELS
from ..search.model import FeederModel
from .lifeline import watch_parent
from .inputs import (
    _items,
    _prepare,
    default_workers,
    find_part_files,
    make_jobs,
    prepare_report_folder,
    report_names,
    walk_part_files,
)
from .inputs import _exits, _path_key, _safe_name  # noqa: F401 -- importable from here, as before the split
from .jobs import (
    BatchResult,
    BatchJob,
    BatchSettings,
    _design_job,
    _error_record,
    _result,
)
from . import jobs as _jobs

__all__ = ["default_workers", "design_many", "find_part_files", "make_jobs", "prepare_report_folder",
           "report_names", "walk_part_files"]

# ----------------------------------------------------------------------------- the pool
def _init_worker(solver: str | None, batch_pid: int | None = None) -> None:
    if batch_pid is not None:
        watch_parent(batch_pid)  # a SIGKILLed batch leaves no worker behind
    _jobs._IN_WORKER = True  # read by the jobs' own alarm (jobs._hard_limit)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops the workers
    if solver is not None:  # import the solver once per worker, not inside the first part's time
        with contextlib.suppress(ImportError):
            importlib.import_module(solver)


def _solver(settings: BatchSettings) -> str | None:
    """The package robust tuning will import (None without ``robust``): cvxpy only for the QPs."""
    if not settings.robust:
        return None
    from ..robust_lp import solver_package

    return solver_package(settings.uncertainty.preference if settings.uncertainty is not None else "margin")


def _context():
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")  # no fork() of a threaded parent; cheap workers
        ctx.set_forkserver_preload(["feeder_opt.batch.lifeline", "feeder_opt.batch.pool"])
        return ctx
    return multiprocessing.get_context()


def _new_pool(workers: int, settings: BatchSettings) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(max_workers=workers, mp_context=_context(), initializer=_init_worker,
                               initargs=(_solver(settings), os.getpid()))


def _processes(pool) -> list:
    return list((getattr(pool, "_processes", None) or {}).values())  # private: the executor cannot kill


def _close_pool(pool, *, kill: bool) -> None:
    procs = _processes(pool) if kill else []
    pool.shutdown(wait=not kill, cancel_futures=True)
    for p in procs:
        p.terminate()
    for p in procs:
        p.join(2)


def _outcome(fut, job: BatchJob, settings: BatchSettings):
    """A result, or None when the pool broke under the job."""
    exc = fut.exception()
    if isinstance(exc, BrokenProcessPool):
        return None
    if exc is not None:  # e.g. a part that cannot be pickled
        model = settings.model.replace(exit=job.exit)
        return _result(job, _error_record(job, model, None, f"{job.label}: internal error ({type(exc).__name__}: {exc})"))
    return _result(job, fut.result())


def _collect(running: dict, settings: BatchSettings, lost: list):
    """Yield the results of the finished jobs in ``running`` (removing them); broken ones go to ``lost``."""
    for fut in [f for f in running if f.done()]:
        job = running.pop(fut)
        res = _outcome(fut, job, settings)
        if res is None:
            lost.append(job)
        else:
            yield res


def _run_pool(queue: deque | _LazyQueue, settings: BatchSettings, workers: int, lost: list):
    """Run jobs from ``queue`` until it is empty or the pool breaks (its jobs then go to ``lost``)."""
    running: dict = {}
    pool, clean = _new_pool(workers, settings), False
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


def _run_alone(job: BatchJob, settings: BatchSettings) -> BatchResult:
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


class _LazyQueue:
    """A deque's ``popleft`` and truth for a queue fed from an iterator one job at a time (no list of every job)."""

    def __init__(self, items) -> None:
        self._items, self._head = iter(items), deque[object]()

    def __bool__(self) -> bool:
        if not self._head:
            self._head.extend(itertools.islice(self._items, 1))
        return bool(self._head)

    def popleft(self):
        if not self:
            raise IndexError("pop from an empty queue")
        return self._head.popleft()


def _execute(jobs, settings: BatchSettings, workers: int):
    queue = _LazyQueue(jobs)
    while queue:
        lost: list = []
        yield from _run_pool(queue, settings, workers, lost)
        for job in sorted(lost, key=lambda j: (j.index, EXIT_MODELS.index(j.exit))):
            yield _run_alone(job, settings)  # the one that kills its worker again is the culprit


# ----------------------------------------------------------------------------- design_many
def design_many(paths_or_parts, model: FeederModel | None = None, *, exits=None, workers: int | None = None,
                robust: bool = False, uncertainty=None, cap: int = 50, reports=None, symmetry_tol=None,
                client=None):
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
    robust : bool
        As ``feeder-opt design --robust``: the most robust of the shortest designs
        (:func:`~feeder_opt.robust.most_robust_feeder`).
    uncertainty : Uncertainty, optional
        What the tuning must hold under (friction range, centre-of-mass radius,
        angle bound; None: fence errors bounded by the angle range).
    cap : int
        The most shortest designs per part the robust tuning compares.
    reports : str or PathLike, optional
        A folder (created if needed): each designed part also gets an HTML report
        there, named in the record's ``"report"`` key (see :func:`report_names`).
    symmetry_tol : float, optional
        For part files: the symmetry tolerance of :func:`~feeder_opt.make_part`
        (parts given as :class:`~feeder_opt.Part` keep their own).
    client : distributed.Client, optional
        Run the jobs on this Dask cluster instead of local processes (``workers``
        is then ignored): the same records, see :mod:`feeder_opt.batch.dask_pool`.

    Yields
    ------
    BatchResult
        One per (part, exit model): the record (``status``, the design or the error) and the input index.

    Raises
    ------
    ValueError
        At the call, not while iterating: ``workers`` is not an integer >= 1,
        an exit model is unknown, or ``symmetry_tol`` is out of range
        (:class:`~feeder_opt.errors.InvalidArgumentError`).
    ArgumentTypeError
        ``symmetry_tol`` is not a real number.
    OutputError
        The ``reports`` folder cannot be created or written.

    Notes
    -----
    Results come in completion order; ``BatchResult.index`` is the part's input
    position. Closing the generator early stops the workers.
    """
    settings, exits, workers = _prepare(model, exits, workers, robust, uncertainty, cap, reports, symmetry_tol)
    jobs = make_jobs(_items(paths_or_parts), exits, settings.reports is not None)
    return _run_jobs(jobs, settings, max(1, min(workers, len(jobs))), client)


def _run_jobs(jobs, settings: BatchSettings, workers: int, client=None):
    """The results of ``jobs``: from the local pool, or from the Dask cluster of ``client``."""
    if client is None:
        return _execute(jobs, settings, workers)
    from .dask_pool import execute_on

    return execute_on(client, jobs, settings)


