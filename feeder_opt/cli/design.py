"""``feeder-opt design PART``: the shortest feeder, its table, its JSON."""

from __future__ import annotations

import sys

import click
from rich.console import Console
from rich.table import Table

from ..analysis import part_notes
from ..io.design_json import design_to_json
from ..io.jsonout import write_json_atomic
from ..io.parts import read_part
from ..search import FeederModel, shortest_feeder
from ..search.design import other_exit_results
from . import EXIT_NO_FEEDER, exit_with, report_errors
from .options import AngleRange, compose, design_options, json_option, report_option, symmetry_tol_option
from .simulate import run_simulation, simulate_option, with_simulation

__all__ = ["command", "robust_options", "build_model", "build_uncertainty", "alternatives_line", "run_design"]

EXIT_NAMES = {"band": "straight-fence", "belt": "curved-tail", "fence": "idealised"}
EXIT_PHRASES = {"band": "with straight fences", "belt": "with curved tails", "fence": "idealised"}


class FrictionRange(AngleRange):
    """``LO:HI`` friction coefficients, ``0 <= LO <= HI``."""

    name = "LO:HI"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        parts = str(value).split(":")
        try:
            lo, hi = (float(p) for p in parts) if len(parts) == 2 else (None, None)
        except ValueError:
            lo = hi = None
        if lo is None or not (0.0 <= lo <= hi < float("inf")):
            self.fail(f"'{value}' is not a valid friction range, must be LO:HI with 0 <= LO <= HI such as 0.2:0.4",
                      param, ctx)
        return (lo, hi)


def robust_options():
    """``--robust``, ``--friction-range``, ``--com-radius``, ``--prefer``, ``--cap``."""
    return compose(
        click.option("--robust", is_flag=True, help="Tune the fence angles for the largest margin (cvxpy)."),
        click.option("--friction-range", "friction_range", type=FrictionRange(), default=None,
                     help="With --robust: the design must hold for every friction in LO:HI."),
        click.option("--com-radius", "com_radius", type=click.FloatRange(min=0), default=0.0, show_default=True,
                     metavar="R", help="With --robust: ... and every centre of mass within R (part units)."),
        click.option("--prefer", "prefer", type=click.Choice(["margin", "near", "steep"]), default="margin",
                     show_default=True, help="With --robust: maximise the margin (LP), or trade it against "
                     "staying near the grid angles or steeper fences (QP, OSQP)."),
        click.option("--cap", "cap", type=click.IntRange(min=1), default=50, show_default=True,
                     help="With --robust: tune at most this many shortest designs (one per cell)."),
    )


def build_model(friction, angles, angle_step, exit_model, max_fences, time_limit) -> FeederModel:
    return FeederModel(friction=friction, angle_min=angles[0], angle_max=angles[1], angle_step=angle_step,
                       exit=exit_model, max_fences=max_fences, time_limit=time_limit)


def build_uncertainty(friction_range, com_radius, prefer):
    from ..robust import Uncertainty

    return Uncertainty(friction_range=friction_range, com_radius=com_radius, preference=prefer)


def alternatives_line(part, model: FeederModel) -> str:
    """``no straight-fence feeder within 12 fences; with curved tails: 4 fences; idealised: 4``."""
    bits = [f"no {EXIT_NAMES[model.exit]} feeder within {model.max_fences} fences"]
    bits += [f"{EXIT_PHRASES[ex]}: {got}" for ex, got in other_exit_results(part, model)]
    return "; ".join(bits)


def _fence_table(design, robust) -> Table:
    part = design.part
    t = Table(title=f"{design.n_fences}-fence feeder for {part.name} ({EXIT_NAMES[design.model.exit]} exits, "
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
    for i, (f, edges) in enumerate(zip(design.fences, design.edge_sets)):
        pf = pfs[1 if f.angle > 0 else -1]
        normals = {int(e): float(eta) % 360.0 for e, eta in zip(pf.edges, pf.eta)}
        row = [str(i + 1), f.side, f"{f.angle:+.3f}"]
        if robust_cols:
            grid = robust.grid_angles[i] if robust.grid_angles else None
            row += [f"{grid:+.0f}" if grid is not None else "-", f"±{robust.tolerances_deg[i]:.3f}"]
        row.append(", ".join(f"{normals[e]:.2f}" for e in edges))
        t.add_row(*row)
    return t


def render_design(design, console: Console, robust=None, n_designs=None, capped=False) -> None:
    console.print(_fence_table(design, robust))
    console.print(f"final: rests on hull edge {design.final_edge} (normal {design.final_eta:.3f} deg), "
                  f"orientation {design.final_orientation:.3f} deg; leaves the last fence in "
                  f"[{design.exit_band[0]:.3f}, {design.exit_band[1]:.3f}] deg")
    if design.final_clean_exit is False:
        console.print("note: the last fence's exit is unclean (MODEL.md section 3): pick the part off the "
                      "fence before its end, or it may leave in any orientation")
    p = design.part
    if p.part_symmetry < p.symmetry:
        console.print(f"note: the hull is {p.symmetry}-fold symmetric but the part only {p.part_symmetry}-fold: "
                      f"the feeder delivers {p.symmetry // p.part_symmetry} poses a robot can tell apart")
    for note in part_notes(p):
        console.print(f"note: {note} (a shorter feeder may exist)")
    if robust is not None:
        line = f"robust: {robust.status}"
        if robust.margin_deg is not None:
            line += f", every fence may be off by {robust.margin_deg:.3f} deg at once"
            if robust.grid_margin_deg is not None:
                grid = ", ".join(f"{a:+g}" for a in robust.grid_angles) if robust.grid_angles else "grid"
                line += f" (the grid design {grid}: {max(robust.grid_margin_deg, 0):.3f} deg)"
        if robust.message and robust.status != "optimal":
            line += f": {robust.message}"
        if n_designs:
            line += f"; best of {n_designs} shortest design{'s' if n_designs != 1 else ''}"
            line += " (cap reached: more exist, raise --cap)" if capped else ""
        console.print(line)
    console.print(f"search: {design.states} states, {design.seconds * 1000:.1f} ms", style="dim")


def run_design(part, model, *, robust=False, uncertainty=None, cap=50):
    """Search (and tune); returns ``(design, robust_result, n_designs, capped)``."""
    if not robust:
        return shortest_feeder(part, model), None, None, False
    from ..robust import most_robust_feeder

    best, n, capped = most_robust_feeder(part, model, uncertainty, cap=cap)
    return best.design, (best if best.design.feasible else None), n, capped


@click.command("design")
@click.argument("part", metavar="PART")
@design_options()
@symmetry_tol_option()
@robust_options()
@json_option()
@report_option()
@simulate_option()
@report_errors
def command(part, friction, angles, angle_step, exit_model, max_fences, time_limit, symmetry_tol,
            robust, friction_range, com_radius, prefer, cap, json_out, report_out, simulate_n):
    """The shortest fence feeder for PART (MODEL.md), verified by simulation.

    Exit codes: 0 found, 1 invalid input, 2 usage error, 3 no feeder within
    --max-fences (the JSON then says "feasible": false).
    """
    p = read_part(part, symmetry_tol=symmetry_tol)
    model = build_model(friction, angles, angle_step, exit_model, max_fences, time_limit)
    unc = build_uncertainty(friction_range, com_radius, prefer) if robust else None
    design, rres, n, capped = run_design(p, model, robust=robust, uncertainty=unc, cap=cap)
    sim = run_simulation(design, simulate_n, filmstrip=report_out is not None)
    if json_out is not None:
        write_json_atomic(json_out, with_simulation(design_to_json(design, robust=rres), sim))
    if report_out is not None:
        from ..report import write_report  # matplotlib, jinja2 (and WeasyPrint) only when asked for

        write_report(design, report_out, robust=rres, simulation=sim and sim["section"])
        click.echo(f"wrote report {report_out}", err=True)
    console = Console(file=sys.stdout if json_out != "-" else sys.stderr, highlight=False,
                      width=None if sys.stdout.isatty() else 120)
    if not design.feasible:
        msg = alternatives_line(p, model)
        if not design.reason.startswith("no feeder with"):
            msg += f" ({design.reason})"
        for note in part_notes(p):
            msg += f"; note: {note}"
        click.echo(f"{p.label}: {msg}", err=json_out == "-")
        exit_with(EXIT_NO_FEEDER)
    if json_out != "-":
        render_design(design, console, rres, n, capped)
        if sim:
            console.print(f"simulated: {sim['line']}")
