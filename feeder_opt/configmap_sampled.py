"""Sampled configuration maps: one fence's relation on ``N`` orientation bins, and their products.

Bin ``i`` is ``[i*360/N, (i+1)*360/N)``. :func:`sampled_map` samples a fence's map at the bin
centres and :func:`compose` multiplies maps, first fence first (the Boolean product, exact and
BLAS-free: :func:`bool_product`). :func:`meets_bins` draws closed arcs on bins, and the checks
of a fence angle and a bin count are here too: :mod:`feeder_opt.configmap`, the symbolic maps,
draws its products with them and re-exports :func:`sampled_map` and :func:`compose`.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> sq = make_part([[0, 0], [1, 0], [1, 1], [0, 1]])
>>> m = sampled_map(sq, 30.0, 0.0, exit="fence", n_bins=8)
>>> bool((compose(m, m) == m).all())   # a second fence at the same angle changes nothing
True
"""

from __future__ import annotations

import math

import numpy as np

from .arrays import readonly as _ro
from .geometry.angles import wrap360
from .geometry.polygon import Part
from .mechanics.exits import check_exit, clean_exit, exit_orientations
from .mechanics.push import friction_angle, jams, push_function
from .errors import InvalidArgumentError

__all__ = ["sampled_map", "compose", "bool_product", "meets_bins", "bin_centres", "check_fence", "check_bins"]


def check_fence(gamma, mu) -> int:
    """Validate a fence angle against the no-jam condition; return its side.

    Parameters
    ----------
    gamma : float
        The signed fence angle in degrees, ``0 < |gamma| < 90``.
    mu : float
        Fence friction: ``|gamma|`` must exceed its friction angle ``atan(mu)``.

    Returns
    -------
    int
        The fence's side: +1 for ``gamma > 0``, -1 otherwise.

    Raises
    ------
    InvalidArgumentError
        (a ``ValueError``) ``gamma`` is not such a number, or the fence jams parts at ``mu``.
    """
    real = (int, float, np.integer, np.floating)
    if isinstance(gamma, bool) or not (isinstance(gamma, real) and math.isfinite(gamma) and 0 < abs(float(gamma)) < 90):
        raise InvalidArgumentError(f"fence angle must be a number with 0 < |gamma| < 90 degrees, got {gamma!r}")
    if isinstance(mu, real) and mu >= 0 and jams(float(gamma), float(mu)):
        raise InvalidArgumentError(f"fence angle {gamma!r} jams parts at friction {mu!r}: "
                         f"expected |gamma| > atan(mu) = {friction_angle(float(mu)):.6g} degrees")
    return 1 if gamma > 0 else -1


def check_bins(n_bins) -> int:
    """``n_bins`` as a number of orientation bins: a positive integer.

    Parameters
    ----------
    n_bins : int
        The bins asked for.

    Returns
    -------
    int
        The number of bins.

    Raises
    ------
    InvalidArgumentError
        (a ``ValueError``) Not a positive integer (bools are not).
    """
    if isinstance(n_bins, bool) or not isinstance(n_bins, (int, np.integer)) or n_bins < 1:
        raise InvalidArgumentError(f"n_bins must be a positive integer, got {n_bins!r}")
    return int(n_bins)


def bin_centres(n: int) -> np.ndarray:
    """World orientation at the centre of each of ``n`` bins.

    Parameters
    ----------
    n : int
        The number of bins over 360 degrees.

    Returns
    -------
    numpy.ndarray
        ``(i + 0.5) * 360 / n`` for ``i = 0 .. n - 1``, degrees.
    """
    return (np.arange(n) + 0.5) * (360.0 / n)


def meets_bins(lo, hi, n: int) -> np.ndarray:
    """Which half-open bins the closed arcs ``[lo, hi]`` meet.

    Parameters
    ----------
    lo, hi : array_like
        The arcs' lifted ends in degrees (``hi - lo`` the width; 360 or more: the whole circle).
    n : int
        The number of bins over 360 degrees.

    Returns
    -------
    numpy.ndarray of bool
        Shape ``(len(lo), n)``: row ``k`` sets every bin arc ``k`` meets.
    """
    lo = np.asarray(lo, dtype=float).reshape(-1)
    width = np.asarray(hi, dtype=float).reshape(-1) - lo
    start_deg = wrap360(lo)
    start = np.minimum(np.floor(start_deg * n / 360.0).astype(np.int64), n - 1)
    stop = np.floor((start_deg + width) * n / 360.0).astype(np.int64)
    end = start + np.clip(stop - start + 1, 1, n)  # exclusive, at most start + n
    keys, inverse = np.unique(start * (2 * n + 1) + end, return_inverse=True)  # draw distinct rows once
    first, last = (keys // (2 * n + 1))[:, None], (keys % (2 * n + 1))[:, None]
    cols = np.arange(n)[None, :]
    return (((cols >= first) & (cols < last)) | (cols + n < last))[inverse.reshape(-1)]


def sampled_map(part: Part, gamma: float, mu: float, exit: str = "band", n_bins: int = 720) -> np.ndarray:
    """The sampled Boolean configuration map of one fence.

    Row ``i`` samples the centre of bin ``i``: its contact normal
    ``nu = 270 - gamma - theta`` is pushed to its stable edge (both neighbours
    on a breakpoint) and every column bin its exit orientations meet is set.

    Parameters
    ----------
    part : Part
        The part.
    gamma, mu : float
        Signed fence angle (degrees, ``0 < |gamma| < 90``) and fence friction; no jam: ``|gamma| > atan(mu)``.
    exit : {"band", "belt", "fence"}
        Exit model (docs/model.md section 3); an unclean ``band`` exit fills the row.
    n_bins : int
        Orientation bins over 360 degrees (rows: world orientation before the fence, columns: after).

    Returns
    -------
    numpy.ndarray of bool
        Shape ``(n_bins, n_bins)``, read-only; all False if the part tumbles.

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> sq = make_part([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> sampled_map(sq, 30.0, 0.0, exit="fence", n_bins=8).argmax(axis=1).tolist()
    [1, 1, 3, 3, 5, 5, 7, 7]
    """
    side = check_fence(gamma, mu)
    check_exit(exit)
    n = check_bins(n_bins)
    pf = push_function(part, side, mu)
    out = np.zeros((n, n), dtype=bool)
    if pf.tumbles:
        return _ro(out, bool, copy=False)
    clean = clean_exit(part, pf, gamma) if exit == "band" else np.ones(pf.n_stable, dtype=bool)
    for lifted in pf.index(270.0 - gamma - bin_centres(n)):  # the lo, then the hi neighbour
        lo, hi = exit_orientations(pf.eta_lifted(lifted), gamma, exit)
        out |= meets_bins(lo, np.where(clean[lifted % pf.n_stable], hi, lo + 360.0), n)
    return _ro(out, bool, copy=False)


def _row_classes(m: np.ndarray):
    """The distinct rows of a Boolean matrix and each row's class index."""
    packed = np.ascontiguousarray(np.packbits(m, axis=1))
    keys = packed.view(np.dtype((np.void, packed.shape[1]))).reshape(-1)
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return m[first], inverse.reshape(-1)


def _or_rows(select: np.ndarray, words: np.ndarray) -> np.ndarray:
    """Per row of ``select``, the bitwise OR of the rows of ``words`` it selects."""
    out = np.zeros((len(select), words.shape[1]), dtype=words.dtype)
    step = max(1, (1 << 21) // words.size)  # bounds the gathered temporary
    for r0 in range(0, len(select), step):
        i, j = np.nonzero(select[r0:r0 + step])
        if len(i):
            starts = np.flatnonzero(np.diff(i, prepend=-1))
            out[r0 + i[starts]] = np.bitwise_or.reduceat(words[j], starts, axis=0)
    return out


def bool_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``C[i, f] = OR_x a[i, x] AND b[x, f]``, exact and BLAS-free.

    Configuration maps and their products have few distinct rows (one per
    kernel, plus breakpoint rows): group the columns of ``a`` by the row class
    of ``b``, then OR the bit-packed class rows of ``b`` per distinct row of ``a``.

    Parameters
    ----------
    a, b : numpy.ndarray of bool
        Boolean matrices of shapes ``(p, q)`` and ``(q, r)``.

    Returns
    -------
    numpy.ndarray of bool
        Their Boolean product, shape ``(p, r)``.
    """
    if 0 in a.shape or b.shape[1] == 0:
        return np.zeros((a.shape[0], b.shape[1]), dtype=bool)
    rows_a, class_a = _row_classes(a)
    rows_b, class_b = _row_classes(b)
    order = np.argsort(class_b, kind="stable")
    starts = np.searchsorted(class_b[order], np.arange(len(rows_b)))
    reach = np.logical_or.reduceat(rows_a[:, order], starts, axis=1)  # (distinct a) x (distinct b)
    words = np.packbits(np.pad(rows_b, ((0, 0), (0, -b.shape[1] % 64))), axis=1).view(np.uint64)
    packed = _or_rows(reach, words)
    return np.unpackbits(packed.view(np.uint8), axis=1, count=b.shape[1]).view(bool)[class_a]


def compose(*maps) -> np.ndarray:
    """Boolean product of sampled ``N x N`` maps, first fence first (the seed's ``M2 M1``).

    ``compose(M1, M2)[i, f] = OR_a M1[i, a] AND M2[a, f]``; the result is read-only.

    Parameters
    ----------
    *maps : numpy.ndarray of bool
        Sampled maps of shape ``(N, N)`` (rows: orientation bins before, columns: after),
        first fence first.

    Returns
    -------
    numpy.ndarray of bool
        The ``N x N`` map of the whole sequence, read-only.

    Examples
    --------
    >>> a = np.array([[1, 0], [1, 0]], dtype=bool)
    >>> b = np.array([[0, 1], [1, 0]], dtype=bool)
    >>> compose(a, b).astype(int).tolist()
    [[0, 1], [0, 1]]
    """
    if not maps:
        raise InvalidArgumentError("compose needs at least one sampled map, got none")
    mats = [np.asarray(m) for m in maps]
    n = mats[0].shape[0] if mats[0].ndim == 2 else -1
    for i, m in enumerate(mats):
        if m.dtype != bool or m.shape != (n, n):
            raise InvalidArgumentError(f"map {i} must be a square Boolean matrix like map 0 ({n} x {n}), "
                             f"got {m.dtype} of shape {m.shape}")
    out = mats[0]
    for m in mats[1:]:
        out = bool_product(out, m)
    return _ro(out, bool, copy=len(mats) == 1)
