"""The belt layout (feeder_opt.layout): geometry checked by construction, DXF and SVG drawings, the command."""

from __future__ import annotations

import datetime
import json
import math

import ezdxf
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from feeder_opt import FeederModel, read_part, shortest_feeder
from feeder_opt.cli import main
from feeder_opt.errors import LayoutFitError
from feeder_opt.io.design_json import design_to_json
from feeder_opt.layout import belt_layout, layout_json, write_layout
from feeder_opt.layout.dxf_out import layout_dxf_bytes
from feeder_opt.layout.svg_out import layout_svg_text
from feeder_opt.layout.tail import TAIL_SEGMENTS, tail_points, tail_width

from helpers import CHROMIUM, CHROMIUM_ARGS, MODELS, missing_browser, modules_loaded_by

needs_browser = pytest.mark.skipif(bool(missing_browser()), reason=missing_browser() or "browser present")


@pytest.fixture(scope="module")
def quad_belt():
    return shortest_feeder(read_part(MODELS / "quadrilateral.json"), FeederModel(exit="belt"))


@pytest.fixture(scope="module")
def rect_band():
    return shortest_feeder(read_part(MODELS / "rectangle-2x1.json"), FeederModel())


def _unit(v):
    v = np.asarray(v, float)
    return v / np.hypot(*v)


@pytest.mark.parametrize("which", ["quad_belt", "rect_band"])
def test_fence_geometry_by_construction(which, request):
    design = request.getfixturevalue(which)
    lay = belt_layout(design)
    w, a = lay.width, lay.radius
    assert lay.chosen and w >= lay.min_width
    for f, fence in zip(lay.fences, design.fences):
        wall_x = 0.0 if fence.angle > 0 else w
        assert f.wall_end[0] == wall_x and f.side == fence.side
        d = np.subtract(f.free_end, f.wall_end)
        # the fence makes |gamma| with the cross-belt axis and slopes downstream
        assert math.degrees(math.atan2(-d[1], abs(d[0]))) == pytest.approx(abs(fence.angle), abs=1e-9)
        assert np.hypot(*d) == pytest.approx(f.length)
        far = w - f.end[0] if fence.angle > 0 else f.end[0]
        assert far == pytest.approx(lay.gap) and lay.gap >= 2 * a  # the part passes through the free gap
        assert f.length >= f.required_length - 1e-9 and f.push_end <= f.length
    # fences never cross, and each fence end is above the next fence by to_next
    for f, g in zip(lay.fences, lay.fences[1:]):
        line_f = LineString([f.wall_end, f.free_end, *f.tail])
        assert not line_f.intersects(LineString([g.wall_end, g.free_end, *g.tail]))
        below = (f.end[0], f.end[1] - f.to_next)
        assert LineString([g.wall_end, g.free_end]).distance(LineString([below, below])) < 1e-9
    assert lay.fences[-1].to_next is None


def test_tails_turn_to_one_degree_short_of_parallel_then_run_a_guide(quad_belt):
    """The one tail (feeder_opt.layout.tail): arc to 89 degrees, a 4-radii guide, half a radius of the width."""
    lay = belt_layout(quad_belt)
    a = lay.radius
    for f in lay.fences:
        pts, sigma = np.array(f.tail), 1.0 if f.side == "left" else -1.0
        assert len(pts) == TAIL_SEGMENTS + 2 and np.allclose(pts[0], f.free_end)
        # the arc's vertices lie on one circle of the stated radius, tangent to the fence at its free end
        centre = pts[0] + f.tail_radius * sigma * np.array([f.direction[1], -f.direction[0]])
        assert np.allclose(np.hypot(*(pts[:-1] - centre).T), f.tail_radius, rtol=1e-12)
        # where the arc ends its tangent is 1 degree short of straight down the belt (-89 left, -91 right)
        r_end = pts[-2] - centre
        tangent = sigma * np.array([r_end[1], -r_end[0]])
        assert math.degrees(math.atan2(tangent[1], tangent[0])) == pytest.approx(-90.0 + sigma, abs=1e-9)
        guide = pts[-1] - pts[-2]
        assert math.degrees(math.atan2(guide[1], guide[0])) == pytest.approx(-90.0 + sigma, abs=1e-9)
        assert np.hypot(*guide) == pytest.approx(4.0 * a, rel=1e-12)
        # the width the fit check charges is the points' extent across the belt, and the far gap stays whole
        assert np.ptp(pts[:, 0]) == pytest.approx(tail_width(f.gamma, a), rel=1e-12)
        assert np.ptp(pts[:, 0]) == pytest.approx(0.5 * a, rel=1e-12)
        assert f.length == pytest.approx((lay.width - lay.gap - 0.5 * a) / math.cos(math.radians(abs(f.gamma))))
        chords = float(np.hypot(*np.diff(pts, axis=0).T).sum())
        assert chords <= f.tail_length <= chords * (1 + 1e-3)  # the arc is a little longer than its chords


@settings(max_examples=60, deadline=None)
@given(st.floats(-88.0, 88.0).filter(lambda g: abs(g) >= 1.0), st.floats(0.1, 100.0))
def test_tail_width_and_end_heading_for_any_fence(gamma, a):
    """Width formula against the polyline's extent; the guide always ends 1 degree short of parallel."""
    pts = np.array(tail_points((0.0, 0.0), gamma, a))
    assert np.ptp(pts[:, 0]) == pytest.approx(tail_width(gamma, a), rel=1e-9, abs=1e-12 * a)
    assert tail_width(gamma, a) <= 0.5 * a * (1 + 1e-12)
    sigma = 1.0 if gamma > 0 else -1.0
    guide = pts[-1] - pts[-2]
    assert math.degrees(math.atan2(guide[1], guide[0])) == pytest.approx(-90.0 + sigma, abs=1e-9)
    assert np.all(np.diff(pts[:, 1]) < 0)  # always downstream: the tail never hooks back up the belt


def test_fit_check_names_the_fence_and_the_least_width(rect_band):
    least = belt_layout(rect_band).min_width
    assert belt_layout(rect_band, width=least).width == least  # the least width fits exactly
    with pytest.raises(LayoutFitError, match=r"fence 1 \(\+70 deg, left\) does not fit a 200 mm belt: the "
                                             rf"smallest belt width that works is {math.ceil(least * 10) / 10:g} mm"):
        belt_layout(rect_band, width=200)
    # a wider clearance widens every gap and the least width by twice as much
    wide = belt_layout(rect_band, clearance=10 + 0.5 * belt_layout(rect_band).radius)
    assert wide.min_width == pytest.approx(least + 20)


def test_design_json_layout(rect_band):
    doc = design_to_json(rect_band)
    lay = doc["layout"]
    assert lay["belt_width_chosen"] is True and lay["units"] == "mm" and lay["tail_radius"] is None
    assert [f["angle_deg"] for f in lay["fences"]] == [f["angle_deg"] for f in doc["fences"]]
    assert all(f["length"] >= f["required_length"] for f in lay["fences"])
    json.dumps(doc, allow_nan=False)


def _fences_from_dxf(doc):
    out = []
    for e in doc.modelspace().query("LWPOLYLINE[layer=='FENCES']"):
        p = np.array([v[:2] for v in e.get_points("xy")])
        d = p[1] - p[0]  # the face: from the mount to the free end
        out.append((math.degrees(math.atan2(-d[1], abs(d[0]))), float(np.hypot(*d)), p[0]))
    return out


def test_dxf_audits_reads_back_and_is_deterministic(quad_belt, tmp_path):
    path = tmp_path / "quad.dxf"
    lay = write_layout(quad_belt, path)
    data = path.read_bytes()
    assert layout_dxf_bytes(quad_belt, lay) == data  # same design, same bytes
    assert f"{datetime.date.today().year}-".encode() not in data  # no dates (a bare year can be a coordinate's digits)
    doc = ezdxf.readfile(path)
    assert doc.dxfversion >= "AC1024" and doc.header["$INSUNITS"] == 4
    auditor = doc.audit()
    assert not auditor.has_errors, [str(e) for e in auditor.errors]
    layers = {e.dxf.layer for e in doc.modelspace()}
    assert {"BELT", "FENCES", "TAILS", "PARTS", "DIMENSIONS"} <= layers
    js = layout_json(lay)
    got = _fences_from_dxf(doc)
    assert len(got) == len(js["fences"])
    for (angle, length, mount), f in zip(got, js["fences"]):
        assert angle == pytest.approx(abs(f["angle_deg"]), abs=1e-6)
        assert length == pytest.approx(f["length"], rel=1e-9)
        assert np.allclose(mount, f["mount"], atol=1e-6)
    tails = list(doc.modelspace().query("LWPOLYLINE[layer=='TAILS']"))
    assert len(tails) == len(js["fences"])
    for e, f in zip(tails, js["fences"]):
        (x0, y0, _, _, b), (x1, y1, *_), (x2, y2, *_) = e.get_points()  # the arc, then the straight guide
        chord = math.hypot(x1 - x0, y1 - y0)
        radius = chord * (1 + b * b) / (4 * abs(b))  # from the bulge
        assert radius == pytest.approx(f["tail"]["radius"], rel=1e-6)
        assert math.degrees(4 * math.atan(abs(b))) == pytest.approx(f["tail"]["turn_deg"], abs=1e-6)
        assert math.degrees(4 * math.atan(abs(b))) == pytest.approx(89.0 - abs(f["angle_deg"]), abs=1e-6)
        assert [x1, y1] == pytest.approx(f["tail"]["arc_end"], abs=1e-6)
        assert [x2, y2] == pytest.approx(f["tail"]["end"], abs=1e-6)
        assert math.hypot(x2 - x1, y2 - y1) == pytest.approx(4 * js["part_radius"], rel=1e-6)
    belt = [e for e in doc.modelspace().query("LINE[layer=='BELT']")]
    assert sorted(round(e.dxf.start.x, 6) for e in belt) == [0.0, round(js["belt_width"], 6)]
    linear = [d for d in doc.modelspace().query("DIMENSION") if d.dxf.dimtype & 7 in (0, 1)]
    assert linear  # every length dimension shows the length itself (DIMLFAC 1: one drawing unit, one mm)
    for d in linear:
        assert doc.dimstyles.get(d.dxf.dimstyle).dxf.dimlfac == 1.0
    widths = [d.get_measurement() for d in linear]
    assert any(w == pytest.approx(js["belt_width"]) for w in widths)
    texts = {t.dxf.text for d in linear for t in d.get_geometry_block().query("MTEXT TEXT")}
    assert any(f"{js['belt_width']:.2f}" in t for t in texts), texts


def test_dxf_renders_with_ink(quad_belt, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from ezdxf.addons.drawing import matplotlib as draw
    from PIL import Image

    path = tmp_path / "quad.dxf"
    write_layout(quad_belt, path)
    png = tmp_path / "quad.png"
    draw.qsave(ezdxf.readfile(path).modelspace(), str(png), dpi=60, bg="#FFFFFF")
    with Image.open(png) as im:
        rgb = np.asarray(im.convert("RGB"), dtype=int)
    ink = (rgb.sum(axis=2) < 600).mean()
    red = ((rgb[..., 0] > 180) & (rgb[..., 1] < 80) & (rgb[..., 2] < 80)).sum()  # FENCES are red
    assert 0.002 < ink < 0.5 and red > 20


def test_svg_is_to_scale_and_deterministic(quad_belt, tmp_path):
    lay = belt_layout(quad_belt)
    text = layout_svg_text(quad_belt, lay)
    assert text == layout_svg_text(quad_belt, belt_layout(quad_belt))
    for layer in ("BELT", "FENCES", "TAILS", "PARTS", "DIMENSIONS"):
        assert f'<g id="{layer}"' in text
    path = tmp_path / "quad.svg"
    write_layout(quad_belt, path, layout=lay)
    # read back with the part reader's SVG library: the first fence polygon, in mm, y flipped back
    import svgelements as se

    svg = se.SVG.parse(str(path))
    poly = next(e for e in svg.elements() if isinstance(e, se.Polygon))
    f = lay.fences[0]
    origin = np.array([svg.viewbox.x, svg.viewbox.y])
    pts = np.array([[p.x, p.y] for p in poly.points]) / (96 * 0.0393701) + origin  # svgelements' px per mm
    assert np.allclose(pts[0], [f.wall_end[0], -f.wall_end[1]], atol=1e-3)
    assert np.allclose(pts[1], [f.free_end[0], -f.free_end[1]], atol=1e-3)
    # every tail: an arc of the fence's radius from its free end to the arc's end, then the guide to its end
    paths = [e for e in svg.elements() if isinstance(e, se.Path)]
    assert len(paths) == len(lay.fences)
    for path_e, f in zip(paths, lay.fences):
        arc, line = [s for s in path_e.segments() if not isinstance(s, se.Move)]
        assert isinstance(arc, se.Arc) and isinstance(line, se.Line)
        for got, want in ((arc.start, f.tail[0]), (arc.end, f.tail[-2]), (line.end, f.tail[-1])):
            assert np.allclose(np.array([got.x, got.y]) / (96 * 0.0393701) + origin, [want[0], -want[1]], atol=1e-3)
        assert arc.rx / (96 * 0.0393701) == pytest.approx(f.tail_radius, rel=1e-4)


@needs_browser
def test_svg_opens_in_headless_chromium(quad_belt, tmp_path):
    from PIL import Image
    from playwright.sync_api import sync_playwright

    path = tmp_path / "quad.svg"
    write_layout(quad_belt, path)
    errors = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 800, "height": 1000})
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(path.as_uri(), wait_until="load")
            assert page.locator("g#FENCES polygon").count() == len(quad_belt.fences)
            box = page.locator("svg").bounding_box()
            assert box and box["width"] > 500 and box["height"] > 1000  # mm at 96 dpi: to scale
            shot = tmp_path / "shot.png"
            page.screenshot(path=str(shot))
        finally:
            browser.close()
    assert errors == []
    with Image.open(shot) as im:
        assert im.convert("L").getextrema()[0] < 100


def test_cli_design_layout_and_layout_command(tmp_path):
    runner = CliRunner()
    out, dxf, svg = tmp_path / "d.json", tmp_path / "d.dxf", tmp_path / "d.svg"
    rect = str(MODELS / "rectangle-2x1.json")
    r = runner.invoke(main, ["design", rect, "--belt-width", "100", "--layout", str(dxf)])
    assert r.exit_code == 1 and r.output.startswith("error: ") and r.output.count("\n") == 1
    assert "fence 1 (+70 deg, left) does not fit a 100 mm belt: the smallest belt width that works is" in r.output
    assert not dxf.exists()
    r = runner.invoke(main, ["design", rect, "--belt-width", "300", "--layout", str(dxf), "--json", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(out.read_text())
    assert doc["layout"]["belt_width"] == 300 and doc["layout"]["belt_width_chosen"] is False
    assert ezdxf.readfile(dxf).audit().has_errors is False
    r = runner.invoke(main, ["layout", str(out), "--out", str(svg)])
    assert r.exit_code == 0 and svg.read_text().startswith("<svg")
    assert "chosen: the least that fits" in r.output
    r = runner.invoke(main, ["layout", str(out), "--out", str(tmp_path / "x.png")])
    assert r.exit_code == 2
    bad = tmp_path / "infeasible.json"
    r = runner.invoke(main, ["design", str(MODELS / "triangle.json"), "--json", str(bad)])
    assert r.exit_code == 3
    r = runner.invoke(main, ["layout", str(bad), "--out", str(svg)])
    assert r.exit_code == 1 and "not feasible" in r.output


def test_report_layout_is_the_same_computation():
    from feeder_opt.layout import belt as new
    from feeder_opt.report import layout as old

    assert old.belt_layout is new.belt_layout and old.placed_outline is new.placed_outline


def test_layout_package_is_light():
    assert modules_loaded_by("feeder_opt.layout", {"ezdxf", "matplotlib", "svgelements", "click"}) == []


# ----------------------------------------------------------------- room to pass under the fence above


def _clearances(gammas, exit: str, part_name: str = "trapezoid.json"):
    """Per fence after the first: the least distance of the fence above (tail included) off its face, in radii."""
    from feeder_opt.simulate.scene import build_scene  # the scene reads the layout's points, no MuJoCo

    part = read_part(MODELS / part_name)
    scene = build_scene(part, gammas, 0.3, exit)
    out = []
    for f in range(1, len(gammas)):
        new = next(s for s in scene.segments if s.fence == f and not s.tail)
        t = np.subtract(new.p1, new.p0) / math.dist(new.p0, new.p1)
        n = new.side * np.array([-t[1], t[0]])  # toward the part
        above = [p for s in scene.segments if s.fence == f - 1 for p in (s.p0, s.p1)]
        out.append(min(float(np.dot(np.subtract(p, new.p0), n)) for p in above) / scene.radius)
    return out, scene


def test_a_shallow_fence_leaves_the_part_room_under_the_free_end_above_it():
    """Trapezoid, -68 then +20: the free end of fence 2 stood 1.79 radii off fence 3, less than the
    part's diameter, and 14 of 40 simulated parts were pinned between the two (README, simulation)."""
    got, scene = _clearances([70.0, -68.0, 20.0], "band")
    assert min(got) == pytest.approx(2.5, abs=1e-9)  # the free gap: diameter and clearance, exactly
    steep, _ = _clearances([70.0, -70.0], "band")
    assert steep[0] > 2.5  # a steep fence keeps the old spacing, one radius under the end above


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(20.0, 70.0), min_size=2, max_size=5), st.sampled_from(["band", "belt"]))
def test_every_fence_stands_a_free_gap_off_the_next_ones_face(angles, exit):
    gammas = [a if i % 2 == 0 else -a for i, a in enumerate(angles)]
    got, _ = _clearances(gammas, exit)
    assert min(got) >= 2.5 - 1e-9
