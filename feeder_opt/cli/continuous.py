"""``design --continuous``: the shortest feeder over the continuum of ``--angles`` (issue 12).

The search is :func:`feeder_opt.search.continuous.continuous_feeder`; this module adds
the option, the JSON fields (``"continuous"``, per-fence ``interval_deg``,
``"grid_n_fences"`` where the grid is longer) and the lines printed with the table.
"""

from __future__ import annotations

import click

__all__ = ["continuous_option", "run_continuous", "with_continuous", "continuous_lines"]


def continuous_option():
    """``--continuous``: fence magnitudes anywhere in ``--angles``, no grid (every exit model).

    Returns
    -------
    callable
        The click option decorator (parameter ``continuous``, a flag).
    """
    return click.option("--continuous", is_flag=True,
                        help="Fence angles anywhere in --angles, no grid: the shortest feeder over the continuum, "
                        "with each fence's interval (exact for every --exit; not with --outline-tol).")


def run_continuous(part, model, robust: bool):
    """``(design, result)``: the continuous search, or ``(infeasible design, None)``.

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model (its ``--angles`` range; the step is not used).
    robust : bool
        Whether ``--robust`` was given too (refused).

    Returns
    -------
    design : FeederDesign
        The max-margin design, or an infeasible one.
    result : ContinuousResult or None
        The classes and margin, or None without a feeder.

    Raises
    ------
    click.UsageError
        ``robust`` is set.
    """
    if robust:
        raise click.UsageError("--continuous already returns the max-margin angles; do not combine it with --robust")
    from ..search.continuous import ContinuousResult, continuous_feeder

    r = continuous_feeder(part, model)
    return (r.design, r) if isinstance(r, ContinuousResult) else (r, None)


def with_continuous(obj: dict, r) -> dict:
    """The design JSON with the continuous fields added (``r`` None: ``"continuous": true`` only).

    Parameters
    ----------
    obj : dict
        The design JSON (not changed).
    r : ContinuousResult or None
        The continuous result.

    Returns
    -------
    dict
        A new dict: ``obj`` with the fields of :func:`~feeder_opt.search.continuous.continuous_json`
        and, per fence, ``interval_deg`` and ``interval_open``.
    """
    if r is None:
        return obj | {"continuous": True}
    from ..search.continuous import continuous_json

    fences = []
    for fence, (lo, hi), ends in zip(obj["fences"], r.intervals, r.interval_open, strict=True):
        sign = 1.0 if fence["angle_deg"] > 0 else -1.0
        fences.append(fence | {"interval_deg": sorted([sign * float(lo), sign * float(hi)]),
                               "interval_open": [bool(e) for e in (ends if sign > 0 else ends[::-1])]})
    return obj | {"fences": fences} | continuous_json(r)


def continuous_lines(r) -> list[str]:
    """What the table does not show: the intervals, the margin, and the grid's length.

    Parameters
    ----------
    r : ContinuousResult
        The continuous result.

    Returns
    -------
    list of str
        Lines prefixed ``continuous:``.
    """
    from ..search.continuous import continuous_text

    return [f"continuous: {line}" for line in continuous_text(r)]
