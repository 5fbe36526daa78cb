"""Exact search over continuous angles when consecutive fences interact (``fence``, ``band``).

Why reachable sets and not class polytopes
------------------------------------------
Under ``fence`` a part leaves fence ``i`` on ``theta_F``, so the next fence sees
``nu_F = eta + sigma_i (x_i + x_{i+1})`` (``x = |gamma|``); under ``band`` it sees the arc
from ``nu_F`` to ``nu_B = eta + sigma_i (90 + x_{i+1})``, and the exit must be clean,
``x_i >= 90 - ext`` (docs/model.md, section 3). One transition therefore depends on the
set ``S_i``, on ``x_i`` and on ``x_{i+1}`` only: the pair ``(S_i, x_i)`` is a Markov state.
The search keeps, for every set ``S`` (an arc under ``fence``, an explicit set of classes
under ``band``), the exact union of intervals of last magnitudes with which ``S`` is
reachable, and moves it forward cell by cell:

* the critical sums ``x_i + x_{i+1} = sigma (b - eta) (mod 360)`` (an ``F`` end on a
  breakpoint ``b`` of the next side), the critical next magnitudes
  ``x_{i+1} = sigma (b - eta) - 90`` (a ``B`` end, ``band``), the clean-exit thresholds
  (``band``), the range ends and the jam limit cut the plane into cells in which the image
  of ``S_i`` is constant. Every breakpoint is a closed band of 1e-9 degrees (the model's
  tolerance: a normal that close goes both ways), the open gaps between bands are the cells;
* through a cell ``C`` of sums and ``Y`` of next magnitudes, the magnitudes ``x_i`` in
  ``U`` lead to ``x_{i+1}`` in ``(C - U) & Y & range`` -- an exact interval computation
  (:mod:`feeder_opt.search.intervals`), open and closed ends included;
* a set's magnitudes already reached at a smaller depth are not expanded again.

The first depth that reaches a goal set is the shortest feeder over the continuum. With
this, no sequence of code sets is enumerated and no LP is solved per sequence: the
per-sequence polytopes of :mod:`feeder_opt.robust` would be exponentially many, while the
reachable sets stay bounded by the sets times their interval ends. A goal is traced back
through the cells (each step keeps the magnitudes that reach the next step's), which
yields the design's class: per fence a range of ``x_i`` and per transition an interval of
``x_i + x_{i+1}``. That class is a chain, so its max-margin point (the LP of
:mod:`feeder_opt.robust`: the largest ``t`` with every fence free to move by ``t``) is
found exactly by bisection on ``t`` with interval propagation, no solver tolerance
involved (the tests check it against that LP, solved by cvxpy). Each fence's interval is
the widest box around that point that stays inside the class.

A first search uses the open cells only (a class with interior); a second, with the
1e-9 bands as cells too, looks for anything shorter, which would be reported
``degenerate``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..constants import tol
from ..errors import SearchLimitError
from . import intervals as iv
from .chain_steps import expander

__all__ = ["ChainClass", "chain_search", "max_margin"]


@dataclass(frozen=True)
class ChainClass:
    """A goal's class: ``x_i`` in ``var[i]``, ``x_i + x_{i+1}`` in ``sums[i]``; ``sigma1``: fence 1's side."""

    sigma1: int
    var: tuple
    sums: tuple
    degenerate: bool


@dataclass
class _Node:
    key: tuple
    xs: tuple
    parents: list  # of (node index, Step)


class _Seen:
    """The magnitudes reached so far per set, and what a set's contained sets cover.

    A state ``(S, x)`` is dominated by ``(S', x)`` with ``S'`` inside ``S`` reached at no
    greater depth (Peshkin's rule 2, docs/model.md section 5): images of a subset are
    subsets and its exits are clean whenever the set's are.
    """

    def __init__(self, exp):
        self.exp = exp
        self.xs: dict = {}
        self.codes = {1: np.zeros((0, 2), dtype=np.int64), -1: np.zeros((0, 2), dtype=np.int64)}
        self.n = {1: 0, -1: 0}
        self.keys: dict = {1: [], -1: []}

    def add(self, key, new) -> None:
        if key not in self.xs:
            side, code = key[0], self.exp.code(key)
            if code is not None:
                if self.n[side] == len(self.codes[side]):
                    grown = np.zeros((max(64, 2 * self.n[side]), 2), dtype=np.int64)
                    grown[:self.n[side]] = self.codes[side]
                    self.codes[side] = grown
                self.codes[side][self.n[side]] = code
                self.n[side] += 1
                self.keys[side].append(key)
        self.xs[key] = iv.union(self.xs.get(key, ()) + tuple(new))

    def covered(self, key) -> tuple:
        """Magnitudes with which ``key`` or a set inside it was reached."""
        side = key[0]
        out = list(self.xs.get(key, ()))
        if self.n[side] and self.exp.code(key) is not None:
            hit = self.exp.contained(key, self.codes[side][:self.n[side]])
            for j in np.flatnonzero(hit).tolist():
                out.extend(self.xs[self.keys[side][j]])
        return iv.union(out)


def _forward(exp, model, deadline):
    """Breadth-first over (set, magnitudes); returns ``(nodes, goal index or None, expanded)``."""
    nodes = [_Node(k, exp.range_set, []) for k in exp.roots()]
    seen = _Seen(exp)
    for n in nodes:
        seen.add(n.key, n.xs)
    frontier = list(range(len(nodes)))
    expanded = 0
    for depth in range(1, model.max_fences + 1):
        goals = [i for i in frontier if exp.is_goal(nodes[i].key)]
        if goals:
            return nodes, goals[0], expanded
        if depth == model.max_fences:
            break
        acc: dict = {}
        for i in frontier:
            if deadline is not None and time.perf_counter() > deadline:
                raise SearchLimitError(f"{exp.part.label}: continuous search stopped at the time limit "
                                       f"({model.time_limit:g} s) while exploring {depth + 1}-fence feeders")
            expanded += 1
            for key, ys, step in exp.children(nodes[i].key, nodes[i].xs):
                got = acc.setdefault(key, ([], []))
                got[0].extend(ys)
                got[1].append((i, step))
        frontier = []
        for key in sorted(acc, key=exp.size):  # smaller sets first: they may dominate larger ones
            ys, parents = acc[key]
            new = iv.subtract(iv.union(ys), seen.covered(key))
            if new:
                seen.add(key, new)
                frontier.append(len(nodes))
                nodes.append(_Node(key, new, parents))
        if not frontier:
            break
    return nodes, None, expanded


def _trace(exp, nodes, goal):
    """The steps (fence 1 first) of one path to ``goal``, each keeping magnitudes that reach the next."""
    steps, n, target = [], nodes[goal], nodes[goal].xs
    while n.parents:
        for p, step in n.parents:
            t = iv.intersect(target, (step.y,))
            back = iv.intersect(iv.intersect(iv.minus(step.s, t), nodes[p].xs), (step.x,))
            if t and back:
                steps.append(step)
                n, target = nodes[p], back
                break
        else:  # pragma: no cover - the node's magnitudes came from its parents
            raise AssertionError("continuous search: a node without a parent reaching it")
    return n.key[0], steps[::-1]


def chain_search(part, model, bands: bool) -> tuple:
    """The shortest feeder's class over the continuum, or None; and the states expanded.

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        ``exit`` is ``fence`` or ``band``.
    bands : bool
        Also use the 1e-9-degree bands around critical values as cells (zero-margin classes).

    Returns
    -------
    tuple
        ``(ChainClass or None, states expanded, states kept)``.
    """
    exp = expander(part, model, bands)
    limit = model.time_limit
    deadline = None if limit is None else time.perf_counter() + limit
    nodes, goal, expanded = _forward(exp, model, deadline)
    if goal is None:
        return None, expanded, len(nodes)
    sigma1, steps = _trace(exp, nodes, goal)
    k = len(steps) + 1
    var = [exp.range_ival] * k
    for i, st in enumerate(steps):
        var[i] = iv.intersect((var[i],), (st.x,))[0]
        var[i + 1] = iv.intersect((var[i + 1],), (st.y,))[0]
    cls = ChainClass(sigma1, tuple(var), tuple(st.s for st in steps), any(st.band for st in steps))
    return cls, expanded, len(nodes)


def _feasible(c: ChainClass, t: float):
    """Forward sets ``A_i`` (each an interval) of the class shrunk by ``t`` (2t for sums), or None."""
    A = [iv.shrink(c.var[0], t)]
    if A[0][0] > A[0][1]:
        return None
    for s, v in zip(c.sums, c.var[1:], strict=True):
        nxt = iv.intersect(iv.minus(iv.shrink(s, 2 * t), (A[-1],)), (iv.shrink(v, t),))
        if not nxt:
            return None
        A.append(nxt[0])
    return A


def max_margin(c: ChainClass) -> tuple:
    """The max-margin point of a chain class and its box.

    Parameters
    ----------
    c : ChainClass
        A non-empty class.

    Returns
    -------
    tuple
        ``(x, t, half, open)``: magnitudes, the margin ``t`` (every fence may move by it at
        once), per fence the half-width of the widest box around ``x`` inside the class
        (all at least ``t``), and per fence whether the box's ends are open.
    """
    lo_t, hi_t = 0.0, max(v[1][0] - v[0][0] for v in c.var) / 2 + 1.0
    if _feasible(c, 0.0) is None:
        raise AssertionError("continuous search: an empty class")  # pragma: no cover
    for _ in range(80):
        mid = (lo_t + hi_t) / 2
        lo_t, hi_t = (mid, hi_t) if _feasible(c, mid) is not None else (lo_t, mid)
    t = lo_t * (1 - tol.margin_shrink_rel)  # a hair inside the optimum: the sets keep some width against rounding
    A = _feasible(c, t) or _feasible(c, 0.0)
    x = [iv.point_in((A[-1],))]
    for s, a in zip(c.sums[::-1], A[-2::-1], strict=True):
        x.append(_nearest(iv.minus(iv.shrink(s, 2 * t), (iv.ival(x[-1], x[-1]),)), a))
    x = x[::-1]
    half, opened = _box(c, x, t)
    return x, t, half, opened


def _nearest(want, a) -> float:
    """A point of ``want & a``; if rounding left that empty, the point of ``a`` nearest ``want``."""
    got = iv.intersect(want, (a,))
    if got:
        return iv.point_in(got)
    lo, hi = a[0][0], a[1][0]
    return min(max(want[0][0][0], lo), hi) if want[0][0][0] > hi or want[-1][1][0] >= lo else lo


def _box(c: ChainClass, x, t: float):
    """Per fence the widest half-width around ``x`` (greedy, fence 1 first) and whether its ends are open."""
    k = len(x)
    r = [min(x[i] - c.var[i][0][0], c.var[i][1][0] - x[i]) for i in range(k)]
    g = [min(x[i] + x[i + 1] - s[0][0], s[1][0] - x[i] - x[i + 1]) for i, s in enumerate(c.sums)]
    h = [t] * k
    for i in range(k):
        cap = r[i]
        if i > 0:
            cap = min(cap, g[i - 1] - h[i - 1])
        if i < k - 1:
            cap = min(cap, g[i] - h[i + 1])
        h[i] = max(h[i], cap)
    opened = []
    for i in range(k):
        lo_closed = abs(x[i] - h[i] - c.var[i][0][0]) <= tol.end_match_deg and c.var[i][0][1] == 0  # a closed range end
        hi_closed = abs(x[i] + h[i] - c.var[i][1][0]) <= tol.end_match_deg and c.var[i][1][1] == 0
        opened.append((not lo_closed, not hi_closed))
    return h, opened
