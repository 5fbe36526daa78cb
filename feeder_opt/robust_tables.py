"""Transition tables that hold under uncertainty: the search side of robust search.

:class:`RobustTransitions` is :class:`~feeder_opt.search.tables.Transitions`
made pessimistic, so that the exact search of :mod:`feeder_opt.search.bfs`
run on it finds the shortest **grid** design that still leaves one edge when

* every fence is off by up to ``t`` degrees at once (``nu_F`` moves by up to
  ``2t``, it depends on two fences; ``nu_B`` by ``t``),
* the friction is anywhere in ``uncertainty.friction_range`` and the centre of
  mass anywhere in the disk of ``uncertainty.com_radius``: every breakpoint
  ``b_v`` lies in its exact interval (:func:`feeder_opt.robust_polytope._spreads`, the
  same intervals as the class polytope), taken independently (conservative),
* and every fence with its error stays buildable: ``angle_min <= |gamma| - t``,
  ``|gamma| + t <= max_angle``, ``|gamma| - t > atan(mu_hi)``; under ``band``
  every exit stays clean at ``|gamma| - t``.

An arc's image is every basin it can meet: its lower end is indexed with every
breakpoint at the top of its interval, its upper end with every breakpoint at
the bottom. The images only grow, so a design found on these tables is robust
(sound); it need not be the only one.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel
>>> from feeder_opt.search.bfs import Search
>>> from feeder_opt.robust import Uncertainty
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
>>> T = RobustTransitions(rect, FeederModel(exit="belt"), Uncertainty(max_angle=70), 2.0)
>>> float(abs(T.angles).max()), float(abs(T.angles).min())
(68.0, 22.0)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .constants import tol
from .mechanics.exits import clean_threshold
from .mechanics.push import friction_angle
from .robust_polytope import Uncertainty, _bp_vertex, _spreads
from .search.tables import Transitions

__all__ = ["RobustTransitions"]


class RobustTransitions(Transitions):
    """Transitions of ``part`` that hold for every angle error up to ``t`` and the ``uncertainty``."""

    def __init__(self, part, model, uncertainty: Uncertainty, t: float):
        super().__init__(part, model)
        self.unc, self.t = uncertainty, float(t)
        top = model.angle_max if uncertainty.max_angle is None else uncertainty.max_angle
        phi_hi = friction_angle(max(uncertainty.friction_range or (model.friction, model.friction)))
        for sigma, side in self.sides.items():
            mag = np.abs(side.angles)
            keep = ((mag - t >= model.angle_min - tol.angle_deg) & (mag + t <= top + tol.angle_deg)
                    & (mag - t > phi_hi))
            if side.K and model.exit == "band":  # clean even when the fence is t shallower
                need = clean_threshold(part, side.pf)[:side.K]
                clean = (mag[keep] - t)[:, None] >= need[None, :] - tol.angle_deg
            else:
                clean = np.ones((int(keep.sum()), side.K), dtype=bool)
            self.sides[sigma] = replace(side, angles=side.angles[keep], clean=clean)
        left, right = self.sides[1], self.sides[-1]
        self.angles = np.concatenate([left.angles, right.angles])
        self.sigma = np.concatenate([np.ones(len(left.angles), int), -np.ones(len(right.angles), int)])
        self.offset = {1: 0, -1: len(left.angles)}
        self._shifted = {s: self._shift(self.sides[s].pf) for s in (1, -1) if self.sides[s].K}

    def _shift(self, pf):
        """``pf`` with every breakpoint at the top, and at the bottom, of its uncertainty interval."""
        a, down, up = _spreads(self.part, pf.side, pf.mu, self.unc)
        av = a[_bp_vertex(self.part, pf)]
        hi = np.maximum.accumulate(np.append(pf.bp[:-1] + av + down, pf.bp[0] + av[0] + down + 360.0))
        lo = np.maximum.accumulate(np.append(pf.bp[:-1] - av - up, pf.bp[0] - av[0] - up + 360.0))
        return replace(pf, bp=hi), replace(pf, bp=lo)

    def _build(self, gi: int):
        here, there, lo, hi = self._arcs(gi)
        if not there.K:
            zero = np.zeros(lo.shape, dtype=np.int64)
            return zero, zero
        # nu_F = eta + s (x_i + x_next) moves by 2t, nu_B = eta + s (90 + x_next) by t
        w_f, w_b = 2.0 * self.t, self.t
        ex = self.model.exit
        w_lo = w_f if ex == "fence" or (ex == "band" and here.sigma > 0) else w_b
        w_hi = w_f if ex == "fence" or (ex == "band" and here.sigma < 0) else w_b
        top, bottom = self._shifted[there.sigma]
        f_lo = top.index(lo - w_lo)[0]
        f_hi = bottom.index(hi + w_hi)[1]
        return np.asarray(f_lo, dtype=np.int64), np.asarray(f_hi, dtype=np.int64)
