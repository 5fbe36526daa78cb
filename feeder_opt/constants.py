"""The only tolerances of feeder-opt (docs/model.md fixes the angle ones)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Tolerances", "tol"]


@dataclass(frozen=True)
class Tolerances:
    """Tolerances, in one frozen place.

    Attributes
    ----------
    angle_deg : float
        docs/model.md's 1e-9 degrees: stable-edge and breakpoint tests, the
        on-breakpoint rule and the clean-exit test all share it.
    symmetry_rel : float
        Hull symmetry: every vertex within this fraction of the largest
        vertex distance from the centre of mass.
    knife_edge_deg : float
        A stability test closer than this to its boundary is flagged as a
        knife edge (its answer rests on the tolerance convention alone).
    collinear_deg : float
        Hull vertices whose exterior angle is below this are collinear and dropped.
    duplicate_rel : float
        Consecutive outline vertices closer than this fraction of the part's
        size are duplicates and dropped.
    """

    angle_deg: float = 1e-9
    symmetry_rel: float = 1e-9
    knife_edge_deg: float = 1e-6
    collinear_deg: float = 1e-7
    duplicate_rel: float = 1e-12


tol = Tolerances()
