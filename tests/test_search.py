"""The shortest-feeder search against independent truths (fast; CI).

* docs/model.md section 8's table, every cell, through :func:`shortest_feeder`;
* the exhaustive brute force of ``tests/helpers/bruteforce.py`` (explicit edge sets, no
  pruning, no code shared with ``feeder_opt.search``) on every bundled part,
  on a coarse grid here and on the full grid in ``test_search_slow.py``;
* hypothesis: random convex and star-shaped polygons, brute force == search;
* every found design re-verified both ways (dense simulation and brute force);
* :func:`shortest_feeders`, the search graph, the time limit and model checks.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from feeder_opt.errors import InvalidPartError, SearchLimitError, VerificationError
from feeder_opt.geometry.polygon import make_part
from feeder_opt.io import read_part
from feeder_opt.mechanics.push import push_function
from feeder_opt.search import (
    FeederModel,
    design_from_fences,
    edge_sets,
    shortest_feeder,
    shortest_feeders,
    verify_design,
)
from feeder_opt.search.verify import classes_of

from helpers.bruteforce import BruteForce, brute_force_shortest, grid_magnitudes
from helpers.strategies import star_polygons
import itertools

MODELS = sorted((Path(__file__).resolve().parent.parent / "models").glob("*.json"))
EXITS = ("band", "belt", "fence")
FRICTIONS = (0.0, 0.3, 0.6)
RANGES = ((20, 70), (5, 85))

RECT = [[0, 0], [2, 0], [2, 1], [0, 1]]
TRI = [[0, 0], [4, 0], [1, 2]]
QUAD = [[0, 0], [5, 0], [4, 2], [1, 3]]

# docs/model.md section 8: part, mu, then fence/band/belt at 1-89 and fence/band/belt at 20-70
TABLE = [
    ("rectangle", RECT, 0.0, (2, 2, 2, 2, 2, 2)),
    ("rectangle", RECT, 0.6, (1, 1, 1, 1, 1, 1)),
    ("rectangle", RECT, 2.5, (None,) * 6),
    ("triangle", TRI, 0.0, (3, None, 4, 4, None, None)),
    ("triangle", TRI, 0.3, (4, None, None, 4, None, None)),
    ("quadrilateral", QUAD, 0.0, (3, 4, 3, 3, None, None)),
    ("quadrilateral", QUAD, 0.3, (4, 4, 4, 4, None, 4)),
]
COLUMNS = [(lo, hi, exit) for lo, hi in ((1, 89), (20, 70)) for exit in ("fence", "band", "belt")]
TABLE_CASES = [
    pytest.param(verts, mu, lo, hi, exit, want, id=f"{name}-mu{mu:g}-{exit}-{lo}-{hi}")
    for name, verts, mu, wants in TABLE
    for (lo, hi, exit), want in zip(COLUMNS, wants)
]


def _part(verts, name="part"):
    return make_part(verts, name=name)


_PARTS: dict = {}


def _bundled(path: Path):
    if path not in _PARTS:
        _PARTS[path] = read_part(path)
    return _PARTS[path]


# ----------------------------------------------------------------------------- docs/model.md section 8


@pytest.mark.parametrize(("verts", "mu", "lo", "hi", "exit", "want"), TABLE_CASES)
def test_model_section8_table(verts, mu, lo, hi, exit, want):
    part = _part(verts)
    d = shortest_feeder(part, FeederModel(friction=mu, angle_min=lo, angle_max=hi, angle_step=1,
                                          exit=exit, max_fences=12))
    assert d.n_fences == want
    assert d.feasible == (want is not None)
    if want is None:
        assert d.reason and d.fences == ()
    else:
        assert all(lo <= abs(g) <= hi for g in d.angles)
        assert all((a > 0) != (b > 0) for a, b in zip(d.angles, d.angles[1:]))


@pytest.mark.parametrize(("verts", "mu", "lo", "hi", "exit", "want"), TABLE_CASES)
def test_model_section8_table_brute_force(verts, mu, lo, hi, exit, want):
    r = brute_force_shortest(_part(verts), mu=mu, exit=exit, angle_min=lo, angle_max=hi,
                             angle_step=1, max_fences=12)
    assert r.length == want


def test_quadrilateral_knife_edge_moves_with_the_centre_of_mass():
    """docs/model.md section 8: moving the quadrilateral's centre of mass by 1e-6 changes an answer."""
    model = FeederModel(friction=0.0, angle_min=1, angle_max=89, exit="band")
    base = make_part(QUAD)
    answers = set()
    for dx, dy in ((0, 0), (1e-6, 0), (-1e-6, 0), (0, 1e-6), (0, -1e-6)):
        p = make_part(QUAD, com=base.com + [dx, dy])
        n = shortest_feeder(p, model).n_fences
        assert n == brute_force_shortest(p, mu=0.0, exit="band", angle_min=1, angle_max=89).length
        answers.add(n)
    assert len(answers) > 1


# ----------------------------------------------------------------------------- brute force, bundled parts

FAST_STEP, FAST_DEPTH, FAST_STATES = 5, 6, 150_000


@pytest.mark.parametrize("rng", RANGES, ids=lambda r: f"{r[0]}-{r[1]}")
@pytest.mark.parametrize("mu", FRICTIONS, ids=lambda m: f"mu{m:g}")
@pytest.mark.parametrize("exit", EXITS)
@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.stem)
def test_brute_force_agrees_on_bundled_parts(path, exit, mu, rng):
    part = _bundled(path)
    lo, hi = rng
    bf = BruteForce(part, mu, exit)
    # the brute force stops at a state budget (keyed-shaft at mu = 0 has 27 stable edges and
    # no short feeder); it then knows "none" up to depth_searched, and the search must agree there
    r = bf.shortest(lo, hi, FAST_STEP, FAST_DEPTH, max_states=FAST_STATES, truncate=True)
    model = FeederModel(friction=mu, angle_min=lo, angle_max=hi, angle_step=FAST_STEP, exit=exit,
                        max_fences=r.depth_searched)
    d = shortest_feeder(part, model)
    assert d.n_fences == r.length, (
        f"{path.name} {exit} mu={mu} {lo}-{hi}: search {d.angles if d.feasible else None}, "
        f"brute force {list(r.fences)}")
    if r.length is not None:
        assert bf.is_feeder(d.angles), f"search design {d.angles} fails the brute-force sets"
        verify_design(part, mu, exit, list(r.fences))  # the brute-force witness passes dense verification


def test_grid_matches_the_model():
    """The brute force's grid is the model's: jamming angles dropped, not shifted."""
    for mu in (0.0, 0.3, 0.6, 1.2):
        for lo, hi, step in ((20, 70, 1), (5, 85, 5), (1, 89, 7), (33, 33, 1)):
            m = FeederModel(friction=mu, angle_min=lo, angle_max=hi, angle_step=step)
            assert grid_magnitudes(lo, hi, step, mu) == m.magnitudes()
    assert grid_magnitudes(20, 40, 5, 0.6) == [35.0, 40.0]  # atan(0.6) = 30.96 degrees


# ----------------------------------------------------------------------------- hypothesis


HYP_STEP, HYP_DEPTH = 5, 5


@settings(max_examples=200, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(part=star_polygons(), exit=st.sampled_from(EXITS), mu=st.sampled_from(FRICTIONS),
       rng=st.sampled_from([(20, 70), (5, 85), (1, 89), (30, 60), (45, 85)]),
       step=st.sampled_from([HYP_STEP, 4, 7.5]))
def test_brute_force_agrees_on_random_polygons(part, exit, mu, rng, step):
    lo, hi = rng
    r = brute_force_shortest(part, mu=mu, exit=exit, angle_min=lo, angle_max=hi, angle_step=step,
                             max_fences=HYP_DEPTH, max_states=300_000, truncate=True)
    model = FeederModel(friction=mu, angle_min=lo, angle_max=hi, angle_step=step, exit=exit,
                        max_fences=r.depth_searched)
    d = shortest_feeder(part, model)
    assert d.n_fences == r.length, (
        f"vertices {part.vertices.tolist()} {exit} mu={mu} {lo}-{hi} step {step}: search "
        f"{d.angles if d.feasible else None}, brute force {list(r.fences)}")


@st.composite
def symmetric_polygons(draw):
    """Star-shaped polygons with s-fold rotational symmetry (s = 2..6): one period, repeated."""
    s = draw(st.integers(2, 6))
    k = draw(st.integers(1, 3))
    period = 360.0 / s
    base = sorted(draw(st.lists(st.floats(0, period, exclude_max=True), min_size=k, max_size=k, unique=True)))
    assume(all(b - a > 1.0 for a, b in itertools.pairwise(base)) and base[0] + period - base[-1] > 1.0)
    radii = draw(st.lists(st.floats(0.3, 1.0), min_size=k, max_size=k))
    pts = [(r * math.cos(math.radians(a + i * period)), r * math.sin(math.radians(a + i * period)))
           for i in range(s) for a, r in zip(base, radii)]
    try:
        part = make_part(pts, name="symmetric")
    except InvalidPartError:
        assume(False)
    assume(part.symmetry >= 2)
    return part


@settings(max_examples=100, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(part=symmetric_polygons(), exit=st.sampled_from(EXITS), mu=st.sampled_from(FRICTIONS),
       rng=st.sampled_from([(20, 70), (5, 85), (1, 89)]), step=st.sampled_from([1, 2, 5]))
def test_brute_force_agrees_on_symmetric_polygons(part, exit, mu, rng, step):
    """Symmetry classes (lifted indices modulo K/s) against explicit edge sets."""
    lo, hi = rng
    r = brute_force_shortest(part, mu=mu, exit=exit, angle_min=lo, angle_max=hi, angle_step=step,
                             max_fences=8, max_states=200_000, truncate=True)
    model = FeederModel(friction=mu, angle_min=lo, angle_max=hi, angle_step=step, exit=exit,
                        max_fences=r.depth_searched)
    d = shortest_feeder(part, model)
    assert d.n_fences == r.length, (
        f"vertices {part.vertices.tolist()} (s={part.symmetry}) {exit} mu={mu} {lo}-{hi} step {step}: "
        f"search {d.angles if d.feasible else None}, brute force {list(r.fences)}")


# ----------------------------------------------------------------------------- designs re-verified

# (name, vertices or bundled file, model) with feeders of 2 or more fences
DESIGN_CASES = [
    ("rect-band", RECT, FeederModel(friction=0.0, exit="band")),
    ("tri-fence", TRI, FeederModel(friction=0.0, angle_min=1, angle_max=89, exit="fence", angle_step=5)),
    ("tri-belt", TRI, FeederModel(friction=0.0, angle_min=1, angle_max=89, exit="belt", angle_step=2)),
    ("quad-band", QUAD, FeederModel(friction=0.0, angle_min=1, angle_max=89, exit="band", angle_step=2)),
    ("quad-belt", QUAD, FeederModel(friction=0.3, angle_min=1, angle_max=89, exit="belt", angle_step=2)),
    ("pentagon-fence", "pentagon", FeederModel(friction=0.3, exit="fence", angle_step=5)),
    ("bracket-belt", "bracket-with-hole", FeederModel(friction=0.0, exit="belt", angle_step=2)),
    ("offset-com-belt", "offset-com", FeederModel(friction=0.3, angle_min=1, angle_max=89, exit="belt",
                                                  angle_step=2)),
    ("gear-band", "gear", FeederModel(friction=0.0, angle_min=5, angle_max=85, exit="band")),
]


def _case_part(spec):
    if isinstance(spec, str):
        return _bundled(next(p for p in MODELS if p.stem == spec))
    return _part(spec)


@pytest.fixture(scope="module")
def found():
    out = {}
    for name, spec, model in DESIGN_CASES:
        part = _case_part(spec)
        out[name] = (part, model, shortest_feeder(part, model))
    return out


@pytest.mark.parametrize("name", [c[0] for c in DESIGN_CASES])
def test_found_design_reverified(found, name):
    part, model, d = found[name]
    mu, exit = model.friction, model.exit
    assert d.feasible and d.n_fences >= 2
    again = design_from_fences(part, model, d.angles)
    assert again.angles == d.angles and again.final_edge == d.final_edge
    assert again.final_orientation == pytest.approx(d.final_orientation)
    # the final edge set is one edge up to symmetry, and agrees with the brute force's sets
    sets = edge_sets(part, mu, exit, d.angles)
    bf = BruteForce(part, mu, exit)
    for g, s, b in zip(d.angles, sets, bf.sets(d.angles)):
        pf = push_function(part, 1 if g > 0 else -1, mu)
        assert {int(pf.edges[i]) for i in s} == set(b)
    pf_last = push_function(part, 1 if d.angles[-1] > 0 else -1, mu)
    assert len(classes_of(pf_last, sets[-1])) == 1
    assert bf.is_feeder(d.angles)
    assert verify_design(part, mu, exit, d.angles) == classes_of(pf_last, sets[-1])


@pytest.mark.parametrize("name", [c[0] for c in DESIGN_CASES])
def test_broken_design_is_rejected(found, name):
    part, model, d = found[name]
    mu, exit = model.friction, model.exit
    # one fence fewer cannot work: the design is shortest
    with pytest.raises(VerificationError, match="possible edges up to symmetry, not one"):
        verify_design(part, mu, exit, d.angles[:-1])
    with pytest.raises(VerificationError):
        design_from_fences(part, model, d.angles[:-1])
    # replace the last angle: dense verification agrees with the brute force, both ways
    bf = BruteForce(part, mu, exit)
    sigma = 1 if d.angles[-1] > 0 else -1
    tried = {True: 0, False: 0}
    for g in grid_magnitudes(model.angle_min, model.angle_max, model.angle_step * 3, mu):
        fences = d.angles[:-1] + [sigma * g]
        ok = bf.is_feeder(fences)
        if tried[ok] >= 2:
            continue
        tried[ok] += 1
        if ok:
            verify_design(part, mu, exit, fences)
        else:
            with pytest.raises(VerificationError):
                verify_design(part, mu, exit, fences)
    # and a first fence on the wrong side breaks alternation
    with pytest.raises(ValueError, match="alternate"):
        verify_design(part, mu, exit, [-d.angles[0]] + d.angles[1:])


# ----------------------------------------------------------------------------- shortest_feeders


def _class_key(d):
    return d.fences[0].side, d.edge_sets


@pytest.mark.parametrize("name", ["rect-band", "tri-fence", "quad-belt", "bracket-belt", "offset-com-belt"])
def test_shortest_feeders_all_minimal_verified_distinct(found, name):
    part, model, d = found[name]
    designs, capped = shortest_feeders(part, model, cap=50)
    assert not capped and designs and all(x.feasible for x in designs)
    assert {x.n_fences for x in designs} == {d.n_fences}
    # distinct: different class sequences (edge sets per fence), hence different angles too
    assert len({_class_key(x) for x in designs}) == len(designs)
    assert len({tuple(x.angles) for x in designs}) == len(designs)
    assert _class_key(d) in {_class_key(x) for x in designs}
    bf = BruteForce(part, model.friction, model.exit)
    for x in designs:
        verify_design(part, model.friction, model.exit, x.angles)
        assert bf.is_feeder(x.angles)
        assert all(model.angle_min <= abs(g) <= model.angle_max for g in x.angles)
        assert all((a > 0) != (b > 0) for a, b in zip(x.angles, x.angles[1:]))


def test_shortest_feeders_cap():
    part = _bundled(next(p for p in MODELS if p.stem == "bracket-with-hole"))
    model = FeederModel(friction=0.0, exit="belt", angle_step=2)
    everything, capped = shortest_feeders(part, model, cap=10_000)
    assert not capped and len(everything) >= 3
    some, capped = shortest_feeders(part, model, cap=2)
    assert capped and len(some) == 2
    assert {_class_key(x) for x in some} <= {_class_key(x) for x in everything}
    exact, capped = shortest_feeders(part, model, cap=len(everything))
    assert not capped and len(exact) == len(everything)
    one, capped = shortest_feeders(part, model, cap=1)
    assert capped and len(one) == 1 and one[0].n_fences == everything[0].n_fences


def test_shortest_feeders_includes_the_shortest_feeder_length():
    part, model = _part(QUAD), FeederModel(friction=0.3, exit="band", angle_min=1, angle_max=89)
    d = shortest_feeder(part, model)
    designs, _ = shortest_feeders(part, model)
    assert {x.n_fences for x in designs} == {d.n_fences} == {4}


def test_shortest_feeders_infeasible():
    designs, capped = shortest_feeders(_part(TRI), FeederModel(friction=0.3, exit="band"))
    assert not capped and len(designs) == 1 and not designs[0].feasible and designs[0].reason


# ----------------------------------------------------------------------------- the search graph


@pytest.mark.parametrize("name", ["rect-band", "tri-fence", "quad-band", "gear-band"])
def test_chosen_path_is_a_path_in_the_search_graph(found, name):
    if not (Path(__file__).resolve().parent.parent / "feeder_opt" / "search" / "graph.py").exists():
        pytest.skip("feeder_opt/search/graph.py (search_graph) does not exist yet")
    import networkx as nx

    part, model, d = found[name]
    G = d.search_graph()
    assert isinstance(G, nx.DiGraph)
    starts = [n for n, a in G.nodes(data=True) if a["depth"] == 1 and a["angle"] == d.angles[0]]
    assert starts, "no depth-1 state for the first fence"

    def walk(node, rest):
        if not rest:
            return [node] if G.nodes[node]["goal"] else None
        for nxt in G.successors(node):
            if G.nodes[nxt]["angle"] == rest[0] and G.edges[node, nxt]["angle"] == rest[0]:
                tail = walk(nxt, rest[1:])
                if tail:
                    return [node] + tail
        return None

    paths = [p for p in (walk(s, d.angles[1:]) for s in starts) if p]
    assert paths, f"design {d.angles} is not a path of the search graph"
    marked = [n for n, a in G.nodes(data=True) if a["on_path"]]
    assert sorted(marked, key=lambda n: G.nodes[n]["depth"]) in paths
    assert nx.is_path(G, paths[0])


# ----------------------------------------------------------------------------- limits and checks


def test_time_limit_raises_search_limit_error():
    part = _bundled(next(p for p in MODELS if p.stem == "keyed-shaft"))
    model = FeederModel(friction=0.0, angle_min=5, angle_max=85, exit="fence", time_limit=1e-9)
    with pytest.raises(SearchLimitError, match=r"keyed-shaft\.json: search stopped at the time limit "
                                               r"\(1e-09 s\) while exploring 2-fence feeders"):
        shortest_feeder(part, model)
    with pytest.raises(SearchLimitError, match="time limit"):
        shortest_feeders(part, model)


def test_generous_time_limit_does_not_interfere():
    model = FeederModel(friction=0.3, exit="fence", angle_step=5, time_limit=60.0)
    assert shortest_feeder(_part(TRI), model).n_fences == 4


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"angle_min": 0}, r"angle range must satisfy 0 < min <= max < 90, got 0:70"),
    ({"angle_min": -5}, r"angle range must satisfy 0 < min <= max < 90, got -5:70"),
    ({"angle_min": 50, "angle_max": 40}, r"angle range must satisfy 0 < min <= max < 90, got 50:40"),
    ({"angle_max": 90}, r"angle range must satisfy 0 < min <= max < 90, got 20(\.0)?:90"),
    ({"exit": "curved"}, r"'curved' is not a valid exit model, must be one of band, belt, fence"),
    ({"exit": "Band"}, r"'Band' is not a valid exit model"),
    ({"friction": -0.1}, r"friction must be a finite number >= 0, got -0\.1"),
    ({"friction": float("nan")}, r"friction must be a finite number >= 0, got nan"),
    ({"friction": float("inf")}, r"friction must be a finite number >= 0, got inf"),
    ({"angle_step": 0}, r"angle step must be > 0, got 0"),
    ({"angle_step": -1}, r"angle step must be > 0, got -1"),
    ({"max_fences": 0}, r"max_fences must be an integer >= 1, got 0"),
    ({"max_fences": 2.5}, r"max_fences must be an integer >= 1, got 2\.5"),
    ({"time_limit": 0}, r"time limit must be > 0 seconds, got 0"),
    ({"time_limit": -1.0}, r"time limit must be > 0 seconds, got -1"),
])
def test_model_validation(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):  # 2.5 fences is a TypeError
        FeederModel(**kwargs)


def test_tumbling_reason():
    d = shortest_feeder(_part(RECT), FeederModel(friction=2.5))
    assert not d.feasible and "tumbles on left and right" in d.reason


@pytest.mark.parametrize("exit", ["band", "belt", "fence"])
def test_every_angle_jams_reason(exit):
    """atan(1) = 45 degrees: every grid angle in 20..45 jams, so there is no fence at all."""
    rect = _part(RECT)
    d = shortest_feeder(rect, FeederModel(friction=1.0, angle_min=20, angle_max=45, exit=exit))
    assert not d.feasible and re.search(r"every fence angle in 20\.\.45 jams", d.reason)
    assert brute_force_shortest(rect, mu=1.0, exit=exit, angle_min=20, angle_max=45).length is None
