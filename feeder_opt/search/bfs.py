"""Breadth-first search for the shortest feeder over orientation-set states.

A state is (last fence angle, set of stable edges still possible). Two
representations, both exact (docs/model.md section 5):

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
from collections.abc import Iterator
from itertools import count
from typing import Any

import numpy as np

from ..errors import SearchLimitError
from .explored import first_parent_path
from .kernel import NO_ARC, ROOT_CHECK, available, run_arcs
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
    """One run of the search; nodes are kept in flat lists (``parents`` per node).

    Arc mode keeps, per fence angle, ``minw[gi, a]``: the narrowest arc reached
    that starts at class ``a``; rule 2 is then ``O(w)`` per child and the table
    ``O(|G| K')`` (:mod:`.kernel` explains the test). ``kernel="numpy"`` keeps
    this class's own loop; by default arc mode without ``collect_all`` runs in
    the compiled loop of :mod:`.kernel` when it is available (the same states).
    """

    def __init__(self, T: Transitions, *, collect_all: bool = False, kernel: str | None = None):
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
        kmax = max([s.K for s in T.sides.values()] + [1])
        self.kernel = kernel
        # arc mode: minw[gi, a], the narrowest arc of angle gi's side (K' <= kmax) reached from class a
        self._dom: Any = np.full((len(T.angles), kmax), NO_ARC, dtype=np.int64) if not self.explicit else None
        self._snapshot: Any = self._dom  # Any: an int64 array in arc mode, None in set mode (never indexed there)
        self._sets: dict = {}  # set mode: gi -> list of (depth, mask)
        self._same: dict = {}  # collect mode: exact duplicates at the current depth
        self._clock = time.perf_counter()

    # ------------------------------------------------------------------ state store
    def _mark(self, gi: int, lo: int, w: int) -> None:
        """Record the arc ``[lo, lo + w]`` of angle ``gi`` for rule 2."""
        if w < self._dom[gi, lo]:
            self._dom[gi, lo] = w

    def _fresh(self, cgi, cl, cw, K: int) -> np.ndarray:
        """Per child arc ``[cl, cl + cw]`` of angle ``cgi``: contains no arc of the snapshot."""
        if len(cgi) == 0:
            return np.zeros(0, dtype=bool)
        d = np.arange(int(cw.max()) + 1)[None, :]
        held = self._snapshot[cgi[:, None], (cl[:, None] + d) % K] <= cw[:, None] - d
        return ~(held & (d <= cw[:, None])).any(axis=1)

    def _dominated_set(self, gi: int, mask: int, depth: int) -> bool:
        for d, a in self._sets.get(gi, ()):
            if (d < depth or not self.collect_all) and a & ~mask == 0:
                return True
        return False

    def _add(self, gi: int, lo: int, w: int, mask: int, depth: int, parent: int | None,
             checked: bool = False) -> None:
        """Keep a new state unless rule 2 drops it (``checked``: arc dominance already tested)."""
        key = (gi, lo, w, mask)
        if self.collect_all and key in self._same:
            n = self._same[key]
            if parent is not None and parent not in self.parents[n]:
                self.parents[n].append(parent)
            return
        if self.explicit:
            if self._dominated_set(gi, mask, depth):
                return
        elif not checked and not self._fresh(np.array([gi]), np.array([lo]), np.array([w]),
                                             self.T.side_of(gi).K)[0]:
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
            self._mark(gi, lo, w)
        if self._is_goal(n):
            self.goals.append(n)

    def _is_goal(self, n: int) -> bool:
        if self.explicit:
            m = self.mask[n]
            return m != 0 and m & (m - 1) == 0
        return self.w[n] == 0

    # ------------------------------------------------------------------ expansion
    def _expand(self, n: int, depth: int) -> None:
        """Add the children of node ``n`` (rules 1 and 2 applied)."""
        gi = self.gi[n]
        here = self.T.side_of(gi)
        there = self.T.sides[-here.sigma]
        if not there.usable:
            return
        base = self.T.offset[there.sigma]
        if self.explicit:
            for child in self._children_sets(n, gi, here, there, base):
                self._add(*child, depth, n)
            return
        f_lo, f_hi = self.T.table(gi)
        K, Kn = here.K, there.K
        lo, hi = self.lo[n], self.lo[n] + self.w[n]
        c_lo = f_lo[:, lo % K] + (lo // K) * Kn
        c_hi = f_hi[:, hi % K] + (hi // K) * Kn
        width = c_hi - c_lo
        j = np.flatnonzero(width < Kn)
        cl, cw = c_lo[j] % Kn, width[j]
        if self.rule1 and len(j) > 1:  # equal child arcs: keep the steepest (first) fence
            _, first = np.unique(cl * (Kn + 1) + cw, return_index=True)
            first.sort()
            j, cl, cw = j[first], cl[first], cw[first]
        cgi = base + j
        fresh = self._fresh(cgi, cl, cw, Kn)
        for g, a, b in zip(cgi[fresh].tolist(), cl[fresh].tolist(), cw[fresh].tolist(), strict=True):
            self._add(g, a, b, 0, depth, n, checked=True)  # one child per angle: no clash

    def _children_sets(self, n, gi, here, there, base) -> Iterator[tuple[int, int, int, int]]:
        mask = self.mask[n]
        if mask & ~self.T.clean_bits(gi):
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
    def limit_error(self, depth: int) -> SearchLimitError:
        """The time-limit error while exploring ``depth + 1``-fence feeders (0: the first fence's states).

        Parameters
        ----------
        depth : int
            The depth being explored (fences already placed).

        Returns
        -------
        SearchLimitError
            The error to raise, naming the part, the time limit in seconds and the depth reached.
        """
        where = (f"exploring {depth + 1}-fence feeders; none with {depth} or fewer fences" if depth
                 else "setting up the first fence's states")
        return SearchLimitError(f"{self.T.part.label}: search stopped at the time limit "
                                f"({self.model.time_limit:g} s) while {where}")

    def _check_time(self, depth: int) -> None:
        limit = self.model.time_limit
        if limit is not None and time.perf_counter() - self._clock > limit:
            raise self.limit_error(depth)

    def run(self) -> None:
        """Breadth-first to the first depth with a goal (every goal of it with ``collect_all``).

        Returns
        -------
        None
            The goals, nodes and parents are left on the search object.

        Raises
        ------
        SearchLimitError
            The model's time limit ran out.
        """
        if not self.explicit and not self.collect_all and self.kernel != "numpy" and available():
            return run_arcs(self)
        T, limit = self.T, self.model.time_limit
        since = 0
        for gi in range(len(T.angles)):
            if since >= ROOT_CHECK:  # the clock every few thousand root states, as in the kernel
                self._check_time(0)
                since = 0
            side = T.side_of(gi)
            K = side.K
            since += K
            if self.rule1 and T.local(gi) > 0:
                continue  # rule 1 at the root: every first fence holds the full set; the steepest dominates
            if self.explicit:
                self._add(gi, 0, 0, (1 << K) - 1, 1, None)
            else:
                for k in range(K):  # the full set as its K' cut arcs (none contains another)
                    self._add(gi, (k + 1) % K, K - 1, 0, 1, None, checked=True)
        frontier = list(range(len(self.gi)))
        depth = 1
        tick = count()
        while frontier and not self.goals and depth < self.model.max_fences:
            if self.collect_all:
                self._snapshot = self._dom.copy() if self._dom is not None else None
                self._same = {}
            nxt_start = len(self.gi)
            for n in frontier:
                if limit is not None and next(tick) % 64 == 0:
                    self._check_time(depth)
                self.expanded += 1
                self._expand(n, depth + 1)
                if self.goals and not self.collect_all:
                    return
            frontier = list(range(nxt_start, len(self.gi)))
            depth += 1

    @property
    def seconds(self) -> float:
        """Wall time since the search was set up."""
        return time.perf_counter() - self._clock

    def path(self, n: int) -> list[int]:
        """Node ids from the first fence to node ``n`` (first parents).

        Parameters
        ----------
        n : int
            A node id (a goal, usually).

        Returns
        -------
        list of int
            Node ids, one per fence, first fence first.
        """
        return first_parent_path(self.parents, n)

    def all_paths(self, n: int, cap: int):
        """Every path to node ``n`` through the recorded parents, at most ``cap`` of them.

        Parameters
        ----------
        n : int
            A node id (a goal, usually).
        cap : int
            The most paths to return.

        Returns
        -------
        list of list of int
            Node-id paths, first fence first.
        """
        out: list = []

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
