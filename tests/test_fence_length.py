"""Fence length (docs/model.md section 7): Peshkin's bound on the push a fence must give."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import MODELS, QUADRILATERAL, RECTANGLE, TRIANGLE

from feeder_opt import make_part, push_function, read_part
from feeder_opt.geometry.angles import wrap180
from feeder_opt.mechanics.fence_length import FenceLength, fence_length, peshkin_push, push_distance_from
import itertools

SIM_REL = 1e-5  # the midpoint rule's own error (tiny: its end cell is allowed for separately)

PENTAGON = [[0, 0], [3, 0], [3.8, 1.8], [1.5, 3.2], [-0.6, 1.6]]


def simulate(part, side, mu, nu0, step=5e-4):
    """Integrate the slowest rotation rate of section 7 along the actual contact, by brute force.

    The contact vertex is whichever hull vertex supports the part in direction
    ``nu`` (found afresh at every step, not from the cone bookkeeping), the
    sense of rotation is the sign of ``sin(nu + sigma*phi - psi_p)``, and the
    walk stops where that sense flips (the resting edge). Midpoint rule.
    """
    q = np.asarray(part.hull, float) - part.com
    a = np.hypot(q[:, 0], q[:, 1]).max()
    phi = side * math.degrees(math.atan(mu))
    psi_p = np.degrees(np.arctan2(q[:, 1], q[:, 0]))

    def sense(nu):
        u = np.c_[np.cos(np.radians(nu)), np.sin(np.radians(nu))]
        k = np.argmax(u @ q.T, axis=1)
        return k, np.sign(np.sin(np.radians(nu + phi - psi_p[k])))

    _, (d,) = sense(np.array([nu0]))
    mids, ks = [], []
    for chunk in range(int(360 / 5)):  # 5-degree chunks until the sense flips
        mid = nu0 + d * (chunk * 5 + (np.arange(int(5 / step)) + 0.5) * step)
        k, s = sense(mid)
        flip = np.flatnonzero(s != d)
        end = flip[0] if len(flip) else len(mid)
        mids.append(mid[:end])
        ks.append(k[:end])
        if len(flip):
            break
    mid, k = np.concatenate(mids), np.concatenate(ks)
    rho = np.hypot(q[k, 0], q[k, 1])
    psi = np.radians(np.abs(wrap180(mid + phi - psi_p[k])))
    rate = rho * np.sin(psi) / (rho**2 * np.sin(psi) ** 2 + a**2)
    cells = np.radians(step) / rate
    # the walk may stop up to one cell off the edge: that cell is the resolution of the check
    return float(np.sum(cells)), float(mid[-1] if len(mid) else nu0), 2 * float(cells.max(initial=0.0))


def test_closed_form_on_the_rectangle():
    """2x1 rectangle, mu = 0: the worst start is 1 degree past the breakpoint at vertex (1, 0.5),
    turning on that one vertex to the long edge (psi from 1 to 90 - 26.565 degrees)."""
    p = make_part(RECTANGLE)
    rho = a = math.hypot(1.0, 0.5)
    psi0, psif = math.radians(1.0), math.radians(90.0 - math.degrees(math.atan2(0.5, 1.0)))
    expected = rho * (math.cos(psi0) - math.cos(psif)) + a * a / rho * math.log(math.tan(psif / 2) / math.tan(psi0 / 2))
    fl = fence_length(p, 45.0, 0.0, margin_deg=1.0)
    assert fl.push_distance == pytest.approx(expected, rel=1e-12)
    assert fl.belt_travel == pytest.approx(expected / math.cos(math.radians(45.0)), rel=1e-12)
    assert isinstance(fl, FenceLength) and fl.margin_deg == 1.0 and fl.gamma_deg == 45.0


@pytest.mark.parametrize("vertices", [RECTANGLE, TRIANGLE, QUADRILATERAL, PENTAGON])
@pytest.mark.parametrize(("side", "mu"), [(1, 0.0), (1, 0.3), (-1, 0.3)])
def test_bound_covers_the_integrated_slowest_rotation(vertices, side, mu):
    p = make_part(vertices)
    pf = push_function(p, side, mu)
    for k in range(pf.n_stable):
        lo, hi = pf.bp[k], pf.bp[k + 1]
        for nu0 in (lo + 1.0, lo + 0.37 * (hi - lo), pf.eta[k] + 0.5, hi - 3.0, hi - 1.0):
            if not (lo + 0.5 < nu0 < hi - 0.5):
                continue
            bound = push_distance_from(p, side, mu, nu0)
            if math.isinf(bound):  # only the section 8 knife edge, where psi starts at exactly 0
                assert vertices is QUADRILATERAL and mu == 0.0
                continue
            sim, end, res = simulate(p, side, mu, nu0)
            assert abs(wrap180(end - pf.eta[k])) < 1e-3  # the walk ended on the pushed-to edge
            assert bound >= sim * (1 - SIM_REL) - res
            assert bound == pytest.approx(sim, rel=SIM_REL, abs=res)


def octagon():
    t = 2 * np.pi * np.arange(8) / 8
    return np.c_[np.cos(t), np.sin(t)]


@pytest.fixture
def octagon_off_centre():
    return make_part(octagon(), com=[0.45, 0.1])


def test_off_centre_octagon_passes_unstable_edges(octagon_off_centre):
    """Off-centre mass: basins span unstable edges, the bound sums over several vertex contacts."""
    p = octagon_off_centre
    pf = push_function(p, 1, 0.0)
    assert pf.n_stable < 8
    fl = fence_length(p, 30.0, 0.0, margin_deg=1.0)
    nu0 = fl.worst_contact_deg
    (k,) = set(push_function(p, 1, 0.0).index(nu0)[0].reshape(-1).tolist())
    g = p.geometry
    passed = np.sum((wrap180(g.eta - nu0) > 0) != (wrap180(g.eta - float(pf.eta_lifted(k))) > 0))
    assert passed >= 2  # unstable edges between the start and the resting edge
    sim, _, res = simulate(p, 1, 0.0, nu0)
    assert fl.push_distance >= sim * (1 - SIM_REL) - res
    assert fl.push_distance == pytest.approx(sim, rel=SIM_REL, abs=res)


@pytest.mark.parametrize("vertices", [RECTANGLE, TRIANGLE, PENTAGON])
def test_diverges_as_margin_goes_to_zero(vertices):
    p = make_part(vertices)
    margins = [1.0, 0.1, 0.01, 1e-3, 1e-5, 1e-7]
    d = [fence_length(p, 40.0, 0.3, margin_deg=m).push_distance for m in margins]
    assert all(b > a for a, b in itertools.pairwise(d))
    # each factor 10 closer adds about (a^2/rho) ln 10 >= a ln 10
    a = p.geometry.radius
    assert d[-1] - d[-2] >= 2 * a * math.log(10) * 0.99


def test_infinite_on_a_breakpoint(rect):
    pf = push_function(rect, 1, 0.3)
    for b in pf.bp[:-1]:
        assert push_distance_from(rect, 1, 0.3, b) == math.inf


@pytest.mark.parametrize("vertices", [RECTANGLE, TRIANGLE, QUADRILATERAL, PENTAGON])
@pytest.mark.parametrize(("side", "mu"), [(1, 0.0), (1, 0.3), (-1, 0.3)])
def test_zero_on_the_stable_edge(vertices, side, mu):
    p = make_part(vertices)
    pf = push_function(p, side, mu)
    for eta in pf.eta:
        assert push_distance_from(p, side, mu, eta) == 0.0
        assert push_distance_from(p, side, mu, eta + 360.0) == 0.0
        for eps in (1e-7, -1e-7):
            assert 0.0 < push_distance_from(p, side, mu, eta + eps) < 1e-6 * p.geometry.radius


@pytest.mark.parametrize("k", [0.01, 3.7, 250.0])
def test_scales_linearly_with_size(k):
    p = make_part(PENTAGON)
    q = make_part(np.asarray(PENTAGON) * k + [3.0, -1.0])
    for gamma in (35.0, -60.0):
        a, b = fence_length(p, gamma, 0.3), fence_length(q, gamma, 0.3)
        assert b.push_distance == pytest.approx(k * a.push_distance, rel=1e-9)
        assert b.belt_travel == pytest.approx(k * a.belt_travel, rel=1e-9)
        assert b.worst_start_deg == pytest.approx(a.worst_start_deg, abs=1e-6)


def test_belt_travel_and_worst_start():
    p = make_part(TRIANGLE)
    for gamma in (25.0, -50.0, 80.0):
        fl = fence_length(p, gamma, 0.3, margin_deg=2.0)
        assert fl.belt_travel == pytest.approx(fl.push_distance / math.cos(math.radians(gamma)))
        assert (fl.worst_start_deg + fl.worst_contact_deg + gamma - 270.0) % 360.0 == pytest.approx(0.0, abs=1e-9)
        pf = push_function(p, 1 if gamma > 0 else -1, 0.3)
        gap = np.abs(wrap180(np.asarray(pf.breakpoints_deg()) - fl.worst_contact_deg)).min()
        assert gap == pytest.approx(2.0, abs=1e-9)


def test_push_distance_does_not_depend_on_gamma_magnitude():
    p = make_part(TRIANGLE)
    assert fence_length(p, 25.0, 0.3).push_distance == pytest.approx(fence_length(p, 70.0, 0.3).push_distance)


@pytest.mark.parametrize("vertices", [TRIANGLE, PENTAGON])
def test_worst_start_is_the_maximum(vertices):
    p = make_part(vertices)
    margin = 1.5
    fl = fence_length(p, 40.0, 0.3, margin_deg=margin)
    pf = push_function(p, 1, 0.3)
    worst = 0.0
    for k in range(pf.n_stable):
        for nu in np.linspace(pf.bp[k] + margin, pf.bp[k + 1] - margin, 401):
            worst = max(worst, push_distance_from(p, 1, 0.3, nu, pf=pf))
    assert fl.push_distance == pytest.approx(worst, rel=1e-12)


def test_rotating_the_part_changes_nothing():
    p = make_part(PENTAGON)
    c, s = math.cos(math.radians(33.0)), math.sin(math.radians(33.0))
    q = make_part(np.asarray(PENTAGON) @ np.array([[c, s], [-s, c]]))
    a, b = fence_length(p, 50.0, 0.2), fence_length(q, 50.0, 0.2)
    assert b.push_distance == pytest.approx(a.push_distance, rel=1e-9)
    assert wrap180(b.worst_contact_deg - a.worst_contact_deg - 33.0) == pytest.approx(0.0, abs=1e-6)


def test_symmetric_part_matches_its_basins():
    p = read_part(MODELS / "hex-nut.json")
    fl = fence_length(p, 45.0, 0.0)
    pf = push_function(p, 1, 0.0)
    direct = max(push_distance_from(p, 1, 0.0, b + 1.0) for b in pf.bp[:-1])
    assert fl.push_distance == pytest.approx(direct, rel=1e-9)


def test_knife_edge_is_unbounded():
    """The quadrilateral at mu = 0 rests its force line exactly on a vertex along the way."""
    p = make_part(QUADRILATERAL)
    assert fence_length(p, 45.0, 0.0).push_distance == math.inf
    assert math.isfinite(fence_length(p, 45.0, 0.3).push_distance)


def test_peshkin_push_formula():
    assert float(peshkin_push(1.0, 0.0, 30.0, 1.0)) == math.inf
    assert float(peshkin_push(2.0, 40.0, 40.0, 3.0)) == 0.0
    # d s_n / d psi = rho sin psi + a^2 / (rho sin psi)
    rho, a, psi = 0.7, 1.3, 50.0
    h = 1e-6
    deriv = (float(peshkin_push(rho, 10.0, psi + h, a)) - float(peshkin_push(rho, 10.0, psi - h, a))) / math.radians(2 * h)
    s = math.sin(math.radians(psi))
    assert deriv == pytest.approx(rho * s + a * a / (rho * s), rel=1e-6)


@pytest.mark.parametrize(("args", "match"), [
    ((80.0, 2.5, 1.0), r"tumbles on left fences at mu=2\.5"),
    ((-80.0, 2.5, 1.0), r"tumbles on right fences"),
    ((10.0, 0.3, 1.0), r"a fence at 10 degrees jams parts at mu=0\.3"),
    ((-16.0, 0.3, 1.0), r"jams"),
    ((0.0, 0.0, 1.0), r"fence angle must satisfy 0 < \|gamma\| < 90, got 0\.0"),
    ((90.0, 0.0, 1.0), r"fence angle must satisfy"),
    ((math.nan, 0.0, 1.0), r"fence angle must satisfy"),
    ((45.0, 0.0, 0.0), r"margin_deg must be a finite number > 0, got 0\.0"),
    ((45.0, 0.0, -1.0), r"margin_deg must be"),
    ((45.0, 0.0, 70.0), r"margin_deg=70 leaves no start orientation"),
    ((45.0, -0.1, 1.0), r"friction must be"),
])
def test_fence_length_errors(args, match):
    with pytest.raises(ValueError, match=match):
        fence_length(make_part(RECTANGLE), *args)
