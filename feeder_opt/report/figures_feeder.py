"""Figures of the feeder itself: (b) the belt from above, (c) the configuration maps."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.text import Text

from ..constants import tol
from ..configmap import compose, sampled_map
from ..geometry.angles import rad, wrap180, wrap360
from .canvas import FINAL, INK, LEFT, MUTED, RIGHT, ReportFigure, draw_part, finish, new_figure, style
from .layout import MARGIN_DEG, belt_layout, placed_outline

__all__ = ["belt_figure", "maps_figure", "MAP_BINS"]

MAP_BINS = 360  # 1-degree bins for the drawn maps
BELT_FACE = "#F3F4F6"
ENTRY_ORIENTATIONS = (35.0, 160.0)  # how the arriving parts are drawn (any would do)
DILATE = 1  # drawn map cells grow this many bins up and down, so that single orientations show
_GHOST = {"band": "; dashed: the other end of its exit band, belt-aligned",
          "belt": "; dashed: as the curved tail (drawn at each fence's free end) turns it out, belt-aligned",
          "fence": ""}


def _nice_length(x: float) -> float:
    """A round length near ``x`` (1, 2 or 5 times a power of ten)."""
    p = 10.0 ** math.floor(math.log10(x))
    return max(m * p for m in (1, 2, 5) if m * p <= x)


def _draw_belt(ax, lay, units: str, scale: float) -> None:
    w, top, bottom = lay.width, lay.top, lay.bottom
    a = lay.radius
    ax.fill_between([0, w], bottom, top, color=BELT_FACE, zorder=0, lw=0)
    for x in (0.0, w):
        ax.plot([x, x], [bottom, top], color=INK, lw=2.2, solid_capstyle="butt", zorder=1)
    ax.text(-0.35 * a, top, "left wall", rotation=90, ha="right", va="top", fontsize=9, color=LEFT)
    ax.text(w + 0.35 * a, top, "right wall", rotation=90, ha="left", va="top", fontsize=9, color=RIGHT)
    ax.text(0.5 * w, top + 0.5 * a, "parts arrive in any orientation", ha="center", va="bottom",
            fontsize=9, color=MUTED)
    ax.annotate("", xy=(0.5 * w, top - 3.0 * a), xytext=(0.5 * w, top - 1.0 * a), zorder=1,
                arrowprops=dict(arrowstyle="simple,head_width=1.2,head_length=1.2,tail_width=0.45",
                                color="#B8BEC8", lw=0))
    ax.text(0.5 * w, top - 3.2 * a, "belt", ha="center", va="top", fontsize=9, color=MUTED)
    bar = _nice_length(0.5 * w)
    yb = bottom - 0.5 * BAR_IN / scale
    ax.plot([0, bar], [yb, yb], color=INK, lw=1.6, solid_capstyle="butt")
    ax.text(bar + 0.06 / scale, yb, f"{bar:g} {units}", ha="left", va="center", fontsize=9)


def _draw_fence(ax, f, a: float, tail: bool = False) -> None:
    colour = LEFT if f.side == "left" else RIGHT
    (x0, y0), (x1, y1) = f.wall_end, f.free_end
    t = np.array(f.direction)
    ax.plot([x0, x1], [y0, y1], color=INK, lw=2.6, solid_capstyle="round", zorder=3)
    if f.tail:  # the curved tail of a belt exit (feeder_opt.layout.belt)
        ax.plot(*np.array(f.tail).T, color=INK, lw=2.6, solid_capstyle="round", zorder=3)
    if f.bound is not None and f.push_end > f.push_start:
        s, e = np.array(f.wall_end) + f.push_start * t, np.array(f.wall_end) + f.push_end * t
        ax.plot([s[0], e[0]], [s[1], e[1]], color=colour, lw=6.5, alpha=0.55, solid_capstyle="butt", zorder=2)
    sign = 1.0 if f.side == "left" else -1.0
    r = 2.2 * a  # the angle gamma, between the cross-belt axis and the fence
    ax.plot([x0, x0 + sign * 1.25 * r], [y0, y0], color=MUTED, lw=0.7, ls=(0, (2, 2)), zorder=2)
    g = abs(f.gamma)
    arc = np.linspace(0.0, g, 24)
    ax.plot(x0 + sign * r * np.cos(rad(arc)), y0 - r * np.sin(rad(arc)), color=colour, lw=1.0, zorder=2)
    mid = rad(g / 2)
    ax.text(x0 + sign * 1.3 * r * math.cos(mid), y0 - 1.3 * r * math.sin(mid), f"{g:.4g}°",
            fontsize=8.5, color=colour, ha="left" if sign > 0 else "right", va="center", zorder=4)
    label = f"{f.index}\n{f.gamma:+.2f}°\n{f.side}" + ("\n(push\nunbounded)" if f.bound is None else "")
    ax.text(x0 - sign * 1.0 * a, 0.5 * (y0 + y1), label, ha="right" if sign > 0 else "left", va="center",
            fontsize=9.5, color=colour, linespacing=1.25, fontweight="bold")


def _place(ax, part, theta, centre, **kw) -> None:
    draw_part(ax, placed_outline(part.vertices, part.com, theta, centre),
              [placed_outline(h, part.com, theta, centre) for h in part.holes], **kw)


def _draw_entry(ax, part, lay) -> None:
    a, w = lay.radius, lay.width
    for x, th in zip((0.2 * w, 0.8 * w), ENTRY_ORIENTATIONS, strict=True):
        _place(ax, part, th, (x, lay.top - 2.2 * a), alpha=0.45, z=2, lw=0.7)


def _exit_orientation(design):
    """The exit orientation that is not ``theta_F`` (band end or curved tail), or None."""
    lo, hi = design.exit_band
    th = design.final_orientation
    other = hi if abs(wrap180(lo - th)) < tol.angle_deg else lo
    return None if abs(wrap180(other - th)) < tol.angle_deg else other


def _draw_final(ax, design, lay, *, lw: float = 1.2, detail: bool = False) -> None:
    part, a = design.part, lay.radius
    c, th = lay.final_centre, lay.final_orientation
    last = lay.fences[-1]
    _place(ax, part, th, c, edge=FINAL, lw=lw, z=5)
    hull = placed_outline(part.hull, part.com, th, c)
    e = design.final_edge
    p, q = hull[e], hull[(e + 1) % len(hull)]
    ax.plot([p[0], q[0]], [p[1], q[1]], color=FINAL, lw=2.5 * lw, zorder=6)
    if not detail:
        return
    t = np.array(last.direction)
    ends = np.array(last.wall_end) + np.outer([last.length - 4.0 * a, last.length], t)
    ax.plot(ends[:, 0], ends[:, 1], color=INK, lw=2.6, solid_capstyle="round", zorder=3)
    if last.tail:  # the curved tail of a belt exit, from the one layout (feeder_opt.layout.belt)
        ax.plot(*np.array(last.tail).T, color=INK, lw=2.6, solid_capstyle="round", zorder=3)
    d = 0.55 * a
    ax.annotate("", xy=(c[0] + d * math.cos(rad(th)), c[1] + d * math.sin(rad(th))), xytext=c, zorder=7,
                arrowprops=dict(arrowstyle="-|>", color=FINAL, lw=0.9, shrinkA=0, shrinkB=0))
    other = _exit_orientation(design)
    if other is not None:
        _place(ax, part, other, (c[0], c[1] - 2.4 * a), face="none", edge=FINAL, lw=0.8, z=5, ls=(0, (3, 2)))


INSET_IN = 2.3  # close-up width (inches)
BAR_IN, TITLE_IN = 0.35, 0.62  # room below the belt for the scale bar, and above the close-up for its title


def _exit_inset(ax, design, lay, scale: float) -> None:
    """A close-up of the part leaving the last fence, below the belt's scale bar."""
    a = lay.radius
    cx, cy = lay.final_centre
    win_w, win_h = 5.0 * a, 5.6 * a
    size = INSET_IN / scale  # inset width in belt units
    top = lay.bottom - (BAR_IN + TITLE_IN) / scale
    height = size * win_h / win_w
    inset = ax.inset_axes((0.5 * lay.width - 0.5 * size, top - height, size, height), transform=ax.transData)
    _draw_final(inset, design, lay, lw=1.1, detail=True)
    inset.set_xlim(cx - 0.5 * win_w, cx + 0.5 * win_w)
    inset.set_ylim(cy - 0.66 * win_h, cy + 0.34 * win_h)
    inset.set_aspect("equal")
    inset.set_xticks([])
    inset.set_yticks([])
    for s in inset.spines.values():
        s.set_visible(True)
        s.set_color(FINAL)
    lo, hi = design.leaving
    band = f"{lo:.4g}°" if abs(hi - lo) < tol.angle_deg else f"{lo:.4g}° to {hi:.4g}°"
    inset.set_title(f"fence {lay.fences[-1].index}: on the fence θF = {design.on_fence:.4g}°\n"
                    f"leaving {band}", fontsize=10, color=FINAL, pad=4)
    ax.indicate_inset_zoom(inset, edgecolor=FINAL, alpha=0.8, lw=0.7)


PAGE_HEIGHT_IN = 9.0  # the report shows a taller belt figure shrunk to this height


def text_scale(belt_in: float, extra_in: float) -> float:
    """How much to enlarge text (and the close-up) so that it keeps its size once the page shrinks the figure.

    The figure is ``belt_in + k * extra_in`` tall; the page shows it at most
    :data:`PAGE_HEIGHT_IN` tall, so ``k = belt_in / (PAGE_HEIGHT_IN - extra_in)``
    makes the shown text exactly its nominal size (never below 1).

    Parameters
    ----------
    belt_in : float
        The belt drawing's height in inches.
    extra_in : float
        The other parts' height in inches before scaling.

    Returns
    -------
    float
        The factor ``k >= 1``.

    Examples
    --------
    >>> text_scale(5.0, 3.0), text_scale(12.0, 3.0)
    (1.0, 2.0)
    """
    return max(1.0, belt_in / (PAGE_HEIGHT_IN - extra_in))


def belt_figure(design) -> ReportFigure:
    """(b) Top view of the belt: the fences from their walls, spaced down the belt, and the part.

    Parameters
    ----------
    design : FeederDesign
        A feasible design.

    Returns
    -------
    ReportFigure
        The figure, drawn from :func:`~feeder_opt.layout.belt.belt_layout` (mm).
    """
    lay = belt_layout(design)
    w, a = lay.width, lay.radius
    scale = max(min(2.4 / w, 7.0 / (lay.top - lay.bottom)), 1.4 / w)  # inches per unit: belt 1.4 to 2.4 in
    extra = BAR_IN + TITLE_IN + INSET_IN * 5.6 / 5.0 + 0.1 + 0.3 + 0.1  # inches besides the belt itself
    k = text_scale((lay.top - lay.bottom) * scale, extra)
    pad = 1.45 * k / scale  # room for the fence labels beside the walls
    low = lay.bottom - (extra - 0.4) * k / scale
    high = lay.top + 0.3 * k / scale
    with style():
        fig = new_figure((w + 2 * pad) * scale + 0.1, (high - low) * scale + 0.1)
        ax = fig.add_subplot()
        _draw_belt(ax, lay, design.part.units, scale / k)
        for f in lay.fences:
            _draw_fence(ax, f, a, tail=design.model.exit == "belt")
        _draw_entry(ax, design.part, lay)
        _draw_final(ax, design, lay, lw=0.8)
        _exit_inset(ax, design, lay, scale / k)
        for t in fig.findobj(Text):  # the page shows the figure at most PAGE_HEIGHT_IN tall: text keeps its size
            t.set_fontsize(float(t.get_fontsize()) * k)
        ax.set_xlim(-pad, w + pad)
        ax.set_ylim(low, high)
        ax.set_aspect("equal")
        ax.set_axis_off()
        caption = (f"Top view to scale, belt moving down the page (docs/model.md section 1). Each fence spans the "
                   f"belt up to a gap at the far wall; the shaded stretch is the push Peshkin's bound asks for "
                   f"(section 7, starts at least {MARGIN_DEG:g}° from a breakpoint). Close-up: the part resting "
                   f"on the last fence at θF (arrow: its body +x axis)" + _GHOST[design.model.exit] + ".")
        return finish(fig, "belt", "The feeder, from above", caption)


# ----------------------------------------------------------------------------- (c) configuration maps


def _shown(m: np.ndarray) -> np.ndarray:
    """``m`` with each set cell grown by :data:`DILATE` bins along the final orientation (for the eye only)."""
    out = m.copy()
    for k in range(1, DILATE + 1):
        out |= np.roll(m, k, axis=1) | np.roll(m, -k, axis=1)
    return out


def _map_panel(ax, m: np.ndarray, title: str, band=None, period: float = 360.0) -> None:
    ax.imshow(_shown(m).T, origin="lower", extent=(0, 360, 0, 360), cmap=ListedColormap(["white", "#1B3A6B"]),
              vmin=0, vmax=1, interpolation="nearest", aspect="equal")
    if band is not None:
        for k in range(int(round(360.0 / period))):
            lo = float(wrap360(band[0] + k * period))
            hi = lo + (band[1] - band[0])
            for s, e in ((lo, min(hi, 360.0)), (0.0, hi - 360.0)):
                if e >= s:
                    ax.axhspan(s - 4.0, e + 4.0, color=FINAL, alpha=0.22, lw=0, zorder=3)
            ax.text(366, lo, f"{lo:.4g}°", color=FINAL, fontsize=7, va="center", ha="left", clip_on=False)
    ax.set_title(title, fontsize=8.5)
    ticks = [0, 90, 180, 270, 360]
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    for spine in ("top", "right"):
        ax.spines[spine].set_visible(True)


def maps_figure(design) -> ReportFigure:
    """(c) The sampled map of each fence, then the running products; the last is one band.

    Parameters
    ----------
    design : FeederDesign
        A feasible design.

    Returns
    -------
    ReportFigure
        The maps, initial against final orientation in degrees.
    """
    part, model = design.part, design.model
    maps = [sampled_map(part, f.angle, model.friction, model.exit, MAP_BINS) for f in design.fences]
    products = [maps[0]]
    for m in maps[1:]:
        products.append(compose(products[-1], m))
    k = len(maps)
    cols = min(k, 4)
    groups = math.ceil(k / 4)
    rows = groups * (2 if k > 1 else 1)
    size = 2.05
    with style():
        fig = new_figure(cols * size + 0.5, rows * (size + 0.15) + 0.3)
        grid = fig.add_gridspec(rows, cols)
        period = 360.0 / part.symmetry
        for i in range(k):
            g, c = divmod(i, 4)
            r = g * (2 if k > 1 else 1)
            last = i == k - 1
            ax = fig.add_subplot(grid[r, c])
            _map_panel(ax, maps[i], f"fence {i + 1} ({design.fences[i].angle:+.4g}°)",
                       design.exit_band if last and k == 1 else None, period)
            if i > 0:
                ax = fig.add_subplot(grid[r + 1, c])
                _map_panel(ax, products[i], f"after fences 1–{i + 1}", design.exit_band if last else None, period)
        fig.supxlabel("initial orientation θi (degrees)", fontsize=8.5)
        fig.supylabel("final orientation θf (degrees)", fontsize=8.5)
        caption = (f"Top row(s): the sampled configuration map of each fence ({MAP_BINS} bins of "
                   f"{360 / MAP_BINS:g}°, dark: a part arriving at θi can leave at θf, exit model "
                   f"'{model.exit}'; cells drawn {2 * DILATE + 1} bins tall so that single orientations show). "
                   "Second row(s): the running Boolean products, first fence first. The last collapses to one "
                   "band of final orientations (shaded"
                   + (f", one copy per {period:g}° of hull symmetry" if part.symmetry > 1 else "") + ").")
        return finish(fig, "maps", "Configuration maps", caption, fmt="png", dpi=200)
