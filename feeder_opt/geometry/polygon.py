"""The part: a simple polygon with a centre of mass, its convex hull and symmetry.

:class:`Part` and :func:`make_part` are here, with the hull seen from the centre of mass
(:class:`HullGeometry`). Checking an outline and taking its hull is in
:mod:`feeder_opt.geometry.outline`, finding the symmetry orders in
:mod:`feeder_opt.geometry.symmetry` (its public names are imported here too).

Examples
--------
>>> p = make_part([[0, 0], [2, 0], [2, 1], [0, 1]], name="rect")
>>> p.com.tolist(), p.symmetry, len(p.hull)
([1.0, 0.5], 2, 4)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import LinearRing, Point, Polygon

from ..constants import tol
from ..arrays import readonly
from .angles import angle_of, wrap180, wrap360
from .coords import as_coordinates as _as_coordinates
from .outline import (clean_ring as _clean_ring, convex_hull as _convex_hull, part_error as _fail,
                      validity_problem as _validity_problem)
from .symmetry import (MAX_SYMMETRY_TOL, check_symmetry_tol, hull_symmetry as _hull_symmetry, near_symmetry,
                       part_symmetry as _part_symmetry)

__all__ = ["Part", "HullGeometry", "make_part", "hull_geometry", "normal_asymmetry_deg", "near_symmetry",
           "check_symmetry_tol", "MAX_SYMMETRY_TOL"]


@dataclass(frozen=True, eq=False)
class Part:
    """A part as fences see it.

    Build one with :func:`make_part` (or read one with
    :func:`feeder_opt.io.read_part`); the constructor does not validate.

    Attributes
    ----------
    name : str
    vertices : ndarray, shape (n, 2)
        The outline, counter-clockwise, duplicates dropped, in the file's frame.
    holes : tuple of ndarray
        Hole rings (they move the default centre of mass, never the hull).
    com : ndarray, shape (2,)
        Centre of mass in the file's frame.
    hull : ndarray, shape (m, 2)
        Convex hull, counter-clockwise, collinear points removed, file frame.
    symmetry : int
        Rotational symmetry order ``s`` of the hull about ``com``.
    part_symmetry : int
        Rotational symmetry order ``s'`` of the whole part (holes included); divides ``symmetry``.
    units : str
    source : str or None
        The file it was read from.
    com_given : bool
        Whether ``com`` came from the file (else it is the area centroid).
    description : str
    symmetry_tol : float
        The relative tolerance the symmetry orders were found with (docs/model.md: 1e-9).
    read_options : tuple
        How a CAD file was read, as ``(key, value)`` pairs (format, layer or
        element, chord tolerance), so that it can be read again the same way;
        empty for JSON parts and parts made in code.
    outline_tol : float
        How far (part units) each vertex of the part as made may lie from where
        it is drawn; 0: exactly as drawn. See :mod:`feeder_opt.mechanics.tolerance`.
    outline_com_radius : float or None
        With ``outline_tol``: how far the centre of mass may move (None: it
        moves with the outline, bounded by ``centroid_shift_bound``).
    """

    name: str
    vertices: np.ndarray
    holes: tuple
    com: np.ndarray
    hull: np.ndarray
    symmetry: int
    part_symmetry: int
    units: str = "mm"
    source: str | None = None
    com_given: bool = False
    description: str = ""
    symmetry_tol: float = tol.symmetry_rel
    read_options: tuple = ()
    outline_tol: float = 0.0
    outline_com_radius: float | None = None

    def __eq__(self, other):
        if not isinstance(other, Part):
            return NotImplemented
        return (
            self.name == other.name
            and np.array_equal(self.vertices, other.vertices)
            and np.array_equal(self.com, other.com)
            and len(self.holes) == len(other.holes)
            and all(np.array_equal(a, b) for a, b in zip(self.holes, other.holes, strict=True))
        )

    __hash__ = None  # type: ignore[assignment]

    def __post_init__(self):
        # lock the arrays however the part was built (make_part, replace(), Part(...) directly)
        for name in ("vertices", "com", "hull"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        object.__setattr__(self, "holes", tuple(readonly(r) for r in self.holes))

    @cached_property
    def geometry(self) -> HullGeometry:
        """The hull seen from the centre of mass (see :func:`hull_geometry`)."""
        return hull_geometry(self)

    @property
    def label(self) -> str:
        """What error messages call this part: its file, else its name."""
        return self.source or self.name or "<part>"


@dataclass(frozen=True, eq=False)
class HullGeometry:
    """Angles of the hull seen from the centre of mass (body frame, degrees).

    Edge ``j`` runs from vertex ``j`` to ``j+1``. ``psi`` is lifted to increase,
    ``psi[0]`` in [0, 360); ``eta[j]`` is lifted to lie within 90 degrees of
    ``psi[j]``. With symmetry ``s`` the arrays repeat exactly every ``m/s``
    entries with an offset of ``360/s``.

    Attributes
    ----------
    q : ndarray (m, 2)   hull vertices relative to the centre of mass
    rho : ndarray (m,)   their distances from the centre of mass
    psi : ndarray (m,)   their angles
    eta : ndarray (m,)   outward edge normals
    ext : ndarray (m,)   exterior angle at each vertex (eta[i] - eta[i-1])
    symmetry : int
    """

    q: np.ndarray
    rho: np.ndarray
    psi: np.ndarray
    eta: np.ndarray
    ext: np.ndarray
    symmetry: int

    @property
    def m(self) -> int:
        """The number of hull edges."""
        return len(self.psi)

    @property
    def period(self) -> float:
        """The rotational period in degrees, ``360 / symmetry``."""
        return 360.0 / self.symmetry

    @property
    def radius(self) -> float:
        """Radius ``a`` of the smallest disk about the centre of mass enclosing the part."""
        return float(self.rho.max())


def _edge_normals(q: np.ndarray, k: int) -> np.ndarray:
    """Outward normal angles of the first ``k`` edges of the counter-clockwise polygon ``q``."""
    d = q[(np.arange(k) + 1) % len(q)] - q[:k]
    return angle_of(np.stack([d[:, 1], -d[:, 0]], axis=1))


def normal_asymmetry_deg(part: Part) -> float:
    """How far the raw hull's edge normals are from repeating every ``360/s`` degrees (0 when exact).

    The largest ``|eta[j + m/s] - eta[j] - 360/s|`` over the hull's edges: a
    part found ``s``-fold symmetric with a loose ``symmetry_tol`` is symmetric
    only to within this. (Normals do not depend on the centre of mass.)

    Parameters
    ----------
    part : Part
        The part.

    Returns
    -------
    float
        Degrees.

    Examples
    --------
    >>> normal_asymmetry_deg(make_part([[0, 0], [2, 0], [2, 1], [0, 1]]))
    0.0
    """
    s = part.symmetry
    if s == 1:
        return 0.0
    eta = _edge_normals(np.asarray(part.hull, dtype=float), len(part.hull))
    k = len(eta) // s
    return float(np.abs(wrap180(np.roll(eta, -k) - eta - 360.0 / s)).max())


def hull_geometry(part: Part) -> HullGeometry:
    """Compute :class:`HullGeometry` of a part, exactly symmetrised.

    Parameters
    ----------
    part : Part
        The part.

    Returns
    -------
    HullGeometry
        The hull about the centre of mass: vertex radii and angles, edge normals, exterior angles.
    """
    q = np.asarray(part.hull, dtype=float) - part.com
    m = len(q)
    s = part.symmetry
    k = m // s
    psi0 = angle_of(q[:k])
    # lift psi to increase over one period of representative vertices
    d = np.diff(np.concatenate([psi0, [angle_of(q[k % m]) + (0 if k < m else 0)]]))
    steps = wrap360(d) if k > 1 else np.array([])
    psi_rep = psi0[0] + np.concatenate([[0.0], np.cumsum(steps[: k - 1])]) if k > 1 else psi0[:1]
    eta_raw = _edge_normals(q, k)
    eta_rep = psi_rep + wrap180(eta_raw - psi_rep)
    T = 360.0 / s
    psi = np.concatenate([psi_rep + i * T for i in range(s)])
    eta = np.concatenate([eta_rep + i * T for i in range(s)])
    ext = eta - np.roll(eta, 1)
    ext[0] += 360.0
    rho = np.hypot(q[:, 0], q[:, 1])
    if s > 1:  # exact symmetry of the distances too
        rho = np.tile(rho[:k], s)
    return HullGeometry(
        q=readonly(q), rho=readonly(rho), psi=readonly(psi), eta=readonly(eta),
        ext=readonly(ext), symmetry=s,
    )


# ----------------------------------------------------------------------------- construction


def _checked_polygon(vertices, holes, label: str) -> tuple[np.ndarray, list[np.ndarray], Polygon, Polygon]:
    """The outline (counter-clockwise) and holes (clockwise), checked, with the outline's polygon and the part's."""
    outline = _clean_ring(vertices, label, "outline")
    rings = [_clean_ring(h, label, f"hole {i}") for i, h in enumerate(holes)]
    shell = Polygon(outline)
    # collinear vertices first: GEOS calls such an outline self-intersecting
    if not shapely.MultiPoint(outline).convex_hull.area > 0:
        raise _fail(label, "outline has zero area (its vertices are collinear)")
    if not shell.is_valid:
        raise _fail(label, _validity_problem(shell))
    if shell.area <= 0 or not math.isfinite(shell.area):
        raise _fail(label, "outline has zero area")
    if not LinearRing(outline).is_ccw:
        outline = outline[::-1]
    rings = [r if not LinearRing(r).is_ccw else r[::-1] for r in rings]
    for i, r in enumerate(rings):
        if not Polygon(r).is_valid:
            raise _fail(label, _validity_problem(Polygon(r), f"hole {i}"))
    poly = Polygon(outline, rings)
    if rings and not poly.is_valid:
        raise _fail(label, _validity_problem(poly, "holes"))
    if poly.area <= tol.round_off_rel * shell.area:
        raise _fail(label, "part has zero area (its holes cover it)")
    return outline, rings, shell, poly


def _centre_of_mass(com, poly: Polygon, hull: np.ndarray, size: float, label: str) -> tuple[np.ndarray, bool]:
    """The centre of mass (given, else the area centroid) and whether it was given; strictly inside the hull."""
    if com is None:
        c = poly.centroid
        com_arr, given = np.array([c.x, c.y]), False
    else:
        com_arr = _as_coordinates(com, label, "com")
        if com_arr.shape != (2,):
            raise _fail(label, "com must be a pair [x, y]")
        if not np.isfinite(com_arr).all():
            raise _fail(label, "com has a non-finite coordinate")
        given = True
    hull_poly = Polygon(hull)
    inside = hull_poly.contains(Point(com_arr)) and hull_poly.exterior.distance(Point(com_arr)) > tol.inside_rel * size
    if not inside:
        raise _fail(label, f"centre of mass ({com_arr[0]:.6g}, {com_arr[1]:.6g}) is not strictly inside the convex hull")
    return com_arr, given


def make_part(vertices, *, com=None, holes=(), name: str = "part", units: str = "mm",
              source: str | None = None, description: str = "", symmetry_tol: float | None = None,
              outline_tol: float = 0.0, outline_com_radius: float | None = None) -> Part:
    """Validate an outline and build a :class:`Part`.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        The outline, either winding, no repeated closing vertex needed.
    com : array_like, shape (2,), optional
        Centre of mass; default the area centroid (holes subtracted).
    holes : sequence of array_like
        Hole outlines, each shape ``(k, 2)``, inside the outline (part units).
    name, units, source, description : str
        The part's name (for messages), its length units (``"mm"``, ...), the file it came
        from (None: made in code) and free text.
    symmetry_tol : float, optional
        Relative tolerance of the symmetry test (default docs/model.md's 1e-9): the
        hull is ``s``-fold symmetric when every vertex lies within this fraction
        of the part's radius of a rotated one. A looser value (say 1e-5 for
        coordinates rounded to 4 decimals) treats a nearly symmetric part as
        symmetric: its hull geometry is then symmetrised exactly, which moves
        it by at most that fraction of its radius.
    outline_tol, outline_com_radius : float, optional
        The part as made (see :class:`Part`); checked when its push functions
        are first built.

    Returns
    -------
    Part
        The validated, immutable part (its arrays read-only).

    Raises
    ------
    InvalidPartError
        With a one-line message naming ``source`` (or the name) and the problem.
    InvalidArgumentError
        (a ``ValueError``) ``symmetry_tol`` is not in (0, 0.01].
    ArgumentTypeError
        (a ``TypeError``) A coordinate is not a real number (a string, ``True``),
        or ``name``, ``units``, ``source`` or ``description`` is not a string.

    Examples
    --------
    >>> make_part([[0, 0], [1, 1], [1, 0], [0, 1]], source="bowtie.json")
    Traceback (most recent call last):
    ...
    feeder_opt.errors.InvalidPartError: bowtie.json: outline intersects itself near (0.5, 0.5)
    """
    from ..validate import text

    name, units, description = text(name, "name"), text(units, "units"), text(description, "description")
    source = text(source, "source", optional=True)
    label = source or name or "<part>"
    rel = check_symmetry_tol(symmetry_tol)
    outline, rings, shell, poly = _checked_polygon(vertices, holes, label)
    hull = _convex_hull(shell)
    size = float(np.ptp(hull, axis=0).max())
    com_arr, given = _centre_of_mass(com, poly, hull, size, label)
    s = _hull_symmetry(hull - com_arr, rel)
    if s == 1 or (not rings and len(outline) == len(hull)):
        sp = s  # a convex outline without holes is its own hull (skips an O(n^2) Hausdorff distance)
    else:
        sp = _part_symmetry(poly, com_arr, s, size, rel)
    return Part(
        name=name, vertices=outline, holes=tuple(rings), com=com_arr, hull=hull, symmetry=s, part_symmetry=sp,
        units=units, source=source, com_given=given, description=description, symmetry_tol=rel,
        outline_tol=float(outline_tol), outline_com_radius=outline_com_radius,
    )
