"""``feeder-opt simulate``: MuJoCo trials of a design, or of any fence sequence."""

from __future__ import annotations

from itertools import pairwise

import click

from . import report_errors
from .options import _finite, exit_option, friction_option, json_option, suffix_callback

__all__ = ["command", "parse_fences", "simulation_options", "simulate_option", "run_simulation", "simulated_design",
           "with_simulation", "saved_simulation"]


def parse_fences(ctx, param, value):
    """``+70,-70,+45`` -> ``(70.0, -70.0, 45.0)``; a usage error otherwise.

    Parameters
    ----------
    ctx : click.Context
        The click context.
    param : click.Parameter
        The option.
    value : str or None
        The option's text.

    Returns
    -------
    tuple of float or None
        The signed fence angles in degrees (None when not given).

    Raises
    ------
    click.BadParameter
        Not numbers, an angle outside ``0 < |gamma| < 90``, or sides that do not alternate.
    """
    if value is None:
        return None
    try:
        gammas = tuple(float(v) for v in value.split(","))
    except ValueError:
        raise click.BadParameter(f"'{value}' is not a list of fence angles such as +70,-70,+45",
                                 ctx=ctx, param=param) from None
    if not all(0 < abs(g) < 90 for g in gammas):
        raise click.BadParameter(f"'{value}': every fence angle must satisfy 0 < |gamma| < 90", ctx=ctx, param=param)
    if any((a > 0) == (b > 0) for a, b in pairwise(gammas)):
        raise click.BadParameter(f"'{value}': fence sides must alternate (+, -, + ...)", ctx=ctx, param=param)
    return gammas


def _positive(what):
    return lambda ctx, p, v: _finite(v, p, ctx, what=what, low=0.0, low_ok=False)


def _nonneg(what):
    return lambda ctx, p, v: _finite(v, p, ctx, what=what, low=0.0)


def simulation_options(f):
    """Trials, seed, workers, support family and the physical settings.

    Parameters
    ----------
    f : callable
        The command callback to decorate.

    Returns
    -------
    callable
        ``f`` with the options (``trials``, ``seed``, ``workers``, ``support``, ``fence_friction``,
        ``floor_friction``, ``belt_speed``).
    """
    from ..simulate.feet import SUPPORT_FAMILIES

    opts = [
        click.option("--trials", type=click.IntRange(min=1), default=100, show_default=True, metavar="N",
                     help="Number of trials."),
        click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, metavar="S",
                     help="Random seed: same seed, same numbers (any --workers)."),
        click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True, metavar="N",
                     help="Worker processes."),
        click.option("--support", type=click.Choice(SUPPORT_FAMILIES), default="mixed", show_default=True,
                     help="Support-feet family (pressure distribution under the part)."),
        click.option("--fence-friction", type=float, default=None, metavar="MU", callback=_nonneg("fence friction"),
                     help="Physical part-fence friction (default: the model's mu)."),
        click.option("--floor-friction", type=float, default=0.4, show_default=True, metavar="MU",
                     callback=_nonneg("floor friction"), help="Part-belt friction."),
        click.option("--belt-speed", type=float, default=100.0, show_default=True, metavar="MM_PER_S",
                     callback=_positive("belt speed"), help="Belt speed in mm/s, whatever the part's units."),
    ]
    for o in reversed(opts):
        f = o(f)
    return f


def _load(target, fences, friction, exit_model, symmetry_tol=None):
    """``(part, gammas, exit, mu, final_edges, design_path)`` from DESIGN.json or PART + --fences."""
    if fences is None:
        from ..io.design_load import load_design

        design, _ = load_design(target)
        if not design.feasible:
            from ..errors import SimulationError

            raise SimulationError(f"{target}: the design is infeasible, it has no fences to simulate "
                                  "(use PART --fences to simulate any sequence, e.g. the uncertified design's "
                                  "fences listed under 'alternatives', or design --simulate N)")
        return design.part, design.angles, design.model.exit, design.model.friction, (design.final_edge,), target
    from ..io.parts import read_part

    return read_part(target), fences, exit_model, friction, None, None


@click.command("simulate")
@click.argument("target", metavar="DESIGN.json|PART")
@click.option("--fences", "fences", default=None, metavar="+A,-B,...", callback=parse_fences,
              help="Simulate this fence sequence for PART (any sequence, feeder or not).")
@exit_option()
@friction_option()
@simulation_options
@json_option()
@click.option("--animation", "animation", type=click.Path(dir_okay=False), default=None, metavar="FILE.gif|FILE.mp4",
              callback=suffix_callback(".gif", ".mp4"), help="Write trial 1 as an animated top view.")
@report_errors
def command(target, fences, exit_model, friction, trials, seed, workers, support, fence_friction,
            floor_friction, belt_speed, json_out, animation):
    """MuJoCo trials of the feeder in DESIGN.json, or of PART with --fences.

    With DESIGN.json (from `design --json`) the design's fences, exit model and
    friction are used and --exit/--friction are ignored; success means resting
    on the design's final edge inside its exit range. With PART --fences any
    sequence is simulated under --exit/--friction; success then means resting
    on an edge the model predicts after the last fence. Exit codes: 0 done,
    1 invalid input, 2 usage error.
    """
    from ..io.jsonout import write_json_atomic
    from ..simulate import format_result, simulate_fences, simulation_json
    from .guard import refuse_overwriting_inputs

    refuse_overwriting_inputs({"--json": json_out, "--animation": animation}, [target])
    part, gammas, exit_, mu, final, path = _load(target, fences, friction, exit_model)
    res = simulate_fences(part, gammas, exit_, mu=mu, trials=trials, seed=seed, workers=workers, support=support,
                          fence_friction=fence_friction, belt_speed=belt_speed, floor_friction=floor_friction,
                          final_edges=final, record=0 if animation else None, design=path)
    if json_out is not None:
        write_json_atomic(json_out, simulation_json(res))
    if animation is not None:
        from ..simulate.animation import write_animation

        write_animation(res, animation)
        click.echo(f"wrote {animation}", err=True)
    if json_out != "-":
        click.echo(format_result(res))


# ------------------------------------------------------------------ design --simulate N, report --simulate N


def simulate_option():
    """``--simulate N``: run N MuJoCo trials of the design and report them.

    Returns
    -------
    callable
        The click option decorator (parameter ``simulate_n``).
    """
    return click.option("--simulate", "simulate_n", type=click.IntRange(min=1), default=None, metavar="N",
                        help="Run N MuJoCo trials of the feeder (as `simulate`, seed 0) and add them to the "
                             "output, the JSON ('simulation') and the report.")


def simulated_design(design):
    """What ``design --simulate`` runs: the design, else the uncertified straight-fence design it carries, else None.

    When straight fences have no certified feeder, :func:`~feeder_opt.nofeeder.with_alternatives`
    finds the shortest design that ignores the clean-exit rule; the trials show
    how it really does.

    Parameters
    ----------
    design : FeederDesign
        The design of the ``design`` command.

    Returns
    -------
    FeederDesign or None
        The design to simulate.
    """
    if design.feasible:
        return design
    for a in getattr(design, "alternatives", ()):
        if a.kind == "uncertified" and a.found:
            return a.design
    return None


def run_simulation(design, n, *, filmstrip: bool = False):
    """Trials of a feasible ``design``: ``{"json", "line", "section"}``, or None (no N, no feeder).

    Parameters
    ----------
    design : FeederDesign or None
        The design to simulate.
    n : int or None
        Number of trials (None or 0: none).
    filmstrip : bool, optional
        True records trial 1 and adds its filmstrip to the section.

    Returns
    -------
    dict or None
        ``json`` (the simulation document), ``line`` (the summary) and ``section`` (the report's values).
    """
    if not n or design is None or not design.feasible:
        return None
    from ..simulate import simulate_design, simulation_json
    from ..simulate.report import filmstrip_png, simulated_context
    from ..simulate.result import summary_line

    res = simulate_design(design, trials=n, seed=0, record=0 if filmstrip else None)
    doc = simulation_json(res)
    if not design.certified:  # the uncertified straight-fence design of a part with no certified feeder
        doc["certified"] = False
    strip = filmstrip_png(res) if filmstrip else None
    return {"json": doc, "line": summary_line(res), "section": simulated_context(doc, filmstrip=strip)}


def with_simulation(doc: dict, sim) -> dict:
    """The design JSON ``doc`` with the field ``"simulation"`` added when trials ran.

    Parameters
    ----------
    doc : dict
        The design JSON (not changed).
    sim : dict or None
        What :func:`run_simulation` returned.

    Returns
    -------
    dict
        ``doc`` with ``"simulation"`` (a new dict), or ``doc`` itself when no trials ran.
    """
    return doc | {"simulation": sim["json"]} if sim else doc


def saved_simulation(design_json: str, design, n):
    """The report's Simulated section: N new trials, else the simulation saved in ``design_json``, else None.

    Parameters
    ----------
    design_json : str
        The design JSON file (already read and checked by ``load_design``).
    design : FeederDesign
        The design it holds.
    n : int or None
        Number of new trials (None or 0: use the saved ones).

    Returns
    -------
    dict or None
        The section's values (:func:`~feeder_opt.simulate.report.simulated_context`).
    """
    if n:
        sim = run_simulation(design, n, filmstrip=True)
        return sim and sim["section"]
    import json

    from ..simulate.report import simulated_context

    with open(design_json, encoding="utf-8") as fh:  # load_design has read and checked it already
        doc = json.load(fh).get("simulation")
    return simulated_context(doc) if isinstance(doc, dict) and doc.get("schema") == "feeder-opt.simulation/1" \
        else None
