"""``feeder-opt design PART``: the shortest feeder, its table, its JSON.

The options it shares with ``batch`` (the model, the part as made, robust tuning) and what they
build are in :mod:`feeder_opt.cli.model_options`, importable from here too.
"""

from __future__ import annotations

import sys

import click
from rich.console import Console
from rich.table import Table

from ..analysis import part_notes
from ..design_notes import TIGHT_ADVICE, knife_edge_notes, margin_as_set, tight_margin_note, tolerance_notes
from ..design_one import design_part
from ..io.design_json import design_to_json
from ..io.jsonout import write_json_atomic
from ..io.parts import read_part
from ..textfmt import span_text
from . import EXIT_NO_FEEDER, exit_with, report_errors
from ..io.safe_text import printable
from ..mechanics.exits import exit_adjective
from .guard import refuse_overwriting_inputs, shown
from .layout import layout_options, write_design_layout
from .model_options import FrictionRange as FrictionRange  # importable here too
from .model_options import (as_made_model, build_model, build_uncertainty, implied_robust, outline_tol_option,
                            robust_options, robust_request, robust_search_options)
from .options import cad_options, design_options, json_option, report_option, symmetry_tol_option
from .simulate import run_simulation, simulate_option, simulated_design, with_simulation
from .continuous import continuous_lines, continuous_option, run_continuous, with_continuous

__all__ = ["command", "robust_options", "robust_search_options", "implied_robust", "build_model",
           "build_uncertainty", "robust_request", "run_design", "outline_tol_option", "as_made_model"]


def _fence_table(design, robust) -> Table:
    part = design.part
    t = Table(title=f"{design.n_fences}-fence feeder for {shown(part.name)} ({exit_adjective(design.model.exit)} exits, "
                    f"mu = {design.model.friction:g})", title_justify="left")
    t.add_column("#", justify="right")
    t.add_column("side")
    t.add_column("angle", justify="right")
    if robust is not None and not robust.tolerances_deg:
        robust_cols = False
    else:
        robust_cols = robust is not None
    if robust_cols:
        t.add_column("grid angle", justify="right")
        t.add_column("own tolerance", justify="right")
    t.add_column("edges still possible (normals, body frame)")
    from ..mechanics.push import push_function

    pfs = {s: push_function(part, s, design.model.friction) for s in (1, -1)}
    for i, (f, edges) in enumerate(zip(design.fences, design.edge_sets, strict=True)):
        pf = pfs[1 if f.angle > 0 else -1]
        normals = {int(e): float(eta) % 360.0 for e, eta in zip(pf.edges, pf.eta, strict=True)}
        row = [str(i + 1), f.side, f"{f.angle:+.3f}"]
        if robust_cols:
            grid = robust.grid_angles[i] if robust.grid_angles else None
            row += [f"{grid:+.0f}" if grid is not None else "-", f"±{robust.tolerances_deg[i]:.3f}"]
        row.append(", ".join(f"{normals[e]:.2f}" for e in edges))
        t.add_row(*row)
    return t


def render_design(design, console: Console, robust=None, n_designs=None, capped=False) -> None:
    """Print a design for people: the fence table, the final edge, the notes and the robust lines.

    Parameters
    ----------
    design : FeederDesign
        A feasible design.
    console : rich.console.Console
        Where to print.
    robust : RobustResult, optional
        Its robustness result.
    n_designs : int, optional
        How many designs robust tuning compared.
    capped : bool, optional
        Whether the cap cut that comparison short.

    Returns
    -------
    None
        Everything is printed.
    """
    console.print(_fence_table(design, robust))
    spread = ""
    if design.part.outline_tol > 0:  # the part as made: its final edge's normal may turn that far
        from ..mechanics.tolerance import outline_bounds

        spread = f" ± {outline_bounds(design.part).eta_spread[design.final_edge]:.3f}"
    console.print(f"final: rests on hull edge {design.final_edge} (normal {design.final_eta:.3f}{spread} deg); "
                  f"on the fence {design.on_fence:.3f} deg, leaving {span_text(design.leaving[0], design.leaving[1], ' deg')}")
    if design.final_clean_exit is False:
        console.print("note: the last fence's exit is unclean (docs/model.md section 3): pick the part off the "
                      "fence before its end, or it may leave in any orientation")
    p = design.part
    if p.part_symmetry < p.symmetry:
        console.print(f"note: the hull is {p.symmetry}-fold symmetric but the part only {p.part_symmetry}-fold: "
                      f"the feeder delivers {p.symmetry // p.part_symmetry} poses a robot can tell apart")
    for note in part_notes(p):
        console.print(f"note: {note} (a shorter feeder may exist)")
    if robust is None and (m := margin_as_set(design)) is not None:  # --robust prints its own margins
        t, j, tj = m
        tight = f"; little: {TIGHT_ADVICE}" if tight_margin_note(m) else ""
        console.print(f"margin: every fence may be off by {t:.2f} deg at once as set (fence {j + 1} alone: "
                      f"{tj:.2f}){tight}")
    for note in knife_edge_notes(design) + tolerance_notes(design):
        console.print(f"note: {note}")
    if robust is not None:
        from ..robust_text import robust_lines

        for line in robust_lines(robust, design.model, n_designs, capped):
            console.print(line)
    console.print(f"search: {design.states} states, {design.seconds * 1000:.1f} ms", style="dim")


def run_design(part, model, *, robust=False, uncertainty=None, cap=50, min_margin=None):
    """:func:`feeder_opt.design_one.design_part` as ``(design, robust_result, n_designs, capped)``.

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model.
    robust : bool, optional
        Whether to tune for robustness.
    uncertainty : Uncertainty, optional
        What tuning must hold under.
    cap : int, optional
        The most designs to tune.
    min_margin : float, optional
        Robust search: the margin in degrees a design must reach.

    Returns
    -------
    design : FeederDesign
        The design (infeasible when no feeder exists).
    robust : RobustResult or None
        Its robustness result.
    n_designs : int or None
        How many designs were compared.
    capped : bool
        Whether the cap cut the comparison short.
    """
    r = design_part(part, model, robust=robust, uncertainty=uncertainty, cap=cap, min_margin=min_margin)
    return r.design, r.robust, r.n_designs, r.capped


def _find_design(p, model, robust, unc, cap, min_margin, continuous):
    """``(design, robust_result, n_designs, capped, continuous_result)``: over the continuum or the grid.

    An infeasible design comes with its alternatives (what would work).
    """
    cres = None
    if continuous:  # the shortest over the continuum, at its max-margin angles
        design, cres = run_continuous(p, model, robust)
        rres, n, capped = None, None, False
    else:
        design, rres, n, capped = run_design(p, model, robust=robust, uncertainty=unc, cap=cap, min_margin=min_margin)
    if not design.feasible:
        from ..nofeeder import with_alternatives

        design = with_alternatives(design)
    return design, rres, n, capped, cres


def _no_feeder_lines(p, model, design, sim) -> list[str]:
    """What is said when there is no feeder: why, what would work, the part's notes, the simulated trials."""
    from ..nofeeder import no_feeder_lines

    lines = [f"{p.label}: no {exit_adjective(model.exit)} feeder within {model.max_fences} fences"]
    lines += no_feeder_lines(design) + [f"note: {note}" for note in part_notes(p)]
    if sim:  # the uncertified straight-fence design, simulated
        u = simulated_design(design)
        lines.append(f"no certified {exit_adjective(model.exit)} feeder; uncertified {u.n_fences} fences "
                     f"({', '.join(f'{g:+g}' for g in u.angles)}), simulated: {sim['line']}")
    return lines


@click.command("design")
@click.argument("part", metavar="PART")
@design_options()
@symmetry_tol_option()
@cad_options()
@outline_tol_option()
@robust_options()
@robust_search_options()
@json_option()
@report_option()
@layout_options()
@simulate_option()
@continuous_option()
@report_errors
def command(part, friction, angles, angle_step, exit_model, max_fences, time_limit, symmetry_tol, chord_tol, layer,
            element, outline_tol, robust, friction_range, com_radius, prefer, cap, min_margin, max_angle, json_out,
            report_out, belt_width, clearance, layout_out, simulate_n, continuous):
    """The shortest fence feeder for PART (docs/model.md), verified by simulation.

    --friction-range, --com-radius R > 0 (without --outline-tol), --min-margin
    and --max-angle imply --robust. With --robust every fence with its error
    stays within --angles (or up to --max-angle). --simulate N runs N MuJoCo
    trials of the design, or, when straight fences have no certified feeder,
    of the uncertified straight-fence design.

    Exit codes: 0 found, 1 invalid input, 2 usage error, 3 no feeder within
    --max-fences (the JSON then says "feasible": false), 130 interrupted.
    """
    refuse_overwriting_inputs({"--json": json_out, "--report": report_out, "--layout": layout_out}, [part])
    p = read_part(part, symmetry_tol=symmetry_tol, chord_tol=chord_tol, layer=layer, element=element)
    model = as_made_model(build_model(friction, angles, angle_step, exit_model, max_fences, time_limit),
                          outline_tol, com_radius)
    robust, unc = robust_request(robust, friction_range, com_radius, prefer, outline_tol, min_margin, max_angle)
    design, rres, n, capped, cres = _find_design(p, model, robust, unc, cap, min_margin, continuous)
    lay = None
    if design.feasible and (belt_width is not None or layout_out is not None or clearance is not None):
        lay = write_design_layout(design, layout_out, belt_width, clearance)
    sim = run_simulation(simulated_design(design), simulate_n, filmstrip=report_out is not None)
    if json_out is not None:
        obj = design_to_json(design, robust=rres, layout=lay)
        write_json_atomic(json_out, with_simulation(with_continuous(obj, cres) if continuous else obj, sim))
    if report_out is not None:
        from ..report import write_report  # matplotlib, jinja2 (and WeasyPrint) only when asked for

        write_report(design, report_out, robust=rres, simulation=sim and sim["section"])
        click.echo(f"wrote report {report_out}", err=True)
    console = Console(file=sys.stdout if json_out != "-" else sys.stderr, highlight=False,
                      width=None if sys.stdout.isatty() else 120, soft_wrap=True)  # no breaks inside a phrase
    if not design.feasible:
        for line in _no_feeder_lines(p, model, design, sim):
            click.echo(printable(line), err=json_out == "-")
        exit_with(EXIT_NO_FEEDER)
    if json_out != "-":
        render_design(design, console, rres, n, capped)
        for line in continuous_lines(cres) if cres is not None else ():
            console.print(line)
        if sim:
            console.print(f"simulated: {sim['line']}")
