"""Bisections on whether a solve finds a step: the searches behind "how much stronger, how
much more friction" (:mod:`topp_human.required`, :func:`~topp_human.solver.diagnosis.
explain_infeasible`).

Every search is handed the solve it bisects on (a callable), so this module sits below the
solve of :mod:`topp_human.api` and never imports it.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace

from ..errors import (
    ConfigError,
    ConvergenceError,
    InfeasibleError,
    VerificationError,
)

logger = logging.getLogger(__name__)

__all__ = [
    "UNPROVEN",
    "NotFound",
    "bisect",
    "check_rtol",
    "has_step",
    "scale_bound",
    "scaled_subject",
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
class Unproven:
    """The answer of a solve that found no step without proving that none exists."""

    def __bool__(self):  # "no step found" wherever a plain truth value is asked for
        return False

    def __repr__(self):
        return "UNPROVEN"


#: See :class:`Unproven`.
UNPROVEN = Unproven()


def has_step(fn):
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
        return False if exc.verdict.proven else UNPROVEN
    except VerificationError:
        return True
    except ConvergenceError as exc:
        logger.info("no answer (fixed point did not converge: %s)", exc)
        return None
    return True


class NotFound(Exception):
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
UNCONVERGED_HINT = (
    "raise max_iterations, or try velocity_dependent=False for the angle-dependent limits alone."
)


#: When the fixed point does not converge at the search's upper bound, the bound is divided by
#: this factor until a solve gives an answer.
BOUND_STEP = 1.5


def bisect(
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
    A None at the upper bound lowers the bound by :data:`BOUND_STEP` until a solve answers;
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
    NotFound
        If ``hi`` (or the highest value that gave an answer) is infeasible.
    """
    solves = 1
    top = feasible(hi)
    unconverged = False
    while top is None:
        unconverged = True
        if hi / BOUND_STEP <= lo:
            raise NotFound(None, unconverged=True)
        hi /= BOUND_STEP
        solves += 1
        top = feasible(hi)
    if not top:
        raise NotFound(hi, unconverged=unconverged, unproven=top is UNPROVEN)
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


def check_rtol(rtol) -> float:
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 1e-6 <= rtol <= 0.5:
        raise ConfigError(
            f"rtol = {rtol!r} is outside the valid range [1e-06, 0.5]; it is the relative "
            "precision of the bisection (e.g. 0.01 for 1 %)."
        )
    return float(rtol)


def scaled_subject(subject, k: float):
    """The subject with every active-torque factor and both toe limits multiplied by k."""
    toe = subject.strength.toe
    return subject.replace(
        strength_scale={key: v * k for key, v in subject.strength.scale.items()},
        toe_limits=replace(toe, flexion=toe.flexion * k, extension=toe.extension * k),
    )


def scale_bound(subject, max_scale: float) -> float:
    """Largest k <= max_scale that keeps every scale factor within :data:`SCALE_LIMIT`."""
    top = max(subject.strength.scale.values())
    return max_scale if top <= 0.0 else min(max_scale, SCALE_LIMIT / top)
