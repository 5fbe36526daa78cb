"""Independent checks of a fence sequence: exact edge sets and dense simulation.

:func:`edge_sets` follows docs/model.md section 4 literally (explicit sets of
stable edges, no arcs, no symmetry classes); :func:`verify_design` pushes a
dense set of orientations through the fences, sampling every exit band, and
is what every printed design must pass.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from ..constants import tol
from ..errors import InvalidArgumentError, VerificationError
from ..geometry.angles import wrap180
from ..geometry.polygon import Part
from ..mechanics.exits import clean_exit, next_contact_arc
from ..mechanics.push import push_function

__all__ = ["edge_sets", "verify_design", "classes_of"]


def _pfs(part: Part, mu: float):
    return {s: push_function(part, s, mu) for s in (1, -1)}


def classes_of(pf, edges) -> set[int]:
    """Symmetry classes (``index mod K'``) of basin indices.

    Parameters
    ----------
    pf : PushFunction
        The push function the indices refer to.
    edges : iterable of int
        Basin indices (lifted).

    Returns
    -------
    set of int
        The classes.
    """
    return {int(e) % pf.n_classes for e in edges}


def _check_sequence(fences, mu: float) -> None:
    from ..mechanics.push import jams

    for a, b in pairwise(fences):
        if (a > 0) == (b > 0):
            raise InvalidArgumentError(f"fence sides must alternate, got {a:g} then {b:g}")
    for g in fences:
        if not 0 < abs(g) < 90 or jams(g, mu):
            raise InvalidArgumentError(f"fence angle {g:g} is not usable (0 < |gamma| < 90, no jam at mu={mu:g})")


def edge_sets(part: Part, mu: float, exit: str, fences, *, assume_clean: bool = False) -> list[list[int]]:
    """``S_1 .. S_k`` as sorted basin indices of each fence's side.

    An unclean ``band`` exit (docs/model.md section 3) sends the part anywhere:
    the next set is every stable edge of the next side (``assume_clean``: it
    leaves in its band as a clean exit does, the uncertified model).

    Parameters
    ----------
    part : Part
        The part.
    mu : float
        Fence friction.
    exit : {"band", "belt", "fence"}
        The exit model.
    fences : sequence of float
        Signed fence angles in degrees, in belt order.
    assume_clean : bool
        Treat every ``band`` exit as clean.

    Returns
    -------
    list of list of int
        For each fence, the sorted basin indices of its side's push function the part may rest on.
    """
    fences = [float(g) for g in fences]
    _check_sequence(fences, mu)
    pfs = _pfs(part, mu)
    current = list(range(pfs[1 if fences[0] > 0 else -1].n_stable))
    out = [current]
    for g, g_next in pairwise(fences):
        current = edge_set_step(part, pfs, exit, g, g_next, current, assume_clean=assume_clean)
        out.append(current)
    return out


def edge_set_step(part: Part, pfs, exit: str, g: float, g_next: float, current, *,
                  assume_clean: bool = False) -> list[int]:
    """One step of :func:`edge_sets`: ``S_{i+1}`` from ``S_i`` (basin indices) through fences ``g, g_next``.

    Parameters
    ----------
    part : Part
        The part.
    pfs : mapping of int to PushFunction
        Push functions by side (``1``, ``-1``).
    exit : {"band", "belt", "fence"}
        The exit model.
    g, g_next : float
        This fence's and the next fence's angles in degrees.
    current : list of int
        Basin indices the part may rest in on fence ``g``.
    assume_clean : bool, optional
        True skips the clean-exit test of ``band`` (the caller has checked it).

    Returns
    -------
    list of int
        Basin indices it may rest in on fence ``g_next`` (sorted; empty if ``current`` is).
    """
    pf, pf_next = pfs[1 if g > 0 else -1], pfs[1 if g_next > 0 else -1]
    if not current or pf_next.tumbles:
        return []
    if exit == "band" and not assume_clean and not clean_exit(part, pf, g)[current].all():
        return list(range(pf_next.n_stable))
    eta = pf.eta_lifted(np.array(current))
    lo, hi = next_contact_arc(eta, g, g_next, exit)
    spread = pf.exit_spread(np.array(current))  # 0 for the part as drawn
    a, b = pf_next.index(lo - spread)[0], pf_next.index(hi + spread)[1]
    K = pf_next.n_stable
    return sorted({int(x) % K for s, e in zip(a, b, strict=True) for x in range(int(s), int(e) + 1)})


def _edges_hit(lo, hi, K: int) -> set[int]:
    """Basin indices (mod K) of every sample's resting edge(s)."""
    return set(np.unique(np.concatenate([lo, hi]) % K).tolist())


def _sample_arc(pf_next, lo: float, hi: float, n: int) -> np.ndarray:
    """Dense samples of the closed arc [lo, hi], with both sides of every breakpoint in it."""
    pts = [np.linspace(lo, hi, n)]
    if hi > lo:
        crit = pf_next.critical_points()
        base = pf_next.bp[0]
        turns = np.arange(np.floor((lo - base) / 360.0) - 1, np.floor((hi - base) / 360.0) + 2)
        bps = (crit[None, :] + 360.0 * turns[:, None]).ravel()
        bps = bps[(bps >= lo) & (bps <= hi)]
        pts.append(np.concatenate([bps, bps - tol.probe_deg, bps + tol.probe_deg]).clip(lo, hi))
    return np.concatenate(pts)


def verify_design(part: Part, mu: float, exit: str, fences, *, n_samples: int = 7200,
                  band_samples: int = 64, period: float | None = None, period_tol: float = tol.period_deg,
                  assume_clean: bool = False) -> set[int]:
    """Push a dense set of orientations through ``fences``; return the final classes.

    ``period`` compares final edges by their normals modulo that angle instead
    of the part's own symmetry (a part whose centre of mass was perturbed off
    its symmetric hull's centre); normals within ``period_tol`` degrees count as
    one (a hull found symmetric with a loose ``symmetry_tol`` is symmetric only
    to within its :func:`~feeder_opt.geometry.polygon.normal_asymmetry_deg`).
    ``assume_clean`` treats every ``band`` exit as clean (the uncertified
    model of :func:`feeder_opt.nofeeder.uncertified_feeder`).

    Parameters
    ----------
    part : Part
        The part.
    mu : float
        Fence friction.
    exit : {"band", "belt", "fence"}
        The exit model.
    fences : sequence of float
        Signed fence angles in degrees, in belt order.
    n_samples : int
        Start orientations, evenly spaced over a full turn.
    band_samples : int
        Orientations sampled in each exit band (``band``).
    period : float, optional
        Compare final edges modulo this angle (see above).
    period_tol : float
        Normals this close (degrees) count as one edge.
    assume_clean : bool
        Treat every ``band`` exit as clean.

    Returns
    -------
    set of int
        The final symmetry classes of stable edges: one (the design works), else it raises.

    Raises
    ------
    VerificationError
        If the final set holds more than one edge up to symmetry.
    """
    from ..mechanics.exits import check_exit
    from ..validate import fences_arg, integer, part_arg, real

    part, mu, fences = part_arg(part), real(mu, "friction", low=0.0), fences_arg(fences)
    check_exit(exit)
    n_samples, band_samples = integer(n_samples, "n_samples", low=2), integer(band_samples, "band_samples", low=1)
    _check_sequence(fences, mu)
    pfs = _pfs(part, mu)
    pf = pfs[1 if fences[0] > 0 else -1]
    if pf.tumbles:
        raise VerificationError(f"{part.label}: the part tumbles on the first fence's side")
    # every initial orientation: a dense grid plus both sides of every breakpoint
    nu = _sample_arc(pf, pf.bp[0], pf.bp[0] + 360.0, n_samples)
    lo, hi = pf.index(nu)
    current = _edges_hit(lo, hi, pf.n_stable)
    for g, g_next in pairwise(fences):
        pf_next = pfs[1 if g_next > 0 else -1]
        if pf_next.tumbles:
            raise VerificationError(f"{part.label}: the part tumbles on fence {g_next:g}")
        clean = clean_exit(part, pf, g)
        samples = []
        for e in sorted(current):
            if exit == "band" and not clean[e] and not assume_clean:
                samples.append(_sample_arc(pf_next, pf_next.bp[0], pf_next.bp[0] + 360.0, n_samples))
                continue
            a, b = next_contact_arc(pf.eta_lifted(e), g, g_next, exit)
            spread = float(pf.exit_spread(e))
            samples.append(_sample_arc(pf_next, float(a) - spread, float(b) + spread, band_samples))
        lo, hi = pf_next.index(np.concatenate(samples))
        current = _edges_hit(lo, hi, pf_next.n_stable)
        pf = pf_next
    classes = classes_of(pf, current)
    if period is not None:
        normals = np.mod(pf.eta[sorted(current)], period)
        spread = np.abs(wrap180((normals - normals[0]) * (360.0 / period))) * (period / 360.0)
        classes = {0} if spread.max() < period_tol else set(range(len(current)))
    if len(classes) != 1:
        raise VerificationError(
            f"{part.label}: design {fences} leaves {len(classes)} possible edges up to symmetry, not one")
    return classes
