"""design --continuous (issue 12): the shortest feeder over the continuum of fence angles (``belt``)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from feeder_opt import make_part
from feeder_opt.design_notes import continuous_notes
from feeder_opt.errors import InvalidArgumentError
from feeder_opt.io.parts import read_part
from feeder_opt.mechanics.exits import next_contact_arc
from feeder_opt.mechanics.push import push_function
from feeder_opt.search import FeederModel, shortest_feeder
from feeder_opt.search.continuous import ContinuousResult, continuous_feeder, critical_magnitudes

from click.testing import CliRunner
from helpers import MODELS
from helpers.strategies import star_polygons

from feeder_opt.cli import main

from helpers.continuous import BUNDLED, _check
import itertools


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_bundled_parts_never_longer_than_the_grid(path, mu):
    _check(read_part(path), FeederModel(friction=mu, exit="belt", angle_min=20, angle_max=70),
           np.random.default_rng(1))


@given(part=star_polygons(), mu=st.sampled_from([0.0, 0.25, 0.5]), lo=st.sampled_from([5, 20, 40]))
def test_random_parts_never_longer_than_the_grid(part, mu, lo):
    _check(part, FeederModel(friction=mu, exit="belt", angle_min=lo, angle_max=min(lo + 40, 85)),
           np.random.default_rng(0), steps=(1.0, 0.5, 0.1))


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
@pytest.mark.parametrize(("mu", "lo"), [(0.0, 25), (0.3, 35), (0.0, 45)])
def test_bundled_parts_against_the_hundredth_degree_grid(path, mu, lo):
    """Step 0.01 over a 10-degree window (1001 angles, the most a grid may have)."""
    _check(read_part(path), FeederModel(friction=mu, exit="belt", angle_min=lo, angle_max=lo + 10),
           np.random.default_rng(3), steps=(1.0, 0.1, 0.01))


@settings(max_examples=40)
@given(part=star_polygons(), mu=st.sampled_from([0.0, 0.3]), sigma=st.sampled_from([1, -1]))
def test_images_are_constant_between_critical_magnitudes(part, mu, sigma):
    """Independent of the formula: sample each cell densely and compare every edge's image."""
    here, there = push_function(part, sigma, mu), push_function(part, -sigma, mu)
    if here.tumbles or there.tumbles:
        return
    crit = critical_magnitudes(part, mu, sigma)
    ends = np.concatenate([[0.5], crit, [89.5]])
    for a, b in itertools.pairwise(ends):
        if b - a < 1e-6:
            continue
        xs = np.linspace(a, b, 41)[1:-1]
        nu, _ = next_contact_arc(here.eta[None, :], float(sigma * 45.0), -sigma * xs[:, None], "belt")
        lo, hi = there.index(nu)
        assert (lo == lo[:1]).all() and (hi == lo).all(), (a, b)


#: A random heptagon (found by a seeded search of random star-shaped parts) whose only 4-fence
#: curved-tail feeder at mu = 0.3, |gamma| 20..70 needs its third fence in (48.139, 48.988) deg,
#: a class 0.85 deg wide that holds no whole degree.
NARROW = [[3.376, 6.598], [-1.642, 6.993], [-4.596, 0.395], [-7.097, -5.792], [0.767, -8.248],
          [2.942, -3.91], [4.662, 0.0]]


def test_a_class_narrower_than_one_degree_is_found(tmp_path):
    part = make_part(NARROW, name="narrow")
    model = FeederModel(friction=0.3, exit="belt", angle_min=20, angle_max=70)
    r = _check(part, model, np.random.default_rng(2), steps=(1.0, 0.5, 0.1))
    assert r.design.n_fences == 4 and r.grid_n_fences is None  # compare_grid=False in _check
    assert shortest_feeder(part, model).n_fences == 5  # the 1-degree grid misses it
    assert shortest_feeder(part, model.replace(angle_step=0.5)).n_fences == 4  # 48.5 lies inside
    narrow = min(b - a for a, b in r.intervals)
    assert narrow < 1.0
    (a, b), = [iv for iv in r.intervals if iv[1] - iv[0] == narrow]
    assert not any(a < k < b for k in range(20, 71))
    full = continuous_feeder(part, model)
    assert full.grid_n_fences == 5
    src = tmp_path / "narrow.json"
    src.write_text(json.dumps({"vertices": NARROW}))
    res = CliRunner().invoke(main, ["design", str(src), "--exit", "belt", "--friction", "0.3", "--continuous",
                                    "--json", "-", "--report", str(tmp_path / "r.html")])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert d["n_fences"] == 4 and d["grid_n_fences"] == 5 and d["continuous"] is True
    assert any("grid needs 5 fences, not 4" in n for n in d["notes"])
    assert "grid needs 5 fences, not 4" in (tmp_path / "r.html").read_text()


def test_a_single_angle_is_a_degenerate_class():
    rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
    r = continuous_feeder(rect, FeederModel(friction=0.0, exit="belt", angle_min=30, angle_max=30))
    assert r.design.n_fences == 2 and r.degenerate and r.margin_deg == 0
    assert r.intervals == ((30.0, 30.0), (30.0, 30.0))
    assert sorted(r.design.angles) == [-30.0, 30.0]
    assert any("degenerate" in n for n in continuous_notes(r.design))


def test_refuses_an_outline_tolerance():
    rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
    for exit in ("band", "belt", "fence"):
        with pytest.raises(InvalidArgumentError, match="outline tolerance"):
            continuous_feeder(rect, FeederModel(exit=exit, outline_tol=0.01))


def test_cli_continuous_json(tmp_path):
    out = tmp_path / "d.json"
    res = CliRunner().invoke(main, ["design", str(MODELS / "pentagon.json"), "--exit", "belt", "--continuous",
                                    "--json", str(out)])
    assert res.exit_code == 0, res.output
    d = json.loads(out.read_text())
    assert d["continuous"] is True and d["degenerate"] is False
    for f in d["fences"]:
        lo, hi = f["interval_deg"]
        assert lo <= f["angle_deg"] <= hi and abs(f["angle_deg"] - (lo + hi) / 2) < 1e-9
    assert "continuous: over continuous angles the fence magnitudes may lie in" in res.output


def test_cli_continuous_refuses_an_outline_tolerance():
    res = CliRunner().invoke(main, ["design", str(MODELS / "pentagon.json"), "--continuous", "--outline-tol", "0.01"])
    assert res.exit_code == 1
    assert res.output.strip().count("\n") == 0 and res.output.startswith("error: "), res.output


def test_no_feeder_over_the_continuum_either():
    tri = make_part([[0, 0], [4, 0], [1, 2]])  # docs/model.md section 8: belt 20..70 has none
    r = continuous_feeder(tri, FeederModel(friction=0.0, exit="belt", angle_min=20, angle_max=70))
    assert not isinstance(r, ContinuousResult) and not r.feasible and r.reason
    res = CliRunner().invoke(main, ["design", str(MODELS / "triangle.json"), "--exit", "belt", "--continuous",
                                    "--json", "-"])
    assert res.exit_code == 3
    d = json.loads(res.stdout)
    assert d["feasible"] is False and d["continuous"] is True
