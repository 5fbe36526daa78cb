"""Data safety (issue 14): what outputs overwrite, what resume keeps, what reaches a terminal or a spreadsheet.

Device nodes, FIFOs and links are made inside each test's tmp_path (mknod
needs root; those tests skip otherwise); /dev/full is only ever written to.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import threading
import time
import unicodedata
from pathlib import Path

import pytest
from click.testing import CliRunner
from helpers import MODELS
from hypothesis import given
from hypothesis import strategies as st

from feeder_opt.batch import run_batch
from feeder_opt.cli import main
from feeder_opt.errors import OutputError
from feeder_opt.io import atomic
from feeder_opt.io.atomic import exclusive_lock, output_clash, write_bytes_atomic
from feeder_opt.io.safe_text import FORMULA_STARTS, csv_cell, csv_uncell, printable
from feeder_opt.search import FeederModel

FULL = "/dev/full"
ROOT = Path(__file__).resolve().parent.parent
FEEDER_OPT = [sys.executable, "-m", "feeder_opt"]
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="mknod of a character device needs root")
needs_full = pytest.mark.skipif(not os.path.exists(FULL), reason="no /dev/full")


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def _square(tmp_path, filename="part.json", **extra) -> Path:
    p = tmp_path / filename
    p.write_text(json.dumps({"vertices": [[0, 0], [2, 0], [2, 1], [0, 1]], **extra}))
    return p


def _char_device(path: Path, major: int, minor: int) -> Path:
    os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(major, minor))
    return path


# ----------------------------------------------------------------------------- the writer
@needs_root
def test_a_character_device_output_stays_a_device(tmp_path):
    null = _char_device(tmp_path / "null", 1, 3)
    result = invoke("design", _square(tmp_path), "--json", null)
    assert result.exit_code == 0, result.output
    assert stat.S_ISCHR(os.stat(null).st_mode)  # not turned into a regular file
    assert not list(tmp_path.glob(".null.*"))


@needs_root
def test_a_full_device_is_one_line_and_exit_1(tmp_path):
    full = _char_device(tmp_path / "full", 1, 7)
    result = invoke("design", _square(tmp_path), "--json", full)
    assert result.exit_code == 1
    assert result.stderr == f"error: {full}: cannot write (No space left on device)\n"
    assert stat.S_ISCHR(os.stat(full).st_mode)


@needs_root
def test_batch_out_onto_a_full_device_fails(tmp_path):
    full = _char_device(tmp_path / "full.jsonl", 1, 7)
    result = invoke("batch", _square(tmp_path), "--out", full, "--workers", "1")
    assert result.exit_code == 1
    assert result.stderr.startswith(f"error: {full}: cannot write (No space left on device)")
    assert "Traceback" not in result.stderr


def test_a_fifo_output_is_written_through(tmp_path):
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    write_bytes_atomic(fifo, b'{"a": 1}\n')
    reader.join(10)
    assert got == [b'{"a": 1}\n']
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_symlinked_output_keeps_its_link_and_replaces_the_target(tmp_path):
    target = tmp_path / "real" / "design.json"
    target.parent.mkdir()
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    result = invoke("design", _square(tmp_path), "--json", link)
    assert result.exit_code == 0
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert json.loads(target.read_text())["feasible"] is True


def test_a_directory_or_socket_output_is_refused(tmp_path):
    with pytest.raises(OutputError, match="is a directory"):
        write_bytes_atomic(tmp_path, b"x")


def test_a_failed_write_never_leaves_a_truncated_file(tmp_path, monkeypatch):
    good = tmp_path / "design.json"
    good.write_text("the good one")
    real_write = atomic._write_all

    def fills_up(fd, data):  # the disk fills up half-way through the temporary file
        real_write(fd, data[: len(data) // 2])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic, "_write_all", fills_up)
    with pytest.raises(OutputError, match="No space left on device"):
        write_bytes_atomic(good, b"new" * 1000)
    monkeypatch.undo()
    assert good.read_text() == "the good one"
    assert [p.name for p in tmp_path.iterdir()] == ["design.json"]  # no temporary file left


@needs_full
@pytest.mark.parametrize("args", [["design"], ["design", "--json", "-"], ["analyze"], ["analyze", "--json", "-"]])
def test_stdout_on_a_full_device_is_exit_1(tmp_path, args):
    part = _square(tmp_path)
    with open(FULL, "w") as full:
        r = subprocess.run([*FEEDER_OPT, args[0], str(part), *args[1:]], stdout=full, stderr=subprocess.PIPE,
                           text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 1
    assert r.stderr == "error: <stdout>: cannot write (No space left on device)\n"


@pytest.mark.parametrize("into", ["pipe", "file"])
def test_json_to_dev_stdout_goes_to_stdout_and_leaves_it_what_it_was(tmp_path, into):
    part, dev_stdout = _square(tmp_path), tmp_path / "stdout"
    dev_stdout.symlink_to("/proc/self/fd/1")  # what /dev/stdout is, made here
    cmd = [*FEEDER_OPT, "design", str(part), "--json", str(dev_stdout)]
    if into == "pipe":
        out = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, cwd=ROOT, timeout=120).stdout
    else:
        with open(tmp_path / "redirected.txt", "w") as fh:
            subprocess.run(cmd, stdout=fh, cwd=ROOT, timeout=120, check=True)
        out = (tmp_path / "redirected.txt").read_text()
        assert not (tmp_path / "redirected.txt").is_symlink()
    assert out.startswith('{\n  "schema": "feeder-opt.design/1"')
    assert "-fence feeder for part" in out  # the table still follows on the same stdout


# ----------------------------------------------------------------------------- an output that is an input
@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_an_output_that_is_the_input_is_a_usage_error(tmp_path, how):
    part = _square(tmp_path)
    before = part.read_bytes()
    out = tmp_path / "out.json"
    if how == "same":
        out = part
    elif how == "symlink":
        out.symlink_to(part)
    else:
        os.link(part, out)
    for cmd in (["design", part, "--json", out], ["analyze", part, "--json", out],
                ["design", part, "--report", out.with_suffix(".html")] if how == "same" else None):
        if cmd is None:
            continue
        result = invoke(*cmd)
        if cmd[-1] == out:
            assert result.exit_code == 2, result.output
            assert "is the same file as" in result.stderr
    assert part.read_bytes() == before


def test_report_and_batch_refuse_to_overwrite_their_inputs(tmp_path):
    part = _square(tmp_path)
    design = tmp_path / "d.json"
    assert invoke("design", part, "--json", design).exit_code == 0
    html = tmp_path / "d.html"
    html.symlink_to(design)
    result = invoke("report", design, "--out", html)
    assert result.exit_code == 2 and "is the same file as" in result.stderr
    out = tmp_path / "o.jsonl"
    out.symlink_to(part)
    result = invoke("batch", part, "--out", out)
    assert result.exit_code == 2 and "is the same file as" in result.stderr
    assert json.loads(part.read_text())["vertices"]


def test_output_clash_ignores_new_files_and_stdout(tmp_path):
    part = _square(tmp_path)
    assert output_clash({"--json": tmp_path / "new.json", "--out": "-"}, [part]) is None
    assert output_clash({"--json": part}, [part]) == ("--json", str(part))


# ----------------------------------------------------------------------------- resume and locking
def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def test_resume_with_fewer_paths_or_exit_models_keeps_every_record(tmp_path):
    a, b = _square(tmp_path, "a.json"), _square(tmp_path, "b.json", name="b")
    out = tmp_path / "o.jsonl"
    model = FeederModel(angle_step=5)
    run_batch([a, b], model, out=str(out), exits="all", workers=1)
    assert len(_records(out)) == 6
    before = {(r["part"]["source"], r["model"]["exit"]): r for r in _records(out)}
    run = run_batch([a], model, out=str(out), exits="band", workers=1, resume=True)
    after = {(r["part"]["source"], r["model"]["exit"]): r for r in _records(out)}
    assert after == before  # nothing dropped, nothing changed
    assert run.kept_other == 5 and run.skipped == 1 and len(run.entries) == 1


def test_two_batches_on_one_out_fail_clearly(tmp_path):
    out = tmp_path / "o.jsonl"
    with exclusive_lock(out):
        with pytest.raises(OutputError, match="is being written by another feeder-opt run"):
            run_batch([_square(tmp_path)], FeederModel(angle_step=5), out=str(out), workers=1)
    assert not out.exists()


def test_a_second_batch_process_on_the_same_out_exits_1(tmp_path):
    out = tmp_path / "o.jsonl"
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from feeder_opt.io.atomic import exclusive_lock\n"
        f"with exclusive_lock({str(out)!r}):\n    print('locked', flush=True); time.sleep(60)")],
        stdout=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        assert holder.stdout.readline().strip() == "locked"
        result = invoke("batch", _square(tmp_path), "--out", out, "--workers", "1")
        assert result.exit_code == 1
        assert "is being written by another feeder-opt run" in result.stderr
    finally:
        holder.kill()
        holder.communicate()


# ----------------------------------------------------------------------------- injection
@pytest.mark.parametrize("name", ["=HYPERLINK(\"http://x\")", "+1+1", "-2+3", "@SUM(A1)", "\tx", "\rx", "'=x"])
def test_csv_cells_that_could_be_formulas_are_neutralised_and_resume_round_trips(tmp_path, name):
    part = tmp_path / "p.json"
    part.write_text(json.dumps({"name": name, "vertices": [[0, 0], [2, 0], [2, 1], [0, 1]]}))
    out = tmp_path / "o.csv"
    model = FeederModel(angle_step=5)
    run_batch([part], model, out=str(out), workers=1)
    with open(out, newline="", encoding="utf-8") as fh:
        (row,) = csv.DictReader(fh)
    assert row["name"] == "'" + name
    assert not any(v.startswith(("=", "+", "@")) for v in row.values())
    first = out.read_text()
    run = run_batch([part], model, out=str(out), workers=1, resume=True)
    assert run.skipped == 1 and out.read_text() == first  # read back and written again unchanged


@given(st.text(max_size=12))
def test_csv_cell_is_reversible_and_never_starts_a_formula(text):
    cell = csv_cell(text)
    assert csv_uncell(cell) == text
    assert not cell.startswith(FORMULA_STARTS)


@given(st.text(max_size=20))
def test_printable_leaves_no_control_character(text):
    shown = printable(text)
    assert not any(unicodedata.category(ch).startswith("C") for ch in shown)
    assert shown == text or "\\" in shown


def test_names_with_escapes_reach_the_terminal_escaped(tmp_path):
    part = tmp_path / "e\x1b[31msc.json"
    part.write_text(json.dumps({"name": "bolt\x1b[2J\x00[bold]x[/bold]", "vertices": [[0, 0], [2, 0], [2, 1], [0, 1]]}))
    for cmd, shown in ((["design", part], "bolt\\x1b[2J\\x00[bold]x[/bold]"),
                       (["analyze", part], "bolt\\x1b[2J\\x00[bold]x[/bold]"),
                       (["design", part, "--angles", "80:80", "--exit", "fence", "--max-fences", "1"], "e\\x1b[31msc"),
                       (["design", tmp_path / "e\x1bmissing.json"], "error: " + str(tmp_path) + "/e\\x1bmissing")):
        result = invoke(*cmd)
        text = result.stdout + result.stderr
        assert "\x1b" not in text and "\x00" not in text, cmd
        assert shown in text, (cmd, text)


# ----------------------------------------------------------------------------- Ctrl-C and orphans
def _wait_for(path: Path, seconds: float = 60.0) -> None:
    end = time.monotonic() + seconds
    while not path.exists() and time.monotonic() < end:
        time.sleep(0.05)


def _wait_for_cpu(pid: int, seconds: float, timeout: float = 120.0) -> None:
    """Wait until process ``pid`` has used ``seconds`` of CPU time (user + system)."""
    tick = os.sysconf("SC_CLK_TCK")
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / tick >= seconds:
            return
        time.sleep(0.05)
    raise AssertionError(f"process {pid} never used {seconds} s of CPU")


def _interrupt_design(tmp_path, *gaps: float, command=FEEDER_OPT) -> tuple[int, str]:
    """Ctrl-C a slow ``design`` once, and again after each of ``gaps`` seconds; its exit code and stderr."""
    part = tmp_path / "slow.json"
    shutil.copy(MODELS / "bracket-with-hole.json", part)  # tens of seconds of search at this step in the numpy loop
    env = {**os.environ, "FEEDER_OPT_KERNEL": "numpy"}  # the compiled kernel could finish before the signal
    p = subprocess.Popen([*command, "design", str(part), "--angle-step", "0.05", "--exit", "fence", "--robust"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env)
    _wait_for_cpu(p.pid, 2.0)  # past start-up (about 0.5 s of CPU) and into the search, however loaded the machine
    p.send_signal(signal.SIGINT)
    for gap in gaps:
        time.sleep(gap)
        p.send_signal(signal.SIGINT)  # does nothing once the process has ended
    _, err = p.communicate(timeout=60)
    return p.returncode, err


@pytest.mark.parametrize("command", [pytest.param(FEEDER_OPT, id="python-m"),
                                     pytest.param([str(Path(sys.executable).with_name("feeder-opt"))], id="script")])
def test_ctrl_c_during_design_exits_130(tmp_path, command):
    code, err = _interrupt_design(tmp_path, command=command)
    assert code == 130, err
    assert err == "interrupted\n"


@pytest.mark.parametrize("gap", [0.001, 0.01, 0.05])
def test_a_second_ctrl_c_while_it_stops_changes_nothing(tmp_path, gap):
    """Before stop_once: a traceback (in threading._shutdown), or exit -2 (killed by SIGINT) after "interrupted"."""
    code, err = _interrupt_design(tmp_path, gap, gap)
    assert code == 130, err
    assert err == "interrupted\n"


def _descendants(pid: int) -> set[int]:
    found, todo = set(), [pid]
    while todo:
        p = todo.pop()
        for task in os.listdir(f"/proc/{p}/task") if os.path.isdir(f"/proc/{p}/task") else []:
            try:
                kids = Path(f"/proc/{p}/task/{task}/children").read_text().split()
            except OSError:
                continue
            found.update(map(int, kids))
            todo.extend(map(int, kids))
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.exists("/proc/self/task"), reason="needs Linux /proc")
def test_sigkill_of_the_batch_leaves_no_process_behind(tmp_path):
    parts = tmp_path / "parts"
    parts.mkdir()
    for f in ("gear.json", "l-bracket.json", "t-part.json", "keyed-shaft.json"):
        shutil.copy(MODELS / f, parts / f)
    p = subprocess.Popen([*FEEDER_OPT, "batch", str(parts), "--exit", "all", "--workers", "2", "--angle-step",
                          "0.1", "--out", str(tmp_path / "o.jsonl")],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    end = time.monotonic() + 60
    kids: set[int] = set()
    while time.monotonic() < end and len(kids) < 3:  # forkserver, resource tracker, workers
        time.sleep(0.2)
        kids |= _descendants(p.pid)
    time.sleep(0.5)
    kids |= _descendants(p.pid)
    assert len(kids) >= 3, "the batch did not start its pool"
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    end = time.monotonic() + 10
    while time.monotonic() < end and any(_alive(k) for k in kids):
        time.sleep(0.2)
    alive = [k for k in kids if _alive(k)]
    for k in alive:
        os.kill(k, signal.SIGKILL)
    assert not alive


def test_run_installs_stop_once_only_where_sigint_is_not_ignored(monkeypatch):
    import feeder_opt.cli as cli

    calls = []
    monkeypatch.setattr(cli, "main", lambda **kw: calls.append(signal.getsignal(signal.SIGINT)))
    previous = signal.getsignal(signal.SIGINT)
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # as under nohup or `&`
        cli.run()
        signal.signal(signal.SIGINT, signal.default_int_handler)
        cli.run()
        assert calls == [signal.SIG_IGN, cli.stop_once]
        with pytest.raises(KeyboardInterrupt):
            cli.stop_once(signal.SIGINT, None)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN  # the next Ctrl-C is ignored
    finally:
        signal.signal(signal.SIGINT, previous)
