"""Benchmark ``feeder-opt simulate``: trials per second of a 4-fence feeder, 1 and 2 workers.

    .venv/bin/python bench/bench_simulate.py                  # 60 trials, 1 and 2 workers, 3 runs each
    .venv/bin/python bench/bench_simulate.py --trials 200 --repeats 1

The feeder is the shortest ``belt`` design of ``models/quadrilateral.json``
(4 fences +70, -70, +21, -70 with curved tails), mu = 0.3, default physics
(1 ms steps, belt 100 mm/s, mixed support feet). Each run calls
:func:`feeder_opt.simulate.simulate_design` (worker start-up included) and
reports wall time, trials per second and the CPU seconds per trial of the
parent (1 worker). Medians over ``--repeats``; the ratio 1 : 2 workers is
measured within one run of this script. Target (issue "simulate"): 200 trials
of a 4-fence feeder in under 60 s on 2 cores.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from feeder_opt import FeederModel, read_part, shortest_feeder
from feeder_opt.simulate import simulate_design

MODELS = Path(__file__).resolve().parent.parent / "models"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    design = shortest_feeder(read_part(MODELS / "quadrilateral.json"), FeederModel(exit="belt"))
    assert design.n_fences == 4, design.angles
    print(f"quadrilateral, belt, fences {design.angles}, {args.trials} trials, {args.repeats} runs")
    rates = {}
    for w in args.workers:
        walls, cpus = [], []
        for r in range(args.repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            res = simulate_design(design, trials=args.trials, seed=r, workers=w)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        wall = statistics.median(walls)
        rates[w] = args.trials / wall
        line = (f"workers {w}: median {wall:6.1f} s, {rates[w]:5.2f} trials/s, "
                f"200 trials ~ {200 / rates[w]:5.1f} s; last run {res.counts}")
        if w == 1:
            line += f"; CPU {statistics.median(cpus) / args.trials * 1000:.0f} ms/trial"
        print(line)
    if 1 in rates and 2 in rates:
        print(f"speed-up 2 workers / 1: {rates[2] / rates[1]:.2f}x")
    best = max(rates.values())
    print("Target (200 trials < 60 s):", "met" if 200 / best < 60 else f"missed ({200 / best:.0f} s)")


if __name__ == "__main__":
    main()
