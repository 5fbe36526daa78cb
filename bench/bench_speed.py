"""Speed goals of the search kernel, robust tuning and start-up, as ratios measured in one run.

    .venv/bin/python bench/bench_speed.py                      # search, robust, start-up
    .venv/bin/python bench/bench_speed.py --baseline /tmp/old  # also the same cases on an older checkout
    .venv/bin/python bench/bench_speed.py --batch 1000 --baseline /tmp/old   # + batch --exit all, 2 workers

Every comparison is interleaved (A, B, A, B, ...) in one run and reported as medians and
their ratio, because the 2-core machine is shared and absolute times move 2-5x with its load.

* search: the near-regular 12-gon (mu 0, ``--exit fence``, 20..70 step 1, 12 fences), compiled
  kernel against the numpy loop of :class:`feeder_opt.search.bfs.Search` (same states), and the
  whole process ``feeder-opt design`` (goal: search under 0.15 s, process under 0.7 s);
* robust: per bundled part and exit model, ``most_robust_feeder`` against ``shortest_feeder``
  in one process with cvxpy already imported, and the cvxpy import in a fresh process
  (goal: robust <= 3 x design + import, tuning under 1 s);
* start-up: ``import feeder_opt``, ``feeder-opt --help`` and a plain design, fresh processes;
* ``--baseline DIR``: the same whole-process cases with ``PYTHONPATH=DIR`` (an older checkout,
  e.g. ``git archive 7bf766c | tar -x -C /tmp/old``), for the speed-up ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from feeder_opt import make_part, read_part  # noqa: E402
from feeder_opt.search import FeederModel, shortest_feeder  # noqa: E402
from feeder_opt.search.bfs import Search  # noqa: E402
from feeder_opt.search.tables import Transitions  # noqa: E402

CLI = "import sys; from feeder_opt.cli import main; sys.argv[0] = 'feeder-opt'; main()"


def near_regular_12gon():
    rng = np.random.default_rng(1)
    t = 2 * np.pi * np.arange(12) / 12 + rng.uniform(-0.01, 0.01, 12)
    r = 1 + rng.uniform(-0.01, 0.01, 12)
    return np.round(np.c_[r * np.cos(t), r * np.sin(t)], 12)


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def process(args, pythonpath=None) -> float:
    """Wall time of a fresh ``python -c`` (exit code 0-4 accepted: infeasible is a result)."""
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = str(pythonpath)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", *args], capture_output=True, text=True, env=env,
                       cwd=tempfile.gettempdir())  # not ROOT: its feeder_opt would shadow the baseline
    wall = time.perf_counter() - t0
    if r.returncode > 4:
        sys.exit(f"failed: {args}\n{r.stderr}")
    return wall


def interleave(cases: dict, repeats: int) -> dict:
    """Median seconds of each callable, run in turn ``repeats`` times."""
    times = {k: [] for k in cases}
    for _ in range(repeats):
        for k, fn in cases.items():
            times[k].append(fn())
    return {k: statistics.median(v) for k, v in times.items()}


def bench_search(part_file: Path, repeats: int, baseline) -> None:
    part = make_part(json.loads(part_file.read_text())["vertices"], name="g12")
    model = FeederModel(friction=0.0, exit="fence")

    def run(kernel):
        S = Search(Transitions(part, model), kernel=kernel)
        return lambda: timed(S.run)

    S = Search(Transitions(part, model))
    S.run()
    cli = [CLI, "design", str(part_file), "--friction", "0", "--exit", "fence"]
    cases = {"compiled kernel": lambda: run(None)(), "numpy loop": lambda: run("numpy")(),
             "whole process": lambda: process(cli)}
    if baseline:
        cases["whole process, baseline"] = lambda: process(cli, baseline)
    med = interleave(cases, repeats)
    print(f"\n## Search: near-regular 12-gon, mu 0, fence, 20..70 step 1, 12 fences "
          f"({len(S.gi)} states, {S.expanded} expanded)\n")
    print("| case | median | ratio |\n|---|---:|---:|")
    for k, v in med.items():
        print(f"| {k} | {v * 1e3:.1f} ms | {v / med['compiled kernel']:.1f}x |")
    if baseline:
        print(f"\nwhole process: {med['whole process, baseline'] / med['whole process']:.1f}x faster than the baseline")


def bench_robust(repeats: int) -> None:
    from feeder_opt.robust import most_robust_feeder

    imp = statistics.median(process(["import cvxpy"]) - process(["pass"]) for _ in range(3))
    print(f"\n## Robust tuning (cvxpy import in a fresh process: {imp:.2f} s; goal robust <= 3 x design + import)\n")
    print("| part | exit | design | --robust | cells | robust / (3 design + import) |\n|---|---|---:|---:|---:|---:|")
    worst = 0.0
    for path in sorted((ROOT / "models").glob("*.json")):
        part = read_part(path)
        for exit in ("band", "belt", "fence"):
            model = FeederModel(exit=exit)
            n = [0]

            def robust():
                return timed(lambda: n.__setitem__(0, most_robust_feeder(part, model, cap=50)[1]))

            med = interleave({"design": lambda: timed(lambda: shortest_feeder(part, model)), "robust": robust},
                             repeats)
            ratio = med["robust"] / (3 * med["design"] + imp)
            worst = max(worst, med["robust"])
            print(f"| {path.stem} | {exit} | {med['design'] * 1e3:.1f} ms | {med['robust'] * 1e3:.0f} ms | "
                  f"{n[0]} | {ratio:.2f} |")
    print(f"\nslowest tuning: {worst:.2f} s")


def bench_startup(repeats: int, baseline) -> None:
    design = [CLI, "design", str(ROOT / "models/rectangle-2x1.json")]
    runs = {"import feeder_opt": ["import feeder_opt"], "feeder-opt --help": [CLI, "--help"],
            "design rectangle-2x1 (band)": design}
    cases = {"python -c pass": lambda: process(["pass"])}
    for k, args in runs.items():
        cases[k] = lambda args=args: process(args)
        if baseline:
            cases[k + ", baseline"] = lambda args=args: process(args, baseline)
    med = interleave(cases, repeats)
    print("\n## Start-up (fresh processes)\n\n| case | median |\n|---|---:|")
    for k, v in med.items():
        print(f"| {k} | {v * 1e3:.0f} ms |")


def bench_batch(n_parts: int, baseline) -> None:
    sys.path.insert(0, str(ROOT / "bench"))
    from bench_batch import make_catalogue

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "catalogue"
        make_catalogue(folder, n_parts, 20240601)

        def batch(pp):
            out = Path(tmp) / "out.jsonl"
            return process([CLI, "batch", str(folder), "--exit", "all", "--workers", "2", "--out", str(out)], pp)

        cases = {"batch --exit all, 2 workers": lambda: batch(None)}
        if baseline:
            cases["batch --exit all, 2 workers, baseline"] = lambda: batch(baseline)
        med = interleave(cases, 1)
    print(f"\n## Batch: {n_parts} random parts, --exit all, 2 workers\n\n| case | wall |\n|---|---:|")
    for k, v in med.items():
        print(f"| {k} | {v:.1f} s |")
    if baseline:
        print(f"\nbatch: {med['batch --exit all, 2 workers, baseline'] / med['batch --exit all, 2 workers']:.1f}x "
              f"faster than the baseline")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline", type=Path, default=None, help="an older checkout, run with PYTHONPATH")
    ap.add_argument("--batch", type=int, default=0, metavar="N", help="also batch --exit all over N parts")
    ap.add_argument("--skip", nargs="*", default=[], choices=["search", "robust", "startup"])
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        g12 = Path(tmp) / "g12.json"
        g12.write_text(json.dumps({"name": "g12", "vertices": near_regular_12gon().tolist()}))
        if "search" not in args.skip:
            bench_search(g12, args.repeats, args.baseline)
        if "startup" not in args.skip:
            bench_startup(args.repeats, args.baseline)
        if "robust" not in args.skip:
            bench_robust(max(1, args.repeats // 2))
        if args.batch:
            bench_batch(args.batch, args.baseline)


if __name__ == "__main__":
    main()
