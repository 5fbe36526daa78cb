"""One transition of the continuous chain search (:mod:`feeder_opt.search.chain`).

An expander knows the states of one exit model and, for a state ``S`` reached with last
magnitudes ``U``, yields every child state with the exact set of next magnitudes that
reach it and the cell (a :class:`Step`) it went through.

* ``fence``: states are lifted arcs of classes, as in :mod:`feeder_opt.search.bfs`
  (exact: every exit is clean). The image of an arc depends on its two end edges and on
  ``s = x_i + x_{i+1}`` only, so the cells are those of ``s`` between the critical sums of
  the two ends.
* ``band``: states are explicit sets of classes (an unclean exit makes arcs inexact). The
  ``F`` end of every member moves with ``s``, its ``B`` end with ``x_{i+1}``; the cells are
  pairs of an ``s``-cell and an ``x_{i+1}``-cell, and every member must exit cleanly
  (``x_i`` at least the members' largest threshold; an unclean exit sends the part
  anywhere, a full set, which the first fence already reaches).

The cells and the interval arithmetic on them (:class:`Step`, :class:`Cells`, :func:`cells`,
:func:`reach`) are in :mod:`feeder_opt.search.chain_cells`; they are imported here too.
"""

from __future__ import annotations

import numpy as np

from ..constants import tol
from ..mechanics.exits import clean_threshold
from ..mechanics.push import friction_angle, push_function
from . import intervals as iv
from .bfs import _bits
from .chain_cells import Cells, Step, cells, pairs, reach
from .tables import Transitions

__all__ = ["Step", "Cells", "expander", "cells", "reach"]


def _crit(etas, sigma: int, bp, shift: float) -> np.ndarray:
    """Values ``v`` with ``eta + sigma (v + shift)`` on a breakpoint, for every ``eta``, over three turns."""
    v = np.mod(sigma * (np.asarray(bp)[None, :] - np.asarray(etas)[:, None]) - shift, 360.0).ravel()
    return np.concatenate([v - 360.0, v, v + 360.0])


class _Expander:
    def __init__(self, part, model, bands: bool):
        self.part, self.model, self.bands = part, model, bands
        self.pf = {s: push_function(part, s, model.friction) for s in (1, -1)}
        phi = friction_angle(model.friction)
        lo, lo_open = (model.angle_min, False) if model.angle_min > phi else (phi, True)
        self.range_ival = iv.ival(lo, model.angle_max, lo_open=lo_open)
        self.range_set = iv.union([self.range_ival])

    def sides(self) -> list:
        return [s for s in (1, -1) if self.range_set and self.pf[s].n_stable]

    def window(self, U) -> tuple:
        r = self.range_ival
        return iv.ival(U[0][0][0] + r[0][0], U[-1][1][0] + r[1][0])


class FenceArcs(_Expander):
    """``fence``: lifted arcs ``(sigma, lo, w)`` of classes of the last fence's side."""

    def roots(self) -> list:
        """The first fence's states: on each usable side, the full set as its ``K'`` cut arcs.

        Returns
        -------
        list of tuple
            Keys ``(sigma, lo, w)``: side, lowest class and width (classes minus one).
        """
        out = []
        for s in self.sides():
            K = self.pf[s].n_classes
            out += [(s, (k + 1) % K, K - 1) for k in range(K)]
        return out

    @staticmethod
    def is_goal(key) -> bool:
        """Whether the state ``key`` holds a single class.

        Parameters
        ----------
        key : tuple
            ``(sigma, lo, w)``.

        Returns
        -------
        bool
            True for ``w == 0``.
        """
        return key[2] == 0

    @staticmethod
    def size(key) -> int:
        """How large the state ``key`` is: children are added smallest first, so smaller sets may dominate.

        Parameters
        ----------
        key : tuple
            ``(sigma, lo, w)``.

        Returns
        -------
        int
            The arc's width ``w`` (classes minus one).
        """
        return key[2]

    @staticmethod
    def code(key):
        """The state's code in the dominance tables of :mod:`.chain`.

        Parameters
        ----------
        key : tuple
            ``(sigma, lo, w)``.

        Returns
        -------
        tuple of int
            ``(lo, w)``.
        """
        return key[1], key[2]

    def contained(self, key, codes: np.ndarray) -> np.ndarray:
        """Which stored arcs ``codes[:, 0] .. + codes[:, 1]`` of ``key``'s side lie inside ``key``'s arc.

        Parameters
        ----------
        key : tuple
            ``(sigma, lo, w)``.
        codes : numpy.ndarray
            Stored codes ``(lo, w)`` of states of the same side, shape ``(n, 2)``.

        Returns
        -------
        numpy.ndarray of bool
            Per stored state: True when its arc lies inside ``key``'s (cyclically).
        """
        sigma, lo, w = key
        d = (codes[:, 0] - lo) % self.pf[sigma].n_classes
        return d + codes[:, 1] <= w

    def children(self, key, U):
        """Every child of the state ``key`` reached with last magnitudes ``U``.

        Parameters
        ----------
        key : tuple
            ``(sigma, lo, w)``.
        U : tuple of interval
            The magnitudes ``x_i`` (degrees) that reach ``key``.

        Yields
        ------
        child : tuple
            The next side's arc ``(-sigma, lo, w)`` (never the full set).
        magnitudes : tuple of interval
            The exact set of next magnitudes ``x_{i+1}`` that give it through this cell.
        step : Step
            The cell of ``x_i + x_{i+1}`` it went through.
        """
        sigma, lo, w = key
        here, there = self.pf[sigma], self.pf[-sigma]
        if there.tumbles:
            return
        Kn = there.n_classes
        ends = here.eta_lifted(np.array([lo, lo + w]))
        cs = cells(_crit(ends, sigma, there.bp[:-1], 0.0), self.window(U), self.bands)
        if not len(cs):
            return
        a = there.index(ends[0] + sigma * cs.rep)[0]
        b = there.index(ends[1] + sigma * cs.rep)[1]
        ok = (b - a) < Kn
        ys_all = reach(cs, U, self.range_ival)
        for j in np.flatnonzero(ok).tolist():
            if ys_all[j]:
                yield (-sigma, int(a[j]) % Kn, int(b[j] - a[j])), ys_all[j], Step(iv.FULL, cs, j)


class BandSets(_Expander):
    """``band``: explicit sets ``(sigma, mask)`` of classes of the last fence's side."""

    def __init__(self, part, model, bands: bool):
        super().__init__(part, model, bands)
        self.need = {s: clean_threshold(part, pf)[:pf.n_classes] if pf.n_stable else np.zeros(0)
                     for s, pf in self.pf.items()}

    def roots(self) -> list:
        """The first fence's states: on each usable side, the full set of classes.

        Returns
        -------
        list of tuple
            Keys ``(sigma, mask)``: side and class bitmask.
        """
        return [(s, (1 << self.pf[s].n_classes) - 1) for s in self.sides()]

    @staticmethod
    def is_goal(key) -> bool:
        """Whether the state ``key`` holds a single class.

        Parameters
        ----------
        key : tuple
            ``(sigma, mask)``.

        Returns
        -------
        bool
            True when ``mask`` has at most one bit set.
        """
        return key[1] & (key[1] - 1) == 0

    @staticmethod
    def size(key) -> int:
        """How large the state ``key`` is: children are added smallest first, so smaller sets may dominate.

        Parameters
        ----------
        key : tuple
            ``(sigma, mask)``.

        Returns
        -------
        int
            The number of classes in ``mask``.
        """
        return bin(key[1]).count("1")

    def code(self, key):
        """The state's code in the dominance tables of :mod:`.chain`.

        Parameters
        ----------
        key : tuple
            ``(sigma, mask)``.

        Returns
        -------
        tuple of int or None
            ``(mask, 0)``, or None past 62 classes (no int64 code).
        """
        return (key[1], 0) if self.pf[key[0]].n_classes <= 62 else None  # int64 masks only

    @staticmethod
    def contained(key, codes: np.ndarray) -> np.ndarray:
        """Which stored sets ``codes[:, 0]`` (bitmasks) of ``key``'s side lie inside ``key``'s set.

        Parameters
        ----------
        key : tuple
            ``(sigma, mask)``.
        codes : numpy.ndarray
            Stored codes ``(mask, 0)`` of states of the same side, shape ``(n, 2)``.

        Returns
        -------
        numpy.ndarray of bool
            Per stored state: True when its set is a subset of ``key``'s.
        """
        return (codes[:, 0] & ~np.int64(key[1])) == 0

    def children(self, key, U):
        """Every child of the state ``key`` reached with last magnitudes ``U``.

        Only magnitudes at which every member exits cleanly are followed.

        Parameters
        ----------
        key : tuple
            ``(sigma, mask)``.
        U : tuple of interval
            The magnitudes ``x_i`` (degrees) that reach ``key``.

        Yields
        ------
        child : tuple
            The next side's set ``(-sigma, mask)`` (never the full set).
        magnitudes : tuple of interval
            The exact set of next magnitudes ``x_{i+1}`` that give it through this cell.
        step : Step
            The cell pair (of ``x_i + x_{i+1}`` and ``x_{i+1}``) it went through.
        """
        sigma, mask = key
        here, there = self.pf[sigma], self.pf[-sigma]
        if there.tumbles:
            return
        ks = _bits(mask)
        X = iv.ival(float(self.need[sigma][ks].max()) - tol.angle_deg, np.inf, hi_open=True)
        Ux = iv.intersect(U, (X,))
        if not Ux:
            return
        etas = here.eta_lifted(np.array(ks))
        bp = there.bp[:-1]
        sc = cells(_crit(etas, sigma, bp, 0.0), self.window(Ux), self.bands)
        yc = cells(_crit(etas, sigma, bp, 90.0), self.range_ival, self.bands)
        if not len(sc) or not len(yc):
            return
        F = there.index(etas[:, None] + sigma * sc.rep[None, :])
        B = there.index(etas[:, None] + sigma * (90.0 + yc.rep)[None, :])
        start, end = (F[0], B[1]) if sigma > 0 else (B[0], F[1])  # lifted runs of every member
        Kn, full = there.n_classes, (1 << there.n_classes) - 1
        for i, pre in enumerate(reach(sc, Ux, self.range_ival)):
            if not pre:
                continue
            js, yss = pairs(pre, yc)
            if not js:
                continue
            f_lo, f_hi = (start[:, [i]], end[:, js]) if sigma > 0 else (start[:, js], end[:, [i]])
            f_lo, f_hi = np.broadcast_arrays(f_lo, f_hi)
            imgs = np.bitwise_or.reduce(Transitions._build_masks(f_lo, f_hi, Kn), axis=0).tolist()
            for j, ys, img in zip(js, yss, imgs, strict=True):
                if img != full:
                    yield (-sigma, int(img)), ys, Step(X, sc, i, yc, j)


def expander(part, model, bands: bool):
    """The expander of ``model.exit``: arcs under ``fence``, explicit sets under ``band``.

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model (``exit`` ``fence`` or ``band``), as for :func:`feeder_opt.search.chain.chain_search`.
    bands : bool
        Zero-width cells too (see :func:`cells`).

    Returns
    -------
    FenceArcs or BandSets
        The expander: ``FenceArcs`` for ``fence``, ``BandSets`` otherwise.
    """
    return (FenceArcs if model.exit == "fence" else BandSets)(part, model, bands)
