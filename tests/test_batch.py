"""Batch design of catalogues: discovery, records, failures, atomic output, resume, CSV = JSONL."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from html.parser import HTMLParser
from pathlib import Path

import pytest
from click.testing import CliRunner
from helpers import CHROMIUM, CHROMIUM_ARGS, MODELS, RECTANGLE, missing_browser

from feeder_opt import make_part, read_part
from feeder_opt.batch import jobs as batch_jobs
from feeder_opt.batch import output as batch_output
from feeder_opt.batch import BatchRun, design_many, find_part_files, summary_lines
from feeder_opt.cli import main
from feeder_opt.geometry.polygon import Part
from feeder_opt.search import FeederModel, verify_design

SCRIPT = Path(sys.executable).with_name("feeder-opt")
BOWTIE = {"name": "bowtie", "vertices": [[0, 0], [2, 2], [2, 0], [0, 2]]}
# file -> expected status under the default model (band exits, mu = 0.3)
EXPECTED = {
    "good/square.json": "ok",
    "good/rectangle-2x1.json": "ok",
    "good/deep/nested/l-bracket.json": "infeasible",
    "bad/bowtie.json": "error",
    "bad/empty.json": "error",
    "bad/not-json.json": "error",
}
ERRORS = {"bad/bowtie.json": "intersects itself", "bad/empty.json": "empty file",
          "bad/not-json.json": "not valid JSON"}


@pytest.fixture
def catalogue(tmp_path) -> Path:
    root = tmp_path / "catalogue"
    (root / "good/deep/nested").mkdir(parents=True)
    (root / "bad").mkdir()
    shutil.copy(MODELS / "square.json", root / "good/square.json")
    shutil.copy(MODELS / "rectangle-2x1.json", root / "good/rectangle-2x1.json")
    shutil.copy(MODELS / "l-bracket.json", root / "good/deep/nested/l-bracket.json")
    (root / "bad/bowtie.json").write_text(json.dumps(BOWTIE))
    (root / "bad/empty.json").write_text("")
    (root / "bad/not-json.json").write_text("vertices: [[0, 0], [1, 0], [0, 1]]\n")
    (root / "bad/notes.txt").write_text("not a part, and not picked up from a folder")
    (root / "good/.hidden.json").write_text("{}")
    (root / ".git").mkdir()
    (root / ".git/config.json").write_text("{}")
    return root


def invoke(*args):
    result = CliRunner().invoke(main, ["batch", *map(str, args)], catch_exceptions=False)
    return result


def jsonl(path) -> list[dict]:
    return [json.loads(line) for line in Path(path).read_text().splitlines()]


def normalized(records) -> list[dict]:
    """Records without their timings (the only fields two runs may differ in)."""
    out = []
    for r in records:
        r = json.loads(json.dumps(r))
        r.pop("seconds", None)
        r.get("stats", {}).pop("seconds", None)
        out.append(r)
    return out


def by_file(records, root) -> dict:
    return {Path(r["part"]["source"]).relative_to(root).as_posix(): r for r in records}


# ----------------------------------------------------------------------------- discovery


def test_find_part_files_recursive_sorted_hidden_skipped(catalogue):
    files = find_part_files([catalogue])
    assert [Path(f).relative_to(catalogue).as_posix() for f in files] == sorted(EXPECTED)
    # an explicit file is kept whatever its suffix; the same file twice is one part
    extra = find_part_files([catalogue / "good/square.json", catalogue / "bad/notes.txt", catalogue / "good"])
    assert [Path(f).relative_to(catalogue).as_posix() for f in extra] == [
        "bad/notes.txt", "good/deep/nested/l-bracket.json", "good/rectangle-2x1.json", "good/square.json"]


# ----------------------------------------------------------------------------- one record per part


def test_catalogue_gives_one_record_per_file_with_its_status(catalogue, tmp_path):
    out = tmp_path / "out.jsonl"
    result = invoke(catalogue, "--out", out, "--workers", 2)
    assert result.exit_code == 1, result.stderr  # some parts are errors; every other record is kept
    records = jsonl(out)
    assert len(records) == len(EXPECTED)
    got = by_file(records, catalogue)
    assert {f: r["status"] for f, r in got.items()} == EXPECTED
    for f, needle in ERRORS.items():
        assert needle in got[f]["error"] and f in got[f]["error"]  # the message names the file
        assert got[f]["feasible"] is None and got[f]["n_fences"] is None
    assert got["good/square.json"]["n_fences"] == 1 and got["good/rectangle-2x1.json"]["n_fences"] == 2
    assert "no feeder" in got["good/deep/nested/l-bracket.json"]["reason"]
    for f, r in got.items():
        assert r["schema"] == "feeder-opt.design/1" and r["model"]["exit"] == "band"
        assert ("error" in r) == (EXPECTED[f] == "error")
        if r["status"] == "ok":  # an independent check: the fences orient the part in a dense simulation
            verify_design(read_part(r["part"]["source"]), 0.3, "band", [f_["angle_deg"] for f_ in r["fences"]])
    assert "status: 2 ok, 1 infeasible, 3 error" in result.stderr
    assert result.stdout == ""


def test_all_good_exits_0_and_infeasible_is_not_an_error(catalogue, tmp_path):
    result = invoke(catalogue / "good", "--out", tmp_path / "good.jsonl")
    assert result.exit_code == 0, result.stderr
    assert [r["status"] for r in jsonl(tmp_path / "good.jsonl")] == ["infeasible", "ok", "ok"]


def test_exit_all_records_every_exit_model_in_path_then_exit_order(tmp_path):
    files = [MODELS / "square.json", MODELS / "triangle.json", MODELS / "rectangle-2x1.json"]
    out = tmp_path / "all.jsonl"
    assert invoke(*files, "--exit", "all", "--out", out).exit_code == 0
    keys = [(Path(r["part"]["source"]).name, r["model"]["exit"]) for r in jsonl(out)]
    assert keys == [(f, e) for f in ("rectangle-2x1.json", "square.json", "triangle.json")
                    for e in ("band", "belt", "fence")]
    statuses = {k: r["status"] for k, r in zip(keys, jsonl(out))}
    assert statuses[("triangle.json", "band")] == "infeasible" and statuses[("triangle.json", "fence")] == "ok"


def test_output_order_does_not_depend_on_workers(tmp_path):
    one, two = tmp_path / "one.jsonl", tmp_path / "two.jsonl"
    assert invoke(MODELS, "--exit", "belt", "--workers", 1, "--out", one).exit_code == 0
    assert invoke(MODELS, "--exit", "belt", "--workers", 2, "--out", two).exit_code == 0
    assert normalized(jsonl(one)) == normalized(jsonl(two))
    sources = [r["part"]["source"] for r in jsonl(one)]
    assert sources == sorted(sources) and len(sources) == len(find_part_files([MODELS]))  # JSON, DXF and SVG


def test_stdout_gets_jsonl_and_stderr_the_summary(tmp_path):
    result = invoke(MODELS / "square.json", MODELS / "gear.json")
    assert result.exit_code == 0
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert [(r["part"]["name"], r["status"]) for r in lines] == [("gear", "infeasible"), ("square", "ok")]
    assert "status: 1 ok, 1 infeasible, 0 error" in result.stderr
    assert "parts by number of fences" in result.stderr and "slowest:\n" in result.stderr


def test_explicit_file_of_another_suffix_is_an_error_record(catalogue, tmp_path):
    result = invoke(catalogue / "bad/notes.txt", MODELS / "square.json", "--out", tmp_path / "o.jsonl")
    assert result.exit_code == 1
    records = jsonl(tmp_path / "o.jsonl")  # sorted by path: which comes first depends on where we run
    notes, square = sorted(records, key=lambda r: r["status"] != "error")
    assert notes["status"] == "error" and "unsupported part format '.txt'" in notes["error"]
    assert square["status"] == "ok"


def test_time_limit_is_an_error_record_and_the_rest_is_kept(tmp_path):
    out = tmp_path / "t.jsonl"
    result = invoke(MODELS / "l-bracket.json", MODELS / "square.json", "--exit", "fence",
                    "--time-limit", "1e-6", "--out", out)
    assert result.exit_code == 1
    lb, sq = jsonl(out)
    assert lb["status"] == "error" and "time limit" in lb["error"] and "l-bracket.json" in lb["error"]
    assert sq["status"] == "ok" and sq["n_fences"] == 1


def test_hard_limit_stops_a_part_outside_the_search(monkeypatch):
    monkeypatch.setattr(batch_jobs, "_IN_WORKER", True)  # the alarm is armed in workers only
    monkeypatch.setattr(batch_jobs, "HARD_LIMIT_GRACE", 0.0)
    monkeypatch.setattr(batch_jobs, "read_part", lambda path, **kw: time.sleep(5))
    t0 = time.perf_counter()
    job, settings = batch_jobs.BatchJob(0, "slow.json", "band"), batch_jobs.BatchSettings(FeederModel(time_limit=0.05))
    record = batch_jobs._design_job(job, settings)
    assert time.perf_counter() - t0 < 2
    assert record["status"] == "error" and record["error"] == "slow.json: stopped at the hard time limit (0.1 s)"


# ----------------------------------------------------------------------------- a worker that dies


class CrashingPart(Part):
    """Unpickling it (in a worker) ends that worker's process at once."""

    def __reduce__(self):
        return (os._exit, (70,))


def test_a_dying_worker_costs_only_its_own_part():
    rect = make_part(RECTANGLE, name="rect")
    crash = CrashingPart(**{f.name: getattr(rect, f.name) for f in dataclasses.fields(Part)})
    object.__setattr__(crash, "name", "crash")
    items = [rect, MODELS / "square.json", crash, MODELS / "rectangle-2x1.json", MODELS / "hex-nut.json"]
    results = sorted(design_many(items, workers=2), key=lambda r: r.index)
    assert [r.index for r in results] == [0, 1, 2, 3, 4]
    assert [r.status for r in results] == ["ok", "ok", "error", "ok", "ok"]
    assert "worker process died" in results[2].error and "exit code 70" in results[2].error
    assert [r.n_fences for r in results] == [2, 1, None, 2, 1]


# ----------------------------------------------------------------------------- the Python API


def test_design_many_yields_every_part_and_exit_as_completed():
    rect = make_part(RECTANGLE, name="rect")
    results = list(design_many([rect, str(MODELS / "square.json")], FeederModel(), exits="all", workers=2))
    assert sorted((r.index, r.exit) for r in results) == [(i, e) for i in (0, 1) for e in ("band", "belt", "fence")]
    assert all(r.status == "ok" and r.error is None for r in results)
    assert {r.name for r in results} == {"rect", "square"}
    assert {r.source for r in results if r.index == 0} == {None}
    first = next(r for r in results if r.index == 0 and r.exit == "band")
    assert first.record["n_fences"] == first.n_fences == 2 and first.record["status"] == "ok"


def test_design_many_can_stop_early_and_checks_its_arguments():
    gen = design_many(MODELS, workers=2)
    assert next(gen).status in ("ok", "infeasible")
    gen.close()  # stops the workers
    with pytest.raises(ValueError, match="'curved' is not a valid exit model"):
        design_many(MODELS, exits=["curved"])
    with pytest.raises(ValueError, match="workers must be an integer >= 1, got 0"):
        design_many(MODELS, workers=0)


@pytest.mark.solver
def test_robust_records_carry_the_margin_in_json_and_csv(tmp_path):
    args = [MODELS / "rectangle-2x1.json", MODELS / "gear.json", "--exit", "belt", "--robust", "--workers", 1]
    result = invoke(*args, "--out", tmp_path / "r.jsonl")
    assert result.exit_code == 0, result.stderr
    gear, rect = jsonl(tmp_path / "r.jsonl")
    assert gear["status"] == "infeasible" and "robust" not in gear
    assert rect["robust"]["status"] == "optimal" and rect["robust"]["margin_deg"] > 0
    assert all(f["margin_deg"] == pytest.approx(rect["robust"]["margin_deg"]) for f in rect["fences"])
    verify_design(read_part(MODELS / "rectangle-2x1.json"), 0.3, "belt", [f["angle_deg"] for f in rect["fences"]])
    assert batch_output._csv_row(gear)["margin_deg"] == ""  # one run only: a worker imports cvxpy for seconds
    assert float(batch_output._csv_row(rect)["margin_deg"]) == rect["robust"]["margin_deg"]


# ----------------------------------------------------------------------------- CSV = JSONL


def test_csv_and_jsonl_agree(catalogue, tmp_path):
    j, c = tmp_path / "r.jsonl", tmp_path / "r.csv"
    assert invoke(catalogue, "--exit", "all", "--out", j).exit_code == 1
    assert invoke(catalogue, "--exit", "all", "--out", c).exit_code == 1
    records = jsonl(j)
    with open(c, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(records) == 3 * len(EXPECTED)
    for rec, row in zip(records, rows):
        assert row["source"] == rec["part"]["source"] and row["name"] == rec["part"]["name"]
        assert row["exit"] == rec["model"]["exit"] and row["status"] == rec["status"]
        assert row["n_fences"] == ("" if rec["n_fences"] is None else str(rec["n_fences"]))
        angles = [float(a) for a in row["angles_deg"].split(";")] if row["angles_deg"] else []
        assert angles == [f["angle_deg"] for f in rec["fences"]]
        final = rec["final"]["orientation_deg"] if rec["final"] else None
        assert (float(row["final_orientation_deg"]) if row["final_orientation_deg"] else None) == final
        assert row["error"] == rec.get("error", "") and row["reason"] == rec.get("reason", "")
        assert float(row["friction"]) == rec["model"]["friction"] == 0.3
        assert int(row["max_fences"]) == rec["model"]["max_fences"] and row["margin_deg"] == ""


# ----------------------------------------------------------------------------- interruption and resume


def slow_catalogue(root: Path, n: int = 8) -> Path:
    """Parts that take a few tenths of a second each under idealised exits."""
    root.mkdir()
    slow = ["triangle", "trapezoid", "quadrilateral", "l-bracket"]
    for i in range(n):
        data = json.loads((MODELS / f"{slow[i % len(slow)]}.json").read_text())
        data["name"] = f"p{i:02d}"
        (root / f"p{i:02d}.json").write_text(json.dumps(data))
    return root


def start(args, cwd) -> subprocess.Popen:
    """A batch to interrupt: the numpy search loop (not the compiled kernel) keeps each part slow enough."""
    env = {**os.environ, "FEEDER_OPT_KERNEL": "numpy"}
    return subprocess.Popen([str(SCRIPT), "batch", *map(str, args)], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True, env=env)


def wait_for_lines(path: Path, n: int, proc, timeout: float = 30.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if path.exists() and len(path.read_text().splitlines()) >= n:
            return
        assert proc.poll() is None, "the batch ended before it could be interrupted"
        time.sleep(0.05)
    raise AssertionError(f"{path} never reached {n} lines")


def test_resume_after_sigkill_gives_the_uninterrupted_file(tmp_path):
    cat = slow_catalogue(tmp_path / "cat")
    out = tmp_path / "out.jsonl"
    opts = ["--exit", "fence", "--workers", 1, "--checkpoint-seconds", 0]
    proc = start([cat, "--out", out, *opts], tmp_path)
    try:
        wait_for_lines(out, 2, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the batch, its forkserver and its workers
        proc.communicate()
    partial = out.read_text().splitlines()
    assert 2 <= len(partial) < 8
    assert all(json.loads(line)["status"] == "ok" for line in partial)  # a complete, valid file

    resumed = subprocess.run([str(SCRIPT), "batch", cat, "--out", out, "--resume", *map(str, opts[:2])],
                             cwd=tmp_path, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert f"resumed: {len(partial)} records kept" in resumed.stderr
    assert f"{8 - len(partial)} designed" in resumed.stderr
    final = out.read_text().splitlines()
    assert [line for line in final if line in partial] == partial  # kept verbatim, in place

    ref = tmp_path / "ref.jsonl"
    assert invoke(cat, "--out", ref, "--exit", "fence", "--workers", 2).exit_code == 0
    assert normalized(jsonl(out)) == normalized(jsonl(ref))


@pytest.mark.parametrize("again", [pytest.param((), id="once"), pytest.param((0.01, 0.05), id="three-times")])
def test_sigint_writes_what_is_done_and_exits_130(tmp_path, again):
    cat = slow_catalogue(tmp_path / "cat")
    out = tmp_path / "out.csv"
    proc = start([cat, "--out", out, "--exit", "fence", "--workers", 1, "--checkpoint-seconds", 0], tmp_path)
    try:
        wait_for_lines(out, 2, proc)  # the CSV header and one record
        seen = len(out.read_text().splitlines()) - 1
        os.kill(proc.pid, signal.SIGINT)  # the main process only: it must stop its workers itself
        for gap in again:  # an impatient user: more Ctrl-C while it stops change nothing (stop_once)
            time.sleep(gap)
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, stderr
    assert "interrupted; the records so far are in" in stderr and "Traceback" not in stderr
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert seen <= len(rows) < 8 and {r["status"] for r in rows} == {"ok"}
    assert [r["name"] for r in rows] == sorted(r["name"] for r in rows)
    assert not [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_an_interrupted_run_writes_every_record_done_so_far(tmp_path):
    out = tmp_path / "o.jsonl"

    def stop_after_3(result, done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):  # no checkpoint was due: the final write keeps the 3
        batch_output.run_batch([MODELS], out=str(out), exits="belt", workers=2, checkpoint_seconds=1e9,
                        on_result=stop_after_3)
    records = jsonl(out)
    assert len(records) == 3 and len({r["part"]["source"] for r in records}) == 3
    sources = [r["part"]["source"] for r in records]
    assert sources == sorted(sources)


def test_resume_of_a_csv_redoes_only_the_missing_rows(tmp_path):
    full = tmp_path / "full.csv"
    assert invoke(MODELS, "--exit", "belt", "--out", full).exit_code == 0
    lines = full.read_text().splitlines(keepends=True)
    part = tmp_path / "part.csv"
    part.write_text("".join(lines[:1] + lines[1::2]))  # the header and every other row
    result = invoke(MODELS, "--exit", "belt", "--out", part, "--resume")
    assert result.exit_code == 0, result.stderr
    assert f"resumed: {len(lines[1::2])} records kept" in result.stderr
    assert f"{len(lines[2::2])} designed" in result.stderr

    def rows(path):
        with open(path, newline="") as fh:
            return [{k: v for k, v in r.items() if k != "seconds"} for r in csv.DictReader(fh)]

    assert rows(part) == rows(full)
    assert part.read_text().splitlines(keepends=True)[1::2] == lines[1::2]  # kept rows are untouched


def test_resume_without_a_file_starts_afresh_and_resume_of_a_complete_file_does_nothing(tmp_path):
    out = tmp_path / "o.jsonl"
    assert invoke(MODELS / "square.json", "--out", out, "--resume").exit_code == 0
    before = out.read_text()
    result = invoke(MODELS / "square.json", "--out", out, "--resume")
    assert result.exit_code == 0 and "0 designed" in result.stderr and out.read_text() == before


def test_resume_refuses_records_made_with_other_options(tmp_path):
    out = tmp_path / "o.jsonl"
    assert invoke(MODELS / "square.json", "--out", out).exit_code == 0
    result = invoke(MODELS / "square.json", "--out", out, "--resume", "--friction", "0.5")
    assert result.exit_code == 1
    assert result.stderr.strip() == (f"error: {out}: line 1 was designed with friction 0.3, not 0.5; "
                                     "run without --resume to start afresh")
    (tmp_path / "junk.jsonl").write_text("{}\n")
    result = invoke(MODELS / "square.json", "--out", tmp_path / "junk.jsonl", "--resume")
    assert result.exit_code == 1 and "line 1 is not a feeder-opt batch record" in result.stderr


# ----------------------------------------------------------------------------- usage


@pytest.mark.parametrize(("args", "message"), [
    (["--out", "x.json"], "'x.json' must end in .jsonl or .csv"),
    (["--resume"], "--resume needs --out FILE"),
    (["--workers", "0"], "0 is not in the range x>=1"),
    (["--exit", "curved"], "'curved' is not one of"),
    (["--time-limit", "0"], "0 is not in the range x>0"),
])
def test_usage_errors_exit_2(args, message):
    result = invoke(MODELS / "square.json", *args)
    assert result.exit_code == 2 and message in result.stderr


def test_an_unwritable_output_fails_before_any_work(tmp_path):
    result = invoke(MODELS, "--out", tmp_path / "no-such-dir" / "o.jsonl")
    assert result.exit_code == 1
    assert result.stderr.startswith(f"error: {tmp_path / 'no-such-dir' / 'o.jsonl'}: cannot write (")
    assert "batch:" not in result.stderr


def test_missing_path_and_empty_folder_are_usage_errors(tmp_path):
    result = invoke(tmp_path / "nope")
    assert result.exit_code == 2 and "does not exist" in result.stderr
    (tmp_path / "empty").mkdir()
    result = invoke(tmp_path / "empty")
    assert result.exit_code == 2 and "no part files (.json, .dxf, .svg) under" in result.stderr
    assert not list(tmp_path.glob("*.jsonl"))


# ----------------------------------------------------------------------------- the console script


def test_console_script_end_to_end_without_a_terminal(catalogue, tmp_path):
    proc = subprocess.run([str(SCRIPT), "batch", "catalogue", "--out", "r.csv"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout == "" and "\x1b[" not in proc.stderr  # no progress bar off a terminal
    assert proc.stderr.splitlines()[1] == "status: 2 ok, 1 infeasible, 3 error"
    with open(tmp_path / "r.csv", newline="") as fh:
        got = {r["source"]: r["status"] for r in csv.DictReader(fh)}
    assert got == {os.path.join("catalogue", *f.split("/")): s for f, s in EXPECTED.items()}


def test_importing_the_batch_library_loads_no_cli_or_plotting():
    code = ("import sys, feeder_opt.batch; "
            "print(sorted(m for m in ('click', 'rich', 'cvxpy', 'matplotlib', 'jinja2') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "[]"


# ----------------------------------------------------------------------------- the summary


def test_summary_counts_statuses_fences_per_exit_and_slowest():
    E = batch_output._Entry
    entries = [E("a.json", "band", "ok", 2, 0.5, ""), E("a.json", "fence", "ok", 4, 2.0, ""),
               E("b.json", "band", "infeasible", None, 0.1, ""), E("c.json", "band", "error", None, None, "")]
    lines = summary_lines(BatchRun(entries, designed=4, seconds=2.0, workers=2, exits=("band", "fence")), slowest=2)
    assert lines[0] == "batch: 3 parts, 4 records (band, fence); 4 designed in 2.0 s with 2 workers, 2.0/s"
    assert lines[1] == "status: 2 ok, 1 infeasible, 1 error"
    assert lines[2:6] == ["parts by number of fences:",
                          "  exit   2  4  infeasible  error",
                          "  band   1  0           1      1",
                          "  fence  0  1           0      0"]
    assert lines[6:] == ["slowest:", "      2.00 s  a.json (fence)", "      0.50 s  a.json (band)"]


# ----------------------------------------------------------------------------- --reports DIR


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.rows = [], 0

    def handle_starttag(self, tag, attrs):
        if tag == "a":
            self.links.append(dict(attrs)["href"])
        elif tag == "tr":
            self.rows += 1


def test_reports_folder_has_a_report_per_designed_part_and_an_index(catalogue, tmp_path):
    shutil.copy(MODELS / "rectangle-2x1.json", catalogue / "bad/rectangle-2x1.json")  # a second stem
    out, folder = tmp_path / "o.jsonl", tmp_path / "reports" / "nested"
    result = invoke(catalogue, "--out", out, "--reports", folder)
    assert result.exit_code == 1  # the bad parts
    assert f"reports: {folder / 'index.html'}" in result.stderr
    records = jsonl(out)
    designed = [r for r in records if r["status"] != "error"]
    assert len(designed) == 4 and all(r["report"].endswith("-band.html") for r in designed)
    assert all("report" not in r for r in records if r["status"] == "error")
    names = [r["report"] for r in designed]
    assert len(set(names)) == len(names)  # two rectangle-2x1.json files, two reports
    assert sorted(p.name for p in folder.iterdir()) == sorted([*names, "index.html"])
    for r in designed:
        page = (folder / r["report"]).read_text(encoding="utf-8")
        assert page.startswith("<!DOCTYPE html>") and r["part"]["name"] in page
        assert ("No feeder" in page) == (r["status"] == "infeasible")
    index = _Links()
    index.feed((folder / "index.html").read_text(encoding="utf-8"))
    assert sorted(index.links) == sorted(names)
    assert index.rows >= len(records) + 1  # a header and a row per record (and the histogram)
    html = (folder / "index.html").read_text(encoding="utf-8")
    assert "not valid JSON" in html and "intersects itself" in html
    assert not [p for p in folder.iterdir() if p.name.endswith(".tmp")]


def test_report_names_are_stable_and_distinct():
    from feeder_opt.batch.pool import make_jobs, report_names

    a, b = os.path.join("x", "bolt.json"), os.path.join("y", "bolt.json")
    names = report_names([a, b, "nut.json", make_part(RECTANGLE, name="a <plate>/1")])
    assert names[2:] == ["nut", "a_plate_1"] and names[0] != names[1]
    assert all(n.startswith("bolt-") and len(n) == len("bolt-") + 8 for n in names[:2])
    assert report_names([b, a]) == [names[1], names[0]]  # a name follows its file, not its position
    jobs = make_jobs(["nut.json"], ("band", "fence"), True)
    assert [j.report for j in jobs] == ["nut-band.html", "nut-fence.html"]
    assert [j.report for j in make_jobs(["nut.json"], ("band",), False)] == [None]


def test_a_report_that_fails_keeps_the_design_in_an_error_record(monkeypatch, tmp_path):
    import feeder_opt.report as report

    def broken(*args, **kwargs):
        raise RuntimeError("no ink")

    monkeypatch.setattr(report, "write_report", broken)
    job = batch_jobs.BatchJob(0, str(MODELS / "rectangle-2x1.json"), "band", "rect-band.html")
    record = batch_jobs._design_job(job, batch_jobs.BatchSettings(FeederModel(), reports=str(tmp_path)))
    assert record["status"] == "error" and record["n_fences"] == 2 and len(record["fences"]) == 2
    assert record["error"].endswith("rectangle-2x1.json: report not written: internal error (RuntimeError: no ink)")
    assert "report" not in record and list(tmp_path.iterdir()) == []


def test_resume_with_reports_keeps_the_links_of_the_kept_records(tmp_path):
    out, folder = tmp_path / "o.jsonl", tmp_path / "rep"
    parts = [MODELS / "square.json", MODELS / "rectangle-2x1.json"]
    assert invoke(parts[0], "--out", out, "--reports", folder).exit_code == 0
    result = invoke(*parts, "--out", out, "--reports", folder, "--resume")
    assert result.exit_code == 0 and "1 designed" in result.stderr
    index = _Links()
    index.feed((folder / "index.html").read_text(encoding="utf-8"))
    assert sorted(index.links) == ["rectangle-2x1-band.html", "square-band.html"]


def test_reports_folder_that_cannot_be_written_is_a_one_line_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = invoke(MODELS / "square.json", "--reports", blocker / "sub")
    assert result.exit_code == 1
    assert result.stderr.startswith(f"error: {blocker / 'sub'}: cannot create the report folder (")
    assert result.stderr.count("\n") == 1


@pytest.mark.skipif(bool(missing_browser()), reason=missing_browser() or "browser present")
def test_index_links_open_the_reports_in_headless_chromium(tmp_path):
    from playwright.sync_api import sync_playwright

    folder = tmp_path / "rep"
    assert invoke(MODELS / "rectangle-2x1.json", MODELS / "triangle.json", "--reports", folder).exit_code == 0
    errors = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page()
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto((folder / "index.html").as_uri(), wait_until="load")
            assert page.locator("#catalogue tbody tr").count() == 2
            page.get_by_role("link", name="rectangle-2x1").click()
            page.wait_for_load_state("load")
            assert page.url.endswith("/rectangle-2x1-band.html")
            assert page.locator("h1").inner_text() == "Fence feeder for rectangle-2x1"
            assert page.locator("figure img").count() >= 4
            assert page.locator("img").evaluate_all("xs => xs.every(x => x.complete && x.naturalWidth > 0)")
        finally:
            browser.close()
    assert errors == []


def test_robust_workers_preload_the_solver_the_tuning_uses():
    """A margin needs only HiGHS (no cvxpy import per worker); the QP preferences need cvxpy."""
    from feeder_opt.batch.jobs import BatchSettings
    from feeder_opt.batch.pool import _solver
    from feeder_opt.robust import Uncertainty
    from feeder_opt.search import FeederModel

    model = FeederModel()
    assert _solver(BatchSettings(model, False, None, 50)) is None
    assert _solver(BatchSettings(model, True, None, 50)) == "highspy"
    assert _solver(BatchSettings(model, True, Uncertainty(preference="near"), 50)) == "cvxpy"
