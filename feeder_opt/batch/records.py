"""A batch's records in its two file formats: a record as its JSON line or CSV row, and read back.

``_entry`` turns a record (the design JSON of a job) into an ``_Entry``: its line
of the output file (JSON lines, or CSV with the columns of
:data:`~feeder_opt.batch.jobs.CSV_COLUMNS`) and what the closing summary and the
catalogue page need. ``_read_existing`` reads an output file back, a line at a
time, for ``--resume``: each kept record must be a batch record designed with the
same model and ``symmetry_tol`` (and, in JSON lines, a DXF/SVG part read with the
same options), or the run stops with a :class:`~feeder_opt.errors.ModelFormatError`. A CSV text cell that a spreadsheet
could run as a formula is written with a leading ``'`` and read back without it.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass, field

from ..errors import InvalidArgumentError, ModelFormatError
from ..io.cad import check_chord_tol
from ..io.safe_text import csv_cell, csv_uncell
from ..mechanics.exits import EXIT_MODELS
from ..search.model import FeederModel
from .jobs import (
    CSV_COLUMNS,
    STATUSES,
    _MODEL_COLUMNS,
)

__all__: list[str] = []  # the batch's own formats: output.py, the spool and the checkpoints use them


@dataclass(frozen=True)
class _Entry:
    """One line of the output file, with what the summary needs."""

    source: str
    exit: str
    status: str
    n_fences: int | None
    seconds: float | None
    line: str
    row: dict = field(default_factory=dict)  # the record as its CSV row (strings), for the catalogue page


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
    row["symmetry_tol"] = _num(part.get("symmetry_tol"))
    row["notes"] = " | ".join(record.get("notes") or [])
    row["on_fence_deg"] = _num(final.get("on_fence_deg"))
    row["leaving_deg"] = ":".join(_num(a) for a in final.get("leaving_deg") or [])  # LO:HI, equal when exact
    return row


def _numbers(text: str) -> bool:
    """Whether ``text`` is a number or a ``;``-list of numbers (as this module writes them)."""
    try:
        return all(math.isfinite(float(x)) for x in text.split(";"))
    except ValueError:
        return False


def _csv_text(row: dict) -> str:
    """One CSV line; a text cell that a spreadsheet could run as a formula gets a leading ``'`` (OWASP)."""
    buf = io.StringIO()  # "\r\n" so that a field holding a lone "\r" is quoted too; the file uses "\n"
    csv.writer(buf, lineterminator="\r\n").writerow(
        [row[c] if _numbers(row[c]) else csv_cell(row[c]) for c in CSV_COLUMNS])
    return buf.getvalue()[:-2] + "\n"


def _entry(record: dict, fmt: str) -> _Entry:
    row = _csv_row(record)
    line = json.dumps(record, allow_nan=False) + "\n" if fmt == "jsonl" else _csv_text(row)
    return _Entry(os.path.normpath(record["part"]["source"] or record["part"]["name"]), record["model"]["exit"],
                  record["status"], record.get("n_fences"), record.get("seconds"), line, row)


def _format_of(path: str) -> str:
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".jsonl", ".csv"):
        raise InvalidArgumentError(f"'{path}' is not a valid batch output, must end in .jsonl or .csv")
    return ext[1:]


def _check_read(path: str, n: int, rec: dict, read_options: dict) -> None:
    """A kept DXF/SVG record must have been read with the same chord tolerance, layer and element."""
    got = rec["part"].get("read_options") if isinstance(rec.get("part"), dict) else None
    if not isinstance(got, dict):
        return  # a JSON part, or an error record of a file that could not be read
    fmt = got.get("format")
    want = {"chord_tol": check_chord_tol(read_options.get("chord_tol")),
            "layer": read_options.get("layer") if fmt == "dxf" else None,
            "element": read_options.get("element") if fmt == "svg" else None}
    for key, mine in want.items():
        if key in got and got[key] != mine:
            raise ModelFormatError(f"{path}: line {n} was read with {key} {got[key]}, not {mine}; "
                                   f"run without --resume to start afresh")


def _read_jsonl(path: str, lines, model_of, read_options: dict | None = None):
    """Yield ``(key, _Entry)`` for each record of the JSON-lines file ``path`` (its ``lines``, streamed)."""
    for n, line in enumerate(lines, 1):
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
        want = model_of(key[1])  # error records of unreadable files have no symmetry_tol: nothing to compare
        sym = rec["part"].get("symmetry_tol", want.get("symmetry_tol"))
        _check_model(path, n, {**rec["model"], "symmetry_tol": sym}, want)
        if read_options is not None:
            _check_read(path, n, rec, read_options)
        yield key, _Entry(key[0], key[1], rec["status"], rec.get("n_fences"), rec.get("seconds"), line + "\n",
                          _csv_row(rec))


_OLDEST_CSV = CSV_COLUMNS.index("notes") + 1  # the header before on_fence_deg and leaving_deg were added


def _read_csv(path: str, fh, model_of):
    """Yield ``(key, _Entry)`` for each record of the CSV file ``path`` (open as ``fh``, streamed)."""
    rows = csv.DictReader(fh)
    header = tuple(rows.fieldnames or ())
    if len(header) < _OLDEST_CSV or header != CSV_COLUMNS[:len(header)]:  # columns are only added at the end
        raise ModelFormatError(f"{path}: not a feeder-opt batch CSV, expected the header {','.join(CSV_COLUMNS)}")
    for n, row in enumerate(rows, 2):
        if row["status"] not in STATUSES or None in row.values():
            raise ModelFormatError(f"{path}: line {n} is not a feeder-opt batch record")
        row = {**dict.fromkeys(CSV_COLUMNS, ""), **row}  # a file from before a column was added: empty there
        row = {c: v if _numbers(v) else csv_uncell(v) for c, v in row.items()}
        want = {c: _num(v) for c, v in model_of(row["exit"]).items()}
        _check_model(path, n, {**row, "symmetry_tol": row["symmetry_tol"] or want.get("symmetry_tol")}, want)
        key = (os.path.normpath(row["source"] or row["name"]), row["exit"])
        yield key, _Entry(key[0], key[1], row["status"], int(row["n_fences"]) if row["n_fences"] else None,
                          float(row["seconds"]) if row["seconds"] else None, _csv_text(row), row)


def _check_model(path: str, n: int, got: dict, want: dict) -> None:
    for key, value in want.items():
        if key != "exit" and got.get(key) != value:
            raise ModelFormatError(f"{path}: line {n} was designed with {key} {got.get(key)}, not {value}; "
                                   f"run without --resume to start afresh")


def _read_existing(path: str, fmt: str, model: FeederModel, symmetry_tol: float, read_options=None):
    """Yield ``(key, _Entry)`` for each record of the output file ``path`` (nothing when there is none yet).

    The file is read as a stream, a line at a time, not into memory.
    """
    def model_of(exit: str) -> dict:  # what a kept record must have been designed with
        if exit not in EXIT_MODELS:
            return {"exit": None}
        return {**model.replace(exit=exit).to_json(), "symmetry_tol": symmetry_tol}

    try:
        with open(path, encoding="utf-8", newline="") as fh:
            if fmt == "jsonl":
                lines = (x for piece in fh for x in piece.splitlines())  # as str.splitlines of the whole text
                yield from _read_jsonl(path, lines, model_of, dict(read_options) if read_options is not None else None)
            else:
                yield from _read_csv(path, fh, model_of)
    except FileNotFoundError:
        return
    except (OSError, UnicodeDecodeError) as e:
        raise ModelFormatError(f"{path}: cannot read ({getattr(e, 'strerror', None) or e})") from None
