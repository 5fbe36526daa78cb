"""A design back from its saved JSON (``feeder-opt.design/1``), for ``report``, ``layout`` and ``simulate``.

The reader of the format :mod:`feeder_opt.io.design_json` writes.

The JSON holds the model, the fence angles and the part's outline: the part
is read again from its file (``part.source_path``, else ``part.source`` next to
the JSON file, else as given), checked against the saved summary, or, when
the file is gone, rebuilt from the saved outline; the fences are re-verified by
:func:`~feeder_opt.search.design_from_fences`. A saved infeasible design is
taken at its word (its ``reason``); a saved robustness result is restored as
it was written, not solved again.

Every problem is a :class:`~feeder_opt.errors.ModelFormatError` whose one-line
message names the file and the key.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace
from numbers import Real
from typing import NoReturn

from ..constants import tol
from ..errors import ModelFormatError, VerificationError
from ..geometry.polygon import check_symmetry_tol
from .cadparts import read_kwargs
from .design_json import DESIGN_SCHEMA
from .jsonin import json_type_name, read_json_file
from .parts import read_part
from .safe_text import has_surrogate
from ..search import FeederModel, Fence, design_from_fences
from ..search.design import FeederDesign

__all__ = ["load_design", "load_saved"]


class _Doc:
    """Typed access to the decoded JSON, with messages that name the file and the key."""

    def __init__(self, label: str, data):
        self.label = label
        self.data = data

    def fail(self, message: str) -> NoReturn:
        """Raise the one-line error about this file."""
        raise ModelFormatError(f"{self.label}: {message}")

    def get(self, obj, key: str, path: str, kinds, *, optional: bool = False, default=None):
        """``obj[key]`` if it is one of ``kinds`` (bool never counts as a number); ``path`` names it."""
        kinds = kinds if isinstance(kinds, tuple) else (kinds,)
        if not isinstance(obj, dict):
            self.fail(f"'{path.rsplit('.', 1)[0]}' must be an object, got {json_type_name(obj)}")
        if key not in obj:
            if optional:
                return default
            self.fail(f"missing key '{path}'")
        v = obj[key]
        if not isinstance(v, kinds) or (isinstance(v, bool) and bool not in kinds):
            self.fail(f"'{path}' must be {self._what(kinds)}, got {json_type_name(v)}")
        if isinstance(v, Real) and not isinstance(v, bool):
            _number(self, path, v)
        if isinstance(v, str) and has_surrogate(v):
            self.fail(f"'{path}' holds a lone UTF-16 surrogate, which is not text")
        return v

    @staticmethod
    def _what(kinds) -> str:
        names = {Real: "a number", str: "a string", list: "a list", dict: "an object", bool: "true or false",
                 int: "an integer", type(None): "null"}
        return " or ".join(names.get(k, k.__name__) for k in kinds)


def _number(doc: _Doc, path: str, v) -> float:
    """``v`` as a finite float, else the file's one-line error naming ``path``."""
    if not isinstance(v, Real) or isinstance(v, bool):
        doc.fail(f"'{path}' must be a number, got {json_type_name(v)}")
    try:
        x = float(v)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        doc.fail(f"'{path}' must be a finite number, got {str(v)[:20]}")
    return x


def _read(path: str) -> _Doc:
    data = read_json_file(path, "a design JSON file")
    doc = _Doc(path, data)
    if not isinstance(data, dict):
        doc.fail(f"a design file must hold a JSON object, got {json_type_name(data)}")
    schema = data.get("schema")
    if schema != DESIGN_SCHEMA:
        doc.fail(f"'schema' must be '{DESIGN_SCHEMA}', got {json.dumps(schema)[:40]}")
    return doc


def _model(doc: _Doc) -> FeederModel:
    m = doc.get(doc.data, "model", "model", dict)
    values = {name: doc.get(m, key, f"model.{key}", Real) for name, key in (
        ("friction", "friction"), ("angle_min", "angle_min_deg"), ("angle_max", "angle_max_deg"),
        ("angle_step", "angle_step_deg"))}
    exit_model = doc.get(m, "exit", "model.exit", str)
    max_fences = doc.get(m, "max_fences", "model.max_fences", int)
    made = {"outline_tol": float(doc.get(m, "outline_tol", "model.outline_tol", Real, optional=True, default=0.0)),
            "outline_com_radius": doc.get(m, "outline_com_radius", "model.outline_com_radius", (Real, type(None)),
                                          optional=True)}
    try:
        return FeederModel(exit=exit_model, max_fences=max_fences, **made,
                           **{k: float(v) for k, v in values.items()})
    except ValueError as e:
        doc.fail(f"model: {e}")


def _part_file(doc: _Doc, p: dict) -> str | None:
    """The part file: ``part.source_path`` (absolute), else ``part.source`` beside the JSON, else as given."""
    source = doc.get(p, "source", "part.source", (str, type(None)))
    absolute = doc.get(p, "source_path", "part.source_path", (str, type(None)), optional=True)
    candidates = [c for c in (absolute, source) if c and os.path.isabs(c)]
    if source and not os.path.isabs(source):
        candidates += [os.path.join(os.path.dirname(os.path.abspath(doc.label)), source), source]
    return next((c for c in candidates if os.path.isfile(c)), None)


def _saved_part(doc: _Doc, p: dict, sym: float):
    """The part rebuilt from the outline the JSON holds (``part.vertices``, ``holes``, ``com``), or None."""
    if "vertices" not in p:
        return None
    from ..geometry.polygon import make_part
    from .parts import part_from_dict

    data = {k: p[k] for k in ("vertices", "holes", "name", "units", "description") if k in p}
    if doc.get(p, "com_given", "part.com_given", bool, optional=True, default=False):
        data["com"] = doc.get(p, "com", "part.com", list)
    try:
        part = part_from_dict(data, source=f"{doc.label} (part)", symmetry_tol=sym)
    except (ModelFormatError, ValueError) as e:
        doc.fail(f"'part' cannot be rebuilt from its saved outline ({e})")
    return make_part(part.vertices, com=part.com if part.com_given else None, holes=part.holes, name=part.name,
                     units=part.units, source=None, description=part.description, symmetry_tol=sym)


def _part(doc: _Doc):
    """``(part, where)``: read again from its file, else rebuilt from the outline saved in the JSON."""
    p = doc.get(doc.data, "part", "part", dict)
    try:
        sym = check_symmetry_tol(doc.get(p, "symmetry_tol", "part.symmetry_tol", Real, optional=True))
    except ValueError as e:
        doc.fail(f"'part.symmetry_tol': {e}")
    options = doc.get(p, "read_options", "part.read_options", dict, optional=True)
    try:
        how = read_kwargs(options)
    except ModelFormatError as e:
        doc.fail(f"part.{e}".replace("part.'", "'part."))
    found = _part_file(doc, p)
    source = p.get("source")
    if found is None:
        part = _saved_part(doc, p, sym)
        if part is None:
            doc.fail("'part.source' is null, so the part cannot be read again (save the design from a part file)"
                     if source is None else f"part file '{source}' (part.source) not found")
        missing = "it has no part file" if source is None else f"the part file '{source}' was not found"
        return part, f"the part rebuilt from the outline saved in the JSON ({missing})"
    part = read_part(found, symmetry_tol=sym, **how)
    com = doc.get(p, "com", "part.com", list, optional=True)
    n = doc.get(p, "n_vertices", "part.n_vertices", int, optional=True)
    scale = float(part.geometry.radius)
    if (n is not None and n != len(part.vertices)) or (
            com is not None and (len(com) != 2 or any(not isinstance(c, Real) or abs(c - x) > tol.match_rel * max(1.0, scale)
                                                      for c, x in zip(com, part.com, strict=True)))):
        doc.fail(f"part file '{found}' no longer matches the saved design (vertices or centre of mass changed)")
    return part, f"the part read again from {found}"


def _stats(doc: _Doc) -> dict:
    s = doc.get(doc.data, "stats", "stats", dict, optional=True, default={})
    return {"states": int(doc.get(s, "states", "stats.states", int, optional=True, default=0)),
            "expanded": int(doc.get(s, "expanded", "stats.expanded", int, optional=True, default=0)),
            "seconds": float(doc.get(s, "seconds", "stats.seconds", Real, optional=True, default=0.0))}


def _fences(doc: _Doc) -> list[tuple[float, float | None]]:
    fences = doc.get(doc.data, "fences", "fences", list)
    out = []
    for i, f in enumerate(fences):
        path = f"fences[{i}]"
        angle = float(doc.get(f, "angle_deg", f"{path}.angle_deg", Real))
        side = doc.get(f, "side", f"{path}.side", str, optional=True)
        if side is not None and side != ("left" if angle > 0 else "right"):
            doc.fail(f"'{path}.side' is '{side}' but angle_deg {angle:g} is a {'left' if angle > 0 else 'right'} fence")
        margin = doc.get(f, "margin_deg", f"{path}.margin_deg", (Real, type(None)), optional=True)
        out.append((angle, None if margin is None else float(margin)))
    return out


def _robust(doc: _Doc, design):
    r = doc.get(doc.data, "robust", "robust", (dict, type(None)), optional=True)
    if r is None:
        return None
    from ..robust import RobustResult, Uncertainty

    g = lambda key, kinds, default=None: doc.get(r, key, f"robust.{key}", kinds, optional=True, default=default)  # noqa: E731
    fr = g("friction_range", (list, type(None)))
    try:
        top = g("max_angle_deg", (Real, type(None)))
        unc = Uncertainty(friction_range=tuple(fr) if fr else None, com_radius=float(g("com_radius", Real, 0.0)),
                          preference=g("preference", str, "margin"), max_angle=None if top is None else float(top))
    except (ValueError, TypeError) as e:
        doc.fail(f"robust: {e}")
    floats = lambda key: tuple(_number(doc, f"robust.{key}[{i}]", x) for i, x in enumerate(g(key, list, [])))  # noqa: E731
    margin, grid = g("margin_deg", (Real, type(None))), g("grid_margin_deg", (Real, type(None)))
    return RobustResult(
        status=doc.get(r, "status", "robust.status", str), design=design,
        margin_deg=None if margin is None else float(margin), grid_margin_deg=None if grid is None else float(grid),
        tolerances_deg=floats("tolerances_deg"), message=g("message", str, ""), solver=g("solver", str, ""),
        solver_stats=g("solver_stats", dict, {}), uncertainty=unc, grid_angles=floats("grid_angles_deg"),
        requirement=_requirement(g))


def _requirement(g) -> dict:
    """The robust search's ``--min-margin`` summary, kept only when its fields have their types."""
    need, k0 = g("min_margin_deg", (Real, type(None))), g("shortest_n_fences", (int, type(None)))
    k, extra = g("n_fences", (int, type(None))), g("extra_fences", (int, type(None)))
    if need is None or any(isinstance(v, bool) for v in (k0, k, extra)):
        return {}
    return {"min_margin_deg": float(need), "shortest_n_fences": k0, "n_fences": k, "extra_fences": extra}


def load_design(path):
    """Rebuild ``(design, robust_or_None)`` from a saved design JSON file.

    The part comes from ``part.source_path``, else ``part.source`` (beside the
    JSON file, else as given), else from the outline the JSON holds
    (``part.vertices``); :func:`load_saved` also says which.

    Parameters
    ----------
    path : str or os.PathLike
        The design JSON file.

    Returns
    -------
    design : FeederDesign
        The rebuilt design, re-verified.
    robust : RobustResult or None
        Its robustness result, when the file has one.

    Raises
    ------
    ModelFormatError
        Unreadable or malformed file, wrong schema, missing key, the part file
        missing (and no saved outline) or changed, or the saved fences no
        longer orient the part.
    InvalidPartError
        The part file no longer holds a valid part.
    """
    design, robust, _ = load_saved(path)
    return design, robust


def load_saved(path):
    """``(design, robust_or_None, where)``: :func:`load_design` plus one phrase on where the part came from.

    Parameters
    ----------
    path : str or os.PathLike
        The design JSON file.

    Returns
    -------
    design : FeederDesign
        The rebuilt design, re-verified.
    robust : RobustResult or None
        Its robustness result, when the file has one.
    where : str
        Where the part came from (its file, or the outline saved in the JSON).

    Raises
    ------
    ModelFormatError
        As :func:`load_design`.
    InvalidPartError
        As :func:`load_design`.
    """
    doc = _read(os.fspath(path))
    model = _model(doc)
    feasible = doc.get(doc.data, "feasible", "feasible", bool)
    fences = _fences(doc)
    part, where = _part(doc)
    stats = _stats(doc)
    if not feasible:
        reason = doc.get(doc.data, "reason", "reason", str, optional=True, default="")
        design = FeederDesign(part=part, model=model, feasible=False, reason=reason, **stats)
        return (*_checked(doc, design, _robust(doc, design)), where)
    if not fences:
        doc.fail("'fences' is empty but 'feasible' is true")
    try:
        design = design_from_fences(part, model, [a for a, _ in fences], **stats)
    except ValueError as e:
        doc.fail(f"fences: {e}")
    except VerificationError as e:  # the JSON was edited, or the model changed since it was saved
        detail = str(e).removeprefix(f"{part.label}: ")
        doc.fail(f"the saved fences no longer orient the part in {part.label} ({detail})")
    design = replace(design, fences=tuple(Fence(f.angle, m) for f, (_, m) in zip(design.fences, fences, strict=True)))
    return (*_checked(doc, design, _robust(doc, design)), where)


def _checked(doc: _Doc, design, robust):
    from .design_checks import check_saved

    check_saved(doc.label, design, robust)  # what the report prints as fact, in range
    return design, robust
