"""How much stronger (or how much more friction) would make a step possible?

Two public searches, :func:`minimum_strength_scale` and :func:`minimum_friction`, and the
explanation that :func:`~topp_human.solve` attaches to its :class:`~topp_human.InfeasibleError`
(:func:`explain_infeasible`).

Both searches are geometric bisections on whether :func:`~topp_human.solve` finds a step, which
assumes feasibility is monotone in the factor (more strength or more friction never removes a
step). Every evaluation is one solve.

Which factor explains an infeasible step (:func:`explain_infeasible`):

* the friction coefficient, if a friction row (``friction:...``) binds at the bottleneck;
* the uniform strength factor, if a torque row (``torque:...``) binds there, or if neither
  family does (ZMP or normal-force rows only: the torques move the centre of pressure);
* both, if both families bind.

What a solve without a step means to the searches: an :class:`~topp_human.InfeasibleError`
with ``proven = True`` (a relaxation has no step) is "no step"; one with ``proven = False``
("a step may exist but none was found") is "no step found": inside the bracket it moves the
lower end up exactly as "no step" does, so the factor returned always has a verified step and
the one below it has no step *found*; at the upper bound it ends the search with a message that
says the absence is not proven (lowering the bound would not help: less strength or friction
never adds a step). The error a search raises is proven only if the solve at its bound was.

Each search first tries its upper bound (one solve), so "no factor up to the bound" costs a
single solve (a few more when the velocity fixed point does not converge there: the bound then
comes down by :data:`~topp_human.solver.search.BOUND_STEP` until a solve answers); otherwise it
bisects to
:data:`EXPLAIN_RTOL` on a coarse grid of :data:`EXPLAIN_N_GRID` stages (or the caller's grid if
that is coarser), at most :data:`EXPLAIN_MAX_SOLVES` solves per factor. The factor is exact (to
the tolerance) for that grid; on the default grid
(:data:`~topp_human.solver.problem.DEFAULT_N_GRID` stages) it differs by the discretisation error
between the two grids. For the value on another grid call :func:`minimum_strength_scale` or
:func:`minimum_friction` with that ``n_grid``. When the caller's grid is coarser than
:data:`COARSE_N_GRID` stages, one solve on the default grid first tells whether the grid alone
is the cause (the message then says so).
"""

from __future__ import annotations

import logging
import math

from .api import solve, solve_options
from .errors import ConfigError, InfeasibleError, Verdict
from .solver import diagnosis
from .solver.search import (
    EXPLAIN_MAX_FRICTION,
    EXPLAIN_MAX_SCALE,
    EXPLAIN_MAX_SOLVES,
    EXPLAIN_N_GRID,
    EXPLAIN_RTOL,
    EXPLAIN_TOL,
    FRICTION_LIMIT,
    UNCONVERGED_HINT,
    NotFound,
    bisect,
    check_rtol,
    has_step,
    scale_bound,
    scaled_subject,
)
from .subject import Subject

logger = logging.getLogger(__name__)

__all__ = [
    "minimum_strength_scale",
    "minimum_friction",
    "explain_infeasible",
    "EXPLAIN_N_GRID",
    "EXPLAIN_RTOL",
    "EXPLAIN_MAX_SCALE",
    "EXPLAIN_MAX_FRICTION",
    "EXPLAIN_MAX_SOLVES",
    "EXPLAIN_TOL",
]


# ---------------------------------------------------------------------------------- public
def minimum_strength_scale(subject=None, *, max_scale: float = 4.0, rtol: float = 0.01, **kw):
    """Smallest uniform strength factor (all joints, both directions) that allows a step.

    Every active-torque scale factor of ``subject`` (see :class:`~topp_human.subject.Strength`)
    and both toe-joint limits are multiplied by the same factor k; k is found by bisection
    (relative tolerance ``rtol``) on whether :func:`~topp_human.solve` finds a step. If the
    subject already walks, k <= 1 tells how much weaker they could be; k > 1 how much stronger
    they must be. Each evaluation is one solve, so this takes about ten solves.

    Parameters
    ----------
    subject : Subject, optional
        Defaults to :meth:`Subject.default`.
    max_scale : float, default 4
        Search range [1 / max_scale, max_scale], > 1 (reduced if a scaled factor would exceed
        the largest accepted scale factor, 50).
    rtol : float, default 0.01
        Relative precision of k, in [1e-6, 0.5].
    **kw
        Passed to :func:`~topp_human.solve` (pattern, step_length, friction, n_grid, ...).
        Pass ``n_grid`` for a fixed grid; the explanation of infeasibility is switched off in
        the inner solves.

    Returns
    -------
    float
        The smallest factor k with a step [-].

    Raises
    ------
    ConfigError
        On an invalid ``max_scale`` or ``rtol`` (or a solve option, from the first solve).
    InfeasibleError
        If there is no step even at ``max_scale``.
    """
    if subject is None:
        subject = Subject.default()
    if (
        isinstance(max_scale, bool)
        or not isinstance(max_scale, (int, float))
        or not (math.isfinite(max_scale) and max_scale > 1.0)
    ):
        raise ConfigError(
            f"max_scale = {max_scale!r} must be a finite number > 1 (the search range is "
            "[1 / max_scale, max_scale]), e.g. 4."
        )
    rtol = check_rtol(rtol)
    kw["explain"] = False
    kw.setdefault("grid_tolerance", None)  # feasibility only: no grid-error check solves
    hi = scale_bound(subject, float(max_scale))

    def feasible(k: float) -> bool | None:
        return has_step(lambda: solve(scaled_subject(subject, k), **kw))

    try:
        return bisect(feasible, 1.0 / max_scale, hi, rtol)[0]
    except NotFound as exc:
        hint = (
            UNCONVERGED_HINT
            if exc.unconverged
            else "the limiting constraints are not (only) the ones strength scales. Try "
            "another step_length or more friction."
        )
        verdict = Verdict(
            f"{exc.text('every strength scale factor multiplied by', hi)} (max_scale); {hint}",
            proven=exc.proven,
        )
        raise InfeasibleError(verdict) from None


def minimum_friction(subject=None, *, max_friction: float = 3.0, rtol: float = 0.01, **kw):
    """Smallest friction coefficient that allows a step (bisection, see
    :func:`minimum_strength_scale`).

    Parameters
    ----------
    subject : Subject, optional
        Defaults to :meth:`Subject.default`.
    max_friction : float, default 3
        Upper end of the search range, from 0.01 to max_friction (dimensionless), in (0.01, 5].
    rtol : float, default 0.01
        Relative precision of the coefficient, in [1e-6, 0.5].
    **kw
        Passed to :func:`~topp_human.solve` (any ``friction`` is ignored).

    Returns
    -------
    float
        The smallest mu with a step [-], in [0.01, max_friction].

    Raises
    ------
    ConfigError
        On an invalid ``max_friction`` or ``rtol`` (or a solve option).
    InfeasibleError
        If there is no step even at ``max_friction``.
    """
    if (
        isinstance(max_friction, bool)
        or not isinstance(max_friction, (int, float))
        or not 0.01 < max_friction <= FRICTION_LIMIT
    ):
        raise ConfigError(
            f"max_friction = {max_friction!r} is outside the valid range (0.01, "
            f"{FRICTION_LIMIT:g}]; it is the largest friction coefficient searched, e.g. 3."
        )
    rtol = check_rtol(rtol)
    kw.pop("friction", None)
    kw["explain"] = False
    kw.setdefault("grid_tolerance", None)  # feasibility only: no grid-error check solves

    def feasible(mu: float) -> bool | None:
        return has_step(lambda: solve(subject, friction=mu, **kw))

    try:
        return bisect(feasible, 0.01, float(max_friction), rtol)[0]
    except NotFound as exc:
        hint = (
            UNCONVERGED_HINT
            if exc.unconverged
            else "the limiting constraints are not (only) friction. Try more strength or "
            "another step_length."
        )
        verdict = Verdict(
            f"{exc.text('a friction coefficient of', max_friction)} (max_friction); {hint}",
            proven=exc.proven,
        )
        raise InfeasibleError(verdict) from None


def explain_infeasible(err: InfeasibleError, subject, options) -> InfeasibleError:
    """The error of an infeasible solve, with the strength or friction that would allow a step:
    :func:`topp_human.solver.diagnosis.explain_infeasible` on the solve of
    :func:`topp_human.api.solve_options`.

    Parameters
    ----------
    err : InfeasibleError
        The error of :func:`~topp_human.solve` (with ``phase``, ``s``, ``binding``).
    subject : Subject or None
        The subject of that solve (None: the default subject).
    options : SolveOptions
        The options of that solve.

    Returns
    -------
    InfeasibleError
        A new error whose verdict is ``err.verdict`` with its
        :class:`~topp_human.errors.Explanation` (``strength_scale``, ``friction_required``,
        float or None, and their ``*_reason``); ``str()`` of it states them. See the module
        docstring for which factor is searched.
    """
    verdict = diagnosis.explain_infeasible(err.verdict, subject, options, solve_options)
    return InfeasibleError(verdict)
