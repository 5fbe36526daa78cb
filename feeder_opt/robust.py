"""Robust fence angles: certified margins inside a design's equivalence class.

The class is a polytope ``A x <= b`` in the fence magnitudes (a *cell*; see
:mod:`feeder_opt.robust_polytope`, which holds :class:`Uncertainty`,
:func:`class_polytope` and :func:`cell_key`, all importable from here too).
The margin ``t`` is the largest error every fence may have at once: each row
becomes ``a.x + ||a||_1 t <= b``, an LP (HiGHS, else Clarabel; the preferences
``near`` and ``steep`` make it a QP, OSQP else Clarabel). :func:`tune_robustness`
tunes one design and re-checks the tuned design at perturbed angles, frictions
and centres of mass; :func:`most_robust_feeder` tunes every cell of the
shortest designs (:mod:`feeder_opt.robust_cells`). cvxpy is imported lazily.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass, field, replace

import numpy as np

from .constants import tol
from .errors import SolverError, VerificationError
from .geometry.polygon import make_part, normal_asymmetry_deg
from .robust_polytope import ClassPolytope, Uncertainty, _margins, cell_key, class_polytope
from .robust_polytope import _bp_vertex as _bp_vertex, _ends as _ends, _spreads as _spreads  # importable here too
from .search.design import FeederDesign, Fence, as_made, design_from_fences
from .search.verify import verify_design

__all__ = ["Uncertainty", "RobustResult", "cell_key", "class_polytope", "tune_robustness", "most_robust_feeder"]


@dataclass(frozen=True, eq=False)
class RobustResult:
    """A tuned design and its certificate.

    Attributes
    ----------
    status : str
        ``optimal``, ``not_robust`` (stable edges change inside the
        uncertainty) or ``infeasible`` (no angles keep the class under it).
    design : FeederDesign
        The tuned design (fence ``margin_deg`` filled) or the input design.
    margin_deg : float or None
        Every fence may be off by this much at once.
    grid_margin_deg : float or None
        The same for the untuned angles (negative: fails under the uncertainty).
    tolerances_deg : tuple of float
        Per fence, its own largest error with the others exact, within the
        design's cell (sound, and conservative where the edge sets would
        survive crossing into a neighbouring cell).
    message : str
    solver : str
    solver_stats : dict
    """

    status: str
    design: FeederDesign
    margin_deg: float | None
    grid_margin_deg: float | None
    tolerances_deg: tuple = ()
    message: str = ""
    solver: str = ""
    solver_stats: dict = field(default_factory=dict)
    uncertainty: Uncertainty = field(default_factory=Uncertainty)
    grid_angles: tuple = ()
    requirement: dict = field(default_factory=dict)  # robust search: feeder_opt.robust_search

    def to_json(self) -> dict:
        """The requirement and the uncertainty bounds as the design JSON writes them.

        Returns
        -------
        dict
            The ``robust`` object of the design JSON: status, margin and per-fence tolerances in
            degrees, solver and its statistics, the uncertainty bounds and any robust-search requirement.
        """
        u = self.uncertainty
        return {**self.requirement, "max_angle_deg": u.max_angle,
            "status": self.status, "margin_deg": self.margin_deg, "grid_margin_deg": self.grid_margin_deg,
            "tolerances_deg": list(self.tolerances_deg), "message": self.message, "solver": self.solver,
            "solver_stats": self.solver_stats, "friction_range": list(u.friction_range) if u.friction_range else None,
            "com_radius": u.com_radius, "preference": u.preference, "grid_angles_deg": list(self.grid_angles),
        }


# ----------------------------------------------------------------------------- solving


@contextlib.contextmanager
def _quiet_stdout():
    """Silence file descriptor 1 (HiGHS prints a banner from C++), so ``--json -`` stays clean."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def _cvxpy_problem(P: ClassPolytope, x0: np.ndarray, unc: Uncertainty, model):
    """The margin LP (the QP of the preference ``near`` or ``steep``) in cvxpy, its ``x``, the solvers to try."""
    import cvxpy as cp

    k = len(x0)
    x, t = cp.Variable(k), cp.Variable()
    cons = [P.A @ x + P.l1 * t <= P.b, t >= 0]
    if unc.preference == "margin":
        return cp.Problem(cp.Maximize(t), cons), x, ["HIGHS", "CLARABEL"]
    target = np.array(unc.target, dtype=float) if unc.target is not None else x0
    if unc.preference == "steep":
        target = np.full(k, model.angle_max)
    return cp.Problem(cp.Minimize(-t + unc.weight / 2 * cp.sum_squares(x - target)), cons), x, ["OSQP", "CLARABEL"]


def _solver_options(name: str) -> dict:
    """What cvxpy passes to solver ``name``: OSQP's tolerances, HiGHS's silence."""
    if name == "OSQP":
        return {"eps_abs": tol.solver_eps, "eps_rel": tol.solver_eps, "max_iter": 200000}
    if name == "HIGHS":
        return {"output_flag": False}
    return {}


def _solve(P: ClassPolytope, x0: np.ndarray, unc: Uncertainty, model):
    from .robust_lp import solve_margin_lp, solver_package

    if solver_package(unc.preference) == "highspy":  # the LP cvxpy would give HiGHS, not compiled
        with _quiet_stdout():
            status, xv, info = solve_margin_lp(P)
        if status in ("optimal", "infeasible"):
            info.pop("margin")
            return status, xv, "HIGHS", info
    import cvxpy as cp

    prob, x, order = _cvxpy_problem(P, x0, unc, model)
    installed = set(cp.installed_solvers())
    last = ""
    for name in order:
        if name not in installed:
            continue
        try:
            with _quiet_stdout():
                prob.solve(solver=name, **_solver_options(name))
        except cp.error.SolverError as e:
            last = f"{name}: {e}"
            continue
        if prob.status in ("optimal", "infeasible"):
            stats = prob.solver_stats
            info = {"status": prob.status, "solve_time": getattr(stats, "solve_time", None),
                    "iterations": getattr(stats, "num_iters", None)}
            return prob.status, (None if x.value is None else np.asarray(x.value)), name, info
        last = f"{name}: status {prob.status}"
    raise SolverError(f"no solver returned an optimal status ({last})", status=last, solver=order[0])


def _verify_robust(design: FeederDesign, margin: float, unc: Uncertainty, rng) -> None:
    part, model = design.part, design.model
    period = 360.0 / part.symmetry
    lo, hi = unc.friction_range or (model.friction, model.friction)
    mus = sorted({lo, hi, 0.5 * (lo + hi)})
    x = np.array(design.angles)
    shifts = [np.zeros(len(x))]
    if margin > 0:
        inner = margin * (1 - tol.sample_inside_rel)
        shifts += [rng.uniform(-inner, inner, len(x)) for _ in range(24)]
        shifts += [inner * rng.choice([-1.0, 1.0], len(x)) for _ in range(8)]
    coms = [part.com]
    if unc.com_radius > 0:
        for a in np.linspace(0, 2 * np.pi, 8, endpoint=False):
            coms.append(part.com + unc.com_radius * np.array([np.cos(a), np.sin(a)]))
    # a part symmetric only to within a loose symmetry_tol keeps that much spread in its normals
    period_tol = tol.period_deg + part.symmetry * normal_asymmetry_deg(part)
    for c in coms:
        p = part if c is part.com else make_part(part.vertices, com=c, holes=part.holes, name=part.name,
                                                 source=part.source, symmetry_tol=part.symmetry_tol)
        for mu in mus:
            for d in shifts:
                fences = [float(g + s) for g, s in zip(x, d, strict=True)]
                try:
                    verify_design(p, mu, model.exit, fences, period=period, period_tol=period_tol)
                except VerificationError as e:
                    raise VerificationError(
                        f"{part.label}: tuned design fails at angles {np.round(fences, 6).tolist()}, "
                        f"mu={mu:g}, com={np.round(c, 6).tolist()}: {e}") from None


def tune_robustness(design: FeederDesign, uncertainty: Uncertainty | None = None, *, rng=None,
                    verify: bool = True) -> RobustResult:
    """Maximise the angle margin of ``design`` inside its equivalence class.

    Every tuned design is re-checked by :func:`~feeder_opt.search.verify_design`
    at random perturbations of all angles within the margin, at frictions across
    the interval and at centres of mass on the disk; a failure raises
    :class:`~feeder_opt.errors.VerificationError`. (``verify=False`` skips that
    re-check, for candidates compared before the winner is checked.)

    Parameters
    ----------
    design : FeederDesign
        The design to tune (an infeasible one gives status ``infeasible``).
    uncertainty : Uncertainty, optional
        What every fence must hold under (default: no friction range, no centre-of-mass radius).
    rng : numpy.random.Generator, optional
        Source of the verification's random perturbations (default: seeded with 0).
    verify : bool, optional
        False skips the re-check.

    Returns
    -------
    RobustResult
        Status ``optimal`` with the tuned design and its margin in degrees (every fence may
        be off by that much at once), or ``not_robust`` / ``infeasible`` with a message.

    Raises
    ------
    SolverError
        If no solver returns an optimal (or infeasible) status.
    VerificationError
        A tuned design fails the re-check.
    """
    unc = uncertainty or Uncertainty()
    rng = rng if rng is not None else np.random.default_rng(0)
    if not design.feasible:
        return RobustResult("infeasible", design, None, None, message="no feeder to tune", uncertainty=unc)
    t0 = time.perf_counter()
    status, P, grid_t, xv, t, per, solver, info = _tune_cell(design, unc)
    if status == "not_robust":
        return RobustResult("not_robust", design, None, grid_t, message=P.not_robust, uncertainty=unc)
    if status == "infeasible":
        return RobustResult("infeasible", design, None, grid_t, solver=solver, solver_stats=info,
                            message="no fence angles keep this design's classes under the uncertainty",
                            uncertainty=unc)
    signed = [float(s * v) for s, v in zip(P.sides, xv, strict=True)]
    tuned = design_from_fences(design.part, design.model, signed, states=design.states,
                               expanded=design.expanded, seconds=design.seconds, search=design.search)
    tuned = _with_margins(tuned, t)
    if verify:
        _verify_robust(tuned, t, unc, rng)
    info["wall_time"] = time.perf_counter() - t0
    return RobustResult("optimal", tuned, t, grid_t, tuple(per), solver=solver, solver_stats=info,
                        uncertainty=unc, message=f"every fence may be off by {t:.3f} degrees at once",
                        grid_angles=tuple(design.angles))


def _tune_cell(design: FeederDesign, unc: Uncertainty):
    """Tune ``design``'s cell without building the tuned design.

    Returns ``(status, P, grid_t, x, t, per, solver, info)``: ``status`` is
    ``optimal``, ``not_robust`` or ``infeasible``; ``x``, ``t`` and ``per``
    (the tuned magnitudes and margins) are None unless optimal.
    """
    P = class_polytope(design, unc)
    mags = np.abs(np.array(design.angles))
    grid_t, _ = _margins(P, mags)
    if P.not_robust:
        return "not_robust", P, grid_t, None, None, None, "", {}
    status, xv, solver, info = _solve(P, mags, unc, design.model)
    if status == "infeasible" or xv is None:
        return "infeasible", P, grid_t, None, None, None, solver, info
    xv = np.clip(xv, design.model.angle_min, design.model.angle_max)
    t, per = _margins(P, xv)
    if t < grid_t:  # a solver tolerance can only lose a hair; never return worse than the grid
        xv, (t, per) = mags, _margins(P, mags)
    return "optimal", P, grid_t, xv, max(t, 0.0), per, solver, info


def _with_margins(design: FeederDesign, t: float) -> FeederDesign:
    return replace(design, fences=tuple(Fence(f.angle, margin_deg=t) for f in design.fences))


def most_robust_feeder(part, model, uncertainty: Uncertainty | None = None, *, cap: int = 50):
    """Among all shortest designs (one per distinct cell, at most ``cap``), the most robust.

    Parameters
    ----------
    part : Part
        The part.
    model : FeederModel
        The model (its outline tolerance, if any, applies to the part).
    uncertainty : Uncertainty, optional
        What every fence must hold under.
    cap : int, optional
        The most cells to tune.

    Returns
    -------
    best : RobustResult
        The result with the largest margin.
    n_designs : int
        How many cells were tuned.
    capped : bool
        Whether the cap cut the enumeration short.
    """
    from .robust_cells import most_robust_cell  # the cells found on the search graph, the winner built

    return most_robust_cell(as_made(part, model), model, uncertainty, cap=cap)
