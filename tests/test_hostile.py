"""Hostile input (issues 9 and 14): bad API calls, hostile part files, tampered designs, tiny and huge parts.

Each case ends in a documented FeederError subclass (the API) or one
``error: FILE: problem`` line with exit 1, or a usage error with exit 2 (the CLI),
quickly and without a traceback.
"""

from __future__ import annotations

import json
import math
import os
import stat
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from feeder_opt import (FeederModel, analyze_part, fence_length, make_part, push_function, read_part,
                        shortest_feeder, shortest_feeders, verify_design)
from feeder_opt.cli import main
from feeder_opt.errors import ArgumentTypeError, FeederError, InvalidArgumentError, InvalidPartError, ModelFormatError
from feeder_opt.io.jsonout import analysis_json
from feeder_opt.search.model import MAX_GRID_ANGLES

RECT = [[0, 0], [2, 0], [2, 1], [0, 1]]
PART = make_part(RECT, name="rect")


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def one_error_line(result, path=None) -> str:
    assert result.exit_code == 1, result.output
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: "), result.stderr
    assert "Traceback" not in result.stderr
    if path is not None:
        assert result.stderr.startswith(f"error: {path}: "), result.stderr
    return result.stderr


# ----------------------------------------------------------------------------- the API's edge
BAD_CALLS = [
    (FeederModel, {"friction": "0.3"}, ArgumentTypeError, "friction must be a real number, got str"),
    (FeederModel, {"friction": True}, ArgumentTypeError, "friction must be a real number, got bool"),
    (FeederModel, {"friction": None}, ArgumentTypeError, "friction must be a real number"),
    (FeederModel, {"friction": -1}, InvalidArgumentError, "friction must be a finite number >= 0"),
    (FeederModel, {"friction": 10**400}, InvalidArgumentError, "friction must be a finite number"),
    (FeederModel, {"max_fences": True}, ArgumentTypeError, "max_fences must be an integer >= 1, got True"),
    (FeederModel, {"max_fences": "5"}, ArgumentTypeError, "max_fences must be an integer"),
    (FeederModel, {"max_fences": 2.0}, ArgumentTypeError, "max_fences must be an integer"),
    (FeederModel, {"angle_min": "20"}, ArgumentTypeError, "angle_min must be a real number"),
    (FeederModel, {"angle_step": 5e-324}, InvalidArgumentError, "more than the 1001 allowed"),
    (FeederModel, {"angle_step": 0.01}, InvalidArgumentError, "has 5001 angles"),
    (FeederModel, {"exit": 3}, ArgumentTypeError, "exit must be a string"),
    (FeederModel, {"exit": "curved"}, InvalidArgumentError, "not a valid exit model"),
    (FeederModel, {"time_limit": "1"}, ArgumentTypeError, "time_limit must be a real number"),
    (make_part, {"vertices": "abc"}, ArgumentTypeError, "must be a sequence of"),
    (make_part, {"vertices": None}, ArgumentTypeError, "must be a sequence of"),
    (make_part, {"vertices": 5}, InvalidPartError, "must be a list of"),
    (make_part, {"vertices": [[0, 0], [1, "a"], [1, 1]]}, ArgumentTypeError, "coordinates must be real numbers"),
    (make_part, {"vertices": [[0, 0], ["1", "0"], [1, 1]]}, ArgumentTypeError, "coordinates must be real numbers"),
    (make_part, {"vertices": [[0, 0], [True, 0], [1, 1]]}, ArgumentTypeError, "true/false"),
    (make_part, {"vertices": np.array([[0, 0], [1, 0], [1, 1]], dtype=bool)}, ArgumentTypeError, "true/false"),
    (make_part, {"vertices": [[0, 0], [1, 0, 3], [1, 1]]}, InvalidPartError, "pairs"),
    (make_part, {"vertices": [[0, 0], [10**400, 0], [1, 1]]}, InvalidPartError, "too large for a floating-point"),
    (make_part, {"vertices": RECT, "name": 5}, ArgumentTypeError, "name must be a string, got int"),
    (make_part, {"vertices": RECT, "units": None}, ArgumentTypeError, "units must be a string"),
    (make_part, {"vertices": RECT, "source": 3}, ArgumentTypeError, "source must be a string"),
    (make_part, {"vertices": RECT, "name": "\ud800"}, InvalidArgumentError, "lone UTF-16 surrogate"),
    (make_part, {"vertices": RECT, "symmetry_tol": "1e-5"}, ArgumentTypeError, "symmetry_tol must be a real"),
    (make_part, {"vertices": RECT, "symmetry_tol": 0.5}, InvalidArgumentError, "symmetry tolerance must be in"),
    (make_part, {"vertices": RECT, "com": "ab"}, ArgumentTypeError, "com must be a sequence"),
    (make_part, {"vertices": RECT, "com": [1]}, InvalidPartError, "com must be a pair"),
    (read_part, {"path": None}, ArgumentTypeError, "path must be a path"),
    (read_part, {"path": 5}, ArgumentTypeError, "path must be a path"),
    (read_part, {"path": b"x.json"}, ArgumentTypeError, "path must be a path"),
    (read_part, {"path": ""}, InvalidArgumentError, "non-empty path"),
    (read_part, {"path": "a\0b.json"}, InvalidArgumentError, "without NUL"),
    (push_function, {"part": PART, "side": 0, "mu": 0.3}, InvalidArgumentError, "side must be"),
    (push_function, {"part": PART, "side": True, "mu": 0.3}, ArgumentTypeError, "side must be an integer"),
    (push_function, {"part": PART, "side": 1, "mu": "0.3"}, ArgumentTypeError, "friction must be a real"),
    (push_function, {"part": RECT, "side": 1, "mu": 0.3}, ArgumentTypeError, "part must be a Part"),
    (analyze_part, {"part": "rect.json", "mu": 0.3}, ArgumentTypeError, "part must be a Part"),
    (analyze_part, {"part": PART, "mu": True}, ArgumentTypeError, "friction must be a real"),
    (analyze_part, {"part": PART, "mu": 0.3, "fence_angle": "45"}, ArgumentTypeError, "fence_angle"),
    (analyze_part, {"part": PART, "mu": 0.3, "margin_deg": math.inf}, InvalidArgumentError, "margin_deg"),
    (fence_length, {"part": PART, "gamma": "45", "mu": 0.3}, ArgumentTypeError, "gamma must be a real"),
    (fence_length, {"part": PART, "gamma": 95, "mu": 0.3}, InvalidArgumentError, "0 < |gamma| < 90"),
    (fence_length, {"part": PART, "gamma": 10, "mu": 0.5}, InvalidArgumentError, "jams"),
    (shortest_feeder, {"part": None}, ArgumentTypeError, "part must be a Part"),
    (shortest_feeder, {"part": PART, "model": {"friction": 0.3}}, ArgumentTypeError, "model must be a FeederModel"),
    (shortest_feeders, {"part": PART, "cap": 0}, InvalidArgumentError, "cap must be an integer >= 1"),
    (shortest_feeders, {"part": PART, "cap": True}, ArgumentTypeError, "cap must be an integer"),
    (verify_design, {"part": PART, "mu": 0.3, "exit": "band", "fences": []}, InvalidArgumentError,
     "at least one fence"),
    (verify_design, {"part": PART, "mu": 0.3, "exit": "band", "fences": "70"}, ArgumentTypeError, "sequence"),
    (verify_design, {"part": PART, "mu": 0.3, "exit": "band", "fences": 70}, ArgumentTypeError, "sequence"),
    (verify_design, {"part": PART, "mu": 0.3, "exit": "band", "fences": ["70"]}, ArgumentTypeError,
     r"fences\[0\] must be a real"),
    (verify_design, {"part": PART, "mu": 0.3, "exit": "band", "fences": [70, 70]}, InvalidArgumentError,
     "must alternate"),
    (verify_design, {"part": PART, "mu": 0.3, "exit": "nope", "fences": [70]}, InvalidArgumentError, "exit model"),
    (verify_design, {"part": PART, "mu": 0.3, "exit": "band", "fences": [70], "n_samples": 1.5},
     ArgumentTypeError, "n_samples"),
]


@pytest.mark.parametrize(("fun", "kwargs", "error", "match"), BAD_CALLS,
                         ids=[f"{f.__name__}-{i}" for i, (f, *_) in enumerate(BAD_CALLS)])
def test_bad_api_calls_raise_documented_errors(fun, kwargs, error, match):
    with pytest.raises(error, match=match) as info:
        fun(**kwargs)
    assert isinstance(info.value, FeederError)
    assert isinstance(info.value, (ValueError, TypeError))  # still what plain Python code expects


@pytest.mark.parametrize("mu", [np.float32(0.25), np.float64(0.3), np.int64(0), Fraction(3, 10), 0, 1])
def test_numbers_of_any_real_type_are_accepted(mu):
    model = FeederModel(friction=mu, max_fences=np.int64(8), angle_min=np.int32(30), angle_step=np.float16(5))
    assert type(model.friction) is float and type(model.max_fences) is int and type(model.angle_min) is float
    json.dumps(model.to_json())  # plain numbers, so the design JSON can be written
    assert push_function(PART, np.int8(1), mu).n_stable >= 1
    part = make_part(np.array(RECT, dtype=np.float32), symmetry_tol=np.float64(1e-9))
    assert part.symmetry == 2


# ----------------------------------------------------------------------------- part files
def _part_file(tmp_path: Path, text: str, name: str = "p.json") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(("text", "match"), [
    ('{"vertices": [[0, 0], [1%s, 0], [1, 1]]}' % ("0" * 400), "too large for a floating-point number"),
    ('{"vertices": [[0, 0], [1%s, 0], [1, 1]]}' % ("0" * 5000), "not valid JSON for feeder-opt"),
    ('{"vertices": [[0, 0], [1e308, 0], [1e308, 1e308], [0, 1e308]]}', "integrals overflow floating point"),
    ('{"vertices": [[0, 0], [1000, 0], [1000, 1e-9], [0, 1e-9]]}', "outline is too thin"),
    ('{"vertices": [[0, 0], [1e-200, 0], [0, 1e-200]]}', "integrals underflow floating point"),
    ('{"name": "\\ud800", "vertices": [[0, 0], [2, 0], [2, 1], [0, 1]]}', "lone UTF-16 surrogate"),
    ('{"units": "mm\\u001b[31m", "vertices": [[0, 0], [2, 0], [2, 1], [0, 1]]}', "'units' must be a unit name"),
    ('{"units": "%s", "vertices": [[0, 0], [2, 0], [2, 1], [0, 1]]}' % ("m" * 100), "'units' must be a unit"),
])
def test_hostile_part_files_are_one_line_errors(tmp_path, text, match):
    path = _part_file(tmp_path, text)
    for cmd in ("analyze", "design"):
        assert match in one_error_line(invoke(cmd, path), path)


def test_a_fifo_as_a_part_does_not_hang(tmp_path):
    fifo = tmp_path / "part.json"
    os.mkfifo(fifo)  # nobody ever writes to it: reading it would block for ever
    assert "not a regular file" in one_error_line(invoke("analyze", fifo), fifo)
    with pytest.raises(ModelFormatError, match="not a regular file"):
        read_part(fifo)


@pytest.mark.skipif(os.geteuid() != 0, reason="mknod of a character device needs root")
def test_a_device_as_a_part_is_refused(tmp_path):
    zero = tmp_path / "zero.json"
    os.mknod(zero, 0o666 | stat.S_IFCHR, os.makedev(1, 5))  # /dev/zero: endless
    assert "not a regular file" in one_error_line(invoke("design", zero), zero)


def test_an_oversized_part_file_is_refused_before_it_is_read(tmp_path, monkeypatch):
    from feeder_opt.io import jsonin

    monkeypatch.setattr(jsonin, "MAX_INPUT_BYTES", 1000)
    path = _part_file(tmp_path, json.dumps({"vertices": RECT, "description": "x" * 2000}))
    with pytest.raises(ModelFormatError, match="larger than the 1000 bytes"):
        read_part(path)


@pytest.mark.parametrize("args", [["--angle-step", "0.01"], ["--angle-step", "5e-324"], ["--angle-step", "1e-9"],
                                  ["--angles", "20:89", "--angle-step", "0.0001"]])
def test_too_fine_angle_grids_are_usage_errors(tmp_path, args):
    path = _part_file(tmp_path, json.dumps({"vertices": RECT}))
    for cmd in ("design", "batch"):
        result = invoke(cmd, path, *args)
        assert result.exit_code == 2, result.output
        assert f"more than the {MAX_GRID_ANGLES} allowed" in result.stderr


@pytest.mark.parametrize("args", [["--angles", "30.2:30.5", "--angle-step", "1"],
                                  ["--angles", "30:30", "--angle-step", "89"],
                                  ["--angles", "10:10.5", "--angle-step", "2", "--friction", "0.5"]])
def test_ranges_narrower_than_a_step_are_answered(tmp_path, args):
    path = _part_file(tmp_path, json.dumps({"vertices": RECT}))
    result = invoke("design", path, *args, "--exit", "fence")
    assert result.exit_code in (0, 3), result.output
    assert "Traceback" not in result.stderr


def test_a_100000_vertex_part_is_analysed_in_bounded_time(tmp_path):
    t = np.linspace(0, 2 * np.pi, 100_000, endpoint=False)
    xy = np.c_[10 * np.cos(t) + 0.3 * np.cos(3 * t) + 0.2 * np.sin(2 * t), 7 * np.sin(t)]
    path = _part_file(tmp_path, json.dumps({"vertices": xy.tolist()}))
    result = invoke("analyze", path, "--json", tmp_path / "a.json")
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "a.json").read_text())["part"]["n_hull_vertices"] > 90_000


# ----------------------------------------------------------------------------- tiny parts
@given(st.floats(min_value=-95, max_value=95))
def test_json_coordinates_keep_the_shape_of_a_part_at_any_scale(exponent):
    scale = 10.0 ** exponent
    quad = np.array([[0, 0], [5, 0], [4, 2], [1, 3]], dtype=float) * scale
    part = make_part(quad)
    doc = analysis_json(analyze_part(part, 0.3))
    got = np.array(doc["hull"]["vertices"])
    assert np.allclose(got, part.hull, rtol=0, atol=1e-8 * part.geometry.radius)
    assert len({tuple(v) for v in got.tolist()}) == len(part.hull)  # no two vertices rounded together
    assert np.allclose(doc["part"]["com"], part.com, rtol=0, atol=1e-8 * part.geometry.radius)


# ----------------------------------------------------------------------------- tampered designs
@pytest.fixture
def saved(tmp_path):
    part = _part_file(tmp_path, json.dumps({"name": "rect", "vertices": RECT}), "rect.json")
    design = tmp_path / "d.json"
    assert invoke("design", part, "--json", design, "--robust").exit_code == 0
    return design


def _tamper(path: Path, change) -> Path:
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))
    return path


TAMPERED = [
    ("margin-negative", lambda d: d["robust"].update(margin_deg=-5), "'robust.margin_deg' must be in [0, 90)"),
    ("margin-huge", lambda d: d["robust"].update(margin_deg=1e300), "'robust.margin_deg' must be in [0, 90)"),
    ("margin-bigint", lambda d: d["robust"].update(margin_deg=10**400), "'robust.margin_deg' must be a finite"),
    ("margin-string", lambda d: d["robust"].update(margin_deg="5"), "'robust.margin_deg' must be a number or null"),
    ("grid-margin", lambda d: d["robust"].update(grid_margin_deg=-500), "'robust.grid_margin_deg' must be in"),
    ("tolerance", lambda d: d["robust"].update(tolerances_deg=[400] * len(d["fences"])), "tolerances_deg[0]"),
    ("tolerance-type", lambda d: d["robust"].update(tolerances_deg=["a"]), "'robust.tolerances_deg[0]' must be a"),
    ("tolerance-count", lambda d: d["robust"].update(tolerances_deg=[1.0] * 9), "has 9 values for"),
    ("com-radius", lambda d: d["robust"].update(com_radius=1e9), "'robust.com_radius' must be in"),
    ("status", lambda d: d["robust"].update(status="optimal\x1b[2J"), "'robust.status' must be a short word"),
    ("states", lambda d: d["stats"].update(states=10**400), "'stats.states' must be a finite number"),
    ("states-big", lambda d: d["stats"].update(states=10**15), "'stats.states' must be in"),
    ("states-negative", lambda d: d["stats"].update(states=-1), "'stats.states' must be in"),
    ("seconds", lambda d: d["stats"].update(seconds=1e300), "'stats.seconds' must be in"),
    ("seconds-type", lambda d: d["stats"].update(seconds=[1]), "'stats.seconds' must be a number"),
    ("max-fences", lambda d: d["model"].update(max_fences=10**7), "'model.max_fences' must be in"),
    ("fence-margin", lambda d: d["fences"][0].update(margin_deg=-1), "'fences[0].margin_deg' must be in"),
    ("surrogate", lambda d: d["robust"].update(message="\ud800"), "lone UTF-16 surrogate"),
]


@pytest.mark.parametrize(("change", "match"), [t[1:] for t in TAMPERED], ids=[t[0] for t in TAMPERED])
def test_report_refuses_tampered_designs(saved, tmp_path, change, match):
    _tamper(saved, change)
    out = tmp_path / "r.html"
    assert match in one_error_line(invoke("report", saved, "--out", out), saved)
    assert not out.exists()
