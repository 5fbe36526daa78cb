"""What the report says, as plain data for the template (no jinja2, no matplotlib, no click).

Numbers are formatted here, once, so the template only places text. Angles
are degrees; lengths are in the part's units.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> from feeder_opt.search import FeederModel, shortest_feeder
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]], name="rect")
>>> ctx = report_context(shortest_feeder(rect, FeederModel()))
>>> ctx["verdict"]["headline"], [f["angle"] for f in ctx["fences"]]
('2-fence feeder', ['+70.000', '-70.000'])
>>> alternatives(make_part([[0, 0], [4, 0], [1, 2]]), FeederModel())[0]
{'exit': 'belt', 'name': 'curved tails', 'result': 'none'}
"""

from __future__ import annotations

import re

from ..constants import tol
from ..geometry.angles import wrap360
from ..analysis import part_notes
from ..design_notes import continuous_notes, knife_edge_notes, margin_as_set, tight_margin_note, tolerance_notes
from ..mechanics.exits import EXIT_NAMES
from ..mechanics.push import friction_angle, push_function
from ..search.design import other_exit_results
from ..textfmt import coord_text, length_text, plural, span_text
from .layout import MARGIN_DEG, slide_length, fence_lengths

__all__ = ["EXIT_INFO", "report_context", "alternatives"]

EXIT_INFO = {
    "band": (EXIT_NAMES["band"],
             "Straight fences (Peshkin & Sanderson). Leaving a fence, the part may turn anywhere between "
             "still aligned with the fence (θF) and turned until its resting edge is parallel to the belt "
             "(θB): a band of width 90° − |γ|."),
    "belt": (EXIT_NAMES["belt"],
             "Every fence ends in a curved tail (Brokowski et al.) that turns to 1° short of belt-parallel, "
             "then a straight guide of 4 part radii at that angle (a wall exactly parallel to the belt would "
             "not push): the part leaves with its resting edge parallel to the belt, θB (to within that 1°)."),
    "fence": (EXIT_NAMES["fence"],
              "Idealised: the part leaves still aligned with the fence, exactly θF. What the literature proves "
              "complete; real straight fences give less."),
}


def _deg(a, digits: int = 3) -> str:
    return "—" if a is None else f"{a:.{digits}f}°"


_length = coord_text  # a coordinate: round-off below 1e-9 of the part's size shown as 0, no exponent
_plural = plural


def alternatives(part, model) -> list[dict]:
    """What the other exit models give for ``part`` under ``model`` (docs/model.md section 8's trade-off).

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model whose exit had no feeder.

    Returns
    -------
    list of dict
        Per other exit model: ``exit``, its physical ``name`` and the ``result`` (``"4 fences"``, ``"none"``, ...).
    """
    return [{"exit": ex, "name": EXIT_INFO[ex][0], "result": result} for ex, result in other_exit_results(part, model)]


def _alternatives_of(design) -> list[dict]:
    """What would work for an infeasible design (:func:`feeder_opt.nofeeder.what_would_work`)."""
    from ..nofeeder import alternative_summary, with_alternatives

    return [alternative_summary(a) for a in with_alternatives(design).alternatives]


def _part_info(design, pfs) -> dict:
    p = design.part
    g = p.geometry
    sides = {}
    for side, name in ((1, "left"), (-1, "right")):
        pf = pfs[side]
        normals = ", ".join(f"{e:.2f}°" for e in pf.stable_edges_deg())
        sides[name] = f"{_plural(pf.n_stable, 'stable edge')}: {normals}" if pf.n_stable else "none: the part tumbles"
    poses = None
    if p.part_symmetry < p.symmetry:
        poses = (f"The hull is {p.symmetry}-fold symmetric but the part only {p.part_symmetry}-fold: fences cannot "
                 f"tell its {p.symmetry // p.part_symmetry} poses apart, so the feeder delivers "
                 f"{p.symmetry // p.part_symmetry} poses that a robot downstream must tell apart.")
    return {
        "name": p.name, "source": p.source or "—", "description": p.description, "units": p.units,
        "vertices": f"{len(p.vertices)} (hull {len(p.hull)}, holes {len(p.holes)})",
        "com": f"({_length(p.com[0], g.radius)}, {_length(p.com[1], g.radius)}) {p.units}" + (" (given)" if p.com_given else " (area centroid)"),
        "radius": length_text(g.radius, p.units),
        "symmetry": f"hull {p.symmetry}-fold, part {p.part_symmetry}-fold" + (
            "" if p.symmetry_tol == tol.symmetry_rel else
            f" (found with --symmetry-tol {p.symmetry_tol:g}; the hull is symmetrised)"),
        "stable_left": sides["left"], "stable_right": sides["right"], "poses": poses,
        "notes": part_notes(p) + tolerance_notes(design) + continuous_notes(design),
    }


def _model_info(model) -> dict:
    name, meaning = EXIT_INFO[model.exit]
    return {
        "friction": f"μ = {model.friction:g} (friction angle {friction_angle(model.friction):.2f}°: "
                    f"fences with |γ| at or below it jam, and are never used)",
        "angles": f"{model.angle_min:g}° ≤ |γ| ≤ {model.angle_max:g}°, step {model.angle_step:g}°",
        "exit": f"{model.exit} ({name})", "exit_meaning": meaning,
        "max_fences": str(model.max_fences),
        "time_limit": "none" if model.time_limit is None else f"{model.time_limit:g} s",
    }


def _edges_cell(pf, edges) -> str:
    """``e3 (270.00°), ...``: hull edge and its outward normal (body frame)."""
    normals = {int(e): float(wrap360(eta)) for e, eta in zip(pf.edges, pf.eta, strict=True)}
    return ", ".join(f"e{e} ({normals[e]:.2f}°)" for e in edges)


def _fence_rows(design, robust, pfs) -> list[dict]:
    part, mu = design.part, design.model.friction
    tol = list(robust.tolerances_deg) if robust is not None and robust.tolerances_deg else []
    grid = list(robust.grid_angles) if robust is not None and robust.grid_angles else []
    bounds = fence_lengths(part, design.fences, mu)
    rows = []
    for i, (f, edges, fl) in enumerate(zip(design.fences, design.edge_sets, bounds, strict=True)):
        rows.append({
            "index": i + 1, "side": f.side, "angle": f"{f.angle:+.3f}",
            "grid": f"{grid[i]:+g}" if grid else None,
            "margin": "—" if f.margin_deg is None else f"±{f.margin_deg:.3f}°",
            "tolerance": f"±{tol[i]:.3f}°" if tol else None,
            "edges": _edges_cell(pfs[1 if f.angle > 0 else -1], edges), "n_edges": len(edges),
            "push": "unbounded" if fl is None else length_text(fl.push_distance, part.units),
            "travel": "—" if fl is None else length_text(fl.belt_travel, part.units),
            "slide": "—" if fl is None else length_text(slide_length(fl), part.units),
        })
    return rows


def _final_info(design) -> dict:
    lo, hi = design.leaving
    model = design.model
    if abs(hi - lo) < tol.angle_deg:
        leaves = f"exactly {_deg(lo)}"
    else:
        leaves = f"anywhere in [{_deg(lo)}, {_deg(hi)}]"
    clean = None
    if model.exit == "band":
        clean = ("The last exit is clean: the fence end leaves the resting edge touching nothing else, so the "
                 "band holds for every pressure distribution." if design.final_clean_exit else
                 "The last exit is unclean (docs/model.md section 3): pick the part off the last fence before its end, "
                 "or it may leave in any orientation.")
    sym = design.part.symmetry
    up_to = (f"Orientations are up to the hull's {sym}-fold symmetry: θF + k·{360 / sym:g}° is the same to the "
             "fences." if sym > 1 else None)
    return {"edge": design.final_edge, "eta": _deg(design.final_eta), "theta": _deg(design.on_fence),
            "leaving": span_text(lo, hi, "°"), "leaves": leaves, "clean": clean, "clean_ok": bool(design.final_clean_exit), "symmetry": up_to}


def _robust_info(robust) -> dict | None:
    if robust is None:
        return None
    u = robust.uncertainty
    fr = u.friction_range
    from ..robust_text import bounds_phrase, grid_margin_phrase, requirement_phrase

    ok = robust.status == "optimal"
    return {
        "status": robust.status, "ok": ok,
        "margin": (f"every fence may be off by {_deg(robust.margin_deg)} at once" if ok else
                   "none: these fences are not robust under this uncertainty"),
        "grid_margin": grid_margin_phrase(robust.grid_margin_deg).replace(" deg", "°", 1),
        "bounds": bounds_phrase(robust, robust.design.model), "requirement": requirement_phrase(robust),
        "message": robust.message, "solver": robust.solver or "—",
        "friction": "the model's μ exactly" if fr is None else f"μ anywhere in [{fr[0]:g}, {fr[1]:g}]",
        "com": "exact" if not u.com_radius else f"anywhere within {u.com_radius:g} {robust.design.part.units}",
        "preference": u.preference,
        "grid_angles": ", ".join(f"{a:+g}°" for a in robust.grid_angles) if robust.grid_angles else "—",
    }


def _margin_lines(design) -> list[str]:
    """The tight-angles note, or else the margin as set of an untuned design (as the CLI's ``margin:`` line)."""
    m = margin_as_set(design)
    if (note := tight_margin_note(m)) is not None:
        return [note[0].upper() + note[1:] + "."]
    if m is None:
        return []
    t, j, tj = m
    return [f"As set, every fence may be off by {t:.2f}° at once (fence {j + 1} alone: {tj:.2f}°)."]


def _verdict(design, robust=None) -> dict:
    """The summary box: ``kind`` is ``verified`` (buildable), ``idealised`` (the ``fence`` model), ``not_robust`` or ``none``."""
    if not design.feasible:
        reason = design.reason or "no feeder within the depth limit"
        return {"ok": False, "kind": "none", "headline": "No feeder",
                "detail": reason[0].upper() + reason[1:] + ".", "warn": False, "knife_edges": [], "tight": []}
    angles = ", ".join(f"{a:+.2f}°" for a in design.angles)
    if robust is not None and robust.status != "optimal":
        return {"ok": False, "kind": "not_robust",
                "headline": f"{design.n_fences}-fence feeder, not robust under the stated uncertainty",
                "detail": f"Fences {angles} are verified by dense simulation for the nominal model only. "
                          f"Robust search: {robust.message}.", "warn": False, "knife_edges": [], "tight": []}
    knives = knife_edge_notes(design)  # no plain green "Verified" for a design leaning on a knife edge
    marks = {"warn": bool(knives), "knife_edges": [k[0].upper() + k[1:] + "." for k in knives],
             "tight": _margin_lines(design)}  # beside the verdict: how exactly the fences must be set
    verified = ("Verified by dense simulation for the part exactly as drawn only." if knives else
                "Verified by dense simulation.")
    lo, hi = design.leaving
    detail = (f"Fences {angles}; the part ends resting on the last fence at "
              f"θF = {_deg(design.on_fence, 2)} (on the fence), whatever its orientation on arrival, and "
              f"leaves it at {span_text(lo, hi, '°', 2)}. ")
    if design.model.exit == "fence":
        return {"ok": True, "kind": "idealised", "headline": f"{design.n_fences}-fence feeder, idealised model",
                "detail": detail + verified.replace("simulation", "simulation under the idealised model only")
                          + " (every part leaves each fence still aligned with it; docs/model.md, section 3): "
                          "no straight or curved-tail fence is known to do that, so this is not a buildable design. "
                          "Design with --exit band (straight fences) or --exit belt (curved tails) to build it.",
                **marks}
    return {"ok": True, "kind": "verified", "headline": f"{design.n_fences}-fence feeder",
            "detail": detail + verified, **marks}


def report_context(design, robust=None, *, figures=(), origin: str | None = None) -> dict:
    """Everything the template shows, as strings, lists and dicts.

    Parameters
    ----------
    design : FeederDesign
        The design reported.
    robust : RobustResult, optional
        Its robustness result.
    figures : sequence of ReportFigure, optional
        The rendered figures, found by key.
    origin : str, optional
        Where the design came from, shown as a note.

    Returns
    -------
    dict
        The template's values.
    """
    from .. import __version__

    figs = {f.key: f for f in figures}
    feasible = design.feasible
    model = design.model
    pfs = {side: push_function(design.part, side, model.friction) for side in (1, -1)}
    return {
        "title": f"Fence feeder for {design.part.name}",
        "css_title": re.sub(r"[^\w .,()+-]", "", f"Fence feeder for {design.part.name}"),
        "version": __version__, "origin": origin,
        "verdict": _verdict(design, robust),
        "part": _part_info(design, pfs), "model": _model_info(model),
        "feasible": feasible,
        "fences": _fence_rows(design, robust, pfs) if feasible else [],
        "final": _final_info(design) if feasible else None,
        "alternatives": [] if feasible else _alternatives_of(design),
        "exit_name": EXIT_INFO[model.exit][0],
        "robust": _robust_info(robust),
        "robust_columns": bool(robust is not None and robust.tolerances_deg),
        "figures": figs,
        "margin_deg": f"{MARGIN_DEG:g}",
        # no search time on the page: the same design gives the same bytes, whether searched now or rebuilt
        "stats": {"states": design.states, "expanded": design.expanded,
                  "has_search": design.search is not None, "has_fences": bool(design.fences)},
    }
