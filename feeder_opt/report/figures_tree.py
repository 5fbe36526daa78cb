"""(d) The search tree: the design's path, its siblings, and the other states counted per depth.

A search can keep hundreds of states; drawing them all gives a hairball. The
figure draws the chosen path, at each depth at most :data:`MAX_SIBLINGS` other
states reached from the same parent (the alternatives the search weighed
there), and under each column the number of states it does not draw.
"""

from __future__ import annotations

import numpy as np

from ..constants import tol
from .canvas import INK, LEFT, MUTED, RIGHT, ReportFigure, finish, new_figure, style

__all__ = ["tree_figure", "design_path", "drawn_nodes", "path_and_siblings", "MAX_OTHER_NODES", "MAX_SIBLINGS"]

MAX_OTHER_NODES = 150  # states off the path drawn at most (drawn_nodes)
MAX_SIBLINGS = 8  # siblings of a path state drawn at most, per depth
ROOT = "start"


def design_path(G, angles) -> list:
    """Nodes of ``G`` whose fence angles spell ``angles`` from depth 1 to a goal (first found), else [].

    Parameters
    ----------
    G : networkx.DiGraph
        The search graph (:meth:`~feeder_opt.search.design.FeederDesign.search_graph`).
    angles : sequence of float
        The design's signed fence angles in degrees.

    Returns
    -------
    list
        Node ids, depth 1 first.
    """
    angles = [float(a) for a in angles]
    if not angles:
        return []

    def walk(n, depth):
        if abs(G.nodes[n]["angle"] - angles[depth - 1]) > tol.angle_deg:
            return None
        if depth == len(angles):
            return [n] if G.nodes[n]["goal"] else None
        for c in sorted(G.successors(n)):
            if G.nodes[c]["depth"] == depth + 1:
                rest = walk(c, depth + 1)
                if rest:
                    return [n, *rest]
        return None

    for n in sorted(n for n, d in G.nodes(data="depth") if d == 1):
        p = walk(n, 1)
        if p:
            return p
    return []


def drawn_nodes(G, path, cap: int = MAX_OTHER_NODES) -> tuple[list, int]:
    """The path plus at most ``cap`` other states, and how many were left out.

    The budget is shared out over the depths; within a depth, children of the
    path come first, then children of states already drawn, then by id.

    Parameters
    ----------
    G : networkx.DiGraph
        The search graph.
    path : list
        The design's path of node ids.
    cap : int, optional
        The most states drawn besides the path.

    Returns
    -------
    nodes : list
        The nodes to draw, by depth then id.
    left_out : int
        How many states are not drawn.
    """
    on = set(path)
    by_depth: dict[int, list] = {}
    for n in sorted(G.nodes):
        if n not in on:
            by_depth.setdefault(G.nodes[n]["depth"], []).append(n)
    per = max(1, cap // max(1, len(by_depth)))
    keep = set(on)
    for d in sorted(by_depth):
        by_depth[d].sort(key=lambda n: (not any(p in on for p in G.predecessors(n)),
                                        not any(p in keep for p in G.predecessors(n)), n))
        keep.update(by_depth[d][:per])
    rest = [n for d in sorted(by_depth) for n in by_depth[d] if n not in keep]
    keep.update(rest[:max(0, cap - (len(keep) - len(on)))])
    total = sum(len(v) for v in by_depth.values())
    return sorted(keep, key=lambda n: (G.nodes[n]["depth"], n)), total - (len(keep) - len(on))


def path_and_siblings(G, path, cap: int = MAX_SIBLINGS) -> tuple[list, dict]:
    """The path, at most ``cap`` siblings per depth, and ``{depth: states not drawn}``.

    A sibling of the path's state at depth ``d`` is another child of the path's
    state at ``d - 1`` (at depth 1: any first fence). Without a path (no
    feeder) the first ``cap`` states of depth 1 are drawn.

    Parameters
    ----------
    G : networkx.DiGraph
        The search graph.
    path : list
        The design's path of node ids (may be empty).
    cap : int, optional
        The most siblings drawn per depth.

    Returns
    -------
    nodes : list
        The nodes to draw.
    hidden : dict
        Depth to the number of states not drawn there.
    """
    keep = list(path)
    parents = [None, *path[:-1]] if path else [None]
    for i, parent in enumerate(parents):
        if parent is None:
            children = [n for n in G.nodes if G.nodes[n]["depth"] == 1]
        else:
            children = [n for n in G.successors(parent) if G.nodes[n]["depth"] == i + 1]
        keep += [n for n in sorted(set(children) - set(path))][:cap]
    kept = set(keep)
    hidden: dict[int, int] = {}
    for n, d in G.nodes(data="depth"):
        if n not in kept:
            hidden[d] = hidden.get(d, 0) + 1
    return sorted(kept, key=lambda n: (G.nodes[n]["depth"], n)), hidden


def _positions(G, nodes, path) -> dict:
    """x = depth; y spreads each depth's nodes, ordered by their parents' places, the path on top."""
    pos = {ROOT: (0.0, 0.0)}
    on = set(path)
    by_depth: dict[int, list] = {}
    for n in nodes:
        by_depth.setdefault(G.nodes[n]["depth"], []).append(n)
    for d in sorted(by_depth):
        def key(n):
            ys = [pos[p][1] for p in G.predecessors(n) if p in pos]
            return (n not in on, -(np.mean(ys) if ys else 0.0), n)
        col = sorted(by_depth[d], key=key)
        top = (len(col) - 1) / 2.0
        for i, n in enumerate(col):
            pos[n] = (float(d), top - i)
    return pos


def _edges(G, nodes, path):
    keep = set(nodes)
    on = set(path)
    out = [(ROOT, n, n in on) for n in nodes if G.nodes[n]["depth"] == 1]
    for u, v in G.edges:
        if u in keep and v in keep:
            out.append((u, v, u in on and v in on and path.index(v) == path.index(u) + 1))
    return out


def _hull_edges(design, attrs) -> str:
    """The hull edges a state holds, in arc order from its low end (so cut arcs read apart)."""
    pf = design.search.T.sides[1 if attrs["side"] == "left" else -1].pf  # the push functions the search used
    lo, hi = attrs["arc"]
    run = [(lo + d) % pf.n_classes for d in range(hi - lo + 1)]
    order = run if sorted(set(run)) == sorted(attrs["classes"]) and len(run) == len(set(run)) else attrs["classes"]
    return ",".join(f"e{int(pf.edges[k])}" for k in order)


def _draw(ax, G, design, nodes, path, pos) -> None:
    ax.scatter([0], [0], s=90, marker="s", color=INK, zorder=4)
    ax.annotate("all\norientations", (0, 0), xytext=(-8, 0), textcoords="offset points", ha="right",
                va="center", fontsize=7)
    for u, v, hot in _edges(G, nodes, path):
        (x0, y0), (x1, y1) = pos[u], pos[v]
        ax.plot([x0, x1], [y0, y1], color=INK if hot else "#C8C8C8", lw=1.8 if hot else 0.6,
                zorder=3 if hot else 1)
    small = True  # path and siblings only: few enough to label every state
    on = set(path)
    for n in nodes:
        a = G.nodes[n]
        x, y = pos[n]
        colour = LEFT if a["side"] == "left" else RIGHT
        size = 60 if n in on else (28 if small else 10)
        ax.scatter([x], [y], s=size, color=colour, edgecolors=INK if n in on else "none", linewidths=1.0,
                   zorder=5)
        if a["goal"]:
            ax.scatter([x], [y], s=190, marker="*", color="#F5C400", edgecolors=INK, linewidths=0.7, zorder=6)
        if n in on or small:
            text = f"{a['angle']:+g}°  {{{_hull_edges(design, a)}}}"
            ax.annotate(text, (x, y), xytext=(0, 6), textcoords="offset points", ha="center", va="bottom",
                        fontsize=8 if n in on else 7, color=INK if n in on else "#444444", zorder=7,
                        fontweight="bold" if n in on else "normal")


def _legend(fig, ax, G, nodes, path) -> None:
    """The legend: a state of each side, a goal when one is drawn, the design's path when there is one."""
    for colour, name in ((LEFT, "left fence"), (RIGHT, "right fence")):
        ax.scatter([], [], s=28, color=colour, label=f"state after a {name}")
    if any(G.nodes[n]["goal"] for n in nodes):
        ax.scatter([], [], s=120, marker="*", color="#F5C400", edgecolors=INK, linewidths=0.7,
                   label="goal (one edge)")
    if path:
        ax.plot([], [], color=INK, lw=1.8, label="this design")
    fig.legend(loc="outside lower center", ncols=4)


def _caption(G, hidden: dict) -> str:
    """The caption: what the search kept, what is drawn, and how many states are not."""
    more = (f" {sum(hidden.values())} other states are not drawn; the count under each column says how "
            "many at that depth." if hidden else "")
    return (f"The search kept {G.number_of_nodes()} states (dominance pruning, docs/model.md section 5). "
            f"Drawn: this design's path (bold) and, at each depth, up to {MAX_SIBLINGS} other states "
            f"reached from the same parent; labels give the fence angle and the hull edges still possible."
            f"{more}")


def tree_figure(design, robust=None) -> ReportFigure | None:
    """(d) States by depth (x), the design's path in bold, goals starred; None without a search.

    Parameters
    ----------
    design : FeederDesign
        Any design.
    robust : RobustResult, optional
        Its robustness result: the path drawn is that of its grid angles
        (the search's design before tuning), else that of the design's angles.

    Returns
    -------
    ReportFigure or None
        The figure, or None when the design holds no search (or an empty one).
    """
    if design.search is None:
        return None
    G = design.search_graph()
    if G.number_of_nodes() == 0:
        return None
    grid = robust.grid_angles if robust is not None and robust.grid_angles else design.angles
    path = design_path(G, grid) or sorted((n for n, p in G.nodes(data="on_path") if p),
                                          key=lambda n: G.nodes[n]["depth"])
    nodes, hidden = path_and_siblings(G, path)
    pos = _positions(G, nodes, path)
    depth = max(G.nodes[n]["depth"] for n in nodes)
    tallest = max(sum(1 for n in nodes if G.nodes[n]["depth"] == d) for d in range(1, depth + 1))
    with style():
        fig = new_figure(min(10.0, max(6.0, 1.9 * depth + 2.6)), min(9.0, max(2.6, 0.42 * tallest + 1.6)))
        ax = fig.add_subplot()
        _draw(ax, G, design, nodes, path, pos)
        low = min(y for _, y in pos.values())
        for d, k in sorted(hidden.items()):
            ax.text(d, low - 0.9, f"+{k} more", ha="center", va="top", fontsize=7.5, color=MUTED)
        ax.set_xticks(range(0, depth + 1), ["start"] + [str(d) for d in range(1, depth + 1)])
        ax.set_xlabel("fences so far (depth)")
        ax.set_yticks([])
        ax.spines["left"].set_visible(False)
        ax.set_xlim(-0.9, depth + 0.6)
        high = max(y for _, y in pos.values())
        ax.set_ylim(low - (1.6 if hidden else 0.6), high + 0.9)  # room for the counts and the top labels
        _legend(fig, ax, G, nodes, path)
        return finish(fig, "tree", "Search tree", _caption(G, hidden))
