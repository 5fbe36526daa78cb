"""Where the report draws the belt, its fences and the part (top view, docs/model.md section 1).

Pure geometry, no drawing: ``x`` across the belt (left wall at ``x = 0``),
``y`` upstream, the belt moving toward ``-y``. Fence ``gamma > 0`` hangs from
the left wall and slopes downstream to the right; ``gamma < 0`` from the right
wall. Every fence spans the belt up to a gap of :data:`GAP` part radii at the
far wall, through which the part passes onto the next fence; it lands there
about one gap from that fence's wall.

Along a fence the part needs the push of :func:`~feeder_opt.mechanics.fence_length`:
while it is pushed the belt moves ``belt_travel`` and, since the fence removes
only the normal component ``v cos(gamma)`` of the belt's velocity, the part
slides along the fence by at most ``belt_travel * sin|gamma|`` (less with
friction). The belt is made wide enough for that stretch to fit between the
landing point and the free end.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel, shortest_feeder
>>> rect = make_part([[0, 0], [40, 0], [40, 20], [0, 20]], name="rect")
>>> lay = belt_layout(shortest_feeder(rect, FeederModel()))
>>> [f.side for f in lay.fences], lay.fences[0].wall_end[0], lay.fences[1].wall_end[0] == lay.width
(['left', 'right'], 0.0, True)
>>> all(f.push_end <= f.length for f in lay.fences)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.angles import rad
from ..mechanics.fence_length import FenceLength, fence_length

__all__ = ["GAP", "FenceGeometry", "BeltLayout", "belt_layout", "placed_outline", "fence_lengths", "slide_length"]

GAP = 2.5  # free-end gap at the far wall, in part radii
MIN_WIDTH = 8.0  # least belt width, in part radii
MARGIN_DEG = 1.0  # fence lengths hold for starts at least this far from a breakpoint


@dataclass(frozen=True)
class FenceGeometry:
    """One fence as drawn: ends, direction, and the stretch the push bound needs.

    ``push_start`` and ``push_end`` are distances along the fence from its wall
    end; ``bound`` is None when the push is unbounded or cannot be estimated.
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


@dataclass(frozen=True)
class BeltLayout:
    """The belt ``0 <= x <= width``, ``bottom <= y <= top``, its fences and the final part pose."""

    width: float
    top: float
    bottom: float
    radius: float
    fences: tuple
    final_centre: tuple | None
    final_orientation: float | None


def fence_lengths(part, fences, mu: float, margin_deg: float = MARGIN_DEG) -> list:
    """Per fence, its :class:`FenceLength` (None where the bound is unbounded or undefined)."""
    out = []
    for f in fences:
        try:
            fl = fence_length(part, f.angle, mu, margin_deg=margin_deg)
        except ValueError:
            fl = None
        out.append(fl if fl is not None and math.isfinite(fl.push_distance) else None)
    return out


def slide_length(fl: FenceLength | None) -> float:
    """How far the part may slide along the fence while it turns (0 when unknown)."""
    return 0.0 if fl is None else fl.belt_travel * math.sin(rad(abs(fl.gamma_deg)))


def _fence(i: int, gamma: float, y0: float, width: float, a: float, fl) -> FenceGeometry:
    g = rad(abs(gamma))
    left = gamma > 0
    t = (math.cos(g), -math.sin(g)) if left else (-math.cos(g), -math.sin(g))
    n = (math.sin(rad(gamma)), math.cos(rad(gamma)))
    wall = (0.0, y0) if left else (width, y0)
    length = (width - GAP * a) / math.cos(g)
    free = (wall[0] + length * t[0], wall[1] + length * t[1])
    start = GAP * a / math.cos(g)
    return FenceGeometry(i, float(gamma), "left" if left else "right", wall, free, t, n, length,
                         start, min(start + slide_length(fl), length), fl)


def placed_outline(points, com, theta_deg: float, centre) -> np.ndarray:
    """Body-frame ``points`` (file frame, centre of mass ``com``) turned to ``theta`` and moved to ``centre``."""
    c, s = math.cos(rad(theta_deg)), math.sin(rad(theta_deg))
    q = np.asarray(points, dtype=float) - np.asarray(com, dtype=float)
    return q @ np.array([[c, s], [-s, c]]) + np.asarray(centre, dtype=float)


def _final_centre(design, last: FenceGeometry, a: float):
    """Centre of the part resting flush on the last fence's free end at ``theta_F``."""
    part = design.part
    hull = placed_outline(part.hull, part.com, design.final_orientation, (0.0, 0.0))
    e = design.final_edge
    p, q = hull[e], hull[(e + 1) % len(hull)]
    half = 0.5 * float(np.hypot(*(q - p)))
    s = last.length - half - 0.15 * a
    contact = np.array(last.wall_end) + s * np.array(last.direction)
    return tuple(float(v) for v in contact - 0.5 * (p + q))


def belt_layout(design, *, margin_deg: float = MARGIN_DEG) -> BeltLayout:
    """The top view of a feasible design's feeder (see the module docstring)."""
    if not design.feasible:
        raise ValueError("only a feasible design has fences to lay out")
    part = design.part
    a = float(part.geometry.radius)
    bounds = fence_lengths(part, design.fences, design.model.friction, margin_deg)
    need = max((slide_length(fl) * math.cos(rad(abs(f.angle))) for f, fl in zip(design.fences, bounds)),
               default=0.0)
    width = max(MIN_WIDTH * a, 2 * GAP * a + need + a)
    fences, y0 = [], 0.0
    for i, (f, fl) in enumerate(zip(design.fences, bounds)):
        fg = _fence(i + 1, f.angle, y0, width, a, fl)
        fences.append(fg)
        y0 = fg.free_end[1] - a  # the next fence starts just below this one's free end
    centre = _final_centre(design, fences[-1], a)
    return BeltLayout(width=width, top=4.5 * a, bottom=min(fences[-1].free_end[1], centre[1]) - 4.0 * a,
                      radius=a, fences=tuple(fences), final_centre=centre,
                      final_orientation=float(design.final_orientation))
