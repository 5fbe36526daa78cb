"""The class polytope of a design, and the uncertainty it must hold under.

The equivalence class of a design is the set of magnitude vectors
``x = (|gamma_1|, ..., |gamma_k|)`` (sides fixed) that give the same code sets
at every fence (each edge of ``S_i`` reaches the same basins). It is a polytope
``A x <= b`` (a *cell*; the angles giving the same edge sets form a union of
such cells, and :func:`~feeder_opt.robust.most_robust_feeder` tunes every cell it enumerates):
for every edge ``e`` in ``S_i``,
each end of the contact-normal arc it reaches at fence ``i+1``

* ``band``:  ``nu_F = eta_e + sigma_i (x_i + x_{i+1})`` and ``nu_B = eta_e + sigma_i (90 + x_{i+1})``,
* ``belt``:  ``nu_B`` only, ``fence``: ``nu_F`` only,

stays strictly inside the basin it lies in (so the image of ``e`` is
unchanged); under ``band`` every edge of ``S_i`` (``i < k``) keeps a clean exit,
``x_i >= 90 - ext``; and ``gamma_min <= x_i <= gamma_max``, ``x_i > atan(mu)``.

The margin ``t`` is the largest error every fence may have at once: each row
becomes ``a.x + ||a||_1 t <= b`` (:attr:`ClassPolytope.l1`; the LP is solved by
:func:`feeder_opt.robust.tune_robustness`). Uncertain
friction ``[mu_lo, mu_hi]`` and centre of mass (disk of radius ``r``) move the
breakpoints ``b_v = psi_v - sigma*phi``: each basin end is replaced by its
exact interval over the uncertainty (``psi_v`` within ``asin(r/rho_v)``, ``phi``
within ``[atan mu_lo, atan mu_hi]``), taken independently per breakpoint, which
is **conservative** (the true breakpoints move together). If a stability margin
(``d_plus``/``d_minus`` of :mod:`feeder_opt.mechanics.push`) can change sign,
the set of stable edges changes inside the uncertainty: the design is
reported ``not_robust``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .constants import tol
from .errors import InvalidArgumentError
from .geometry.angles import wrap180
from .mechanics.exits import trailing_exterior
from .mechanics.push import PushFunction, friction_angle, push_function
from .search.design import FeederDesign
from .search.verify import edge_sets

__all__ = ["Uncertainty", "ClassPolytope", "cell_key", "class_polytope", "design_margins"]


@dataclass(frozen=True)
class Uncertainty:
    """What may be off besides the fence angles.

    Attributes
    ----------
    friction_range : (float, float) or None
        ``[mu_lo, mu_hi]``; None means the model's friction exactly.
    com_radius : float
        Radius of the disk (part units) the centre of mass may lie in.
    preference : str
        ``"margin"`` (LP), ``"near"`` (QP: stay near ``target``) or ``"steep"``
        (QP: prefer steeper fences).
    weight : float
        Weight of the QP preference per squared degree.
    target : tuple of float or None
        Preferred magnitudes for ``"near"`` (default: the design's own angles).
    max_angle : float or None
        The steepest ``|gamma|`` a fence may reach with its error (what can be
        built); every fence with its error then also stays at or above the
        model's ``angle_min``. None: errors are bounded only by physics (no jam,
        below 90 degrees). The command line and
        :func:`feeder_opt.robust_search.robust_feeder` default it to the
        model's ``angle_max``.
    """

    friction_range: tuple | None = None
    com_radius: float = 0.0
    preference: str = "margin"
    weight: float = 0.01
    target: tuple | None = None
    max_angle: float | None = None

    def __post_init__(self):
        if self.friction_range is not None:
            lo, hi = self.friction_range
            if not (0 <= lo <= hi and math.isfinite(hi)):
                raise InvalidArgumentError(f"friction range must satisfy 0 <= lo <= hi, got {lo}:{hi}")
        if not (self.com_radius >= 0 and math.isfinite(self.com_radius)):
            raise InvalidArgumentError(f"com radius must be >= 0, got {self.com_radius!r}")
        if not (math.isfinite(self.weight) and self.weight > 0):
            raise InvalidArgumentError(f"preference weight must be a finite number > 0, got {self.weight!r}")
        if self.max_angle is not None and not (0 < self.max_angle < 90):
            raise InvalidArgumentError(f"max angle must satisfy 0 < max_angle < 90, got {self.max_angle!r}")
        if self.preference not in ("margin", "near", "steep"):
            raise InvalidArgumentError(f"'{self.preference}' is not a valid preference, must be one of margin, near, steep")


@dataclass(frozen=True, eq=False)
class ClassPolytope:
    """``A x <= b`` in fence magnitudes; ``names`` says what each row keeps."""

    A: np.ndarray
    b: np.ndarray
    names: tuple
    sides: tuple
    robust: np.ndarray  # rows that must hold for every angle error (range rows hold for the nominal only)
    not_robust: str = ""

    @property
    def l1(self) -> np.ndarray:
        """Per row, how much an error of 1 degree on every fence may move it."""
        return np.where(self.robust, np.abs(self.A).sum(axis=1), 0.0)


# ----------------------------------------------------------------------------- the class polytope


def _spreads(part, side: int, mu: float, unc: Uncertainty):
    """Per hull vertex, how far ``psi_v`` may move, and how far ``sigma*phi`` may move down/up."""
    g = part.geometry
    r = unc.com_radius
    a = np.where(g.rho > r, np.degrees(np.arcsin(np.minimum(r / g.rho, 1.0))), 180.0)
    lo, hi = unc.friction_range or (mu, mu)
    phi0, phi_lo, phi_hi = friction_angle(mu), friction_angle(lo), friction_angle(hi)
    sphi = sorted((side * (phi_lo - phi0), side * (phi_hi - phi0)))
    return a, -sphi[0], sphi[1]  # sigma*phi in [s0 - down, s0 + up]


def _stability_flip(part, side: int, mu: float, unc: Uncertainty) -> str:
    pf = push_function(part, side, mu)
    a, down, up = _spreads(part, side, mu, unc)
    # sigma*phi moves in [-down, +up]: d_plus = eta + sigma*phi - psi_j rises with it,
    # d_minus = psi_{j+1} - eta - sigma*phi falls; psi moves by +-a either way
    for name, d, av, dec, inc in (("d_plus", pf.d_plus, a, down, up),
                                  ("d_minus", pf.d_minus, np.roll(a, -1), up, down)):
        lo, hi = d - av - dec, d + av + inc
        bad = np.flatnonzero((lo <= tol.angle_deg) & (hi >= -tol.angle_deg))
        if len(bad):
            j = int(bad[0])
            return (f"hull edge {j} of {'left' if side > 0 else 'right'} fences changes stability "
                    f"inside the uncertainty ({name} = {d[j]:.4g} deg, ranges over [{lo[j]:.4g}, {hi[j]:.4g}])")
    return ""


def _bp_vertex(part, pf) -> np.ndarray:
    """Hull vertex of each breakpoint ``pf.bp[k]``."""
    psi = part.geometry.psi
    phi = pf.side * friction_angle(pf.mu)
    diff = np.abs(wrap180((psi[None, :] - phi) - pf.bp[:-1, None]))
    return diff.argmin(axis=1)


def _bounds_data(part, pf, unc: Uncertainty):
    """What :func:`_basin_bounds` needs of one side, computed once per polytope: spreads and vertices."""
    return _spreads(part, pf.side, pf.mu, unc) + (_bp_vertex(part, pf),)


def _basin_bounds(part, pf, L: int, unc: Uncertainty, pre=None):
    """Innermost bounds of lifted basin ``L`` over the uncertainty: (lower_max, upper_min)."""
    a, down, up, verts = pre or _bounds_data(part, pf, unc)
    K = pf.n_stable
    v_lo, v_hi = verts[L % K], verts[(L + 1) % K]
    # b = psi - sigma*phi: moves up by a + down, down by a + up
    return pf.lower_lifted(L) + a[v_lo] + down, pf.upper_lifted(L) - a[v_hi] - up


def _ends(part, model, fences, sets, pfs):
    """Every arc end a design keeps: ``(i, hull_edge, tag, coef, const, L)``.

    The contact normal is ``const + sum(coef[j] * x_j)``; ``L`` is the lifted
    basin of the next side it lies in (the lower end keeps its lowest basin).
    """
    sig = [1 if g > 0 else -1 for g in fences]
    out = []
    for i in range(len(fences) - 1):
        pf, pf_next, s = pfs[sig[i]], pfs[sig[i + 1]], sig[i]
        for e in sets[i]:
            eta = float(pf.eta[e])
            ends = []
            if model.exit in ("band", "fence"):  # nu_F = eta + s (x_i + x_{i+1})
                ends.append(({i: s, i + 1: s}, eta, "F"))
            if model.exit in ("band", "belt"):  # nu_B = eta + s (90 + x_{i+1})
                ends.append(({i + 1: s}, eta + s * 90.0, "B"))
            for coef, const, tag in ends:
                nu = const + sum(c * fences[j] * sig[j] for j, c in coef.items())
                lo_idx, hi_idx = pf_next.index(nu)
                L = int(lo_idx) if (tag == "F") == (s > 0) else int(hi_idx)
                out.append((i, int(pf.edges[e]), tag, coef, const, L))
    return out


def cell_key(part, model, fences) -> tuple:
    """What identifies a design's cell: the side of fence 1 and the basin of every arc end.

    Designs with the same edge sets may lie in different cells (an edge's image
    reached through other basins); each cell is one polytope of :func:`class_polytope`.

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model (its friction and exit).
    fences : sequence of float
        The design's signed fence angles in degrees.

    Returns
    -------
    tuple
        ``(fence 1 is left,)`` then ``(fence, hull edge, arc end, basin)`` per arc end: hashable.
    """
    sets = edge_sets(part, model.friction, model.exit, fences)
    pfs = {s: push_function(part, s, model.friction) for s in (1, -1)}
    return (fences[0] > 0,) + tuple((i, e, tag, L) for i, e, tag, _, _, L in _ends(part, model, fences, sets, pfs))


class _Row(NamedTuple):
    """One row ``coef . x <= bound`` of a class polytope, named; ``robust``: it holds for every angle error."""

    coef: dict
    bound: float
    name: str
    robust: bool = True


def _flips(part, mu: float, unc: Uncertainty) -> list[str]:
    """Per side, why its stable edges may change inside the uncertainty (``""``: they do not)."""
    if part.outline_tol > 0:  # the part as made: its push functions hold every outline already
        from .mechanics.tolerance_uses import friction_flip

        if unc.com_radius > 0:
            raise InvalidArgumentError("with an outline tolerance, give the centre of mass's radius as the model's "
                                       "outline_com_radius")
        return [friction_flip(part, s, mu, unc.friction_range) for s in (1, -1)] if unc.friction_range else []
    return [_stability_flip(part, s, mu, unc) for s in (1, -1)]


def _range_rows(model, unc: Uncertainty, k: int):
    """The rows of the allowed range, per fence: the model's angles, what can be built, no jam, below 90."""
    mu = model.friction
    phi_max = friction_angle(max(unc.friction_range or (mu, mu)))
    top = unc.max_angle
    for i in range(k):  # the allowed range binds the installed angle; physics (and max_angle) every error
        yield _Row({i: -1.0}, -model.angle_min, f"fence {i + 1} >= {model.angle_min:g}", robust=False)
        yield _Row({i: 1.0}, model.angle_max, f"fence {i + 1} <= {model.angle_max:g}", robust=False)
        if top is not None:
            yield _Row({i: -1.0}, -model.angle_min, f"fence {i + 1} with its error >= {model.angle_min:g} (buildable)")
            yield _Row({i: 1.0}, top, f"fence {i + 1} with its error <= {top:g} (buildable)")
        yield _Row({i: -1.0}, -(phi_max + tol.jam_margin_deg), f"fence {i + 1} does not jam")
        yield _Row({i: 1.0}, 90.0 - tol.jam_margin_deg, f"fence {i + 1} below 90 degrees")


def _clean_exit_rows(part, sets, pfs, sig):
    """The clean-exit rows (``band``): every edge of ``S_i`` (``i < k``) keeps ``x_i >= 90 - ext``."""
    for i in range(len(sig) - 1):
        pf, ext = pfs[sig[i]], trailing_exterior(part, sig[i])
        for e in sets[i]:
            yield _Row({i: -1.0}, -(90.0 - float(ext[pf.edges[e]])), f"fence {i + 1}: edge {pf.edges[e]} exits cleanly")


def _arc_end_rows(part, model, fences, unc: Uncertainty, sets, pfs: dict[int, PushFunction]):
    """The arc-end rows: each end (:func:`_ends`) stays inside its basin over the uncertainty, upper then lower."""
    sig = [1 if g > 0 else -1 for g in fences]
    pre: dict = {}
    for i, e, tag, coef, const, L in _ends(part, model, fences, sets, pfs):
        pf_next = pfs[sig[i + 1]]
        if sig[i + 1] not in pre:
            pre[sig[i + 1]] = _bounds_data(part, pf_next, unc)
        lower, upper = _basin_bounds(part, pf_next, L, unc, pre[sig[i + 1]])
        c_lo = c_hi = const
        if part.outline_tol > 0:  # the part as made: the end spreads, its image may be a run
            from .mechanics.tolerance_uses import end_rows

            nu = const + sum(c * abs(fences[j]) for j, c in coef.items())
            # a part as made has tolerant push functions (as_made), which mypy cannot see here
            c_lo, lower, c_hi, upper = end_rows(pfs[sig[i]], pf_next, e, nu, const)  # type: ignore[arg-type]
            _, down, up = _spreads(part, pf_next.side, model.friction, unc)  # friction moves every end at once
            lower, upper = lower + down, upper - up
        name = f"fence {i + 1}->{i + 2}: edge {e} end {tag} in basin of edge {pf_next.edges[L % pf_next.n_stable]}"
        yield _Row(dict(coef), upper - c_hi, name + " (upper)")
        yield _Row({j: -c for j, c in coef.items()}, c_lo - lower, name + " (lower)")


def _dense(coef: dict, k: int) -> np.ndarray:
    """``{fence: coefficient}`` as a row over ``k`` fences."""
    r = np.zeros(k)
    for j, c in coef.items():
        r[j] += c
    return r


def _polytope(rows: list[_Row], sig: list[int], flips: list[str]) -> ClassPolytope:
    """The rows, in their order, as a :class:`ClassPolytope` over the fences of sides ``sig``."""
    return ClassPolytope(A=np.array([_dense(row.coef, len(sig)) for row in rows]),
                         b=np.array([row.bound for row in rows]), names=tuple(row.name for row in rows),
                         sides=tuple(sig), robust=np.array([row.robust for row in rows]),
                         not_robust="; ".join(f for f in flips if f))


def class_polytope(design: FeederDesign, unc: Uncertainty | None = None) -> ClassPolytope:
    """The design's cell (same code sets at every fence) as ``A x <= b``; see the module docstring.

    Parameters
    ----------
    design : FeederDesign
        A feasible design.
    unc : Uncertainty, optional
        The friction range, centre-of-mass radius and angle bound to hold under (default: none).

    Returns
    -------
    ClassPolytope
        The rows ``A x <= b`` over the fence magnitudes ``x`` (degrees) with their names,
        or one whose ``not_robust`` says why no margin exists.
    """
    unc = unc or Uncertainty()
    part, model = design.part, design.model
    fences = design.angles
    sig = [1 if g > 0 else -1 for g in fences]
    flips = _flips(part, model.friction, unc)
    sets = edge_sets(part, model.friction, model.exit, fences)
    pfs = {s: push_function(part, s, model.friction) for s in (1, -1)}
    rows = list(_range_rows(model, unc, len(fences)))
    if model.exit == "band":
        rows += _clean_exit_rows(part, sets, pfs, sig)
    rows += _arc_end_rows(part, model, fences, unc, sets, pfs)
    return _polytope(rows, sig, flips)


def _margins(P: ClassPolytope, x: np.ndarray):
    """Margin of all fences at once, and of each fence alone, at magnitudes ``x``.

    Negative when ``x`` itself breaks a row (outside the class or the range).
    """
    slack = P.b - P.A @ x
    if (slack[~P.robust] < -tol.row_slack_deg).any():
        return float(slack[~P.robust].min()), [float(slack[~P.robust].min())] * len(x)
    l1 = P.l1
    t_all = float((slack[P.robust] / l1[P.robust]).min())
    per = []
    for j in range(len(x)):
        col = np.abs(P.A[:, j])
        nz = (col > 0) & P.robust
        per.append(float((slack[nz] / col[nz]).min()))
    return t_all, per


def design_margins(design: FeederDesign, unc: Uncertainty | None = None, *,
                   polytope: ClassPolytope | None = None) -> tuple[float, list[float]]:
    """How far the fences of ``design`` may be off at the angles it has: all at once, and each alone.

    No tuning (and no cvxpy): the slack of every row of :func:`class_polytope`
    at the design's own magnitudes, so for a design straight from the grid it is
    the grid's margin (``RobustResult.grid_margin_deg`` for the same uncertainty).

    Parameters
    ----------
    design : FeederDesign
        A feasible design.
    unc : Uncertainty, optional
        What the margin must hold under (default: none).
    polytope : ClassPolytope, optional
        ``class_polytope(design, unc)`` when the caller has it already.

    Returns
    -------
    tuple
        ``(t, per_fence)`` in degrees: every fence may be off by up to ``t`` at once,
        fence ``j`` alone by up to ``per_fence[j]``; negative when the angles themselves
        break a row (outside their class, as an uncertified design's are).

    Examples
    --------
    >>> from feeder_opt.geometry.polygon import make_part
    >>> from feeder_opt.search import FeederModel, shortest_feeder
    >>> rect = make_part([[0, 0], [2, 0], [2, 1], [0, 1]])
    >>> t, per = design_margins(shortest_feeder(rect, FeederModel(exit="belt")))
    >>> round(t, 3), [round(p, 3) for p in per]
    (10.134, [20.0, 10.134])
    """
    P = polytope if polytope is not None else class_polytope(design, unc)
    return _margins(P, np.abs(np.asarray(design.angles, dtype=float)))
