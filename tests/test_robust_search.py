"""Robust search (--min-margin), buildable tolerances, one grid margin, implied --robust.

Independent truths: dense simulation (verify_design) at perturbed angles, frictions and centres of
mass; the plain exact search; the LP of feeder_opt.robust on the shortest designs.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from feeder_opt.cli import main
from feeder_opt.geometry.polygon import make_part
from feeder_opt.report import render_html
from feeder_opt.robust import Uncertainty, tune_robustness
from feeder_opt.robust_search import robust_feeder
from feeder_opt.robust_tables import RobustTransitions
from feeder_opt.search import FeederModel, shortest_feeder, verify_design
from feeder_opt.search.bfs import Search

QUAD = [[0, 0], [50, 0], [40, 20], [10, 30]]  # models/quadrilateral.json (mm)
UNC = Uncertainty(friction_range=(0.25, 0.35), com_radius=0.2)


def _quad():
    return make_part(QUAD, name="quadrilateral")


def _holds(part, model, unc, fences, margin, rng, n=12):
    """Dense simulation at ``n`` random perturbations within ``margin``, the friction ends, COM on the disk."""
    lo, hi = unc.friction_range or (model.friction,) * 2
    for _ in range(n):
        g = [x + rng.uniform(-margin, margin) for x in fences]
        a = rng.uniform(0, 2 * np.pi)
        com = part.com + unc.com_radius * rng.uniform(0, 1) * np.array([np.cos(a), np.sin(a)])
        p = make_part(part.vertices, com=com)
        verify_design(p, float(rng.choice([lo, hi])), model.exit, g, period=360.0 / part.symmetry)


TRI = [[0, 0], [4, 0], [1, 2]]


@pytest.fixture(scope="module")
def fence_req():
    model = FeederModel(friction=0.0, exit="fence")
    return model, robust_feeder(make_part(TRI), model, min_margin=6.0, cap=5)


def test_min_margin_searches_longer_designs_and_says_what_it_costs(fence_req):
    model, r = fence_req
    assert r.status == "optimal" and r.margin_deg >= 6.0
    req = r.requirement
    assert req["shortest_n_fences"] == 4 and req["n_fences"] == r.design.n_fences == 6 and req["extra_fences"] == 2
    # the shortest designs cannot: the best tuned margin of their cells is below 6 (and the plain
    # search's own shortest design, tuned by the existing LP, is no better)
    assert req["lengths_tried"][0]["n_fences"] == 4 and req["lengths_tried"][0]["best_margin_deg"] < 6.0
    own = tune_robustness(shortest_feeder(make_part(TRI), model), Uncertainty(max_angle=70))
    assert own.design.n_fences == 4 and own.margin_deg <= req["lengths_tried"][0]["best_margin_deg"] + 1e-9
    _holds(make_part(TRI), model, Uncertainty(), r.design.angles, r.margin_deg * (1 - 1e-6),
           np.random.default_rng(1))


def test_tolerances_stay_within_the_buildable_range(fence_req):
    model, r = fence_req
    for a in r.design.angles:
        assert model.angle_min - 1e-9 <= abs(a) - r.margin_deg and abs(a) + r.margin_deg <= model.angle_max + 1e-9
    # unbounded (the API's Uncertainty() default) the rectangle's first fence may go below --angles'
    # 20 deg with its tolerance; bounded (robust_feeder, the CLI) it may not
    rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
    m = FeederModel(friction=0.0, exit="belt")
    free = tune_robustness(shortest_feeder(rect, m))
    assert min(abs(a) - t for a, t in zip(free.design.angles, free.tolerances_deg)) < 20
    for top in (70, 60):
        r = robust_feeder(rect, m, Uncertainty(max_angle=None if top == 70 else top))
        assert r.status == "optimal" and r.uncertainty.max_angle == top
        for a, t in zip(r.design.angles, r.tolerances_deg):
            assert 20 - 1e-9 <= abs(a) - t and abs(a) + t <= top + 1e-9
            assert 20 - 1e-9 <= abs(a) - r.margin_deg and abs(a) + r.margin_deg <= top + 1e-9


def test_an_impossible_requirement_is_infeasible_and_never_verified():
    model = FeederModel(exit="belt")
    r = robust_feeder(_quad(), model, UNC)  # the README's uncertainty: no length helps under belt
    assert r.status == "infeasible" and r.margin_deg is None and r.grid_margin_deg < 0
    assert r.requirement["n_fences"] is None and len(r.requirement["lengths_tried"]) >= 2
    html = render_html(r.design, r)
    assert "not robust under the stated uncertainty" in html and "verdict bad" in html
    assert "may be off by — at once" not in html and "Verified by dense simulation." not in html
    assert f"{r.grid_margin_deg:.3f}° (negative: the grid design may fail" in html  # the JSON's number, signed


@pytest.mark.parametrize("verts, mu, exit", [
    ([[0, 0], [2, 0], [2, 1], [0, 1]], 0.0, "belt"), ([[0, 0], [4, 0], [1, 2]], 0.0, "fence"),
    (QUAD, 0.3, "belt"), (QUAD, 0.3, "fence"), ([[0, 0], [4, 0], [1, 2]], 0.3, "fence"),
])
def test_pessimistic_tables_without_uncertainty_are_the_exact_tables(verts, mu, exit):
    part = make_part(verts)
    model = FeederModel(friction=mu, exit=exit)
    S = Search(RobustTransitions(part, model, Uncertainty(max_angle=model.angle_max), 0.0))
    S.run()
    d = shortest_feeder(part, model)
    assert bool(S.goals) == d.feasible and (not S.goals or S.depth[S.goals[0]] == d.n_fences)


@pytest.mark.parametrize("exit, t, unc", [
    ("fence", 1.0, Uncertainty(friction_range=(0.27, 0.33), max_angle=70)),
    ("fence", 3.0, Uncertainty(com_radius=0.5, max_angle=70)),
    ("belt", 0.0, Uncertainty(friction_range=(0.29, 0.31), com_radius=0.2, max_angle=70)),
])
def test_designs_found_on_pessimistic_tables_hold_in_simulation(exit, t, unc):
    part, model = _quad(), FeederModel(exit=exit)
    T = RobustTransitions(part, model, unc, t)
    S = Search(T)
    S.run()
    assert S.goals, "expected a robust grid design"
    fences = [float(T.angles[S.gi[n]]) for n in S.path(S.goals[0])]
    _holds(part, model, unc, fences, t, np.random.default_rng(7), n=30)


def _quad_file(tmp_path):
    path = tmp_path / "quad.json"
    path.write_text(json.dumps({"name": "quadrilateral", "units": "mm", "vertices": QUAD}))
    return path


def test_cli_prints_the_json_grid_margin_signed_and_implies_robust(tmp_path):
    path, out = _quad_file(tmp_path), tmp_path / "d.json"
    r = CliRunner().invoke(main, ["design", str(path), "--exit", "belt", "--friction-range", "0.25:0.35",
                                  "--com-radius", "0.2", "--json", str(out)])  # no --robust: implied
    assert r.exit_code == 0, r.output
    rob = json.loads(out.read_text())["robust"]
    assert rob["status"] == "infeasible" and rob["grid_margin_deg"] < 0 and rob["max_angle_deg"] == 70
    assert f": {rob['grid_margin_deg']:.3f} deg (negative: the grid design may fail" in r.output
    assert "NOT robust" in r.output and "within |gamma| 20..70 deg (--angles)" in r.output
    assert "every fence may be off by" not in r.output


@pytest.mark.slow
def test_cli_min_margin_says_what_it_costs(tmp_path):
    path, out = _quad_file(tmp_path), tmp_path / "d.json"
    r = CliRunner().invoke(main, ["design", str(path), "--exit", "fence", "--friction-range", "0.25:0.35",
                                  "--com-radius", "0.2", "--min-margin", "2", "--max-angle", "70", "--json", str(out)])
    assert r.exit_code == 0, r.output
    rob = json.loads(out.read_text())["robust"]
    assert rob["extra_fences"] == 2 and rob["n_fences"] == 6 and rob["min_margin_deg"] == 2.0
    assert "margin >= 2 deg: costs 2 more fences (6 instead of 4)" in r.output


def test_help_says_which_options_imply_robust():
    out = CliRunner().invoke(main, ["design", "--help"]).output
    assert "implies --robust" in out and "--min-margin" in out and "--max-angle" in out


def test_batch_friction_range_implies_robust(tmp_path):
    path = tmp_path / "rect.json"
    path.write_text(json.dumps({"name": "rect", "vertices": [[0, 0], [2, 0], [2, 1], [0, 1]]}))
    out = tmp_path / "b.jsonl"
    r = CliRunner().invoke(main, ["batch", str(path), "--friction-range", "0.25:0.35", "--out", str(out)])
    assert r.exit_code == 0, r.output
    rec = json.loads(out.read_text().splitlines()[0])
    assert rec["robust"]["friction_range"] == [0.25, 0.35] and rec["robust"]["status"] == "optimal"


@pytest.mark.slow
def test_the_readme_api_example_prints_what_the_readme_says(tmp_path, monkeypatch):
    import contextlib
    import io
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    text = (root / "README.md").read_text()
    code = re.search(r"## Python API\n\n```python\n(.*?)```", text, re.S).group(1)
    expected = re.search(r"```python\n.*?```\n\nprints[^\n]*\n\n```text\n(.*?)```", text, re.S).group(1)
    (tmp_path / "models").symlink_to(root / "models")
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    assert out.getvalue() == expected and (tmp_path / "quad.html").stat().st_size > 0
