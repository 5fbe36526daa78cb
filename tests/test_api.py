"""The public API: every name in ``feeder_opt.__all__`` exists, is callable as documented and
returns the documented types; the public functions carry numpydoc Parameters and Returns.
"""

from __future__ import annotations

import importlib
import inspect
import re
import types

import numpy as np
import pytest

import feeder_opt as fo
from feeder_opt.layout import belt_layout, layout_json, write_layout

from helpers import MODELS, RECTANGLE

# The public API and the modules users call into: every function in their __all__.
DOCUMENTED = ["feeder_opt", "feeder_opt.analysis", "feeder_opt.arrays", "feeder_opt.batch", "feeder_opt.batch.alarm",
              "feeder_opt.batch.checkpoint", "feeder_opt.batch.dask_pool", "feeder_opt.batch.inputs",
              "feeder_opt.batch.jobs", "feeder_opt.batch.lifeline", "feeder_opt.batch.output", "feeder_opt.batch.pool",
              "feeder_opt.batch.records", "feeder_opt.batch.spool", "feeder_opt.cellkeys", "feeder_opt.cellsteps",
              "feeder_opt.cli", "feeder_opt.cli.analyze", "feeder_opt.cli.batch", "feeder_opt.cli.continuous",
              "feeder_opt.cli.design", "feeder_opt.cli.guard", "feeder_opt.cli.layout", "feeder_opt.cli.model_options",
              "feeder_opt.cli.options", "feeder_opt.cli.report", "feeder_opt.cli.simulate", "feeder_opt.configmap",
              "feeder_opt.configmap_sampled", "feeder_opt.constants", "feeder_opt.design_notes",
              "feeder_opt.design_one", "feeder_opt.errors", "feeder_opt.extras", "feeder_opt.geometry.angles",
              "feeder_opt.geometry.coords", "feeder_opt.geometry.outline", "feeder_opt.geometry.polygon",
              "feeder_opt.geometry.symmetry", "feeder_opt.io", "feeder_opt.io.atomic", "feeder_opt.io.cad",
              "feeder_opt.io.cadparts", "feeder_opt.io.design_checks", "feeder_opt.io.design_json",
              "feeder_opt.io.design_load", "feeder_opt.io.dxf", "feeder_opt.io.jsonin", "feeder_opt.io.jsonout",
              "feeder_opt.io.parts", "feeder_opt.io.safe_text", "feeder_opt.io.svg", "feeder_opt.layout",
              "feeder_opt.layout.belt", "feeder_opt.layout.dxf_out", "feeder_opt.layout.plan",
              "feeder_opt.layout.svg_out", "feeder_opt.mechanics", "feeder_opt.mechanics.exits",
              "feeder_opt.mechanics.fence_length", "feeder_opt.mechanics.push", "feeder_opt.mechanics.tolerance",
              "feeder_opt.mechanics.tolerance_bounds", "feeder_opt.mechanics.tolerance_uses", "feeder_opt.nofeeder",
              "feeder_opt.nofeeder_text", "feeder_opt.report", "feeder_opt.report.canvas",
              "feeder_opt.report.catalogue", "feeder_opt.report.context", "feeder_opt.report.figures",
              "feeder_opt.report.figures_feeder", "feeder_opt.report.figures_tree", "feeder_opt.report.histogram",
              "feeder_opt.report.html", "feeder_opt.report.layout", "feeder_opt.report.pdf", "feeder_opt.robust",
              "feeder_opt.robust_cells", "feeder_opt.robust_lp", "feeder_opt.robust_polytope",
              "feeder_opt.robust_search", "feeder_opt.robust_tables", "feeder_opt.robust_text", "feeder_opt.search",
              "feeder_opt.search.bfs", "feeder_opt.search.chain", "feeder_opt.search.chain_cells",
              "feeder_opt.search.chain_steps", "feeder_opt.search.continuous", "feeder_opt.search.deep",
              "feeder_opt.search.design", "feeder_opt.search.explored", "feeder_opt.search.graph",
              "feeder_opt.search.intervals", "feeder_opt.search.kernel", "feeder_opt.search.model",
              "feeder_opt.search.tables", "feeder_opt.search.verify", "feeder_opt.simulate",
              "feeder_opt.simulate.animation", "feeder_opt.simulate.feet", "feeder_opt.simulate.floor",
              "feeder_opt.simulate.floorkernel", "feeder_opt.simulate.predict", "feeder_opt.simulate.report",
              "feeder_opt.simulate.result", "feeder_opt.simulate.runner", "feeder_opt.simulate.scene",
              "feeder_opt.simulate.trial", "feeder_opt.textfmt", "feeder_opt.validate"]
NOT_YET: set[str] = set()  # public functions not yet held to the docstring check (none left)


def _public_functions() -> list:
    found: dict = {}
    for name in DOCUMENTED:
        module = importlib.import_module(name)
        for attr in module.__all__:
            obj = getattr(module, attr)
            if inspect.isfunction(obj) and attr not in NOT_YET:
                found.setdefault(f"{obj.__module__}.{obj.__name__}", obj)
            elif inspect.isclass(obj) and obj.__module__.startswith("feeder_opt."):
                for meth in _public_methods(obj):
                    found.setdefault(f"{meth.__module__}.{meth.__qualname__}", meth)
    return [found[k] for k in sorted(found)]


def _public_methods(cls) -> list:
    """The public methods ``cls`` itself defines (static and class methods too; not properties)."""
    out = []
    for name, raw in vars(cls).items():
        func = raw.__func__ if isinstance(raw, (staticmethod, classmethod)) else raw
        if not name.startswith("_") and inspect.isfunction(func):
            out.append(func)
    return out


def test_every_exported_name_exists_and_is_of_its_kind():
    assert len(fo.__all__) == len(set(fo.__all__))
    for name in fo.__all__:
        obj = getattr(fo, name)
        if name == "__version__":
            assert re.fullmatch(r"\d+\.\d+\.\d+", obj)
        elif isinstance(obj, type) and issubclass(obj, Exception):
            assert issubclass(obj, fo.FeederError), name
        elif name.isupper():
            assert obj is not None, name
        else:
            assert callable(obj) or isinstance(obj, fo.Tolerances), name
    assert fo.EXIT_MODELS == ("band", "belt", "fence")


def _documented_parameters(doc: str) -> set[str]:
    """Names in a numpydoc ``Parameters`` section (``a, b : type`` lines list several)."""
    m = re.search(r"^Parameters\n-{10}\n(.*?)(?:^\w[\w ]*\n-{3,}\n|\Z)", doc, re.S | re.M)
    assert m, "no Parameters section"
    names = set()
    for line in m.group(1).splitlines():
        if line and not line.startswith(" "):
            names.update(n.strip().lstrip("*") for n in line.split(":")[0].split(","))
    return names


@pytest.mark.parametrize("func", _public_functions(), ids=lambda f: f"{f.__module__}.{f.__qualname__}")
def test_public_functions_document_every_parameter_and_the_result(func):
    doc = inspect.getdoc(func)
    assert doc, func.__name__
    wanted = {p for p in inspect.signature(func).parameters if p not in ("self", "cls")}
    if wanted:
        assert wanted <= _documented_parameters(doc), sorted(wanted - _documented_parameters(doc))
    assert re.search(r"^(Returns|Yields)\n-{6,}\n", doc, re.M), "no Returns or Yields section"


@pytest.fixture(scope="module")
def rect() -> fo.Part:
    return fo.make_part(RECTANGLE, name="rect")


def test_part_from_make_part_and_read_part(rect):
    assert isinstance(rect, fo.Part) and len(rect.vertices) == 4
    read = fo.read_part(MODELS / "rectangle-2x1.json")
    assert isinstance(read, fo.Part) and len(read.vertices) == 4 and read.source.endswith("rectangle-2x1.json")


def test_mechanics_results(rect):
    pf = fo.push_function(rect, 1, 0.3)
    assert isinstance(pf, fo.PushFunction) and pf.side == 1 and len(pf.edges) == len(pf.eta)
    fl = fo.fence_length(rect, 45.0, 0.3)
    assert isinstance(fl, fo.FenceLength) and fl.push_distance > 0
    a = fo.analyze_part(rect, 0.3)
    assert isinstance(a, fo.PartAnalysis) and len(a.sides) == 2


def test_search_results(rect):
    model = fo.FeederModel(friction=0.3, exit="belt")
    d = fo.shortest_feeder(rect, model)
    assert isinstance(d, fo.FeederDesign) and d.feasible and d.n_fences == len(d.angles)
    assert all(isinstance(f, fo.Fence) for f in d.fences)
    assert len(fo.verify_design(rect, 0.3, "belt", d.angles)) == 1
    designs, capped = fo.shortest_feeders(rect, model, cap=3)
    assert isinstance(designs, list) and isinstance(capped, bool)
    assert designs and all(isinstance(x, fo.FeederDesign) and x.n_fences == d.n_fences for x in designs)


def test_design_many_is_loaded_on_first_use_and_yields_batch_results(rect):
    results = fo.design_many([rect], workers=1)
    assert isinstance(results, types.GeneratorType)
    (r,) = list(results)
    assert type(r).__name__ == "BatchResult" and r.status == "ok" and r.n_fences == 2


def test_layout_entry_points(rect, tmp_path):
    d = fo.shortest_feeder(rect, fo.FeederModel(exit="belt"))
    lay = belt_layout(d)
    assert lay.width > 0 and len(lay.fences) == d.n_fences
    assert layout_json(lay)["units"] == "mm"
    out = tmp_path / "rect.svg"
    assert write_layout(d, out, layout=lay) is lay and out.read_text().lstrip().startswith("<")


def test_tolerances_are_frozen():
    with pytest.raises(AttributeError):
        fo.tol.angle_deg = 1.0  # type: ignore[misc]
    assert np.isfinite(fo.tol.angle_deg)
