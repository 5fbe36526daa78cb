"""Batch on a Dask cluster: the jobs of :mod:`feeder_opt.batch` as Dask futures.

The same jobs, run by the same function (``jobs._design_job``), give the same
records as the local pool; only where they run differs:

- part files are read here, on the client, and sent to the workers as
  :class:`~feeder_opt.Part` data (workers need no shared file system); a file
  that cannot be read never leaves the client and gets the local pool's error
  record;
- a worker renders a report into a temporary folder of its own and returns
  the HTML; the client writes it into ``reports`` (atomically);
- at most ``window`` futures are in flight (by default twice the cluster's
  threads), so the client's memory does not grow with the catalogue;
- a worker that dies (killed, out of memory) has its parts re-run by the Dask
  scheduler on another worker, up to the scheduler's
  ``distributed.scheduler.allowed-failures`` (Dask's default 3; the cluster
  :func:`dask_client` starts for ``"local"`` allows 1 retry); a part that
  kills its workers that often becomes an error record. Nothing is lost or
  recorded twice: each job's future is collected exactly once.
- ``model.time_limit`` holds per part on the workers as in the local pool:
  the search checks it, and the pool's second, hard alarm (``2 x limit + 10
  s``, for a part stuck outside the search) is armed in the worker's task
  thread by :func:`~feeder_opt.batch.alarm.thread_alarm` (signals reach only a
  main thread); the same error record either way.

``dask`` and ``distributed`` (``pip install feeder-opt[dask]``) are imported
only when a cluster is used.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import logging
import os
import re
import tempfile
import uuid

from .. import __version__
from ..errors import ClusterError, FeederError, InvalidArgumentError
from ..io.jsonout import write_text_atomic
from . import jobs as _jobs
from .jobs import BatchResult, BatchJob, BatchSettings, _design_job, _error_record, _result

__all__ = ["LOCAL", "check_scheduler", "cluster_threads", "dask_client", "execute_on"]

LOCAL = "local"
LOCAL_ALLOWED_FAILURES = 1  # the local cluster re-runs a dead worker's part once
CONNECT_TIMEOUT = 10.0  # seconds to reach a scheduler
# one retry; one task per worker thread at a time, so a dying worker takes no queued part with it
_LOCAL_CONFIG = {"distributed.scheduler.allowed-failures": LOCAL_ALLOWED_FAILURES,
                 "distributed.scheduler.worker-saturation": 1.0}
_ADDRESS = re.compile(r"(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[^\s/:\[\]]+):[0-9]{1,5}")


def check_scheduler(address: str) -> str:
    """``address`` if it is ``local`` or ``tcp://HOST:PORT`` (or ``tls://``), else InvalidArgumentError (a ValueError).

    Parameters
    ----------
    address : str
        A Dask scheduler's address, or :data:`LOCAL`.

    Returns
    -------
    str
        ``address`` itself.

    Raises
    ------
    InvalidArgumentError
        A ValueError: it is neither ``local`` nor ``tcp://HOST:PORT`` / ``tls://HOST:PORT``.

    Examples
    --------
    >>> check_scheduler("tcp://127.0.0.1:8786")
    'tcp://127.0.0.1:8786'
    >>> check_scheduler("127.0.0.1")
    Traceback (most recent call last):
    ...
    feeder_opt.errors.InvalidArgumentError: '127.0.0.1' is not a Dask scheduler, must be tcp://HOST:PORT or local
    """
    if address != LOCAL and not _ADDRESS.fullmatch(address):
        raise InvalidArgumentError(f"'{address}' is not a Dask scheduler, must be tcp://HOST:PORT or local")
    return address


def _distributed():
    try:
        import distributed
    except ImportError as e:
        raise ClusterError(f"--scheduler needs Dask distributed ({e}); install it with "
                           f"pip install 'feeder-opt[dask]'") from None
    return distributed


@contextlib.contextmanager
def dask_client(scheduler: str, *, workers: int | None = None, memory_limit="auto",
                timeout: float | None = None, quiet: bool = False):
    """A ``distributed.Client`` of ``scheduler``, closed on exit.

    Parameters
    ----------
    scheduler : str
        ``tcp://HOST:PORT`` of a running ``dask scheduler``, or ``local``: start a
        ``LocalCluster`` of ``workers`` single-threaded worker processes on
        127.0.0.1 (no dashboard) and stop it on exit.
    workers : int, optional
        Only for ``local`` (default: every core).
    memory_limit : str or int
        Only for ``local``: per worker, as Dask takes it (``"auto"``, ``"500MiB"``).
    timeout : float, optional
        Seconds to wait for the scheduler (default :data:`CONNECT_TIMEOUT`).
    quiet : bool
        Silence Dask's own log (the command line says what went wrong in one line).

    Yields
    ------
    distributed.Client
        Connected to the scheduler (not set as Dask's default client); closed,
        and a local cluster stopped, when the block ends.

    Raises
    ------
    ValueError
        ``scheduler`` is not an address (:func:`check_scheduler`).
    ------
    ClusterError
        Dask is not installed, the local cluster does not start or the scheduler cannot be reached.
    """
    check_scheduler(scheduler)
    distributed = _distributed()
    with contextlib.ExitStack() as stack:
        if quiet:
            stack.enter_context(_silenced("distributed"))
        if scheduler == LOCAL:
            import dask

            from .inputs import default_workers

            try:
                with dask.config.set(_LOCAL_CONFIG):
                    address = stack.enter_context(distributed.LocalCluster(
                        n_workers=workers or default_workers(), threads_per_worker=1, processes=True,
                        host="127.0.0.1", dashboard_address=None, memory_limit=memory_limit,
                        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},  # its HTTP server on a free port
                        silence_logs=logging.CRITICAL))
            except (OSError, RuntimeError, ValueError) as e:
                raise ClusterError(f"local: cannot start a Dask LocalCluster ({' '.join(str(e).split())})") from None
        else:
            address = scheduler
        try:
            client = distributed.Client(address, timeout=timeout or CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError) as e:
            raise ClusterError(f"{scheduler}: cannot reach the Dask scheduler ({e})") from None
        yield stack.enter_context(client)


@contextlib.contextmanager
def _silenced(prefix: str):
    """Silence the loggers ``prefix`` and ``prefix.*`` (Dask's config gives some their own levels)."""
    names = [prefix, *(n for n in logging.root.manager.loggerDict if n.startswith(prefix + "."))]
    loggers = [logging.getLogger(n) for n in names]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def cluster_threads(client) -> int:
    """The worker threads the cluster of ``client`` has now (at least 1).

    Parameters
    ----------
    client : distributed.Client
        Connected to a scheduler.

    Returns
    -------
    int
        The sum of every connected worker's threads, at least 1 (also when no
        worker has connected yet).
    """
    return max(1, sum(client.nthreads().values()))


def _worker_version() -> str:
    return __version__


def _check_workers(client) -> None:
    """Every worker connected now imports this feeder-opt version (or the records would differ)."""
    try:
        versions = client.run(_worker_version)
    except Exception as e:  # noqa: BLE001 -- whatever a worker fails with, say it in one line
        raise ClusterError(f"{client.scheduler.address}: the Dask workers cannot run feeder-opt "
                           f"({type(e).__name__}: {e}); install it on every worker") from None
    wrong = {w: v for w, v in versions.items() if v != __version__}
    if wrong:
        worker, version = sorted(wrong.items())[0]
        raise ClusterError(f"{client.scheduler.address}: worker {worker} runs feeder-opt {version}, "
                           f"this client {__version__}; install the same version everywhere")


def execute_on(client, jobs, settings: BatchSettings, *, window: int | None = None):
    """Run ``jobs`` on the cluster of ``client``; a generator of :class:`BatchResult` as they complete.

    Parameters
    ----------
    client : distributed.Client
        Connected to a scheduler with (eventually) workers that run this feeder-opt.
    jobs : iterable of BatchJob
        Consumed lazily, ``window`` at a time.
    settings : BatchSettings
        As for the local pool; ``settings.reports`` is a folder on this machine.
    window : int, optional
        Futures in flight at most (default: twice the cluster's threads, at least 4).

    Returns
    -------
    generator of BatchResult
        One per job, in completion order, each job's future collected once;
        closing it early cancels the futures still in flight.

    Raises
    ------
    ClusterError
        At once, when a connected worker cannot run this feeder-opt; while
        iterating, when the scheduler is lost.
    """
    _check_workers(client)
    window = window or max(4, 2 * cluster_threads(client))
    return _stream(client, iter(jobs), settings, window)


def _stream(client, jobs, settings: BatchSettings, window: int):
    from distributed import as_completed

    remote, token = dataclasses.replace(settings, reports=None), uuid.uuid4().hex[:12]
    running: dict = {}
    done = as_completed(loop=client.loop)
    try:
        while True:
            while len(running) < window and (job := next(jobs, None)) is not None:
                job, early = _on_client(job, settings)
                if early is not None:
                    yield early
                    continue
                fut = client.submit(_remote_job, job, remote, settings.reports is not None,
                                    key=f"feeder-opt-{token}-{job.index}-{job.exit}")
                running[fut.key] = (fut, job)
                done.add(fut)
            if not running:
                return
            fut = next(done)
            _, job = running.pop(fut.key)
            yield _collected(client, fut, job, settings)
            fut.release()
    finally:
        if running and client.status == "running":
            client.cancel([f for f, _ in running.values()])


def _on_client(job: BatchJob, settings: BatchSettings) -> tuple[BatchJob, BatchResult | None]:
    """Read a job's part file here: the job with the part as data, or the file's error record."""
    if not isinstance(job.item, str):
        return job, None
    try:
        part = _jobs.read_part(job.item, symmetry_tol=settings.symmetry_tol, **dict(settings.read_options))
    except Exception:  # noqa: BLE001 -- the pool's own code below words the error record
        return job, _result(job, _design_job(job, dataclasses.replace(settings, reports=None)))
    return dataclasses.replace(job, item=part), None


def _remote_job(job: BatchJob, settings: BatchSettings, report: bool) -> tuple[dict, str | None]:
    """On a worker: the job's record, and its report's HTML (rendered into a temporary folder)."""
    if not report or job.report is None:
        return _design_job(job, settings, hard_limit=True), None
    with tempfile.TemporaryDirectory(prefix="feeder-opt-report-") as folder:
        record = _design_job(job, dataclasses.replace(settings, reports=folder), hard_limit=True)
        if "report" not in record:
            return record, None
        with open(os.path.join(folder, job.report), encoding="utf-8") as fh:
            return record, fh.read()


def _collected(client, fut, job: BatchJob, settings: BatchSettings) -> BatchResult:
    """The result of a finished future: its record (report written here), or an error record."""
    from distributed import KilledWorker

    from .pool import _outcome

    try:
        exc = None if fut.status == "cancelled" else fut.exception()
        value = fut.result() if fut.status == "finished" else None
    except (Exception, asyncio.CancelledError):  # noqa: BLE001 -- the connection is gone, whatever it says
        fut = None
    if fut is None or fut.status == "cancelled" or client.status != "running":
        raise ClusterError(f"{client.scheduler.address}: lost the Dask scheduler; "
                           f"the records so far are kept, continue with --resume")
    if isinstance(exc, KilledWorker):
        tries = getattr(exc, "allowed_failures", None)
        tries = f" ({tries + 1} Dask workers in turn)" if isinstance(tries, int) else ""
        message = f"{job.label}: the worker process died while designing this part{tries}"
        return _result(job, _error_record(job, settings.model.replace(exit=job.exit), None, message))
    if exc is not None:  # e.g. a part that cannot be pickled: the local pool's error record
        return _outcome(fut, job, settings)
    assert value is not None  # a finished future without an exception has its value
    record, html = value
    if html is not None and settings.reports is not None:  # the worker made one only with --reports
        _write_report_here(record, html, settings.reports, job)
    return _result(job, record)


def _write_report_here(record: dict, html: str, folder: str, job: BatchJob) -> None:
    """Write a worker's report; a failure makes the record an error (as ``jobs._write_report`` does)."""
    assert job.report is not None  # jobs get a report name with --reports
    try:
        write_text_atomic(os.path.join(folder, job.report), html)
    except FeederError as e:
        seconds = record.pop("seconds", None)
        del record["report"]
        record["status"] = "error"
        record["error"] = f"{job.label}: report not written: {' '.join(str(e).split())}"
        record["seconds"] = seconds
