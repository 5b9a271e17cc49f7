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
comes down by :data:`_BOUND_STEP` until a solve answers); otherwise it bisects to
:data:`EXPLAIN_RTOL` on a coarse grid of :data:`EXPLAIN_N_GRID` stages (or the caller's grid if
that is coarser), at most :data:`EXPLAIN_MAX_SOLVES` solves per factor. The factor is exact (to
the tolerance) for that grid; on the default grid
(:data:`~topp_human.solver.engine.DEFAULT_N_GRID` stages) it differs by the discretisation error
between the two grids. For the value on another grid call :func:`minimum_strength_scale` or
:func:`minimum_friction` with that ``n_grid``. When the caller's grid is coarser than
:data:`COARSE_N_GRID` stages, one solve on the default grid first tells whether the grid alone
is the cause (the message then says so).
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace

from ..errors import (
    ConfigError,
    ConvergenceError,
    InfeasibleError,
    ToppHumanError,
    VerificationError,
)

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

#: Grid of the bisection behind the explanation of an InfeasibleError (stages over the step).
EXPLAIN_N_GRID = 80
#: Relative precision of the explained factors (hi / lo <= 1 + rtol).
EXPLAIN_RTOL = 0.01
#: Largest uniform strength factor searched by the explanation [-].
EXPLAIN_MAX_SCALE = 8.0
#: Largest friction coefficient searched by the explanation [-].
EXPLAIN_MAX_FRICTION = 3.0
#: Convergence tolerance of the fixed point in the explanation's solves (or the caller's, if
#: looser).
EXPLAIN_TOL = 1e-3
#: Largest number of solves per explained factor (the bracket is reported if it is reached).
EXPLAIN_MAX_SOLVES = 12
#: Below this many stages, the explanation first checks whether the default grid has a step.
COARSE_N_GRID = 50
#: Largest friction coefficient solve accepts (see ContactConditions).
FRICTION_LIMIT = 5.0
#: Largest strength scale factor a Subject accepts (see topp_human.subject.strength).
SCALE_LIMIT = 50.0


# ---------------------------------------------------------------------------------- bisection
class _Unproven:
    """The answer of a solve that found no step without proving that none exists."""

    def __bool__(self):  # "no step found" wherever a plain truth value is asked for
        return False

    def __repr__(self):
        return "UNPROVEN"


#: See :class:`_Unproven`.
UNPROVEN = _Unproven()


def _has_step(fn):
    """Whether ``fn()`` (a solve) finds a step: True, False, :data:`UNPROVEN` or None.

    False: no step, proven (``InfeasibleError.proven``); :data:`UNPROVEN`: no step found, not
    proven. A :class:`VerificationError` counts as a step: the discretised problem has a
    solution, only its re-check between grid points fails (refining the grid fixes that). A
    :class:`ConvergenceError` (the velocity fixed point did not settle) says nothing about
    existence: None.
    """
    try:
        fn()
    except InfeasibleError as exc:
        return False if getattr(exc, "proven", False) else UNPROVEN
    except VerificationError:
        return True
    except ConvergenceError as exc:
        logger.info("no answer (fixed point did not converge: %s)", exc)
        return None
    return True


class _NotFound(Exception):
    """No value up to the search bound gives a step (internal).

    ``bound`` is the largest value that was decided (infeasible), or None when no solve gave
    an answer; ``unconverged`` is true when the velocity fixed point did not converge at the
    values above ``bound``; ``unproven`` when the solve at ``bound`` found no step without
    proving that there is none."""

    def __init__(self, bound: float | None, unconverged: bool = False, unproven: bool = False):
        super().__init__(bound)
        self.bound = bound
        self.unconverged = unconverged
        self.unproven = unproven

    @property
    def proven(self) -> bool:
        """Whether no step up to the bound is proven (every solve there answered, and the
        one at the bound with a proof)."""
        return not (self.unproven or self.unconverged)

    def text(self, quantity: str, hi: float) -> str:
        """Why the search found no step, e.g. ``quantity = "friction coefficient"``."""
        if self.unproven and not self.unconverged:
            return (
                f"no step found even with {quantity} {hi:g} (not proven: a step may exist but "
                "none was found)"
            )
        if not self.unconverged:
            return f"no step even with {quantity} {hi:g}"
        upto = (
            "at no value tried"
            if self.bound is None
            else f"with {quantity} at most {self.bound:.3g}"
        )
        return (
            f"no step found {upto}; above that, up to {hi:g}, the velocity fixed point did not "
            "converge"
        )


#: What to try when the searches' solves did not converge.
_UNCONVERGED_HINT = (
    "raise max_iterations, or try velocity_dependent=False for the angle-dependent limits alone."
)

#: When the fixed point does not converge at the search's upper bound, the bound is divided by
#: this factor until a solve gives an answer.
_BOUND_STEP = 1.5


def _bisect(
    feasible,
    lo: float,
    hi: float,
    rtol: float,
    *,
    lo_known_infeasible: bool = False,
    max_solves: int | None = None,
) -> tuple[float, float, int]:
    """Smallest value in [lo, hi] at which ``feasible`` holds (assumed monotone).

    ``feasible`` returns True, False, or None (no answer: the fixed point did not converge).
    A None at the upper bound lowers the bound by :data:`_BOUND_STEP` until a solve answers;
    a None inside the bracket is taken as "no step found" there, so the value returned always
    has a step.

    Returns
    -------
    (value, lower, solves)
        ``value`` is the smallest value found feasible, ``lower`` the largest found without a
        step (infeasible, or not converged; ``value`` itself if ``lo`` is feasible), ``solves``
        the number of evaluations.

    Raises
    ------
    _NotFound
        If ``hi`` (or the highest value that gave an answer) is infeasible.
    """
    solves = 1
    top = feasible(hi)
    unconverged = False
    while top is None:
        unconverged = True
        if hi / _BOUND_STEP <= lo:
            raise _NotFound(None, unconverged=True)
        hi /= _BOUND_STEP
        solves += 1
        top = feasible(hi)
    if not top:
        raise _NotFound(hi, unconverged=unconverged, unproven=top is UNPROVEN)
    if not lo_known_infeasible:
        solves += 1
        if feasible(lo) is True:
            return lo, lo, solves
    while hi > (1.0 + rtol) * lo and (max_solves is None or solves < max_solves):
        mid = math.sqrt(lo * hi)
        solves += 1
        if feasible(mid) is True:
            hi = mid
        else:
            lo = mid
    return hi, lo, solves


def _check_rtol(rtol) -> float:
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 1e-6 <= rtol <= 0.5:
        raise ConfigError(
            f"rtol = {rtol!r} is outside the valid range [1e-06, 0.5]; it is the relative "
            "precision of the bisection (e.g. 0.01 for 1 %)."
        )
    return float(rtol)


def _scaled_subject(subject, k: float):
    """The subject with every active-torque factor and both toe limits multiplied by k."""
    toe = subject.strength.toe
    return subject.replace(
        strength_scale={key: v * k for key, v in subject.strength.scale.items()},
        toe_limits=replace(toe, flexion=toe.flexion * k, extension=toe.extension * k),
    )


def _scale_bound(subject, max_scale: float) -> float:
    """Largest k <= max_scale that keeps every scale factor within :data:`SCALE_LIMIT`."""
    top = max(subject.strength.scale.values())
    return max_scale if top <= 0.0 else min(max_scale, SCALE_LIMIT / top)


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
    from ..subject import Subject
    from .engine import solve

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
    rtol = _check_rtol(rtol)
    kw["explain"] = False
    kw.setdefault("grid_tolerance", None)  # feasibility only: no grid-error check solves
    hi = _scale_bound(subject, float(max_scale))

    def feasible(k: float) -> bool | None:
        return _has_step(lambda: solve(_scaled_subject(subject, k), **kw))

    try:
        return _bisect(feasible, 1.0 / max_scale, hi, rtol)[0]
    except _NotFound as exc:
        hint = (
            _UNCONVERGED_HINT
            if exc.unconverged
            else "the limiting constraints are not (only) the ones strength scales. Try "
            "another step_length or more friction."
        )
        err = InfeasibleError(
            f"{exc.text('every strength scale factor multiplied by', hi)} (max_scale); {hint}"
        )
        err.proven = exc.proven
        raise err from None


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
    from .engine import solve

    if (
        isinstance(max_friction, bool)
        or not isinstance(max_friction, (int, float))
        or not 0.01 < max_friction <= FRICTION_LIMIT
    ):
        raise ConfigError(
            f"max_friction = {max_friction!r} is outside the valid range (0.01, "
            f"{FRICTION_LIMIT:g}]; it is the largest friction coefficient searched, e.g. 3."
        )
    rtol = _check_rtol(rtol)
    kw.pop("friction", None)
    kw["explain"] = False
    kw.setdefault("grid_tolerance", None)  # feasibility only: no grid-error check solves

    def feasible(mu: float) -> bool | None:
        return _has_step(lambda: solve(subject, friction=mu, **kw))

    try:
        return _bisect(feasible, 0.01, float(max_friction), rtol)[0]
    except _NotFound as exc:
        hint = (
            _UNCONVERGED_HINT
            if exc.unconverged
            else "the limiting constraints are not (only) friction. Try more strength or "
            "another step_length."
        )
        err = InfeasibleError(
            f"{exc.text('a friction coefficient of', max_friction)} (max_friction); {hint}"
        )
        err.proven = exc.proven
        raise err from None


# ---------------------------------------------------------------------------------- explain
def _families(binding) -> set[str]:
    return {str(b).split(":", 1)[0] for b in binding}


def explain_infeasible(err: InfeasibleError, subject, options) -> InfeasibleError:
    """The error of an infeasible solve, with the strength or friction that would allow a step.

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
        A new error with the same ``phase``, ``s`` and ``binding``, and ``strength_scale``,
        ``friction_required`` (float or None) and their ``*_reason`` set; ``str()`` of it
        states them. See the module docstring for which factor is searched.
    """
    from ..subject import Subject
    from .engine import solve_options
    from .options import SolveOptions

    if not isinstance(options, SolveOptions):
        raise ConfigError(f"explain_infeasible: options = {options!r} must be a SolveOptions.")
    if subject is None:
        subject = Subject.default()
    user_n = options.n_grid
    if isinstance(user_n, dict):  # stages per phase: keep the caller's grid
        n = user_n
        total = sum(int(v) for v in user_n.values())
    else:
        n = EXPLAIN_N_GRID if user_n is None else min(int(user_n), EXPLAIN_N_GRID)
        total = n if user_n is None else int(user_n)
    # Feasibility only: a fixed point converged to 0.1 % in ṡ decides it except within about
    # 0.1 % of the threshold, well inside EXPLAIN_RTOL; it saves a third of a feasible solve.
    # The caller's hook watches the caller's solve only.
    base = options.replace(
        explain=False, n_grid=n, tol=max(float(options.tol), EXPLAIN_TOL), callback=None,
        grid_tolerance=None,
    )  # fmt: skip

    def solve(who, **changes):
        return solve_options(who, base.replace(**changes))

    families = _families(getattr(err, "binding", ()) or ())
    want_friction = "friction" in families
    device = "prosthesis" in families
    want_strength = "torque" in families or not (want_friction or device)
    if options.toe in ("locked", "free"):
        toe_note = f" (toe={options.toe!r}: the toe limits are not scaled)"
    else:
        toe_note = ""

    k_value = k_reason = mu_value = mu_reason = None
    coarse = False
    parts = []
    if user_n is not None and total < COARSE_N_GRID:
        # A coarse grid alone can make a feasible step infeasible (one stage spans too much of
        # the path): one solve on the default grid tells.
        coarse = _has_step(lambda: solve(subject, n_grid=None, tol=options.tol)) is True
        if coarse:
            parts.append(
                f"A step exists on the default grid: n_grid = {user_n} is too coarse for this "
                f"step (use n_grid >= {COARSE_N_GRID}, or the default); any factor that follows "
                "is for the coarse grid."
            )
    stages = total if isinstance(n, dict) else n
    grid = f"bisection on a grid of {stages} stages, {100 * EXPLAIN_RTOL:g} %"
    if want_strength:
        hi = _scale_bound(subject, EXPLAIN_MAX_SCALE)

        def strong(k: float) -> bool | None:
            return _has_step(lambda: solve(_scaled_subject(subject, k)))

        try:
            k_value, k_lo, used = _bisect(
                strong, 1.0, hi, EXPLAIN_RTOL, lo_known_infeasible=True,
                max_solves=EXPLAIN_MAX_SOLVES,
            )  # fmt: skip
            parts.append(
                f"A step becomes possible with every strength scale factor multiplied by "
                f"{k_value:.3g} (none found at {k_lo:.3g}; {grid}, {used} solves){toe_note}."
            )
        except _NotFound as exc:
            k_reason = exc.text("every strength scale factor multiplied by", hi) + (
                "" if not exc.proven else
                " (the search bound): strength alone does not make this step possible"
            )  # fmt: skip
            parts.append(f"Strength: {k_reason}{toe_note}.")
        except ToppHumanError as exc:
            k_reason = f"the strength search failed: {type(exc).__name__}: {exc}"
            parts.append(f"Strength: {k_reason}.")
    else:
        k_reason = "not searched: no torque row binds at the bottleneck"
        if device:
            parts.append(
                "The prosthetic ankle's rows bind there (its law or its torque and power "
                "limits): muscle strength does not relax them; another prosthesis (stiffness, "
                "neutral angle, torque box or power) is needed."
            )
    mu0 = options.friction
    if want_friction and mu0 is None:
        mu_reason = "not searched: friction = None (no friction rows)"
    elif want_friction:
        mu0 = float(mu0)
        hi = EXPLAIN_MAX_FRICTION
        if mu0 >= hi:
            mu_reason = f"not searched: friction = {mu0:g} is already >= the search bound {hi:g}"
            parts.append(f"Friction: {mu_reason}.")
        else:

            def grippy(mu: float) -> bool | None:
                return _has_step(lambda: solve(subject, friction=mu))

            try:
                mu_value, mu_lo, used = _bisect(
                    grippy, mu0, hi, EXPLAIN_RTOL, lo_known_infeasible=True,
                    max_solves=EXPLAIN_MAX_SOLVES,
                )  # fmt: skip
                parts.append(
                    f"A step becomes possible with friction >= {mu_value:.3g} (none found at "
                    f"{mu_lo:.3g}; {grid}, {used} solves)."
                )
            except _NotFound as exc:
                mu_reason = exc.text("a friction coefficient of", hi) + (
                    "" if not exc.proven else
                    " (the search bound): friction alone does not make this step possible"
                )  # fmt: skip
                parts.append(f"Friction: {mu_reason}.")
            except ToppHumanError as exc:
                mu_reason = f"the friction search failed: {type(exc).__name__}: {exc}"
                parts.append(f"Friction: {mu_reason}.")
    else:
        mu_reason = "not searched: no friction row binds at the bottleneck"
    if k_value is None and mu_value is None:
        parts.append(
            "Try another step_length"
            + (", or both more strength and more friction" if want_friction else "")
            + "; solve(..., periodic=False) tells whether a single (non-repeating) step exists."
        )
    if (k_value is not None or mu_value is not None) and user_n is None:
        parts.append(
            "For the factor on your own grid use topp_human.minimum_strength_scale or "
            "topp_human.minimum_friction with n_grid."
        )
    out = InfeasibleError(f"{err} " + " ".join(parts))
    out.phase = getattr(err, "phase", None)
    out.s = getattr(err, "s", None)
    out.binding = tuple(getattr(err, "binding", ()) or ())
    out.strength_scale = k_value
    out.strength_scale_reason = k_reason
    out.friction_required = mu_value
    out.friction_reason = mu_reason
    out.grid_too_coarse = coarse
    for name in ("proven", "relaxation", "lower_bound", "upper_bound"):
        setattr(out, name, getattr(err, name, None))
    out.proven = bool(out.proven)
    return out
