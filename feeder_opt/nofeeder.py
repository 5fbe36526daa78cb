""""No feeder": why, precisely, and what would work instead.

:func:`why_no_feeder` reads the finished search and says which of these holds
(the ``"code"`` of the machine-readable ``why``):

``tumbles``
    Neither side has a stable edge.
``jams``
    Every grid angle jams (``|gamma| <= atan(mu)``).
``one_side_tumbles``
    One side has no stable edge, so fences cannot alternate and one fence of
    the other side leaves more than one edge.
``first_fence_unclean``
    (``band``) on each usable side some stable edge exits uncleanly at every
    allowed angle; the first fence leaves every stable edge possible, so every
    first fence is a dead end (an unclean exit may leave in any orientation).
``exhausted``
    The search expanded every state it could reach and none holds a single
    edge: the reachable state set is closed, so no feeder exists **at any
    length** (Peshkin's pruning rules only drop states that a kept state
    dominates, so they cannot hide a feeder).
``max_fences``
    States were still open at ``max_fences``: a longer feeder may exist.

:func:`what_would_work` computes the ways forward (each a real search):
the smallest widening of the angle range that has a feeder, more fences, the
other exit models, and under ``band`` :func:`uncertified_feeder`, the shortest
straight-fence design when the clean-exit rule is dropped. The words for
all of it (:func:`why_text`, the alternatives for the terminal, the report and
the design JSON) are in :mod:`feeder_opt.nofeeder_text`, importable from here too.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel, shortest_feeder
>>> quad = make_part([[0, 0], [5, 0], [4, 2], [1, 3]], name="quad")
>>> d = shortest_feeder(quad, FeederModel())
>>> d.why["code"], d.why["depth"]
('exhausted', 3)
>>> hexa = make_part([[0.9, 0.7], [0.5, 1.1], [-0.1, -1.3], [0.6, -1.0], [1.0, -1.7], [1.1, -0.3]])
>>> d = shortest_feeder(hexa, FeederModel())
>>> d.why["code"], [(u["side"], u["hull_edge"], round(u["clean_from_deg"], 2)) for u in d.why["unclean"]]
('first_fence_unclean', [('left', 0, 74.6), ('right', 4, 74.6)])
>>> u = uncertified_feeder(hexa, FeederModel())
>>> u.certified, u.angles, u.unclean_exits
(False, [-70.0, 70.0, -46.0], ((1, (4,)), (2, (0,))))
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from .constants import tol
from .errors import InvalidArgumentError, SearchLimitError
from .geometry.angles import wrap360
from .mechanics.exits import clean_exit, clean_threshold
from .mechanics.push import push_function, side_name
from .nofeeder_text import UNCERTIFIED_ASSUMES, alternative_json, alternative_summary, no_feeder_lines, why_text

if TYPE_CHECKING:  # the search imports this module: the types only for the checker
    from .search.design import FeederDesign
    from .search.model import FeederModel

__all__ = ["Alternative", "UNCERTIFIED_ASSUMES", "why_no_feeder", "why_text", "uncertified_feeder", "no_feeder_lines",
           "alternative_summary",
           "what_would_work", "with_alternatives", "alternative_json"]

DEEP_FENCES = 64  # "more fences": how deep the closure search may go


@dataclass(frozen=True)
class Alternative:
    """One way forward for a part with no feeder.

    Attributes
    ----------
    kind : str
        ``wider_angles``, ``more_fences``, ``exit`` or ``uncertified``.
    model : FeederModel
        The model searched.
    design : FeederDesign or None
        Its shortest design (None when it has none, or the search was cut off).
    note : str
        ``"none"``, ``"time limit reached"`` or a short qualifier.
    """

    kind: str
    model: FeederModel
    design: FeederDesign | None = None
    note: str = ""

    @property
    def found(self) -> bool:
        """True when the search found a feasible design."""
        return self.design is not None and self.design.feasible


# ----------------------------------------------------------------------------- why


def _unclean_everywhere(T) -> list[dict]:
    """Stable edges (one per symmetry class) that exit uncleanly at every allowed angle of their side."""
    out = []
    mags = T.model.magnitudes()
    for sigma in (1, -1):
        side = T.sides[sigma]
        if not side.usable:
            continue
        need = clean_threshold(T.part, side.pf)[:side.K]
        for k in range(side.K):
            if not side.clean[0, k]:  # angles are steepest first: unclean at the steepest = everywhere
                out.append({"side": side_name(sigma), "hull_edge": int(side.pf.edges[k]),
                            "normal_deg": round(float(wrap360(side.pf.eta[k])), 9),
                            "clean_from_deg": round(float(need[k]), 9),
                            "unclean_deg": [float(mags[0]), float(mags[-1])]})
    return out


def why_no_feeder(T, S) -> dict:
    """The machine-readable reason a finished search found no feeder (see the module docstring).

    Parameters
    ----------
    T : feeder_opt.search.tables.Transitions
        The search's transition tables (sides, angles, clean exits).
    S : feeder_opt.search.bfs.Search
        A search that ran to its end without a goal.

    Returns
    -------
    dict
        ``code`` and the facts behind it: ``sides``, ``unclean`` (edges that exit
        uncleanly at every allowed angle), ``depth``, ``states``, ``max_fences``.
    """
    model = T.model
    why = {"code": "", "exit": model.exit, "angles_deg": [model.angle_min, model.angle_max],
           "angle_step_deg": model.angle_step, "max_fences": model.max_fences, "states": len(S.gi),
           "depth": max(S.depth, default=0)}
    tumbling = [side_name(s) for s in (1, -1) if T.sides[s].pf.tumbles]
    if len(tumbling) == 2:
        return {**why, "code": "tumbles", "sides": tumbling}
    if not model.magnitudes():
        return {**why, "code": "jams"}
    if tumbling:
        other = T.sides[1 if tumbling[0] == "right" else -1]
        return {**why, "code": "one_side_tumbles", "sides": tumbling, "other_side_edges": other.K}
    unclean = _unclean_everywhere(T) if model.exit == "band" else []
    why["unclean"] = unclean
    if {u["side"] for u in unclean} == {"left", "right"}:
        return {**why, "code": "first_fence_unclean"}
    if why["depth"] < model.max_fences:
        return {**why, "code": "exhausted"}
    return {**why, "code": "max_fences"}


# ----------------------------------------------------------------------------- uncertified


def _unclean_exits(design) -> tuple:
    """(fence number, hull edges of ``S_i`` whose exit from fence ``i`` is unclean), for every fence."""
    part, mu = design.part, design.model.friction
    out = []
    for i, (f, edges) in enumerate(zip(design.fences, design.edge_sets, strict=True)):
        pf = push_function(part, 1 if f.angle > 0 else -1, mu)
        ok = dict(zip(pf.edges.tolist(), clean_exit(part, pf, f.angle).tolist(), strict=True))
        bad = tuple(int(e) for e in edges if not ok[e])
        if bad:
            out.append((i + 1, bad))
    return tuple(out)


def uncertified_feeder(part, model):
    """The shortest straight-fence (``band``) design when the clean-exit rule is dropped.

    The search is the exact arc search of docs/model.md section 5 under the one
    assumption :data:`UNCERTIFIED_ASSUMES`; the design is verified densely under
    that assumption. It is **not** certified under docs/model.md: ``certified`` is
    False and ``unclean_exits`` lists the fences whose exits may be unclean
    (check them in simulation).

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        A ``band`` model.

    Returns
    -------
    FeederDesign
        ``feasible`` False (with ``why``) when even this model has no feeder.

    Raises
    ------
    ValueError
        If ``model.exit`` is not ``band`` (the rule only exists there).
    SearchLimitError
        At the model's time limit.
    """
    import numpy as np

    from .search.bfs import Search
    from .search.design import FeederDesign, design_from_fences
    from .search.explored import search_stats
    from .search.tables import Transitions

    if model.exit != "band":
        raise InvalidArgumentError(f"the clean-exit rule only exists under exit 'band', not '{model.exit}'")
    T = Transitions(part, model)
    for sigma, side in T.sides.items():
        T.sides[sigma] = replace(side, clean=np.ones_like(side.clean))  # the one assumption dropped
    S = Search(T)
    S.run()
    stats = search_stats(S)
    if not S.goals:
        why = why_no_feeder(T, S)
        return FeederDesign(part=part, model=model, feasible=False, certified=False,
                            reason=why_text(why) or "no feeder even with the clean-exit rule dropped",
                            why=why, **stats)
    fences = [float(T.angles[S.gi[n]]) for n in S.path(S.goals[0])]
    d = design_from_fences(part, model, fences, assume_clean=True, **stats)
    return replace(d, certified=False, unclean_exits=_unclean_exits(d))


# ----------------------------------------------------------------------------- what would work


def _none_note(d) -> str:
    """"none", and how far that was decided, for an infeasible design."""
    why = d.why or {}
    if why.get("code") in ("exhausted", "first_fence_unclean"):
        return f"none at any length (the search is exhausted at depth {why['depth']})"
    if why.get("code") == "max_fences":
        return f"none within {why['max_fences']} fences"
    return "none"


def _attempt(kind, model, run, note=""):
    try:
        d = run(model)
    except SearchLimitError:
        return Alternative(kind, model, None, "time limit reached")
    return Alternative(kind, model, d if d.feasible else None, note if d.feasible else _none_note(d))


def _wider(part, model, search):
    """The smallest widening (in grid steps, lower + upper) of the angle range that has a feeder."""
    step = model.angle_step
    n_lo = int((model.angle_min - tol.angle_deg) // step)  # angle_min - i*step stays > 0
    n_hi = int((90.0 - tol.angle_deg - model.angle_max) // step)  # angle_max + j*step stays < 90

    memo = {}

    def found(i, j):
        if (i, j) not in memo:
            m = model.replace(angle_min=round(model.angle_min - i * step, 9),
                              angle_max=round(model.angle_max + j * step, 9))
            d = search(m)
            memo[i, j] = (m, d if d.feasible else None)
            notes[i, j] = "" if d.feasible else _none_note(d)
        return memo[i, j]

    notes = {}
    if found(n_lo, n_hi)[1] is None:
        return Alternative("wider_angles", found(n_lo, n_hi)[0], None, notes[n_lo, n_hi])
    best, j_hi = (n_lo, n_hi), n_hi
    for i in range(n_lo + 1):  # the least upper widening j(i) falls as the lower one i grows
        if i >= sum(best):
            break
        if found(i, j_hi)[1] is None:
            continue
        lo, hi = -1, j_hi  # found(i, hi) holds; found(i, lo) fails (or lo = -1)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (lo, mid) if found(i, mid)[1] is not None else (mid, hi)
        j_hi = hi
        if i + hi < sum(best):
            best = (i, hi)
    return Alternative("wider_angles", *found(*best))


def what_would_work(design, *, time_limit: float | None = 20.0) -> tuple:
    """The ways forward for an infeasible ``design``, each computed by a real search.

    In order: ``more_fences`` (only when the search was cut off by
    ``max_fences``: the same model up to 64 fences), ``wider_angles`` (the
    smallest widening of ``[angle_min, angle_max]`` on the same grid that has a
    feeder, or the widest range's "none"), ``exit`` for each other exit model,
    and under ``band`` ``uncertified`` (:func:`uncertified_feeder`).

    Parameters
    ----------
    design : FeederDesign
        An infeasible design from :func:`~feeder_opt.search.shortest_feeder`.
    time_limit : float or None
        Seconds per search (the model's own limit when it is smaller).

    Returns
    -------
    tuple of Alternative
        Each with its ``kind``, the model it tried and the design it found (if any).
    """
    from .mechanics.exits import EXIT_MODELS
    from .search.design import shortest_feeder

    part, model = design.part, design.model
    limit = min(x for x in (time_limit, model.time_limit, float("inf")) if x is not None)
    base = model.replace(time_limit=None if limit == float("inf") else limit)
    run = lambda m: shortest_feeder(part, m)  # noqa: E731
    out = []
    why = design.why or {}
    if why.get("code") == "max_fences":
        out.append(_attempt("more_fences", base.replace(max_fences=DEEP_FENCES), run))
    if why.get("code") not in ("tumbles", "one_side_tumbles"):
        try:
            out.append(_wider(part, base, run))
        except SearchLimitError:
            out.append(Alternative("wider_angles", base, None, "time limit reached"))
    out += [_attempt("exit", base.replace(exit=ex), run) for ex in EXIT_MODELS if ex != model.exit]
    if model.exit == "band" and why.get("code") not in ("tumbles", "jams", "one_side_tumbles"):
        out.append(_attempt("uncertified", base, lambda m: uncertified_feeder(part, m), "uncertified"))
    return tuple(out)


def with_alternatives(design, **kw):
    """``design`` with :func:`what_would_work` filled in (feasible designs are returned as they are).

    Parameters
    ----------
    design : FeederDesign
        Any design.
    **kw
        Passed to :func:`what_would_work`.

    Returns
    -------
    FeederDesign
        A new design when alternatives were searched, else ``design`` itself.
    """
    if design.feasible or design.alternatives:
        return design
    return replace(design, alternatives=what_would_work(design, **kw))


