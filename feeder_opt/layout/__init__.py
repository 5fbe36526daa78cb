"""The belt layout for fabrication: geometry (:mod:`.belt`), its JSON (:mod:`.plan`), DXF and SVG drawings.

Geometry only here; ezdxf is imported only when a DXF is written.
"""

from __future__ import annotations

from .belt import BeltLayout, FenceGeometry, belt_layout
from .plan import layout_json, write_layout

__all__ = ["BeltLayout", "FenceGeometry", "belt_layout", "layout_json", "write_layout"]
