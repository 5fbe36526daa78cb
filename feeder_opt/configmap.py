"""Configuration maps, sampled and symbolic: they check the search and draw the report's figures.

The search does not build on this module: it runs on its own transition tables
(:mod:`feeder_opt.search.tables`, exact breakpoints, one period of classes).
These maps are the independent second form of the same relation, as in
Peshkin's paper: the tests check the search's designs and tables against them
(``tests/test_configmap.py``), and the report draws each fence's map and the
running products with them (:mod:`feeder_opt.report.figures_feeder`).

The relation "a part arriving in world orientation ``theta_i`` can leave in
``theta_f``" of one fence (docs/model.md section 6; seed, section 3), either sampled
on ``N`` bins ``[i*360/N, (i+1)*360/N)`` (:func:`sampled_map`, :func:`compose`)
or symbolic: per stable edge ``j`` a band ``B_j`` of exit orientations and a
kernel ``K_j`` of initial orientations (:func:`configuration_map`), composed by
the seed's code sets ``C_j = {k | K2_j meets B1_k}`` (:func:`code_sets`,
:func:`symbolic_product`) and drawn on bins by :func:`rasterize`.

The sampled form (:func:`sampled_map`, :func:`compose`) is in :mod:`feeder_opt.configmap_sampled`
and imported here; this module holds the symbolic one.

A side on which the part tumbles has an empty map (no band; all False). Under
exit ``band`` an unclean exit (docs/model.md section 3) may leave in any orientation:
its band is the whole circle, in both forms.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
>>> m1 = configuration_map(rect, 30.0, 0.0, exit="fence")
>>> m1.bands[:, 0].tolist()
[150.0, 60.0, 330.0, 240.0]
>>> m2 = configuration_map(rect, -45.0, 0.0, exit="fence")
>>> code_sets(m2, m1)
(frozenset({3}), frozenset({0}), frozenset({1}), frozenset({2}))
>>> s1, s2 = (sampled_map(rect, g, 0.0, "fence", 72) for g in (30.0, -45.0))
>>> bool((rasterize(symbolic_product([m1, m2]), 72) == compose(s1, s2)).all())
True
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from itertools import pairwise

import numpy as np

from .arrays import readonly as _ro
from .configmap_sampled import (bin_centres as _centres, bool_product as _bool_product, check_bins as _check_bins,
                                check_fence as _check_fence, compose, meets_bins as _meets_bins, sampled_map)
from .constants import tol
from .geometry.angles import ccw_distance, wrap360
from .geometry.polygon import Part
from .mechanics.exits import check_exit, clean_exit, exit_orientations
from .mechanics.push import push_function
from .errors import ArgumentTypeError, InvalidArgumentError

__all__ = ["ConfigurationMap", "SymbolicProduct", "code_sets", "compose", "configuration_map",
           "rasterize", "sampled_map", "symbolic_product"]


def _is_full(width) -> np.ndarray:
    return np.asarray(width) >= 360.0 - tol.angle_deg


def _contains(arcs: np.ndarray, x: np.ndarray, tolerance: float) -> np.ndarray:
    """Boolean ``(len(arcs), len(x))``: the closed arcs, grown by ``tolerance``, contain ``x``."""
    lo, width = arcs[:, 0], arcs[:, 1] - arcs[:, 0]
    d = ccw_distance(lo[:, None] - tolerance, np.asarray(x, dtype=float)[None, :])
    return (d <= (width + 2 * tolerance)[:, None]) | _is_full(width)[:, None]


def _arcs_meet(grown: np.ndarray, other: np.ndarray, tolerance: float) -> np.ndarray:
    """Boolean ``(len(grown), len(other))``: closed arcs meet, the first grown by ``tolerance``.

    A negative ``tolerance`` shrinks the first arcs (one shrunk to nothing meets
    nothing); full circles stay full.
    """
    full_a, full_b = _is_full(grown[:, 1] - grown[:, 0]), _is_full(other[:, 1] - other[:, 0])
    a_lo = grown[:, 0] - tolerance
    a_w = grown[:, 1] - grown[:, 0] + 2 * tolerance
    b_lo, b_w = other[:, 0], other[:, 1] - other[:, 0]
    b_in_a = ccw_distance(a_lo[:, None], b_lo[None, :]) <= a_w[:, None]
    a_in_b = ccw_distance(b_lo[None, :], a_lo[:, None]) <= b_w[None, :]
    meet = (b_in_a | a_in_b) & (a_w >= 0)[:, None]
    return meet | full_a[:, None] | full_b[None, :]


def _arcs(lo, hi) -> np.ndarray:
    """Arcs as ``(K, 2)`` lifted pairs, ``lo`` in [0, 360), ``hi - lo`` kept."""
    lo, hi = (np.asarray(a, dtype=float).reshape(-1) for a in np.broadcast_arrays(lo, hi))
    start = wrap360(lo)
    return np.stack([start, start + (hi - lo)], axis=1)




@dataclass(frozen=True, eq=False)
class ConfigurationMap:
    """The symbolic configuration map of one fence: the seed's bands and kernels.

    Index ``j`` runs over the stable edges of the side in basin order. Arcs are
    closed world-orientation arcs, lifted ``(lo, hi)`` pairs with ``lo`` in
    [0, 360) and ``hi - lo`` the width (360: the whole circle).

    Attributes
    ----------
    gamma, side, mu, exit : float, int, float, str
        Signed fence angle (degrees), its side (+1 left, -1 right), friction, exit model.
    edges, eta : ndarray, shape (K,)
        Hull edge index and lifted normal of each stable edge (as in ``PushFunction``).
    bands : ndarray, shape (K, 2)
        ``B_j``: the orientations in which the part leaves on edge ``j``.
    kernels : ndarray, shape (K, 2)
        ``K_j``: the initial orientations whose contact normal lies in basin
        ``j``, closed (a breakpoint goes to both neighbours).
    clean : ndarray of bool, shape (K,)
        Whether edge ``j`` exits cleanly (always under ``belt``, ``fence``).
    """

    gamma: float
    side: int
    mu: float
    exit: str
    edges: np.ndarray
    eta: np.ndarray
    bands: np.ndarray
    kernels: np.ndarray
    clean: np.ndarray

    def __post_init__(self):
        for name, dtype, shape in (("edges", int, (-1,)), ("eta", float, (-1,)), ("bands", float, (-1, 2)),
                                   ("kernels", float, (-1, 2)), ("clean", bool, (-1,))):
            object.__setattr__(self, name, _ro(np.reshape(getattr(self, name), shape), dtype))

    def __eq__(self, other):
        if not isinstance(other, ConfigurationMap):
            return NotImplemented
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_bands(self) -> int:
        """Number ``K`` of bands, kernels and stable edges (0: the part tumbles)."""
        return len(self.edges)


def configuration_map(part: Part, gamma: float, mu: float, exit: str = "band") -> ConfigurationMap:
    """The symbolic configuration map of fence ``gamma`` (arguments as :func:`sampled_map`).

    Parameters
    ----------
    part : Part
        The part.
    gamma : float
        The fence angle in degrees, ``0 < |gamma| < 90``, steeper than the friction angle.
    mu : float
        Fence friction.
    exit : {"band", "belt", "fence"}, optional
        The exit model.

    Returns
    -------
    ConfigurationMap
        Per stable edge: its kernel (the world orientations that end on it) and its band
        (the orientations it leaves in), in degrees.

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
    >>> cm = configuration_map(rect, 60.0, 0.0)
    >>> cm.bands[0].tolist(), cm.kernels[0].round(3).tolist()
    ([90.0, 120.0], [56.565, 183.435])
    """
    side = _check_fence(gamma, mu)
    check_exit(exit)
    pf = push_function(part, side, mu)  # a tumbling side gives empty arrays throughout
    clean = clean_exit(part, pf, gamma) if exit == "band" else np.ones(pf.n_stable, dtype=bool)
    lo, hi = np.broadcast_arrays(*exit_orientations(pf.eta, gamma, exit))
    bands = _arcs(lo, np.where(clean, hi, lo + 360.0))
    kernels = _arcs(270.0 - gamma - pf.bp[1:], 270.0 - gamma - pf.bp[:-1])
    return ConfigurationMap(float(gamma), side, float(mu), exit, pf.edges, pf.eta, bands, kernels, clean)


def _check_maps(maps) -> tuple:
    maps = tuple(maps)
    if not maps:
        raise InvalidArgumentError("a product needs at least one configuration map, got none")
    for i, m in enumerate(maps):
        if not isinstance(m, ConfigurationMap):
            raise ArgumentTypeError(f"map {i} must be a ConfigurationMap, got {type(m).__name__}")
    return maps


def code_sets(second: ConfigurationMap, first: ConfigurationMap, *,
              tolerance: float = tol.angle_deg) -> tuple[frozenset[int], ...]:
    """The seed's code sets ``C_j = {k | K2_j meets B1_k}``, fence ``first`` met first.

    Kernels grow by ``tolerance`` at both ends before the test: docs/model.md's 1e-9
    degrees, as in the on-breakpoint rule; a negative value shrinks them. Returns
    one frozenset per band ``j`` of ``second``: the band indices ``k`` of ``first``.

    Parameters
    ----------
    second, first : ConfigurationMap
        The later and the earlier fence's maps.
    tolerance : float, optional
        Degrees by which kernels grow at both ends.

    Returns
    -------
    tuple of frozenset of int
        Per band of ``second``, the bands of ``first`` that can lead to it.

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> tri = make_part([[0, 0], [4, 0], [1, 2]])
    >>> code_sets(configuration_map(tri, -40.0, 0.0), configuration_map(tri, 40.0, 0.0))
    (frozenset({2}), frozenset({0}), frozenset({1}))
    """
    _check_maps([first, second])
    meet = _arcs_meet(second.kernels, first.bands, float(tolerance))
    return tuple(frozenset(np.flatnonzero(row).tolist()) for row in meet)


@dataclass(frozen=True, eq=False)
class SymbolicProduct:
    """The product ``M_n ... M_1`` of symbolic maps, as bands and code sets.

    Its relation is ``union_j B^n_j x (union_{k in codes[j]} K^1_k)``.

    Attributes
    ----------
    maps : tuple of ConfigurationMap
        The fences, first met first.
    codes : tuple of frozenset of int
        One per band ``j`` of the last map: the first map's kernels that can end in it.
    """

    maps: tuple
    codes: tuple

    def __eq__(self, other):
        if not isinstance(other, SymbolicProduct):
            return NotImplemented
        return (len(self.maps) == len(other.maps) and all(a == b for a, b in zip(self.maps, other.maps, strict=True))
                and self.codes == other.codes)

    __hash__ = None  # type: ignore[assignment]

    bands = property(lambda self: self.maps[-1].bands, doc="Bands of the last map.")
    kernels = property(lambda self: self.maps[0].kernels, doc="Kernels of the first map.")

    @property
    def reachable(self) -> tuple[int, ...]:
        """Bands of the last map that some initial orientation reaches."""
        return tuple(j for j, c in enumerate(self.codes) if c)


def symbolic_product(maps, *, tolerance: float = tol.angle_deg) -> SymbolicProduct:
    """Compose symbolic maps, first fence first, through code sets.

    As in the seed: ``C^{21} = code_sets(M2, M1)``, then
    ``C^{321}_j = union_{k in C^{32}_j} C^{21}_k``; ``tolerance`` goes to
    :func:`code_sets` at every step.

    Parameters
    ----------
    maps : iterable of ConfigurationMap
        One map per fence, first fence first; at least one.
    tolerance : float, optional
        Degrees, passed to :func:`code_sets`.

    Returns
    -------
    SymbolicProduct
        The maps and, per band of the last map, the set of first-map kernels that reach it.

    Raises
    ------
    ValueError
        No maps.
    TypeError
        A map that is not a ConfigurationMap.

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> tri = make_part([[0, 0], [4, 0], [1, 2]])
    >>> fences = [configuration_map(tri, g, 0.0, "fence") for g in (10.0, -40.0)]
    >>> symbolic_product(fences).codes
    (frozenset(), frozenset({0, 1}), frozenset({2}))
    """
    maps = _check_maps(maps)
    codes = tuple(frozenset([j]) for j in range(maps[0].n_bands))
    for prev, nxt in pairwise(maps):
        step = code_sets(nxt, prev, tolerance=tolerance)
        codes = tuple(frozenset().union(*(codes[k] for k in c)) for c in step)
    return SymbolicProduct(maps, codes)


def rasterize(product, n_bins: int = 720) -> np.ndarray:
    """Draw a symbolic product (or one map) on ``n_bins`` bins, as :func:`sampled_map` does.

    Entry ``[i, f]`` is set iff the centre of bin ``i`` lies in a first-map
    kernel listed for a band ``j`` (closed, 1e-9 degrees) and band ``j`` meets bin ``f``.

    Parameters
    ----------
    product : SymbolicProduct or ConfigurationMap
        What to draw.
    n_bins : int, optional
        Orientation bins over 360 degrees.

    Returns
    -------
    numpy.ndarray of bool
        The ``(n_bins, n_bins)`` sampled map (rows: initial orientation, columns: final).

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> sq = make_part([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> rasterize(configuration_map(sq, 30.0, 0.0, "fence"), 8).argmax(axis=1).tolist()
    [1, 1, 3, 3, 5, 5, 7, 7]
    """
    if isinstance(product, ConfigurationMap):
        product = symbolic_product([product])
    elif not isinstance(product, SymbolicProduct):
        raise ArgumentTypeError(f"rasterize needs a SymbolicProduct or ConfigurationMap, got {type(product).__name__}")
    n = _check_bins(n_bins)
    rows = _contains(product.kernels, _centres(n), tol.angle_deg).T
    cols = _meets_bins(product.bands[:, 0], product.bands[:, 1], n)
    code = np.zeros((len(product.kernels), len(product.codes)), dtype=bool)
    for j, c in enumerate(product.codes):
        code[sorted(c), j] = True
    return _ro(_bool_product(_bool_product(rows, code), cols), bool, copy=False)
