"""The report's figures (matplotlib; the only place feeder-opt draws).

Each function takes a :class:`~feeder_opt.search.FeederDesign` (or a
:class:`~feeder_opt.robust.RobustResult`) and returns a
:class:`~feeder_opt.report.canvas.ReportFigure`: SVG for line art, PNG for the
raster configuration maps, deterministic for the same design.

(a) :func:`part_figure`, (b) :func:`belt_figure`, (c) :func:`maps_figure`,
(d) :func:`tree_figure`, (e) :func:`robust_figure`; :func:`design_figures`
gives those that apply, in report order. Angles are degrees; the part is drawn
in its file's frame, the belt in the world frame of docs/model.md section 1.
"""

from __future__ import annotations

import numpy as np

from ..mechanics.push import push_function
from .canvas import FINAL, INK, LEFT, MUTED, RIGHT, ReportFigure, closed, draw_part, edge_frame, finish, new_figure, style
from .figures_feeder import belt_figure, maps_figure
from .figures_tree import tree_figure

__all__ = ["ReportFigure", "part_figure", "belt_figure", "maps_figure", "tree_figure", "robust_figure",
           "design_figures"]


# ----------------------------------------------------------------------------- (a) the part


def _mark_stable_edges(ax, part, mu: float, final_edge) -> list[int]:
    hull = np.asarray(part.hull, dtype=float)
    a = float(part.geometry.radius)
    marked = set()
    for k, (side, colour, name) in enumerate(((1, LEFT, "left"), (-1, RIGHT, "right"))):
        pf = push_function(part, side, mu)
        for i, e in enumerate(sorted(set(pf.edges.tolist()))):
            p, q, _, n = edge_frame(hull, e)
            off = (0.05 + 0.055 * k) * a * n
            s, t = p + 0.12 * (q - p) + off, q - 0.12 * (q - p) + off
            ax.plot([s[0], t[0]], [s[1], t[1]], color=colour, lw=2.4, solid_capstyle="butt", zorder=4,
                    label=f"stable on {name} fences" if i == 0 else None)
            marked.add(e)
    if final_edge is not None:
        p, q, _, _ = edge_frame(hull, final_edge)
        ax.plot([p[0], q[0]], [p[1], q[1]], color=FINAL, lw=3.6, solid_capstyle="round", zorder=5,
                label=f"final resting edge (hull edge {final_edge})")
    return sorted(marked | ({final_edge} if final_edge is not None else set()))


def _label_edges(ax, part, edges) -> None:
    hull = np.asarray(part.hull, dtype=float)
    a = float(part.geometry.radius)
    for e in (edges if len(edges) <= 24 else []):
        _, _, m, n = edge_frame(hull, e)
        x, y = m + 0.24 * a * n
        ax.text(x, y, f"e{e}", ha="center", va="center", fontsize=9.5, color=INK, fontweight="bold", zorder=6,
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
        ax.update_datalim([(x - 0.1 * a, y - 0.1 * a), (x + 0.1 * a, y + 0.1 * a)])  # keep it inside the axes


def part_figure(design) -> ReportFigure:
    """(a) The part: outline, holes, hull, centre of mass, stable edges, the final resting edge.

    Parameters
    ----------
    design : FeederDesign
        Any design (its part, friction and final edge).

    Returns
    -------
    ReportFigure
        The figure, in the part's body frame and units.
    """
    part = design.part
    with style():
        fig = new_figure(5.2, 4.3)
        ax = fig.add_subplot()
        draw_part(ax, part.vertices, part.holes)
        h = closed(part.hull)
        ax.plot(h[:, 0], h[:, 1], ls=(0, (4, 2)), color=MUTED, lw=0.9, zorder=3, label="convex hull (touches fences)")
        edges = _mark_stable_edges(ax, part, design.model.friction, design.final_edge if design.feasible else None)
        _label_edges(ax, part, edges)
        c = part.com
        a = float(part.geometry.radius)
        ax.annotate("", xy=(c[0] + 0.38 * a, c[1]), xytext=(c[0], c[1]), zorder=6,
                    arrowprops=dict(arrowstyle="-|>", color=INK, lw=0.9, shrinkA=0, shrinkB=0))
        ax.text(c[0] + 0.19 * a, c[1] + 0.05 * a, "body +x", va="bottom", ha="center", fontsize=7, color=INK, zorder=6)
        ax.plot([c[0]], [c[1]], marker="o", ms=6, mfc="white", mec=INK, mew=1.2, ls="none", zorder=7,
                label="centre of mass" + (" (given)" if part.com_given else " (area centroid)"))
        ax.set_aspect("equal")
        ax.margins(0.16)
        ax.set_xlabel(f"x ({part.units})")
        ax.set_ylabel(f"y ({part.units})")
        fig.legend(loc="outside lower center", ncols=2)
        caption = (f"{part.name} in its file's frame. Coloured bars: stable edges (docs/model.md section 2) at "
                   f"friction {design.model.friction:g}, left fences nearer the edge, right fences outside them.")
        return finish(fig, "part", "The part", caption)


# ----------------------------------------------------------------------------- (e) robustness


def robust_figure(robust) -> ReportFigure | None:
    """(e) Per-fence tolerances (the others exact) and the common margin (all at once).

    Parameters
    ----------
    robust : RobustResult
        The robustness result.

    Returns
    -------
    ReportFigure or None
        The bar chart in degrees, or None without per-fence tolerances.
    """
    tol = list(robust.tolerances_deg or ())
    if not tol:
        return None
    fences = robust.design.fences
    with style():
        fig = new_figure(max(3.6, 0.75 * len(tol) + 2.0), 2.8)
        ax = fig.add_subplot()
        x = np.arange(1, len(tol) + 1)
        colours = [LEFT if f.angle > 0 else RIGHT for f in fences]
        ax.bar(x, tol, color=colours, width=0.6, zorder=2)
        if robust.margin_deg is not None:
            ax.axhline(robust.margin_deg, color=FINAL, lw=1.2, ls="--", zorder=3,
                       label=f"common margin {robust.margin_deg:.3f}° (all fences off at once)")
            ax.legend(loc="upper left", bbox_to_anchor=(0, 1.2))
        for xi, t in zip(x, tol, strict=True):
            ax.text(float(xi), t, f"±{t:.2f}°", ha="center", va="bottom", fontsize=7)
        ax.set_xticks(x, [f"{i}\n{f.angle:+.2f}°" for i, f in zip(x, fences, strict=True)])
        ax.set_ylabel("own tolerance (degrees)")
        ax.set_ylim(0, max(tol) * 1.22)
        ax.grid(axis="y", color="#e5e5e5", zorder=0)
        caption = ("Bars: how far each fence alone may be off with the others exact, within the design's cell; "
                   "dashed: how far every fence may be off at once.")
        return finish(fig, "robust", "Fence-angle tolerances", caption)


def design_figures(design, robust=None) -> list[ReportFigure]:
    """Every figure that applies to ``design``, in report order.

    Parameters
    ----------
    design : FeederDesign
        Any design.
    robust : RobustResult, optional
        Its robustness result.

    Returns
    -------
    list of ReportFigure
        The part, then (for a feeder) the belt and the maps, the tolerances, the search tree.
    """
    figs: list[ReportFigure | None] = [part_figure(design)]
    if design.feasible:
        figs += [belt_figure(design), maps_figure(design)]
    if robust is not None:
        figs.append(robust_figure(robust))
    figs.append(tree_figure(design, robust))
    return [f for f in figs if f is not None]
