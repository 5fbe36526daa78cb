"""Batch on a real Dask cluster: a LocalCluster, and a `dask scheduler` + `dask worker` pair as subprocesses.

Every comparison is with the local process pool's records for the same inputs
(only timings may differ); clusters listen on 127.0.0.1 only and are stopped by
their fixtures, also when a test fails.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import MODELS, RECTANGLE

from feeder_opt import make_part
from feeder_opt.batch import dask_pool, design_many, run_batch
from feeder_opt.batch.pool import make_jobs
from feeder_opt.batch.jobs import BatchSettings
from feeder_opt.cli import main
from feeder_opt.errors import ClusterError
from feeder_opt.geometry.polygon import Part
from feeder_opt.search import FeederModel

distributed = pytest.importorskip("distributed")

DASK = Path(sys.executable).with_name("dask")
TESTS = Path(__file__).resolve().parent
SLOW = ["triangle", "trapezoid", "quadrilateral", "l-bracket"]  # a few tenths of a second under fence exits


def untimed(record: dict) -> dict:
    """A record without its timings (the only fields two runs may differ in)."""
    r = json.loads(json.dumps(record))
    r.pop("seconds", None)
    r.get("stats", {}).pop("seconds", None)
    return r


def normalized(path) -> list[dict]:
    """The records of a JSON-lines file without their timings."""
    return [untimed(json.loads(line)) for line in Path(path).read_text().splitlines()]


def catalogue(root: Path) -> Path:
    """Good, infeasible and bad parts (unreadable, not JSON, self-intersecting)."""
    (root / "good").mkdir(parents=True)
    (root / "bad").mkdir()
    for name in ("square", "rectangle-2x1", "l-bracket", "hex-nut"):
        shutil.copy(MODELS / f"{name}.json", root / "good" / f"{name}.json")
    (root / "bad/bowtie.json").write_text(json.dumps({"vertices": [[0, 0], [2, 2], [2, 0], [0, 2]]}))
    (root / "bad/empty.json").write_text("")
    (root / "bad/not-json.json").write_text("vertices: [[0, 0], [1, 0], [0, 1]]\n")
    return root


def slow_catalogue(root: Path, n: int) -> Path:
    root.mkdir()
    for i in range(n):
        data = json.loads((MODELS / f"{SLOW[i % len(SLOW)]}.json").read_text())
        data["name"] = f"p{i:02d}"
        (root / f"p{i:02d}.json").write_text(json.dumps(data))
    return root


def local_reference(paths, tmp_path, name="ref.jsonl", **kw) -> Path:
    out = tmp_path / name
    run_batch(paths, out=str(out), workers=2, **kw)
    return out


# ----------------------------------------------------------------------------- the clusters
def _stop(procs) -> None:
    for p in reversed(procs):  # workers first, then the scheduler
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in reversed(procs):
        try:
            p.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def _start_pair(folder: Path, procs: list) -> str:
    """A scheduler on a free port of 127.0.0.1 and two single-threaded workers (under a nanny each)."""
    sched_file = folder / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": str(TESTS)}  # both unpickle the tests' own part classes
    with open(folder / "dask.log", "ab") as log:  # the children keep their own descriptors
        procs.append(subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                       "--scheduler-file", str(sched_file)], stdout=log, stderr=log, env=env,
                                      start_new_session=True))
    t0 = time.monotonic()
    while not sched_file.exists():
        assert procs[0].poll() is None and time.monotonic() - t0 < 60, (folder / "dask.log").read_text()
        time.sleep(0.1)
    address = json.loads(sched_file.read_text())["address"]
    with open(folder / "dask.log", "ab") as log:
        procs.append(subprocess.Popen([str(DASK), "worker", address, "--nworkers", "2", "--nthreads", "1",
                                       "--host", "127.0.0.1", "--no-dashboard", "--memory-limit", "500MiB"],
                                      stdout=log, stderr=log, env=env, start_new_session=True))
    return address


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """(address, client, processes) of a `dask scheduler` + `dask worker` pair started as subprocesses."""
    procs = []
    try:
        address = _start_pair(tmp_path_factory.mktemp("pair"), procs)
        with distributed.Client(address, timeout=30, set_as_default=False) as client:
            client.wait_for_workers(2, timeout=90)
            yield address, client, procs
    finally:
        _stop(procs)


@pytest.fixture(scope="module")
def local_client():
    """A client of the LocalCluster ``--scheduler local`` starts (2 processes, small memory)."""
    with dask_pool.dask_client("local", workers=2, memory_limit="500MiB") as client:
        yield client


def worker_pids(client) -> dict:
    return client.run(os.getpid)


class KillerPart(Part):
    """A part whose design ends the Dask worker process that runs it (SIGKILL), every time."""

    @property
    def geometry(self):
        with_worker = True
        try:
            distributed.get_worker()
        except ValueError:
            with_worker = False
        if with_worker:
            os.kill(os.getpid(), signal.SIGKILL)
        return super().geometry


class SpinningPart(Part):
    """A part stuck outside the search in a Dask task: its geometry spins in Python for a minute there."""

    @property
    def geometry(self):
        from distributed.worker import thread_state

        if getattr(thread_state, "key", None) is None:  # not running a task (here, or unpickling on a worker)
            return super().geometry
        t0 = time.monotonic()
        while time.monotonic() - t0 < 60:
            pass
        return super().geometry


def set_hard_limit_grace(seconds: float) -> float:
    """On a worker: the grace of the hard time limit (``jobs.HARD_LIMIT_GRACE``); the one it had."""
    from feeder_opt.batch import jobs

    old, jobs.HARD_LIMIT_GRACE = jobs.HARD_LIMIT_GRACE, seconds
    return old


def many_gon() -> Part:
    """A 400-gon whose set-up at step 0.1 alone (tables of 1000 angles) takes far longer than a second."""
    n = np.arange(400)
    r = 1 + 0.01 * np.sin(n * 1.7)
    t = 2 * np.pi * n / 400
    return make_part(np.c_[r * np.cos(t), r * np.sin(t)], name="g400")


def killer() -> KillerPart:
    rect = make_part(RECTANGLE, name="killer")
    return KillerPart(**{f.name: getattr(rect, f.name) for f in dataclasses.fields(Part)})


# ----------------------------------------------------------------------------- the command line
def test_scheduler_local_gives_the_local_pools_records(tmp_path):
    cat = catalogue(tmp_path / "cat")
    ref = local_reference([cat], tmp_path, exits="all")
    out = tmp_path / "dask.jsonl"
    result = CliRunner().invoke(main, ["batch", str(cat), "--exit", "all", "--out", str(out),
                                       "--scheduler", "local", "--workers", "2"], catch_exceptions=False)
    assert result.exit_code == 1  # the bad parts are error records, on the cluster as locally
    assert "21 designed" in result.stderr and "with 2 workers" in result.stderr
    assert normalized(out) == normalized(ref)
    assert [r["status"] for r in normalized(out)].count("error") == 9


def test_scheduler_address_with_reports_written_by_the_client(pair, tmp_path):
    address, _, _ = pair
    cat = catalogue(tmp_path / "cat")
    for name in ("hex-nut", "rectangle-2x1"):  # reports cost a second each: two are enough
        (cat / "good" / f"{name}.json").unlink()
    ref = local_reference([cat], tmp_path, reports=tmp_path / "ref-reports")
    out, reports = tmp_path / "dask.jsonl", tmp_path / "reports"
    result = CliRunner().invoke(main, ["batch", str(cat), "--out", str(out), "--reports", str(reports),
                                       "--scheduler", address], catch_exceptions=False)
    assert result.exit_code == 1, result.stderr
    records = normalized(out)
    assert records == normalized(ref)
    named = sorted(r["report"] for r in records if "report" in r)
    assert named == ["l-bracket-band.html", "square-band.html"]  # infeasible designs get one too
    assert sorted(os.listdir(reports)) == sorted(os.listdir(tmp_path / "ref-reports")) == sorted([*named, "index.html"])
    html = (reports / named[0]).read_text()
    assert html.startswith("<!DOCTYPE html>") and "feeder" in html.lower()


@pytest.mark.parametrize("args, message", [
    (["--scheduler", "127.0.0.1:8786"], "is not a Dask scheduler, must be tcp://HOST:PORT or local"),
    (["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "--workers is for the local pool"),
])
def test_scheduler_usage_errors_exit_2(args, message):
    result = CliRunner().invoke(main, ["batch", str(MODELS / "square.json"), *args])
    assert result.exit_code == 2 and message in result.stderr


def test_an_unreachable_scheduler_is_a_one_line_error(monkeypatch, tmp_path):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # free once closed: nothing listens there
    monkeypatch.setattr(dask_pool, "CONNECT_TIMEOUT", 1.0)
    result = CliRunner().invoke(main, ["batch", str(MODELS / "square.json"), "--out", str(tmp_path / "o.jsonl"),
                                       "--scheduler", f"tcp://127.0.0.1:{port}"])
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: tcp://127.0.0.1:{port}: cannot reach the Dask scheduler")


def test_the_command_line_and_the_library_load_no_dask():
    code = ("import sys, feeder_opt, feeder_opt.batch.dask_pool, feeder_opt.cli; "
            "print(sorted(m for m in ('dask', 'distributed') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "[]"


# ----------------------------------------------------------------------------- the API, a dying worker, resume
def test_design_many_on_a_cluster_takes_parts_and_files(pair):
    _, client, _ = pair
    items = [make_part(RECTANGLE, name="rect"), str(MODELS / "square.json"), str(MODELS / "missing.json")]
    key = lambda r: (r.index, r.exit)  # noqa: E731
    here = sorted(design_many(items, exits="all", workers=2), key=key)
    there = sorted(design_many(items, exits="all", client=client), key=key)
    assert [key(r) for r in there] == [(i, e) for i in range(3) for e in ("band", "belt", "fence")]
    assert [untimed(r.record) for r in there] == [untimed(r.record) for r in here]
    assert [r.status for r in there] == ["ok"] * 6 + ["error"] * 3
    assert all(r.error.startswith(str(MODELS / "missing.json")) for r in there[6:])


def test_the_window_bounds_the_futures_in_flight(pair):
    _, client, _ = pair
    settings = BatchSettings(FeederModel())
    jobs = make_jobs([str(MODELS / f"{n}.json") for n in ("square", "triangle", "pentagon", "gear", "t-part")],
                     ("band", "belt", "fence"), False)
    consumed = []

    def lazily():
        for job in jobs:
            consumed.append(job)
            yield job

    seen = []
    for res in dask_pool.execute_on(client, lazily(), settings, window=3):
        seen.append((res.index, res.exit))
        assert len(consumed) - len(seen) <= 3
    assert sorted(seen) == sorted((j.index, j.exit) for j in jobs)


def test_cad_options_reach_the_parts_read_for_the_cluster(pair, tmp_path):
    """The client reads DXF/SVG files for the workers with the batch's chord tolerance, as the local pool does."""
    _, client, _ = pair
    files = [str(MODELS / "keyed-shaft.svg"), str(MODELS / "slot-with-bore.dxf")]
    ref = local_reference(files, tmp_path, cad_options={"chord_tol": 0.5})
    out = tmp_path / "cluster.jsonl"
    run_batch(files, out=str(out), client=client, cad_options={"chord_tol": 0.5})
    assert normalized(out) == normalized(ref)
    default = local_reference(files, tmp_path, name="default.jsonl")
    assert normalized(default) != normalized(ref)  # the option changes the records: the check can fail


def test_a_worker_killed_mid_run_loses_and_duplicates_nothing(pair, tmp_path):
    _, client, _ = pair
    client.wait_for_workers(2, timeout=90)
    cat = slow_catalogue(tmp_path / "cat", 12)
    ref = local_reference([cat], tmp_path, exits="fence")
    killed = []

    def kill_a_busy_worker(result, done, total):
        if result is None or killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = worker_pids(client)[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    out = tmp_path / "dask.jsonl"
    run = run_batch([cat], out=str(out), exits="fence", client=client, on_result=kill_a_busy_worker)
    assert killed, "no worker was busy to be killed"
    assert run.designed == 12 and run.exit_code == 0  # the scheduler re-ran the killed worker's part
    assert normalized(out) == normalized(ref)


def test_a_part_that_keeps_killing_workers_is_an_error_record(local_client):
    items = [make_part(RECTANGLE, name="rect"), killer(), str(MODELS / "square.json")]
    results = sorted(design_many(items, client=local_client), key=lambda r: r.index)
    assert [r.index for r in results] == [0, 1, 2]
    assert [r.status for r in results] == ["ok", "error", "ok"]
    assert results[1].error == "killer: the worker process died while designing this part (2 Dask workers in turn)"
    assert [r.n_fences for r in results] == [2, None, 1]


def test_resume_across_the_local_pool_and_the_cluster(pair, tmp_path):
    _, client, _ = pair
    cat = catalogue(tmp_path / "cat")
    ref = local_reference([cat], tmp_path, exits="all")
    half = [cat / "good"]
    out = tmp_path / "out.jsonl"
    run_batch(half, out=str(out), exits="all", workers=2)  # the local pool does the good half
    run = run_batch([cat], out=str(out), exits="all", resume=True, client=client)  # the cluster the rest
    assert (run.skipped, run.designed) == (12, 9)
    assert normalized(out) == normalized(ref)

    out2 = tmp_path / "out2.jsonl"
    run_batch(half, out=str(out2), exits="all", client=client)  # and the other way round
    run = run_batch([cat], out=str(out2), exits="all", resume=True, workers=2)
    assert (run.skipped, run.designed) == (12, 9)
    assert normalized(out2) == normalized(ref)


def test_workers_of_another_version_are_refused(pair, monkeypatch):
    _, client, _ = pair
    monkeypatch.setattr(dask_pool, "__version__", "0.0.0")
    with pytest.raises(ClusterError, match=r"runs feeder-opt \S+, this client 0.0.0"):
        design_many([str(MODELS / "square.json")], client=client)


@pytest.mark.slow
def test_a_lost_scheduler_stops_the_batch_and_resume_finishes_it(tmp_path):
    cat = slow_catalogue(tmp_path / "cat", 16)
    ref = local_reference([cat], tmp_path, exits="fence")
    procs = []
    try:
        address = _start_pair(tmp_path, procs)
        out = tmp_path / "out.jsonl"
        batch = subprocess.Popen([str(DASK.with_name("feeder-opt")), "batch", str(cat), "--exit", "fence",
                                  "--out", str(out), "--scheduler", address, "--checkpoint-seconds", "0"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        t0 = time.monotonic()
        while not (out.exists() and out.read_text().count("\n") >= 2):
            assert batch.poll() is None and time.monotonic() - t0 < 120, batch.stderr.read() if batch.poll() else ""
            time.sleep(0.05)
        os.killpg(procs[0].pid, signal.SIGKILL)  # the scheduler
        _, err = batch.communicate(timeout=120)
    finally:
        _stop(procs)
    assert batch.returncode == 1 and err.splitlines()[-1].startswith("error: tcp://"), err
    assert err.strip().splitlines() == [f"error: {address}: lost the Dask scheduler; the records so far are kept, "
                                        f"continue with --resume"]
    kept = normalized(out)
    assert 2 <= len(kept) < 16 and all(r["status"] == "ok" for r in kept)
    run = run_batch([cat], out=str(out), exits="fence", resume=True, workers=2)
    assert run.skipped == len(kept)
    assert normalized(out) == normalized(ref)


@pytest.mark.slow
def test_ctrl_c_on_a_local_cluster_writes_the_records_and_stops_the_workers(tmp_path):
    import psutil

    cat = slow_catalogue(tmp_path / "cat", 12)
    ref = local_reference([cat], tmp_path, exits="fence")
    out = tmp_path / "out.jsonl"
    batch = subprocess.Popen([str(DASK.with_name("feeder-opt")), "batch", str(cat), "--exit", "fence", "--out",
                              str(out), "--scheduler", "local", "--workers", "2", "--checkpoint-seconds", "0"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        t0 = time.monotonic()
        while not (out.exists() and out.read_text().count("\n") >= 2):
            assert batch.poll() is None and time.monotonic() - t0 < 120, "the batch ended before Ctrl-C"
            time.sleep(0.05)
        children = psutil.Process(batch.pid).children(recursive=True)
        assert children, "no worker processes"
        os.kill(batch.pid, signal.SIGINT)  # the client only: it must stop its cluster itself
        _, err = batch.communicate(timeout=60)
    finally:
        if batch.poll() is None:
            os.killpg(batch.pid, signal.SIGKILL)
    assert batch.returncode == 130 and "interrupted; the records so far are in" in err, err
    _, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, f"left running: {alive}"
    kept = normalized(out)
    assert 2 <= len(kept) <= 12 and all(r["status"] == "ok" for r in kept)
    run_batch([cat], out=str(out), exits="fence", resume=True, workers=2)
    assert normalized(out) == normalized(ref)


def test_the_search_time_limit_holds_per_part_on_the_workers(pair, tmp_path):
    _, client, _ = pair
    model = FeederModel(exit="fence", time_limit=1e-6)
    paths = [str(MODELS / "l-bracket.json"), str(MODELS / "square.json")]
    ref = local_reference(paths, tmp_path, model=model)
    out = tmp_path / "dask.jsonl"
    run_batch(paths, model, out=str(out), client=client)
    lb, sq = normalized(out)
    assert lb["status"] == "error" and "time limit" in lb["error"] and sq["status"] == "ok"
    assert [lb, sq] == normalized(ref)


def test_a_slow_many_gon_is_cut_off_at_the_time_limit_on_the_workers(pair, tmp_path):
    _, client, _ = pair
    model = FeederModel(friction=0.0, exit="fence", angle_step=0.1, time_limit=1.0)
    path = tmp_path / "g400.json"
    path.write_text(json.dumps({"name": "g400", "vertices": many_gon().vertices.tolist()}))
    ref = local_reference([path], tmp_path, model=model)
    out = tmp_path / "dask.jsonl"
    run_batch([path], model, out=str(out), client=client)
    record = json.loads(out.read_text())
    assert record["status"] == "error" and record["seconds"] <= 1.0 * 1.1 + 0.5, record
    assert record["error"].startswith(f"{path}: search stopped at the time limit (1 s) while ")
    where = lambda r: {**r, "error": r["error"].split(" while ")[0]}  # noqa: E731 -- how far it got is timing
    assert [where(r) for r in normalized(out)] == [where(r) for r in normalized(ref)]


def test_the_hard_time_limit_stops_a_part_stuck_outside_the_search_on_a_worker(pair):
    """The pool's second alarm (2 x limit + grace) in a Dask worker's thread; the grace made 0 s on the workers."""
    _, client, _ = pair
    rect = make_part(RECTANGLE, name="spin")
    spin = SpinningPart(**{f.name: getattr(rect, f.name) for f in dataclasses.fields(Part)})
    model = FeederModel(time_limit=0.5)
    old = client.run(set_hard_limit_grace, 0.0)
    try:
        t0 = time.perf_counter()
        results = sorted(design_many([spin, str(MODELS / "square.json")], model, client=client),
                         key=lambda r: r.index)
        wall = time.perf_counter() - t0
    finally:
        for worker, grace in old.items():
            client.run(set_hard_limit_grace, grace, workers=[worker])
    assert results[0].status == "error" and results[0].error == "spin: stopped at the hard time limit (1 s)"
    assert 1.0 <= results[0].seconds <= 1.0 * 1.1 + 0.5 and wall < 30
    assert results[1].status == "ok" and results[1].n_fences == 1  # the worker goes on with the next part
