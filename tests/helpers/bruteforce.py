"""An independent brute-force shortest-feeder search over explicit edge sets.

This is the reference the real search (:mod:`feeder_opt.search`) is checked
against. It follows docs/model.md sections 2-4 literally and shares no code with
``feeder_opt.search`` (no transition tables, no arcs, no pruning):

* a state is ``(signed fence angle, set of hull edge indices)``, the set
  ``S_i`` of stable edges a part can rest on after that fence (held as an
  int bitmask over hull edge indices, i.e. a frozenset, for speed);
* the first fence, on either side, at any grid angle, holds every stable edge
  of its side;
* the image of an edge ``eta`` leaving fence ``gamma`` (side ``sigma``) at the
  next fence ``gamma'`` is every stable edge of the next side whose basin (the
  open arc between consecutive breakpoints, widened by 1e-9 degrees at both
  ends: a contact normal on a breakpoint goes both ways) meets the contact
  normals ``nu' = 270 - gamma' - theta`` of the exit orientations ``theta``:

  ====== ==========================================================
  band   the closed arc between theta_F = 270 - gamma - eta and
         theta_B = 270 - sigma*90 - eta
  belt   theta_B
  fence  theta_F
  ====== ==========================================================

* under ``band``, a set with any unclean exit (exterior angle at the trailing
  vertex below ``90 - |gamma|``) goes to every stable edge of the next side;
* the goal is a set that is one edge up to hull symmetry (normals differing
  by a multiple of ``360/s``).

Breadth-first by depth with a visited set of distinct states, nothing else.
Only :func:`feeder_opt.mechanics.push.push_function` (its ``bp``, ``eta`` and
``edges`` arrays) and the hull geometry (``ext``, ``symmetry``) are reused.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
>>> r = brute_force_shortest(rect, mu=0.0, exit="band", angle_min=20, angle_max=70, angle_step=1)
>>> r.length, len(r.fences)
(2, 2)
>>> brute_force_shortest(rect, mu=0.6, exit="fence").length
1
>>> brute_force_shortest(rect, mu=2.5, exit="belt").length is None
True
"""

from __future__ import annotations

import bisect
import math
import time
from dataclasses import dataclass, field

import numpy as np

from feeder_opt.mechanics.push import push_function
import itertools

__all__ = ["BruteForce", "BruteResult", "brute_force_shortest", "grid_magnitudes"]

TOL = 1e-9  # docs/model.md's angle tolerance (degrees)
EXITS = ("band", "belt", "fence")


def grid_magnitudes(angle_min: float, angle_max: float, step: float, mu: float) -> list[float]:
    """``|gamma| = min + i*step <= max``; jamming ones (``<= atan(mu)``) dropped, not shifted."""
    phi = math.degrees(math.atan(mu))
    out, i = [], 0
    while True:
        g = round(angle_min + i * step, 9)
        if g > angle_max + 1e-9:
            return out
        if g > phi:
            out.append(g)
        i += 1


@dataclass
class BruteResult:
    """``length`` is None when no feeder has at most ``max_fences`` fences."""

    length: int | None
    depth_searched: int = 0  # every feeder of at most this many fences was tried
    fences: tuple = ()
    sets: tuple = ()  # S_1 .. S_k of the witness, as sorted hull edge indices
    states: int = 0
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)


class BruteForce:
    """Explicit-set model of one part under one friction and exit model."""

    def __init__(self, part, mu: float, exit: str):
        if exit not in EXITS:
            raise ValueError(f"unknown exit model {exit!r}")
        self.part, self.mu, self.exit = part, float(mu), exit
        geom = part.geometry
        self.m = geom.m
        self.period = 360.0 / geom.symmetry
        self.ext = np.asarray(geom.ext, dtype=float)
        self.side = {}
        self.eta = {}  # hull edge -> normal (both sides agree: the hull's edge normals)
        for sigma in (1, -1):
            pf = push_function(part, sigma, mu)
            edges = [int(e) for e in pf.edges]
            bp = [float(x) for x in pf.bp]
            self.eta.update({e: float(x) for e, x in zip(edges, pf.eta)})
            K = len(edges)
            self.side[sigma] = {
                "edges": edges,
                "eta": {e: float(x) for e, x in zip(edges, pf.eta)},
                # breakpoints over four turns, from bp[0] - 360 to bp[0] + 1080
                "ext_bp": [x + 360.0 * t for t in (-1, 0, 1, 2) for x in bp[:K]] + [bp[0] + 1080.0] if K else [],
                "bits": [1 << e for e in edges],
                "full_mask": sum(1 << e for e in edges),
            }
        self.same = self._symmetry_classes()
        self._img: dict = {}
        self._clean: dict = {}

    # ---------------------------------------------------------------- one fence to the next
    def usable(self, sigma: int) -> bool:
        return bool(self.side[sigma]["edges"])

    def full(self, sigma: int) -> int:
        """Every stable edge of ``sigma``, as a bitmask."""
        return self.side[sigma]["full_mask"]

    def contact_arc(self, eta: float, gamma: float, gamma_next: float) -> tuple[float, float]:
        """Closed arc ``(a, b)``, ``a <= b``, of contact normals at ``gamma_next`` (lifted reals)."""
        sigma = 1.0 if gamma > 0 else -1.0
        theta_f = 270.0 - gamma - eta
        theta_b = 270.0 - sigma * 90.0 - eta
        if self.exit == "fence":
            thetas = (theta_f,)
        elif self.exit == "belt":
            thetas = (theta_b,)
        else:
            thetas = (theta_f, theta_b)
        nus = [270.0 - gamma_next - t for t in thetas]
        return min(nus), max(nus)

    def basins_meeting(self, sigma: int, a: float, b: float) -> int:
        """Stable edges of ``sigma`` (bitmask over hull edge indices) whose basin meets ``[a, b]``.

        Basin ``k`` is the open arc ``(bp[k], bp[k+1])`` widened by 1e-9 degrees at
        both ends (a contact normal on a breakpoint goes both ways).
        """
        s = self.side[sigma]
        ext, K = s["ext_bp"], len(s["edges"])
        if b - a >= 360.0:
            return s["full_mask"]
        t = math.floor((a - ext[K]) / 360.0)
        a, b = a - 360.0 * t, b - 360.0 * t  # bp[0] <= a < bp[0] + 360, b < a + 360
        # extended basin i = (ext[i], ext[i+1]) holds edge edges[i % K]; ext spans 4 turns
        first = bisect.bisect_left(ext, a - TOL) - 1  # least i with ext[i+1] + TOL >= a
        last = bisect.bisect_right(ext, b + TOL) - 1  # greatest i with ext[i] - TOL <= b
        if last - first + 1 >= K:
            return s["full_mask"]
        mask = 0
        for i in range(first, last + 1):
            mask |= s["bits"][i % K]
        return mask

    def edge_image(self, edge: int, gamma: float, gamma_next: float) -> int:
        """Image (bitmask) of one stable edge leaving ``gamma``, at ``gamma_next``."""
        return self.table(gamma, gamma_next)[edge]

    def table(self, gamma: float, gamma_next: float) -> list[int]:
        """Per hull edge, the image bitmask at ``gamma_next`` after ``gamma`` (0 if not stable)."""
        key = (gamma, gamma_next) if self.exit != "belt" else (gamma > 0, gamma_next)
        tbl = self._img.get(key)
        if tbl is None:
            sigma = 1 if gamma > 0 else -1
            tbl = [0] * self.m
            for e, eta in self.side[sigma]["eta"].items():
                a, b = self.contact_arc(eta, gamma, gamma_next)
                tbl[e] = self.basins_meeting(-sigma, a, b)
            self._img[key] = tbl
        return tbl

    def clean(self, edge: int, gamma: float) -> bool:
        """Clean exit: exterior angle at the trailing vertex >= 90 - |gamma| (1e-9 tolerance)."""
        trailing = edge if gamma > 0 else (edge + 1) % self.m
        return bool(self.ext[trailing] >= 90.0 - abs(gamma) - TOL)

    def unclean_mask(self, gamma: float) -> int:
        """Stable edges of ``gamma``'s side whose exit there is unclean (``band`` only; else 0)."""
        u = self._clean.get(gamma)
        if u is None:
            u = 0
            if self.exit == "band":
                for e in self.side[1 if gamma > 0 else -1]["edges"]:
                    if not self.clean(e, gamma):
                        u |= 1 << e
            self._clean[gamma] = u
        return u

    def image(self, edges: int, gamma: float, gamma_next: float) -> int:
        """``S_{i+1}`` from ``S_i = edges`` (bitmask) after fence ``gamma``, at fence ``gamma_next``."""
        if edges & self.unclean_mask(gamma):  # an unclean exit may leave in any orientation
            return self.full(-1 if gamma > 0 else 1)
        tbl = self.table(gamma, gamma_next)
        out = 0
        for e in _members(edges):
            out |= tbl[e]
        return out

    def single(self, edges: int) -> bool:
        """One edge up to hull symmetry: every normal a multiple of ``360/s`` from the first."""
        if not edges:
            return False
        low = (edges & -edges).bit_length() - 1
        return edges & ~self.same[low] == 0

    def _symmetry_classes(self) -> dict:
        """Per stable hull edge, the bitmask of edges whose normals differ by a multiple of ``360/s``."""
        out = {}
        for e, ref in self.eta.items():
            mask = 0
            for f, x in self.eta.items():
                q = (x - ref) / self.period
                if abs(q - round(q)) * self.period <= 1e-6:
                    mask |= 1 << f
            out[e] = mask
        return out

    # ---------------------------------------------------------------- sequences and search
    def masks(self, fences) -> list[int]:
        """``S_1 .. S_k`` of a fence sequence as bitmasks (sides must alternate)."""
        fences = [float(g) for g in fences]
        cur = self.full(1 if fences[0] > 0 else -1)
        out = [cur]
        for g, g2 in itertools.pairwise(fences):
            if (g > 0) == (g2 > 0):
                raise ValueError("fence sides must alternate")
            cur = self.image(cur, g, g2) if cur else 0
            out.append(cur)
        return out

    def sets(self, fences) -> list[frozenset]:
        """``S_1 .. S_k`` of a fence sequence, as frozensets of hull edge indices."""
        return [frozenset(_members(x)) for x in self.masks(fences)]

    def is_feeder(self, fences) -> bool:
        """Whether the fences leave one edge up to symmetry."""
        return self.single(self.masks(fences)[-1])

    def shortest(self, angle_min=20.0, angle_max=70.0, angle_step=1.0, max_fences=12,
                 max_states: int | None = None, truncate: bool = False) -> BruteResult:
        """Breadth-first search by depth over distinct ``(gamma, S)`` states.

        With ``max_states``, stop once more states than that are stored: raise
        RuntimeError, or with ``truncate`` return "none" with ``depth_searched``
        the last depth that was searched completely.
        """
        t0 = time.perf_counter()
        mags = grid_magnitudes(angle_min, angle_max, angle_step, self.mu)
        angles = {sigma: [sigma * g for g in mags] if self.usable(sigma) else [] for sigma in (1, -1)}
        parent: dict = {}
        frontier = []
        for sigma in (1, -1):
            for g in angles[sigma]:
                st = (g, self.full(sigma))
                parent[st] = None
                frontier.append(st)
        depth = 1
        while True:
            for st in frontier:
                if self.single(st[1]):
                    return self._result(depth, st, parent, t0)
            if depth >= max_fences or not frontier:
                return BruteResult(None, max_fences, states=len(parent), seconds=time.perf_counter() - t0)
            nxt = []
            for st in frontier:
                g, edges = st
                full_next = self.full(-1 if g > 0 else 1)
                anywhere = bool(edges & self.unclean_mask(g))
                members = _members(edges)
                for g2 in angles[-1 if g > 0 else 1]:
                    if anywhere:
                        img = full_next
                    else:
                        tbl = self.table(g, g2)
                        img = 0
                        for e in members:
                            img |= tbl[e]
                    child = (g2, img)
                    if child in parent:
                        continue
                    parent[child] = st
                    if self.single(img):
                        return self._result(depth + 1, child, parent, t0)
                    nxt.append(child)
                if max_states is not None and len(parent) > max_states:
                    if truncate:
                        return BruteResult(None, depth, states=len(parent), seconds=time.perf_counter() - t0,
                                           extra={"truncated": True})
                    raise RuntimeError(f"brute force exceeded {max_states} states at depth {depth + 1}")
            frontier = nxt
            depth += 1

    def _result(self, depth, st, parent, t0):
        path = [st]
        while parent[path[-1]] is not None:
            path.append(parent[path[-1]])
        path.reverse()
        return BruteResult(depth, depth, fences=tuple(g for g, _ in path),
                           sets=tuple(tuple(_members(e)) for _, e in path),
                           states=len(parent), seconds=time.perf_counter() - t0)


def _members(mask: int) -> list[int]:
    """Hull edge indices of a bitmask, increasing."""
    out = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return out


def brute_force_shortest(part, *, mu=0.3, exit="band", angle_min=20.0, angle_max=70.0,
                         angle_step=1.0, max_fences=12, max_states=None, truncate=False) -> BruteResult:
    """The shortest grid feeder by exhaustive BFS over explicit edge sets (see :meth:`BruteForce.shortest`)."""
    return BruteForce(part, mu, exit).shortest(angle_min, angle_max, angle_step, max_fences,
                                               max_states, truncate)
