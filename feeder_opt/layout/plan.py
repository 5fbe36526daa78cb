"""The layout as numbers (the design JSON's ``"layout"``) and as drawings (DXF, SVG).

The part is drawn at the entry (beside the first fence's wall, in an
arbitrary orientation: it may arrive in any) and after every fence in each
pose it may then have: resting flush on the fence near its end with each hull
edge still possible, at ``theta_F = 270 - gamma - eta`` (docs/model.md section 2).
After the last fence that is the one final pose.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel, shortest_feeder
>>> d = shortest_feeder(make_part([[0, 0], [40, 0], [40, 20], [0, 20]], name="rect"), FeederModel(exit="belt"))
>>> doc = layout_json(belt_layout(d))
>>> doc["belt_width_chosen"], [f["side"] for f in doc["fences"]], doc["fences"][0]["tail"]["radius"]
(True, ['left', 'right'], 159.909189733)
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..geometry.angles import angle_of
from ..io.jsonout import length_out, write_bytes_atomic
from ..errors import InvalidArgumentError
from .belt import EXIT_STRETCH, BeltLayout, belt_layout, placed_outline, resting_centre
from .tail import TAIL_SHORT_DEG, tail_sweep_deg

__all__ = ["layout_json", "part_poses", "write_layout", "LAYOUT_SUFFIXES", "FENCE_THICKNESS"]

LAYOUT_SUFFIXES = (".dxf", ".svg")
FENCE_THICKNESS = 0.1  # drawn fence wall thickness, in part radii, behind the face the part touches


def _pt(p) -> list:
    return [length_out(p[0]), length_out(p[1])]


def _fence_json(f, units: str) -> dict:
    tail = None
    if f.tail:
        tail = {"radius": length_out(f.tail_radius), "turn_deg": length_out(tail_sweep_deg(f.gamma)),
                "length": length_out(f.tail_length), "end": _pt(f.tail[-1]),
                "arc_end": _pt(f.tail[-2]), "guide_length": length_out(math.dist(f.tail[-2], f.tail[-1])),
                "short_of_parallel_deg": TAIL_SHORT_DEG}
    return {
        "index": f.index, "angle_deg": float(f.gamma), "side": f.side,
        "mount": _pt(f.wall_end), "free_end": _pt(f.free_end), "end": _pt(f.end),
        "length": length_out(f.length), "required_length": length_out(f.required_length),
        "push_start": length_out(f.push_start), "push_end": length_out(f.push_end),
        "push_bounded": f.bound is not None,
        "belt_travel": None if f.bound is None else length_out(f.bound.belt_travel),
        "tail": tail, "free_gap": length_out(f.free_gap),
        "to_next": None if f.to_next is None else length_out(f.to_next),
        "min_belt_width": length_out(f.min_width),
    }


def layout_json(layout: BeltLayout, units: str = "mm") -> dict:
    """The ``"layout"`` object of the design JSON: the belt and every fence, in the part's units.

    Coordinates as in :mod:`feeder_opt.layout.belt` (left wall at ``x = 0``,
    ``y`` upstream, the first fence's mount at ``y = 0``).

    Parameters
    ----------
    layout : BeltLayout
        From :func:`~feeder_opt.layout.belt.belt_layout`.
    units : str
        The part's length unit, written beside the numbers.

    Returns
    -------
    dict
        JSON-ready: the belt width, clearance and one entry per fence.
    """
    a = layout.radius
    return {
        "units": units,
        "belt_width": length_out(layout.width),
        "belt_width_chosen": bool(layout.chosen),
        "min_belt_width": length_out(layout.min_width),
        "clearance": length_out(layout.clearance),
        "free_gap": length_out(layout.gap),
        "part_radius": length_out(a),
        "margin_deg": float(layout.margin_deg),
        "exit_stretch": length_out(EXIT_STRETCH * a),
        "tail_radius": max((length_out(f.tail_radius) for f in layout.fences if f.tail), default=None),
        "fence_thickness": length_out(FENCE_THICKNESS * a),
        "fence_geometry": "closed polylines: the face toward arriving parts is the fence line, "
                          "the thickness lies downstream of it",
        "fences": [_fence_json(f, units) for f in layout.fences],
    }


def _edge_normal(hull: np.ndarray, e: int) -> float:
    d = hull[(e + 1) % len(hull)] - hull[e]
    return float(angle_of(np.array([d[1], -d[0]])))


def part_poses(design, layout: BeltLayout) -> list:
    """``(label, theta_deg, centre)`` for the part at the entry and after every fence (all possible edges).

    Parameters
    ----------
    design : FeederDesign
        A feasible design.
    layout : BeltLayout
        Its layout.

    Returns
    -------
    list of tuple
        ``(label, theta_deg, centre)`` tuples, in belt order.
    """
    part, a = design.part, layout.radius
    first = layout.fences[0]
    sign = 1.0 if first.side == "left" else -1.0
    entry = (first.wall_end[0] + sign * 0.5 * layout.gap, first.wall_end[1] + 2.0 * a)
    poses = [("entry", 0.0, entry)]
    hull = np.asarray(part.hull, dtype=float)
    for f, edges in zip(layout.fences, design.edge_sets, strict=True):
        for e in sorted(edges):
            theta = (270.0 - f.gamma - _edge_normal(hull, int(e))) % 360.0
            poses.append((f"after fence {f.index}", theta, resting_centre(part, f, int(e), theta, a)))
    return poses


def placed_rings(part, theta: float, centre) -> list:
    """The part's outline and holes turned to ``theta`` about its centre of mass and moved to ``centre``.

    Parameters
    ----------
    part : Part
        The part.
    theta : float
        World orientation in degrees.
    centre : sequence of float
        Where the centre of mass goes, ``(x, y)`` in the layout frame.

    Returns
    -------
    list of numpy.ndarray
        The outline first, then each hole, shape ``(n, 2)`` each.
    """
    return [placed_outline(r, part.com, theta, centre) for r in (part.vertices, *part.holes)]


def write_layout(design, path, *, width: float | None = None, clearance: float | None = None,
                 layout: BeltLayout | None = None) -> BeltLayout:
    """Lay out a feasible design and write it as ``.dxf`` or ``.svg`` (atomically); returns the layout.

    Parameters
    ----------
    design : FeederDesign
        A feasible design.
    path : str or PathLike
        The output file, ``.dxf`` or ``.svg``.
    width, clearance : float, optional
        As in :func:`~feeder_opt.layout.belt.belt_layout`.
    layout : BeltLayout, optional
        A layout already made (then ``width`` and ``clearance`` are not used).

    Returns
    -------
    BeltLayout
        The layout written.

    Raises
    ------
    LayoutFitError
        The belt is too narrow (see :func:`~feeder_opt.layout.belt.belt_layout`).
    OutputError
        The file cannot be written.
    """
    lay = layout if layout is not None else belt_layout(design, width=width, clearance=clearance)
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext == ".dxf":
        from .dxf_out import layout_dxf_bytes

        data = layout_dxf_bytes(design, lay)
    elif ext == ".svg":
        from .svg_out import layout_svg_text

        data = layout_svg_text(design, lay).encode("utf-8")
    else:
        raise InvalidArgumentError(f"layout file must end in {' or '.join(LAYOUT_SUFFIXES)}, got '{ext}'")
    write_bytes_atomic(os.fspath(path), data)
    return lay


def fence_outline(f, thickness: float) -> list:
    """The straight fence as a closed rectangle: its face along the fence line, ``thickness`` behind it.

    Parameters
    ----------
    f : FenceGeometry
        The fence, in the layout frame.
    thickness : float
        The fence's thickness, layout units (mm).

    Returns
    -------
    list of tuple of float
        The rectangle's four corners: wall end, free end, then behind them.
    """
    n = np.array(f.normal)
    w, e = np.array(f.wall_end), np.array(f.free_end)
    return [tuple(p) for p in (w, e, e - thickness * n, w - thickness * n)]


def angle_label(gamma: float) -> str:
    """``'+55°'``-style text of a fence angle.

    Parameters
    ----------
    gamma : float
        The signed fence angle in degrees.

    Returns
    -------
    str
        ``'+55°'`` for whole degrees, else four significant digits.
    """
    return f"{gamma:+.4g}°" if not math.isclose(gamma, round(gamma)) else f"{gamma:+.0f}°"
