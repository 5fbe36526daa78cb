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
    round_off_rel : float
        A relative size below this is round-off, i.e. zero: a ring whose ends
        meet (SVG), a vertex on the hull, a DXF bulge (a straight segment), a
        ring probe on a boundary, a polygon's area against its shell's.
    inside_rel : float
        The centre of mass is strictly inside the hull when farther than this
        fraction of the part's size from its boundary.
    probe_deg : float
        Verification also samples this far either side of every breakpoint.
    period_deg : float
        Verification: final orientations agree modulo the symmetry period within this.
    count_rel : float
        Round-off forgiven when a ratio becomes a count: grid angles against
        their limit, arc segments per sweep.
    ceil_slack : float
        Round-off forgiven before a ceiling that must not fall short: the
        segments of a full circle that keep a chord tolerance.
    angle_rad : float
        Angles in radians read from CAD files: a sweep this close to a full turn is one.
    match_rel : float
        A saved part's centre of mass matches its file within this fraction of the part's size.
    margin_shrink_rel : float
        The continuous search's max-margin point is taken this fraction inside the
        optimal margin, so its classes keep some width against rounding.
    end_match_deg : float
        A class interval reaches a closed range end when within this of it (round-off only).
    jam_margin_deg : float
        Robust tuning keeps every fence at least this far above the jam angle and
        below 90 degrees (the model's strict inequalities as closed rows).
    row_slack_deg : float
        Robust tuning: a tuned design breaks a hard row (class or allowed range)
        when the row's slack is below minus this (solver round-off forgiven).
    solver_eps : float
        Absolute and relative convergence tolerance asked of the OSQP solver.
    sample_inside_rel : float
        Robust verification samples its random angle shifts this fraction inside
        the certified margin, so round-off does not push a shift onto its edge.
    foot_grow_rel : float
        Simulation feet: the support region is grown by this fraction of its
        width before the containment test, since hull corners lie on its boundary.
    tie_m : float
        Simulation: fence segments within this many metres of the nearest one
        are re-measured exactly (near ties of the vectorised first pass).
    tight_margin_deg : float
        A design whose fences may all be off by less than this at once gets a
        note (:func:`feeder_opt.design_notes.margin_notes`): about what a fence is
        mounted to, and what a ``belt`` exit is good to in MuJoCo (README, "Simulate").
    """

    angle_deg: float = 1e-9
    symmetry_rel: float = 1e-9
    knife_edge_deg: float = 1e-6
    collinear_deg: float = 1e-7
    duplicate_rel: float = 1e-12
    round_off_rel: float = 1e-12
    inside_rel: float = 1e-9
    probe_deg: float = 1e-7
    period_deg: float = 1e-6
    count_rel: float = 1e-6
    ceil_slack: float = 1e-9
    angle_rad: float = 1e-9
    match_rel: float = 1e-6
    margin_shrink_rel: float = 1e-9
    end_match_deg: float = 1e-12
    jam_margin_deg: float = 1e-6
    row_slack_deg: float = 1e-9
    solver_eps: float = 1e-9
    sample_inside_rel: float = 1e-7
    foot_grow_rel: float = 1e-9
    tie_m: float = 1e-9
    tight_margin_deg: float = 1.0


tol = Tolerances()
