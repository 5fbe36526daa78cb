"""The cells of one transition of the continuous chain search, and the magnitudes through them.

A cell is an interval of the sum ``x_i + x_{i+1}`` (or of the next magnitude ``x_{i+1}``)
between critical values, in which the image of a state is constant; the expanders of
:mod:`feeder_opt.search.chain_steps` find the critical values and :mod:`feeder_opt.search.chain`
runs the search. :func:`cells` cuts a window into cells (kept as arrays, :class:`Cells`),
:func:`reach` gives per cell of sums the next magnitudes ``(C - U) & R``, :func:`pairs` meets
such a set with the cells of the next magnitude, and a :class:`Step` is the cell a transition
went through. Ends are ``(value, e)`` pairs with the openness codes of :mod:`.intervals`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import tol
from . import intervals as iv

__all__ = ["Step", "Cells", "cells", "reach", "pairs"]


@dataclass(frozen=True)
class Step:
    """The cell of one transition: ``x_i`` in ``x``, ``x_i + x_{i+1}`` in ``s``, ``x_{i+1}`` in ``y``.

    ``s`` is cell ``i`` of ``sc``, ``y`` cell ``j`` of ``yc`` (None: no bound), built on demand.
    """

    x: tuple
    sc: Cells
    i: int
    yc: Cells | None = None
    j: int = 0

    @property
    def s(self) -> tuple:
        """The interval of the sum ``x_i + x_{i+1}``."""
        return self.sc.ival(self.i)

    @property
    def y(self) -> tuple:
        """The interval of the next magnitude ``x_{i+1}`` (all of it when unbounded)."""
        return iv.FULL if self.yc is None else self.yc.ival(self.j)

    @property
    def band(self) -> bool:
        """Whether a cell has zero width (within 1e-9 of a critical value)."""
        return bool(self.sc.band[self.i] or (self.yc is not None and self.yc.band[self.j]))


@dataclass(frozen=True)
class Cells:
    """Cells as arrays: ends ``(lo, lo_e)`` and ``(hi, hi_e)`` (see :mod:`.intervals`), a point inside, bands."""

    lo: np.ndarray
    lo_e: np.ndarray
    hi: np.ndarray
    hi_e: np.ndarray
    rep: np.ndarray
    band: np.ndarray

    def __len__(self) -> int:
        return len(self.rep)

    def ival(self, i: int) -> tuple:
        """Cell ``i`` as an interval ``((lo, lo_e), (hi, hi_e))``.

        Parameters
        ----------
        i : int
            The cell's index.

        Returns
        -------
        tuple
            ``((lo, lo_e), (hi, hi_e))``: the ends in degrees with their openness codes (:mod:`.intervals`).
        """
        return (float(self.lo[i]), int(self.lo_e[i])), (float(self.hi[i]), int(self.hi_e[i]))


def _lexmax(v1, e1, v2, e2):
    first = (v1 > v2) | ((v1 == v2) & (e1 >= e2))
    return np.where(first, v1, v2), np.where(first, e1, e2)


def _lexmin(v1, e1, v2, e2):
    first = (v1 < v2) | ((v1 == v2) & (e1 <= e2))
    return np.where(first, v1, v2), np.where(first, e1, e2)


def _nonempty(lo, lo_e, hi, hi_e):
    return (lo < hi) | ((lo == hi) & (lo_e <= hi_e))


def _clip(lo, lo_e, hi, hi_e, window):
    (a, ae), (b, be) = window
    lo, lo_e = _lexmax(lo, lo_e, a, ae)
    hi, hi_e = _lexmin(hi, hi_e, b, be)
    return lo, lo_e, hi, hi_e


def cells(crit: np.ndarray, window: tuple, bands: bool) -> Cells:
    """The cells of ``window`` cut by ``crit``.

    Every critical value ``c`` is the closed band ``[c - 1e-9, c + 1e-9]`` (docs/model.md,
    section 2): a normal that close to a breakpoint goes both ways. The open gaps between
    bands are the cells; with ``bands`` the bands (and the pieces of overlapping ones) are
    cells too.

    Parameters
    ----------
    crit : ndarray
        Critical values (any order; those outside the window are ignored).
    window : interval
        Where the cells are wanted.
    bands : bool
        Whether to return the bands as cells too.

    Returns
    -------
    Cells
        In increasing order.

    Examples
    --------
    >>> c = cells(np.array([1.0]), iv.ival(0, 2), False)
    >>> [iv.show((c.ival(i),)) for i in range(len(c))]
    ['[0, 1)', '(1, 2]']
    """
    (a, _), (b, _) = window
    tl = tol.angle_deg
    c = np.unique(crit[(crit >= a - tl) & (crit <= b + tl)])
    e = np.unique(np.concatenate([c - tl, c + tl]))
    m = len(e)
    n = 2 * m + 1  # gap, point, gap, ..., point, gap
    lo, hi = np.empty(n), np.empty(n)
    lo_e, hi_e = np.ones(n, dtype=np.int64), -np.ones(n, dtype=np.int64)
    lo[0::2] = np.concatenate([[-np.inf], e])
    hi[0::2] = np.concatenate([e, [np.inf]])
    lo[1::2] = hi[1::2] = e
    lo_e[1::2] = hi_e[1::2] = 0
    lo, lo_e, hi, hi_e = _clip(lo, lo_e, hi, hi_e, window)
    keep = _nonempty(lo, lo_e, hi, hi_e)
    lo, lo_e, hi, hi_e = lo[keep], lo_e[keep], hi[keep], hi_e[keep]
    rep = (lo + hi) / 2
    status = np.searchsorted(c, rep - tl, "left") * (len(c) + 1) + np.searchsorted(c, rep + tl, "right")
    band = status % (len(c) + 1) != status // (len(c) + 1)
    if not bands:
        lo, lo_e, hi, hi_e, status, band = lo[~band], lo_e[~band], hi[~band], hi_e[~band], status[~band], band[~band]
    first = np.ones(len(status), dtype=bool)
    first[1:] = status[1:] != status[:-1]  # the same critical values within reach: one cell
    last = np.roll(first, -1)
    if len(last):
        last[-1] = True
    lo, lo_e, hi, hi_e = lo[first], lo_e[first], hi[last], hi_e[last]
    return Cells(lo, lo_e, hi, hi_e, (lo + hi) / 2, band[first])


def reach(C: Cells, U, R) -> list:
    """Per cell ``C_j`` of sums, the next magnitudes ``(C_j - U) & R``.

    Parameters
    ----------
    C : Cells
        Cells of ``x_i + x_{i+1}``.
    U : tuple of interval
        The magnitudes ``x_i``.
    R : interval
        The range of ``x_{i+1}``.

    Returns
    -------
    list of tuple
        One set (possibly empty) per cell.
    """
    out: list[list] = [[] for _ in range(len(C))]
    for (ul, ule), (uh, uhe) in U:
        lo, lo_e = C.lo - uh, np.clip(C.lo_e - uhe, -1, 1)
        hi, hi_e = C.hi - ul, np.clip(C.hi_e - ule, -1, 1)
        lo, lo_e, hi, hi_e = _clip(lo, lo_e, hi, hi_e, R)
        for j in np.flatnonzero(_nonempty(lo, lo_e, hi, hi_e)).tolist():
            out[j].append(((float(lo[j]), int(lo_e[j])), (float(hi[j]), int(hi_e[j]))))
    return [tuple(o) if len(o) < 2 else iv.union(o) for o in out]


def pairs(pre, yc: Cells):
    """Every cell ``j`` of next magnitudes that meets the set ``pre``, with ``pre & yc_j``.

    Parameters
    ----------
    pre : tuple of interval
        A set of next magnitudes ``x_{i+1}`` (one entry of :func:`reach`).
    yc : Cells
        Cells of the next magnitude ``x_{i+1}``.

    Returns
    -------
    js : list of int
        The cells of ``yc`` that meet ``pre``, in increasing order.
    sets : list of tuple of interval
        Per cell in ``js``, the set ``pre & yc_j``.
    """
    got: dict = {}
    for (pl, ple), (ph, phe) in pre:
        lo, lo_e = _lexmax(yc.lo, yc.lo_e, pl, ple)
        hi, hi_e = _lexmin(yc.hi, yc.hi_e, ph, phe)
        hit = np.flatnonzero(_nonempty(lo, lo_e, hi, hi_e))
        for j, a, ae, b, be in zip(hit.tolist(), lo[hit].tolist(), lo_e[hit].tolist(), hi[hit].tolist(),
                                   hi_e[hit].tolist(), strict=True):
            got.setdefault(j, []).append(((a, ae), (b, be)))
    js = sorted(got)
    return js, [tuple(got[j]) if len(got[j]) == 1 else iv.union(got[j]) for j in js]
