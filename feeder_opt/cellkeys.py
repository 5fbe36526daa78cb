"""Cell keys of many fence sequences at once, memoised per step (for :func:`~feeder_opt.robust.most_robust_feeder`).

:func:`feeder_opt.robust.cell_key` of one sequence walks every fence: the edge
set ``S_{i+1}`` and the basins of the arc ends of ``S_i``'s edges. The shortest
designs of one part share most of their steps, so :class:`CellKeys` keeps each
step ``(gamma_i, gamma_{i+1}, S_i) -> (S_{i+1}, ends)`` and each push function
once; the keys are the same tuples as :func:`~feeder_opt.robust.cell_key`
(``tests/test_cellkeys.py`` compares them).
"""

from __future__ import annotations

from .mechanics.push import push_function
from .robust_polytope import _ends
from .search.verify import edge_set_step

__all__ = ["CellKeys"]


class CellKeys:
    """``keys(fences)``: the cell key of a fence sequence of ``part`` under ``model``.

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> from feeder_opt.search import FeederModel
    >>> from feeder_opt.robust import cell_key
    >>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
    >>> m = FeederModel(friction=0.3, exit="fence")
    >>> keys = CellKeys(rect, m)
    >>> keys([-60.0, 20.0]) == cell_key(rect, m, [-60.0, 20.0])
    True
    """

    def __init__(self, part, model):
        self.part, self.model = part, model
        self.pfs = {s: push_function(part, s, model.friction) for s in (1, -1)}
        self._steps: dict = {}

    def _step(self, g: float, g_next: float, current: tuple):
        key = (g, g_next, current)
        hit = self._steps.get(key)
        if hit is None:
            nxt = tuple(edge_set_step(self.part, self.pfs, self.model.exit, g, g_next, list(current)))
            ends = tuple((e, tag, L) for _, e, tag, _, _, L in _ends(self.part, self.model, [g, g_next],
                                                                       [list(current)], self.pfs))
            hit = self._steps[key] = (nxt, ends)
        return hit

    def __call__(self, fences) -> tuple:
        """The cell key of a fence sequence: the first side, then every arc end with its basin run."""
        fences = [float(g) for g in fences]
        current = tuple(range(self.pfs[1 if fences[0] > 0 else -1].n_stable))
        out = [fences[0] > 0]
        step = self._step
        for i in range(len(fences) - 1):
            current, ends = step(fences[i], fences[i + 1], current)
            out += [(i, e, tag, L) for e, tag, L in ends]
        return tuple(out)
