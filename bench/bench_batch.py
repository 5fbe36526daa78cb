"""Benchmark ``feeder-opt batch`` on a generated catalogue of random parts.

    .venv/bin/python bench/bench_batch.py                 # 1 000 parts, 1 and 2 workers
    .venv/bin/python bench/bench_batch.py --parts 200 --workers 1 2 4 --keep /tmp/catalogue

The catalogue is fixed by ``--seed``: parts of 3 to 40 vertices, half convex
(points on a random ellipse) and half star-shaped non-convex outlines, each
checked with :func:`feeder_opt.make_part` and written as ``part-NNNN.json``.
Each run is the real console script with default design options (``--exit
band``, 60 s time limit per part), timed end to end (start-up included).
Target (issue "batch"): 1 000 parts within 60 s on a 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

from feeder_opt import InvalidPartError, make_part

SCRIPT = Path(sys.executable).with_name("feeder-opt")


def random_outline(rng: np.random.Generator, n: int, convex: bool) -> list:
    """``n`` vertices counter-clockwise: on an ellipse (convex) or at random radii (star-shaped)."""
    gaps = rng.uniform(0.3, 1.0, n)
    t = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    if convex:
        a, b = rng.uniform(0.5, 1.5, 2)
        pts = np.c_[a * np.cos(t), b * np.sin(t)]
    else:
        r = rng.uniform(0.35, 1.0, n)
        pts = np.c_[r * np.cos(t), r * np.sin(t)]
    return np.round(50 * pts, 4).tolist()


def make_catalogue(folder: Path, n_parts: int, seed: int) -> Counter:
    """Write ``n_parts`` valid random parts into ``folder``; returns counts by kind."""
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    kinds = Counter()
    i = 0
    while i < n_parts:
        n = int(rng.integers(3, 41))
        convex = n == 3 or bool(rng.random() < 0.5)
        vertices = random_outline(rng, n, convex)
        name = f"part-{i:04d}"
        try:
            make_part(vertices, name=name)
        except InvalidPartError:
            continue  # rounding made it degenerate: draw again
        (folder / f"{name}.json").write_text(json.dumps({"name": name, "units": "mm", "vertices": vertices}))
        kinds["convex" if convex else "non-convex"] += 1
        i += 1
    return kinds


def run(folder: Path, workers: int, out: Path, extra=()) -> tuple[float, Counter]:
    out.unlink(missing_ok=True)
    t0 = time.perf_counter()
    proc = subprocess.run([str(SCRIPT), "batch", str(folder), "--out", str(out), "--workers", str(workers),
                           *extra], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        sys.exit(f"feeder-opt batch failed ({proc.returncode}):\n{proc.stderr}")
    status = Counter(json.loads(line)["status"] for line in out.read_text().splitlines())
    return wall, status


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--parts", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--keep", type=Path, default=None, help="write the catalogue here and keep it")
    ap.add_argument("--exit", default=None, help="pass --exit to feeder-opt batch (default: its default, band)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp) / "catalogue"
        kinds = make_catalogue(folder, args.parts, args.seed)
        print(f"catalogue: {args.parts} parts ({kinds['convex']} convex, {kinds['non-convex']} non-convex), "
              f"seed {args.seed}, {os.cpu_count()} cores")
        for w in args.workers:
            wall, status = run(folder, w, Path(tmp) / f"out-{w}.jsonl", ["--exit", args.exit] if args.exit else [])
            print(f"workers {w}: {wall:6.2f} s wall, {args.parts / wall:6.1f} parts/s  "
                  f"({', '.join(f'{status[s]} {s}' for s in ('ok', 'infeasible', 'error'))})")


if __name__ == "__main__":
    main()
