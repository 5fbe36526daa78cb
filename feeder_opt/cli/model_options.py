"""The options that build the model and the robust uncertainty, shared by ``design`` and ``batch``.

:func:`build_model` makes the :class:`~feeder_opt.search.FeederModel` of the
model options, :func:`outline_tol_option` and :func:`as_made_model` the part as
made (``--outline-tol``); :func:`robust_options` and
:func:`robust_search_options` add ``--robust`` and what it must hold under, and
:func:`robust_request` turns them into ``(robust, Uncertainty or None)``. The
names are importable from :mod:`feeder_opt.cli.design` too.
"""

from __future__ import annotations

import click

from ..search import FeederModel
from .options import AngleRange, compose

__all__ = ["FrictionRange", "robust_options", "robust_search_options", "implied_robust", "build_model",
           "outline_tol_option", "as_made_model", "robust_request", "build_uncertainty"]


class FrictionRange(AngleRange):
    """``LO:HI`` friction coefficients, ``0 <= LO <= HI``."""

    name = "LO:HI"

    def convert(self, value, param, ctx):
        """Parse ``LO:HI`` (a tuple passes through), or fail with click's usage error.

        Parameters
        ----------
        value : str or tuple
            The option's text, or an already converted ``(lo, hi)``.
        param : click.Parameter or None
            The option, for the error message.
        ctx : click.Context or None
            The click context, for the error message.

        Returns
        -------
        tuple of float
            ``(lo, hi)``, finite, ``0 <= lo <= hi``.

        Raises
        ------
        click.BadParameter
            Not two such numbers (click exits 2).
        """
        if isinstance(value, tuple):
            return value
        parts = str(value).split(":")
        try:
            lo, hi = (float(p) for p in parts) if len(parts) == 2 else (None, None)
        except ValueError:
            lo = hi = None
        if lo is None or not (0.0 <= lo <= hi < float("inf")):
            self.fail(f"'{value}' is not a valid friction range, must be LO:HI with 0 <= LO <= HI such as 0.2:0.4",
                      param, ctx)
        return (lo, hi)


def robust_options():
    """``--robust``, ``--friction-range``, ``--com-radius``, ``--prefer``, ``--cap``.

    Returns
    -------
    callable
        One decorator adding the five options (parameters ``robust``, ``friction_range``,
        ``com_radius``, ``prefer``, ``cap``).
    """
    return compose(
        click.option("--robust", is_flag=True, help="Tune the fence angles for the largest margin (cvxpy)."),
        click.option("--friction-range", "friction_range", type=FrictionRange(), default=None,
                     help="The design must hold for every friction in LO:HI (implies --robust)."),
        click.option("--com-radius", "com_radius", type=click.FloatRange(min=0), default=0.0, show_default=True,
                     metavar="R", help="... and every centre of mass within R, part units (R > 0 implies --robust). "
                     "With --outline-tol: the centre of mass of the part as made within R instead of moving with "
                     "the outline (no --robust implied)."),
        click.option("--prefer", "prefer", type=click.Choice(["margin", "near", "steep"]), default="margin",
                     show_default=True, help="With --robust: maximise the margin (LP), or trade it against "
                     "staying near the grid angles or steeper fences (QP, OSQP)."),
        click.option("--cap", "cap", type=click.IntRange(min=1), default=50, show_default=True,
                     help="With --robust: tune at most this many shortest designs (one per cell)."),
    )


def robust_search_options():
    """``--min-margin`` and ``--max-angle`` (``design`` only; both imply ``--robust``).

    Returns
    -------
    callable
        One decorator adding the two options (parameters ``min_margin``, ``max_angle``, degrees).
    """
    return compose(
        click.option("--min-margin", "min_margin", type=click.FloatRange(min=0), default=None, metavar="DEG",
                     help="Robust search: the shortest design whose fences may all be off by DEG at once under "
                     "the uncertainty, searching longer designs when the shortest cannot (implies --robust)."),
        click.option("--max-angle", "max_angle", type=click.FloatRange(min=0, max=90, min_open=True, max_open=True),
                     default=None, metavar="DEG", help="With --robust: the steepest |gamma| a fence may reach "
                     "with its error (default: the --angles maximum; implies --robust)."),
    )


def implied_robust(robust: bool, friction_range, com_radius, *more) -> bool:
    """``--robust``, or any uncertainty option that implies it.

    Parameters
    ----------
    robust : bool
        The ``--robust`` flag.
    friction_range : tuple of float or None
        ``--friction-range``.
    com_radius : float
        ``--com-radius`` (part units).
    *more : object
        Further options that imply ``--robust`` when not None (``--min-margin``, ``--max-angle``).

    Returns
    -------
    bool
        Whether robust tuning runs.
    """
    return bool(robust or friction_range is not None or com_radius > 0 or any(m is not None for m in more))


def build_model(friction, angles, angle_step, exit_model, max_fences, time_limit) -> FeederModel:
    """The model of the options; a combination the model refuses (a grid too fine) is a usage error.

    Parameters
    ----------
    friction : float
        ``--friction``.
    angles : tuple of float
        ``--angles`` as ``(min, max)`` in degrees.
    angle_step : float
        ``--angle-step`` in degrees.
    exit_model : str
        ``--exit``.
    max_fences : int
        ``--max-fences``.
    time_limit : float or None
        ``--time-limit`` in seconds.

    Returns
    -------
    FeederModel
        The model.

    Raises
    ------
    click.UsageError
        The model refuses the combination (click exits 2).
    """
    from ..errors import InvalidArgumentError

    try:
        return FeederModel(friction=friction, angle_min=angles[0], angle_max=angles[1], angle_step=angle_step,
                           exit=exit_model, max_fences=max_fences, time_limit=time_limit)
    except InvalidArgumentError as e:
        raise click.UsageError(f"--angles/--angle-step: {e}") from None


def outline_tol_option():
    """``--outline-tol D``: the part as made, every hull vertex within D of the drawing (part units).

    Returns
    -------
    callable
        The click option decorator (parameter ``outline_tol``).
    """
    return click.option(
        "--outline-tol", "outline_tol", type=click.FloatRange(min=0), default=0.0, show_default=True, metavar="D",
        help="Design for the part as made: every hull vertex anywhere within D (part units; give the "
             "drawing's general tolerance) of where it is drawn, the centre of mass moving with the outline "
             "(or within --com-radius).")


def as_made_model(model: FeederModel, outline_tol: float, com_radius: float) -> FeederModel:
    """``model`` with ``--outline-tol`` (``--com-radius`` then bounds the centre of mass, when given).

    Parameters
    ----------
    model : FeederModel
        The model of the other options.
    outline_tol : float
        ``--outline-tol`` in part units (0: the part as drawn).
    com_radius : float
        ``--com-radius`` in part units; used only when given on the command line.

    Returns
    -------
    FeederModel
        ``model``, or a copy with the outline tolerance.
    """
    if not outline_tol:
        return model
    ctx = click.get_current_context()
    given = ctx.get_parameter_source("com_radius") is not click.core.ParameterSource.DEFAULT
    return model.replace(outline_tol=outline_tol, outline_com_radius=com_radius if given else None)


def robust_request(robust, friction_range, com_radius, prefer, outline_tol, min_margin=None, max_angle=None):
    """``(robust, uncertainty or None)`` from the options: which imply --robust, and what they ask for.

    With --outline-tol, --com-radius bounds the centre of mass of the part as
    made (:func:`as_made_model`), not the robust uncertainty.

    Parameters
    ----------
    robust : bool
        The ``--robust`` flag.
    friction_range : tuple of float or None
        ``--friction-range``.
    com_radius : float
        ``--com-radius`` in part units.
    prefer : str
        ``--prefer`` (``margin``, ``near``, ``steep``).
    outline_tol : float
        ``--outline-tol`` in part units.
    min_margin : float, optional
        ``--min-margin`` in degrees.
    max_angle : float, optional
        ``--max-angle`` in degrees.

    Returns
    -------
    robust : bool
        Whether robust tuning runs.
    uncertainty : Uncertainty or None
        What it must hold under (None without tuning).
    """
    unc_com = 0.0 if outline_tol else com_radius
    robust = implied_robust(robust, friction_range, unc_com, min_margin, max_angle)
    return robust, build_uncertainty(friction_range, unc_com, prefer, max_angle) if robust else None


def build_uncertainty(friction_range, com_radius, prefer, max_angle=None):
    """The :class:`~feeder_opt.robust.Uncertainty` the robust options describe.

    Parameters
    ----------
    friction_range : tuple of float or None
        Every friction in ``[lo, hi]``.
    com_radius : float
        Every centre of mass within this radius, part units.
    prefer : str
        The objective: ``margin`` (LP), ``near`` or ``steep`` (QP).
    max_angle : float, optional
        The steepest ``|gamma|`` a fence may reach with its error, degrees.

    Returns
    -------
    Uncertainty
        The uncertainty.
    """
    from ..robust import Uncertainty

    return Uncertainty(friction_range=friction_range, com_radius=com_radius, preference=prefer, max_angle=max_angle)
