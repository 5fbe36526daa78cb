"""Trial outcomes, their statistics, the ``feeder-opt.simulation/1`` JSON and the table for people.

Outcomes, each trial counted exactly once:

``success``     settled past the last fence, rested there on a predicted final edge (modulo
                symmetry) and settled inside its predicted exit range
``wrong_edge``  settled, but on another edge (which: ``wrong_edges``), or never flush on the last
                fence, or outside the exit range (``out_of_exit_range``)
``jammed``      stuck on a fence (which: ``jammed_fences``)
``tumbled``     tipped over or left the belt
``unresolved``  did not settle past the last fence within the time limit

Examples
--------
>>> [round(x, 4) for x in wilson_interval(196, 200)]
[0.9497, 0.9922]
>>> wilson_interval(0, 0)
(0.0, 1.0)
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from ..geometry.angles import wrap360
from ..io.jsonout import angle_out, part_json

__all__ = ["OUTCOMES", "SimulationResult", "classify", "wilson_interval", "simulation_json", "format_result"]

OUTCOMES = ("success", "wrong_edge", "jammed", "tumbled", "unresolved")


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion ``k/n`` (95 % by default).

    Parameters
    ----------
    k : int
        Successes.
    n : int
        Trials.
    z : float, optional
        The normal quantile (1.96 for 95 %).

    Returns
    -------
    lo, hi : float
        The interval's ends, within ``[0, 1]`` (``(0, 1)`` for no trials).
    """
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def classify(record, prediction) -> str:
    """The outcome of one trial record (see the module docstring).

    Parameters
    ----------
    record : TrialRecord
        One trial's record.
    prediction : Prediction
        What the model predicts for the fences.

    Returns
    -------
    str
        One of :data:`OUTCOMES`.
    """
    if record.outcome != "settled":
        return record.outcome
    return "success" if prediction.accepts(record.edges[-1], record.final_theta) else "wrong_edge"


@dataclass(frozen=True)
class SimulationResult:
    """Trials of one fence sequence and what docs/model.md predicted for it.

    Attributes
    ----------
    part : Part
    prediction : Prediction
    records : tuple of TrialRecord
    outcomes : tuple of str
        The outcome of each record.
    seed, engine, seconds, settings
        The seed, ``"mujoco X.Y.Z"``, wall time and the physical settings used.
    design : str or None
        Path of the design JSON simulated, if any.
    scene : Scene
        The fences and belt the trials ran on (layout frame).
    """

    part: object
    prediction: object
    records: tuple
    outcomes: tuple
    seed: int
    engine: str
    seconds: float
    settings: dict = field(default_factory=dict)
    design: str | None = None
    scene: object = field(default=None, repr=False)

    @property
    def trials(self) -> int:
        """The number of trials run."""
        return len(self.records)

    @property
    def counts(self) -> dict:
        """Trials per outcome, every outcome listed (zero when none)."""
        c = Counter(self.outcomes)
        return {o: c.get(o, 0) for o in OUTCOMES}

    @property
    def success_rate(self) -> float:
        """The fraction of trials that succeeded (0 without trials)."""
        return self.counts["success"] / self.trials if self.trials else 0.0

    @property
    def ci95(self) -> tuple[float, float]:
        """The success rate's Wilson 95 % interval."""
        return wilson_interval(self.counts["success"], self.trials)


def _eta(part, edge: int) -> float:
    return angle_out(float(wrap360(part.geometry.eta[edge])))


def _edge_counts(part, edges) -> list:
    c = Counter(e for e in edges if e is not None)
    return [{"edge": int(e), "edge_normal_deg": _eta(part, e), "count": n} for e, n in sorted(c.items())]


def _fences_json(res) -> list:
    part, pred = res.part, res.prediction
    out = []
    for i, g in enumerate(pred.gammas):
        reached = [r.edges[i] for r in res.records if r.outcome == "settled" or r.fence is None or r.fence > i]
        out.append({"index": i + 1, "angle_deg": round(float(g), 9), "side": "left" if g > 0 else "right",
                    "resting_edges": _edge_counts(part, reached),
                    "never_flush": sum(1 for e in reached if e is None),
                    "predicted_edges_deg": [_eta(part, e) for e in pred.sets[i]]})
    return out


def _histogram(res) -> list:
    bins = [0] * 360
    for r in res.records:
        if r.outcome == "settled":
            bins[int(wrap360(r.final_theta)) % 360] += 1
    return bins


def simulation_json(res) -> dict:
    """The ``feeder-opt.simulation/1`` object of the README (plus added fields).

    Parameters
    ----------
    res : SimulationResult
        The result.

    Returns
    -------
    dict
        The document, ready to be written as JSON (angles in degrees).
    """
    pred, counts = res.prediction, res.counts
    settled = [r for r in res.records if r.outcome == "settled"]
    wrong = [r.edges[-1] for r, o in zip(res.records, res.outcomes, strict=True) if o == "wrong_edge"]
    return {
        "schema": "feeder-opt.simulation/1",
        "design": res.design,
        "part": part_json(res.part, res.settings.get("fence_friction", 0.0)),
        "exit": pred.exit,
        "fences": _fences_json(res),
        "trials": res.trials, "seed": res.seed, "engine": res.engine,
        "outcomes": counts,
        "success_rate": round(res.success_rate, 6),
        "success_ci95": [round(x, 6) for x in res.ci95],
        "final_edges": _edge_counts(res.part, [r.edges[-1] for r in settled]),
        "predicted_final_edges_deg": [_eta(res.part, e) for e in pred.final_edges],
        "predicted_exit_ranges_deg": [[angle_out(lo), round(hi, 9)] for lo, hi in pred.arcs],
        "wrong_edges": _edge_counts(res.part, wrong),
        "never_flush_on_last_fence": sum(1 for e in wrong if e is None),
        "out_of_exit_range": sum(1 for r, o in zip(res.records, res.outcomes, strict=True)
                                 if o == "wrong_edge" and r.edges[-1] is not None
                                 and pred.accepts(r.edges[-1], r.final_theta + 0.0) is False
                                 and pred.edge_class(r.edges[-1]) in {pred.edge_class(e) for e in pred.final_edges}),
        "jammed_fences": dict(sorted(Counter(str(r.fence + 1) for r in res.records
                                             if r.outcome == "jammed").items())),
        "final_orientation_histogram": _histogram(res),
        "settings": res.settings,
        "seconds": round(res.seconds, 3),
    }


def _pct(x: float) -> str:
    return f"{100 * x:.1f} %"


def summary_line(res) -> str:
    """``197 of 200 trials (95.7-99.5 %)``.

    Parameters
    ----------
    res : SimulationResult
        The result.

    Returns
    -------
    str
        Successes of trials with the 95 % Wilson interval.
    """
    lo, hi = res.ci95
    return f"{res.counts['success']} of {res.trials} trials ({100 * lo:.1f}-{100 * hi:.1f} %)"


def format_result(res) -> str:
    """The table for people.

    Parameters
    ----------
    res : SimulationResult
        The result.

    Returns
    -------
    str
        Lines (no trailing newline): the fences, success rate, outcome counts and, per fence,
        the edges the part rested on beside the predicted ones.
    """
    pred, counts, n = res.prediction, res.counts, max(res.trials, 1)
    fences = ", ".join(f"{g:+g}" for g in pred.gammas)
    lines = [f"{res.part.label}: {len(pred.gammas)} fences [{fences}], exit {pred.exit}, {res.engine}",
             f"success: {summary_line(res)}, seed {res.seed}, {res.seconds:.1f} s", ""]
    lines += [f"  {o:<11} {counts[o]:>6}  {_pct(counts[o] / n):>7}" for o in OUTCOMES]
    lines.append("")
    for f in _fences_json(res):
        got = ", ".join(f"{e['edge_normal_deg']:g}: {e['count']}" for e in f["resting_edges"]) or "-"
        want = ", ".join(f"{e:g}" for e in f["predicted_edges_deg"])
        lines.append(f"  fence {f['index']} ({f['angle_deg']:+g}): rested on {got}  (predicted {want})")
    return "\n".join(lines)
