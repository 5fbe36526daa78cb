"""What a designer must read beside a design: knife edges it leans on, the outline tolerance it holds for.

:func:`design_notes` is what ``design`` prints as ``note:`` lines, what the
design JSON's ``"notes"`` and batch records list, and what the report shows
(a design with a knife-edge note gets no plain green "Verified" box).

A design **depends on a knife edge** (docs/model.md section 8: a stability test
that passes or fails by less than ``tol.knife_edge_deg``) when one of its
fences is on the knife edge's side and that fence's edge set holds an edge
whose basin the flip would change: the knife edge itself when it is stable,
else the stable edge(s) whose basin holds its normal (a flip to stable carves
its basin out of theirs). A knife edge elsewhere changes no edge set of the
design.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel, shortest_feeder
>>> quad = make_part([[0, 0], [5, 0], [4, 2], [1, 3]], name="quad")
>>> d = shortest_feeder(quad, FeederModel(friction=0.0, angle_min=5, angle_max=85))
>>> [n[:59] for n in knife_edge_notes(d)]
['the design depends on a knife edge on right and left fences']
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
>>> knife_edge_notes(shortest_feeder(rect, FeederModel(friction=0.0)))
[]
"""

from __future__ import annotations

import math

import numpy as np

from .analysis import _knife_edges, part_notes
from .constants import tol
from .mechanics.push import nominal_push_function, side_name

__all__ = ["design_notes", "knife_edge_notes", "tolerance_notes", "margin_notes", "margin_as_set", "tight_margin_note", "TIGHT_ADVICE",
           "depends_on_knife_edge"]


def _affected_edges(pf, hull_edge: int, eta: float) -> set[int]:
    """Hull edges of ``pf`` whose basins change when ``hull_edge`` flips stability."""
    if hull_edge in set(pf.edges.tolist()):
        return {hull_edge}
    lo, hi = pf.index(eta)
    return {int(e) for e in pf.edge_of(np.arange(int(lo), int(hi) + 1))}


def depends_on_knife_edge(design) -> list:
    """The :class:`~feeder_opt.analysis.KnifeEdge` s the design's edge sets rest on (see the module docstring).

    Parameters
    ----------
    design : FeederDesign
        Any design (an infeasible one or one for a part as made gives none).

    Returns
    -------
    list of KnifeEdge
        The knife edges (stability tests within ``tol.knife_edge_deg`` of their boundary)
        whose flip would change an edge set the design relies on, one per side and hull edge.
    """
    if not design.feasible or design.part.outline_tol > 0:
        return []
    part, mu = design.part, design.model.friction
    found: list = []
    for side in (-1, 1):
        sets = [set(s) for g, s in zip(design.angles, design.edge_sets, strict=True) if (g > 0) == (side > 0)]
        if not sets:
            continue
        pf = nominal_push_function(part, side, mu)
        if pf.tumbles:
            continue
        for k in _knife_edges(part, pf):
            hit = _affected_edges(pf, k.hull_edge, float(part.geometry.eta[k.hull_edge]))
            if any(hit & s for s in sets) and all(k.hull_edge != f.hull_edge or k.side != f.side for f in found):
                found.append(k)
    return found


def knife_edge_notes(design) -> list[str]:
    """One sentence per knife edge the design depends on: which edge, how close, what to do.

    Parameters
    ----------
    design : FeederDesign
        Any design.

    Returns
    -------
    list of str
        The sentences (hull edge coordinates in part units, margin in degrees), one per knife edge
        (both sides in one sentence when they agree).
    """
    part = design.part
    out = []
    knives = depends_on_knife_edge(design)
    for k in knives:
        twin = [o for o in knives if o.hull_edge == k.hull_edge and o.side != k.side]
        if twin and k.side > 0:
            continue  # said once for both sides (with mu = 0 they agree)
        sides = f"{side_name(k.side)} and {side_name(-k.side)}" if twin else side_name(k.side)
        g = part.geometry
        a, b = part.hull[k.hull_edge], part.hull[(k.hull_edge + 1) % len(part.hull)]
        how = ("exactly at its stability threshold" if k.margin_deg == 0 else
               f"{'stable' if k.margin_deg > 0 else 'unstable'} by only {abs(k.margin_deg):.2g} degrees")
        dist = float(g.rho[k.vertex]) * math.sin(math.radians(abs(k.margin_deg)))
        out.append(
            f"the design depends on a knife edge on {sides} fences: hull edge {k.hull_edge} "
            f"({a[0]:.6g}, {a[1]:.6g})-({b[0]:.6g}, {b[1]:.6g}) is {how} "
            f"(the fence force passes {dist:.2g} {part.units} from vertex "
            f"({part.hull[k.vertex][0]:.6g}, {part.hull[k.vertex][1]:.6g})), so a part made slightly off the "
            f"drawing may end on another edge; design with --outline-tol (the drawing's general tolerance)")
    return out


def tolerance_notes(design) -> list[str]:
    """For a part as made: the tolerance the design holds for, and the edges it had to avoid.

    Parameters
    ----------
    design : FeederDesign
        Any design.

    Returns
    -------
    list of str
        One sentence for a part with an outline tolerance, else none.
    """
    part = design.part
    if part.outline_tol <= 0:
        return []
    from .mechanics.tolerance_uses import tolerance_summary

    return [f"designed for the part as made, every outline within {tolerance_summary(part, design.model.friction)}"]


def design_notes(design) -> list[str]:
    """Every note for ``design``: the part's own (:func:`~feeder_opt.analysis.part_notes`), then knife edges and tolerance.

    Parameters
    ----------
    design : FeederDesign
        Any design.

    Returns
    -------
    list of str
        The notes, one sentence each.
    """
    return (part_notes(design.part) + knife_edge_notes(design) + tolerance_notes(design) + margin_notes(design)
            + continuous_notes(design))


def margin_as_set(design) -> tuple[float, int, float] | None:
    """How far the fences of an untuned design may be off as set: ``(all at once, tightest fence, its own)``.

    The margin is :func:`~feeder_opt.robust_polytope.design_margins` (no
    friction or centre-of-mass uncertainty, no range bound). None for an
    infeasible design, a tuned one (``--robust`` and ``--continuous`` report
    their margin themselves), one whose angles break their own class (an
    uncertified design) and one whose stable edges can flip.

    Parameters
    ----------
    design : FeederDesign
        Any design.

    Returns
    -------
    tuple or None
        ``(t, j, t_j)``: every fence may be off by ``t`` degrees at once, fence
        ``j`` (0-based, the tightest) alone by ``t_j``.
    """
    if not design.feasible or not design.certified or any(f.margin_deg is not None for f in design.fences):
        return None
    from .robust_polytope import class_polytope, design_margins

    P = class_polytope(design)
    if P.not_robust:
        return None
    t, per = design_margins(design, polytope=P)
    if t < 0.0:
        return None
    j = int(np.argmin(per))
    return t, j, per[j]


TIGHT_ADVICE = "--robust tunes the angles inside their class, --min-margin DEG asks for a margin, with more fences where it must"


def tight_margin_note(m: tuple[float, int, float] | None) -> str | None:
    """The sentence for a margin as set (:func:`margin_as_set`) below ``tol.tight_margin_deg``, else None.

    Parameters
    ----------
    m : tuple or None
        ``margin_as_set(design)``.

    Returns
    -------
    str or None
        The margin, the tightest fence and the way out, or None when there is nothing to say.
    """
    if m is None or m[0] >= tol.tight_margin_deg:
        return None
    t, j, tj = m
    return (f"the angles leave little margin: the design holds while every fence is within {t:.2f} degrees of "
            f"its angle (fence {j + 1} alone: {tj:.2f}); {TIGHT_ADVICE}")


def margin_notes(design) -> list[str]:
    """For a design whose angles were not tuned: one sentence when its fences leave little margin.

    "Little" is below ``tol.tight_margin_deg`` (:func:`margin_as_set`,
    :func:`tight_margin_note`). Grid angles often sit near the edge of their
    class, so most multi-fence grid designs of irregular parts get this note; the
    CLI prints the margin of every untuned design in its ``margin:`` line instead.

    Parameters
    ----------
    design : FeederDesign
        Any design.

    Returns
    -------
    list of str
        One sentence naming the margin and the tightest fence, or none.
    """
    note = tight_margin_note(margin_as_set(design))
    return [note] if note else []


def continuous_notes(design) -> list[str]:
    """For a design of ``design --continuous``: its classes, and the grid's length where that is longer.

    Parameters
    ----------
    design : FeederDesign
        Any design.

    Returns
    -------
    list of str
        The sentences of :func:`~feeder_opt.search.continuous.continuous_text`, or none.
    """
    if getattr(design, "continuous", None) is None:
        return []
    from .search.continuous import continuous_text

    return continuous_text(design.continuous)
