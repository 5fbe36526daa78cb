"""feeder-opt: design the shortest sensorless fence parts feeder for a part, exactly.

The public API, flat. ``import feeder_opt`` loads neither cvxpy, matplotlib,
jinja2 nor click.
"""

from .constants import Tolerances, tol
from .errors import (
    FeederError,
    InvalidPartError,
    ModelFormatError,
    NoFeederError,
    SearchLimitError,
    SolverError,
    VerificationError,
)
from .geometry.polygon import Part, make_part
from .io.parts import read_part
from .mechanics import EXIT_MODELS, PushFunction, push_function

__version__ = "0.1.0"

__all__ = [
    "EXIT_MODELS",
    "FeederError",
    "InvalidPartError",
    "ModelFormatError",
    "NoFeederError",
    "Part",
    "PushFunction",
    "SearchLimitError",
    "SolverError",
    "Tolerances",
    "VerificationError",
    "make_part",
    "push_function",
    "read_part",
    "tol",
    "__version__",
]
