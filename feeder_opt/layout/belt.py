"""Where the belt, its fences and the part are (top view, docs/model.md section 1): the one layout computation.

Pure geometry, no drawing: ``x`` across the belt (left wall at ``x = 0``),
``y`` upstream, the belt moving toward ``-y``. Fence ``gamma > 0`` hangs from
the left wall and slopes downstream to the right; ``gamma < 0`` from the right
wall. Every fence spans the belt up to a **free gap** at the far wall, through
which the part passes onto the next fence: the part's diameter ``2a`` (``a``
the radius of the part about its centre of mass) plus the clearance ``C``
(default ``a / 2``, so the gap is :data:`GAP` radii). The part lands on the
next fence within one gap of that fence's wall (the first fence: parts are fed
in beside its wall, e.g. by a guide rail). Each fence meets its wall one radius
below the end of the fence above it, or lower where the fence is so shallow
that the end above would stand less than a free gap off its face (the part
slides along it under that end).

Along a fence the part needs the push of :func:`~feeder_opt.mechanics.fence_length`
(docs/model.md section 7, for starts at least :data:`MARGIN_DEG` from a breakpoint):
while it is pushed the belt moves ``belt_travel`` and, since the fence removes
only the normal component ``v cos(gamma)`` of the belt's velocity, the part
slides along the fence by at most ``belt_travel * sin|gamma|`` (less with
friction). Past that **push stretch** the fence goes on for the **exit
stretch**, one part radius ``a``, so that the part has finished turning before
its edge reaches the end. A fence therefore needs the straight length
``gap / cos|gamma| + slide + a`` from its wall.

Under the ``belt`` exit model each fence ends in a **curved tail** (Brokowski
et al.), :mod:`feeder_opt.layout.tail` (the one tail geometry, which the
simulator builds too): an arc tangent to the fence that turns it to 1 degree
short of belt-parallel, then a straight guide of 4 part radii at that angle.
The tail takes :func:`~feeder_opt.layout.tail.tail_width` (half a part radius)
of the belt's width, so the straight part is shorter by that over ``cos|gamma|``.

A belt of width ``W`` fits a fence iff
``W >= 2 gap + (slide + a) cos|gamma| + tail width`` (:attr:`FenceGeometry.min_width`);
:func:`belt_layout` raises :class:`~feeder_opt.errors.LayoutFitError` naming
the first fence that does not fit and the smallest width that works. Without a
width it chooses the least that fits (at least :data:`MIN_WIDTH` radii).

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel, shortest_feeder
>>> rect = make_part([[0, 0], [40, 0], [40, 20], [0, 20]], name="rect")
>>> lay = belt_layout(shortest_feeder(rect, FeederModel()))
>>> [f.side for f in lay.fences], lay.fences[0].wall_end[0], lay.fences[1].wall_end[0] == lay.width
(['left', 'right'], 0.0, True)
>>> all(f.push_end <= f.length for f in lay.fences), lay.chosen
(True, True)
>>> belt_layout(shortest_feeder(rect, FeederModel()), width=50)
Traceback (most recent call last):
...
feeder_opt.errors.LayoutFitError: rect: fence 1 (+70 deg, left) does not fit a 50 mm belt: the smallest belt width that works is 232.9 mm
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidArgumentError, LayoutFitError
from ..geometry.angles import rad
from ..mechanics.fence_length import FenceLength, fence_length
from .tail import tail_points, tail_radius, tail_sweep_deg, tail_width

__all__ = ["GAP", "MIN_WIDTH", "MARGIN_DEG", "EXIT_STRETCH", "FenceGeometry", "BeltLayout",
           "belt_layout", "placed_outline", "fence_lengths", "slide_length", "min_belt_width"]

GAP = 2.5  # default free gap at the far wall, in part radii (diameter + clearance a/2)
MIN_WIDTH = 8.0  # least belt width chosen, in part radii
MARGIN_DEG = 1.0  # fence lengths hold for starts at least this far from a breakpoint
EXIT_STRETCH = 1.0  # straight fence beyond the push stretch, in part radii


@dataclass(frozen=True)
class FenceGeometry:
    """One fence: ends, direction, the stretch the push bound needs, its tail and the gaps.

    ``wall_end`` is the mounting point on the wall, ``free_end`` the end of the
    straight part; ``push_start``, ``push_end``, ``length`` and
    ``required_length`` are distances along the fence from its wall end;
    ``bound`` is None when the push is unbounded or cannot be estimated.
    ``tail`` holds the points of the curved tail from ``free_end`` (empty
    without one; :func:`~feeder_opt.layout.tail.tail_points`: the arc's
    vertices, then the guide's end), ``tail_radius`` its arc's radius; ``free_gap`` is the distance across the belt from the
    fence's end (tail included) to the far wall; ``to_next`` the distance
    along the belt from that end down to the next fence (None for the last).
    """

    index: int
    gamma: float
    side: str
    wall_end: tuple
    free_end: tuple
    direction: tuple
    normal: tuple
    length: float
    push_start: float
    push_end: float
    bound: FenceLength | None
    required_length: float = 0.0
    min_width: float = 0.0
    tail: tuple = ()
    tail_radius: float | None = None
    free_gap: float = 0.0
    to_next: float | None = None

    @property
    def end(self) -> tuple:
        """Where the fence ends: its tail's end, else its free end."""
        return self.tail[-1] if self.tail else self.free_end

    @property
    def tail_length(self) -> float:
        """Length of the curved tail along its face, arc and guide (0 without one)."""
        if not self.tail:
            return 0.0
        return self.tail_radius * rad(tail_sweep_deg(self.gamma)) + math.dist(self.tail[-2], self.tail[-1])


@dataclass(frozen=True)
class BeltLayout:
    """The belt ``0 <= x <= width``, ``bottom <= y <= top``, its fences and the final part pose.

    ``chosen`` says the width was chosen by :func:`belt_layout` (no width
    given); ``min_width`` is the least belt width the feeder fits.
    """

    width: float
    top: float
    bottom: float
    radius: float
    fences: tuple
    final_centre: tuple | None
    final_orientation: float | None
    gap: float = 0.0
    clearance: float = 0.0
    min_width: float = 0.0
    chosen: bool = True
    margin_deg: float = MARGIN_DEG


def fence_lengths(part, fences, mu: float, margin_deg: float = MARGIN_DEG) -> list:
    """Per fence, its :class:`FenceLength` (None where the bound is unbounded or undefined).

    Parameters
    ----------
    part : Part
        The part.
    fences : sequence of Fence
        The design's fences.
    mu : float
        Fence friction.
    margin_deg : float
        As in :func:`~feeder_opt.mechanics.fence_length.fence_length`.

    Returns
    -------
    list of FenceLength or None
        One per fence.
    """
    out = []
    for f in fences:
        try:
            fl = fence_length(part, f.angle, mu, margin_deg=margin_deg)
        except ValueError:
            fl = None
        out.append(fl if fl is not None and math.isfinite(fl.push_distance) else None)
    return out


def slide_length(fl: FenceLength | None) -> float:
    """How far the part may slide along the fence while it turns (0 when unknown).

    Parameters
    ----------
    fl : FenceLength or None
        The fence's length bound.

    Returns
    -------
    float
        Part units.
    """
    return 0.0 if fl is None else fl.belt_travel * math.sin(rad(abs(fl.gamma_deg)))


def _tail_width(gamma: float, a: float, tails: bool) -> float:
    return tail_width(gamma, a) if tails else 0.0


def min_belt_width(gamma: float, fl, a: float, gap: float, tails: bool) -> float:
    """The least belt width a fence fits: ``2 gap + (slide + a) cos|gamma| + tail width``.

    Parameters
    ----------
    gamma : float
        The fence angle in degrees.
    fl : FenceLength or None
        Its length bound (None: no slide).
    a : float
        The part's radius.
    gap : float
        Free gap at the fence ends.
    tails : bool
        Whether the fence has a curved tail (``belt``).

    Returns
    -------
    float
        Part units.
    """
    need = slide_length(fl) + EXIT_STRETCH * a
    return 2.0 * gap + need * math.cos(rad(abs(gamma))) + _tail_width(gamma, a, tails)


def _fence(i: int, gamma: float, y0: float, width: float, a: float, fl, gap: float, tails: bool) -> FenceGeometry:
    g = rad(abs(gamma))
    left = gamma > 0
    t = (math.cos(g), -math.sin(g)) if left else (-math.cos(g), -math.sin(g))
    n = (math.sin(rad(gamma)), math.cos(rad(gamma)))
    wall = (0.0, y0) if left else (width, y0)
    length = (width - gap - _tail_width(gamma, a, tails)) / math.cos(g)
    free = (wall[0] + length * t[0], wall[1] + length * t[1])
    start = gap / math.cos(g)
    required = start + slide_length(fl) + EXIT_STRETCH * a
    tail = tail_points(free, gamma, a) if tails else ()
    return FenceGeometry(i, float(gamma), "left" if left else "right", wall, free, t, n, length,
                         start, min(start + slide_length(fl), length), fl, required_length=required,
                         min_width=min_belt_width(gamma, fl, a, gap, tails), tail=tail,
                         tail_radius=tail_radius(gamma, a) if tails else None, free_gap=gap)


def _below(prev: FenceGeometry, gamma: float, width: float, a: float, gap: float) -> float:
    """Where the fence after ``prev`` meets its wall (its ``y``).

    One radius below ``prev``'s end, and lower still if that leaves less than the
    free gap between ``prev`` and the new fence's face. A part sliding along the
    new fence passes under ``prev``'s free end (and tail), so every point of
    ``prev`` must stand at least ``gap`` (the part's diameter plus the clearance)
    off the new fence's face, measured along its normal. A steep fence has that
    with the radius to spare; a shallow one does not (20 degrees after -68: 1.79
    radii), and the part was pinned between the two fences (README, simulation).
    """
    g = rad(gamma)
    n = (math.sin(g), math.cos(g))  # the new fence's normal, upstream
    xw = 0.0 if gamma > 0 else width
    points = [prev.wall_end, prev.free_end, *prev.tail]
    clear = min(p[1] + (p[0] - xw) * n[0] / n[1] - gap / n[1] for p in points)
    return min(prev.end[1] - a, clear)


def placed_outline(points, com, theta_deg: float, centre) -> np.ndarray:
    """Body-frame ``points`` (file frame, centre of mass ``com``) turned to ``theta`` and moved to ``centre``.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Points in the part file's frame.
    com : array_like, shape (2,)
        The part's centre of mass in that frame.
    theta_deg : float
        The part's orientation in degrees.
    centre : array_like, shape (2,)
        Where the centre of mass goes.

    Returns
    -------
    ndarray, shape (n, 2)
        The points on the belt.
    """
    c, s = math.cos(rad(theta_deg)), math.sin(rad(theta_deg))
    q = np.asarray(points, dtype=float) - np.asarray(com, dtype=float)
    return q @ np.array([[c, s], [-s, c]]) + np.asarray(centre, dtype=float)


def resting_centre(part, fence: FenceGeometry, edge: int, theta_deg: float, a: float):
    """Centre of the part resting flush on ``fence`` with hull ``edge``, at orientation ``theta``, near its end.

    Parameters
    ----------
    part : Part
        The part.
    fence : FenceGeometry
        The fence, in the layout frame (mm).
    edge : int
        The hull edge lying flush on the fence.
    theta_deg : float
        The part's world orientation in degrees.
    a : float
        The part's hull radius, in layout units: the part stops ``0.15 a`` short of the fence end.

    Returns
    -------
    tuple of float
        The centre of mass ``(x, y)`` in the layout frame.
    """
    hull = placed_outline(part.hull, part.com, theta_deg, (0.0, 0.0))
    p, q = hull[edge], hull[(edge + 1) % len(hull)]
    half = 0.5 * float(np.hypot(*(q - p)))
    s = fence.length - half - 0.15 * a
    contact = np.array(fence.wall_end) + s * np.array(fence.direction)
    return tuple(float(v) for v in contact - 0.5 * (p + q))


def _check_fit(design, bounds, a, gap, tails, width):
    needs = [min_belt_width(f.angle, fl, a, gap, tails) for f, fl in zip(design.fences, bounds, strict=True)]
    least = max(needs)
    if width is not None and width < least:
        i = next(k for k, w in enumerate(needs) if w > width)
        f, units = design.fences[i], design.part.units
        raise LayoutFitError(f"{design.part.label}: fence {i + 1} ({f.angle:+g} deg, {f.side}) does not fit a "
                             f"{width:g} {units} belt: the smallest belt width that works is "
                             f"{math.ceil(least * 10) / 10:g} {units}")
    return least


def belt_layout(design, *, margin_deg: float = MARGIN_DEG, width: float | None = None,
                clearance: float | None = None) -> BeltLayout:
    """The top view of a feasible design's feeder (see the module docstring).

    Parameters
    ----------
    design : FeederDesign
        A feasible design.
    margin_deg : float
        Fence lengths hold for start orientations this far from a breakpoint.
    width : float, optional
        The belt width (part units); default: the least that fits, at least
        :data:`MIN_WIDTH` part radii.
    clearance : float, optional
        Free gap beyond the part's diameter at every fence end (default ``a / 2``).

    Returns
    -------
    BeltLayout
        The belt width, clearance and every fence's position and length, in part units.

    Raises
    ------
    ValueError
        The design is infeasible, or ``width`` / ``clearance`` is not a finite positive number.
    LayoutFitError
        The belt is narrower than a fence needs (names the fence and the least width).
    """
    if not design.feasible:
        raise InvalidArgumentError("only a feasible design has fences to lay out")
    part = design.part
    a = float(part.geometry.radius)
    c = 0.5 * a if clearance is None else float(clearance)
    for what, v in (("clearance", c), ("belt width", width)):
        if v is not None and not (math.isfinite(v) and v >= 0 and (what == "clearance" or v > 0)):
            raise InvalidArgumentError(f"{what} must be a finite number {'>= 0' if what == 'clearance' else '> 0'}, got {v!r}")
    gap, tails = 2.0 * a + c, design.model.exit == "belt"
    bounds = fence_lengths(part, design.fences, design.model.friction, margin_deg)
    least = _check_fit(design, bounds, a, gap, tails, width)
    need = max((slide_length(fl) * math.cos(rad(abs(f.angle))) for f, fl in zip(design.fences, bounds, strict=True)),
               default=0.0)
    w = width if width is not None else max(MIN_WIDTH * a, 2 * GAP * a + need + a, least)
    fences: list[FenceGeometry] = []
    y0 = 0.0
    for i, (f, fl) in enumerate(zip(design.fences, bounds, strict=True)):
        if fences:
            y0 = _below(fences[-1], f.angle, w, a, gap)
        fences.append(_fence(i + 1, f.angle, y0, w, a, fl, gap, tails))
    for i in range(len(fences) - 1):  # down the belt from a fence's end to the next fence under it
        nxt, end = fences[i + 1], fences[i].end
        drop = end[1] - (nxt.wall_end[1] - abs(end[0] - nxt.wall_end[0]) * math.tan(rad(abs(nxt.gamma))))
        fences[i] = _replace(fences[i], to_next=float(drop))
    centre = resting_centre(part, fences[-1], design.final_edge, design.final_orientation, a)
    return BeltLayout(width=w, top=4.5 * a, bottom=min(fences[-1].end[1], centre[1]) - 4.0 * a,
                      radius=a, fences=tuple(fences), final_centre=centre,
                      final_orientation=float(design.final_orientation), gap=gap, clearance=c,
                      min_width=least, chosen=width is None, margin_deg=float(margin_deg))


def _replace(fg: FenceGeometry, **changes) -> FenceGeometry:
    from dataclasses import replace

    return replace(fg, **changes)
