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

from .jobs import CSV_COLUMNS, STATUSES, BatchResult
from .output import BatchRun, run_batch, summary_lines
from .pool import default_workers, design_many, find_part_files

__all__ = ["BatchResult", "BatchRun", "CSV_COLUMNS", "STATUSES", "default_workers", "design_many",
           "find_part_files", "run_batch", "summary_lines"]
