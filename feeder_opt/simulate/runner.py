"""Run trials in parallel and collect a :class:`~feeder_opt.simulate.result.SimulationResult`.

Every trial draws its start (orientation, lateral position, support feet) from
its own ``numpy.random.SeedSequence(seed).spawn(trials)[i]`` stream, in the
parent, so the same seed gives the same numbers with any number of workers.
Workers are ``spawn`` processes (safe under any start method) that compile the
scene once and then run their share of trials.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import SimulationError
from ..mechanics.exits import check_exit
from .feet import SUPPORT_FAMILIES, support_feet
from .predict import RANGE_TOL_DEG, predict
from .result import SimulationResult, classify
from .scene import build_scene, metres_per_unit, scene_xml
from .trial import FLUSH_DEG, Simulator, TrialSpec

__all__ = ["simulate_fences", "simulate_design", "trial_starts", "DEFAULTS"]

DEFAULTS = {"belt_speed": 100.0, "floor_friction": 0.4, "timestep": 0.001, "support": "mixed"}

_SIM: Simulator | None = None


def trial_starts(part, scene, trials: int, seed: int, support: str) -> list:
    """Per trial ``(index, feet, theta0, x0, family)``, reproducible from ``seed`` alone.

    Parameters
    ----------
    part : Part
        The part (its hull in the body frame shifted to the centre of mass).
    scene : Scene
        The built scene (its ``drop_x`` range of drop positions).
    trials : int
        Number of trials.
    seed : int
        Root seed; trial ``i`` draws from the ``i``-th spawned seed sequence.
    support : str
        Support-feet family, or ``"mixed"`` for one drawn per trial.

    Returns
    -------
    list of tuple
        Per trial: its index, the feet (shape ``(n, 2)``, part units, body frame), the initial
        orientation ``theta0`` in degrees, the drop position ``x0`` across the belt and the family.
    """
    out = []
    for i, ss in enumerate(np.random.SeedSequence(seed).spawn(trials)):
        rng = np.random.default_rng(ss)
        theta0, x0 = float(rng.uniform(0.0, 360.0)), float(rng.uniform(*scene.drop_x))
        family = support if support != "mixed" else SUPPORT_FAMILIES[int(rng.integers(0, 4))]
        out.append((i, support_feet(part.geometry.q, family, rng), theta0, x0, family))
    return out


def _init(spec: TrialSpec) -> None:
    global _SIM
    _SIM = Simulator(spec)


def _work(task):
    i, feet, theta0, x0, family, record = task
    return _SIM.run(i, feet, theta0, x0, family, record=record)


def _run(spec: TrialSpec, tasks: list, workers: int) -> list:
    if workers <= 1 or len(tasks) <= 1:
        _init(spec)
        return [_work(t) for t in tasks]
    import multiprocessing  # only when trials run in parallel: `feeder-opt --help` stays light

    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(min(workers, len(tasks)), initializer=_init, initargs=(spec,)) as pool:
        return list(pool.imap(_work, tasks, chunksize=max(1, len(tasks) // (8 * workers))))


def _check(trials, workers, support, belt_speed, floor_friction, mu, timestep) -> None:
    problems = [(trials, "trials", trials >= 1), (workers, "workers", workers >= 1),
                (belt_speed, "belt speed", math.isfinite(belt_speed) and belt_speed > 0),
                (floor_friction, "floor friction", math.isfinite(floor_friction) and floor_friction >= 0),
                (mu, "fence friction", math.isfinite(mu) and mu >= 0),
                (timestep, "timestep", math.isfinite(timestep) and 0 < timestep <= 0.01)]
    for value, what, ok in problems:
        if not ok:
            raise SimulationError(f"{what} must be positive (friction: >= 0), got {value!r}")
    if support not in SUPPORT_FAMILIES:
        raise SimulationError(f"'{support}' is not a valid support family, must be one of {', '.join(SUPPORT_FAMILIES)}")


def simulate_fences(part, fences, exit: str = "band", *, mu: float = 0.3, trials: int = 100, seed: int = 0,
                    workers: int = 1, support: str = "mixed", fence_friction: float | None = None,
                    belt_speed: float = 100.0, floor_friction: float = 0.4, timestep: float = 0.001,
                    final_edges=None, record: int | None = None, design: str | None = None) -> SimulationResult:
    """MuJoCo trials of any fence sequence ``fences`` (signed degrees, alternating sides).

    Parameters
    ----------
    part : Part
        The part to drop.
    fences : sequence of float
        Signed fence angles ``gamma`` in degrees, first fence first (docs/model.md section 1).
    exit : {"band", "belt", "fence"}
        The exit model the prediction uses; ``belt`` also gives every fence a curved tail.
    mu : float
        Fence friction of the model's prediction; ``fence_friction`` (default ``mu``) is the
        physical one.
    trials : int
        Number of trials (drops at random orientations and positions).
    seed : int
        Seed of every random draw: equal seeds give equal results.
    workers : int
        Processes running trials in parallel (1: in this process).
    support : str
        Support-feet family (:data:`~feeder_opt.simulate.feet.SUPPORT_FAMILIES`).
    fence_friction : float, optional
        The physical fence friction simulated (default ``mu``).
    belt_speed : float
        Belt speed in mm per second, whatever the part's units (a part in unknown units
        is simulated as millimetres, :func:`~feeder_opt.simulate.scene.metres_per_unit`).
    floor_friction : float
        Coulomb friction between the part's feet and the belt.
    timestep : float
        MuJoCo time step in seconds, in ``(0, 0.01]``.
    final_edges : sequence of int, optional
        Hull edges accepted at the last fence (default: every edge the model predicts there).
    record : int, optional
        Index of a trial whose poses are kept (for the animation).
    design : str, optional
        Path of the saved design simulated, written into the result.

    Returns
    -------
    SimulationResult
        Every trial's record and outcome beside the model's prediction, with the settings.

    Raises
    ------
    SimulationError
        A setting out of range, or fences the prediction refuses (a jamming angle, ...).
    """
    import mujoco

    phys_mu = mu if fence_friction is None else fence_friction
    _check(trials, workers, support, belt_speed, floor_friction, phys_mu, timestep)
    try:
        check_exit(exit)
        prediction = predict(part, fences, mu, exit, final_edges=final_edges)
    except ValueError as e:
        raise SimulationError(str(e)) from None
    t0 = time.perf_counter()
    scene = build_scene(part, prediction.gammas, mu, exit)
    xml = scene_xml(scene, part.geometry.q, mu_fence=phys_mu, timestep=timestep)
    speed = belt_speed * 1e-3 / metres_per_unit(part.units)  # mm/s to part units per second
    spec = TrialSpec(xml, scene, part.geometry.q, tuple(float(e) for e in part.geometry.eta), speed, floor_friction)
    tasks = [t + (t[0] == record,) for t in trial_starts(part, scene, trials, seed, support)]
    records = tuple(_run(spec, tasks, workers))
    settings = {"fence_friction": phys_mu, "model_friction": mu, "floor_friction": floor_friction,
                "belt_speed": belt_speed, "timestep_s": timestep, "support": support, "workers": workers,
                "units": part.units, "exit_range_tol_deg": RANGE_TOL_DEG, "flush_deg": FLUSH_DEG}
    return SimulationResult(part, prediction, records, tuple(classify(r, prediction) for r in records), seed,
                            f"mujoco {mujoco.__version__}", time.perf_counter() - t0, settings, design, scene)


def simulate_design(design, *, design_path: str | None = None, **options) -> SimulationResult:
    """MuJoCo trials of a :class:`~feeder_opt.search.FeederDesign` (options as :func:`simulate_fences`).

    Success means resting on the design's final edge (modulo symmetry) inside its exit range.

    Parameters
    ----------
    design : FeederDesign
        A feasible design; its exit model and friction are used.
    design_path : str, optional
        Where the design was read from, written into the result.
    **options
        The keyword options of :func:`simulate_fences` (``trials``, ``seed``, ...).

    Returns
    -------
    SimulationResult
        As :func:`simulate_fences`.

    Raises
    ------
    SimulationError
        The design is infeasible, or an option is out of range.
    """
    if not design.feasible:
        raise SimulationError("the design has no fences to simulate")
    return simulate_fences(design.part, design.angles, design.model.exit, mu=design.model.friction,
                           final_edges=(design.final_edge,), design=design_path, **options)
