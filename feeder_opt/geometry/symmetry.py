"""Rotational symmetry of a part: the tolerance it is found with, the orders it has, those it nearly has.

The hull is ``s``-fold symmetric about the centre of mass when every vertex lies within
``symmetry_tol`` (a fraction of the part's radius, docs/model.md: 1e-9) of a vertex turned by
``360/s`` degrees: :func:`hull_symmetry`. The whole part, holes included, has an order ``s'``
dividing ``s``: :func:`part_symmetry`. :func:`~feeder_opt.geometry.polygon.make_part` finds both
orders with these; :func:`near_symmetry` names a higher order a part only nearly has.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..constants import tol
from ..errors import InvalidArgumentError

if TYPE_CHECKING:  # polygon.py imports this module: the type only for the checker
    from .polygon import Part

__all__ = ["MAX_SYMMETRY_TOL", "check_symmetry_tol", "hull_symmetry", "part_symmetry", "near_symmetry"]

MAX_SYMMETRY_TOL = 0.01  # a looser "symmetry" would symmetrise a part that is visibly not


def check_symmetry_tol(value: float | None) -> float:
    """``value`` as the relative symmetry tolerance (``None``: docs/model.md's 1e-9).

    Parameters
    ----------
    value : float or None
        The tolerance asked for.

    Returns
    -------
    float
        The tolerance to use.

    Raises
    ------
    InvalidArgumentError
        (a ``ValueError``) It is not a number in ``(0, MAX_SYMMETRY_TOL]``.
    ArgumentTypeError
        It is not a real number.
    """
    from ..validate import number

    rel = tol.symmetry_rel if value is None else number(value, "symmetry_tol")
    if not 0 < rel <= MAX_SYMMETRY_TOL:
        raise InvalidArgumentError(f"symmetry tolerance must be in (0, {MAX_SYMMETRY_TOL:g}], got {value!r}")
    return rel


def _rot(q: np.ndarray, deg_: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg_)), math.sin(math.radians(deg_))
    return q @ np.array([[c, s], [-s, c]])


def _rotation_deviation(q: np.ndarray, s: int) -> float:
    """Largest distance of a hull vertex (about the centre of mass) from its ``360/s`` turn's image, / radius."""
    scale = float(np.hypot(q[:, 0], q[:, 1]).max())
    return float(np.abs(_rot(q, 360.0 / s) - np.roll(q, -(len(q) // s), axis=0)).max()) / scale


def hull_symmetry(q: np.ndarray, rel: float) -> int:
    """The rotational symmetry order of a hull about the centre of mass.

    Parameters
    ----------
    q : numpy.ndarray
        The hull's vertices relative to the centre of mass, counter-clockwise, shape ``(m, 2)``.
    rel : float
        The relative symmetry tolerance (a fraction of the radius, see :func:`check_symmetry_tol`).

    Returns
    -------
    int
        The largest divisor ``s`` of ``m`` for which every vertex lies within ``rel`` times the
        radius of its ``360/s`` turn's image; 1 when there is none.
    """
    m = len(q)
    return next((s for s in range(m, 1, -1) if m % s == 0 and _rotation_deviation(q, s) <= rel), 1)


def near_symmetry(part: Part, within: float = 1e-4) -> tuple[int, float, float] | None:
    """A higher hull symmetry the part *nearly* has: ``(order, deviation, suggested symmetry_tol)``.

    ``deviation`` is the largest vertex distance from a rotated vertex, as a
    fraction of the radius; only orders above ``part.symmetry`` with a
    deviation up to ``within`` count (the largest such order wins). ``None``
    when there is none. The suggestion is the next power of ten above the
    deviation. (Hulls of more than 2 000 vertices are not searched.)

    Parameters
    ----------
    part : Part
        The part.
    within : float
        The largest deviation (fraction of the radius) that counts as nearly symmetric.

    Returns
    -------
    tuple of (int, float, float) or None
        ``(order, deviation, suggested symmetry_tol)``.

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> hexagon = [[9.6593, 2.5882], [2.5882, 9.6593], [-7.0711, 7.0711],
    ...            [-9.6593, -2.5882], [-2.5882, -9.6593], [7.0711, -7.0711]]
    >>> part = make_part(hexagon)
    >>> order, dev, suggestion = near_symmetry(part)
    >>> part.symmetry, order, suggestion, make_part(hexagon, symmetry_tol=suggestion).symmetry
    (2, 6, 1e-06, 6)
    """
    q = np.asarray(part.hull, dtype=float) - part.com
    m = len(q)
    if m > 2000:
        return None
    for s in range(m, part.symmetry, -1):
        if m % s or s % part.symmetry:
            continue
        dev = _rotation_deviation(q, s)
        if dev <= within:
            suggestion = 10.0 ** math.ceil(math.log10(dev * 1.0001)) if dev > 0 else tol.symmetry_rel
            return s, dev, min(suggestion, MAX_SYMMETRY_TOL)
    return None


def part_symmetry(poly: Polygon, com: np.ndarray, s: int, scale: float, rel: float) -> int:
    """The rotational symmetry order of the whole part, holes included: a divisor of the hull's.

    The part turned by ``360/s'`` about the centre of mass must have its boundary within
    ``rel * scale`` of its own (Hausdorff distance). GEOS rotates in floating point, so
    ``rel`` counts as at least 1e3 times docs/model.md's margin.

    Parameters
    ----------
    poly : shapely.geometry.Polygon
        The part with its holes.
    com : numpy.ndarray
        The centre of mass, shape ``(2,)``.
    s : int
        The hull's symmetry order.
    scale : float
        The part's size (the largest extent of its hull).
    rel : float
        The relative symmetry tolerance.

    Returns
    -------
    int
        The largest divisor ``s'`` of ``s`` that fits; 1 when there is none.
    """
    rel = max(rel, 1e3 * tol.symmetry_rel)  # GEOS rotates in floating point: 1e3 x docs/model.md's margin at least
    for sp in range(s, 1, -1):
        if s % sp:
            continue
        rotated = shapely.affinity.rotate(poly, 360.0 / sp, origin=tuple(com))
        if shapely.hausdorff_distance(rotated.boundary, poly.boundary) <= rel * scale:
            return sp
    return 1
