"""Checking an outline and its holes for :func:`~feeder_opt.geometry.polygon.make_part`.

A ring as the caller gives it is cleaned (consecutive duplicates and a repeated closing
vertex dropped; too few vertices, or vertices closer than feeder-opt's resolution, refused);
what GEOS finds invalid about a ring or a polygon is said in words, with where; and the
convex hull is taken counter-clockwise, without collinear points. Every problem is an
:class:`~feeder_opt.errors.InvalidPartError` whose message starts with the part's label.
"""

from __future__ import annotations

import re

import numpy as np
from shapely.geometry import LinearRing, Polygon
from shapely.validation import explain_validity

from ..constants import tol
from ..errors import InvalidPartError
from .angles import wrap360
from .coords import as_coordinates as _as_coordinates, check_scale as _check_scale

__all__ = ["part_error", "clean_ring", "validity_problem", "convex_hull"]


def part_error(label: str, problem: str) -> InvalidPartError:
    """The error of a part that cannot be made: ``"label: problem"``.

    Parameters
    ----------
    label : str
        The part's file, else its name.
    problem : str
        What is wrong with it.

    Returns
    -------
    InvalidPartError
        The error, for the caller to raise.
    """
    return InvalidPartError(f"{label}: {problem}")


def clean_ring(ring, label: str, what: str) -> np.ndarray:
    """A ring as float coordinates without duplicate vertices, refused if it cannot be one.

    Parameters
    ----------
    ring : array_like, shape (n, 2)
        The ring as the caller gave it, in part units.
    label : str
        The part's file, else its name: the prefix of every error message.
    what : str
        What the ring is ("outline", "hole 2", ...), named in error messages.

    Returns
    -------
    numpy.ndarray
        The vertices, shape ``(k, 2)``, at least 3 distinct ones, in the order given.

    Raises
    ------
    InvalidPartError
        Not a list of finite ``[x, y]`` pairs, too few distinct vertices, too thin, or a
        scale beyond floating point (:mod:`feeder_opt.geometry.coords`).
    ArgumentTypeError
        A coordinate is not a real number.
    """
    a = _as_coordinates(ring, label, what)
    if a.size == 0:
        raise part_error(label, f"{what} has 0 distinct vertices, needs at least 3")
    if a.ndim != 2 or a.shape[1] != 2:
        raise part_error(label, f"{what} must be a list of [x, y] pairs")
    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise part_error(label, f"{what} vertex {i} has a non-finite coordinate")
    _check_scale(a, label, what)
    size = float(np.ptp(a, axis=0).max()) or 1.0
    eps = tol.duplicate_rel * size
    keep = np.ones(len(a), dtype=bool)
    step = np.hypot(*(a - np.roll(a, 1, axis=0)).T)
    keep &= step > eps  # drops consecutive duplicates and a repeated closing vertex
    if not keep.any():
        keep[0] = True
    distinct = len(np.unique(a, axis=0))
    a = a[keep]
    if len(np.unique(a, axis=0)) < 3:
        if distinct >= 3:  # real vertices merged: the outline is thinner than the duplicate tolerance
            raise part_error(label, f"{what} is too thin: its vertices are within {tol.duplicate_rel:g} x its size "
                                    f"({size:.3g}) of each other, which is below feeder-opt's resolution, leaving "
                                    f"{len(np.unique(a, axis=0))} distinct vertices")
        raise part_error(label, f"{what} has {len(np.unique(a, axis=0))} distinct vertices, needs at least 3")
    return a


def validity_problem(poly: Polygon, what: str = "outline") -> str:
    """What GEOS finds wrong with ``poly``, in words, with where.

    Parameters
    ----------
    poly : shapely.geometry.Polygon
        An invalid polygon (an outline, a hole, or the outline with its holes).
    what : str, optional
        What it is: ``"outline"``, ``"hole 2"``, ... or ``"holes"`` (the outline with its holes).

    Returns
    -------
    str
        The problem, for :func:`part_error`.
    """
    why = explain_validity(poly)
    m = re.search(r"\[([-\d.eE+]+) ([-\d.eE+]+)\]", why)
    where = f" near ({float(m.group(1)):.6g}, {float(m.group(2)):.6g})" if m else ""
    if what == "holes" and "Self-intersection" in why:  # the rings are simple on their own
        return f"a hole touches or crosses the outline or another hole{where}"
    if "Self-intersection" in why or "Ring Self-intersection" in why:
        return f"{what} intersects itself{where}"
    if "Too few points" in why:
        return "outline has too few distinct points"
    if "Hole lies outside shell" in why:
        return f"a hole lies outside the outline{where}"
    if "Interior is disconnected" in why or "Nested" in why or "Self" in why:
        return f"a hole touches or crosses the outline or another hole{where}"
    return f"invalid outline ({why})"


def convex_hull(poly: Polygon) -> np.ndarray:
    """The convex hull of a valid polygon: counter-clockwise, collinear points removed.

    Parameters
    ----------
    poly : shapely.geometry.Polygon
        The outline, checked to have an area.

    Returns
    -------
    numpy.ndarray
        The hull's vertices, shape ``(m, 2)``, ``m >= 3``.
    """
    hull = poly.convex_hull
    assert isinstance(hull, Polygon)  # the outline was checked to have an area
    pts = np.asarray(hull.exterior.coords)[:-1]
    if not LinearRing(pts).is_ccw:
        pts = pts[::-1]
    # drop collinear points (exterior angle below tolerance)
    changed = True
    while changed and len(pts) > 3:
        e = np.roll(pts, -1, axis=0) - pts
        ang = np.degrees(np.arctan2(e[:, 1], e[:, 0]))
        turn = wrap360(ang - np.roll(ang, 1))  # exterior angle at each vertex
        keep = (turn > tol.collinear_deg) & (turn < 360 - tol.collinear_deg)
        changed = not keep.all()
        pts = pts[keep]
    return pts
