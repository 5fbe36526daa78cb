"""``feeder-opt batch PATH...``: design a whole catalogue in parallel (see :mod:`feeder_opt.batch`)."""

from __future__ import annotations

import contextlib
import itertools
import os
import signal
import sys
import threading

import click
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn, TimeRemainingColumn
from rich.text import Text

from ..io.parts import SUPPORTED_SUFFIXES
from ..mechanics.exits import EXIT_MODELS
from . import EXIT_INTERRUPTED, EXIT_INVALID, EXIT_OK, exit_with, report_errors, stop_once
from ..io.safe_text import printable
from .guard import refuse_overwriting_inputs
from .model_options import as_made_model, build_model, outline_tol_option, robust_options, robust_request
from .options import (angle_step_option, angles_option, cad_options, compose, friction_option, max_fences_option,
                      suffix_callback, symmetry_tol_option)

__all__ = ["command", "DEFAULT_TIME_LIMIT", "EXIT_INTERRUPTED"]

DEFAULT_TIME_LIMIT = 60.0


def batch_options():
    """The options of ``batch`` beyond ``design``'s: output, workers, resume, all exits, time limit.

    Returns
    -------
    callable
        One decorator adding the options.
    """
    return compose(
        click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
                     callback=suffix_callback(".jsonl", ".csv"),
                     metavar="FILE.jsonl|FILE.csv",
                     help="Write the records here (JSON lines or CSV); default: JSON lines on stdout."),
        click.option("--workers", "workers", type=click.IntRange(min=1), default=None, metavar="N",
                     help="Worker processes (default: all cores this process may use)."),
        click.option("--resume", is_flag=True,
                     help="Keep the records already in --out and design only the parts missing from it."),
        click.option("--reports", "reports", type=click.Path(file_okay=False), default=None, metavar="DIR",
                     help="Also write an HTML report per designed part into DIR, and DIR/index.html listing all."),
    )


def _model_options():
    return compose(
        friction_option(), angles_option(), angle_step_option(),
        click.option("--exit", "exit_model", type=click.Choice((*EXIT_MODELS, "all")), default="band",
                     show_default=True, help="Exit model: band, belt, fence, or all (one record per model)."),
        max_fences_option(), symmetry_tol_option(),
        click.option("--time-limit", "time_limit", type=click.FloatRange(min=0, min_open=True),
                     default=DEFAULT_TIME_LIMIT, show_default=True, metavar="SECONDS",
                     help="Per part and exit model: stop its search after this long (an error record)."),
    )


class _RateColumn(ProgressColumn):
    def render(self, task) -> Text:
        speed = task.finished_speed or task.speed
        return Text(f"{speed:.1f} parts/s" if speed else "", style="progress.data.speed")


@contextlib.contextmanager
def _progress(enabled: bool):
    """A transient bar on stderr; ``None`` when stderr is not a terminal."""
    if not enabled:
        yield None
        return
    console = Console(file=sys.stderr)
    bar = Progress(TextColumn("designing"), BarColumn(), MofNCompleteColumn(), _RateColumn(),
                   TimeRemainingColumn(), console=console, transient=True,
                   redirect_stdout=False, redirect_stderr=False)
    with bar:
        yield bar


@contextlib.contextmanager
def _sigterm_interrupts():
    """Within the run, SIGTERM stops it like Ctrl-C (records so far are written), once (``stop_once``)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, stop_once)
    try:
        yield
    finally:
        if signal.getsignal(signal.SIGTERM) is stop_once:  # after a stop it stays ignored until the exit
            signal.signal(signal.SIGTERM, previous)


def _scheduler(ctx, param, value):
    if value is None:
        return None
    from ..batch.dask_pool import check_scheduler  # dask itself only when a cluster is used

    try:
        return None if value is None else check_scheduler(value)
    except ValueError as e:
        raise click.BadParameter(str(e)) from None


def _check_option_pairs(out, resume: bool, scheduler, workers) -> None:
    """The usage errors of two options together: --resume without --out, --workers with a remote --scheduler."""
    from ..batch.dask_pool import LOCAL

    if resume and out is None:
        raise click.UsageError("--resume needs --out FILE")
    if scheduler not in (None, LOCAL) and workers is not None:
        raise click.UsageError(f"--workers is for the local pool and --scheduler local, not {scheduler}")


def _part_files(paths):
    """The part files under ``paths``, streamed (the client holds no list of the catalogue); none is a usage error."""
    from ..batch.inputs import walk_part_files

    files = (path for _, path in walk_part_files(paths))
    first = next(files, None)
    if first is None:
        suffixes = ", ".join(SUPPORTED_SUFFIXES)
        raise click.UsageError(f"no part files ({suffixes}) under {' '.join(paths)}")
    return itertools.chain([first], files)


@click.command("batch")
@click.argument("paths", nargs=-1, required=True, metavar="PATH...",
                type=click.Path(exists=True, path_type=str))
@batch_options()
@_model_options()
@outline_tol_option()
@robust_options()
@cad_options()
@click.option("--scheduler", "scheduler", default=None, metavar="tcp://HOST:PORT|local",
              callback=_scheduler,
              help="Run the parts on this Dask scheduler (or on a LocalCluster of --workers processes).")
@click.option("--checkpoint-seconds", "checkpoint_seconds", type=click.FloatRange(min=0), default=2.0,
              hidden=True, help="Rewrite --out at least this often (seconds).")
@report_errors
def command(paths, out, workers, resume, reports, friction, angles, angle_step, exit_model, max_fences,
            symmetry_tol, time_limit, outline_tol, robust, friction_range, com_radius, prefer, cap, chord_tol, layer,
            element, scheduler, checkpoint_seconds):
    """Design every part file under PATH... (folders are searched recursively).

    One record per part and exit model, in path order: the design JSON plus
    "status" (ok, infeasible or error) and "error". A part that cannot be read,
    hits --time-limit or kills its worker is an error record; the others are
    kept. --out is rewritten atomically every few seconds, so an interrupted
    run (Ctrl-C, SIGTERM, a crash) leaves a valid file that --resume continues.
    Progress and the summary go to stderr. --reports DIR adds an HTML report
    per designed part (named in the record's "report") and DIR/index.html.

    Exit codes: 0 every part processed without error (infeasible parts
    included), 1 some record is an error or the input is invalid, 2 usage
    error, 130 interrupted.
    """
    from ..batch import run_batch, summary_lines  # the pool only when a batch runs
    from ..batch.dask_pool import dask_client

    _check_option_pairs(out, resume, scheduler, workers)
    model = build_model(friction, angles, angle_step, "band" if exit_model == "all" else exit_model,
                        max_fences, time_limit)
    model = as_made_model(model, outline_tol, com_radius)
    robust, unc = robust_request(robust, friction_range, com_radius, prefer, outline_tol)
    refuse_overwriting_inputs({"--out": out}, _part_files(paths))
    with _progress(sys.stderr.isatty()) as bar, _sigterm_interrupts():
        task = bar.add_task("designing", total=None) if bar is not None else None

        def on_result(result, done, total):
            if bar is not None:
                bar.update(task, completed=done, total=total)

        try:
            with dask_client(scheduler, workers=workers, quiet=True) if scheduler else contextlib.nullcontext() as client:
                run = run_batch(paths, model, out=out, resume=resume, exits=exit_model, workers=workers,
                                robust=robust, uncertainty=unc, cap=cap, checkpoint_seconds=checkpoint_seconds,
                                on_result=on_result, stream=sys.stdout, reports=reports, symmetry_tol=symmetry_tol,
                                cad_options={"chord_tol": chord_tol, "layer": layer, "element": element},
                                client=client)
        except KeyboardInterrupt:
            where = f"; the records so far are in {out}, continue with --resume" if out else ""
            click.echo(f"interrupted{where}", err=True)
            exit_with(EXIT_INTERRUPTED)
    for line in summary_lines(run):
        click.echo(printable(line), err=True)
    if reports is not None:
        click.echo(f"reports: {os.path.join(reports, 'index.html')}", err=True)
    exit_with(EXIT_OK if run.exit_code == 0 else EXIT_INVALID)

