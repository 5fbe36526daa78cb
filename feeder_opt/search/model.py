"""The feeder model: friction, angle range and grid, exit model, depth.

Examples
--------
>>> m = FeederModel(friction=0.6, angle_min=20, angle_max=40, angle_step=5)
>>> m.magnitudes()
[35.0, 40.0]
>>> FeederModel(exit="curved")
Traceback (most recent call last):
...
ValueError: 'curved' is not a valid exit model, must be one of band, belt, fence
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..mechanics.exits import check_exit
from ..mechanics.push import friction_angle
from ..mechanics.tolerance import check_outline_tol

__all__ = ["FeederModel"]


@dataclass(frozen=True)
class FeederModel:
    """What the search may use (the command line's defaults).

    Attributes
    ----------
    friction : float
        Fence friction ``mu``.
    angle_min, angle_max : float
        Range of ``|gamma|`` in degrees, ``0 < min <= max < 90``.
    angle_step : float
        Grid step: ``|gamma| = angle_min + i*step <= angle_max``.
    exit : str
        ``band`` (straight fences), ``belt`` (curved tails) or ``fence`` (idealised).
    max_fences : int
        Depth limit.
    time_limit : float or None
        Seconds; the search stops cleanly with :class:`~feeder_opt.errors.SearchLimitError`.
    outline_tol : float
        The part as made: every hull vertex anywhere within this distance (part
        units) of where it is drawn; designs then hold for every such outline
        (:mod:`feeder_opt.mechanics.tolerance`). 0: the part exactly as drawn.
    outline_com_radius : float or None
        With ``outline_tol``: the centre of mass anywhere within this distance of
        where it is drawn; None: it moves with the outline.
    """

    friction: float = 0.3
    angle_min: float = 20.0
    angle_max: float = 70.0
    angle_step: float = 1.0
    exit: str = "band"
    max_fences: int = 12
    time_limit: float | None = None
    outline_tol: float = 0.0
    outline_com_radius: float | None = None

    def __post_init__(self):
        if not (isinstance(self.friction, (int, float)) and math.isfinite(self.friction) and self.friction >= 0):
            raise ValueError(f"friction must be a finite number >= 0, got {self.friction!r}")
        if not (0 < self.angle_min <= self.angle_max < 90):
            raise ValueError(f"angle range must satisfy 0 < min <= max < 90, got {self.angle_min}:{self.angle_max}")
        if not (self.angle_step > 0 and math.isfinite(self.angle_step)):
            raise ValueError(f"angle step must be > 0, got {self.angle_step!r}")
        check_exit(self.exit)
        if not (isinstance(self.max_fences, int) and self.max_fences >= 1):
            raise ValueError(f"max_fences must be an integer >= 1, got {self.max_fences!r}")
        if self.time_limit is not None and not self.time_limit > 0:
            raise ValueError(f"time limit must be > 0 seconds, got {self.time_limit!r}")
        check_outline_tol(self.outline_tol, self.outline_com_radius)

    def magnitudes(self) -> list[float]:
        """Grid values of ``|gamma|``, jamming ones (``<= atan(mu)``) dropped, increasing."""
        phi = friction_angle(self.friction)
        out = []
        i = 0
        while True:
            g = float(round(self.angle_min + i * self.angle_step, 9))
            if g > self.angle_max + 1e-9:
                break
            if g > phi:
                out.append(g)
            i += 1
        return out

    def replace(self, **changes) -> FeederModel:
        """A copy with some fields changed."""
        from dataclasses import replace

        return replace(self, **changes)

    def to_json(self) -> dict:
        """The design JSON's ``model`` object."""
        return {
            "friction": self.friction,
            "angle_min_deg": self.angle_min,
            "angle_max_deg": self.angle_max,
            "angle_step_deg": self.angle_step,
            "exit": self.exit,
            "max_fences": self.max_fences,
        } | ({"outline_tol": self.outline_tol, "outline_com_radius": self.outline_com_radius}
             if self.outline_tol > 0 else {})
