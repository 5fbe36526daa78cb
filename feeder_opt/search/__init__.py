"""The shortest-feeder search (docs/model.md sections 4-5)."""

from .design import FeederDesign, Fence, design_from_fences, shortest_feeder, shortest_feeders
from .model import FeederModel
from .verify import edge_sets, verify_design

__all__ = [
    "FeederDesign",
    "FeederModel",
    "Fence",
    "design_from_fences",
    "edge_sets",
    "shortest_feeder",
    "shortest_feeders",
    "verify_design",
]
