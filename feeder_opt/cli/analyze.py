"""``feeder-opt analyze PART``: what left and right fences do to a part."""

from __future__ import annotations

import math
import sys

import click
from rich.console import Console
from rich.table import Table

from ..analysis import PartAnalysis, analyze_part
from ..io.jsonout import analysis_json, write_json_atomic
from ..io.parts import read_part
from ..textfmt import coord_text, length_text, plural
from . import report_errors
from .options import cad_options, friction_option, json_option, symmetry_tol_option
from .guard import refuse_overwriting_inputs, shown

__all__ = ["command", "render_analysis"]

_MAX_LISTED = 12  # hull vertices listed before "... and N more"
_MAX_ROWS = 24  # stable edges and breakpoints listed per side


def _deg(a: float) -> str:
    return f"{a:.3f}"


def _length(x: float, units: str) -> str:
    return length_text(x, shown(units))


def _part_table(a: PartAnalysis) -> Table:
    p = a.part
    t = Table(title=f"part {shown(p.name)}", show_header=False, title_justify="left")
    t.add_column("what", style="bold")
    t.add_column("value")
    t.add_row("source", shown(p.source or "-"))
    if p.read_options:  # a DXF or SVG drawing: how it was read
        o = dict(p.read_options)
        what = "layer" if o["format"] == "dxf" else "element"
        pick = f", {what} {shown(str(o['found_in']))}" if o.get("found_in") else ""
        t.add_row("read as", f"{o['format'].upper()}, {shown(p.units)}, chord tolerance {o['chord_tol']:g}{pick}"
                  + (f"; {shown(p.description)}" if p.description else ""))
    t.add_row("vertices", f"{len(p.vertices)} (hull {len(p.hull)}, holes {len(p.holes)})")
    scale = p.geometry.radius
    hull = ", ".join(f"({coord_text(x, scale)}, {coord_text(y, scale)})" for x, y in p.hull[:_MAX_LISTED])
    if len(p.hull) > _MAX_LISTED:
        hull += f", ... and {len(p.hull) - _MAX_LISTED} more"
    t.add_row("hull", hull)
    t.add_row("centre of mass", f"({coord_text(p.com[0], scale)}, {coord_text(p.com[1], scale)})" + (" (given)" if p.com_given else " (area centroid)"))
    t.add_row("radius", _length(p.geometry.radius, p.units))
    t.add_row("symmetry", f"hull {a.symmetry}-fold, part {a.part_symmetry}-fold")
    t.add_row("friction", f"mu = {a.mu:g}, friction angle {_deg(a.friction_angle_deg)} (fences with |gamma| <= it jam)")
    return t


def _side_table(a: PartAnalysis, sa) -> Table:
    t = Table(title=f"{sa.name} fences (gamma {'> 0' if sa.side > 0 else '< 0'}): "
                    + ("TUMBLES, no stable edge" if sa.tumbles else plural(sa.n_stable, "stable edge")),
              title_justify="left")
    t.add_column("stable edge normal", justify="right")
    t.add_column("hull edge", justify="right")
    t.add_column("clean band exit at |gamma| >=", justify="right")
    rows = list(zip(sa.stable_edges_deg, sa.hull_edges, sa.clean_exit_deg, strict=True))
    for e, h, c in rows[:_MAX_ROWS]:
        t.add_row(_deg(e), str(h), _deg(c))
    if len(rows) > _MAX_ROWS:
        t.add_row(f"... and {len(rows) - _MAX_ROWS} more", "", "(all in --json)")
    bps = ", ".join(_deg(b) for b in sa.breakpoints_deg[:_MAX_ROWS]) or "none"
    if len(sa.breakpoints_deg) > _MAX_ROWS:
        bps += f", ... and {len(sa.breakpoints_deg) - _MAX_ROWS} more"
    t.caption = f"breakpoints: {bps}"
    t.caption_justify = "left"
    return t


def _fence_lines(a: PartAnalysis) -> list[str]:
    lines = []
    for sa in a.sides:
        fl = sa.fence_length
        if fl is None:
            why = "the part tumbles" if sa.tumbles else "no estimate (the fence jams or every basin is within the margin)"
            lines.append(f"fence length, {sa.name} |gamma| = {a.fence_angle_deg:g}: {why}")
            continue
        head = f"fence length, {sa.name} |gamma| = {a.fence_angle_deg:g}, starts >= {fl.margin_deg:g} deg from a breakpoint: "
        if math.isinf(fl.push_distance):
            lines.append(head + f"unbounded (from orientation {_deg(fl.worst_start_deg)} the part passes a knife edge)")
            continue
        lines.append(head + f"push {_length(fl.push_distance, a.part.units)}, "
                     f"belt travel {_length(fl.belt_travel, a.part.units)} (worst start {_deg(fl.worst_start_deg)})")
    if a.mu > 0:
        lines.append("(Peshkin's bound: exact for a frictionless fence, an engineering estimate with friction)")
    return lines


def render_analysis(a: PartAnalysis, console: Console) -> None:
    """Print an analysis for people.

    Parameters
    ----------
    a : PartAnalysis
        The analysis.
    console : rich.console.Console
        Where to print.

    Returns
    -------
    None
        The tables and lines are printed.
    """
    console.print(_part_table(a))
    for sa in a.sides:
        console.print(_side_table(a, sa))
    for line in _fence_lines(a):
        console.print(line, highlight=False)
    for w in a.warnings[:_MAX_ROWS]:
        console.print(f"warning: {w}", highlight=False)
    if len(a.warnings) > _MAX_ROWS:
        console.print(f"warning: ... and {len(a.warnings) - _MAX_ROWS} more warnings (all in --json)", highlight=False)


@click.command("analyze")
@click.argument("part", metavar="PART")
@friction_option()
@click.option("--fence-angle", "fence_angle", type=click.FloatRange(0, 90, min_open=True, max_open=True),
              default=45.0, show_default=True, metavar="DEG",
              help="|gamma| of the fences whose required length is estimated.")
@click.option("--margin", "margin", type=click.FloatRange(0, 90, min_open=True, max_open=True),
              default=1.0, show_default=True, metavar="DEG",
              help="Fence lengths hold for start orientations at least this far from a breakpoint.")
@symmetry_tol_option()
@cad_options()
@json_option()
@report_errors
def command(part, friction, fence_angle, margin, symmetry_tol, chord_tol, layer, element, json_out):
    """Hull, centre of mass, symmetry, stable edges and breakpoints of PART.

    For left and right fences: the stable edges (with the least |gamma| at
    which each leaves a straight fence cleanly), the breakpoints, whether the
    part tumbles, knife-edge warnings, and the push a fence must give.
    """
    refuse_overwriting_inputs({"--json": json_out}, [part])
    p = read_part(part, symmetry_tol=symmetry_tol, chord_tol=chord_tol, layer=layer, element=element)
    a = analyze_part(p, friction, fence_angle=fence_angle, margin_deg=margin)
    if json_out is not None:
        write_json_atomic(json_out, analysis_json(a))
    if json_out != "-":
        console = Console(file=sys.stdout, width=None if sys.stdout.isatty() else 120, highlight=False,
                          soft_wrap=True)  # no line breaks inside a phrase
        render_analysis(a, console)
