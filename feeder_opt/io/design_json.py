"""The design JSON (``"schema": "feeder-opt.design/1"``).

Fields are only ever added, never renamed. Beyond the contract a design also
carries ``reason`` (why there is no feeder, in words), ``why`` (the same,
machine-readable, :func:`feeder_opt.nofeeder.why_no_feeder`), ``alternatives``
(what would work, :func:`feeder_opt.nofeeder.what_would_work`), per-fence ``edges`` (the hull
edges still possible after that fence) and ``poses`` (how many poses a robot
can tell apart when the part is less symmetric than its hull).
"""

from __future__ import annotations

from ..design_notes import design_notes
from ..geometry.angles import wrap360
from ..mechanics.push import push_function

__all__ = ["DESIGN_SCHEMA", "design_to_json", "round_angle"]

DESIGN_SCHEMA = "feeder-opt.design/1"


def round_angle(a: float) -> float:
    """An angle in [0, 360), rounded to 9 decimals (-0.0 and 360.0 avoided).

    Parameters
    ----------
    a : float
        An angle in degrees.

    Returns
    -------
    float
        The wrapped, rounded angle.
    """
    r = round(float(wrap360(a)), 9)
    return 0.0 if r in (360.0, -0.0) else r


def _fence_json(i: int, fence, edges, part, mu: float) -> dict:
    pf = push_function(part, 1 if fence.angle > 0 else -1, mu)
    normals = dict(zip(pf.edges.tolist(), pf.eta.tolist(), strict=True))
    return {
        "index": i,
        "angle_deg": float(fence.angle),
        "side": fence.side,
        "margin_deg": None if fence.margin_deg is None else round(float(fence.margin_deg), 9),
        "edges": [{"hull_edge": int(e), "normal_deg": round_angle(normals[e])} for e in edges],
    }


def _final_json(design) -> dict:
    """The ``"final"`` object of a feasible design: the edge it ends on, how it leaves, a part as made's spread."""
    final = {
        "edge_normal_deg": round_angle(design.final_eta),
        "orientation_deg": round_angle(design.final_orientation),
        "exit_band_deg": [round_angle(design.exit_band[0]), round_angle(design.exit_band[1])],
        "hull_edge": int(design.final_edge),
        "clean_exit": bool(design.final_clean_exit),
        "on_fence_deg": round_angle(design.on_fence),
        "leaving_deg": [round_angle(design.leaving[0]), round_angle(design.leaving[1])],
    }
    if design.part.outline_tol > 0:
        from ..mechanics.tolerance import outline_bounds

        final["normal_spread_deg"] = float(outline_bounds(design.part).eta_spread[design.final_edge])
    return final


def design_to_json(design, *, robust=None, layout=None) -> dict:
    """The design as the design JSON (a plain dict).

    ``robust`` is an optional :class:`~feeder_opt.robust.RobustResult` whose
    summary is added under ``"robust"``. A feasible design also gets its belt
    ``"layout"`` (:func:`~feeder_opt.layout.plan.layout_json` of ``layout``,
    default: :func:`~feeder_opt.layout.belt.belt_layout` with the width it chooses). ``"notes"`` (added to the contract)
    lists :func:`~feeder_opt.design_notes.design_notes`; a design for a part
    as made adds ``final.normal_spread_deg``, how far its final edge's normal
    may turn within the outline tolerance.

    Parameters
    ----------
    design : FeederDesign
        Any design (an infeasible one is written with its reason).
    robust : RobustResult, optional
        A robustness result for it.
    layout : BeltLayout, optional
        The belt layout to write (default: the one :func:`~feeder_opt.layout.belt.belt_layout` builds).

    Returns
    -------
    dict
        The design JSON document (angles in degrees, lengths in part units, the layout in mm).
    """
    from .jsonout import part_json

    part, model = design.part, design.model
    out = {
        "schema": DESIGN_SCHEMA,
        "part": part_json(part, model.friction),
        "model": model.to_json(),
        "feasible": bool(design.feasible),
        "n_fences": design.n_fences,
        "fences": [],
        "final": None,
        "stats": {"states": int(design.states), "expanded": int(design.expanded),
                  "seconds": round(float(design.seconds), 6)},
        "poses": part.symmetry // part.part_symmetry,
        "notes": design_notes(design),
    }
    if design.feasible:
        out["fences"] = [_fence_json(i + 1, f, e, part, model.friction)
                         for i, (f, e) in enumerate(zip(design.fences, design.edge_sets, strict=True))]
        out["final"] = _final_json(design)
    else:
        out["reason"] = design.reason
        out["why"] = design.why
    if design.feasible:
        from ..layout.belt import belt_layout
        from ..layout.plan import layout_json

        out["layout"] = layout_json(layout if layout is not None else belt_layout(design), part.units)
    if design.alternatives:
        from ..nofeeder import alternative_json

        out["alternatives"] = [alternative_json(a) for a in design.alternatives]
    if not design.certified:
        out["certified"] = False
        out["unclean_exits"] = [{"fence": i, "hull_edges": list(e)} for i, e in design.unclean_exits]
    if robust is not None:
        out["robust"] = robust.to_json()
    return out
