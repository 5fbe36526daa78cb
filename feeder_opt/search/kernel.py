"""The arc-mode search as a compiled loop (numba), state for state the same as :class:`~.bfs.Search`.

:class:`~.bfs.Search` expands one node at a time with numpy calls; this module
runs the same breadth-first search (same node order, same pruning, same parents,
same first goal) as one compiled loop over flat arrays. It serves the common
case: arc states (every exit clean) and the first shortest feeder only
(``collect_all=False``); :class:`~.bfs.Search` keeps the other cases and is the
path used when numba cannot be imported. ``tests/test_kernel.py`` checks that
both paths keep identical states.

Rule 2 (drop an arc containing an arc already reached after the same fence
angle) is answered from ``minw[gi, a]``, the narrowest arc reached so far that
starts at class ``a``: arc ``[lo, lo + w]`` contains one iff
``minw[gi, (lo + d) mod K'] <= w - d`` for some ``0 <= d <= w``. That is
``O(w)`` per new state and ``O(|G| K')`` memory, instead of the
``|G| K'^2`` table of every containing arc.

Transition tables are built in batches of fence angles (one push-function
lookup per batch, the same numbers as :meth:`~.tables.Transitions.table`) and
only for the angles the frontier needs; the time limit is checked between
batches and between chunks of nodes, set-up included.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..errors import SearchLimitError
from ..mechanics.exits import next_contact_arc

__all__ = ["available", "run_arcs", "build_tables", "NO_ARC"]

NO_ARC = np.int32(2**30)  # minw entry: no arc reached from this class yet


def _expand(start, stop, gi_a, lo_a, w_a, par_a, n, side_of, K_side, base_side, nnext_side,
            slot_of, f_lo, f_hi, minw, stamp, rule1):  # pragma: no cover - compiled
    """Expand nodes ``start..stop-1``; returns (next node, states, first goal or -1)."""
    goal = -1
    for node in range(start, stop):
        g = gi_a[node]
        s = side_of[g]
        t = 1 - s
        K = K_side[s]
        Kn = K_side[t]
        nn = nnext_side[t]
        if Kn == 0 or nn == 0:
            continue
        slot = slot_of[g]
        lo = lo_a[node]
        hi = lo + w_a[node]
        lo_k, lo_t = lo % K, (lo // K) * Kn
        hi_k, hi_t = hi % K, (hi // K) * Kn
        base = base_side[t]
        for j in range(nn):
            c_lo = f_lo[slot, j, lo_k] + lo_t
            cw = f_hi[slot, j, hi_k] + hi_t - c_lo
            if cw >= Kn:
                continue
            cl = c_lo % Kn
            if rule1:  # equal child arcs: keep the steepest (first) fence
                key = cl * Kn + cw
                if stamp[key] == node:
                    continue
                stamp[key] = node
            cg = base + j
            dominated = False
            for d in range(cw + 1):
                if minw[cg, (cl + d) % Kn] <= cw - d:
                    dominated = True
                    break
            if dominated:
                continue
            gi_a[n] = cg
            lo_a[n] = cl
            w_a[n] = cw
            par_a[n] = node
            if cw < minw[cg, cl]:
                minw[cg, cl] = cw
            if cw == 0 and goal < 0:
                goal = n
            n += 1
        if goal >= 0:
            return node + 1, n, goal
    return stop, n, goal


_compiled = None


def _kernel():
    """The compiled :func:`_expand` (cached on disk), or None without numba."""
    global _compiled
    if _compiled is None:
        if os.environ.get("FEEDER_OPT_KERNEL", "") == "numpy":
            _compiled = False
        else:
            try:
                import numba
            except ImportError:  # pragma: no cover - numba is a dependency
                _compiled = False
            else:
                _compiled = numba.njit(cache=True, nogil=True)(_expand)
    return _compiled or None


def available() -> bool:
    """Whether the compiled kernel can run (numba importable, not disabled by ``FEEDER_OPT_KERNEL=numpy``)."""
    return _kernel() is not None


def build_tables(T, gis) -> tuple[np.ndarray, np.ndarray]:
    """``(F_lo, F_hi)`` of several fence angles of one side at once, shape ``(len(gis), n_next, K')``.

    The same numbers as :meth:`~.tables.Transitions.table` for each angle: the
    contact arcs are computed per angle, their basins in one lookup.
    """
    here = T.side_of(gis[0])
    there = T.sides[-here.sigma]
    eta = here.pf.eta_lifted(np.arange(here.K))[None, :]
    g_next = there.angles[:, None]
    los, his = [], []
    for gi in gis:
        lo, hi = next_contact_arc(eta, float(T.angles[gi]), g_next, T.model.exit)
        los.append(np.broadcast_to(lo, (len(there.angles), here.K)))
        his.append(np.broadcast_to(hi, (len(there.angles), here.K)))
    return there.pf.index(np.stack(los))[0], there.pf.index(np.stack(his))[1]


class _Tables:
    """Transition tables packed for the kernel, built on demand in batches, with time checks."""

    def __init__(self, T, kmax: int, nmax: int, check):
        self.T, self.check = T, check
        self.belt = T.model.exit == "belt"
        self.slot_of = np.full(len(T.angles), -1, dtype=np.int64)
        self.f_lo = np.zeros((0, nmax, kmax), dtype=np.int64)
        self.f_hi = np.zeros_like(self.f_lo)
        self.used = 0

    def _grow(self, need: int) -> None:
        if need <= len(self.f_lo):
            return
        cap = max(need, 2 * len(self.f_lo), 4)
        for name in ("f_lo", "f_hi"):
            old = getattr(self, name)
            new = np.zeros((cap,) + old.shape[1:], dtype=np.int64)
            new[: self.used] = old[: self.used]
            setattr(self, name, new)

    def ensure(self, gis) -> None:
        """Make the tables of the fence angles ``gis`` available (``slot_of[gi] >= 0``)."""
        T = self.T
        todo = [int(g) for g in np.unique(gis) if self.slot_of[g] < 0 and T.sides[-T.side_of(int(g)).sigma].usable]
        if self.belt:  # under belt the exit does not depend on the angle: one table per side
            for sigma in (1, -1):
                mine = [g for g in todo if T.sigma[g] == sigma]
                if mine:
                    self._put([mine[0]], [mine])
            return
        for sigma in (1, -1):
            mine = [g for g in todo if T.sigma[g] == sigma]
            K = T.sides[sigma].K
            batch = max(1, int(2e6 // max(1, K * len(T.sides[-sigma].angles))))
            for i in range(0, len(mine), batch):
                self.check()
                part = mine[i:i + batch]
                self._put(part, [[g] for g in part])

    def _put(self, build, owners) -> None:
        f_lo, f_hi = build_tables(self.T, build)
        b, nn, K = f_lo.shape
        self._grow(self.used + b)
        self.f_lo[self.used:self.used + b, :nn, :K] = f_lo
        self.f_hi[self.used:self.used + b, :nn, :K] = f_hi
        for i, gs in enumerate(owners):
            self.slot_of[gs] = self.used + i
        self.used += b


def run_arcs(S) -> None:
    """Run the arc-mode search of :class:`~.bfs.Search` ``S`` (``collect_all=False``) in the kernel.

    Fills ``S.gi``, ``S.lo``, ``S.w``, ``S.mask``, ``S.depth``, ``S.parents``,
    ``S.goals`` and ``S.expanded`` exactly as :meth:`~.bfs.Search.run` does.
    """
    T, model, kern = S.T, S.model, _kernel()
    limit = model.time_limit
    left, right = T.sides[1], T.sides[-1]
    K_side = np.array([left.K, right.K], dtype=np.int64)
    nnext = np.array([len(left.angles), len(right.angles)], dtype=np.int64)
    base_side = np.array([0, len(left.angles)], dtype=np.int64)
    side_of = np.where(T.sigma > 0, 0, 1).astype(np.int64)
    kmax, nmax = int(max(K_side.max(initial=0), 1)), int(max(nnext.max(initial=0), 1))
    depth_name = [0]

    def check():
        if limit is not None and time.perf_counter() - S._clock > limit:
            raise S.limit_error(depth_name[0])

    tables = _Tables(T, kmax, nmax, check)
    minw = np.full((max(len(T.angles), 1), kmax), NO_ARC, dtype=np.int64)
    stamp = np.full(kmax * kmax if S.rule1 else 1, -1, dtype=np.int64)
    # the roots: the full set as K' cut arcs per first fence (no cut arc contains another)
    roots = [gi for gi in range(len(T.angles)) if not (S.rule1 and T.local(gi) > 0)]
    cap = max(1024, sum(int(T.side_of(g).K) for g in roots) * 2)
    arrays = {k: np.zeros(cap, dtype=np.int64) for k in ("gi", "lo", "w", "par")}
    n = 0
    for gi in roots:
        check()
        K = T.side_of(gi).K
        ks = np.arange(K)
        sl = slice(n, n + K)
        arrays["gi"][sl], arrays["lo"][sl], arrays["w"][sl], arrays["par"][sl] = gi, (ks + 1) % K, K - 1, -1
        minw[gi, (ks + 1) % K] = K - 1
        n += K
    levels = [0, n]
    goal = int(np.argmin(arrays["w"][:n])) if n and arrays["w"][:n].min() == 0 else -1
    expanded, depth = 0, 1
    depth_name[0] = depth
    while levels[-1] > levels[-2] and goal < 0 and depth < model.max_fences:
        node, stop = levels[-2], levels[-1]
        while node < stop and goal < 0:
            chunk = max(1, min(4096, int(4e6 // (nmax * kmax))))
            end = min(stop, node + chunk)
            tables.ensure(arrays["gi"][node:end])
            check()
            need = n + (end - node) * nmax
            if need > len(arrays["gi"]):
                for k, a in arrays.items():
                    arrays[k] = np.concatenate([a, np.zeros(max(need, 2 * len(a)) - len(a), dtype=np.int64)])
            a = arrays
            nxt, n, goal = kern(node, end, a["gi"], a["lo"], a["w"], a["par"], n, side_of, K_side, base_side,
                                nnext, tables.slot_of, tables.f_lo, tables.f_hi, minw, stamp, S.rule1)
            expanded += nxt - node
            node = nxt
        levels.append(n)
        depth += 1
        depth_name[0] = depth
    _fill(S, arrays, n, levels, goal, expanded)


def _fill(S, arrays, n: int, levels, goal: int, expanded: int) -> None:
    S.gi = arrays["gi"][:n].tolist()
    S.lo = arrays["lo"][:n].tolist()
    S.w = arrays["w"][:n].tolist()
    S.mask = [0] * n
    depth = np.zeros(n, dtype=np.int64)
    for d, (a, b) in enumerate(zip(levels, levels[1:]), start=1):
        depth[a:b] = d
    S.depth = depth.tolist()
    S.parents = [[p] if p >= 0 else [] for p in arrays["par"][:n].tolist()]
    S.goals = np.flatnonzero(arrays["w"][:n] == 0).tolist() if goal >= 0 else []
    S.expanded = expanded
