"""Physical simulation of a whole feeder with MuJoCo (``feeder-opt simulate``).

MuJoCo is imported only when trials run (:mod:`feeder_opt.simulate.trial`);
importing this package loads neither it nor matplotlib.
"""

from __future__ import annotations

from .result import OUTCOMES, SimulationResult, format_result, simulation_json, wilson_interval
from .runner import simulate_design, simulate_fences

__all__ = ["OUTCOMES", "SimulationResult", "format_result", "simulate_design", "simulate_fences",
           "simulation_json", "wilson_interval"]
