"""Batch jobs: one (part, exit model) each, and the record it gives (never an exception)."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..constants import tol
from ..design_one import design_part
from ..errors import FeederError
from ..geometry.polygon import Part
from ..io.design_json import DESIGN_SCHEMA, design_to_json
from ..io.parts import read_part
from ..search.model import FeederModel

if TYPE_CHECKING:
    from ..robust import Uncertainty

__all__ = ["BatchJob", "BatchSettings", "BatchResult", "CSV_COLUMNS", "HARD_LIMIT_FACTOR", "HARD_LIMIT_GRACE", "STATUSES"]

STATUSES = ("ok", "infeasible", "error")
CSV_COLUMNS = ("source", "name", "exit", "status", "n_fences", "angles_deg", "final_orientation_deg",
               "margin_deg", "seconds", "error", "reason", "friction", "angle_min_deg", "angle_max_deg",
               "angle_step_deg", "max_fences", "symmetry_tol", "notes", "on_fence_deg", "leaving_deg")
_MODEL_COLUMNS = ("friction", "angle_min_deg", "angle_max_deg", "angle_step_deg", "max_fences")
HARD_LIMIT_FACTOR, HARD_LIMIT_GRACE = 2.0, 10.0  # a worker's own alarm: 2 x time limit + 10 s
_IN_WORKER = False


# ----------------------------------------------------------------------------- jobs and results
@dataclass(frozen=True)
class BatchSettings:
    """What every job of a batch shares: the model, the robust tuning, the report folder, the readers' options."""

    model: FeederModel
    robust: bool = False
    uncertainty: Uncertainty | None = None
    cap: int = 50
    reports: str | None = None  # folder for one HTML report per (part, exit model)
    symmetry_tol: float = tol.symmetry_rel  # for part files (see make_part)
    read_options: tuple = ()  # DXF/SVG part files: (key, value) pairs for read_part (chord_tol, layer, element)


@dataclass(frozen=True)
class BatchJob:
    """One (part, exit model) of a batch: sent to a worker with the batch's :class:`BatchSettings`."""

    index: int  # position of the part in the input
    item: str | Part  # a path or a Part
    exit: str
    report: str | None = None  # its report's file name inside BatchSettings.reports

    @property
    def source(self) -> str | None:
        """The part file's path (a part's own ``source``).

        Returns
        -------
        str or None
            The path, or None for a part made in code.
        """
        return self.item.source if isinstance(self.item, Part) else self.item

    @property
    def label(self) -> str:
        """What messages call the part: its file's path, or the part's label.

        Returns
        -------
        str
            The label.
        """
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
        """The design's number of fences, or None (no feeder, or an error)."""
        return self.record.get("n_fences")


def _stem(label: str) -> str:
    return os.path.splitext(os.path.basename(label))[0]


def _error_record(job: BatchJob, model: FeederModel, part, message: str) -> dict:
    name = part.name if part is not None else _stem(job.label)
    return {"schema": DESIGN_SCHEMA, "part": {"name": name, "source": job.source}, "model": model.to_json(),
            "feasible": None, "n_fences": None, "fences": [], "final": None, "status": "error", "error": message}


def _design_record(part: Part, model: FeederModel, settings: BatchSettings, job: BatchJob) -> dict:
    """What ``feeder-opt design`` gives (:func:`~feeder_opt.design_one.design_part`), as a record (and its report)."""
    run = design_part(part, model, robust=settings.robust, uncertainty=settings.uncertainty, cap=settings.cap,
                      longer=False)
    design, robust = run.design, run.robust
    record = design_to_json(design, robust=robust)
    record["status"] = "ok" if design.feasible else "infeasible"
    if settings.reports is not None and job.report is not None:
        _write_report(record, design, robust, settings.reports, job)
    return record


def _write_report(record: dict, design, robust, folder: str, job: BatchJob) -> None:
    """Write the job's HTML report; a failure makes the record an error but keeps its design."""
    from ..report import write_report  # matplotlib and jinja2 only in batches that ask for reports

    assert job.report is not None  # called only for jobs that have a report
    try:
        write_report(design, os.path.join(folder, job.report), robust=robust)
    except FeederError as e:
        message = " ".join(str(e).split())
    except Exception as e:  # noqa: BLE001 -- a report bug must not lose the design
        message = f"internal error ({type(e).__name__}: {e})"
    else:
        record["report"] = job.report
        return
    record["status"] = "error"
    record["error"] = f"{job.label}: report not written: {message}"


class _HardTimeout(BaseException):
    """Raised by a worker's alarm (a BaseException, so no ``except Exception`` swallows it)."""


def _hard_seconds(limit: float) -> float:
    return HARD_LIMIT_FACTOR * limit + HARD_LIMIT_GRACE


@contextlib.contextmanager
def _hard_limit(limit: float | None, armed: bool | None = None):
    """In a worker (``armed``, default: in a pool process), stop whatever runs after ``2 x limit + 10`` seconds.

    In the main thread by ``SIGALRM``; in another thread (a Dask worker's) by
    :func:`~feeder_opt.batch.alarm.thread_alarm`.
    """
    if not ((_IN_WORKER if armed is None else armed) and limit):
        yield
        return
    seconds = _hard_seconds(limit)
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        from .alarm import thread_alarm

        with thread_alarm(seconds, _HardTimeout):
            yield
        return

    def alarm(signum, frame):
        raise _HardTimeout(seconds)

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _design_job(job: BatchJob, settings: BatchSettings, hard_limit: bool | None = None) -> dict:
    """Run in a worker: one part under one exit model, always a record (``hard_limit``: see :func:`_hard_limit`)."""
    t0 = time.perf_counter()
    model = settings.model.replace(exit=job.exit)
    part = None
    try:
        with _hard_limit(model.time_limit, hard_limit):
            part = job.item if isinstance(job.item, Part) else read_part(
                job.item, symmetry_tol=settings.symmetry_tol, **dict(settings.read_options))
            record = _design_record(part, model, settings, job)
            json.dumps(record, allow_nan=False)  # a record that cannot be written is an error now
    except _HardTimeout:
        assert model.time_limit is not None  # the alarm is armed only with a time limit
        seconds = _hard_seconds(model.time_limit)
        record = _error_record(job, model, part, f"{job.label}: stopped at the hard time limit ({seconds:g} s)")
    except FeederError as e:
        record = _error_record(job, model, part, " ".join(str(e).split()))
    except Exception as e:  # noqa: BLE001 -- the batch boundary: one part's bug must not end the batch
        record = _error_record(job, model, part, f"{job.label}: internal error ({type(e).__name__}: {e})")
    record["seconds"] = round(time.perf_counter() - t0, 6)
    return record


def _result(job: BatchJob, record: dict) -> BatchResult:
    return BatchResult(index=job.index, source=job.source, name=record["part"]["name"], exit=job.exit,
                       status=record["status"], error=record.get("error"), seconds=record.get("seconds", 0.0),
                       record=record)


