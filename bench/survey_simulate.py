"""Simulate every bundled part's shortest design under each exit model (the README's "What the trials show" table).

    .venv/bin/python bench/survey_simulate.py                          # 40 trials, all parts, band belt fence
    .venv/bin/python bench/survey_simulate.py --trials 200 --parts square,hex-nut --exits belt
    .venv/bin/python bench/survey_simulate.py --json survey.json      # the rows, also as JSON

Per part and exit model: the shortest design of ``feeder-opt design
models/NAME.json --exit E`` (default angles and friction), then
:func:`feeder_opt.simulate.simulate_design` with ``--seed`` (default 1), mixed
support feet and ``--workers`` (default 2). One line per design: fences, the
outcome counts, the Wilson 95 % interval of the success rate, the wrong resting
edges, the trials outside the exit range and those never flush on the last
fence, the jamming fences and the wall time; parts without a certified design
say so. This is a survey, not a speed benchmark (see ``bench_simulate.py``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from feeder_opt import FeederModel, read_part, shortest_feeder
from feeder_opt.io.jsonout import write_json_atomic
from feeder_opt.simulate import simulate_design, simulation_json

MODELS = Path(__file__).resolve().parent.parent / "models"
EXITS = ("band", "belt", "fence")


def survey(names, exits, trials: int, seed: int, workers: int) -> list[dict]:
    """One row per part and exit model, printed as it is done."""
    rows = []
    for name in names:
        part = read_part(MODELS / f"{name}.json")
        for exit in exits:
            design = shortest_feeder(part, FeederModel(exit=exit))
            if not design.feasible:
                rows.append({"part": name, "exit": exit, "feasible": False})
                print(f"{name:18s} {exit:5s}  no certified design")
                continue
            t0 = time.perf_counter()
            doc = simulation_json(simulate_design(design, trials=trials, seed=seed, workers=workers))
            lo, hi = doc["success_ci95"]
            row = {"part": name, "exit": exit, "feasible": True, "fences": [f.angle for f in design.fences],
                   "trials": trials, "outcomes": doc["outcomes"], "success_ci95": [lo, hi],
                   "wrong_edges": doc["wrong_edges"], "out_of_exit_range": doc["out_of_exit_range"],
                   "never_flush_on_last_fence": doc["never_flush_on_last_fence"],
                   "jammed_fences": doc["jammed_fences"], "seconds": round(time.perf_counter() - t0, 1)}
            rows.append(row)
            wrong = ", ".join(f"{w['count']} on {w['edge_normal_deg']:.1f}" for w in doc["wrong_edges"]) or "-"
            print(f"{name:18s} {exit:5s}  {' '.join(f'{a:+g}' for a in row['fences'])}  "
                  f"success {doc['outcomes']['success']}/{trials} ({100 * lo:.1f}-{100 * hi:.1f} %)  "
                  f"wrong edges: {wrong}; outside the exit range {doc['out_of_exit_range']}; never flush "
                  f"{doc['never_flush_on_last_fence']}; jammed {doc['jammed_fences'] or '-'}; {row['seconds']} s",
                  flush=True)
    return rows


def main() -> None:
    """Parse the arguments, run the survey, write ``--json``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--parts", default="", help="comma-separated model names (default: every models/*.json)")
    ap.add_argument("--exits", default=",".join(EXITS))
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    names = [n for n in args.parts.split(",") if n] or sorted(p.stem for p in MODELS.glob("*.json"))
    rows = survey(names, [e for e in args.exits.split(",") if e], args.trials, args.seed, args.workers)
    if args.json is not None:
        write_json_atomic(args.json, rows)  # nothing half-written


if __name__ == "__main__":
    main()
