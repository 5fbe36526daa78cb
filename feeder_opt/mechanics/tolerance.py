"""Parts as made: an outline tolerance ``D`` and the push functions that hold for all of it.

Every hull vertex of the part as made may lie anywhere within ``D`` of where it
is drawn, and the centre of mass moves with the outline (or, when the user says
so, anywhere within ``com_radius`` of where it is drawn). Everything is in the
drawing's body frame; only the contact geometry moves.

**The spreads** (each exact for its own quantity, proof in :func:`outline_bounds`):

* the edge normal ``eta_j`` moves by at most ``e_j = asin(2D / l_j)``
  (``l_j`` the edge's length);
* the vertex angle ``psi_i`` seen from the centre of mass moves by at most
  ``a_i = asin((D + R) / rho_i)`` (``R`` the centre of mass's displacement bound);
* the exterior angle at vertex ``i`` by at most ``e_{i-1} + e_i``.

The stability margins of :mod:`feeder_opt.mechanics.push`,
``d_plus[j] = eta_j + sigma*phi - psi_j`` and ``d_minus[j] = psi_{j+1} - eta_j - sigma*phi``,
then lie in ``d_plus[j] +- (e_j + a_j)`` and ``d_minus[j] +- (e_j + a_{j+1})``
(summing the spreads of terms that in truth move together is **conservative**).
An edge is *certainly stable* when both lower ends exceed docs/model.md's 1e-9
degrees, *certainly unstable* when an upper end does not, and *uncertain*
otherwise. The clean-exit threshold of an edge (docs/model.md section 3) uses the
lowest exterior angle at its trailing vertex.

**The set-valued push function** (:class:`TolerantPushFunction`) maps a contact
normal to every edge any part within the tolerance can come to rest on: each
edge that is stable for some outline, with its *outer basin* (from the lowest
position any outline can give the breakpoint below it to the highest position
of the one above, see :func:`_outer_basin`). Its index is a run of consecutive
edges, so the search, the edge sets and the verification of
:mod:`feeder_opt.search` use it unchanged; an edge's exit orientations widen by
its normal's spread ``e_j`` (:meth:`TolerantPushFunction.exit_spread`).

**What is exact, what is conservative.** Exact: each spread alone, and the
outcome of one outline (docs/model.md's rules, walked in :func:`_outer_basin`).
Conservative (a superset of what any outline can do): margins as sums of
spreads, breakpoints moved independently, outer basins as the hull of every
walk's candidates, made monotone by only widening them; the centre of mass's
displacement when it moves with the outline (:func:`centroid_shift_bound`); a
side without a *certainly* stable edge counts as tumbling. Not modelled, so
rejected (:class:`~feeder_opt.errors.InvalidPartError`): tolerances that can
change the hull's vertex set. A symmetric part as made is no longer exactly
symmetric; its edges are still compared up to the drawing's symmetry.


The spreads and the margins' intervals (:func:`outline_bounds`, :func:`margin_intervals`,
:func:`centroid_shift_bound`, :func:`check_outline_tol`) are computed in
:mod:`feeder_opt.mechanics.tolerance_bounds` and imported here.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> quad = make_part([[0, 0], [5, 0], [4, 2], [1, 3]], outline_tol=0.05)
>>> pf = tolerant_push_function(quad, 1, 0.0)
>>> pf.n_stable, pf.uncertain   # three stable edges as drawn, and the knife edge
(4, (0,))
>>> quad.hull[:2].tolist()
[[5.0, 0.0], [4.0, 2.0]]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arrays import readonly as _ro
from ..constants import tol
from ..errors import InvalidArgumentError
from .push import PushFunction, friction_angle, nominal_push_function
from .tolerance_bounds import (OutlineBounds, as_made_cache as _cache, centroid_shift_bound, check_outline_tol,
                               margin_intervals, outline_bounds)

__all__ = ["OutlineBounds", "TolerantPushFunction", "outline_bounds", "centroid_shift_bound",
           "tolerant_push_function", "check_outline_tol", "margin_intervals"]


@dataclass(frozen=True, eq=False)
class TolerantPushFunction(PushFunction):
    """A push function that holds for every outline within the part's tolerance.

    ``edges`` / ``eta`` are every hull edge that is stable for some outline
    (nominal normals); ``lo_end`` / ``hi_end`` their outer basins (lifted,
    non-decreasing): a contact normal ``nu`` may end on edge ``L`` iff
    ``lo_end[L] <= nu <= hi_end[L]`` (1e-9 degrees closed). ``bp`` holds the
    *certain* basin ends, ``hi_end[L-1]`` below basin ``L`` (where it alone is
    possible up to ``lo_end[L+1]``), so :meth:`lower_lifted` and
    :meth:`upper_lifted` bound the contact normals that rest on ``L`` for
    every outline.

    Attributes
    ----------
    lo_end, hi_end : ndarray, shape (K,)
    spread : ndarray, shape (K,)
        The normal's spread ``e_j`` of each of these edges.
    uncertain : tuple of int
        Hull edges whose stability depends on the outline.
    bounds : OutlineBounds
    """

    lo_end: np.ndarray | None = None
    hi_end: np.ndarray | None = None
    spread: np.ndarray | None = None
    uncertain: tuple = ()
    bounds: OutlineBounds | None = None

    def index(self, nu):
        """Lifted runs ``(lo, hi)`` of every edge an outline within the tolerance may rest on.

        Parameters
        ----------
        nu : float or array_like
            Contact normal(s) in degrees, body frame (docs/model.md section 2).

        Returns
        -------
        lo, hi : numpy.ndarray of int
            The lowest and highest lifted stable-edge index some outline may rest on
            (every index between is possible too).

        Raises
        ------
        ValueError
            The part tumbles on this side.
        """
        if self.tumbles:
            raise InvalidArgumentError("the part tumbles on this side: no push function")
        nu = np.asarray(nu, dtype=float)
        K = self.n_stable
        x = nu - tol.angle_deg
        t_hi = np.floor((x - self.hi_end[0]) / 360.0)
        lo = np.searchsorted(self.hi_end, x - 360.0 * t_hi, side="left") + K * t_hi.astype(np.int64)
        y = nu + tol.angle_deg
        t_lo = np.floor((y - self.lo_end[0]) / 360.0)
        hi = np.searchsorted(self.lo_end, y - 360.0 * t_lo, side="right") - 1 + K * t_lo.astype(np.int64)
        return lo, hi

    def upper_lifted(self, L):
        """The lowest ``lo_end`` above lifted basin ``L``: below it, only ``L`` or lower.

        Parameters
        ----------
        L : int or array of int
            Lifted basin index.

        Returns
        -------
        float or numpy.ndarray
            The lifted contact normal(s) in degrees below which no outline rests above ``L``.
        """
        L = np.asarray(L) + 1
        K = self.n_stable
        return self.lo_end[L % K] + 360.0 * (L // K)

    def exit_spread(self, L):
        """How far the normal of lifted edge ``L`` may turn (degrees).

        Parameters
        ----------
        L : int or array of int
            Lifted stable-edge index.

        Returns
        -------
        float or numpy.ndarray
            The spread ``e_j`` in degrees of that edge's normal over the outlines within the tolerance.
        """
        return self.spread[np.asarray(L) % self.n_stable]

    def critical_points(self) -> np.ndarray:
        """Where the index changes: every outer basin end.

        Returns
        -------
        numpy.ndarray
            ``lo_end`` then ``hi_end``, lifted contact normals in degrees, shape ``(2K,)``.
        """
        return np.concatenate([self.lo_end, self.hi_end])


def _outer_basin(j: int, m: int, bp, a, dm_lo, dp_lo) -> tuple[float, float]:
    """Outer basin of hull edge ``j``: lowest lower breakpoint, highest upper one (lifted).

    For one outline the breakpoint below a stable edge ``j`` sits at the first
    vertex ``i <= j`` (counting down) with ``d_minus[i-1] > 1e-9``, the one above
    at the first ``i >= j+1`` with ``d_plus[i] > 1e-9`` (the edges between are
    unstable and drain into ``j``). Every vertex the walk may stop at, for some
    outline, is a candidate; the walk ends at the first vertex where it stops for
    all of them (a certainly stable edge ends it within one turn).
    """

    def at(i):  # lifted breakpoint position of vertex i, and its spread
        return bp[i % m] + 360.0 * (i // m), a[i % m]

    i = j
    b0, s0 = at(i)
    low = b0 - s0
    while dm_lo[(i - 1) % m] <= tol.angle_deg and i > j - m:
        i -= 1
        b0, s0 = at(i)
        low = min(low, b0 - s0)
    i = j + 1
    b0, s0 = at(i)
    high = b0 + s0
    while dp_lo[i % m] <= tol.angle_deg and i < j + 1 + m:
        i += 1
        b0, s0 = at(i)
        high = max(high, b0 + s0)
    return low, high


def _envelope(lo, hi):
    """Make ``lo`` / ``hi`` non-decreasing on the lifted circle by lowering ``lo`` and raising ``hi``."""
    K = len(lo)
    lo2 = np.concatenate([lo, lo + 360.0])
    hi2 = np.concatenate([hi - 360.0, hi])
    lo_env = np.array([lo2[L:L + K].min() for L in range(K)])
    hi_env = np.array([hi2[L + 1:L + K + 1].max() for L in range(K)])
    return lo_env, hi_env


def tolerant_push_function(part, side: int, mu: float) -> TolerantPushFunction:
    """The push function of ``side`` that holds for every outline within ``part.outline_tol``.

    A side with no *certainly* stable edge counts as tumbling (some outline
    might tumble). See the module docstring for what is exact and what is
    conservative.

    Parameters
    ----------
    part : Part
        A part with ``outline_tol > 0``.
    side : int
        +1 (left wall) or -1 (right wall).
    mu : float
        Fence friction.

    Returns
    -------
    TolerantPushFunction
        The edges some outline may rest on, with the spread of their normals.
    """
    memo = _cache(part)
    key = (side, float(mu))
    if key not in memo:
        memo[key] = _tolerant_push_function(part, side, mu)
    return memo[key]


def _tolerant_push_function(part, side: int, mu: float) -> TolerantPushFunction:
    pf = nominal_push_function(part, side, mu)
    b = outline_bounds(part)
    g = part.geometry
    m, s = g.m, g.symmetry
    dp_lo, dp_hi, dm_lo, dm_hi = margin_intervals(pf, b)
    t = tol.angle_deg
    certain = (dp_lo > t) & (dm_lo > t)
    possible = (dp_hi > t) & (dm_hi > t)
    uncertain = tuple(int(j) for j in np.flatnonzero(possible & ~certain))
    if not certain.any():
        empty = _ro([])
        return TolerantPushFunction(side, float(mu), 360.0 / s, _ro([], int), empty, empty, pf.d_plus, pf.d_minus,
                                    lo_end=empty, hi_end=empty, spread=empty,
                                    uncertain=uncertain, bounds=b)
    bp = np.asarray(g.psi) - side * friction_angle(mu)
    edges = np.flatnonzero(possible)
    ends = np.array([_outer_basin(int(j), m, bp, b.psi_spread, dm_lo, dp_lo) for j in edges])
    lo_end, hi_end = _envelope(ends[:, 0], ends[:, 1])
    eta = np.asarray(g.eta)[edges]
    shift = np.floor((lo_end[0] - 0.0) / 360.0) * 360.0  # lo_end[0] into [0, 360)
    lo_end, hi_end, eta = lo_end - shift, hi_end - shift, eta - shift
    certain_lo = np.append(np.concatenate([[hi_end[-1] - 360.0], hi_end[:-1]]), hi_end[-1])
    return TolerantPushFunction(side, float(mu), 360.0 / s, _ro(edges, int), _ro(eta), _ro(certain_lo),
                                pf.d_plus, pf.d_minus, lo_end=_ro(lo_end), hi_end=_ro(hi_end),
                                spread=_ro(b.eta_spread[edges]), uncertain=uncertain, bounds=b)
