"""The shortest feeder over continuous fence angles (no grid), exact under every exit model.

This module is the ``belt`` search and the common result; ``fence`` and ``band``, where
consecutive fences interact, are searched by :mod:`feeder_opt.search.chain` (its
docstring explains that search) and finished here the same way.

Why cells and not class polytopes
---------------------------------
Under ``belt`` a part leaves fence ``i`` in exactly ``theta_B = 270 - sigma*90 - eta``,
whatever ``|gamma_i|`` is (docs/model.md, section 3), so the next fence sees

    ``nu = eta + sigma_i * (90 + x_{i+1})``,   ``x_{i+1} = |gamma_{i+1}|``.

The image of ``S_i`` depends on **one** magnitude, the next fence's; ``S_1`` depends on
none. The magnitudes never interact, the class polytope of :mod:`feeder_opt.robust`
is a box, and an LP per code-set sequence would be wasted work. The search therefore
works on cells: for a fence on side ``-sigma`` after side ``sigma`` the critical
magnitudes are where some stable edge ``eta`` of side ``sigma`` meets a breakpoint
``b`` of side ``-sigma``,

    ``x = sigma*(b - eta) - 90  (mod 360)``,

plus the range ends and the jam limit ``atan(mu)`` (open). Inside one open cell every
edge's image is constant; at a critical point each image can only grow (a contact
normal on a breakpoint goes both ways), so a point is never better than its cells.
One candidate per open cell (its midpoint) per side, fed to the exact arc search of
:mod:`feeder_opt.search.bfs`, gives the shortest feeder over the continuum; a second
search that adds the critical points themselves checks that nothing degenerate is
shorter (and would be reported ``degenerate`` if it were).

Each fence's interval (its equivalence class) is then the largest interval around its
angle in which no edge of the *actual* ``S_{i-1}`` meets a breakpoint: open at
critical ends, closed at the range ends (fence 1: the whole range). The returned
angles are the intervals' midpoints, the max-margin point of the box (every fence
may be off by its half-width, which is what the margin LP gives for a box).

Scope: an outline tolerance is refused with :class:`~feeder_opt.errors.InvalidArgumentError`.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]], name="rect")
>>> r = continuous_feeder(rect, FeederModel(friction=0.0, exit="belt"))
>>> r.design.n_fences, r.degenerate
(2, False)
>>> [tuple(round(v, 3) for v in iv) for iv in r.intervals]
[(20.0, 70.0), (26.565, 63.435)]
>>> r = continuous_feeder(rect, FeederModel(friction=0.0, exit="fence"))
>>> [tuple(round(v, 3) for v in iv) for iv in r.intervals]  # x1 + x2 below 63.435: a box in that triangle
[(20.0, 31.717), (20.0, 31.717)]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..constants import tol
from ..errors import InvalidArgumentError
from ..geometry.polygon import Part
from ..mechanics.push import friction_angle, push_function
from ..validate import model_arg, part_arg
from .bfs import Search
from .design import FeederDesign, Fence, design_from_fences
from .model import FeederModel
from .tables import Side, Transitions
from .verify import edge_sets

__all__ = ["ContinuousResult", "continuous_feeder", "critical_magnitudes", "check_continuous"]


@dataclass(frozen=True)
class ContinuousResult:
    """The shortest feeder over the continuum of ``--angles``.

    Attributes
    ----------
    design : FeederDesign
        Verified at the returned angles (the intervals' midpoints).
    intervals : tuple of (float, float)
        Per fence, the magnitudes ``|gamma|`` it may take (open at a critical end,
        closed at a range end); ``interval_open`` says which ends are open. Under
        ``fence`` and ``band`` the class couples neighbours (their sum is bounded), and
        the intervals are the widest box around the returned angles inside it: every
        fence anywhere in its interval at once.
    interval_open : tuple of (bool, bool)
    degenerate : bool
        True when only a critical angle (zero margin) gives a design this short.
    grid_n_fences : int or None
        The grid search's length at ``model.angle_step`` (None: no grid feeder).
    """

    design: FeederDesign
    intervals: tuple = ()
    interval_open: tuple = ()
    degenerate: bool = False
    grid_n_fences: int | None = None

    @property
    def margin_deg(self) -> float:
        """The largest error every fence may have at once: the narrowest half-width."""
        return min(((hi - lo) / 2 for lo, hi in self.intervals), default=0.0)


def check_continuous(part: Part, model: FeederModel) -> None:
    """Refuse what the continuous search is not exact for (one-line :class:`InvalidArgumentError`).

    Parameters
    ----------
    part : Part
        The part to design for.
    model : FeederModel
        The feeder model asked for.

    Returns
    -------
    None
        Returns only when the continuous search is exact for them.

    Raises
    ------
    InvalidArgumentError
        An outline tolerance (on the part or the model).
    """
    if model.outline_tol > 0 or part.outline_tol > 0:
        raise InvalidArgumentError("--continuous does not take an outline tolerance yet")


def _wrap_mag(x: np.ndarray) -> np.ndarray:
    return np.mod(x, 360.0)


def critical_magnitudes(part: Part, mu: float, sigma_prev: int, etas=None) -> np.ndarray:
    """Magnitudes ``x`` in ``(0, 90)`` where a fence after side ``sigma_prev`` changes an image (``belt``).

    ``etas``: the stable edge normals of side ``sigma_prev`` to consider (default: all).

    Parameters
    ----------
    part : Part
        The part.
    mu : float
        Fence friction.
    sigma_prev : int
        Side of the previous fence (``+1`` left, ``-1`` right).
    etas : array_like, optional
        Stable edge normals (degrees, body frame) of that side to consider.

    Returns
    -------
    numpy.ndarray
        The critical fence magnitudes ``|gamma|`` in degrees, in ``(0, 90)``, sorted, unique.

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> sq = make_part([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> critical_magnitudes(sq, 0.0, 1).round(6).tolist()  # corners at 45 deg from the edge normals
    [45.0]
    """
    here, there = push_function(part, sigma_prev, mu), push_function(part, -sigma_prev, mu)
    if here.tumbles or there.tumbles:
        return np.array([], dtype=float)
    eta = np.asarray(here.eta if etas is None else etas, dtype=float)
    b = np.asarray(there.critical_points(), dtype=float)
    x = _wrap_mag(sigma_prev * (b[None, :] - eta[:, None]) - 90.0).ravel()
    x = x[(x > 0) & (x < 90)]
    return np.unique(np.round(x, 12))


def _bounds(model: FeederModel):
    """``(lo, hi, lo_open)``: the magnitude range minus the jam range."""
    phi = friction_angle(model.friction)
    if model.angle_min > phi:
        return model.angle_min, model.angle_max, False
    return phi, model.angle_max, True


def _candidates(crit: np.ndarray, model: FeederModel, with_points: bool) -> np.ndarray:
    """One magnitude per open cell of ``crit`` in the range (plus the critical points if asked), steepest first."""
    lo, hi, lo_open = _bounds(model)
    if hi < lo or (lo_open and hi <= lo):
        return np.array([], dtype=float)
    inner = crit[(crit > lo + tol.angle_deg) & (crit < hi - tol.angle_deg)]
    ends = np.concatenate([[lo], inner, [hi]])
    out = list((ends[:-1] + ends[1:]) / 2) if hi > lo else [hi]
    if with_points:
        out += list(inner) + ([] if lo_open else [lo]) + [hi]
    return np.array(sorted(set(float(v) for v in out), reverse=True))


class CellTransitions(Transitions):
    """:class:`Transitions` whose per-side candidate angles are one per cell (``belt`` only)."""

    def __init__(self, part: Part, model: FeederModel, with_points: bool = False):
        super().__init__(part, model)
        for sigma in (1, -1):
            old = self.sides[sigma]
            crit = critical_magnitudes(part, model.friction, -sigma)
            mags = _candidates(crit, model, with_points) if old.pf.n_stable else np.array([], dtype=float)
            self.sides[sigma] = Side(sigma, old.pf, sigma * mags, np.ones((len(mags), old.K), dtype=bool))
        self._number_angles()


def _search(part: Part, model: FeederModel, with_points: bool):
    T = CellTransitions(part, model, with_points)
    S = Search(T)
    S.run()
    if not S.goals:
        return None, S
    return [float(T.angles[S.gi[n]]) for n in S.path(S.goals[0])], S


def _interval(x: float, crit: np.ndarray, model: FeederModel):
    """The largest interval of magnitudes around ``x`` free of ``crit``: ``((lo, hi), (lo_open, hi_open))``."""
    lo, hi, lo_open = _bounds(model)
    below = crit[crit < x - tol.angle_deg]
    above = crit[crit > x + tol.angle_deg]
    a, a_open = (float(below.max()), True) if len(below) and below.max() >= lo else (lo, lo_open)
    b, b_open = (float(above.min()), True) if len(above) and above.min() <= hi else (hi, False)
    return (a, b), (a_open, b_open)


def _classes(part: Part, model: FeederModel, fences):
    """Per fence: its interval of magnitudes (see module docstring)."""
    sets = edge_sets(part, model.friction, model.exit, fences)
    lo, hi, lo_open = _bounds(model)
    out = [((lo, hi), (lo_open, False))]
    for i in range(1, len(fences)):
        sp = 1 if fences[i - 1] > 0 else -1
        pf = push_function(part, sp, model.friction)
        crit = critical_magnitudes(part, model.friction, sp, etas=pf.eta[sorted(sets[i - 1])])
        out.append(_interval(abs(fences[i]), crit, model))
    return out


def _belt(part: Part, model: FeederModel):
    """``(signed angles, classes, degenerate, states, expanded, seconds)`` under ``belt``, or None."""
    fences, S = _search(part, model, with_points=False)
    pts, S2 = _search(part, model, with_points=True)
    if fences is None and pts is None:
        return None
    degenerate = pts is not None and (fences is None or len(pts) < len(fences))
    if degenerate:
        fences = pts
    classes = _classes(part, model, fences) if not degenerate else [((abs(f), abs(f)), (False, False)) for f in fences]
    mids = [math.copysign((a + b) / 2, f) for f, ((a, b), _) in zip(fences, classes, strict=True)]
    return mids, classes, degenerate, len(S2.gi), S.expanded + S2.expanded, S.seconds + S2.seconds


def _chain(part: Part, model: FeederModel):
    """The same as :func:`_belt` under ``fence`` and ``band`` (:mod:`feeder_opt.search.chain`)."""
    import time

    from .chain import chain_search, max_margin

    t0 = time.perf_counter()
    c, expanded, states = chain_search(part, model, bands=False)
    depth = model.max_fences if c is None else len(c.var) - 1
    if depth >= 1:  # anything shorter through a zero-width cell (a 1e-9 band round a critical value)?
        c2, e2, s2 = chain_search(part, model.replace(max_fences=depth), bands=True)
        expanded, states = expanded + e2, states + s2
        c = c2 if c2 is not None else c
    if c is None:
        return None
    x, t, half, opened = max_margin(c)
    sig = [c.sigma1 * (-1) ** i for i in range(len(x))]
    classes = [((xi - h, xi + h), o) for xi, h, o in zip(x, half, opened, strict=True)]
    degenerate = c.degenerate or t <= tol.angle_deg
    signed = [s * xi for s, xi in zip(sig, x, strict=True)]
    return signed, classes, degenerate, states, expanded, time.perf_counter() - t0


def continuous_feeder(part: Part, model: FeederModel | None = None, *, compare_grid: bool = True):
    """The shortest feeder for ``part`` with fence magnitudes anywhere in ``[angle_min, angle_max]``.

    Parameters
    ----------
    part : Part
        The part (without an outline tolerance).
    model : FeederModel
        Any exit model; ``angle_step`` is used only for the grid comparison.
    compare_grid : bool
        Also run the grid search at ``model.angle_step`` and record its length.

    Returns
    -------
    ContinuousResult or FeederDesign
        A :class:`ContinuousResult`, or the grid's infeasible :class:`FeederDesign`
        when no feeder exists over the continuum either.

    Raises
    ------
    InvalidArgumentError
        For an outline tolerance.
    """
    part, model = part_arg(part), model_arg(model)
    check_continuous(part, model)
    found = _belt(part, model) if model.exit == "belt" else _chain(part, model)
    grid = None
    if compare_grid or found is None:
        from .design import shortest_feeder

        g = shortest_feeder(part, model)
        if found is None:
            return g
        grid = g.n_fences
    mids, classes, degenerate, states, expanded, seconds = found
    d = design_from_fences(part, model, mids, states=states, expanded=expanded, seconds=seconds)
    d = replace(d, fences=tuple(Fence(g, (b - a) / 2) for g, ((a, b), _) in zip(mids, classes, strict=True)))
    degenerate = degenerate or any(b <= a for (a, b), _ in classes)  # e.g. --angles 30:30: one angle only
    r = ContinuousResult(d, tuple(c[0] for c in classes), tuple(c[1] for c in classes), degenerate, grid)
    return replace(r, design=replace(d, continuous=r))  # r.design.continuous: the same classes


def continuous_text(r: ContinuousResult) -> list[str]:
    """The classes, the margin, degeneracy and the grid's length where longer, as sentences.

    Parameters
    ----------
    r : ContinuousResult
        The result of the continuous search.

    Returns
    -------
    list of str
        Sentences for the CLI and the report.
    """
    ivs = ", ".join(f"{'(' if o[0] else '['}{lo:.4f}, {hi:.4f}{')' if o[1] else ']'}"
                    for (lo, hi), o in zip(r.intervals, r.interval_open, strict=True))
    out = [f"over continuous angles the fence magnitudes may lie in {ivs} (margin {r.margin_deg:.4f} deg)"]
    if r.degenerate:
        out.append("a fence has a single angle (zero margin): the design is degenerate")
    model, n = r.design.model, r.design.n_fences
    assert n is not None  # a continuous result is a feeder
    narrow = min(hi - lo for lo, hi in r.intervals)
    grid = r.grid_n_fences
    if grid is None:
        out.append(f"the {model.angle_step:g}-degree grid has no feeder within {model.max_fences} fences "
                   f"(narrowest class here: {narrow:.4f} deg)")
    elif grid > n:
        out.append(f"the {model.angle_step:g}-degree grid needs {grid} fences, not {n}: "
                   f"it misses a class (narrowest here: {narrow:.4f} deg)")
    return out


def continuous_json(r: ContinuousResult) -> dict:
    """Fields added to the design JSON by ``--continuous``.

    Parameters
    ----------
    r : ContinuousResult
        The result of the continuous search.

    Returns
    -------
    dict
        ``continuous``, ``degenerate``, ``intervals_deg``, ``interval_open``,
        ``continuous_margin_deg`` and, when the grid needs more fences or none, ``grid_n_fences``.
    """
    out = {"continuous": True, "degenerate": r.degenerate,
           "intervals_deg": [[float(a), float(b)] for a, b in r.intervals],
           "interval_open": [[bool(a), bool(b)] for a, b in r.interval_open],
           "continuous_margin_deg": float(r.margin_deg)}
    grid, n = r.grid_n_fences, r.design.n_fences
    assert n is not None  # a continuous result is a feeder
    if grid is None or grid > n:
        out["grid_n_fences"] = grid
    return out
