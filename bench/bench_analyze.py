"""Benchmarks: ``analyze`` on a 1000-vertex part, and the push function on a million orientations.

Run by hand (never as a timed test)::

    .venv/bin/python bench/bench_analyze.py [--repeat N] [--seed S]

Targets: reading, validating and analysing a 1000-vertex random star-shaped
part in under 0.2 s; ``PushFunction.index`` at 1e6 orientations per second
or more. Prints the median of repeated runs; exits 1 if a target is missed
and ``--check`` is given.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from feeder_opt import push_function, read_part
from feeder_opt.analysis import analyze_part
from feeder_opt.io.jsonout import analysis_json


def star_part(rng: np.random.Generator, n: int) -> dict:
    """A random star-shaped polygon with ``n`` vertices (simple by construction)."""
    gaps = rng.uniform(0.2, 1.0, n)
    t = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    r = 20.0 * rng.uniform(0.3, 1.0, n)
    return {"name": f"star-{n}", "units": "mm", "vertices": np.c_[r * np.cos(t), r * np.sin(t)].round(6).tolist()}


def median_time(fn, repeat: int) -> float:
    fn()  # warm up (imports, caches)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--vertices", type=int, default=1000)
    ap.add_argument("--orientations", type=int, default=1_000_000)
    ap.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    rows = []
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "star.json"
        path.write_text(json.dumps(star_part(rng, args.vertices)))
        part = read_part(path)
        for mu in (0.0, 0.3):
            t = median_time(lambda mu=mu: analysis_json(analyze_part(read_part(path), mu)), args.repeat)
            tumbles = " (tumbles)" if push_function(part, 1, mu).tumbles else ""
            rows.append((f"read + analyze_part + JSON, {args.vertices} vertices "
                         f"(hull {len(part.hull)}), mu={mu:g}{tumbles}", t, "s", t < 0.2, "< 0.2 s"))
        pentagon = read_part(Path(__file__).resolve().parent.parent / "models" / "pentagon.json")
        for label, p in (("pentagon", pentagon), (f"star-{args.vertices}", part)):
            pf = push_function(p, 1, 0.0)
            nu = rng.uniform(-720.0, 720.0, args.orientations)
            t = median_time(lambda pf=pf, nu=nu: pf.index(nu), args.repeat)
            rate = args.orientations / t
            rows.append((f"PushFunction.index, {label} (K={pf.n_stable}), {args.orientations:.0e} orientations",
                         rate, "/s", rate >= 1e6, ">= 1e6 /s"))
    width = max(len(r[0]) for r in rows)
    print(f"{'benchmark':<{width}}  {'median':>14}  {'target':>10}  ok")
    for name, value, unit, ok, target in rows:
        shown = f"{value * 1e3:.2f} ms" if unit == "s" else f"{value:.3g} {unit}"
        print(f"{name:<{width}}  {shown:>14}  {target:>10}  {'yes' if ok else 'NO'}")
    return 1 if args.check and not all(r[3] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
