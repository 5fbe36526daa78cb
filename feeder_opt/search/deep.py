"""Feeders of exactly ``k`` fences, for searches that must look past the shortest.

:class:`DepthSearch` is the breadth-first search of :mod:`feeder_opt.search.bfs`
(both of Peshkin's pruning rules, every state kept once per depth) that counts
a single-edge state as a goal only at depth ``k``: shorter feeders are expanded
on, not returned. It enumerates the feeders of ``k`` fences whose states the
pruning keeps (rule 2 drops a state that contains one reached at a smaller
depth, so some ``k``-fence feeders are represented only by their shorter
relatives); robust search (:mod:`feeder_opt.robust_search`) tunes them.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel
>>> from feeder_opt.search.tables import Transitions
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
>>> S = DepthSearch(Transitions(rect, FeederModel(friction=0.0)), 3)
>>> S.run()
>>> sorted({S.depth[n] for n in S.goals}), len(S.goals) > 0
([3], True)
"""

from __future__ import annotations

from .bfs import Search
from .tables import Transitions

__all__ = ["DepthSearch"]


class DepthSearch(Search):
    """Every kept feeder with exactly ``depth`` fences (``T.model.max_fences`` is ignored)."""

    def __init__(self, T: Transitions, depth: int):
        super().__init__(T, collect_all=True)
        self.model = T.model.replace(max_fences=depth)  # the run's depth limit
        self.target = depth

    def _is_goal(self, n: int) -> bool:
        return self.depth[n] == self.target and super()._is_goal(n)
