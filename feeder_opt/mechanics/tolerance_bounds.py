"""The spreads of a part as made: how far its hull's angles and stability margins can move.

Under an outline tolerance ``D``, with the centre of mass moving by at most ``R``,
:func:`outline_bounds` gives the spread ``e_j`` of each edge normal, ``a_i`` of each vertex
angle and the least exterior angles (:class:`OutlineBounds`), after checking that no outline
within the tolerance changes the hull; :func:`margin_intervals` turns them into intervals of
the stability margins, and :func:`centroid_shift_bound` bounds ``R`` when the centre of mass
moves with the outline. What they mean, and what is exact and what conservative, is in
:mod:`feeder_opt.mechanics.tolerance`, which builds the set-valued push function on them and
re-exports the names here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arrays import readonly as _ro
from ..constants import tol
from ..errors import InvalidArgumentError, InvalidPartError
from .push import PushFunction

__all__ = ["OutlineBounds", "outline_bounds", "centroid_shift_bound", "check_outline_tol", "margin_intervals",
           "as_made_cache"]


def check_outline_tol(value, com_radius=None) -> tuple[float, float | None]:
    """``(outline_tol, com_radius)`` validated: finite, ``>= 0``.

    Parameters
    ----------
    value : float
        The outline tolerance ``D``.
    com_radius : float, optional
        How far the centre of mass may move (None: with the outline, see :func:`centroid_shift_bound`).

    Returns
    -------
    tuple of (float, float or None)
        The two values, checked.

    Raises
    ------
    ValueError
        Either is negative or not finite.
    """
    d = float(value)
    if not (math.isfinite(d) and d >= 0):
        raise InvalidArgumentError(f"outline tolerance must be a finite number >= 0, got {value!r}")
    if com_radius is not None:
        r = float(com_radius)
        if not (math.isfinite(r) and r >= 0):
            raise InvalidArgumentError(f"centre-of-mass radius must be a finite number >= 0, got {com_radius!r}")
        com_radius = r
    return d, com_radius


def _ring_terms(ring: np.ndarray, D: float):
    """Per edge ``(a, b)`` of a ring (centre of mass at the origin): bounds on two changes.

    Bounds on the changes of ``(a + b)(a x b)`` (first moment, times 6) and ``a x b`` (area, times 2).
    """
    a, b = ring, np.roll(ring, -1, axis=0)
    na, nb = np.hypot(*a.T), np.hypot(*b.T)
    cross = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    s = np.hypot(*(a + b).T)
    d_cross = D * (na + nb) + D * D  # |a x db + da x b + da x db|
    d_moment = 2 * D * cross + s * d_cross + 2 * D * d_cross  # |ds (a x b) + s d(x) + ds d(x)|
    return float(d_moment.sum()), float(d_cross.sum())


def centroid_shift_bound(part, D: float) -> float:
    """How far the area centroid can move when every outline vertex moves at most ``D``.

    Proof: with the centroid at the origin the first moment is
    ``N = (1/6) sum (a + b)(a x b)`` over the edges ``(a, b)`` of every ring and
    ``N = 0`` as drawn; the area is ``A = (1/2) sum a x b``. Moving ``a, b`` by
    ``da, db`` (``|da|, |db| <= D``) changes ``a x b`` by
    ``a x db + da x b + da x db``, at most ``D(|a| + |b|) + D^2`` in size, and
    ``a + b`` by at most ``2D``; expanding the product term by term bounds
    ``|N'|`` by ``(1/6) sum [2D|a x b| + |a + b| dX + 2D dX]`` and
    ``A' >= A - (1/2) sum dX``. The centroid ``N'/A'`` is then within
    ``|N'| / A'`` of the drawn one. (Holes count as rings.)

    Parameters
    ----------
    part : Part
        The part as drawn.
    D : float
        How far each outline vertex may move.

    Returns
    -------
    float
        The bound (``inf`` when the area could vanish).

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> sq = make_part([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    >>> round(centroid_shift_bound(sq, 0.01), 4)   # a translation alone moves it by 0.01
    0.0165
    """
    rings = [np.asarray(part.vertices, float)] + [np.asarray(h, float) for h in part.holes]
    area = sum(abs(0.5 * float(np.sum(r[:, 0] * np.roll(r[:, 1], -1) - np.roll(r[:, 0], -1) * r[:, 1])))
               * (1 if i == 0 else -1) for i, r in enumerate(rings))
    moment = cross = 0.0
    for r in rings:
        dm, dc = _ring_terms(r - part.com, D)
        moment += dm
        cross += dc
    low = area - 0.5 * cross
    return math.inf if low <= 0 else (moment / 6.0) / low


@dataclass(frozen=True, eq=False)
class OutlineBounds:
    """The spreads of a part's hull angles under an outline tolerance.

    Attributes
    ----------
    outline_tol : float
        ``D``, part units.
    com_radius : float
        ``R``: how far the centre of mass may move.
    com_derived : bool
        True when ``R`` is :func:`centroid_shift_bound` (the centre of mass moves
        with the outline), False when the user gave it.
    psi_spread, eta_spread : ndarray, shape (m,)
        ``a_i`` and ``e_j`` of :mod:`.tolerance`'s docstring, degrees.
    ext_lo : ndarray, shape (m,)
        The least exterior angle at each hull vertex.
    """

    outline_tol: float
    com_radius: float
    com_derived: bool
    psi_spread: np.ndarray
    eta_spread: np.ndarray
    ext_lo: np.ndarray


def _asin_deg(r, dist) -> np.ndarray:
    return np.degrees(np.arcsin(np.minimum(r / dist, 1.0)))


def _check_hull(part, D: float, R: float, rho, lengths, ext_lo) -> None:
    """The hull keeps its vertices and the centre of mass stays inside, for every outline."""
    label = f"{part.label}: outline tolerance {D:g}"
    hull = np.asarray(part.hull, float)
    if not math.isfinite(R):
        raise InvalidPartError(f"{label} is too large for the part: its area could vanish")
    if (2 * D >= lengths).any():
        j = int(np.argmin(lengths))
        raise InvalidPartError(f"{label} is at least half of hull edge {j} (length {lengths[j]:.4g})")
    if (ext_lo <= tol.collinear_deg).any():
        i = int(np.argmin(ext_lo))
        x, y = hull[i]
        raise InvalidPartError(f"{label} lets hull vertex ({x:.6g}, {y:.6g}) leave the hull "
                               "(its edges may turn collinear)")
    nxt = np.roll(hull, -1, axis=0)
    edge = nxt - hull
    verts = np.asarray(part.vertices, float)
    rel = verts[:, None, :] - hull[None, :, :]  # (n, m, 2)
    on_hull = np.hypot(rel[..., 0], rel[..., 1]).min(axis=1) <= tol.round_off_rel * (1 + np.abs(verts).max(axis=1))
    t = np.clip(np.einsum("nmi,mi->nm", rel, edge) / np.einsum("mi,mi->m", edge, edge), 0, 1)
    gap = rel - t[..., None] * edge[None, :, :]
    dist = np.where(on_hull, np.inf, np.hypot(gap[..., 0], gap[..., 1]).min(axis=1))
    if (dist <= 2 * D).any():
        i = int(np.argmin(dist))
        raise InvalidPartError(f"{label} lets outline vertex ({verts[i][0]:.6g}, {verts[i][1]:.6g}) join the hull "
                               f"(it lies {dist[i]:.3g} from a hull edge)")
    c = np.asarray(part.com, float)
    normal = np.stack([edge[:, 1], -edge[:, 0]], axis=1) / lengths[:, None]
    inside = np.einsum("ij,ij->i", hull - c, normal).min()
    if inside <= D + R or (D + R >= rho).any():
        raise InvalidPartError(f"{label} with the centre of mass moving by up to {R:.4g} could put it "
                               f"outside the hull (it lies {inside:.4g} inside)")


def as_made_cache(part) -> dict:
    """The memo of a part as made: its outline bounds and tolerant push functions, each built once.

    A part is immutable; its hull geometry is cached the same way (in the part's ``__dict__``).

    Parameters
    ----------
    part : Part
        The part.

    Returns
    -------
    dict
        The part's memo, empty at first.
    """
    return part.__dict__.setdefault("_as_made_cache", {})


def outline_bounds(part) -> OutlineBounds:
    """The spreads of ``part.outline_tol`` (and ``part.outline_com_radius``), see :mod:`.tolerance`.

    Each spread is exact for its own quantity: a vector ``v`` moved by at most
    ``r < |v|`` turns by at most ``asin(r/|v|)``, attained where the moved tip
    touches the tangent from the origin. An edge vector ``p_{j+1} - p_j`` moves
    by at most ``2D``; a vertex seen from the centre of mass, ``p_i - c``, by
    at most ``D + R``. The exterior angle is the difference of two normals.

    Parameters
    ----------
    part : Part
        A part with ``outline_tol > 0``.

    Returns
    -------
    OutlineBounds
        The spreads of the edge normals, vertex angles and exterior angles.

    Raises
    ------
    InvalidPartError
        The tolerance could change the hull (a vertex leaving or joining it),
        move the centre of mass outside it, or exceed half an edge.
    """
    memo = as_made_cache(part)
    if "bounds" not in memo:
        memo["bounds"] = _outline_bounds(part)
    return memo["bounds"]


def _outline_bounds(part) -> OutlineBounds:
    D = float(part.outline_tol)
    given = part.outline_com_radius
    R = float(given) if given is not None else centroid_shift_bound(part, D)
    g = part.geometry
    hull = np.asarray(part.hull, float)
    lengths = np.hypot(*(np.roll(hull, -1, axis=0) - hull).T)
    s, k = g.symmetry, g.m // g.symmetry
    e = _asin_deg(2 * D, lengths)
    a = _asin_deg(D + R, g.rho) if math.isfinite(R) else np.full(g.m, 180.0)
    if s > 1:  # keep the spreads exactly periodic, as the hull geometry is
        e, a = np.tile(e[:k], s), np.tile(a[:k], s)
    ext_lo = g.ext - e - np.roll(e, 1)
    _check_hull(part, D, R, g.rho, lengths, ext_lo)
    return OutlineBounds(D, R, given is None, _ro(a), _ro(e), _ro(ext_lo))


def margin_intervals(pf: PushFunction, b: OutlineBounds):
    """``(d_plus_lo, d_plus_hi, d_minus_lo, d_minus_hi)`` of every hull edge over the tolerance.

    Parameters
    ----------
    pf : PushFunction
        The nominal push function of the side (its ``d_plus`` and ``d_minus`` margins).
    b : OutlineBounds
        The part's outline bounds (spreads of every normal and vertex direction).

    Returns
    -------
    d_plus_lo, d_plus_hi, d_minus_lo, d_minus_hi : numpy.ndarray
        Per hull edge, the least and greatest stability margins in degrees that any
        outline within the tolerance has, shape ``(m,)`` each.
    """
    sp_plus = b.eta_spread + b.psi_spread
    sp_minus = b.eta_spread + np.roll(b.psi_spread, -1)
    return pf.d_plus - sp_plus, pf.d_plus + sp_plus, pf.d_minus - sp_minus, pf.d_minus + sp_minus
