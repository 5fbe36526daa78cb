"""Benchmark batch on Dask: parts/s of the local pool vs a 2-worker LocalCluster, and client memory.

    .venv/bin/python bench/bench_dask.py                          # 500 parts x 3 runs, 100 000-part memory run
    .venv/bin/python bench/bench_dask.py --parts 200 --memory-parts 10000

Throughput: the random catalogue of ``bench_batch.py`` (fixed seed), designed
through :func:`feeder_opt.batch.run_batch` in this process, alternately with the
local pool (2 processes) and on a ``LocalCluster`` of 2 single-threaded worker
processes (started once, its start-up reported apart); medians of ``--repeat``
runs, their ratio, and the overhead per part.

Memory: a synthetic catalogue of ``--memory-parts`` part files (regular 3- to
8-gons of random size, cheap to design, so the run measures the batch, not the
search) designed by a ``dask scheduler`` and 2 ``dask worker`` processes started
as subprocesses on 127.0.0.1, so this process holds only the client. The
resident set size (RSS) of this process and its Python heap (``tracemalloc``,
traced since just before the run) are sampled as results arrive, for
:func:`feeder_opt.batch.design_many` (results streamed and dropped) and then for
``run_batch --out`` (which keeps every record's line to rewrite the sorted file).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
import psutil

from bench_batch import make_catalogue
from feeder_opt.batch import dask_pool, design_many, run_batch

DASK = Path(sys.executable).with_name("dask")


def mib(n: float) -> str:
    return f"{n / 2**20:7.1f} MiB"


def throughput(folder: Path, n: int, repeat: int, tmp: Path) -> None:
    t0 = time.perf_counter()
    with dask_pool.dask_client("local", workers=2, quiet=True) as client:
        print(f"LocalCluster of 2 workers started in {time.perf_counter() - t0:.1f} s")
        times = {"local pool": [], "LocalCluster": []}
        for _ in range(repeat):
            for name, kw in (("local pool", {"workers": 2}), ("LocalCluster", {"client": client})):
                t0 = time.perf_counter()
                run_batch([folder], out=str(tmp / "out.jsonl"), **kw)
                times[name].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    for name, m in med.items():
        spread = ", ".join(f"{t:.2f}" for t in times[name])
        print(f"{name:13s}: median {m:6.2f} s, {n / m:6.1f} parts/s  (runs: {spread} s)")
    print(f"LocalCluster / local pool time: {med['LocalCluster'] / med['local pool']:.2f}x; "
          f"overhead {1000 * (med['LocalCluster'] - med['local pool']) / n:.2f} ms per part")


def synthetic_catalogue(folder: Path, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for i in range(n):
        k = int(rng.integers(3, 9))
        r = float(rng.uniform(5, 50))
        t = rng.uniform(0, 2 * math.pi) + 2 * math.pi * np.arange(k) / k
        vertices = np.round(np.c_[r * np.cos(t), r * np.sin(t)], 3).tolist()
        sub = folder / f"{i // 1000:03d}"
        sub.mkdir(exist_ok=True)
        (sub / f"s{i:06d}.json").write_text(json.dumps({"name": f"s{i:06d}", "vertices": vertices}))


def start_cluster(tmp: Path) -> tuple[str, list]:
    sched_file, log = tmp / "scheduler.json", open(tmp / "dask.log", "ab")
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(sched_file)], stdout=log, stderr=log, start_new_session=True)]
    while not sched_file.exists():
        time.sleep(0.1)
    address = json.loads(sched_file.read_text())["address"]
    procs.append(subprocess.Popen([str(DASK), "worker", address, "--nworkers", "2", "--nthreads", "1", "--host",
                                   "127.0.0.1", "--no-dashboard"], stdout=log, stderr=log, start_new_session=True))
    log.close()
    return address, procs


def memory(n: int, n_batch: int, seed: int, tmp: Path) -> None:
    folder = tmp / "synthetic"
    folder.mkdir()
    t0 = time.perf_counter()
    synthetic_catalogue(folder, n, seed)
    print(f"synthetic catalogue: {n} part files written in {time.perf_counter() - t0:.1f} s")
    every = max(1, n // 10)
    address, procs = start_cluster(tmp)
    try:
        with dask_pool.dask_client(address, quiet=True) as client:
            client.wait_for_workers(2, timeout=120)

            def streamed(tick):
                for done, _ in enumerate(design_many([folder], client=client), 1):
                    tick(done)

            folders = sorted(folder.iterdir())[:math.ceil(n_batch / 1000)]  # 1 000 parts a folder
            n_batch = sum(len(os.listdir(f)) for f in folders)

            def batch(tick):
                run_batch(folders, out=str(tmp / "synthetic.jsonl"), client=client, checkpoint_seconds=30.0,
                          on_result=lambda result, done, total: tick(done))

            measured("design_many (streamed)", n, every, streamed)
            measured("run_batch --out", n_batch, max(1, n_batch // 10), batch)
    finally:
        for p in procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            p.wait(30)


def measured(name: str, n: int, every: int, run) -> None:
    """``run(tick)`` calls ``tick(done)`` after each result: sample RSS and heap every ``every`` results."""
    me, samples = psutil.Process(), []

    def tick(done):
        if done % every == 0 and (not samples or samples[-1][0] != done):
            samples.append((done, me.memory_info().rss, tracemalloc.get_traced_memory()[0]))
            print(f"    {name}, {done} parts: RSS {mib(samples[-1][1])}, heap {mib(samples[-1][2])}", flush=True)

    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        tick(0)
        run(tick)
    finally:
        tracemalloc.stop()
    report(name, samples, n, time.perf_counter() - t0)


def report(name: str, samples: list, n: int, seconds: float) -> None:
    print(f"{name}: {n} parts in {seconds:.0f} s ({n / seconds:.0f} parts/s)")
    tenth = next(i for i, (d, _, _) in enumerate(samples) if d >= n // 10)
    for col, what in ((1, "client RSS"), (2, "Python heap (tracemalloc)")):
        v = [s[col] for s in samples]
        print(f"  {what}: start {mib(v[0])}, after {samples[tenth][0]} parts {mib(v[tenth])}, "
              f"max {mib(max(v))}, end {mib(v[-1])}; after the first tenth "
              f"{(v[-1] - v[tenth]) / max(1, n - samples[tenth][0]):+.0f} B per part")
        print("    " + "  ".join(f"{s[0]}: {s[col] / 2**20:.1f}" for s in samples) + "  (parts: MiB)")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--parts", type=int, default=500, help="throughput catalogue size (0: skip)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--memory-parts", type=int, default=100_000, help="memory catalogue size (0: skip)")
    ap.add_argument("--batch-parts", type=int, default=None,
                    help="parts of the catalogue's first folders for the run_batch pass (default: all)")
    ap.add_argument("--seed", type=int, default=20240601)
    args = ap.parse_args(argv)
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if args.parts:
            make_catalogue(tmp / "catalogue", args.parts, args.seed)
            throughput(tmp / "catalogue", args.parts, args.repeat, tmp)
        if args.memory_parts:
            memory(args.memory_parts, args.batch_parts or args.memory_parts, args.seed, tmp)


if __name__ == "__main__":
    main()
