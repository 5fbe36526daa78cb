"""Benchmark configuration maps: build a 720-bin sampled map, compose two, compare product kernels.

Run by hand (never as a timed test)::

    python bench/bench_configmap.py [--runs 25] [--bins 720]

Every time is the median of ``--runs`` calls, measured with ``time.perf_counter``.
The product implementations compared (all exact, checked equal before timing):

- ``rowclass``: :func:`feeder_opt.configmap.compose` (distinct rows only, bit-packed OR, no BLAS);
- ``f32``: ``(A.astype(float32) @ B.astype(float32)) > 0`` (BLAS);
- ``packed``: bit-pack ``B``'s rows, OR the selected rows for each row of ``A`` (a Python loop over rows).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from feeder_opt.configmap import compose, configuration_map, rasterize, sampled_map, symbolic_product
from feeder_opt.io import read_part

MODELS = Path(__file__).resolve().parents[1] / "models"
PARTS = ("triangle", "l-bracket", "hex-nut", "keyed-shaft", "gear")
FENCES = (40.0, -55.0)


def median_ms(fun, runs: int) -> float:
    """Median wall time of ``fun()`` in milliseconds (one warm-up call first)."""
    fun()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def product_f32(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a.astype(np.float32) @ b.astype(np.float32)) > 0


def product_packed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    words = np.packbits(b, axis=1)
    out = np.zeros((a.shape[0], words.shape[1]), dtype=np.uint8)
    for i in range(a.shape[0]):
        picked = words[a[i]]
        if len(picked):
            out[i] = np.bitwise_or.reduce(picked, axis=0)
    return np.unpackbits(out, axis=1, count=b.shape[1]).astype(bool)


IMPLEMENTATIONS = {"rowclass": lambda a, b: compose(a, b), "f32": product_f32, "packed": product_packed}


def bench_part(name: str, runs: int, n: int, mu: float, exit: str) -> dict:
    part = read_part(MODELS / f"{name}.json")
    m1, m2 = (sampled_map(part, g, mu, exit, n) for g in FENCES)
    reference = compose(m1, m2)
    for label, impl in IMPLEMENTATIONS.items():
        assert np.array_equal(impl(m1, m2), reference), f"{name}: {label} disagrees"
    row = {"part": name, "K": configuration_map(part, FENCES[0], mu, exit).n_bands,
           "sampled": median_ms(lambda: sampled_map(part, FENCES[0], mu, exit, n), runs),
           "symbolic": median_ms(lambda: rasterize(symbolic_product(
               [configuration_map(part, g, mu, exit) for g in FENCES]), n), runs)}
    for label, impl in IMPLEMENTATIONS.items():
        row[label] = median_ms(lambda impl=impl: impl(m1, m2), runs)
    return row


def bench_dense(runs: int, n: int) -> dict:
    """Worst case for the row-class product: random matrices, every row distinct."""
    rng = np.random.default_rng(0)
    a, b = rng.random((n, n)) < 0.05, rng.random((n, n)) < 0.05
    row = {"part": "random 5%", "K": n, "sampled": float("nan"), "symbolic": float("nan")}
    for label, impl in IMPLEMENTATIONS.items():
        assert np.array_equal(impl(a, b), compose(a, b))
        row[label] = median_ms(lambda impl=impl: impl(a, b), runs)
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=25)
    ap.add_argument("--bins", type=int, default=720)
    ap.add_argument("--mu", type=float, default=0.0)
    ap.add_argument("--exit", default="band")
    args = ap.parse_args(argv)
    if args.runs < 20:
        ap.error("--runs must be at least 20")
    rows = [bench_part(p, args.runs, args.bins, args.mu, args.exit) for p in PARTS]
    rows.append(bench_dense(args.runs, args.bins))
    print(f"{args.bins} bins, fences {FENCES[0]:+g} then {FENCES[1]:+g}, mu = {args.mu:g}, exit = {args.exit}, "
          f"median of {args.runs} runs (ms)")
    head = f"{'part':<12} {'K':>4} {'sampled':>8} {'sym+rast':>9} {'rowclass':>9} {'f32':>8} {'packed':>8}"
    print(head + f" {'f32/rowclass':>13} {'packed/rowclass':>16}")
    for r in rows:
        print(f"{r['part']:<12} {r['K']:>4} {r['sampled']:>8.2f} {r['symbolic']:>9.2f} {r['rowclass']:>9.2f} "
              f"{r['f32']:>8.2f} {r['packed']:>8.2f} {r['f32'] / r['rowclass']:>13.1f} "
              f"{r['packed'] / r['rowclass']:>16.1f}")
    print("sampled: one sampled_map; sym+rast: two configuration_map + symbolic_product + rasterize;")
    print("rowclass/f32/packed: the 2-fence Boolean product of two sampled maps.")


if __name__ == "__main__":
    main()
