"""The words for a missing feeder, shared by ``design`` (terminal), the report and the design JSON.

:func:`why_text` says a design's ``why`` (:func:`feeder_opt.nofeeder.why_no_feeder`)
in one sentence; :func:`alternative_summary`, :func:`no_feeder_lines` and
:func:`alternative_json` say the ways forward of
:func:`feeder_opt.nofeeder.what_would_work` (each an
:class:`~feeder_opt.nofeeder.Alternative`); :data:`UNCERTIFIED_ASSUMES` is the
one assumption of :func:`feeder_opt.nofeeder.uncertified_feeder`. Everything
here is importable from :mod:`feeder_opt.nofeeder` too.

Examples
--------
>>> why_text({"code": "max_fences", "max_fences": 5, "depth": 5})
'cut off by --max-fences 5: states were still open at 5 fences, so a longer feeder may exist'
>>> why_text({"code": "tumbles"})  # the search's own reason says it
''
"""

from __future__ import annotations

from .mechanics.exits import EXIT_NAMES

__all__ = ["UNCERTIFIED_ASSUMES", "why_text", "alternative_json", "alternative_summary", "no_feeder_lines"]

UNCERTIFIED_ASSUMES = (
    "every straight-fence exit, clean or not, leaves the part in its band between still-aligned and "
    "belt-parallel (docs/model.md, exit models, proves this only for clean exits: an unclean exit may turn the part "
    "back past the aligned pose); everything else is the exact model")


def _unclean_phrase(u: dict) -> str:
    lo, hi = u["unclean_deg"]
    return (f"hull edge {u['hull_edge']} (normal {u['normal_deg']:.2f} deg) exits {u['side']} fences uncleanly at "
            f"every |gamma| in {lo:g}..{hi:g} (cleanly only from {u['clean_from_deg']:.2f} deg)")


def why_text(why: dict) -> str:
    """One sentence for ``why`` (empty for the codes the search's own reason already says well).

    Parameters
    ----------
    why : dict
        A design's ``why`` (:func:`~feeder_opt.nofeeder.why_no_feeder`).

    Returns
    -------
    str
        The sentence, or ``""``.
    """
    code = why["code"]
    if code == "first_fence_unclean":
        return ("every first fence is a dead end: the first fence leaves every stable edge possible, and "
                + "; ".join(_unclean_phrase(u) for u in why["unclean"]))
    if code == "exhausted":
        return (f"the search space is exhausted at depth {why['depth']}: all {why['states']} reachable states "
                "were expanded and none leaves a single edge, so there is no feeder at any length with |gamma| in "
                f"{why['angles_deg'][0]:g}..{why['angles_deg'][1]:g}")
    if code == "max_fences":
        return (f"cut off by --max-fences {why['max_fences']}: states were still open at {why['depth']} fences, "
                "so a longer feeder may exist")
    return ""


def alternative_json(a) -> dict:
    """One entry of the design JSON's ``"alternatives"``.

    Parameters
    ----------
    a : Alternative
        One of :func:`~feeder_opt.nofeeder.what_would_work`'s results.

    Returns
    -------
    dict
        JSON-ready: the model tried, whether a design was found, its fences.
    """
    d, m = a.design, a.model
    out = {"kind": a.kind, "exit": m.exit, "angle_min_deg": m.angle_min, "angle_max_deg": m.angle_max,
           "max_fences": m.max_fences, "found": a.found, "note": a.note,
           "n_fences": d.n_fences if d is not None and d.feasible else None,
           "fences_deg": [float(g) for g in d.angles] if d is not None and d.feasible else [],
           "certified": a.kind != "uncertified"}
    if a.kind == "uncertified":
        out["assumes"] = UNCERTIFIED_ASSUMES
        out["unclean_exits"] = ([{"fence": i, "hull_edges": list(e)} for i, e in d.unclean_exits]
                                if d is not None and d.feasible else [])
    return out


def _fences_phrase(d) -> str:
    n = d.n_fences
    return f"{n} fence{'' if n == 1 else 's'} " + ", ".join(f"{g:+g}" for g in d.angles)


def alternative_summary(a) -> dict:
    """``{"name", "option", "result", "certified"}``: one alternative in words (CLI and report).

    Parameters
    ----------
    a : Alternative
        One of :func:`~feeder_opt.nofeeder.what_would_work`'s results.

    Returns
    -------
    dict
        ``name`` and ``option`` say what was tried, ``result`` what came of it.
    """
    m = a.model
    angles = f"--angles {m.angle_min:g}:{m.angle_max:g}"
    name, option = {
        "wider_angles": (f"wider angle range {m.angle_min:g}..{m.angle_max:g} deg", angles),
        "more_fences": (f"more fences (up to {m.max_fences})", f"--max-fences {m.max_fences}"),
        "exit": (EXIT_NAMES[m.exit], f"--exit {m.exit}"),
        "uncertified": ("UNCERTIFIED straight fences, clean-exit rule dropped", "feeder_opt.nofeeder.uncertified_feeder"),
    }[a.kind]
    if not a.found:
        result = a.note or "none"
        if a.kind == "wider_angles" and result.startswith("none"):
            result += ", even in the widest range"
    else:
        result = _fences_phrase(a.design)
        if a.kind == "uncertified":
            bad = "; ".join(f"fence {i}: hull edge{'s' if len(e) > 1 else ''} {', '.join(map(str, e))}"
                            for i, e in getattr(a.design, "unclean_exits", ()))
            result += (f" (unclean exits, to check in simulation: {bad})" if bad else
                       " (every exit on it is clean after all)")
    return {"name": name, "option": option, "result": result, "certified": a.kind != "uncertified"}


def no_feeder_lines(design) -> list[str]:
    """The CLI's lines for an infeasible design: why, then what would work.

    Parameters
    ----------
    design : FeederDesign
        An infeasible design (with its ``alternatives``, if any).

    Returns
    -------
    list of str
        The lines, without newlines.
    """
    lines = [f"why: {design.reason}"]
    if design.alternatives:
        lines.append("what would work (each found by a search):")
        for a in design.alternatives:
            s = alternative_summary(a)
            lines.append(f"  {s['name']} ({s['option']}): {s['result']}")
    return lines
