"""The belt layout, now :mod:`feeder_opt.layout.belt` (re-exported here for code that imports it from the report)."""

from __future__ import annotations

from ..layout.belt import (GAP, MARGIN_DEG, MIN_WIDTH, BeltLayout, FenceGeometry, belt_layout, fence_lengths,
                           placed_outline, slide_length)

__all__ = ["GAP", "MIN_WIDTH", "MARGIN_DEG", "FenceGeometry", "BeltLayout", "belt_layout", "placed_outline",
           "fence_lengths", "slide_length"]
