"""Hypothesis strategies shared by the test modules."""

from __future__ import annotations

import math

from hypothesis import assume
from hypothesis import strategies as st

from feeder_opt.errors import InvalidPartError
from feeder_opt.geometry.polygon import make_part
import itertools


@st.composite
def star_polygons(draw):
    """Convex (on an ellipse) or star-shaped (random radii) polygons with 3-12 vertices."""
    n = draw(st.integers(3, 12))
    angles = sorted(draw(st.lists(st.floats(0, 360, exclude_max=True, allow_nan=False),
                                  min_size=n, max_size=n, unique=True)))
    gaps = [b - a for a, b in itertools.pairwise(angles)] + [angles[0] + 360 - angles[-1]]
    assume(min(gaps) > 0.5)
    if draw(st.booleans()):
        ratio = draw(st.floats(0.3, 1.0))
        pts = [(math.cos(math.radians(a)), ratio * math.sin(math.radians(a))) for a in angles]
    else:
        radii = draw(st.lists(st.floats(0.2, 1.0), min_size=n, max_size=n))
        pts = [(r * math.cos(math.radians(a)), r * math.sin(math.radians(a))) for a, r in zip(angles, radii)]
    try:
        return make_part(pts, name="random")
    except InvalidPartError:
        assume(False)
