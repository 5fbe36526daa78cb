"""Property tests over random polygons (hypothesis, deterministic profile in conftest.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from feeder_opt import InvalidPartError, make_part, push_function
from feeder_opt.constants import tol
from feeder_opt.geometry.angles import wrap180, wrap360

ANGLE_TOL = 1e-6


@st.composite
def convex_polygons(draw):
    """Points on an ellipse at random angles: convex, no symmetry in general."""
    n = draw(st.integers(3, 12))
    gaps = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    t = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    ax = draw(st.floats(0.5, 2.0))
    return np.c_[ax * np.cos(t), np.sin(t)]


@st.composite
def star_polygons(draw):
    """Star-shaped about the origin (simple by construction), usually non-convex."""
    n = draw(st.integers(3, 16))
    gaps = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    r = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n)))
    t = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    return np.c_[r * np.cos(t), r * np.sin(t)]


polygons = st.one_of(convex_polygons(), star_polygons())
frictions = st.one_of(st.just(0.0), st.floats(0.0, 1.2))


def _part(vertices):
    try:
        p = make_part(vertices)
    except InvalidPartError:
        assume(False)
    return p


def _robust(p, mu):
    """Skip knife edges: there a rounding error of 1e-12 may legitimately flip the answer."""
    for side in (1, -1):
        pf = push_function(p, side, mu)
        assume(np.abs(pf.d_plus).min() > 1e-6 and np.abs(pf.d_minus).min() > 1e-6)


def _same_angles(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert len(a) == len(b)
    if len(a):
        d = np.abs(wrap180(a[:, None] - b[None, :]))
        assert d.min(axis=1).max() < ANGLE_TOL and d.min(axis=0).max() < ANGLE_TOL


def _rotate(v, a_deg):
    c, s = np.cos(np.radians(a_deg)), np.sin(np.radians(a_deg))
    return v @ np.array([[c, s], [-s, c]])


@given(polygons, frictions, st.floats(-720.0, 720.0))
def test_rotation_shifts_everything(v, mu, a):
    p, q = _part(v), _part(_rotate(v, a))
    _robust(p, mu)
    assert p.symmetry == q.symmetry
    for side in (1, -1):
        pp, pq = push_function(p, side, mu), push_function(q, side, mu)
        _same_angles(wrap360(np.array(pp.stable_edges_deg()) + a), pq.stable_edges_deg())
        _same_angles(wrap360(np.array(pp.breakpoints_deg()) + a), pq.breakpoints_deg())


@given(polygons, frictions, st.floats(-100.0, 100.0), st.floats(-100.0, 100.0), st.floats(0.01, 100.0))
def test_translation_and_scaling_change_nothing(v, mu, dx, dy, k):
    p, q = _part(v), _part(k * v + [dx, dy])
    _robust(p, mu)
    assert p.symmetry == q.symmetry and len(p.hull) == len(q.hull)
    for side in (1, -1):
        pp, pq = push_function(p, side, mu), push_function(q, side, mu)
        _same_angles(pp.stable_edges_deg(), pq.stable_edges_deg())
        _same_angles(pp.breakpoints_deg(), pq.breakpoints_deg())


@given(polygons, frictions, st.sampled_from([1, -1]))
def test_push_is_idempotent(v, mu, side):
    pf = push_function(_part(v), side, mu)
    assume(not pf.tumbles)
    lo, hi = pf.index(pf.eta)
    np.testing.assert_array_equal(lo, np.arange(pf.n_stable))
    np.testing.assert_array_equal(hi, lo)
    nu = np.linspace(-400.0, 400.0, 997)
    e_lo, e_hi = pf(nu)
    again_lo, again_hi = pf(e_lo)
    np.testing.assert_allclose(again_lo, e_lo)
    np.testing.assert_allclose(again_hi, e_lo)
    again_lo, _ = pf(e_hi)
    np.testing.assert_allclose(again_lo, e_hi)


@given(polygons, frictions, st.sampled_from([1, -1]), st.floats(0.0, 360.0))
def test_push_is_monotone_of_degree_1(v, mu, side, start):
    pf = push_function(_part(v), side, mu)
    assume(not pf.tumbles)
    K = pf.n_stable
    nu = start + np.sort(np.concatenate([np.linspace(0.0, 360.0, 1001), pf.bp, pf.eta]))
    lo, hi = pf.index(nu)
    assert np.all(np.diff(lo) >= 0) and np.all(np.diff(hi) >= 0)
    assert np.all((hi == lo) | (hi == lo + 1))
    lo2, hi2 = pf.index(nu + 360.0)
    np.testing.assert_array_equal(lo2, lo + K)
    np.testing.assert_array_equal(hi2, hi + K)
    lo3, _ = pf.index(nu - 720.0)
    np.testing.assert_array_equal(lo3, lo - 2 * K)


@given(polygons, frictions, st.sampled_from([1, -1]))
def test_each_basin_holds_one_stable_edge(v, mu, side):
    pf = push_function(_part(v), side, mu)
    K = pf.n_stable
    assert len(pf.bp) == (K + 1 if K else 0)
    if K:
        assert np.all(pf.bp[:-1] < pf.eta) and np.all(pf.eta < pf.bp[1:])
        assert pf.bp[-1] == pytest.approx(pf.bp[0] + 360.0)
        assert 0.0 <= pf.bp[0] < 360.0


@given(polygons, frictions, st.sampled_from([1, -1]))
def test_outputs_are_stable_edges(v, mu, side):
    pf = push_function(_part(v), side, mu)
    assert np.all(pf.d_plus[pf.edges] > tol.angle_deg)
    assert np.all(pf.d_minus[pf.edges] > tol.angle_deg)
    others = np.setdiff1d(np.arange(len(pf.d_plus)), pf.edges)
    assert np.all((pf.d_plus[others] <= tol.angle_deg) | (pf.d_minus[others] <= tol.angle_deg))


@given(polygons)
def test_frictionless_left_and_right_agree(v):
    p = _part(v)
    left, right = push_function(p, 1, 0.0), push_function(p, -1, 0.0)
    assert left.stable_edges_deg() == right.stable_edges_deg()
    assert left.breakpoints_deg() == right.breakpoints_deg()
    np.testing.assert_array_equal(np.sort(left.edges), np.sort(right.edges))


@given(polygons, st.floats(0.05, 1.2))
def test_friction_mirrors_left_and_right(v, mu):
    """Mirroring the part across the x axis swaps left and right fences and negates every angle."""
    p, q = _part(v), _part(v * [1, -1])
    _robust(p, mu)
    for side in (1, -1):
        _same_angles(wrap360(-np.array(push_function(p, side, mu).stable_edges_deg())),
                     push_function(q, -side, mu).stable_edges_deg())
