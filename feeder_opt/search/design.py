"""The shortest feeder: the public entry points and the design they return.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]], name="rect")
>>> d = shortest_feeder(rect, FeederModel(friction=0.0))
>>> d.feasible, d.n_fences
(True, 2)
>>> shortest_feeder(rect, FeederModel(friction=2.5)).reason
'the part tumbles on left and right fences (no stable edge at mu=2.5)'
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..geometry.angles import wrap360
from ..geometry.polygon import Part
from ..mechanics.exits import clean_exit, exit_orientations
from ..mechanics.push import friction_angle, side_name
from .bfs import Search
from .explored import search_stats
from .model import FeederModel
from .tables import Transitions
from .verify import edge_sets, verify_design
from ..validate import integer, model_arg, part_arg

__all__ = ["Fence", "FeederDesign", "shortest_feeder", "shortest_feeders", "design_from_fences",
           "other_exit_results", "designs_from_search"]


@dataclass(frozen=True)
class Fence:
    """One fence: signed angle ``gamma`` (degrees; > 0 left wall) and its tuned margin."""

    angle: float
    margin_deg: float | None = None

    @property
    def side(self) -> str:
        """``'left'`` for a positive angle, else ``'right'``."""
        return side_name(1 if self.angle > 0 else -1)


@dataclass(frozen=True, eq=False)
class FeederDesign:
    """The result of a search: a verified feeder, or the statement that none exists.

    Attributes
    ----------
    part, model
    feasible : bool
    fences : tuple of Fence
    edge_sets : tuple of tuple of int
        ``S_1 .. S_k`` as hull edge indices of each fence's side.
    final_edge : int or None
        Hull edge index the part rests on at the last fence.
    final_eta, final_orientation : float or None
        Its normal (body frame) and the world orientation ``theta_F``, in [0, 360).
    exit_band : tuple of float or None
        Orientations in which it leaves the last fence under the model's exit.
    final_clean_exit : bool or None
        Under ``band``: whether that exit is clean (else the part must be picked
        off the last fence, as Peshkin notes, since it may leave in any orientation).
    states, expanded : int
        Search states kept and expanded.
    seconds : float
    reason : str
        Why there is no feeder (empty when feasible).
    search : ExploredStates or None
        The explored states (frozen, :mod:`feeder_opt.search.explored`), for :meth:`search_graph`.
    why : dict or None
        When infeasible: the machine-readable reason (:func:`feeder_opt.nofeeder.why_no_feeder`).
    certified : bool
        False for a design found with the clean-exit rule dropped
        (:func:`feeder_opt.nofeeder.uncertified_feeder`): not proven under docs/model.md.
    unclean_exits : tuple of (int, tuple of int)
        For an uncertified design: (fence number, hull edges that may exit it uncleanly).
    alternatives : tuple
        When infeasible and asked for: what would work (:func:`feeder_opt.nofeeder.what_would_work`).
    continuous : ContinuousResult or None
        For a design of the continuous search (:mod:`feeder_opt.search.continuous`): its classes.
    """

    part: Part
    model: FeederModel
    feasible: bool
    fences: tuple = ()
    edge_sets: tuple = ()
    final_edge: int | None = None
    final_eta: float | None = None
    final_orientation: float | None = None
    exit_band: tuple | None = None
    final_clean_exit: bool | None = None
    states: int = 0
    expanded: int = 0
    seconds: float = 0.0
    reason: str = ""
    search: object = field(default=None, repr=False)
    why: dict | None = None
    certified: bool = True
    unclean_exits: tuple = ()
    alternatives: tuple = ()
    continuous: object = field(default=None, repr=False)

    @property
    def n_fences(self) -> int | None:
        """The number of fences, or None when there is no feeder."""
        return len(self.fences) if self.feasible else None

    @property
    def angles(self) -> list[float]:
        """The fence angles in degrees, in belt order."""
        return [f.angle for f in self.fences]

    @property
    def on_fence(self) -> float | None:
        """The orientation resting on the last fence, ``theta_F`` (same as :attr:`final_orientation`)."""
        return self.final_orientation

    @property
    def leaving(self) -> tuple | None:
        """The orientations in which the part leaves the last fence, ``(lo, hi)`` (``lo == hi``: exactly one).

        ``theta_B`` under ``belt``, ``theta_F`` under ``fence``, the band between
        them under ``band`` (docs/model.md, section 3); the same as :attr:`exit_band`.
        """
        return self.exit_band

    def search_graph(self):
        """The explored states as a networkx DiGraph (see :func:`feeder_opt.search.graph.search_graph`).

        Returns
        -------
        networkx.DiGraph
            One node per kept state (angle, depth, goal, on the design's path), one edge per
            transition.

        Raises
        ------
        ValueError
            The design carries no search (built from fences directly).
        """
        from .graph import search_graph

        return search_graph(self)


def _reason(T: Transitions, model: FeederModel, drawn: str = "") -> str:
    reason = drawn or _reason_as_drawn(T, model)
    if T.part.outline_tol > 0:  # the part as made: say which edges the tolerance made unusable
        from ..mechanics.tolerance_uses import tolerance_summary

        link = " that holds" if reason.startswith("no feeder with") else "; designed"
        reason += f"{link} for every outline within {tolerance_summary(T.part, model.friction)}"
    return reason


def _reason_as_drawn(T: Transitions, model: FeederModel) -> str:
    left, right = T.sides[1], T.sides[-1]
    mu = model.friction
    if left.pf.tumbles and right.pf.tumbles:
        return f"the part tumbles on left and right fences (no stable edge at mu={mu:g})"
    if not model.magnitudes():
        return (f"every fence angle in {model.angle_min:g}..{model.angle_max:g} jams "
                f"(atan(mu) = {friction_angle(mu):.2f} degrees)")
    for a, b in ((left, right), (right, left)):
        if a.pf.tumbles:
            return (f"the part tumbles on {side_name(a.sigma)} fences, so fences cannot alternate "
                    f"and one {side_name(b.sigma)} fence leaves {b.K} edges")
    if model.exit == "band" and not (left.clean.any() or right.clean.any()):
        return f"no stable edge leaves a straight fence cleanly at |gamma| <= {model.angle_max:g}"
    return f"no feeder with {model.max_fences} or fewer fences"


def as_made(part: Part, model: FeederModel) -> Part:
    """``part`` with the model's outline tolerance, when it has one (else ``part`` itself).

    Parameters
    ----------
    part : Part
        The part as drawn.
    model : FeederModel
        The model; its ``outline_tol`` and ``outline_com_radius`` are in part units.

    Returns
    -------
    Part
        The part carrying the model's outline tolerance (a new frozen Part), or ``part``.
    """
    if model.outline_tol <= 0 or (part.outline_tol, part.outline_com_radius) == (
            model.outline_tol, model.outline_com_radius):
        return part
    from dataclasses import replace

    return replace(part, outline_tol=model.outline_tol, outline_com_radius=model.outline_com_radius)


def design_from_fences(part: Part, model: FeederModel, fences, *, assume_clean: bool = False,
                       **stats) -> FeederDesign:
    """Verify a fence sequence densely and describe it as a :class:`FeederDesign`.

    ``assume_clean`` verifies under the uncertified model (every ``band`` exit
    treated as clean, see :func:`~feeder_opt.search.verify.verify_design`).

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model the fences are meant for.
    fences : sequence of float
        Signed fence angles in degrees, in belt order.
    assume_clean : bool
        Verify under the uncertified model.
    **stats
        Search statistics kept on the design (``states``, ``expanded``, ``seconds``, ``search``).

    Returns
    -------
    FeederDesign
        The feasible design: fences, edge sets, final edge and orientations.

    Raises
    ------
    VerificationError
        If the fences do not leave one edge (this is a bug when the search found them).
    """
    fences = [float(g) for g in fences]
    part = as_made(part, model)
    verify_design(part, model.friction, model.exit, fences, assume_clean=assume_clean)
    from ..mechanics.push import push_function

    sets = edge_sets(part, model.friction, model.exit, fences, assume_clean=assume_clean)
    pfs = {s: push_function(part, s, model.friction) for s in (1, -1)}
    hull_sets = []
    for g, s in zip(fences, sets, strict=True):
        pf = pfs[1 if g > 0 else -1]
        hull_sets.append(tuple(sorted(int(pf.edges[i]) for i in s)))
    pf = pfs[1 if fences[-1] > 0 else -1]
    last = sets[-1][0]
    eta = float(pf.eta[last])
    lo, hi = exit_orientations(eta, fences[-1], model.exit)
    clean = bool(clean_exit(part, pf, fences[-1])[last]) if model.exit == "band" else True
    return FeederDesign(
        part=part, model=model, feasible=True, fences=tuple(Fence(g) for g in fences),
        edge_sets=tuple(hull_sets), final_edge=int(pf.edges[last]), final_eta=float(wrap360(eta)),
        final_orientation=float(wrap360(270.0 - fences[-1] - eta)),
        exit_band=(float(wrap360(lo)), float(wrap360(hi))), final_clean_exit=clean, **stats,
    )


def _run(part: Part, model: FeederModel, collect_all: bool):
    T = Transitions(as_made(part, model), model)
    S = Search(T, collect_all=collect_all)
    S.run()
    return T, S


def shortest_feeder(part: Part, model: FeederModel | None = None) -> FeederDesign:
    """The shortest feeder for ``part`` under ``model`` (docs/model.md sections 4-5).

    Parameters
    ----------
    part : Part
        The part (from :func:`~feeder_opt.make_part` or :func:`~feeder_opt.read_part`).
    model : FeederModel, optional
        Friction, angle range and step, exit model, fence limit and time limit;
        default ``FeederModel()``.

    Returns
    -------
    FeederDesign
        The fences in belt order and the final orientation, verified by dense
        simulation. A missing feeder is a result, not an exception: ``feasible``
        is False, ``reason`` says why and ``why`` gives the facts
        (:func:`feeder_opt.nofeeder.why_no_feeder`).

    Raises
    ------
    SearchLimitError
        The time limit was reached before the search could decide.
    """
    part, model = part_arg(part), model_arg(model)
    T, S = _run(part, model, collect_all=False)
    stats = search_stats(S)
    if not S.goals:
        from ..nofeeder import why_no_feeder, why_text

        why = why_no_feeder(T, S)
        return FeederDesign(part=T.part, model=model, feasible=False, reason=_reason(T, model, why_text(why)),
                            why=why, **stats)
    fences = [float(T.angles[S.gi[n]]) for n in S.path(S.goals[0])]
    return design_from_fences(part, model, fences, **stats)


def other_exit_results(part: Part, model: FeederModel) -> list[tuple[str, str]]:
    """What each exit model other than ``model.exit`` gives for ``part``: ``(exit, "4 fences" | "none" | ...)``.

    The trade-off of docs/model.md section 8, said when the chosen model has no feeder.

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model whose exit had no feeder; the others are tried with it otherwise unchanged.

    Returns
    -------
    list of tuple of (str, str)
        Per other exit model: its name and ``"N fences"``, ``"none"`` or ``"time limit reached"``.
    """
    from ..errors import SearchLimitError
    from ..mechanics.exits import EXIT_MODELS

    out = []
    for ex in EXIT_MODELS:
        if ex == model.exit:
            continue
        try:
            d = shortest_feeder(part, model.replace(exit=ex))
            result = f"{d.n_fences} fence{'' if d.n_fences == 1 else 's'}" if d.feasible else "none"
        except SearchLimitError:
            result = "time limit reached"
        out.append((ex, result))
    return out


def shortest_feeders(part: Part, model: FeederModel | None = None, *, cap: int = 200, key=None):
    """All shortest designs with distinct class sequences (edge sets per fence), at most ``cap``.

    ``key(fences)`` may say instead which designs count as the same (robustness
    tuning keys by cell, :func:`feeder_opt.robust.cell_key`).

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel, optional
        As in :func:`shortest_feeder`.
    cap : int
        The most designs to return.
    key : callable, optional
        ``key(fences)`` (a list of signed angles) to a hashable: designs with equal keys count as one.

    Returns
    -------
    designs : list of FeederDesign
        Verified designs of the least length; one infeasible design (``feasible`` False, with its
        ``reason``) when no feeder exists: a missing feeder is a result, never an exception.
    capped : bool
        Whether the cap cut the enumeration short.
    """
    part, model, cap = part_arg(part), model_arg(model), integer(cap, "cap", low=1)
    T, S = _run(part, model, collect_all=True)
    return designs_from_search(part, model, T, S, cap=cap, key=key)


def designs_from_search(part: Part, model: FeederModel, T: Transitions, S: Search, *, cap: int, key=None):
    """The designs of a finished ``collect_all`` search, one per ``key`` (see :func:`shortest_feeders`).

    Parameters
    ----------
    part : Part
        The part as given.
    model : FeederModel
        The model searched under.
    T : Transitions
        The search's transition tables.
    S : Search
        The finished search (run with ``collect_all``).
    cap : int
        The most designs to return.
    key : callable, optional
        As in :func:`shortest_feeders`.

    Returns
    -------
    designs : list of FeederDesign
        The verified designs, or one infeasible design with its reason.
    capped : bool
        Whether the cap cut the enumeration short.
    """
    if not S.goals:
        return [FeederDesign(part=T.part, model=model, feasible=False, reason=_reason(T, model),
                             **search_stats(S))], False
    designs: list[FeederDesign] = []
    seen: set = set()
    stats = search_stats(S)
    for g in S.goals:
        for p in S.all_paths(g, 4 * cap):
            fences = [float(T.angles[S.gi[n]]) for n in p]
            k = key(fences) if key else (fences[0] > 0, tuple(map(tuple, edge_sets(T.part, model.friction,
                                                                                  model.exit, fences))))
            if k in seen:  # the same class sequence: one representative is enough
                continue
            if len(designs) == cap:
                return designs, True
            seen.add(k)
            designs.append(design_from_fences(part, model, fences, **stats))
    return designs, False
