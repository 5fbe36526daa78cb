"""The arc-mode search as a compiled loop, state for state the same as :class:`~.bfs.Search`.

:class:`~.bfs.Search` expands one node at a time with numpy calls; this module
runs the same breadth-first search (same node order, same pruning, same parents,
same goals) as one loop in C over flat arrays, for the common case: arc states
(every exit clean) and the first shortest feeder only (``collect_all=False``).
:class:`~.bfs.Search` keeps the other cases, and is the path taken when no C
compiler is found (or with ``FEEDER_OPT_KERNEL=numpy``); ``tests/test_kernel.py``
checks that both paths keep identical states.

The C source below is compiled once with the system's ``cc`` into
``$FEEDER_OPT_CACHE`` (default ``~/.cache/feeder-opt``; the file name carries a
hash of the source) and loaded with :mod:`ctypes`: a few milliseconds per
process, where importing numba and loading a cached numba function cost
0.5-1.5 s on the 2-core machine, more than most searches.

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
from itertools import pairwise
from pathlib import Path

import numpy as np

__all__ = ["available", "run_arcs", "build_tables", "load_library", "NO_ARC"]

NO_ARC = 2**30  # minw entry: no arc reached from this class yet
_CFLAGS = ("-O2", "-shared", "-fPIC", "-nostdlib", "-fno-stack-protector")
ROOT_CHECK = 65536  # root states between two reads of the clock in set-up


_C_SOURCE = r"""
/* feeder-opt search kernel: Search._expand of arc mode over flat int64 arrays (see kernel.py). */
typedef long long i64;
static inline i64 fmodp(i64 a, i64 b) { i64 r = a % b; return r < 0 ? r + b : r; }
static inline i64 fdivp(i64 a, i64 b) { return (a - fmodp(a, b)) / b; }

void expand(i64 start, i64 stop, i64 *gi_a, i64 *lo_a, i64 *w_a, i64 *par_a, i64 n,
            const i64 *side_of, const i64 *K_side, const i64 *base_side, const i64 *nnext_side,
            const i64 *slot_of, const int *f_lo, const int *f_hi, i64 nmax, i64 kmax,
            i64 *minw, i64 *stamp, i64 rule1, i64 *out)
{
    i64 goal = -1, node;
    for (node = start; node < stop; node++) {
        i64 g = gi_a[node], s = side_of[g], t = 1 - s;
        i64 K = K_side[s], Kn = K_side[t], nn = nnext_side[t];
        if (Kn == 0 || nn == 0) continue;
        const int *tl = f_lo + slot_of[g] * nmax * kmax, *th = f_hi + slot_of[g] * nmax * kmax;
        i64 lo = lo_a[node], hi = lo + w_a[node];
        i64 lo_k = fmodp(lo, K), lo_t = fdivp(lo, K) * Kn, hi_k = fmodp(hi, K), hi_t = fdivp(hi, K) * Kn;
        i64 base = base_side[t];
        for (i64 j = 0; j < nn; j++) {
            i64 c_lo = (i64)tl[j * kmax + lo_k] + lo_t;
            i64 cw = (i64)th[j * kmax + hi_k] + hi_t - c_lo;
            if (cw >= Kn) continue;
            i64 cl = fmodp(c_lo, Kn);
            if (rule1) {  /* equal child arcs: keep the steepest (first) fence */
                i64 key = cl * Kn + cw;
                if (stamp[key] == node) continue;
                stamp[key] = node;
            }
            i64 cg = base + j;
            i64 *row = minw + cg * kmax;
            int dominated = 0;
            for (i64 d = 0; d <= cw; d++) {
                i64 a = cl + d;
                if (a >= Kn) a -= Kn;
                if (row[a] <= cw - d) { dominated = 1; break; }
            }
            if (dominated) continue;
            gi_a[n] = cg; lo_a[n] = cl; w_a[n] = cw; par_a[n] = node;
            if (cw < row[cl]) row[cl] = cw;
            if (cw == 0 && goal < 0) goal = n;
            n++;
        }
        if (goal >= 0) { node++; break; }
    }
    out[0] = node; out[1] = n; out[2] = goal;
}
"""

_lib = None


def _cache_dir() -> Path:
    env = os.environ.get("FEEDER_OPT_CACHE")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "feeder-opt"


def _compile(target: Path, source: str = _C_SOURCE, flags: tuple = _CFLAGS, libs: tuple = ()) -> None:
    """Compile ``source`` into ``target`` (atomically: a temporary file renamed over it)."""
    import contextlib
    import subprocess
    import tempfile

    target.parent.mkdir(parents=True, exist_ok=True)
    fd, src = tempfile.mkstemp(suffix=".c", dir=target.parent)
    with os.fdopen(fd, "w") as f:
        f.write(source)
    tmp = src[:-2] + ".so"
    try:
        subprocess.run([os.environ.get("CC", "cc"), *flags, "-o", tmp, src, *libs], check=True,
                       capture_output=True, timeout=120)
        os.replace(tmp, target)
    finally:
        for leftover in (src, tmp):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(leftover)


def load_library(name: str, source: str, flags: tuple, libs: tuple = ()):
    """``source`` compiled with ``cc`` and loaded with :mod:`ctypes`, or None.

    Built once into the cache directory (``$FEEDER_OPT_CACHE``, default
    ``~/.cache/feeder-opt``) under ``NAME-HASH.so``, the hash taken over the
    source, the flags and ``libs`` (put anything the binary depends on there).
    None when ``FEEDER_OPT_KERNEL=numpy``, without a C compiler or without a
    writable cache: callers keep their Python path.

    Parameters
    ----------
    name : str
        Prefix of the cached file name.
    source : str
        C source.
    flags : tuple of str
        Compiler flags (``-shared -fPIC`` among them).
    libs : tuple of str
        Arguments after the source file (libraries to link).

    Returns
    -------
    ctypes.CDLL or None
        The loaded library, or None when it cannot be built or loaded.
    """
    if os.environ.get("FEEDER_OPT_KERNEL", "") == "numpy":
        return None
    import ctypes
    import hashlib
    import subprocess

    digest = hashlib.sha256((source + " ".join(flags) + " ".join(libs)).encode()).hexdigest()[:16]
    target = _cache_dir() / f"{name}-{digest}.so"
    try:
        if not target.exists():
            _compile(target, source, flags, libs)
        return ctypes.CDLL(str(target))
    except (OSError, subprocess.SubprocessError):
        return None  # no C compiler or no writable cache


def _kernel():
    """The compiled ``expand`` (built once per source version, cached on disk), or None."""
    global _lib
    if _lib is None:
        _lib = False
        lib = load_library("search-kernel", _C_SOURCE, _CFLAGS)
        if lib is not None:  # else Search's numpy loop, the same states
            import ctypes

            lib.expand.restype = None
            lib.expand.argtypes = [ctypes.c_int64] * 2 + [ctypes.c_void_p] * 4 + [ctypes.c_int64] + \
                [ctypes.c_void_p] * 7 + [ctypes.c_int64] * 2 + [ctypes.c_void_p] * 2 + [ctypes.c_int64] + \
                [ctypes.c_void_p]
            _lib = lib.expand
    return _lib or None


def available() -> bool:
    """Whether the compiled kernel can run (a C compiler was found once; ``FEEDER_OPT_KERNEL=numpy`` disables it).

    Returns
    -------
    bool
        True when the search runs in the compiled kernel.
    """
    return _kernel() is not None


def build_tables(T, gis) -> tuple[np.ndarray, np.ndarray]:
    """``(F_lo, F_hi)`` of several fence angles of one side at once, shape ``(len(gis), n_next, K')``.

    The same numbers as :meth:`~.tables.Transitions.table` for each angle: the
    contact arcs are computed per angle, their basins in one lookup.

    Parameters
    ----------
    T : Transitions
        The transition tables of the part and model.
    gis : sequence of int
        Global fence-angle numbers, all of one side.

    Returns
    -------
    F_lo, F_hi : numpy.ndarray of int64
        Lowest and highest lifted next-side class index, shape ``(len(gis), n_next, K')``.
    """
    from .tables import Transitions

    if type(T)._build is not Transitions._build:  # tables of their own (robust_tables): theirs, angle by angle
        pairs = [T.table(int(gi)) for gi in gis]
        return np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs])
    los, his = [], []
    for gi in gis:  # the arcs of Transitions._arcs (one home: the outline tolerance's spread included)
        _, there, lo, hi = T._arcs(gi)
        los.append(lo)
        his.append(hi)
    return there.pf.index(np.stack(los))[0], there.pf.index(np.stack(his))[1]


class _Tables:
    """Transition tables packed for the kernel, built on demand in batches, with time checks."""

    def __init__(self, T, kmax: int, nmax: int, check):
        self.T, self.check = T, check
        self.belt = T.model.exit == "belt"
        self.slot_of = np.full(len(T.angles), -1, dtype=np.int64)
        self.f_lo = np.zeros((0, nmax, kmax), dtype=np.int32)  # lifted indices stay below 2**31
        self.f_hi = np.zeros_like(self.f_lo)
        self.used = 0

    def _grow(self, need: int) -> None:
        if need <= len(self.f_lo):
            return
        cap = max(need, 2 * len(self.f_lo), 4)
        for name in ("f_lo", "f_hi"):
            old = getattr(self, name)
            new = np.zeros((cap,) + old.shape[1:], dtype=np.int32)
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

    Parameters
    ----------
    S : Search
        A set-up search in arc mode.

    Returns
    -------
    None
        The results are left on ``S``.

    Raises
    ------
    SearchLimitError
        The model's time limit ran out.
    """
    run = _Run(S)
    n = run.roots()
    levels = [0, n]
    goal = int(np.argmin(run.arrays["w"][:n])) if n and run.arrays["w"][:n].min() == 0 else -1
    expanded, depth = 0, 1
    while levels[-1] > levels[-2] and goal < 0 and depth < S.model.max_fences:
        run.depth = depth
        node, stop = levels[-2], levels[-1]
        while node < stop and goal < 0:
            nxt, n, goal = run.expand(node, min(stop, node + run.chunk), n)
            expanded += nxt - node
            node = nxt
        levels.append(n)
        depth += 1
    _fill(S, run.arrays, n, levels, goal, expanded)


class _Run:
    """The flat arrays of one kernel run, and the calls that fill them."""

    def __init__(self, S):
        T = S.T
        self.S, self.T, self.kern, self.depth = S, T, _kernel(), 0
        left, right = T.sides[1], T.sides[-1]
        self.K_side = np.array([left.K, right.K], dtype=np.int64)
        self.nnext = np.array([len(left.angles), len(right.angles)], dtype=np.int64)
        self.base_side = np.array([0, len(left.angles)], dtype=np.int64)
        self.side_of = np.where(T.sigma > 0, 0, 1).astype(np.int64)
        self.kmax = int(max(self.K_side.max(initial=0), 1))
        self.nmax = int(max(self.nnext.max(initial=0), 1))
        self.chunk = max(1, min(4096, int(4e6 // (self.nmax * self.kmax))))  # nodes between two clock reads
        self.tables = _Tables(T, self.kmax, self.nmax, self.check)
        self.out = np.zeros(3, dtype=np.int64)
        self.minw = np.full((max(len(T.angles), 1), self.kmax), NO_ARC, dtype=np.int64)
        self.stamp = np.full(self.kmax * self.kmax if S.rule1 else 1, -1, dtype=np.int64)
        self.roots_gi = [gi for gi in range(len(T.angles)) if not (S.rule1 and T.local(gi) > 0)]
        cap = max(1024, sum(int(T.side_of(g).K) for g in self.roots_gi) * 2)
        self.arrays = {k: np.zeros(cap, dtype=np.int64) for k in ("gi", "lo", "w", "par")}

    def check(self) -> None:
        limit = self.S.model.time_limit
        if limit is not None and time.perf_counter() - self.S._clock > limit:
            raise self.S.limit_error(self.depth)

    def roots(self) -> int:
        """The full set as its K' cut arcs after every first fence (no cut arc contains another)."""
        a, n, since = self.arrays, 0, 0
        for gi in self.roots_gi:
            if since >= ROOT_CHECK:  # the clock every ROOT_CHECK root states (a trivial part never waits on it)
                self.check()
                since = 0
            K = self.T.side_of(gi).K
            since += K
            ks = (np.arange(K) + 1) % K
            a["gi"][n:n + K], a["lo"][n:n + K], a["w"][n:n + K], a["par"][n:n + K] = gi, ks, K - 1, -1
            self.minw[gi, ks] = K - 1
            n += K
        return n

    def expand(self, node: int, end: int, n: int):
        """Expand nodes ``node..end-1`` in the kernel: (next node, states, first goal or -1)."""
        self.tables.ensure(self.arrays["gi"][node:end])
        self.check()
        need = n + (end - node) * self.nmax
        if need > len(self.arrays["gi"]):
            for k, v in self.arrays.items():
                self.arrays[k] = np.concatenate([v, np.zeros(max(need, 2 * len(v)) - len(v), dtype=np.int64)])
        a, t = self.arrays, self.tables
        ptr = [x.ctypes.data for x in (a["gi"], a["lo"], a["w"], a["par"])]
        rest = [x.ctypes.data for x in (self.side_of, self.K_side, self.base_side, self.nnext, t.slot_of, t.f_lo,
                                        t.f_hi)]
        self.kern(node, end, *ptr, n, *rest, self.nmax, self.kmax, self.minw.ctypes.data, self.stamp.ctypes.data,
                  int(self.S.rule1), self.out.ctypes.data)
        return tuple(int(v) for v in self.out)


def _fill(S, arrays, n: int, levels, goal: int, expanded: int) -> None:
    S.gi = arrays["gi"][:n].tolist()
    S.lo = arrays["lo"][:n].tolist()
    S.w = arrays["w"][:n].tolist()
    S.mask = [0] * n
    depth = np.zeros(n, dtype=np.int64)
    for d, (a, b) in enumerate(pairwise(levels), start=1):
        depth[a:b] = d
    S.depth = depth.tolist()
    S.parents = [[p] if p >= 0 else [] for p in arrays["par"][:n].tolist()]
    S.goals = np.flatnonzero(arrays["w"][:n] == 0).tolist() if goal >= 0 else []
    S.expanded = expanded
