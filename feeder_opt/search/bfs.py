"""Breadth-first search for the shortest feeder over orientation-set states.

A state is (last fence angle, set of stable edges still possible). Two
representations, both exact (MODEL.md section 5):

* **arcs** — a lifted arc ``[lo, lo + w]`` of class indices; the first fence's
  full set enters as all ``K'`` cut arcs. Exact whenever every exit is clean
  (``belt``, ``fence``, and ``band`` when no candidate fence has an unclean exit).
* **sets** — an explicit bitmask of classes, used under ``band`` when an unclean
  exit can occur: the arc would over-approximate the set there, and an unclean
  member sends the part anywhere (such a state is a dead end).

Pruning (Peshkin's rules): (1) among outgoing fences with equal child states,
keep the steepest (``band`` and ``belt`` only); (2) drop a state whose arc
(set) contains the arc (set) of a state already reached after the same fence
angle at no greater depth. A child covering every class is dominated by a
depth-1 state (the full set after a fence at least as steep) and dropped.
"""

from __future__ import annotations

import time
from itertools import count

import numpy as np

from ..errors import SearchLimitError
from .tables import Transitions

__all__ = ["Search"]


def _bits(mask: int) -> list[int]:
    out, k = [], 0
    while mask:
        if mask & 1:
            out.append(k)
        mask >>= 1
        k += 1
    return out


class Search:
    """One run of the search; nodes are kept in flat lists (``parents`` per node)."""

    def __init__(self, T: Transitions, *, collect_all: bool = False):
        self.T, self.model = T, T.model
        self.explicit = self.model.exit == "band" and T.any_unclean
        self.rule1 = self.model.exit in ("band", "belt")
        self.collect_all = collect_all
        self.gi: list[int] = []
        self.lo: list[int] = []
        self.w: list[int] = []
        self.mask: list[int] = []
        self.depth: list[int] = []
        self.parents: list[list[int]] = []
        self.goals: list[int] = []
        self.expanded = 0
        self._minw = {}  # arc mode: gi -> min width per start class
        self._sets = {}  # set mode: gi -> list of (depth, mask)
        self._same = {}  # collect mode: exact duplicates at the current depth
        self._clock = time.perf_counter()

    # ------------------------------------------------------------------ state store
    def _width_store(self, gi: int) -> np.ndarray:
        a = self._minw.get(gi)
        if a is None:
            K = self.T.side_of(gi).K
            a = self._minw[gi] = np.full(K, 1 << 30, dtype=np.int64)
        return a

    def _dominated(self, gi: int, lo: int, w: int, mask: int, depth: int) -> bool:
        if self.explicit:
            for d, a in self._sets.get(gi, ()):
                if (d < depth or not self.collect_all) and a & ~mask == 0:
                    return True
            return False
        store = self._snapshot.get(gi) if self.collect_all else self._minw.get(gi)
        if store is None:
            return False
        K = len(store)
        delta = np.arange(w + 1)
        return bool((store[(lo + delta) % K] <= w - delta).any())

    def _add(self, gi: int, lo: int, w: int, mask: int, depth: int, parent: int | None) -> None:
        key = (gi, lo, w, mask)
        if self.collect_all and key in self._same:
            n = self._same[key]
            if parent is not None and parent not in self.parents[n]:
                self.parents[n].append(parent)
            return
        if self._dominated(gi, lo, w, mask, depth):
            return
        n = len(self.gi)
        self.gi.append(gi)
        self.lo.append(lo)
        self.w.append(w)
        self.mask.append(mask)
        self.depth.append(depth)
        self.parents.append([] if parent is None else [parent])
        if self.collect_all:
            self._same[key] = n
        if self.explicit:
            self._sets.setdefault(gi, []).append((depth, mask))
        else:
            st = self._width_store(gi)
            st[lo] = min(st[lo], w)
        if self._is_goal(n):
            self.goals.append(n)

    def _is_goal(self, n: int) -> bool:
        if self.explicit:
            m = self.mask[n]
            return m != 0 and m & (m - 1) == 0
        return self.w[n] == 0

    # ------------------------------------------------------------------ expansion
    def _children(self, n: int):
        """Yield ``(child_gi, lo, w, mask)`` of node ``n``, Peshkin's rule 1 applied."""
        gi = self.gi[n]
        here = self.T.side_of(gi)
        there = self.T.sides[-here.sigma]
        if not there.usable:
            return
        base = self.T.offset[there.sigma]
        if self.explicit:
            yield from self._children_sets(n, gi, here, there, base)
            return
        f_lo, f_hi = self.T.table(gi)
        K, Kn = here.K, there.K
        lo, hi = self.lo[n], self.lo[n] + self.w[n]
        c_lo = f_lo[:, lo % K] + (lo // K) * Kn
        c_hi = f_hi[:, hi % K] + (hi // K) * Kn
        width = c_hi - c_lo
        seen = set()
        for j in np.flatnonzero(width < Kn):
            cl, cw = int(c_lo[j] % Kn), int(width[j])
            if self.rule1:
                if (cl, cw) in seen:
                    continue
                seen.add((cl, cw))
            yield base + int(j), cl, cw, 0

    def _children_sets(self, n, gi, here, there, base):
        mask = self.mask[n]
        clean_bits = sum(1 << k for k in np.flatnonzero(self.T.clean(gi)))
        if mask & ~clean_bits:
            return  # an unclean member may leave in any orientation: dead end
        table = self.T.masks(gi)
        ks = _bits(mask)
        imgs = np.bitwise_or.reduce(table[:, ks], axis=1) if len(ks) > 1 else table[:, ks[0]]
        full = (1 << there.K) - 1
        seen = set()
        for j, img in enumerate(imgs):
            img = int(img)
            if img == full:
                continue
            if self.rule1:
                if img in seen:
                    continue
                seen.add(img)
            lo = (img & -img).bit_length() - 1
            yield base + j, lo, 0, img

    # ------------------------------------------------------------------ the run
    def run(self) -> None:
        T, limit = self.T, self.model.time_limit
        self._snapshot = {}
        for gi in range(len(T.angles)):
            side = T.side_of(gi)
            K = side.K
            if self.rule1 and T.local(gi) > 0:
                continue  # rule 1 at the root: every first fence holds the full set; the steepest dominates
            if self.explicit:
                self._add(gi, 0, 0, (1 << K) - 1, 1, None)
            else:
                for k in range(K):  # the full set as its K' cut arcs
                    self._add(gi, (k + 1) % K, K - 1, 0, 1, None)
        frontier = list(range(len(self.gi)))
        depth = 1
        tick = count()
        while frontier and not self.goals and depth < self.model.max_fences:
            self._snapshot = {g: a.copy() for g, a in self._minw.items()} if self.collect_all else {}
            self._same = {}
            nxt_start = len(self.gi)
            for n in frontier:
                if limit is not None and next(tick) % 64 == 0 and time.perf_counter() - self._clock > limit:
                    raise SearchLimitError(
                        f"{T.part.label}: search stopped at the time limit ({limit:g} s) while "
                        f"exploring {depth + 1}-fence feeders; none with {depth} or fewer fences")
                self.expanded += 1
                for child in self._children(n):
                    self._add(*child[:3], child[3], depth + 1, n)
                    if self.goals and not self.collect_all:
                        return
            frontier = list(range(nxt_start, len(self.gi)))
            depth += 1

    @property
    def seconds(self) -> float:
        return time.perf_counter() - self._clock

    def path(self, n: int) -> list[int]:
        """Node ids from the first fence to node ``n`` (first parents)."""
        out = [n]
        while self.parents[out[-1]]:
            out.append(self.parents[out[-1]][0])
        return out[::-1]

    def all_paths(self, n: int, cap: int):
        """Every path to node ``n`` through the recorded parents, at most ``cap`` of them."""
        out = []

        def walk(node, suffix):
            if len(out) >= cap:
                return
            if not self.parents[node]:
                out.append([node] + suffix)
                return
            for p in self.parents[node]:
                walk(p, [node] + suffix)

        walk(n, [])
        return out
