"""What an outline tolerance costs: ``shortest_feeder`` on the bundled parts, as drawn and as made.

For every bundled part (those an outline tolerance of 0.1 % of their size
leaves valid) and every exit model, mu = 0.3, ``|gamma|`` 20..70: the median
wall time of the search (with its dense verification) as drawn and with
``--outline-tol`` at 0.1 % of the part's size, their ratio, and the fence
counts. Medians over ``--repeats`` runs, all in one process.

    .venv/bin/python bench/bench_tolerance.py [--repeats 5] [--rel 1e-3]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from feeder_opt.errors import InvalidPartError
from feeder_opt.io.parts import read_part
from feeder_opt.search import FeederModel, shortest_feeder

MODELS = Path(__file__).resolve().parent.parent / "models"


def _median_time(part, model, repeats: int):
    times, d = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        d = shortest_feeder(part, model)
        times.append(time.perf_counter() - t)
    return statistics.median(times), d


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--rel", type=float, default=1e-3, help="outline tolerance as a fraction of the part's size")
    args = ap.parse_args()
    print("| part | exit | as drawn | as made | ratio | fences drawn / made |")
    print("|---|---|---:|---:|---:|---|")
    ratios = []
    for path in sorted(MODELS.glob("*.json")):
        part = read_part(path)
        D = args.rel * float(np.ptp(part.hull, axis=0).max())
        for exit in ("band", "belt", "fence"):
            model = FeederModel(friction=0.3, exit=exit)
            try:
                t_made, made = _median_time(part, model.replace(outline_tol=D), args.repeats)
            except InvalidPartError as e:
                print(f"| {part.name} | {exit} | | | | rejected: {str(e).split(': ', 1)[1][:60]} |")
                break
            t_drawn, drawn = _median_time(part, model, args.repeats)
            ratios.append(t_made / t_drawn)
            print(f"| {part.name} | {exit} | {t_drawn * 1e3:.1f} ms | {t_made * 1e3:.1f} ms | "
                  f"{t_made / t_drawn:.1f}x | {drawn.n_fences or 'none'} / {made.n_fences or 'none'} |")
    print(f"\nmedian ratio as made / as drawn: {statistics.median(ratios):.1f}x over {len(ratios)} runs")


if __name__ == "__main__":
    main()
