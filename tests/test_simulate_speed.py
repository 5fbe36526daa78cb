"""The compiled floor loop (feeder_opt/simulate/floorkernel.py) against the Python loop it replaces.

Real MuJoCo on both sides: the same scene, the same feet, stepped once by
``FloorFriction``'s numpy force before every ``mj_step`` and once by the C loop.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from feeder_opt.geometry.angles import wrap180
from feeder_opt.io.parts import read_part
from feeder_opt.simulate import floorkernel, simulate_fences
from feeder_opt.simulate.feet import MAX_FEET, support_feet
from feeder_opt.simulate.floor import FloorFriction
from feeder_opt.simulate.runner import trial_starts
from feeder_opt.simulate.scene import build_scene, scene_xml
from feeder_opt.simulate.trial import FLUSH_DEG, Simulator, TrialSpec, _seg_dist

from helpers import MODELS

mujoco = pytest.importorskip("mujoco")

QUAD = read_part(MODELS / "quadrilateral.json")
RECT = read_part(MODELS / "rectangle-2x1.json")


def _blas_rotates_with_fma() -> bool:
    """Whether numpy's ``feet @ R`` rounds like the C loop's ``fma(y, -s, x c)`` (OpenBLAS on an FMA machine).

    Where it does not, the two paths agree to rounding only and whole trials may drift apart.
    """
    rng = np.random.default_rng(0)
    feet, th = rng.normal(size=(200, 2)), 0.7
    c, s = np.cos(th), np.sin(th)
    return not np.array_equal(feet @ np.array([[c, s], [-s, c]]), np.column_stack([feet[:, 0] * c + feet[:, 1] * -s,
                                                                                   feet[:, 0] * s + feet[:, 1] * c]))


SAME_ROUNDING = pytest.mark.skipif(not _blas_rotates_with_fma(),
                                   reason="numpy's BLAS rounds the feet's rotation differently here: the compiled "
                                          "and Python floor agree to rounding only (see the trajectory tests)")


def _sim(part, compiled: bool, gammas=(55.0,), mu=0.3, floor=0.4) -> Simulator:
    scene = build_scene(part, list(gammas), mu, "band")
    xml = scene_xml(scene, part.geometry.q, mu_fence=mu, timestep=0.001)
    sim = Simulator(TrialSpec(xml, scene, part.geometry.q, tuple(part.geometry.eta), 100.0, floor))
    sim.floor = FloorFriction(mujoco, sim.model, sim.data, floor, sim.part_q, sim.part_v, compiled=compiled)
    assert (sim.floor.kernel is not None) == compiled
    return sim


def test_with_a_c_compiler_the_floor_loop_is_built_and_loaded():
    assert floorkernel.compiled("floor_steps") is not None  # scripts/setup.sh installs gcc; the wheel ships the headers
    assert _sim(RECT, compiled=True).floor.kernel is not None


def _trajectory(sim: Simulator, feet, chunks: int) -> tuple[np.ndarray, int, int]:
    """States after every chunk of 10 steps, and how many chunks had the part on the floor / on the fence."""
    sim._reset(feet, 20.0, sum(sim.spec.scene.drop_x) / 2)
    states, on_floor, on_fence = [], 0, 0
    for _ in range(chunks):
        sim.floor.step(10)
        sim.data.qvel[sim.belt_v] = sim.v
        states.append(np.concatenate([sim.data.qpos, sim.data.qvel, sim.data.xfrc_applied[sim.floor.body]]))
        on_floor += sim.floor._on_floor()
        on_fence += bool(sim._touching()[0])
    return np.array(states), on_floor, on_fence


@pytest.mark.parametrize("family,seed", [("tripod", 1), ("uniform", 2), ("random", 3), ("rim", 4), ("uniform", 7)])
def test_compiled_and_python_floor_give_the_same_trajectory(family, seed):
    """Hundreds of steps of pushing (the fence reaches the part): the same states to 1e-9."""
    feet = support_feet(QUAD.geometry.q, family, np.random.default_rng(seed))
    py, floor_py, fence_py = _trajectory(_sim(QUAD, compiled=False), feet, 250)
    c, floor_c, fence_c = _trajectory(_sim(QUAD, compiled=True), feet, 250)
    assert floor_py > 200 and fence_py > 20  # the force acted, and while the fence pushed
    assert (floor_c, fence_c) == (floor_py, fence_py)
    assert np.abs(py - c).max() <= 1e-9 * max(1.0, np.abs(py).max())
    assert np.abs(py[:, -6:]).max() > 0  # the force itself is compared, not only zeros


def test_feet_of_every_count_give_the_python_force():
    """3 .. 16 feet (the moment's sum is pairwise from 8 feet on, like numpy's)."""
    rng = np.random.default_rng(11)
    for n in range(3, MAX_FEET + 1):
        feet = rng.uniform(-5.0, 5.0, size=(n, 2))
        feet -= feet.mean(axis=0)
        py, _, _ = _trajectory(_sim(RECT, compiled=False), feet, 30)
        c, _, _ = _trajectory(_sim(RECT, compiled=True), feet, 30)
        assert np.abs(py - c).max() <= 1e-9 * max(1.0, np.abs(py).max()), n


def _records(res) -> list:
    return [(r.outcome, r.edges, r.final_theta, r.fence, r.seconds) for r in res.records]


@SAME_ROUNDING
@pytest.mark.parametrize("fences,mu", [([60.0, -45.0], 0.3), ([12.0], 0.3)], ids=["two-fences", "jam-cone"])
def test_whole_trials_give_the_same_records_either_way(monkeypatch, fences, mu):
    """Compiled floor and chunk loop against the whole Python path: the same records, bit for bit."""
    a = simulate_fences(RECT, fences, "band", mu=mu, trials=2, seed=5, workers=1)
    monkeypatch.setenv("FEEDER_OPT_KERNEL", "numpy")
    assert floorkernel.compiled("floor_steps") is None and floorkernel.compiled("chunks") is None
    b = simulate_fences(RECT, fences, "band", mu=mu, trials=2, seed=5, workers=1)
    assert _records(a) == _records(b)


def test_the_c_chunk_loop_books_what_the_python_loop_books():
    """4 fences with tails: the C chunk loop on, then off (the floor compiled both times)."""
    sim = _belt_sim()
    assert sim._chunks is not None
    starts = trial_starts(QUAD, sim.spec.scene, 2, 1, "mixed")
    fast = [sim.run(*t) for t in starts]
    sim._chunks = None
    slow = [sim.run(*t) for t in starts]
    assert [(r.outcome, r.edges, r.final_theta, r.seconds) for r in fast] == \
           [(r.outcome, r.edges, r.final_theta, r.seconds) for r in slow]
    assert all(r.outcome == "settled" and None not in r.edges for r in fast)  # every fence was met


def test_feeder_opt_kernel_numpy_keeps_the_python_loop():
    code = ("from feeder_opt.simulate.floorkernel import compiled; import sys; "
            "sys.exit(0 if compiled(\"floor_steps\") is None else 3)")
    env = {**os.environ, "FEEDER_OPT_KERNEL": "numpy"}
    assert subprocess.run([sys.executable, "-c", code], env=env, timeout=120).returncode == 0


# ----------------------------------------------------------------- the per-chunk look-ups, against their plain forms


def _belt_sim() -> Simulator:
    scene = build_scene(QUAD, [70.0, -70.0, 21.0, -70.0], 0.3, "belt")
    xml = scene_xml(scene, QUAD.geometry.q, mu_fence=0.3, timestep=0.001)
    return Simulator(TrialSpec(xml, scene, QUAD.geometry.q, tuple(QUAD.geometry.eta), 100.0, 0.4))


BELT = _belt_sim()


@settings(max_examples=300, deadline=None)
@given(st.floats(-180.0, 180.0), st.floats(-720.0, 720.0))
def test_flush_edge_is_numpys_wrap180_of_every_edge(gamma, theta):
    off = np.abs(wrap180(270.0 - gamma - theta - BELT.eta))
    j = int(np.argmin(off))
    assert BELT._flush_edge(gamma, theta) == (j if off[j] < FLUSH_DEG else None)


@settings(max_examples=300, deadline=None)
@given(st.floats(-0.05, 0.43), st.floats(-3.3, 0.2), st.floats(0.0, 3.5))  # metres: the belt layout
def test_gap_is_the_least_segment_distance_exactly(x, y, shift):
    centre = np.array([x, y])
    gaps = [_seg_dist(centre, p0 + (0, shift), p1 + (0, shift)) - BELT.a
            for p0, p1 in BELT.seg_pts if min(p0[1], p1[1]) + shift < centre[1]]
    assert BELT._gap(centre, shift) == min(gaps, default=0.0)  # bit for bit: the skip moves the frame by it


def test_compiled_touching_reports_the_contacts_python_reads():
    sim, seen = _belt_sim(), set()
    assert sim._touch is not None
    t = trial_starts(QUAD, sim.spec.scene, 1, 0, "uniform")[0]
    sim._reset(t[1], t[2], t[3])
    for _ in range(2500):
        sim.floor.step(10)
        sim.data.qvel[sim.belt_v] = sim.v
        fast = sim._touching()
        touch, sim._touch = sim._touch, None
        assert sim._touching() == fast
        sim._touch = touch
        seen |= fast[0]
    assert len(seen) >= 2  # the part met more than one fence


@SAME_ROUNDING
def test_without_a_compiler_the_python_loop_runs_and_gives_the_same_records(tmp_path):
    """No ``cc`` and an empty cache: nothing is built, the trial runs in Python, the records are the same."""
    code = ("import sys; from feeder_opt.io.parts import read_part; from feeder_opt.simulate import simulate_fences; "
            "from feeder_opt.simulate.floorkernel import compiled; "
            f"part = read_part({str(MODELS / 'rectangle-2x1.json')!r}); "
            "res = simulate_fences(part, [60.0], 'band', trials=1, seed=2); "
            "print(compiled('chunks') is None, repr([(r.outcome, r.edges, r.final_theta, r.seconds) for r in res.records]))")
    env = {**os.environ, "CC": str(tmp_path / "no-such-cc"), "FEEDER_OPT_CACHE": str(tmp_path / "cache")}
    env.pop("FEEDER_OPT_KERNEL", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, timeout=300, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    res = simulate_fences(RECT, [60.0], "band", trials=1, seed=2)
    assert floorkernel.compiled("chunks") is not None
    expected = repr([(r.outcome, r.edges, r.final_theta, r.seconds) for r in res.records])
    assert out.stdout.strip() == f"True {expected}"


def _parked(sim: Simulator) -> list:
    """The walls whose pair is parked now (``park_far_pairs``)."""
    m, (g1, g2) = sim.model, sim._pair_geoms
    return [int(w) for w, a, b in zip(np.where(g1 == sim.prism, g2, g1), m.pair_geom1, m.pair_geom2)
            if sim._parked in (a, b)]


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.05, 0.43), st.floats(-3.3, 0.2), st.floats(0.0, 3.5), st.floats(0.0, 360.0),
       st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-3.0, 3.0))
def test_a_parked_pair_is_one_mujoco_finds_apart(x, y, shift, theta, vx, vy, spin):
    """Any pose and speed: every wall whose pair is parked stands clear of the prism by a quarter radius at least."""
    m, d, (pk, hp, r, margin) = BELT.model, BELT.data, BELT._park
    d.qpos[:] = 0.0
    d.qpos[BELT.part_q:BELT.part_q + 4] = (x, y, 0.0, np.radians(theta))
    d.qpos[BELT.belt_q] = shift
    d.qvel[:] = 0.0
    d.qvel[BELT.part_v:BELT.part_v + 4] = (vx, vy, 0.0, spin)
    d.qvel[BELT.belt_v] = BELT.v
    mujoco.mj_kinematics(m, d)
    floorkernel.compiled("park_far_pairs")(m._address, d._address, BELT.part_q, BELT.part_v, BELT.belt_q, BELT.belt_v,
                                           10, len(pk), BELT._parked, pk.ctypes.data, hp.ctypes.data, r, margin)
    parked = _parked(BELT)
    for w in parked:
        assert mujoco.mj_geomDistance(m, d, BELT.prism, w, 1.0, None) >= margin
    m.pair_geom1[:], m.pair_geom2[:] = BELT._pair_geoms


def test_far_pairs_are_parked_in_the_c_loop_and_the_trial_is_the_same():
    """A belt trial with parking and one without: the same record, bit for bit; MuJoCo's timer is back after it."""
    import ctypes

    sim = _belt_sim()
    timer = ctypes.c_void_p.in_dll(ctypes.CDLL(floorkernel._mujoco_paths()[1]), "mjcb_time").value
    t = trial_starts(QUAD, sim.spec.scene, 1, 3, "mixed")[0]
    sim._reset(t[1], t[2], t[3])
    fast, seen = sim._chunk_args(False), []
    for _ in range(300):  # 300 returns of the C loop: the part meets the first fences, walls and fences far and near
        sim._plain_chunks(fast, [None] * 4, -1.0, None)
        seen.append(len(_parked(sim)))
    assert max(seen) >= 4 and min(seen) < max(seen)  # parked most of the time, and not always the same pairs
    parked = sim.run(*t)
    sim._park = None
    plain = sim.run(*t)
    assert (parked.outcome, parked.edges, parked.final_theta, parked.seconds) == \
           (plain.outcome, plain.edges, plain.final_theta, plain.seconds)
    assert ctypes.c_void_p.in_dll(ctypes.CDLL(floorkernel._mujoco_paths()[1]), "mjcb_time").value == timer
