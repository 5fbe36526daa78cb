"""JSON out: the ``part`` object, the analysis document, atomic writes.

Angles are in [0, 360) and rounded to :data:`ANGLE_DECIMALS` decimals;
lengths to :data:`LENGTH_DECIMALS`. Fields are only ever added, never renamed.

Examples
--------
>>> from feeder_opt.geometry.polygon import make_part
>>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]], name="rect")
>>> part_json(rect, 0.6)["stable_edges_deg"]
{'left': [90.0, 270.0], 'right': [90.0, 270.0]}
>>> angle_out(359.9999999999999), angle_out(-90.0)
(0.0, 270.0)
"""

from __future__ import annotations

import json
import math
import os

from ..geometry.angles import wrap360
from ..geometry.polygon import Part
from ..mechanics.push import push_function
from .atomic import write_bytes_atomic, write_stdout

__all__ = [
    "ANALYSIS_SCHEMA",
    "ANGLE_DECIMALS",
    "LENGTH_DECIMALS",
    "analysis_json",
    "angle_out",
    "dumps",
    "length_out",
    "size_out",
    "part_json",
    "part_shape_json",
    "write_bytes_atomic",
    "write_json_atomic",
]

ANALYSIS_SCHEMA = "feeder-opt.analysis/1"
ANGLE_DECIMALS = 9
LENGTH_DECIMALS = 9


def angle_out(a: float) -> float:
    """An angle for JSON: wrapped into [0, 360) *after* rounding, no ``-0.0``.

    Parameters
    ----------
    a : float
        An angle in degrees.

    Returns
    -------
    float
        The angle in ``[0, 360)``, rounded to :data:`ANGLE_DECIMALS` decimals.
    """
    r = round(float(wrap360(float(a))), ANGLE_DECIMALS) + 0.0
    return 0.0 if r >= 360.0 else r


def length_out(x: float) -> float:
    """A length (or other real) for JSON, rounded, no ``-0.0``.

    Parameters
    ----------
    x : float
        A length in part units (or another real).

    Returns
    -------
    float
        ``x`` rounded to :data:`LENGTH_DECIMALS` decimals.
    """
    return round(float(x), LENGTH_DECIMALS) + 0.0


def size_out(x: float, size: float) -> float:
    """A coordinate or length of a part ``size`` across, rounded *relative* to that size.

    :data:`LENGTH_DECIMALS` decimals for parts of size 1 and more, more for
    smaller ones, so a part scaled by 1e-12 keeps its shape in the JSON.

    Parameters
    ----------
    x : float
        The coordinate or length, in part units.
    size : float
        The part's size (its hull radius), in part units.

    Returns
    -------
    float
        ``x`` rounded, no ``-0.0``.

    Examples
    --------
    >>> size_out(1.23456789012e-12, 2e-12), size_out(12.3456789012345, 20.0)
    (1.23456789e-12, 12.345678901)
    """
    extra = max(0, -math.floor(math.log10(size))) if size > 0 and math.isfinite(size) else 0
    return round(float(x), LENGTH_DECIMALS + extra) + 0.0


def _angles(values) -> list:
    return sorted(angle_out(a) for a in values)


def _part_object(part: Part, left_deg, right_deg) -> dict:
    return {
        "name": part.name,
        "source": part.source,
        "units": part.units,
        "n_vertices": int(len(part.vertices)),
        "n_hull_vertices": int(len(part.hull)),
        "com": [size_out(c, part.geometry.radius) for c in part.com],
        "symmetry": int(part.symmetry),
        "stable_edges_deg": {"left": _angles(left_deg), "right": _angles(right_deg)},
        "part_symmetry": int(part.part_symmetry),
        "com_given": bool(part.com_given),
        "symmetry_tol": float(part.symmetry_tol),
        **part_shape_json(part),
    }


def part_shape_json(part: Part) -> dict:
    """The fields that let a saved design find or rebuild its part (added to the contract).

    ``source_path`` is ``source`` made absolute when the JSON is written (null
    without a file); ``vertices`` (the outline as the tool holds it:
    counter-clockwise, duplicates dropped), ``holes`` and ``description`` are
    written at full precision, so :func:`~feeder_opt.geometry.polygon.make_part`
    rebuilds the same part from them when the file is gone.

    Parameters
    ----------
    part : Part
        The part.

    Returns
    -------
    dict
        ``source_path``, ``description``, ``vertices``, ``holes`` (part units) and, when the
        part was read with options, ``read_options``.
    """
    return {
        "source_path": None if part.source is None else os.path.abspath(part.source),
        "description": part.description,
        "vertices": [[float(x) + 0.0, float(y) + 0.0] for x, y in part.vertices],
        "holes": [[[float(x) + 0.0, float(y) + 0.0] for x, y in h] for h in part.holes],
        **({"read_options": dict(part.read_options)} if part.read_options else {}),
    }


def part_json(part: Part, mu: float) -> dict:
    """The design JSON's ``part`` object for ``part`` under fence friction ``mu``.

    Adds ``part_symmetry`` (``s'``), ``com_given`` and ``symmetry_tol`` (the
    tolerance the symmetry was found with) to the contract's fields.

    Parameters
    ----------
    part : Part
        The part.
    mu : float
        Fence friction (it decides the stable edges listed).

    Returns
    -------
    dict
        The ``part`` object: name, units, centre of mass, symmetry, stable edge normals per side
        in degrees and the fields of :func:`part_shape_json`.
    """
    left = push_function(part, +1, mu).stable_edges_deg()
    right = push_function(part, -1, mu).stable_edges_deg()
    return _part_object(part, left, right)


def _fence_length_json(fl, units: str):
    if fl is None:
        return None
    bounded = math.isfinite(fl.push_distance)
    return {
        "angle_deg": length_out(fl.gamma_deg),
        "margin_deg": length_out(fl.margin_deg),
        "bounded": bounded,
        "push_distance": length_out(fl.push_distance) if bounded else None,
        "belt_travel": length_out(fl.belt_travel) if bounded else None,
        "units": units,
        "worst_start_deg": angle_out(fl.worst_start_deg),
    }


def _side_json(sa) -> dict:
    return {
        "tumbles": sa.tumbles,
        "stable_edges": [
            {"edge_normal_deg": angle_out(e), "hull_edge": h, "clean_exit_min_angle_deg": length_out(c)}
            for e, h, c in zip(sa.stable_edges_deg, sa.hull_edges, sa.clean_exit_deg, strict=True)
        ],
    }


def analysis_json(analysis) -> dict:
    """The ``analyze --json`` document (schema ``feeder-opt.analysis/1``) of a :class:`~feeder_opt.analysis.PartAnalysis`.

    Parameters
    ----------
    analysis : PartAnalysis
        The result of :func:`~feeder_opt.analysis.analyze_part`.

    Returns
    -------
    dict
        The document, ready for :func:`dumps` (angles in degrees, lengths in part units).
    """
    a = analysis
    part = a.part
    g = part.geometry
    return {
        "schema": ANALYSIS_SCHEMA,
        "part": _part_object(part, a.left.stable_edges_deg, a.right.stable_edges_deg),
        "friction": float(a.mu),
        "breakpoints_deg": {"left": _angles(a.left.breakpoints_deg), "right": _angles(a.right.breakpoints_deg)},
        "friction_angle_deg": length_out(a.friction_angle_deg),
        "hull": {
            "vertices": [[size_out(x, g.radius), size_out(y, g.radius)] for x, y in part.hull],
            "radius": size_out(g.radius, g.radius),
        },
        "tumbles": {"left": a.left.tumbles, "right": a.right.tumbles},
        "sides": {"left": _side_json(a.left), "right": _side_json(a.right)},
        "knife_edges": [
            {"side": "left" if k.side > 0 else "right", "hull_edge": k.hull_edge, "vertex": k.vertex,
             "margin_deg": length_out(k.margin_deg), "message": k.message}
            for k in a.knife_edges
        ],
        "fence_length": {
            "left": _fence_length_json(a.left.fence_length, part.units),
            "right": _fence_length_json(a.right.fence_length, part.units),
        },
        "warnings": list(a.warnings),
    }


def dumps(obj) -> str:
    """The JSON text feeder-opt writes: indented, no NaN or Infinity, one trailing newline.

    Parameters
    ----------
    obj : object
        A JSON-able value (dicts, lists, str, finite numbers, bool, None).

    Returns
    -------
    str
        The JSON text.

    Raises
    ------
    ValueError
        ``obj`` holds a NaN or infinity.
    """
    return json.dumps(obj, indent=2, allow_nan=False) + "\n"


def write_json_atomic(path_or_dash, obj) -> None:
    """Write ``obj`` as JSON to a file, or to stdout for ``"-"``.

    A file is written to a temporary file in the same directory and moved
    into place with :func:`os.replace`, so it is either the old file or the
    whole new one, never half-written (devices, FIFOs and links: see
    :func:`~feeder_opt.io.atomic.write_bytes_atomic`).

    Parameters
    ----------
    path_or_dash : str or os.PathLike
        The output file, or ``"-"`` for stdout.
    obj : object
        A JSON-able value.

    Returns
    -------
    None
        The file (or stdout) holds the JSON text of :func:`dumps`.

    Raises
    ------
    OutputError
        The file cannot be written (names the file and the reason).
    ValueError
        ``obj`` holds a NaN or infinity (nothing is written).
    """
    text = dumps(obj)  # serialise first: a bad object writes nothing
    target = os.fspath(path_or_dash)
    if target == "-":
        write_stdout(text)
        return
    write_text_atomic(target, text)


def write_text_atomic(target: str, text: str) -> None:
    """Write ``text`` (UTF-8) safely to ``target``: see :func:`~feeder_opt.io.atomic.write_bytes_atomic`.

    Parameters
    ----------
    target : str
        The output file.
    text : str
        The whole content.

    Returns
    -------
    None
        ``target`` holds ``text`` (or its old content, if writing failed).

    Raises
    ------
    OutputError
        The file cannot be written.
    """
    write_bytes_atomic(target, text.encode("utf-8"))

