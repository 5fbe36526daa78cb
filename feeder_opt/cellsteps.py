"""Cell-key steps of many fence pairs at once: every edge of a fence's side, vectorised per first angle.

:class:`~feeder_opt.cellkeys.CellKeys` computes one step ``(gamma_i, gamma_i+1,
S_i) -> (S_i+1, arc ends)`` with scalar calls per edge. The step is a union
over the edges ``e`` of ``S_i``: each edge's image (its basins at the next
fence) and its arc ends (hull edge, tag, lifted basin ``L``) depend on ``e``
alone; only the ``band`` rule "an unclean exit sends the part anywhere" looks
at the whole set. :class:`PairSteps` therefore tabulates, for every pair of
angles a search graph uses, each edge's image and ends with the same numpy
arithmetic, vectorised over the next angles and the edges (the contact normals
of :func:`~feeder_opt.mechanics.exits.next_contact_arc` and of
:func:`feeder_opt.robust_polytope._ends`, and :meth:`PushFunction.index
<feeder_opt.mechanics.push.PushFunction.index>`); a step is then a few tuple
joins. ``tests/test_robust_cells.py`` checks every step against
:class:`~feeder_opt.cellkeys.CellKeys`. Parts as made (an outline tolerance)
keep the scalar steps.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from .cellkeys import CellKeys
from .mechanics.exits import clean_exit, next_contact_arc

__all__ = ["PairSteps"]


class PairSteps:
    """``step(g, g_next, S)``: as :meth:`CellKeys._step <feeder_opt.cellkeys.CellKeys._step>`, tabulated.

    Parameters
    ----------
    keys : CellKeys
        The part, model and push functions (and the scalar fallback).
    pairs : iterable of (float, float)
        The angle pairs ``(gamma_i, gamma_i+1)`` the steps will be asked for.
    """

    def __init__(self, keys: CellKeys, pairs) -> None:
        self.keys = keys
        self._memo: dict = {}
        self._edge: dict = {}  # (g, g_next) -> per edge: image range, basins of the ends; unclean edges
        if keys.part.outline_tol > 0:
            return  # the part as made: its push functions spread every end (robust.class_polytope)
        by_first = defaultdict(set)
        for g, g_next in pairs:
            by_first[g].add(g_next)
        for g, nexts in by_first.items():
            self._tabulate(g, sorted(nexts))

    def _tabulate(self, g: float, nexts: list) -> None:
        s = 1 if g > 0 else -1
        pf, pf_next = self.keys.pfs[s], self.keys.pfs[-s]
        if pf_next.tumbles or not nexts:
            return
        K, Kn, ex = pf.n_stable, pf_next.n_stable, self.keys.model.exit
        gn = np.array(nexts)[:, None]
        eta = pf.eta_lifted(np.arange(K))[None, :]
        lo, hi = next_contact_arc(eta, g, gn, ex)  # the image of each edge, as edge_set_step
        spread = pf.exit_spread(np.arange(K))
        a, b = pf_next.index(lo - spread)[0], pf_next.index(hi + spread)[1]
        ends = []  # the arc ends, as robust_polytope._ends: nu_F = eta + s (x_i + x_i+1), nu_B = eta + s (90 + x_i+1)
        eta_e = pf.eta[:K][None, :]
        if ex in ("band", "fence"):
            nu = eta_e + (s * abs(g) + s * np.abs(gn))
            ends.append(("F", pf_next.index(nu)[0 if s > 0 else 1]))
        if ex in ("band", "belt"):
            nu = (eta_e + s * 90.0) + s * np.abs(gn)
            ends.append(("B", pf_next.index(nu)[1 if s > 0 else 0]))
        hull = [int(x) for x in pf.edges[:K]]
        unclean = frozenset(np.flatnonzero(~clean_exit(self.keys.part, pf, g)).tolist()) if ex == "band" \
            else frozenset()
        a, b = a.tolist(), b.tolist()
        tags = [(tag, L.tolist()) for tag, L in ends]
        for r, g_next in enumerate(nexts):
            self._edge[(g, g_next)] = (a[r], b[r], [(tag, L[r]) for tag, L in tags], hull, unclean, Kn)

    def step(self, g: float, g_next: float, current: tuple) -> tuple[tuple, tuple]:
        """``(S_i+1, ends)`` of edge set ``current`` (basin indices) from fence ``g`` to ``g_next``.

        Parameters
        ----------
        g, g_next : float
            Signed angles of fences ``i`` and ``i + 1``.
        current : tuple of int
            ``S_i``, ascending.

        Returns
        -------
        next_set : tuple of int
            ``S_i+1``, ascending.
        ends : tuple of (int, str, int)
            Per edge of ``current`` and tag, ``(hull edge, tag, L)``.
        """
        memo_key = (g, g_next, current)
        hit = self._memo.get(memo_key)
        if hit is not None:
            return hit
        table = self._edge.get((g, g_next))
        if table is None or not current:
            hit = self.keys._step(g, g_next, current)
        else:
            a, b, tags, hull, unclean, Kn = table
            ends = tuple((hull[e], tag, L[e]) for e in current for tag, L in tags)
            if unclean.intersection(current):
                nxt = tuple(range(Kn))
            else:
                nxt = tuple(sorted({x % Kn for e in current for x in range(a[e], b[e] + 1)}))
            hit = (nxt, ends)
        self._memo[memo_key] = hit
        return hit
