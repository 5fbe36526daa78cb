"""What docs/model.md predicts for a fence sequence, in the terms a trial is judged by.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> rect = make_part([[0, 0], [40, 0], [40, 20], [0, 20]])
>>> p = predict(rect, [70.0, -70.0], 0.3, "band")
>>> p.final_edges, p.arcs
((1, 3), ((250.0, 270.0), (70.0, 90.0)))
>>> p.accepts(3, 84.5), p.accepts(3, 100.0), p.accepts(0, 84.5)
(True, False, False)
"""

from __future__ import annotations

from dataclasses import dataclass

from ..geometry.angles import lift_above, wrap360
from ..mechanics.exits import clean_exit, exit_orientations
from ..mechanics.push import jams, push_function
from ..search.verify import edge_sets

__all__ = ["Prediction", "predict", "RANGE_TOL_DEG"]

RANGE_TOL_DEG = 2.0  # a settled orientation this close to the predicted exit range counts as inside


@dataclass(frozen=True)
class Prediction:
    """Per fence the hull edges the part may rest on; the accepted final edges and their exit arcs.

    ``arcs[i]`` belongs to ``final_edges[i]``: world orientations ``(lo, hi)``, ``lo <= hi``
    (lifted; ``(0, 360)`` for an unclean ``band`` exit, which may leave in any orientation).
    """

    gammas: tuple
    exit: str
    sets: tuple
    final_edges: tuple
    arcs: tuple
    n_edges: int
    symmetry: int
    jamming: tuple = ()

    def edge_class(self, edge: int) -> int:
        """Edges equal under the hull's rotational symmetry share a class.

        Parameters
        ----------
        edge : int
            A hull edge index.

        Returns
        -------
        int
            Its class, ``edge`` modulo ``m / s`` (``m`` hull edges, symmetry ``s``).
        """
        return edge % (self.n_edges // self.symmetry)

    def accepts(self, edge: int | None, theta: float) -> bool:
        """Whether resting on ``edge`` at the last fence and settling at ``theta`` is predicted.

        Parameters
        ----------
        edge : int or None
            The hull edge resting on the last fence (None: never flush on it).
        theta : float
            The part's final world orientation in degrees.

        Returns
        -------
        bool
            True when the edge's class is a predicted final one and ``theta`` is in its exit range.
        """
        return edge is not None and self.edge_class(edge) in {self.edge_class(e) for e in self.final_edges} \
            and self.in_range(edge, theta)

    def in_range(self, edge: int, theta: float) -> bool:
        """Whether a part resting on ``edge`` at ``theta`` (degrees) is inside the predicted exit range.

        Parameters
        ----------
        edge : int
            A hull edge index.
        theta : float
            The part's world orientation in degrees.

        Returns
        -------
        bool
            True when ``theta`` lies in an exit range of an edge of ``edge``'s class, modulo the
            symmetry period, within ``RANGE_TOL_DEG``.
        """
        period = 360.0 / self.symmetry
        for e, (lo, hi) in zip(self.final_edges, self.arcs, strict=True):
            if self.edge_class(e) != self.edge_class(edge):
                continue
            if hi - lo >= 360.0:
                return True
            base = lo - RANGE_TOL_DEG
            t = base + (theta - base) % period
            if t <= hi + RANGE_TOL_DEG:
                return True
        return False


def predict(part, gammas, mu: float, exit: str, *, final_edges=None) -> Prediction:
    """The prediction of docs/model.md for ``gammas`` under ``exit`` (fence friction ``mu``).

    ``final_edges`` (hull edge indices) narrows the accepted last-fence edges, e.g. to a
    design's one final edge; by default every edge of ``S_k`` is accepted. A sequence with
    a fence that jams (``|gamma| <= atan(mu)``, docs/model.md section 2) predicts no resting edge
    from that fence on (``jamming`` names the fences) and accepts nothing.

    Parameters
    ----------
    part : Part
        The part.
    gammas : sequence of float
        Signed fence angles in degrees, first fence first.
    mu : float
        Fence friction.
    exit : {"band", "belt", "fence"}
        The exit model.
    final_edges : sequence of int, optional
        Hull edges accepted at the last fence.

    Returns
    -------
    Prediction
        Per fence the hull edges the part may rest on, and the accepted last edges with their
        exit ranges (world orientations in degrees).

    Raises
    ------
    InvalidArgumentError
        Fences that do not alternate sides, or an angle outside ``0 < |gamma| < 90``.
    """
    gammas = tuple(float(g) for g in gammas)
    jamming = tuple(i for i, g in enumerate(gammas) if jams(g, mu))
    if jamming:
        edge_sets(part, 0.0, exit, gammas)  # the other checks: sides alternate, 0 < |gamma| < 90
        sets = [tuple(range(part.geometry.m)) if i < jamming[0] else () for i in range(len(gammas))]
        return Prediction(gammas, exit, tuple(sets), (), (), part.geometry.m, part.symmetry, jamming)
    pfs = {s: push_function(part, s, mu) for s in (1, -1)}
    sets = []
    for g, basins in zip(gammas, edge_sets(part, mu, exit, gammas), strict=True):
        pf = pfs[1 if g > 0 else -1]
        sets.append(tuple(sorted(int(pf.edges[i]) for i in basins)))
    pf = pfs[1 if gammas[-1] > 0 else -1]
    last = sets[-1] if final_edges is None else tuple(int(e) for e in final_edges)
    clean = clean_exit(part, pf, gammas[-1]) if exit == "band" else None
    arcs = []
    for e in last:
        basin = [i for i, h in enumerate(pf.edges) if int(h) == e]
        if clean is not None and basin and not clean[basin[0]]:
            arcs.append((0.0, 360.0))
            continue
        lo, hi = exit_orientations(float(part.geometry.eta[e]), gammas[-1], exit)
        lo = wrap360(lo)
        arcs.append((float(lo), float(lift_above(hi, lo))))
    return Prediction(gammas, exit, tuple(sets), last, tuple(arcs), part.geometry.m, part.symmetry)
