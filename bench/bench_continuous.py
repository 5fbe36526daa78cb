"""Benchmark: ``design --continuous`` (issue 12) against the 1-degree grid search, ``--exit belt``.

Run by hand (never as a timed test)::

    .venv/bin/python bench/bench_continuous.py [--repeat N] [--seed S]

For every bundled part and for random star-shaped 8-, 16- and 32-gons (mu = 0.3,
angles 20:70) it prints the median time of the continuous search (both its
searches: cells, and cells plus critical points; no grid comparison) and of the
1-degree grid search, their ratio, and both lengths. Medians and ratios are taken
within one run.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from feeder_opt import make_part, read_part
from feeder_opt.search import FeederModel, shortest_feeder
from feeder_opt.search.continuous import ContinuousResult, continuous_feeder

MODELS = Path(__file__).resolve().parent.parent / "models"


def star(rng: np.random.Generator, n: int):
    gaps = rng.uniform(0.2, 1.0, n)
    t = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    r = rng.uniform(0.3, 1.0, n)
    return make_part(np.c_[r * np.cos(t), r * np.sin(t)], name=f"star-{n}")


def median_time(fn, repeat: int):
    out = fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _length(r):
    d = r.design if isinstance(r, ContinuousResult) else r
    return d.n_fences if d.feasible else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    model = FeederModel(friction=0.3, exit="belt", angle_min=20, angle_max=70, angle_step=1.0)
    parts = [read_part(p) for p in sorted(MODELS.glob("*.json"))]
    parts += [star(rng, n) for n in (8, 16, 32) for _ in range(3)]
    print(f"{'part':22s} {'cont s':>9s} {'grid s':>9s} {'ratio':>6s} {'cont n':>6s} {'grid n':>6s}")
    ratios = []
    for part in parts:
        tc, rc = median_time(lambda: continuous_feeder(part, model, compare_grid=False), args.repeat)
        tg, rg = median_time(lambda: shortest_feeder(part, model), args.repeat)
        ratios.append(tc / tg)
        print(f"{part.label[:22]:22s} {tc:9.4f} {tg:9.4f} {tc / tg:6.2f} {_length(rc)!s:>6s} {_length(rg)!s:>6s}")
    print(f"median ratio continuous / grid: {statistics.median(ratios):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
