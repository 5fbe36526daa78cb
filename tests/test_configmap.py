"""Configuration maps: the sampled Boolean product against the symbolic code-set product.

The sampled product of fences 1..n factors as ``A1 (B1 A2) ... (B_{n-1} A_n) B_n``
(``A_t``: bin centre -> kernel, ``B_t``: band -> bins it meets), so it can
differ from the rasterised symbolic product only (a) in rows whose centre lies
at a first-map kernel end, (b) in columns at a last-map band end, and (c) where
a band of one fence and a kernel of the next come within a bin of touching.

(a) is masked from the symbolic endpoints: rows at least 2 bins from every
first-map kernel end. (b) is a tie only (both forms draw a column from the same
arc with the same half-open rule), so where a last-map band end lies on a bin
edge the two bins beside it are compared as one; the "literal" mask, rows and
columns at least 2 bins from every such end, must still keep half the entries.
(c) is bracketed: code sets with kernels shrunk by 2 bins (``sure``) and grown
by 2 bins (``maybe``) must sandwich the sampled product, and where they agree
the sampled product must equal the exact symbolic one.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from feeder_opt.configmap import (
    ConfigurationMap,
    SymbolicProduct,
    code_sets,
    compose,
    configuration_map,
    rasterize,
    sampled_map,
    symbolic_product,
)
from feeder_opt.constants import tol
from feeder_opt.geometry.polygon import make_part
from feeder_opt.io import read_part
from feeder_opt.mechanics.exits import EXIT_MODELS, clean_exit, exit_orientations
from feeder_opt.mechanics.push import push_function
import itertools

MODELS = sorted((Path(__file__).resolve().parents[1] / "models").glob("*.json"))
PARTS = {p.stem: read_part(p) for p in MODELS}
N = 720
MARGIN = 2  # bins
PAIRS = [(30.0, -50.0), (-65.0, 25.0), (45.0, 70.0), (-20.0, -40.0)]
TRIPLES = [(35.0, -55.0, 20.0), (-70.0, 40.0, -30.0)]
GAMMAS = sorted({g for seq in PAIRS + TRIPLES for g in seq})
MUS = (0.0, 0.3)


@functools.lru_cache(maxsize=None)
def _sampled(name: str, gamma: float, mu: float, exit: str, n: int = N) -> np.ndarray:
    return sampled_map(PARTS[name], gamma, mu, exit, n)


@functools.lru_cache(maxsize=None)
def _symbolic(name: str, gamma: float, mu: float, exit: str) -> ConfigurationMap:
    return configuration_map(PARTS[name], gamma, mu, exit)


def _far_from(points, n: int = N, margin: int = MARGIN) -> np.ndarray:
    """Bins whose index is at least ``margin`` away (cyclically) from the bin of every point."""
    ok = np.ones(n, dtype=bool)
    if len(points):
        held = np.floor(np.mod(np.asarray(points, dtype=float), 360.0) * n / 360.0).astype(int) % n
        dist = np.abs(np.arange(n)[:, None] - held[None, :])
        ok = (np.minimum(dist, n - dist) >= margin).all(axis=1)
    return ok


def _kernel_ends(m: ConfigurationMap) -> np.ndarray:
    return m.kernels.reshape(-1)


def _band_ends(m: ConfigurationMap) -> np.ndarray:
    finite = (m.bands[:, 1] - m.bands[:, 0]) < 360.0 - 1e-9
    return m.bands[finite].reshape(-1)


def _pool_ties(m: np.ndarray, points) -> np.ndarray:
    """OR together the two bins beside every bin edge within 1e-6 degrees of a point."""
    n = m.shape[1]
    pts = np.mod(np.asarray(points, dtype=float), 360.0)
    edges = np.rint(pts * n / 360.0).astype(int)
    tied = edges[np.abs(edges * 360.0 / n - pts) < 1e-6]
    out = m.copy() if len(tied) else m
    for e in tied:
        pair = [(e - 1) % n, e % n]
        out[:, pair] = out[:, pair].any(axis=1)[:, None]
    return out


def _check_product(sampled, maps, n=N):
    """Sandwich and agreement; returns (literal resolved mask, compared mask, exact product), tie-pooled."""
    w = 360.0 / n
    ends = _band_ends(maps[-1])
    products = [symbolic_product(maps, tolerance=t) for t in (tol.angle_deg, -MARGIN * w, MARGIN * w)]
    drawn = {p.codes: p for p in products}  # usually all three agree: draw each distinct one once
    drawn = {codes: _pool_ties(rasterize(p, n), ends) for codes, p in drawn.items()}
    exact, sure, maybe = (drawn[p.codes] for p in products)
    sampled = _pool_ties(sampled, ends)
    rows = _far_from(_kernel_ends(maps[0]), n)[:, None]
    assert not (sure & ~sampled & rows).any(), "sampled product misses a robust symbolic entry"
    assert not (sampled & ~maybe & rows).any(), "sampled product has an entry no symbolic slack allows"
    resolved = rows & (sure == maybe)
    bad = resolved & (sampled != exact)
    assert not bad.any(), f"{int(bad.sum())} resolved entries differ, first at {np.argwhere(bad)[0].tolist()}"
    return resolved & _far_from(ends, n)[None, :], resolved, exact


# ----------------------------------------------------------------------------- products


@pytest.mark.parametrize("exit", EXIT_MODELS)
@pytest.mark.parametrize("mu", MUS)
@pytest.mark.parametrize("gammas", PAIRS + TRIPLES, ids=lambda g: "_".join(f"{x:+g}" for x in g))
def test_sampled_product_equals_symbolic_product(gammas, mu, exit):
    occupied = compared = 0
    for name in PARTS:
        sampled = compose(*(_sampled(name, g, mu, exit) for g in gammas))
        maps = [_symbolic(name, g, mu, exit) for g in gammas]
        literal, resolved, exact = _check_product(sampled, maps)
        assert literal.mean() >= 0.5, f"{name}: only {literal.mean():.0%} of the entries resolved"
        occupied, compared = occupied + exact.sum(), compared + exact[resolved].sum()
    assert compared >= 0.5 * occupied > 0  # the comparison is not all zeros


def test_product_comparison_detects_a_wrong_code_set():
    maps = [_symbolic("triangle", g, 0.0, "band") for g in (35.0, -55.0, 20.0)]
    sampled = compose(*(_sampled("triangle", g, 0.0, "band") for g in (35.0, -55.0, 20.0)))
    _, resolved, exact = _check_product(sampled, maps)
    assert exact[resolved].any() and not exact[resolved].all()
    good = symbolic_product(maps)
    j = next(j for j, c in enumerate(good.codes) if c)
    codes = list(good.codes)
    codes[j] = frozenset(sorted(codes[j])[1:])  # drop one kernel
    wrong = rasterize(SymbolicProduct(good.maps, tuple(codes)), N)
    assert (wrong[resolved] != sampled[resolved]).any()


@pytest.mark.parametrize("exit, gammas", [
    ("band", (60.0, -60.0)), ("belt", (20.0, -30.0)), ("fence", (20.0, -20.0)),
])
def test_products_collapse_like_a_known_feeder(exit, gammas):
    # docs/model.md section 8: the 2x1 rectangle at mu = 0 has 2-fence feeders under every exit model
    prod = symbolic_product([_symbolic("rectangle-2x1", g, 0.0, exit) for g in gammas])
    assert len(prod.reachable) == 2  # the two symmetric copies of one edge
    assert sorted(c for j in prod.reachable for c in prod.codes[j]) == [0, 1, 2, 3]
    sampled = compose(*(_sampled("rectangle-2x1", g, 0.0, exit) for g in gammas))
    assert sampled.any(axis=1).all()
    assert np.array_equal(sampled.any(axis=0), rasterize(prod, N).any(axis=0))
    one = symbolic_product([_symbolic("rectangle-2x1", gammas[0], 0.0, exit)])
    assert len(one.reachable) == 4  # one fence is not enough


@pytest.mark.parametrize("seed", range(3))
def test_compose_equals_dense_boolean_matmul(seed):
    rng = np.random.default_rng(seed)
    mats = [rng.random((97, 97)) < p for p in (0.03, 0.2, 0.05)]
    dense = mats[0]
    for m in mats[1:]:
        dense = (dense.astype(np.int64) @ m.astype(np.int64)) > 0
    assert np.array_equal(compose(*mats), dense)
    assert np.array_equal(compose(mats[0]), mats[0])


# ----------------------------------------------------------------------------- one fence


def _arc_meets_bin(a: float, b: float, x0: float, x1: float) -> bool:
    """Closed arc [a, b] (lifted) meets the half-open interval [x0, x1) on the circle."""
    return any(a + 360 * t < x1 and b + 360 * t >= x0 for t in range(-3, 4))


def _brute_force_map(part, gamma, mu, exit, n):
    pf = push_function(part, 1 if gamma > 0 else -1, mu)
    out = np.zeros((n, n), dtype=bool)
    if pf.tumbles:
        return out
    clean = clean_exit(part, pf, gamma)
    w = 360.0 / n
    for i in range(n):
        lo, hi = pf.index(270.0 - gamma - (i + 0.5) * w)
        for lifted in {int(lo), int(hi)}:
            a, b = exit_orientations(float(pf.eta_lifted(lifted)), gamma, exit)
            if exit == "band" and not clean[lifted % pf.n_stable]:
                out[i, :] = True
                continue
            for f in range(n):
                out[i, f] |= _arc_meets_bin(a, b, f * w, (f + 1) * w)
    return out


@pytest.mark.parametrize("exit", EXIT_MODELS)
@pytest.mark.parametrize("name, gamma, mu", [
    ("triangle", 35.0, 0.0), ("quadrilateral", -60.0, 0.3), ("l-bracket", 25.0, 0.3),
    ("hex-nut", -45.0, 0.0), ("pentagon", 70.0, 0.3), ("gear", 50.0, 0.0),
    ("square", 43.75, 0.0),  # some bin centres lie exactly on breakpoints
])
def test_sampled_map_equals_brute_force(name, gamma, mu, exit):
    n = 144  # 2.5 degree bins: bin edges are exact in binary
    expected = _brute_force_map(PARTS[name], gamma, mu, exit, n)
    got = sampled_map(PARTS[name], gamma, mu, exit, n)
    assert got.shape == (n, n) and got.dtype == bool
    assert expected.any() and np.array_equal(got, expected)


@pytest.mark.parametrize("exit", EXIT_MODELS)
@pytest.mark.parametrize("mu", MUS)
def test_rasterised_map_equals_sampled_map(mu, exit):
    for name in PARTS:
        for gamma in GAMMAS:
            m = _symbolic(name, gamma, mu, exit)
            literal = _far_from(_kernel_ends(m))[:, None] & _far_from(_band_ends(m))[None, :]
            assert literal.mean() >= 0.5, name
            rows = _far_from(_kernel_ends(m))
            sampled, drawn = (_pool_ties(x, _band_ends(m))
                              for x in (_sampled(name, gamma, mu, exit), rasterize(m, N)))
            assert np.array_equal(sampled[rows], drawn[rows]), (name, gamma)
            assert (sampled != drawn).sum() <= 2 * N, (name, gamma)  # and little differs anywhere


@pytest.mark.parametrize("exit", EXIT_MODELS)
@pytest.mark.parametrize("mu", MUS)
def test_every_orientation_ends_somewhere(mu, exit):
    for name, part in PARTS.items():
        for gamma in GAMMAS:
            m = _sampled(name, gamma, mu, exit)
            if push_function(part, 1 if gamma > 0 else -1, mu).tumbles:
                assert not m.any(), (name, gamma)
                continue
            assert m.any(axis=1).all(), (name, gamma)
            if exit != "band":  # one orientation, two on a breakpoint: at most two bins
                assert m.sum(axis=1).max() <= 2, (name, gamma)


def test_on_breakpoint_goes_both_ways():
    sq = PARTS["square"]  # breakpoints at 45 + 90k: the centres 22.5 + 90k meet them at gamma = 22.5
    m = sampled_map(sq, 22.5, 0.0, "fence", 8)
    assert m.sum(axis=1).tolist() == [2, 1, 2, 1, 2, 1, 2, 1]
    assert np.array_equal(rasterize(configuration_map(sq, 22.5, 0.0, "fence"), 8), m)
    nudged = sampled_map(sq, 22.5 + 1e-6, 0.0, "fence", 8)
    assert nudged.sum(axis=1).tolist() == [1] * 8 and (m | nudged).sum() == m.sum()


def _arc_map(bands, kernels) -> ConfigurationMap:
    k = len(bands)
    return ConfigurationMap(30.0, 1, 0.0, "fence", range(k), np.zeros(k), bands, kernels, np.ones(k, bool))


def test_code_sets_close_arcs_and_honour_tolerance():
    first = _arc_map([[10.0, 10.0], [100.0, 130.0], [5.0, 5.0]], [[0.0, 1.0]] * 3)
    second = _arc_map([[0.0, 0.0]] * 3, [[0.0, 10.0], [10.0, 99.0], [350.0, 368.0]])
    assert code_sets(second, first) == (frozenset({0, 2}), frozenset({0}), frozenset({2}))
    assert code_sets(second, first, tolerance=-1e-6) == (frozenset({2}), frozenset(), frozenset({2}))
    assert code_sets(second, first, tolerance=1.5) == (frozenset({0, 2}), frozenset({0, 1}), frozenset({2}))
    whole = _arc_map([[0.0, 0.0]], [[5.0, 365.0]])  # one kernel: the whole circle stays whole
    assert code_sets(whole, first, tolerance=-5.0) == (frozenset({0, 1, 2}),)
    full_band = _arc_map([[200.0, 560.0]], [[0.0, 1.0]])
    assert code_sets(second, full_band, tolerance=-2.0) == (frozenset({0}),) * 3


def test_tumbling_side_has_an_empty_map():
    rect = PARTS["rectangle-2x1"]
    m = configuration_map(rect, 75.0, 2.5)
    assert m.n_bands == 0 and m.bands.shape == (0, 2)
    assert not sampled_map(rect, 75.0, 2.5, n_bins=36).any()
    assert not rasterize(m, 36).any()
    assert symbolic_product([configuration_map(rect, -40.0, 0.0), m]).codes == ()


def test_unclean_exits_leave_in_any_orientation():
    gear = PARTS["gear"]  # exterior angles of 15 degrees: clean only from |gamma| = 75
    steep, shallow = configuration_map(gear, 80.0, 0.0), configuration_map(gear, 40.0, 0.0)
    assert steep.clean.all() and not shallow.clean.any()
    assert np.allclose(shallow.bands[:, 1] - shallow.bands[:, 0], 360.0)
    assert np.allclose(steep.bands[:, 1] - steep.bands[:, 0], 10.0)
    assert sampled_map(gear, 40.0, 0.0, n_bins=72).all()
    assert not sampled_map(gear, 80.0, 0.0, n_bins=72).all()
    assert configuration_map(gear, 40.0, 0.0, "fence").clean.all()  # only "band" depends on it
    assert rasterize(shallow, 72).all()


def test_bands_and_kernels_follow_model():
    rect = PARTS["rectangle-2x1"]
    for gamma in (30.0, -30.0):
        m = configuration_map(rect, gamma, 0.3)
        pf = push_function(rect, m.side, 0.3)
        assert np.allclose(m.bands[:, 1] - m.bands[:, 0], 90.0 - abs(gamma))
        assert np.allclose(m.kernels[:, 1] - m.kernels[:, 0], np.diff(pf.bp))
        assert math.isclose((m.kernels[:, 1] - m.kernels[:, 0]).sum(), 360.0)
        assert ((m.bands[:, 0] >= 0) & (m.bands[:, 0] < 360)).all()
        # the kernel's contact normals nu = 270 - gamma - theta are the basin's
        nu_mid = 270.0 - gamma - m.kernels.mean(axis=1)
        lo, hi = pf.index(nu_mid)
        assert np.array_equal(lo, hi) and np.array_equal(lo % pf.n_stable, np.arange(pf.n_stable))


# ----------------------------------------------------------------------------- properties


def _convex_part(angles, aspect, skew):
    pts = [[math.cos(math.radians(a)) * aspect + skew * math.sin(math.radians(a)), math.sin(math.radians(a))]
           for a in angles]
    return make_part(pts)


angles_st = st.lists(st.floats(0, 359), min_size=3, max_size=8, unique=True).map(sorted).filter(
    lambda a: min(np.diff(a + [a[0] + 360])) > 8)
fences_st = st.lists(st.tuples(st.sampled_from([1, -1]), st.floats(20, 70)), min_size=2, max_size=4).map(
    lambda fs: [s * g for s, g in fs])


def _meets(kernel, band, t=1e-9) -> bool:
    """Independent arc test on lifted intervals."""
    a0, a1, (b0, b1) = kernel[0] - t, kernel[1] + t, band
    if a1 - a0 >= 360 or b1 - b0 >= 360 - 1e-9:
        return True
    return any(max(a0, b0 + 360 * k) <= min(a1, b1 + 360 * k) for k in range(-3, 4))


@settings(max_examples=60, deadline=None)
@given(angles_st, st.floats(0.4, 2.5), st.floats(-0.3, 0.3), fences_st,
       st.sampled_from(MUS), st.sampled_from(EXIT_MODELS))
def test_code_set_product_equals_set_composition(angles, aspect, skew, gammas, mu, exit):
    part = _convex_part(angles, aspect, skew)
    maps = [configuration_map(part, g, mu, exit) for g in gammas]
    codes = symbolic_product(maps).codes
    for k in range(maps[0].n_bands):  # push the edge set {k} forward, fence by fence
        reach = {k}
        for prev, nxt in itertools.pairwise(maps):
            reach = {j for j in range(nxt.n_bands) if any(_meets(nxt.kernels[j], prev.bands[i]) for i in reach)}
        assert reach == {j for j, c in enumerate(codes) if k in c}
    assert symbolic_product(maps[:2]).codes == code_sets(maps[1], maps[0])


@settings(max_examples=25, deadline=None)
@given(angles_st, st.floats(0.4, 2.5), fences_st, st.sampled_from(MUS), st.sampled_from(EXIT_MODELS))
def test_sampled_and_symbolic_products_agree_on_random_parts(angles, aspect, gammas, mu, exit):
    part = _convex_part(angles, aspect, 0.0)
    n = 360
    sampled = compose(*(sampled_map(part, g, mu, exit, n) for g in gammas))
    literal, _, _ = _check_product(sampled, [configuration_map(part, g, mu, exit) for g in gammas], n)
    assert literal.mean() >= 0.3


# ----------------------------------------------------------------------------- types and errors


def test_types_are_immutable_and_compare_by_value():
    m = configuration_map(PARTS["triangle"], 30.0, 0.0)
    assert m == configuration_map(PARTS["triangle"], 30.0, 0.0)
    assert m != configuration_map(PARTS["triangle"], 31.0, 0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.gamma = 10.0
    for arr in (m.bands, m.kernels, m.edges, m.eta, m.clean, sampled_map(PARTS["triangle"], 30.0, 0.0, n_bins=8),
                rasterize(m, 8), compose(sampled_map(PARTS["triangle"], 30.0, 0.0, n_bins=8))):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = arr[0]
    p = symbolic_product([m, configuration_map(PARTS["triangle"], -30.0, 0.0)])
    assert p == symbolic_product([m, configuration_map(PARTS["triangle"], -30.0, 0.0)])
    assert p != symbolic_product([m])


TRI = make_part([[0, 0], [4, 0], [1, 2]])
M8 = np.zeros((8, 8), dtype=bool)


@pytest.mark.parametrize("fun, args, exception, match", [
    (sampled_map, (TRI, 0.0, 0.0), ValueError, r"0 < \|gamma\| < 90 degrees, got 0.0"),
    (sampled_map, (TRI, -90.0, 0.0), ValueError, r"got -90.0"),
    (sampled_map, (TRI, True, 0.0), ValueError, r"got True"),
    (configuration_map, (TRI, float("nan"), 0.0), ValueError, r"got nan"),
    (sampled_map, (TRI, 10.0, 0.3), ValueError, r"jams parts at friction 0.3: expected \|gamma\| > atan"),
    (configuration_map, (TRI, -15.0, 0.3), ValueError, r"jams"),
    (sampled_map, (TRI, 30.0, -1.0), ValueError, r"friction must be a finite number >= 0"),
    (sampled_map, (TRI, 30.0, 0.0, "curved"), ValueError, r"'curved' is not a valid exit model, must be one of"),
    (configuration_map, (TRI, 30.0, 0.0, "tail"), ValueError, r"'tail' is not a valid exit model"),
    (sampled_map, (TRI, 30.0, 0.0, "band", 0), ValueError, r"n_bins must be a positive integer, got 0"),
    (sampled_map, (TRI, 30.0, 0.0, "band", 7.5), ValueError, r"got 7.5"),
    (compose, (), ValueError, r"at least one sampled map, got none"),
    (compose, (M8, np.zeros((4, 4), bool)), ValueError,
     r"map 1 must be a square Boolean matrix like map 0 \(8 x 8\)"),
    (compose, (M8.astype(int),), ValueError, r"got int64 of shape \(8, 8\)"),
    (symbolic_product, ([],), ValueError, r"at least one configuration map, got none"),
    (symbolic_product, ([M8],), TypeError, r"map 0 must be a ConfigurationMap, got ndarray"),
    (rasterize, (M8,), TypeError, r"needs a SymbolicProduct or ConfigurationMap, got ndarray"),
])
def test_errors(fun, args, exception, match):
    with pytest.raises(exception, match=match):
        fun(*args)


# ----------------------------------------------------------------------------- the maps check the search


@settings(max_examples=30, deadline=None)
@given(angles_st, st.floats(0.4, 2.5), st.floats(-0.3, 0.3), st.sampled_from(MUS), st.sampled_from(EXIT_MODELS))
def test_the_symbolic_product_of_a_found_feeder_collapses_to_its_exit(angles, aspect, skew, mu, exit):
    # The search works on its own transition tables (feeder_opt.search.tables); these maps are an
    # independent check of what it returns: every initial orientation reaches a band, and every
    # reachable band is a symmetric copy of the design's exit band.
    from feeder_opt import FeederModel, shortest_feeder

    part = _convex_part(angles, aspect, skew)
    d = shortest_feeder(part, FeederModel(friction=mu, exit=exit, max_fences=6))
    if not d.feasible:
        return
    prod = symbolic_product([configuration_map(part, g, mu, exit) for g in d.angles])
    assert frozenset().union(*prod.codes) == frozenset(range(prod.maps[0].n_bands))
    period = 360.0 / part.symmetry
    lo, hi = d.exit_band
    width = (hi - lo) % 360.0 if d.final_clean_exit else 360.0  # unclean: picked off the last fence
    for j in prod.reachable:
        b_lo, b_hi = prod.bands[j]
        assert abs(((b_lo - lo + period / 2) % period) - period / 2) < 1e-6, (d.angles, prod.bands[j], d.exit_band)
        assert abs((b_hi - b_lo) - width) < 1e-6, (d.angles, prod.bands[j], d.exit_band)
