"""MuJoCo trials (real MuJoCo, no mocks) against docs/model.md's independent predictions.

The default run keeps to about a minute of CPU; the 200-trial design runs are
marked ``slow``.
"""

from __future__ import annotations

import json
import math
from collections import Counter

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.stats import chisquare

from feeder_opt.cli import main
from feeder_opt.io.parts import read_part
from feeder_opt.mechanics.push import push_function
from feeder_opt.search import FeederModel, shortest_feeder
from feeder_opt.simulate import OUTCOMES, simulate_design, simulate_fences, simulation_json, wilson_interval
from feeder_opt.simulate.feet import SUPPORT_FAMILIES, com_margin, support_feet
from feeder_opt.simulate.predict import predict
from feeder_opt.simulate.runner import trial_starts
from feeder_opt.simulate.scene import build_scene, scene_xml
from feeder_opt.simulate.trial import Simulator, TrialSpec

from helpers import MODELS, modules_loaded_by
import itertools

mujoco = pytest.importorskip("mujoco")

RECT = read_part(MODELS / "rectangle-2x1.json")
TRI = read_part(MODELS / "triangle.json")


# ----------------------------------------------------------------- pieces without physics


@pytest.mark.parametrize("family", SUPPORT_FAMILIES)
@pytest.mark.parametrize("part", [RECT, TRI, read_part(MODELS / "offset-com.json")], ids=lambda p: p.name)
def test_support_feet_hold_the_centre_of_mass(family, part):
    rng = np.random.default_rng(3)
    for _ in range(5):
        feet = support_feet(part.geometry.q, family, rng)
        assert 3 <= len(feet) <= 16
        assert com_margin(feet) > 0  # statics puts the centre of pressure under the centre of mass
        hull = part.geometry.q
        for p in feet:  # every foot under the part: left of every counter-clockwise hull edge
            for i in range(len(hull)):
                e, w = hull[(i + 1) % len(hull)] - hull[i], p - hull[i]
                assert e[0] * w[1] - e[1] * w[0] > 0


def test_wilson_interval_against_the_textbook():
    lo, hi = wilson_interval(8, 10)  # Wilson (1927) / Agresti-Coull tables: 0.490 .. 0.943
    assert math.isclose(lo, 0.4902, abs_tol=1e-3) and math.isclose(hi, 0.9433, abs_tol=1e-3)
    assert wilson_interval(200, 200)[1] == 1.0 and wilson_interval(200, 200)[0] > 0.98


def test_prediction_of_a_jamming_fence_accepts_nothing():
    p = predict(RECT, [15.0, -70.0], 0.5, "band")
    assert p.jamming == (0,) and p.final_edges == () and not p.accepts(1, 90.0)


def test_importing_the_simulator_loads_no_mujoco_or_matplotlib():
    assert modules_loaded_by("feeder_opt.simulate, feeder_opt.cli.simulate", {"mujoco", "matplotlib"}) == []


# ----------------------------------------------------------------- the MuJoCo scene


def _sim(part, gammas, mu, exit="band", floor=0.4):
    scene = build_scene(part, gammas, mu, exit)
    xml = scene_xml(scene, part.geometry.q, mu_fence=mu, timestep=0.001)
    return Simulator(TrialSpec(xml, scene, part.geometry.q, tuple(part.geometry.eta), 100.0, floor))


def test_fence_contacts_get_the_model_friction_and_the_scenes_stiffness_and_nothing_else_touches():
    """MuJoCo combines geom frictions by priority/max; explicit pairs give part-fence exactly mu.

    A pair takes neither the geoms' friction nor their solref/solimp, so the scene gives it its own
    (MuJoCo's defaults are ten times softer). In the planar model nothing else touches the part:
    no gravity, feet that do not collide; the belt's friction is applied per foot.
    """
    sim = _sim(RECT, [60.0], 0.3, floor=0.45)
    feet = np.array([[-15.0, -7.0], [15.0, -7.0], [0.0, 8.0]])
    sim._reset(feet, 10.0, 30.0)
    m, d = sim.model, sim.data
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and not np.any(m.opt.gravity)
    assert m.opt.tolerance == pytest.approx(1e-12)
    geom_solref = m.geom_solref[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "seg0")]
    fence_contacts = 0
    for _ in range(400):
        sim.floor.step(10)
        d.qvel[sim.belt_v] = sim.v
        for c in d.contact[:d.ncon]:
            names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in c.geom}
            assert "prism" in names  # never a foot on a floor
            assert abs(c.frame[2]) < 1e-9  # horizontal normal
            assert c.friction[0] == pytest.approx(0.3) and c.friction[1] == pytest.approx(0.3)
            assert c.dim == 3 and tuple(c.solref) == pytest.approx(tuple(geom_solref)) and c.solref[0] == 0.002
            fence_contacts += 1
        assert d.qpos[sim.part_q + 2] == 0.0  # the part stays at its height
    assert fence_contacts > 100


def test_the_feet_share_the_weight_equally_so_the_centre_of_pressure_is_under_the_com():
    """Equal loads on feet whose mean is the centre of mass: sliding without spin feels no moment."""
    sim = _sim(TRI, [60.0], 0.3)
    weight = float(sim.model.body_subtreemass[sim.floor.body]) * 9.81
    for family in SUPPORT_FAMILIES:
        feet = support_feet(TRI.geometry.q, family, np.random.default_rng(5))
        assert np.allclose(feet.mean(axis=0), 0.0, atol=1e-9)
        sim._reset(feet, 37.0, 30.0)
        for vx, vy in [(0.03, -0.04), (-0.1, 0.0), (0.0, 0.2)]:
            sim.data.qvel[sim.part_v:sim.part_v + 4] = (vx, vy, 0.0, 0.0)
            f, torque = sim.floor.force()
            assert np.hypot(*f) == pytest.approx(0.4 * weight, rel=1e-12)
            assert abs(torque) < 1e-9 * weight * TRI.geometry.radius * 1e-3


def test_a_box_pushed_by_a_moving_fence_settles_flush():
    sim = _sim(RECT, [50.0], 0.3)
    sim._reset(np.array([[-15.0, -7.0], [15.0, -7.0], [15.0, 7.0], [-15.0, 7.0]]), 30.0, 30.0)
    d = sim.data
    best = 90.0
    for _ in range(500):
        sim.floor.step(10)
        d.qvel[sim.belt_v] = sim.v
        theta = sim._theta()
        if sim._touching()[1]:
            best = min(best, float(np.min(np.abs((270.0 - 50.0 - theta - sim.eta + 180.0) % 360.0 - 180.0))))
    assert best < 0.05  # degrees: flush against the fence


def _heading(seg) -> float:
    return math.degrees(math.atan2(seg.p1[1] - seg.p0[1], seg.p1[0] - seg.p0[0]))


@pytest.mark.parametrize("gamma", [70.0, -70.0, 35.0, -21.0])
def test_a_curved_tail_turns_to_one_degree_short_of_the_belt_then_runs_straight(gamma):
    """The tail is tangent to its fence, turns monotonically to 89 degrees and ends in a 4-radii guide."""
    scene = build_scene(RECT, [gamma], 0.3, "belt")
    fence, *tail = scene.segments
    a, sigma = scene.radius, 1.0 if gamma > 0 else -1.0
    headings = [_heading(s) for s in (fence, *tail)]
    assert headings[0] == pytest.approx(-abs(gamma) if gamma > 0 else abs(gamma) - 180.0)
    # a left fence heads down-right and turns clockwise to -89, a right one counter-clockwise to -91
    steps = [((h1 - h0 + 180.0) % 360.0) - 180.0 for h0, h1 in itertools.pairwise(headings)]
    assert all(-sigma * d >= 0 for d in steps)
    assert headings[-1] == pytest.approx(-90.0 + sigma * 1.0, abs=1e-9)  # the guide: one degree short
    assert headings[-2] == pytest.approx(headings[-1], abs=abs(steps[1]))  # the arc ends tangent to it
    assert math.dist(tail[-1].p0, tail[-1].p1) == pytest.approx(4.0 * a)
    for s0, s1 in zip(scene.segments, scene.segments[1:]):
        assert s0.p1 == s1.p0  # no gap and no step between pieces
    assert abs(tail[-1].p1[0] - fence.p1[0]) == pytest.approx(0.5 * a, rel=1e-3)  # half a radius of the width
    far_wall = scene.width if gamma > 0 else 0.0  # the tail ends a free gap (2.5 a) short of the far wall
    assert abs(far_wall - tail[-1].p1[0]) == pytest.approx(2.5 * a, rel=1e-9)


def test_the_scene_builds_the_layouts_tail_point_for_point():
    """One tail geometry: every tail piece of the scene is an edge of the layout's tail polyline."""
    from feeder_opt.layout.belt import belt_layout
    from feeder_opt.search import FeederModel, shortest_feeder

    design = shortest_feeder(RECT, FeederModel(exit="belt"))
    scene = build_scene(RECT, [f.angle for f in design.fences], 0.3, "belt")
    lay = belt_layout(design)
    for fg in lay.fences:
        pieces = [s for s in scene.segments if s.fence == fg.index - 1]
        assert [(s.p0, s.p1) for s in pieces] == [(fg.wall_end, fg.free_end), *zip(fg.tail, fg.tail[1:])]
        assert [s.tail for s in pieces] == [False] + [True] * (len(fg.tail) - 1)


QUAD = read_part(MODELS / "quadrilateral.json")
QUAD_BELT = [70.0, -70.0, 21.0, -70.0]


def test_a_fence_with_its_tail_is_one_convex_mesh_whose_front_is_the_layouts_polyline():
    scene = build_scene(QUAD, QUAD_BELT, 0.3, "belt")
    sim = _sim(QUAD, QUAD_BELT, 0.3, exit="belt")
    m = sim.model
    assert all(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"seg{i}") == -1 for i in range(len(scene.segments)))
    mujoco.mj_forward(m, sim.data)
    top = 2.5 * (0.15 + 2 * 0.05) * scene.radius  # the walls' height (scene.py)
    for f in range(len(QUAD_BELT)):
        mesh = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MESH, f"fence{f}")
        geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"fence{f}")
        local = m.mesh_vert[m.mesh_vertadr[mesh]:m.mesh_vertadr[mesh] + m.mesh_vertnum[mesh]].astype(float)
        world = sim.data.geom_xpos[geom] + local @ sim.data.geom_xmat[geom].reshape(3, 3).T  # MuJoCo recentres meshes
        pieces = [s for s in scene.segments if s.fence == f]
        for x, y in [pieces[0].p0] + [s.p1 for s in pieces]:  # every point of the polyline, at the foot and the top
            for z in (0.0, top):
                assert np.min(np.abs(world - np.array([x, y, z]) * 1e-3).max(axis=1)) < 1e-6


def test_a_part_slides_from_a_shallow_fence_onto_its_tail_without_catching_on_a_kink():
    """Trials 13 and 36 of seed 1 stopped at the first kink of fence 3's tail when it was boxes.

    The tail's first box exposed the corner of its end face, and the contact took that face's
    normal, pointing back along the wall. Outside the friction cone (21 > atan 0.3 = 16.7 degrees)
    the part must slide on; on the straight part the fence is booked as straight, on the tail not.
    """
    sim = _sim(QUAD, QUAD_BELT, 0.3, exit="belt")
    starts = trial_starts(QUAD, sim.spec.scene, 40, 1, "mixed")
    for i in (13, 36):
        assert sim.run(*starts[i]).outcome == "settled"
    _, feet, theta0, x0, _ = starts[13]
    sim._reset(feet, theta0, x0)
    fence = next(s for s in sim.spec.scene.segments if s.fence == 2 and not s.tail)
    t = np.subtract(fence.p1, fence.p0) / math.dist(fence.p0, fence.p1)
    on_straight = on_tail = 0
    while sim.data.time < 60.0 and not (on_straight and on_tail > 20):
        sim.floor.step(10)
        sim.data.qvel[sim.belt_v] = sim.v
        touched, straight, _ = sim._touching()
        if 2 in touched:
            d = sim.data
            pos = [c.pos[:2] / 1e-3 - (0.0, d.qpos[sim.belt_q] / 1e-3) for c in d.contact[:d.ncon]]
            along = [float(np.dot(p - fence.p0, t)) for p in pos]
            is_straight = min(along) <= math.dist(fence.p0, fence.p1)
            assert (2 in straight) == is_straight
            on_straight += is_straight
            on_tail += not is_straight
    assert on_straight > 0 and on_tail > 20


def test_a_curved_tail_leaves_the_square_within_a_degree_of_belt_parallel():
    """docs/model.md section 3, ``belt``: the part leaves on theta_B (here: at most the guide's degree short).

    Rim support (feet at the corners) resists turning most; a tail ending exactly parallel left
    these squares 2.6-2.8 degrees short.
    """
    square = read_part(MODELS / "square.json")
    res = simulate_fences(square, [70.0], "belt", trials=3, seed=1, support="rim")
    assert res.counts["success"] == 3, res.counts
    theta_b = 180.0 - np.asarray(square.geometry.eta)  # left fence: theta_B = 180 - eta of each edge
    for r in res.records:
        short = min(((r.final_theta - t + 45.0) % 90.0) - 45.0 for t in theta_b)
        assert -0.5 <= short <= 1.5, short


@pytest.mark.parametrize("floor", [0.1, 0.4])
def test_a_pushed_part_stays_on_the_belt_and_feels_its_friction_in_every_step(floor):
    """MuJoCo's frictional soft floor made sliding feet hop (all down in 39 % of the steps at 0.4).

    The planar model has no MuJoCo floor: the part keeps its height and the belt's Coulomb force acts
    in every step. The rectangle on a frictionless 55-degree fence, four feet at its corners, started
    2.8 degrees from a breakpoint (trial 5 of seed 11 in the basin test below).
    """
    sim = _sim(RECT, [55.0], 0.0, floor=floor)
    feet = np.array([[17.3167, -7.3167], [-17.3167, -7.3167], [-17.3167, 7.3167], [17.3167, 7.3167]])
    sim._reset(feet, 64.363, 53.924)
    d = sim.data
    weight = float(sim.model.body_subtreemass[sim.floor.body]) * 9.81
    pushed = full = 0
    for _ in range(3000):
        sim.floor.step(1)
        d.qvel[sim.belt_v] = sim.v
        if any(sim.prism in tuple(c.geom) for c in d.contact[:d.ncon]):
            pushed += 1
            speed = float(np.hypot(*d.qvel[sim.part_v:sim.part_v + 2]))
            f = float(np.hypot(*sim.floor.force()[0]))
            full += speed > sim.floor.eps and f > 0.99 * floor * weight  # sliding over the belt: mu m g
            assert f > 0.0 or speed == 0.0  # never switched off (it was, whenever the feet hopped)
        assert d.qpos[sim.part_q + 2] == 0.0 and d.qvel[sim.part_v + 2] == 0.0
    assert pushed > 1000 and full > 500  # the fence really pushed the part over the belt


def test_with_gravity_and_a_floor_the_belt_pulls_only_while_the_part_touches_it():
    """FloorFriction's other use: a model with gravity and a geom named floor (it carries the weight)."""
    from feeder_opt.simulate.floor import FloorFriction

    xml = """<mujoco><option timestep="0.001" gravity="0 0 -9.81"/><worldbody>
      <geom name="floor" type="plane" size="0 0 1" condim="1"/>
      <body name="part" pos="0 0 0.011"><joint name="part" type="slide" axis="1 0 0"/>
        <joint type="slide" axis="0 1 0"/><joint type="slide" axis="0 0 1"/><joint type="hinge" axis="0 0 1"/>
        <geom type="sphere" size="0.01" mass="0.01"/></body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    floor = FloorFriction(mujoco, m, d, 0.5, 0, 0, compiled=False)
    floor.place(np.zeros((1, 2)))
    assert not floor.grounded
    d.qvel[0] = 0.1
    mujoco.mj_step(m, d, 50)  # fallen onto the floor
    d.qvel[0] = 0.1
    f, _ = floor.force()
    assert f[0] == pytest.approx(-0.5 * 0.01 * 9.81, rel=1e-9)
    d.qpos[2] = 0.05  # lifted off it
    mujoco.mj_forward(m, d)
    assert np.all(floor.force()[0] == 0.0)


def test_the_belt_pulls_every_sliding_foot_with_coulomb_friction():
    """Coulomb: a part sliding over the belt feels mu_floor m g against its velocity, and no moment."""
    sim = _sim(RECT, [60.0], 0.3, floor=0.45)
    sim._reset(np.array([[-15.0, -7.0], [15.0, -7.0], [15.0, 7.0], [-15.0, 7.0]]), 0.0, 100.0)
    m, d = sim.model, sim.data
    mujoco.mj_step(m, d, 200)  # settled on the floor
    d.qvel[sim.part_v:sim.part_v + 2] = (0.03, -0.04)
    f, torque = sim.floor.force()
    weight = float(m.body_subtreemass[sim.floor.body]) * 9.81
    assert np.allclose(f, -0.45 * weight * np.array([0.6, -0.8]), rtol=1e-9) and abs(torque) < 1e-12
    d.qvel[sim.part_v:sim.part_v + 4] = (0.0, 0.0, 0.0, 2.0)  # spinning in place: a moment against the spin
    f, torque = sim.floor.force()
    assert np.allclose(f, 0.0, atol=1e-12) and torque < 0


# ----------------------------------------------------------------- one fence against the push function


def _class_probabilities(part, side, mu):
    pf = push_function(part, side, mu)
    bp = np.asarray(pf.bp, dtype=float)
    period = part.geometry.m // part.symmetry
    probs = Counter()
    for k, e in enumerate(pf.edges):
        probs[int(e) % period] += (bp[k + 1] - bp[k]) / 360.0
    return probs


@pytest.mark.parametrize("part, mu", [pytest.param(RECT, 0.0, id="rectangle-0.0"),
                                      pytest.param(RECT, 0.3, id="rectangle-0.3"),
                                      pytest.param(TRI, 0.0, id="triangle-0.0"),
                                      pytest.param(TRI, 0.3, id="triangle-0.3")])
def test_one_fence_rests_on_each_edge_as_often_as_its_basin_is_wide(part, mu):
    """Chi-square goodness of fit at the 0.1 % level: resting-edge counts vs the push function's basins."""
    gamma = 55.0
    res = simulate_fences(part, [gamma], "band", mu=mu, trials=100, seed=11)
    period = part.geometry.m // part.symmetry
    edges = [r.edges[0] for r in res.records]
    assert sum(e is None for e in edges) <= 10  # never flush: the fence ended before the turn did (README)
    got = Counter(e % period for e in edges if e is not None)
    probs = _class_probabilities(part, 1, mu)
    assert set(got) <= set(probs)  # only stable edges
    keys = sorted(probs)
    n = sum(got.values())
    stat = chisquare([got.get(k, 0) for k in keys], [probs[k] * n for k in keys])
    assert stat.pvalue > 1e-3, (got, probs)


def test_a_fence_inside_the_friction_cone_jams():
    """docs/model.md section 2: |gamma| <= atan(mu) jams the part."""
    res = simulate_fences(RECT, [15.0, -70.0], "band", mu=0.5, trials=3, seed=1, support="uniform")
    assert res.counts["jammed"] == 3


# ----------------------------------------------------------------- sequences, seeds, JSON, CLI


def test_a_sequence_that_is_no_feeder_ends_on_the_predicted_edges_not_only_one():
    res = simulate_fences(TRI, [60.0, -45.0], "band", mu=0.3, trials=24, seed=4)
    predicted = set(res.prediction.sets[-1])
    final = Counter(r.edges[-1] for r in res.records if r.outcome == "settled" and r.edges[-1] is not None)
    assert len(predicted) == 3 and set(final) <= predicted and len(final) >= 2
    assert res.counts["success"] >= 20


def test_the_belt_speed_is_in_mm_per_second_whatever_the_parts_units(tmp_path):
    """The plate drawn in inches is the same plate: the same trial, to rounding (it was 25.4x faster)."""
    inch = tmp_path / "rect-in.json"
    inch.write_text(json.dumps({"name": "rect-in", "units": "in",
                                "vertices": [[0, 0], [40 / 25.4, 0], [40 / 25.4, 20 / 25.4], [0, 20 / 25.4]]}))
    a = simulate_fences(RECT, [60.0], "band", trials=2, seed=9, belt_speed=50.0)
    b = simulate_fences(read_part(inch), [60.0], "band", trials=2, seed=9, belt_speed=50.0)
    for ra, rb in zip(a.records, b.records):
        assert ra.outcome == rb.outcome == "settled" and ra.edges == rb.edges
        assert ra.seconds == pytest.approx(rb.seconds, abs=0.05) and ra.final_theta == pytest.approx(rb.final_theta, abs=0.05)
    assert a.settings["belt_speed"] == b.settings["belt_speed"] == 50.0


def test_same_seed_same_numbers_with_any_number_of_workers():
    a = simulate_fences(RECT, [60.0], "band", trials=4, seed=9, workers=1)
    b = simulate_fences(RECT, [60.0], "band", trials=4, seed=9, workers=2)
    assert [(r.theta0, r.edges, r.final_theta, r.outcome) for r in a.records] == \
           [(r.theta0, r.edges, r.final_theta, r.outcome) for r in b.records]
    c = simulate_fences(RECT, [60.0], "band", trials=4, seed=10, workers=1)
    assert [r.theta0 for r in c.records] != [r.theta0 for r in a.records]


def test_simulation_json_counts_every_trial_once():
    res = simulate_fences(TRI, [60.0], "band", mu=0.3, trials=5, seed=2)
    doc = json.loads(json.dumps(simulation_json(res)))
    assert doc["schema"] == "feeder-opt.simulation/1" and doc["engine"].startswith("mujoco ")
    assert set(doc["outcomes"]) == set(OUTCOMES) and sum(doc["outcomes"].values()) == doc["trials"] == 5
    lo, hi = doc["success_ci95"]
    assert lo <= doc["success_rate"] <= hi
    assert doc["fences"][0]["side"] == "left" and doc["fences"][0]["angle_deg"] == 60.0
    settled = sum(r.outcome == "settled" for r in res.records)
    assert sum(doc["final_orientation_histogram"]) == settled
    assert len(doc["final_orientation_histogram"]) == 360


def test_cli_simulate_a_design_json_with_animation(tmp_path):
    design = tmp_path / "d.json"
    runner = CliRunner()
    r = runner.invoke(main, ["design", str(MODELS / "square.json"), "--json", str(design)])
    assert r.exit_code == 0, r.output
    out, gif = tmp_path / "s.json", tmp_path / "a.gif"
    r = runner.invoke(main, ["simulate", str(design), "--trials", "2", "--json", str(out), "--animation", str(gif)])
    assert r.exit_code == 0, r.output
    doc = json.loads(out.read_text())
    assert doc["design"] == str(design) and doc["trials"] == 2 and len(doc["fences"]) == 1
    from PIL import Image

    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames > 10
    assert "success:" in r.stdout


@pytest.mark.parametrize("args, code, text", [
    (["--fences", "+70,+60"], 2, "alternate"),
    (["--fences", "+95"], 2, "0 < |gamma| < 90"),
    (["--fences", "abc"], 2, "not a list"),
    (["--fences", "+70", "--belt-speed", "0"], 2, "belt speed"),
    (["--fences", "+70", "--animation", "x.png"], 2, ".gif"),
])
def test_cli_simulate_usage_errors(args, code, text):
    r = CliRunner().invoke(main, ["simulate", str(MODELS / "square.json"), *args])
    assert r.exit_code == code and text in r.output


def test_cli_simulate_bad_input_is_one_line(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    r = CliRunner().invoke(main, ["simulate", str(bad)])
    assert r.exit_code == 1 and r.stderr.startswith("error: ") and r.stderr.count("\n") == 1


# ----------------------------------------------------------------- whole designs (slow)


@pytest.mark.slow
@pytest.mark.parametrize("exit", ["band", "belt"])
@pytest.mark.parametrize("name", ["rectangle-2x1", "square", "hex-nut"])
def test_bundled_designs_succeed_in_200_trials(name, exit):
    design = shortest_feeder(read_part(MODELS / f"{name}.json"), FeederModel(exit=exit))
    res = simulate_design(design, trials=200, seed=1, workers=2)
    assert res.counts["success"] == 200, res.counts


def test_design_simulate_runs_the_uncertified_design_when_straight_fences_have_no_certified_feeder(tmp_path):
    """No certified band feeder (every first fence has an unclean exit): --simulate runs the uncertified design."""
    hexa = tmp_path / "hexa.json"
    hexa.write_text(json.dumps({"name": "hexa", "vertices": [[0.9, 0.7], [0.5, 1.1], [-0.1, -1.3], [0.6, -1.0],
                                                               [1.0, -1.7], [1.1, -0.3]]}))
    out = tmp_path / "d.json"
    r = CliRunner().invoke(main, ["design", str(hexa), "--simulate", "3", "--json", str(out)])
    assert r.exit_code == 3, r.output
    line = next(ln for ln in r.output.splitlines() if ln.startswith("no certified straight-fence feeder"))
    assert "uncertified 3 fences (-70, +70, -46), simulated: " in line and " of 3 trials (" in line
    doc = json.loads(out.read_text())
    assert doc["feasible"] is False and doc["simulation"]["certified"] is False
    assert [f["angle_deg"] for f in doc["simulation"]["fences"]] == [-70.0, 70.0, -46.0]
    assert sum(doc["simulation"]["outcomes"].values()) == 3


def test_design_simulate_without_any_design_to_run_adds_no_simulation(tmp_path):
    out = tmp_path / "d.json"
    r = CliRunner().invoke(main, ["design", str(MODELS / "triangle.json"), "--simulate", "2", "--json", str(out)])
    assert r.exit_code == 3, r.output
    assert "simulation" not in json.loads(out.read_text())
