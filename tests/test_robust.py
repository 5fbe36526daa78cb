"""Robust fence angles (:mod:`feeder_opt.robust`): hand-derived classes, brute force, proof.

Independent truths, not echoes:

* the 2:1 rectangle's classes are derived by hand from the docs/model.md formulas (breakpoints
  ``psi_v - sigma*atan(mu)``, exit contact normals ``nu_F = eta + sigma(x1 + x2)`` and
  ``nu_B = eta + sigma(90 + x2)``) and the LP margin must equal the closed form;
* the LP margin is compared with a brute-force scan that only calls
  :func:`feeder_opt.search.edge_sets` (explicit edge sets, no polytope): every corner
  (and random interior points) of the box of half-width ``t`` about the tuned angles must
  keep the nominal edge sets; the largest such ``t`` (bisection to 1e-5) must be the LP's;
* every tuned design is re-verified here by the dense simulator at our own perturbations,
  frictions and centres of mass (``make_part(..., com=...)``), on top of the library's check.

Every test that runs a convex solver carries the ``solver`` marker.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from feeder_opt import make_part, push_function, read_part
from feeder_opt.errors import VerificationError
from feeder_opt.robust import (
    ClassPolytope,
    RobustResult,
    Uncertainty,
    class_polytope,
    most_robust_feeder,
    tune_robustness,
)
from feeder_opt.search import (
    FeederModel,
    design_from_fences,
    edge_sets,
    shortest_feeder,
    shortest_feeders,
    verify_design,
)

from helpers.robust_brute import _corners, _keeps, _largest_t, brute_margin

MODELS = Path(__file__).resolve().parents[1] / "models"
RECT = [[0, 0], [2, 0], [2, 1], [0, 1]]
SOLVERS_QP = ("OSQP", "CLARABEL")
solver = pytest.mark.solver

# ------------------------------------------------------------------ the 2:1 rectangle by hand
#
# Body frame about the centroid c = (1, 0.5): vertices (+-1, +-0.5). Edge normals eta are
# 0, 180 (short edges, length 1, 1 from c) and 90, 270 (long edges, length 2, 0.5 from c).
# The hull vertices are seen from c at psi = +-ALPHA and 180 +- ALPHA, ALPHA = atan(0.5/1).
# With phi = atan(mu), a right fence (sigma = -1) has its breakpoints at psi + phi:
#     ALPHA + phi, 180 - ALPHA + phi, 180 + ALPHA + phi, 360 - ALPHA + phi,
# so the long edges' basins are (ALPHA + phi, 180 - ALPHA + phi) (edge 90) and that +180
# (edge 270), width 180 - 2 ALPHA = 126.87; the short ones are 2 ALPHA = 53.13 wide.
# Symmetry s = 2: edges 90 and 270 are one class, 0 and 180 the other.
#
# Design [x1, -x2]: left fence first, so S_1 = {0, 90, 180, 270} and sigma_1 = +1. Every
# edge eta of S_1 reaches fence 2 at (mod 180, two values, 90 apart)
#     belt : nu_B = eta + 90 + x2              -> {x2, x2 + 90}
#     fence: nu_F = eta + x1 + x2              -> {s, s + 90},  s = x1 + x2
#     band : the arc [nu_F, nu_B]              (width 90 - x1)
# Two values 90 apart can never both fall in a short basin (53.13 < 90), so S_2 is the
# long class: both values must lie in a long basin, mod 180 in L = (ALPHA+phi, 180-ALPHA+phi).
#   belt : x2 in (ALPHA + phi, 90 - ALPHA + phi): width 90 - 2 ALPHA, one row per end on x2
#          alone (||a||_1 = 1), so the margin is (90 - 2 ALPHA)/2 = 45 - ALPHA at x2 = 45 + phi,
#          whatever mu; x1 only has to stay clear of jam and 90.
#   fence: s in (ALPHA + phi, 90 - ALPHA + phi) or s in (90 + ALPHA + phi, 180 - ALPHA + phi)
#          (two cells of width 90 - 2 ALPHA); rows on x1 + x2 (||a||_1 = 2): the margin is
#          (90 - 2 ALPHA)/4 when the cell's centre is reachable in the allowed range, else
#          limited by the range (x1, x2 <= 70 at mu = 0.3 for the upper cell: s <= 140).
#   band : edge 0: [x1 + x2, 90 + x2] in L  -> x1 + x2 > ALPHA + phi, x2 < 90 - ALPHA + phi;
#          edge 90: [90 + x1 + x2, 180 + x2] in L + 180 -> x1 + x2 > 90 + ALPHA + phi.
#          Maximise t with x1 + x2 - 2t >= 90 + ALPHA + phi, x2 + t <= 90 - ALPHA + phi,
#          x_i + t <= 90 - 1e-6 (below 90) and the installed x_i in the allowed range.
#          Clean exits hold at every angle (all exterior angles are 90).
ALPHA = math.degrees(math.atan2(0.5, 1.0))  # 26.565...


def _phi(mu):
    return math.degrees(math.atan(mu))


def _hand_margin(exit, mu, lo, hi):
    """The closed-form LP margin of the rectangle's 2-fence design (derivation above)."""
    phi = _phi(mu)
    width = 90.0 - 2 * ALPHA
    if exit == "belt":
        return width / 2
    if exit == "fence":
        # the upper cell's centre s = 135 + phi needs x1 = x2 = 67.5 + phi/2 <= hi
        if 67.5 + phi / 2 <= hi:
            return width / 4
        return (2 * hi - (90 + ALPHA + phi)) / 2  # s pinned at 2*hi by the range
    # band at 1..89: x1 = 90 - 1e-6 - t (below 90), x2 = 90 - ALPHA + phi - t (edge 0's nu_B),
    # and the F row x1 + x2 - 2t = 90 + ALPHA + phi gives 4t = 90 - 2 ALPHA - 1e-6
    if hi >= 89:
        return (90 - 2 * ALPHA - 1e-6) / 4
    # band at 20..70: x1 = hi; if x2 = hi too, 2 hi - 2t = 90 + ALPHA + phi ...
    t_pinned = (2 * hi - (90 + ALPHA + phi)) / 2
    if hi <= 90 - ALPHA + phi - t_pinned:  # ... as long as edge 0's nu_B = 90 + x2 stays in
        return t_pinned
    # ... else x2 = 90 - ALPHA + phi - t: hi + 90 - ALPHA + phi - 3t = 90 + ALPHA + phi
    return (hi - 2 * ALPHA) / 3


RECT_CASES = [  # exit, mu, range, a design inside the class and its grid margin by hand
    ("belt", 0.0, (20, 70), [70.0, -63.0], (90 - ALPHA) - 63.0),        # x2 upper end
    ("belt", 0.3, (20, 70), [70.0, -63.0], (90 - ALPHA + _phi(0.3)) - 63.0),
    ("belt", 0.0, (1, 89), [89.0, -63.0], (90 - ALPHA) - 63.0),
    ("belt", 0.3, (1, 89), [89.0, -80.0], (90 - ALPHA + _phi(0.3)) - 80.0),
    ("fence", 0.0, (20, 70), [70.0, -70.0], ((180 - ALPHA) - 140.0) / 2),  # s = 140, upper cell
    ("fence", 0.3, (20, 70), [70.0, -70.0], (140.0 - (90 + ALPHA + _phi(0.3))) / 2),
    ("fence", 0.0, (1, 89), [89.0, -64.0], ((180 - ALPHA) - 153.0) / 2),
    ("fence", 0.3, (1, 89), [89.0, -81.0], ((180 - ALPHA + _phi(0.3)) - 170.0) / 2),
    ("band", 0.0, (20, 70), [70.0, -63.0], (90 - ALPHA) - 63.0),
    ("band", 0.3, (20, 70), [70.0, -70.0], (140.0 - (90 + ALPHA + _phi(0.3))) / 2),
    ("band", 0.0, (1, 89), [89.0, -63.0], (90 - ALPHA) - 63.0),
    ("band", 0.3, (1, 89), [89.0, -80.0], (90 - ALPHA + _phi(0.3)) - 80.0),
]


def test_hand_margins_are_the_expected_numbers():
    # the closed forms themselves, so a slip in the derivation shows up as a number
    assert ALPHA == pytest.approx(26.56505118, abs=1e-8)
    assert _hand_margin("belt", 0.3, 20, 70) == pytest.approx(18.43494882, abs=1e-8)
    assert _hand_margin("fence", 0.0, 20, 70) == pytest.approx(9.21747441, abs=1e-8)
    assert _hand_margin("fence", 0.3, 20, 70) == pytest.approx(3.36785229, abs=1e-8)
    assert _hand_margin("band", 0.0, 20, 70) == pytest.approx(5.62329922, abs=1e-8)
    assert _hand_margin("band", 0.3, 20, 70) == pytest.approx(3.36785229, abs=1e-8)
    assert _hand_margin("band", 0.3, 1, 89) == pytest.approx(9.21747416, abs=1e-8)


@functools.lru_cache(maxsize=None)
def _rect():
    return make_part(RECT, name="rectangle")


@solver
@pytest.mark.parametrize("exit, mu, rng, fences, grid_hand", RECT_CASES)
def test_rectangle_margin_by_hand(exit, mu, rng, fences, grid_hand):
    model = FeederModel(friction=mu, exit=exit, angle_min=rng[0], angle_max=rng[1])
    design = design_from_fences(_rect(), model, fences)
    # the class by hand: S_1 all four edges, S_2 the two long ones (hull edges 1 and 3)
    assert design.edge_sets == ((0, 1, 2, 3), (1, 3))
    r = tune_robustness(design)
    assert r.status == "optimal"
    assert r.margin_deg == pytest.approx(_hand_margin(exit, mu, *rng), abs=1e-6)
    # the grid design's own margin by hand (its nearest class row, or jam/90/range)
    assert r.grid_margin_deg == pytest.approx(grid_hand, abs=1e-6)
    x1, x2 = abs(r.design.angles[0]), abs(r.design.angles[1])
    phi = _phi(mu)
    if exit == "belt":  # the optimum is unique in x2: the centre of its interval
        assert x2 == pytest.approx(45 + phi, abs=1e-6)
        # fence 1 alone may move until it jams or reaches 90; fence 2 alone by the half-width
        assert r.tolerances_deg[0] == pytest.approx(min(x1 - phi, 90 - x1), abs=1e-5)
        assert r.tolerances_deg[1] == pytest.approx(45 - ALPHA, abs=1e-6)
    if exit == "fence" and 67.5 + phi / 2 <= rng[1]:  # the upper cell's centre
        assert x1 + x2 == pytest.approx(135 + phi, abs=1e-5)
    assert r.design.edge_sets == design.edge_sets


@solver
@pytest.mark.parametrize("exit", ["belt", "band", "fence"])
@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_rectangle_search_design_tunes_to_hand_margin(exit, mu):
    # the searched design of models/rectangle-2x1 (the same rectangle scaled by 20: angles
    # do not change) lies in the cell derived above, so it tunes to the same margin
    d = _design("rectangle-2x1", mu, exit)
    assert d.n_fences == 2
    assert _tuned("rectangle-2x1", mu, exit).margin_deg == pytest.approx(_hand_margin(exit, mu, 20, 70), abs=1e-6)


def test_rectangle_class_polytope_rows_by_hand():
    # belt at mu = 0.3: the class rows bound x2 alone to (ALPHA + phi, 90 - ALPHA + phi)
    phi = _phi(0.3)
    d = design_from_fences(_rect(), FeederModel(friction=0.3, exit="belt"), [70.0, -63.0])
    P = class_polytope(d)
    assert isinstance(P, ClassPolytope) and P.sides == (1, -1)
    cls = np.array(["->" in n for n in P.names])
    assert cls.any() and (P.A[cls, 0] == 0).all() and (np.abs(P.A[cls, 1]) == 1).all()
    upper = P.b[cls & (P.A[:, 1] > 0)].min()
    lower = (-P.b[cls & (P.A[:, 1] < 0)]).max()
    assert upper == pytest.approx(90 - ALPHA + phi, abs=1e-9)
    assert lower == pytest.approx(ALPHA + phi, abs=1e-9)
    # the allowed range binds the installed angles only; jam and 90 bind every error
    range_rows = np.array([(">=" in n or "<=" in n) and "->" not in n for n in P.names])
    assert range_rows.sum() == 4 and not P.robust[range_rows].any()
    assert P.robust[~range_rows].all()
    assert (P.l1[range_rows] == 0).all()
    jam = [b for n, b in zip(P.names, P.b) if "does not jam" in n]
    assert jam == pytest.approx([-(phi + 1e-6)] * 2)


@solver
@settings(max_examples=4, deadline=None)
@given(mu=st.floats(0.0, 0.45))
def test_rectangle_belt_margin_is_independent_of_friction(mu):
    # belt: the interval (ALPHA + phi, 90 - ALPHA + phi) slides with phi, its width does not
    phi = _phi(mu)
    model = FeederModel(friction=mu, exit="belt")
    d = design_from_fences(_rect(), model, [60.0, -float(round(45 + phi))])
    r = tune_robustness(d)
    assert r.status == "optimal"
    assert r.margin_deg == pytest.approx(45 - ALPHA, abs=1e-6)
    assert abs(r.design.angles[1]) == pytest.approx(45 + phi, abs=1e-6)


# ------------------------------------------------------------------ designs used below


@functools.lru_cache(maxsize=None)
def _part(name):
    return read_part(MODELS / f"{name}.json")


@functools.lru_cache(maxsize=None)
def _design(name, mu, exit, rng=(20, 70)):
    d = shortest_feeder(_part(name), FeederModel(friction=mu, exit=exit, angle_min=rng[0], angle_max=rng[1]))
    assert d.feasible, f"{name} mu={mu} {exit} {rng}: expected a feeder ({d.reason})"
    return d


@functools.lru_cache(maxsize=None)
def _tuned(name, mu, exit, rng=(20, 70)):
    return tune_robustness(_design(name, mu, exit, rng))


# ------------------------------------------------------------------ brute force (edge_sets only)

BRUTE = [  # small designs from models/: exits fence, belt and band (band needs angles 1..89)
    ("rectangle-2x1", 0.0, "fence", (20, 70)),
    ("rectangle-2x1", 0.3, "belt", (20, 70)),
    ("rectangle-2x1", 0.0, "band", (20, 70)),
    ("rectangle-2x1", 0.3, "band", (1, 89)),
    ("triangle", 0.3, "fence", (20, 70)),
    ("triangle", 0.0, "fence", (1, 89)),
    ("triangle", 0.0, "belt", (1, 89)),
    ("quadrilateral", 0.3, "fence", (20, 70)),
    ("quadrilateral", 0.3, "belt", (20, 70)),
    ("quadrilateral", 0.3, "band", (1, 89)),
    ("trapezoid", 0.3, "fence", (20, 70)),
    ("trapezoid", 0.3, "belt", (20, 70)),
    ("trapezoid", 0.0, "belt", (1, 89)),
    ("gear", 0.0, "band", (1, 89)),
    ("hex-nut", 0.3, "band", (20, 70)),  # one fence: jam and 90 bound the margin
]


@solver
@pytest.mark.parametrize("name, mu, exit, rng", BRUTE)
def test_lp_margin_matches_brute_force(name, mu, exit, rng):
    r = _tuned(name, mu, exit, rng)
    assert r.status == "optimal"
    part, signed = _part(name), r.design.angles
    bf = brute_margin(part, mu, exit, signed)
    assert bf == pytest.approx(r.margin_deg, abs=1e-3)
    # both ways, explicitly: just inside every perturbation keeps the class ...
    nominal = edge_sets(part, mu, exit, signed)
    k = len(signed)
    inside = _corners(k) + list(np.random.default_rng(7).uniform(-1, 1, (32, k)))
    assert _keeps(part, mu, exit, signed, nominal, r.margin_deg - 1e-4, inside)
    # ... and just outside some corner breaks it (a class row, or jam / 90 degrees)
    assert not _keeps(part, mu, exit, signed, nominal, r.margin_deg + 1e-4, _corners(k))


@solver
@pytest.mark.parametrize("name, mu, exit, rng", BRUTE)
def test_grid_margin_matches_brute_force(name, mu, exit, rng):
    r = _tuned(name, mu, exit, rng)
    bf = brute_margin(_part(name), mu, exit, _design(name, mu, exit, rng).angles)
    assert bf == pytest.approx(r.grid_margin_deg, abs=1e-3)


@solver
@pytest.mark.parametrize("name, mu, exit, rng", BRUTE[:10])
def test_per_fence_tolerances_match_brute_force(name, mu, exit, rng):
    r = _tuned(name, mu, exit, rng)
    signed = r.design.angles
    k = len(signed)
    for j in range(k):
        axis = np.zeros(k)
        axis[j] = 1.0
        bf = _largest_t(_part(name), mu, exit, signed, [axis, -axis])
        assert bf == pytest.approx(r.tolerances_deg[j], abs=1e-3), f"fence {j + 1}"


@solver
def test_per_fence_tolerance_is_sound_but_per_cell():
    """tolerances_deg are per cell (each edge's image basin kept), so they may be conservative."""
    # t-part, belt, mu = 0, 1..89: fence 2 alone may move from 33.38 down to 0 (jam) or up by
    # 41.7 with the edge sets unchanged, but the LP stops at a row 1.378 away (edge 5's nu_B
    # leaves its basin for a neighbour whose edge is already in S_2)
    r = _tuned("t-part", 0.0, "belt", (1, 89))
    signed, k = r.design.angles, r.design.n_fences
    axis = np.eye(k)[1]
    bf = _largest_t(_part("t-part"), 0.0, "belt", signed, [axis, -axis])
    assert bf >= r.tolerances_deg[1] - 1e-3  # sound
    assert bf > r.tolerances_deg[1] + 10  # and here far from tight: the edge sets survive the cell row


# ------------------------------------------------------------------ properties over models/

PROPERTY_CASES = [  # every bundled part x exit model with a feeder at 20..70, at mu = 0.3 where
    # one exists there (else mu = 0); keyed-shaft at mu = 0 has none (and a slow search)
    ("bracket-with-hole", 0.3, "fence"), ("bracket-with-hole", 0.0, "belt"),
    ("gear", 0.0, "fence"), ("gear", 0.0, "belt"),
    ("hex-nut", 0.3, "fence"), ("hex-nut", 0.3, "belt"), ("hex-nut", 0.0, "band"),
    ("keyed-shaft", 0.3, "fence"), ("keyed-shaft", 0.3, "belt"), ("keyed-shaft", 0.3, "band"),
    ("l-bracket", 0.3, "fence"),
    ("offset-com", 0.3, "fence"), ("offset-com", 0.3, "belt"), ("offset-com", 0.0, "belt"),
    ("pentagon", 0.3, "fence"), ("pentagon", 0.3, "belt"),
    ("quadrilateral", 0.3, "fence"), ("quadrilateral", 0.3, "belt"),
    ("rectangle-2x1", 0.0, "fence"), ("rectangle-2x1", 0.0, "belt"), ("rectangle-2x1", 0.0, "band"),
    ("rectangle-2x1", 0.3, "fence"), ("rectangle-2x1", 0.3, "belt"), ("rectangle-2x1", 0.3, "band"),
    ("square", 0.3, "fence"), ("square", 0.3, "belt"), ("square", 0.0, "band"),
    ("t-part", 0.3, "fence"), ("t-part", 0.0, "fence"),
    ("trapezoid", 0.3, "fence"), ("trapezoid", 0.3, "belt"),
    ("triangle", 0.3, "fence"), ("triangle", 0.0, "fence"),
]


@solver
@pytest.mark.parametrize("name, mu, exit", PROPERTY_CASES)
def test_tuned_design_properties(name, mu, exit):
    d, r = _design(name, mu, exit), _tuned(name, mu, exit)
    model = d.model
    assert isinstance(r, RobustResult) and r.status == "optimal", r.message
    # never less robust than the grid design it came from
    assert r.margin_deg >= r.grid_margin_deg - 1e-9
    assert r.margin_deg >= 0
    # same length, same sides, same class (edge sets), and it passes the dense verifier
    t = r.design
    assert t.n_fences == d.n_fences
    assert [f.side for f in t.fences] == [f.side for f in d.fences]
    assert t.edge_sets == d.edge_sets
    verify_design(t.part, mu, exit, t.angles)
    # the installed angles lie in the allowed range
    assert all(model.angle_min - 1e-9 <= abs(g) <= model.angle_max + 1e-9 for g in t.angles)
    # margin_deg on every fence; each fence alone may be off at least as much as all at once
    assert all(f.margin_deg == r.margin_deg for f in t.fences)
    assert len(r.tolerances_deg) == t.n_fences
    assert all(tj >= r.margin_deg - 1e-9 for tj in r.tolerances_deg)
    assert r.solver in ("HIGHS", "CLARABEL") and r.solver_stats["status"] == "optimal"
    assert f"{r.margin_deg:.3f}" in r.message


@solver
@pytest.mark.parametrize("name, mu, exit", PROPERTY_CASES[::3])
def test_tuned_design_survives_our_own_perturbations(name, mu, exit):
    # proof, not trust: our own random perturbations of all angles within the margin
    r = _tuned(name, mu, exit)
    t, x = r.margin_deg * (1 - 1e-6), np.array(r.design.angles)
    rng = np.random.default_rng(zlib.crc32(f"{name} {mu} {exit}".encode()))
    k = len(x)
    shifts = [t * rng.choice([-1.0, 1.0], k) for _ in range(3)] + [rng.uniform(-t, t, k) for _ in range(3)]
    for s in shifts:
        fences = np.sign(x) * (np.abs(x) + s)
        verify_design(r.design.part, mu, exit, fences, period=360.0 / r.design.part.symmetry)


@solver
def test_to_json_carries_the_certificate():
    r = _tuned("rectangle-2x1", 0.3, "belt")
    j = r.to_json()
    assert j["status"] == "optimal" and j["margin_deg"] == r.margin_deg
    assert j["grid_margin_deg"] == r.grid_margin_deg and j["tolerances_deg"] == list(r.tolerances_deg)
    assert j["friction_range"] is None and j["com_radius"] == 0.0 and j["preference"] == "margin"


@solver
@pytest.mark.parametrize("name", ["quadrilateral", "l-bracket"])
def test_knife_edge_is_not_robust_without_uncertainty(name):
    # docs/model.md: at mu = 0 the quadrilateral's perpendicular from c lands exactly on a vertex;
    # the L-bracket has the same knife edge. Moving c by 1e-6 changes the stable edges, so no
    # margin can be certified.
    part = _part(name)
    d = shortest_feeder(part, FeederModel(friction=0.0, exit="fence"))
    r = tune_robustness(d)
    assert r.status == "not_robust" and r.margin_deg is None
    assert re.search(r"changes stability inside the uncertainty", r.message)
    counts = {push_function(make_part(part.vertices, com=part.com + np.array(dc)), 1, 0.0).n_stable
              for dc in ([0, 1e-6], [0, -1e-6], [1e-6, 0], [-1e-6, 0])}
    assert len(counts) == 2  # independent: the stable edge count really changes


@solver
def test_a_failing_recheck_raises(monkeypatch):
    # loosen the class rows by 10 degrees: the LP then claims a margin the physics does not
    # have, and the dense re-check at perturbations within it must raise
    import feeder_opt.robust as robust

    real = robust.class_polytope

    def loose(design, unc=None):
        P = real(design, unc)
        cls = np.array(["->" in n for n in P.names])
        return ClassPolytope(A=P.A, b=P.b + 10.0 * cls * P.l1, names=P.names, sides=P.sides,
                             robust=P.robust, not_robust=P.not_robust)

    monkeypatch.setattr(robust, "class_polytope", loose)
    d = design_from_fences(_rect(), FeederModel(friction=0.3, exit="belt"), [70.0, -63.0])
    with pytest.raises(VerificationError, match="tuned design fails at angles"):
        tune_robustness(d)


def test_infeasible_design_is_reported_not_tuned():
    d = shortest_feeder(_rect(), FeederModel(friction=2.5))  # tumbles on both sides
    r = tune_robustness(d)
    assert r.status == "infeasible" and r.margin_deg is None and r.message == "no feeder to tune"


# ------------------------------------------------------------------ uncertainty


def _verify_under(design, mus, coms, shifts):
    """Dense verification at every friction, centre of mass and angle shift (our own choice)."""
    part = design.part
    period = 360.0 / part.symmetry
    x = np.array(design.angles)
    for c in coms:
        p = make_part(part.vertices, com=c, holes=part.holes)
        for mu in mus:
            for s in shifts:
                verify_design(p, mu, design.model.exit, np.sign(x) * (np.abs(x) + s), period=period)


def _disk(center, radius, rng, n=6):
    """Points on the circle (random angles) and inside the disk of the given radius."""
    a = rng.uniform(0, 2 * np.pi, n)
    rr = np.r_[np.full(n // 2, radius), radius * np.sqrt(rng.uniform(0, 1, n - n // 2))]
    return [np.asarray(center)] + [np.asarray(center) + r_ * np.array([np.cos(b), np.sin(b)])
                                   for r_, b in zip(rr, a)]


@solver
def test_friction_range_margin_by_hand():
    # belt, mu in [0.2, 0.4]: the right fence's long basin (ALPHA + phi, 180 - ALPHA + phi)
    # shrinks to its innermost (ALPHA + atan 0.4, 180 - ALPHA + atan 0.2); x2 lies in
    # (ALPHA + atan 0.4, 90 - ALPHA + atan 0.2), so t = (90 - 2 ALPHA - (atan .4 - atan .2))/2
    lo, hi = 0.2, 0.4
    d = design_from_fences(_rect(), FeederModel(friction=0.3, exit="belt"), [70.0, -63.0])
    r = tune_robustness(d, Uncertainty(friction_range=(lo, hi)))
    assert r.status == "optimal"
    hand = (90 - 2 * ALPHA - (_phi(hi) - _phi(lo))) / 2
    assert r.margin_deg == pytest.approx(hand, abs=1e-6)
    assert abs(r.design.angles[1]) == pytest.approx(45 + (_phi(lo) + _phi(hi)) / 2, abs=1e-6)
    assert r.margin_deg <= 45 - ALPHA  # the margin without uncertainty, by hand
    t = r.margin_deg * (1 - 1e-6)
    shifts = [t * np.array(c) for c in _corners(2)]
    _verify_under(r.design, np.linspace(lo, hi, 5), [r.design.part.com], shifts)


@solver
def test_com_radius_margin_by_hand():
    # a centre of mass within r of c turns every vertex direction by at most asin(r/rho),
    # rho = |(1, 0.5)|; both basin ends move inwards by that: t = 45 - ALPHA - asin(r/rho)
    radius = 0.1
    d = design_from_fences(_rect(), FeederModel(friction=0.3, exit="belt"), [70.0, -63.0])
    r = tune_robustness(d, Uncertainty(com_radius=radius))
    assert r.status == "optimal"
    hand = 45 - ALPHA - math.degrees(math.asin(radius / math.hypot(1.0, 0.5)))
    assert r.margin_deg == pytest.approx(hand, abs=1e-6)
    assert r.margin_deg <= 45 - ALPHA  # the margin without uncertainty, by hand
    t = r.margin_deg * (1 - 1e-6)
    rng = np.random.default_rng(3)
    shifts = [np.zeros(2)] + [t * np.array(c) for c in _corners(2)]
    _verify_under(r.design, [0.3], _disk(r.design.part.com, radius, rng), shifts)


@solver
def test_com_radius_that_empties_the_class_is_infeasible():
    # mu = 0, belt: x2 must lie in (ALPHA + a, 90 - ALPHA - a), a = asin(r/rho), empty once
    # a > 45 - ALPHA (r > 0.354). At r = 0.4, a = 20.97 stays below the short edges' stability
    # margin ALPHA = 26.57 (no edge changes stability: r < 0.5), so the LP itself is infeasible
    radius = 0.4
    a = math.degrees(math.asin(radius / math.hypot(1.0, 0.5)))
    assert 45 - ALPHA < a < ALPHA
    d = design_from_fences(_rect(), FeederModel(friction=0.0, exit="belt"), [70.0, -63.0])
    r = tune_robustness(d, Uncertainty(com_radius=radius))
    assert r.status == "infeasible" and r.margin_deg is None and r.design is d
    assert r.message == "no fence angles keep this design's classes under the uncertainty"
    # the grid design's margin is negative: x2 = 63 lies above the shrunken upper end
    assert r.grid_margin_deg == pytest.approx((90 - ALPHA - a) - 63.0, abs=1e-9)


def test_uncertainty_is_frozen():
    u = Uncertainty(com_radius=0.1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        u.com_radius = 0.2  # type: ignore[misc]


UNCERTAIN = [  # design, uncertainty containing the nominal friction
    ("rectangle-2x1", 0.3, "fence", Uncertainty(friction_range=(0.27, 0.33))),
    ("rectangle-2x1", 0.3, "band", Uncertainty(friction_range=(0.25, 0.3))),
    ("quadrilateral", 0.3, "belt", Uncertainty(friction_range=(0.29, 0.31))),
    ("trapezoid", 0.3, "belt", Uncertainty(friction_range=(0.3, 0.34))),
]


@solver
@pytest.mark.parametrize("name, mu, exit, unc", UNCERTAIN)
def test_uncertainty_never_increases_the_margin(name, mu, exit, unc):
    nominal = _tuned(name, mu, exit)
    r = tune_robustness(_design(name, mu, exit), unc)
    assert r.status == "optimal", r.message
    assert 0 <= r.margin_deg <= nominal.margin_deg + 1e-9
    assert r.grid_margin_deg <= nominal.grid_margin_deg + 1e-9
    part = r.design.part
    lo, hi = unc.friction_range or (mu, mu)
    rng = np.random.default_rng(11)
    t = r.margin_deg * (1 - 1e-6)
    k = r.design.n_fences
    shifts = [np.zeros(k), t * rng.choice([-1.0, 1.0], k), rng.uniform(-t, t, k)]
    coms = _disk(part.com, unc.com_radius, rng, n=4) if unc.com_radius else [part.com]
    _verify_under(r.design, sorted({lo, hi, 0.5 * (lo + hi), float(rng.uniform(lo, hi))}), coms, shifts)


@solver
def test_friction_range_across_the_short_edge_limit_is_not_robust():
    # the short edges are stable iff mu < (L/2)/d = 0.5 (docs/model.md): [0.3, 0.6] crosses it
    d = _design("rectangle-2x1", 0.3, "belt")
    assert push_function(_rect(), 1, 0.3).n_stable == 4 and push_function(_rect(), 1, 0.6).n_stable == 2
    r = tune_robustness(d, Uncertainty(friction_range=(0.3, 0.6)))
    assert r.status == "not_robust" and r.margin_deg is None
    assert re.search(r"hull edge \d+ of (left|right) fences changes stability inside the uncertainty", r.message)
    assert r.design is d and all(f.margin_deg is None for f in r.design.fences)


@solver
def test_com_radius_that_destabilises_a_short_edge_is_not_robust():
    # mu = 0.3, left fence: the short edge x = 2 is stable iff the force line through c at
    # atan(0.3) above the normal hits it, c_y + 0.3 (2 - c_x) < 1, i.e. it flips once c moves
    # 0.2/|(-0.3, 1)| = 0.19 in direction (-0.3, 1). A radius of 0.25 contains such a c.
    radius = 0.25
    d = design_from_fences(_rect(), FeederModel(friction=0.3, exit="belt"), [70.0, -63.0])
    r = tune_robustness(d, Uncertainty(com_radius=radius))
    assert r.status == "not_robust"
    assert "changes stability" in r.message
    u = np.array([-0.3, 1.0]) / math.hypot(0.3, 1.0)
    moved = make_part(RECT, com=np.array([1.0, 0.5]) + radius * u)
    assert push_function(moved, 1, 0.3).n_stable == 3  # independent: an edge did change


@solver
def test_friction_range_inside_the_stable_interval_is_robust():
    # mu in [0.1, 0.45] < 0.5: the short edges stay stable on both sides (d_minus of a left
    # fence, 26.57 - atan(mu), stays in [2.33, 20.85] > 0)
    lo, hi = 0.1, 0.45
    for mu in np.linspace(lo, hi, 8):
        assert push_function(_rect(), 1, mu).n_stable == 4 and push_function(_rect(), -1, mu).n_stable == 4
    d = _design("rectangle-2x1", 0.3, "belt")
    r = tune_robustness(d, Uncertainty(friction_range=(lo, hi)))
    assert r.status == "optimal", r.message
    # by hand as above: x2 in (ALPHA + atan 0.45, 90 - ALPHA + atan 0.1)
    assert r.margin_deg == pytest.approx((90 - 2 * ALPHA - (_phi(hi) - _phi(lo))) / 2, abs=1e-6)


# ------------------------------------------------------------------ QP preferences

QP_CASES = [("rectangle-2x1", 0.3, "belt"), ("triangle", 0.3, "fence"), ("quadrilateral", 0.3, "fence")]


@functools.lru_cache(maxsize=None)
def _qp(name, mu, exit, preference, weight=0.01):
    return tune_robustness(_design(name, mu, exit), Uncertainty(preference=preference, weight=weight))


@solver
@pytest.mark.parametrize("name, mu, exit", QP_CASES)
@pytest.mark.parametrize("preference", ["near", "steep"])
def test_qp_preferences_are_optimal_and_certified(name, mu, exit, preference):
    r = _qp(name, mu, exit, preference)
    assert r.status == "optimal" and r.solver in SOLVERS_QP
    assert r.margin_deg >= 0 and r.margin_deg >= r.grid_margin_deg - 1e-9
    d = r.design
    assert d.n_fences == _design(name, mu, exit).n_fences
    assert all(20 - 1e-9 <= abs(g) <= 70 + 1e-9 for g in d.angles)
    # the certificate holds: every corner just inside the margin keeps the class
    nominal = edge_sets(d.part, mu, exit, d.angles)
    assert _keeps(d.part, mu, exit, d.angles, nominal, r.margin_deg * (1 - 1e-6), _corners(d.n_fences))


@solver
@pytest.mark.parametrize("name, mu, exit", QP_CASES)
def test_steep_is_at_least_as_steep_as_near(name, mu, exit):
    near, steep = _qp(name, mu, exit, "near"), _qp(name, mu, exit, "steep")
    assert np.mean(np.abs(steep.design.angles)) >= np.mean(np.abs(near.design.angles)) - 1e-6


@solver
def test_near_an_optimal_target_returns_it():
    # with the LP optimum as target the QP objective -t + w/2 |x - target|^2 is minimised
    # exactly there: same margin, same angles
    lp = _tuned("triangle", 0.3, "fence")
    target = tuple(abs(g) for g in lp.design.angles)
    r = tune_robustness(_design("triangle", 0.3, "fence"), Uncertainty(preference="near", target=target))
    assert r.status == "optimal" and r.solver in SOLVERS_QP
    assert r.margin_deg == pytest.approx(lp.margin_deg, abs=1e-4)
    assert np.abs(np.abs(r.design.angles) - np.array(target)).max() < 1e-3


# ------------------------------------------------------------------ validation

UNCERTAINTY_ERRORS = [
    (dict(friction_range=(0.4, 0.2)), "friction range must satisfy 0 <= lo <= hi, got 0.4:0.2"),
    (dict(friction_range=(-0.1, 0.2)), "friction range must satisfy 0 <= lo <= hi, got -0.1:0.2"),
    (dict(friction_range=(0.1, math.inf)), "friction range must satisfy 0 <= lo <= hi, got 0.1:inf"),
    (dict(friction_range=(math.nan, 0.2)), "friction range must satisfy 0 <= lo <= hi, got nan:0.2"),
    (dict(com_radius=-1.0), "com radius must be >= 0, got -1.0"),
    (dict(com_radius=math.nan), "com radius must be >= 0, got nan"),
    (dict(com_radius=math.inf), "com radius must be >= 0, got inf"),
    (dict(preference="fast"), "'fast' is not a valid preference, must be one of margin, near, steep"),
]


@pytest.mark.parametrize("kwargs, message", UNCERTAINTY_ERRORS)
def test_uncertainty_validation(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        Uncertainty(**kwargs)


def test_uncertainty_defaults_are_valid():
    u = Uncertainty()
    assert (u.friction_range, u.com_radius, u.preference, u.target) == (None, 0.0, "margin", None)
    Uncertainty(friction_range=(0.3, 0.3), com_radius=0.0, preference="steep")


@pytest.mark.parametrize("weight", [-1.0, math.nan, math.inf])
def test_uncertainty_rejects_a_bad_weight(weight):
    with pytest.raises(ValueError, match="weight"):
        Uncertainty(preference="near", weight=weight)


# ------------------------------------------------------------------ most_robust_feeder


@solver
def test_most_robust_is_at_least_the_shortest_feeders_margin():
    part, model = _part("trapezoid"), FeederModel(friction=0.3, exit="belt")
    best, n, capped = most_robust_feeder(part, model)
    designs, _ = shortest_feeders(part, model)
    margins = [tune_robustness(d).margin_deg for d in designs]
    assert best.status == "optimal" and not capped and n == len(designs) == 2
    # shortest_feeder's design is one of them (same class sequence as the first)
    single = _tuned("trapezoid", 0.3, "belt")
    assert single.margin_deg in margins
    assert best.margin_deg >= single.margin_deg - 1e-9
    assert best.margin_deg == max(margins)
    assert best.design.n_fences == single.design.n_fences


@solver
def test_most_robust_cap():
    part, model = _part("trapezoid"), FeederModel(friction=0.3, exit="belt")
    best, n, capped = most_robust_feeder(part, model, cap=1)
    assert (n, capped) == (1, True) and best.status == "optimal"


def test_most_robust_without_a_feeder():
    best, n, capped = most_robust_feeder(_rect(), FeederModel(friction=2.5))
    assert (best.status, n, capped) == ("infeasible", 0, False)


@solver
def test_other_cell_of_the_rectangle_class_tunes_to_hand_margin():
    # fence exit, mu = 0.3: s = x1 + x2 in (ALPHA + phi, 90 - ALPHA + phi) is a second cell
    # of the same class (same edge sets as [70, -70]), and its centre s = 45 + phi is reachable
    # in 20..70 (x1 = x2 = 30.85): margin (90 - 2 ALPHA)/4
    model = FeederModel(friction=0.3, exit="fence", angle_step=5)
    low = design_from_fences(_rect(), model, [30.0, -30.0])
    high = design_from_fences(_rect(), model, [70.0, -70.0])
    assert low.edge_sets == high.edge_sets
    r = tune_robustness(low)
    assert r.margin_deg == pytest.approx((90 - 2 * ALPHA) / 4, abs=1e-6)
    assert brute_margin(_rect(), 0.3, "fence", r.design.angles) == pytest.approx(r.margin_deg, abs=1e-3)
    assert tune_robustness(high).margin_deg == pytest.approx(_hand_margin("fence", 0.3, 20, 70), abs=1e-6)


@solver
def test_most_robust_finds_the_best_cell_of_a_class():
    # [30, -30] is a shortest grid design with the same class sequence as [70, -70], and it
    # tunes to 9.22 degrees; most_robust_feeder only ever sees one of them
    model = FeederModel(friction=0.3, exit="fence", angle_step=5)
    best, n, capped = most_robust_feeder(_rect(), model)
    assert best.margin_deg >= (90 - 2 * ALPHA) / 4 - 1e-6


# ------------------------------------------------------------------ the command line


@pytest.mark.solver
def test_design_robust_on_the_command_line_prints_the_tolerances_and_fills_the_json(tmp_path):
    import json

    from click.testing import CliRunner

    from feeder_opt.cli import main

    out = tmp_path / "d.json"
    part = Path(__file__).resolve().parent.parent / "models" / "rectangle-2x1.json"
    r = CliRunner().invoke(main, ["design", str(part), "--exit", "belt", "--robust", "--friction-range", "0.25:0.35",
                                  "--com-radius", "0.2", "--json", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(out.read_text())
    rob = doc["robust"]
    assert rob["status"] == "optimal" and rob["solver"] in ("HIGHS", "CLARABEL")
    assert (rob["friction_range"], rob["com_radius"]) == ([0.25, 0.35], 0.2)
    # tuning never loses, and here it gains; the grid design's fence at +70 may not go steeper
    # than --angles allows, so its own margin is 0
    assert rob["margin_deg"] > rob["grid_margin_deg"] >= 0
    assert [f["margin_deg"] for f in doc["fences"]] == pytest.approx([rob["margin_deg"]] * 2, abs=1e-9)
    assert "own tolerance" in r.output and "grid angle" in r.output
    grid = ", ".join(f"{a:+g}" for a in rob["grid_angles_deg"])
    assert f"every fence may be off by {rob['margin_deg']:.3f} deg at once (the grid design {grid}: " in r.output
    r = CliRunner().invoke(main, ["design", str(part), "--robust", "--friction-range", "0.4:0.3"])
    assert r.exit_code == 2 and "is not a valid friction range" in r.stderr


# ----------------------------------------------------------------- the margin of an untuned design, and its note


@functools.lru_cache(maxsize=None)
def _belt_design(name: str):
    from feeder_opt import FeederModel, shortest_feeder

    return shortest_feeder(read_part(Path(__file__).parent.parent / "models" / f"{name}.json"), FeederModel(exit="belt"))


def _holds(design, shift) -> bool:
    """Independent of the polytope: dense verification of the design with every fence turned by ``shift``."""
    from feeder_opt.search.verify import verify_design

    g = np.asarray(design.angles, dtype=float)
    try:
        return len(verify_design(design.part, design.model.friction, design.model.exit, g + np.sign(g) * shift)) == 1
    except VerificationError:
        return False


@pytest.mark.parametrize("name", ["pentagon", "trapezoid", "quadrilateral", "offset-com"])
def test_an_untuned_design_holds_at_every_corner_of_its_margin(name):
    import itertools

    from feeder_opt.robust_polytope import design_margins

    design = _belt_design(name)
    t, per = design_margins(design)
    assert 0 < t <= min(per)
    k = len(design.angles)
    assert all(_holds(design, 0.98 * t * np.array(s)) for s in itertools.product((-1.0, 1.0), repeat=k))
    for j in range(k):  # each fence alone, both ways, up to the nearer of its margin and the allowed range's
        reach = min(per[j], 89.0 - abs(design.angles[j]))
        assert all(_holds(design, s * 0.98 * reach * np.eye(k)[j]) for s in (-1.0, 1.0)), j


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-0.98, 0.98), min_size=6, max_size=6))
def test_an_untuned_design_holds_anywhere_inside_its_margin(u):
    from feeder_opt.robust_polytope import design_margins

    design = _belt_design("pentagon")
    t, _ = design_margins(design)
    assert _holds(design, t * np.array(u))


def test_the_pentagons_margins_are_tight_and_its_note_names_them():
    """Past its own margin each tight fence breaks the design one way (what MuJoCo showed at fence 6)."""
    from feeder_opt.design_notes import design_notes, margin_notes
    from feeder_opt.robust_polytope import design_margins

    design = _belt_design("pentagon")
    t, per = design_margins(design)
    assert round(t, 2) == 0.05 and [round(p, 2) for p in per][5] == 0.62
    for j in (1, 2, 3, 5):
        e = np.eye(6)[j]
        assert _holds(design, -1.5 * per[j] * e) != _holds(design, 1.5 * per[j] * e), j
    (note,) = margin_notes(design)
    assert "within 0.05 degrees" in note and "(fence 2 alone: 0.05)" in note and note in design_notes(design)
    assert margin_notes(_belt_design("rectangle-2x1")) == []  # 10.1 degrees: nothing to say
    tuned = dataclasses.replace(design, fences=tuple(dataclasses.replace(f, margin_deg=0.05) for f in design.fences))
    assert margin_notes(tuned) == []  # a tuned design reports its margin itself
    assert margin_notes(dataclasses.replace(design, certified=False)) == []


def test_the_margin_note_reaches_the_cli_the_json_and_the_report(tmp_path):
    from click.testing import CliRunner

    from feeder_opt.cli import main

    models = Path(__file__).parent.parent / "models"
    out, rep = tmp_path / "d.json", tmp_path / "r.html"
    res = CliRunner().invoke(main, ["design", str(models / "pentagon.json"), "--exit", "belt", "--json", str(out)])
    assert res.exit_code == 0, res.output
    assert ("margin: every fence may be off by 0.05 deg at once as set (fence 2 alone: 0.05); little: --robust"
            in res.output)  # the CLI's own line; the note is for the JSON, the batch and the report
    rect = CliRunner().invoke(main, ["design", str(models / "rectangle-2x1.json"), "--exit", "belt"])
    assert "margin: every fence may be off by 10.13 deg at once as set (fence 2 alone: 10.13)\n" in rect.output
    notes = __import__("json").loads(out.read_text())["notes"]
    assert any("within 0.05 degrees" in n for n in notes)
    assert CliRunner().invoke(main, ["report", str(out), "--out", str(rep)]).exit_code == 0
    assert "within 0.05 degrees" in rep.read_text(encoding="utf-8")
    plain, plain_rep = tmp_path / "rect.json", tmp_path / "rect.html"
    assert CliRunner().invoke(main, ["design", str(models / "rectangle-2x1.json"), "--json", str(plain)]).exit_code == 0
    assert CliRunner().invoke(main, ["report", str(plain), "--out", str(plain_rep)]).exit_code == 0
    assert "As set, every fence may be off by 3.37° at once (fence 1 alone: 6.74°)." in plain_rep.read_text("utf-8")
    robust = CliRunner().invoke(main, ["design", str(models / "pentagon.json"), "--exit", "belt", "--robust"])
    assert "as set" not in robust.output  # --robust prints the grid design's margin itself
