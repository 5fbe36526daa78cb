"""Parts as made (issue 15): outline tolerance, its set-valued push functions, and knife-edge notes.

The independent truth is the exact docs/model.md mechanics of each randomly
perturbed part (tests/helpers/as_made.py): a design for ``--outline-tol D`` must orient
every part whose vertices lie within ``D`` of the drawing, under dense
verification.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

from feeder_opt import make_part
from feeder_opt.cli import main as cli
from feeder_opt.design_notes import design_notes, knife_edge_notes
from feeder_opt.errors import InvalidPartError, VerificationError
from feeder_opt.geometry.angles import wrap180
from feeder_opt.io.parts import read_part
from feeder_opt.mechanics.push import nominal_push_function, push_function
from feeder_opt.mechanics.tolerance import centroid_shift_bound, outline_bounds
from feeder_opt.search import FeederModel, shortest_feeder

from helpers.as_made import check_as_made, check_robust_as_made, explicit_shortest, perturbed
from helpers import MODELS, QUADRILATERAL, RECTANGLE
from helpers.strategies import star_polygons

QUAD = str(MODELS / "quadrilateral.json")
KNIFE = dict(friction=0.0, angle_min=5.0, angle_max=85.0)


def _hull_match(nominal, made) -> np.ndarray:
    """For each hull vertex of ``made``, the nominal hull vertex it came from (nearest)."""
    d = np.hypot(*(made.hull[:, None, :] - nominal.hull[None, :, :]).transpose(2, 0, 1))
    return d.argmin(axis=1)


# ------------------------------------------------------------------ the spreads


def test_spreads_bound_every_perturbed_angle_and_are_attained():
    p = make_part(QUADRILATERAL, outline_tol=0.02)
    b = outline_bounds(p)
    rng = np.random.default_rng(3)
    worst_eta = np.zeros(len(p.hull))
    for _ in range(300):
        q = perturbed(p, 0.02, rng)
        idx = _hull_match(p, q)
        assert len(idx) == len(p.hull) and len(set(idx.tolist())) == len(idx)
        order = np.argsort(idx)
        geo = q.geometry
        d_eta = np.abs(wrap180(np.asarray(geo.eta)[order] - p.geometry.eta))
        d_psi = np.abs(wrap180(np.asarray(geo.psi)[order] - p.geometry.psi))
        assert (d_eta <= b.eta_spread + 1e-9).all()
        assert (d_psi <= b.psi_spread + 1e-9).all()
        worst_eta = np.maximum(worst_eta, d_eta)
    assert (worst_eta > 0.5 * b.eta_spread).all()  # the spreads are not wildly loose


def test_extreme_edge_perturbation_reaches_the_normal_spread():
    """Both ends of edge 0 moved by D, perpendicular to the edge and in opposite senses
    turn it by atan(2D/l); the spread asin(2D/l) bounds that and is as close as the geometry allows."""
    p = make_part(QUADRILATERAL, outline_tol=0.05)
    b = outline_bounds(p)
    a, c = p.hull[0], p.hull[1]
    u = (c - a) / np.hypot(*(c - a))
    n = np.array([u[1], -u[0]])
    v, w = c - a, (c - 0.05 * n) - (a + 0.05 * n)
    turned = np.degrees(np.arctan2(v[0] * w[1] - v[1] * w[0], np.dot(v, w)))
    length = np.hypot(*(c - a))
    assert abs(turned) == pytest.approx(np.degrees(np.arctan(0.1 / length)), rel=1e-9)
    assert b.eta_spread[0] >= abs(turned)
    assert b.eta_spread[0] == pytest.approx(np.degrees(np.arcsin(0.1 / length)))


@given(star_polygons(), st.floats(1e-4, 1e-2), st.integers(0, 2**32 - 1))
@settings(max_examples=40)
def test_centroid_bound_holds_on_random_outlines(part, rel, seed):
    D = rel * float(np.ptp(part.hull, axis=0).max())
    bound = centroid_shift_bound(part, D)
    rng = np.random.default_rng(seed)
    for _ in range(10):
        try:
            q = perturbed(part, D, rng)
        except InvalidPartError:
            continue  # a star whose perturbed outline crosses itself is no part
        assert np.hypot(*(q.com - part.com)) <= bound + 1e-12


# ------------------------------------------------------------------ the set-valued push function


def _check_covers(p, D: float, mu: float, rng, n: int, n_nu: int) -> None:
    """Every perturbed part's resting edge, at every contact normal, is in the tolerant run there."""
    nu = np.linspace(0, 360, n_nu)
    tpfs = {side: push_function(p, side, mu) for side in (1, -1)}
    runs = {side: tpf.index(nu) for side, tpf in tpfs.items() if not tpf.tumbles}
    for _ in range(n):
        try:
            q = perturbed(p, D, rng)
        except InvalidPartError:
            continue  # a star whose perturbed outline crosses itself is no part
        edge_of_q = _hull_match(p, q)  # edge j of q starts at vertex j of q
        for side, (lo, hi) in runs.items():
            qpf = nominal_push_function(q, side, mu)
            assert not qpf.tumbles  # a side with a certainly stable edge never tumbles
            qlo, qhi = qpf.index(nu)
            for k in range(len(nu)):
                allowed = {int(x) for x in tpfs[side].edge_of(np.arange(int(lo[k]), int(hi[k]) + 1))}
                for L in range(int(qlo[k]), int(qhi[k]) + 1):
                    e = int(edge_of_q[int(qpf.edge_of(L))])
                    assert e in allowed, (side, nu[k], e, allowed)


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_tolerant_push_function_covers_every_perturbed_outcome(mu):
    _check_covers(make_part(QUADRILATERAL, outline_tol=0.05), 0.05, mu, np.random.default_rng(7), 100, 1441)


@given(star_polygons(), st.sampled_from([0.0, 0.3]), st.floats(2e-4, 5e-3), st.integers(0, 2**32 - 1))
@settings(max_examples=30)
def test_tolerant_push_function_covers_random_parts(part, mu, rel, seed):
    D = rel * float(np.ptp(part.hull, axis=0).max())
    p = make_part(part.vertices, name="random", outline_tol=D)
    try:
        push_function(p, 1, mu)
    except InvalidPartError:
        assume(False)
    _check_covers(p, D, mu, np.random.default_rng(seed), 8, 361)


def test_quadrilateral_knife_edge_is_uncertain_and_the_rest_certain():
    p = make_part(QUADRILATERAL, outline_tol=0.05)
    for side in (1, -1):
        pf = push_function(p, side, 0.0)
        assert pf.uncertain == (0,)  # hull edge 0: (5, 0)-(4, 2), the knife edge of docs/model.md section 8
        assert pf.n_stable == 4
        assert nominal_push_function(p, side, 0.0).n_stable == 3
    assert push_function(make_part(QUADRILATERAL), 1, 0.0).n_stable == 3  # no tolerance: as drawn


# ------------------------------------------------------------------ designs that hold for the part as made


def test_quadrilateral_band_at_0_05_is_no_feeder_with_the_reason():
    d = shortest_feeder(read_part(QUAD), FeederModel(exit="band", outline_tol=0.05, **KNIFE))
    assert not d.feasible
    assert "every outline within 0.05 mm" in d.reason
    assert "hull edge 0 (50, 0)-(40, 20)" in d.reason


@pytest.mark.parametrize("exit, D", [("fence", 0.05), ("belt", 0.02)])
def test_quadrilateral_designs_hold_for_hundreds_of_outlines(exit, D):
    d = shortest_feeder(read_part(QUAD), FeederModel(exit=exit, outline_tol=D, **KNIFE))
    assert d.feasible and d.final_edge != 0  # it does not end on the knife edge
    assert check_as_made(d, 300, np.random.default_rng(11)) == 300
    assert any("designed for the part as made" in n for n in design_notes(d))
    assert knife_edge_notes(d) == []


def test_the_drawn_quadrilaterals_design_fails_for_the_part_as_made():
    """The check can fail: the 4-fence band design of the drawing loses parts made 0.01 mm off."""
    d = shortest_feeder(read_part(QUAD), FeederModel(exit="band", **KNIFE))
    assert d.angles == [-85.0, 85.0, -44.0, 5.0]
    as_made = type(d)(**{**d.__dict__, "model": d.model.replace(outline_tol=0.01)})
    with pytest.raises(VerificationError):
        check_as_made(as_made, 300, np.random.default_rng(0))


def test_symmetric_part_as_made():
    p = make_part(RECTANGLE, name="rect")
    d = shortest_feeder(p, FeederModel(friction=0.3, exit="belt", outline_tol=0.01))
    assert d.feasible and d.n_fences == 2
    check_as_made(d, 200, np.random.default_rng(5))


@given(star_polygons(), st.sampled_from(["band", "belt", "fence"]), st.sampled_from([0.0, 0.3]),
       st.floats(2e-4, 5e-3), st.integers(0, 2**32 - 1))
@settings(max_examples=40)
def test_random_parts_as_made_are_oriented(part, exit, mu, rel, seed):
    D = rel * float(np.ptp(part.hull, axis=0).max())
    model = FeederModel(friction=mu, exit=exit, outline_tol=D, max_fences=8)
    try:
        d = shortest_feeder(part, model)
    except InvalidPartError:
        assume(False)  # the tolerance could change the hull: rejected, tested below
    event(f"feasible: {d.feasible}")
    if d.feasible:
        check_as_made(d, 25, np.random.default_rng(seed))
        nominal = shortest_feeder(part, model.replace(outline_tol=0.0))
        assert nominal.feasible and nominal.n_fences <= d.n_fences  # as drawn is never harder


@pytest.mark.parametrize("exit, D", [("fence", 0.05), ("belt", 0.02), ("band", 0.05)])
def test_arc_search_is_shortest_for_the_quadrilateral_as_made(exit, D):
    model = FeederModel(exit=exit, outline_tol=D, angle_step=5.0, max_fences=6, **KNIFE)
    assert shortest_feeder(read_part(QUAD), model).n_fences == explicit_shortest(read_part(QUAD), model)


@given(star_polygons(), st.sampled_from(["band", "belt", "fence"]), st.sampled_from([0.0, 0.3]),
       st.floats(2e-4, 5e-3))
@settings(max_examples=50)
def test_arc_search_is_shortest_for_random_parts_as_made(part, exit, mu, rel):
    D = rel * float(np.ptp(part.hull, axis=0).max())
    model = FeederModel(friction=mu, exit=exit, outline_tol=D, angle_step=5.0, max_fences=6)
    try:
        d = shortest_feeder(part, model)
    except InvalidPartError:
        assume(False)
    event(f"fences: {d.n_fences}")
    assert d.n_fences == explicit_shortest(part, model)


def test_tolerance_that_changes_the_hull_is_rejected():
    with pytest.raises(InvalidPartError, match="outline tolerance 0.6 .*vertex"):
        shortest_feeder(make_part(QUADRILATERAL, source="q.json"), FeederModel(outline_tol=0.6))
    with pytest.raises(ValueError, match="outline tolerance must be a finite number >= 0"):
        FeederModel(outline_tol=-1.0)


@pytest.mark.solver
def test_robust_margin_holds_for_the_part_as_made():
    from feeder_opt.robust import most_robust_feeder

    best, n, _ = most_robust_feeder(read_part(QUAD), FeederModel(exit="fence", outline_tol=0.05, **KNIFE))
    assert best.status == "optimal" and best.margin_deg > 0.5
    check_robust_as_made(best, 150, np.random.default_rng(4))


@pytest.mark.slow
@pytest.mark.solver
def test_robust_with_friction_range_holds_for_the_part_as_made():
    from feeder_opt.robust import Uncertainty, most_robust_feeder

    model = FeederModel(friction=0.3, angle_min=5.0, angle_max=85.0, exit="fence", outline_tol=0.05)
    best, _, _ = most_robust_feeder(read_part(QUAD), model, Uncertainty(friction_range=(0.25, 0.35)))
    assert best.status == "optimal" and best.margin_deg > 1.0
    check_robust_as_made(best, 150, np.random.default_rng(9), mu_range=(0.25, 0.35))


def test_friction_flip_is_reported():
    from feeder_opt.mechanics.tolerance_uses import friction_flip

    p = make_part(RECTANGLE, outline_tol=0.001)  # short edges are stable below mu = 0.5 (docs/model.md section 8)
    assert friction_flip(p, 1, 0.3, (0.25, 0.35)) == ""
    assert "changes stability" in friction_flip(p, 1, 0.3, (0.3, 0.7))


# ------------------------------------------------------------------ knife-edge notes


@pytest.mark.parametrize("exit", ["band", "belt", "fence"])
def test_knife_edge_note_for_the_quadrilateral(exit, tmp_path):
    out = tmp_path / "q.json"
    r = CliRunner().invoke(cli, ["design", QUAD, "--friction", "0", "--angles", "5:85", "--exit", exit,
                                 "--json", str(out)])
    assert r.exit_code == 0, r.output
    assert re.search(r"note: the design depends on a knife edge on (right and left|left|right) fences: hull edge 0 ",
                     " ".join(r.output.split()))
    notes = json.loads(out.read_text())["notes"]
    assert any("knife edge" in n and "(40, 20)" in n and "exactly at its stability threshold" in n for n in notes)


@pytest.mark.parametrize("name", ["rectangle-2x1", "triangle", "hex-nut", "trapezoid"])
def test_no_knife_edge_note_without_one(name, tmp_path):
    out = tmp_path / "d.json"
    r = CliRunner().invoke(cli, ["design", str(MODELS / f"{name}.json"), "--exit", "fence", "--json", str(out)])
    assert r.exit_code == 0, r.output
    assert "knife edge" not in r.output
    assert not any("knife edge" in n for n in json.loads(out.read_text())["notes"])


def test_report_has_no_plain_green_box_for_a_knife_edge_design(tmp_path):
    from feeder_opt.report.context import report_context

    d = shortest_feeder(read_part(QUAD), FeederModel(exit="band", **KNIFE))
    v = report_context(d)["verdict"]
    assert v["ok"] and v["warn"] and "knife edge" in v["knife_edges"][0]
    assert "for the part exactly as drawn only" in v["detail"]
    plain = report_context(shortest_feeder(make_part(RECTANGLE), FeederModel()))["verdict"]
    assert not plain["warn"] and plain["knife_edges"] == []


# ------------------------------------------------------------------ command line and JSON


def test_cli_outline_tol_json_and_report_round_trip(tmp_path):
    out, html = tmp_path / "q.json", tmp_path / "q.html"
    r = CliRunner().invoke(cli, ["design", QUAD, "--friction", "0", "--angles", "5:85", "--exit", "fence",
                                 "--outline-tol", "0.05", "--json", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(out.read_text())
    assert doc["model"]["outline_tol"] == 0.05 and doc["model"]["outline_com_radius"] is None
    assert doc["final"]["normal_spread_deg"] > 0
    assert any(n.startswith("designed for the part as made") for n in doc["notes"])
    r = CliRunner().invoke(cli, ["report", str(out), "--out", str(html)])
    assert r.exit_code == 0, r.output
    assert "designed for the part as made" in html.read_text()


def test_cli_outline_tol_no_feeder_says_why():
    r = CliRunner().invoke(cli, ["design", QUAD, "--friction", "0", "--angles", "5:85", "--outline-tol", "0.05"])
    assert r.exit_code == 3
    assert "hull edge 0 (50, 0)-(40, 20)" in r.output and "every outline within 0.05 mm" in r.output


def test_cli_com_radius_bounds_the_centre_of_mass_with_outline_tol(tmp_path):
    out = tmp_path / "q.json"
    r = CliRunner().invoke(cli, ["design", QUAD, "--friction", "0", "--angles", "5:85", "--exit", "fence",
                                 "--outline-tol", "0.05", "--com-radius", "0.01", "--json", str(out)])
    assert r.exit_code == 0, r.output
    assert json.loads(out.read_text())["model"]["outline_com_radius"] == 0.01


@pytest.mark.parametrize("args, code, text", [
    (["--outline-tol", "-1"], 2, "outline-tol"),
    (["--outline-tol", "5"], 1, "error: "),
])
def test_cli_outline_tol_errors(args, code, text):
    r = CliRunner().invoke(cli, ["design", QUAD, *args])
    assert r.exit_code == code, r.output
    assert text in r.output
    assert "Traceback" not in r.output


def test_batch_outline_tol(tmp_path):
    out = tmp_path / "b.jsonl"
    r = CliRunner().invoke(cli, ["batch", QUAD, str(MODELS / "square.json"), "--friction", "0", "--angles", "5:85",
                                 "--exit", "fence", "--outline-tol", "0.05", "--workers", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    recs = [json.loads(x) for x in out.read_text().splitlines()]
    assert all(rec["model"]["outline_tol"] == 0.05 for rec in recs)
    assert all(rec["status"] == "ok" for rec in recs)
