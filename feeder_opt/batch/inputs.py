"""A batch's inputs, checked before any worker starts: the part files, the settings and the jobs.

:func:`find_part_files` finds the part files under the paths given (:func:`walk_part_files`
yields them one at a time, for the spool); ``_prepare`` checks a batch's arguments (the
number of workers, the exit models, ``symmetry_tol``, the report folder) into its
settings; :func:`make_jobs` makes one job per (part, exit model), each naming its report
file (:func:`report_names`) when the batch writes reports, and :class:`SpooledJobs`
makes the same jobs (without reports) one at a time from the part files stored in a
batch's spool. Nothing here starts a process: the pool that runs the jobs is
:mod:`feeder_opt.batch.pool`.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections import Counter
from collections.abc import Iterator
from typing import TYPE_CHECKING

from ..errors import InvalidArgumentError
from ..geometry.polygon import Part, check_symmetry_tol
from ..io.parts import SUPPORTED_SUFFIXES
from ..mechanics.exits import EXIT_MODELS
from ..search.model import FeederModel
from .jobs import BatchJob, BatchSettings

if TYPE_CHECKING:
    from .spool import Spool

__all__ = ["SpooledJobs", "default_workers", "find_part_files", "make_jobs", "prepare_report_folder",
           "report_names", "walk_part_files"]


def _path_key(path: str):
    return tuple(os.path.normpath(path).split(os.sep))


def find_part_files(paths) -> list[str]:
    """The part files under ``paths``, sorted, each once.

    Folders are searched recursively for files ending in one of
    :data:`~feeder_opt.io.parts.SUPPORTED_SUFFIXES` (entries starting with ``.``
    are skipped); a file given explicitly is kept whatever its suffix, so that
    reading it reports what is wrong with it.

    Parameters
    ----------
    paths : iterable of str or PathLike
        Files and folders.

    Returns
    -------
    list of str
        Normalised paths.
    """
    found: dict = {}
    for absolute, path in walk_part_files(paths):
        found.setdefault(absolute, path)
    return sorted(found.values(), key=_path_key)


def walk_part_files(paths):
    """Yield ``(absolute path, normalised path)`` of the part files under ``paths``, unsorted, maybe repeated.

    The files :func:`find_part_files` keeps (the first path of each absolute
    path, sorted), one at a time: see :meth:`feeder_opt.batch.spool.Spool.add_files`.

    Parameters
    ----------
    paths : iterable of str or PathLike
        Files and folders, as for :func:`find_part_files`.

    Yields
    ------
    tuple of (str, str)
        The file's absolute path and its normalised path (as given, or under
        the folder given), in the order the folders are walked.
    """
    for p in paths:
        p = os.fspath(p)
        if os.path.isdir(p):
            for root, dirs, files in os.walk(p):
                dirs[:] = [d for d in dirs if not d.startswith(".")]
                for f in files:
                    if not f.startswith(".") and os.path.splitext(f)[1].lower() in SUPPORTED_SUFFIXES:
                        path = os.path.normpath(os.path.join(root, f))
                        yield os.path.abspath(path), path
        else:
            yield os.path.abspath(p), os.path.normpath(p)


def _exits(exits, model: FeederModel) -> tuple:
    if exits is None:
        return (model.exit,)
    exits = (exits,) if isinstance(exits, str) else tuple(exits)
    if "all" in exits:
        return EXIT_MODELS
    for e in exits:
        if e not in EXIT_MODELS:
            raise InvalidArgumentError(f"'{e}' is not a valid exit model, must be one of {', '.join(EXIT_MODELS)} or all")
    return tuple(e for e in EXIT_MODELS if e in exits)


def _items(paths_or_parts) -> list:
    if isinstance(paths_or_parts, (str, os.PathLike, Part)):
        paths_or_parts = [paths_or_parts]
    items: list = []
    for x in paths_or_parts:
        items.extend([x] if isinstance(x, Part) else find_part_files([x]))
    return items


def default_workers() -> int:
    """The cores this process may use.

    Returns
    -------
    int
        At least 1.
    """
    if hasattr(os, "process_cpu_count"):
        return os.process_cpu_count() or 1
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0)) or 1
    return os.cpu_count() or 1


def _prepare(model, exits, workers, robust, uncertainty, cap, reports=None, symmetry_tol=None):
    model = model or FeederModel()
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise InvalidArgumentError(f"workers must be an integer >= 1, got {workers!r}")
    symmetry_tol = check_symmetry_tol(symmetry_tol)  # before any worker starts, not once per part
    if reports is not None:
        reports = prepare_report_folder(reports)
    settings = BatchSettings(model, bool(robust), uncertainty, cap, reports, symmetry_tol)
    return settings, _exits(exits, model), workers or default_workers()


def prepare_report_folder(folder) -> str:
    """Create the report folder (and its parents) if needed; it must be writable.

    Parameters
    ----------
    folder : str or PathLike
        The folder that is to hold the batch's HTML reports.

    Returns
    -------
    str
        ``folder`` as a string, now an existing writable folder.

    Raises
    ------
    OutputError
        It cannot be created or written (names the folder and the reason).
    """
    from ..errors import OutputError

    folder = os.fspath(folder)
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{folder}: cannot create the report folder ({e.strerror or e})") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{folder}: the report folder is not writable")
    return folder


def _safe_name(text: str) -> str:
    name = re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "part"
    return name[:80]


def report_names(items) -> list[str]:
    """A distinct, stable file-name stem per input item: the file's (or part's) name.

    Stems that collide (``a/bolt.json`` and ``b/bolt.json``) get a short hash of
    the normalised path, so a resumed batch names every part's report as before.

    Parameters
    ----------
    items : sequence of str or Part
        Part file paths and parts, in input order (a part's stem is its name).

    Returns
    -------
    list of str
        One stem per item, in the same order: letters, digits, ``.``, ``_`` and
        ``-`` only, at most 80 characters before the hash.
    """
    stems = [_safe_name(os.path.splitext(os.path.basename(x))[0]) if not isinstance(x, Part)
             else _safe_name(x.name) for x in items]
    count = Counter(stems)
    out = []
    for i, (x, stem) in enumerate(zip(items, stems, strict=True)):
        if count[stem] > 1:
            key = os.path.normpath(x) if not isinstance(x, Part) else f"{i}:{x.label}"
            stem = f"{stem}-{hashlib.sha1(key.encode('utf-8')).hexdigest()[:8]}"
        out.append(stem)
    return out


def make_jobs(items, exits, reports: bool) -> list[BatchJob]:
    """One job per (item, exit model), in input order; with ``reports``, each names its report file.

    Parameters
    ----------
    items : sequence of str or Part
        Part file paths and parts; a job's ``index`` is its item's position here.
    exits : sequence of str
        Exit models, each item's jobs in this order.
    reports : bool
        Whether each job names its report file (``<stem>-<exit>.html``, the
        stem from :func:`report_names`).

    Returns
    -------
    list of BatchJob
        ``len(items) * len(exits)`` jobs, item-major.
    """
    names = report_names(items) if reports else None
    return [BatchJob(i, item, e, f"{names[i]}-{e}.html" if names else None)
            for i, item in enumerate(items) for e in exits]


class SpooledJobs:
    """The jobs of a spool's part files, (file, exit model) in the order of ``make_jobs``, made when iterated.

    Without reports only: a job then names no report file.

    Parameters
    ----------
    spool : Spool
        Holding the part files (:meth:`~feeder_opt.batch.spool.Spool.add_files`).
    n_files : int
        How many files it holds.
    exits : tuple of str
        The exit models, each file's jobs in this order.
    """

    def __init__(self, spool: Spool, n_files: int, exits: tuple) -> None:
        self.spool, self.n_files, self.exits = spool, n_files, exits

    def __len__(self) -> int:
        return self.n_files * len(self.exits)

    def __iter__(self) -> Iterator[BatchJob]:
        for i, path in enumerate(self.spool.files()):
            for exit in self.exits:
                yield BatchJob(i, path, exit)
