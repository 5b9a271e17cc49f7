"""What an infeasible solve means, in words: the bottleneck, what is proven, what would help.

- :func:`bottleneck_error`: the error naming the phase, the path position s and the
  constraint rows that bind (or conflict) at the stage with the lowest maximum velocity;
- :func:`with_verdict`: that error with the sentence on what was proven (a relaxation or the
  exact model has no step) or not (the best lower and upper bounds);
- :func:`envelope_proof`: the error of a proof by the velocity envelope;
- :func:`explain_infeasible`: the error with the strength factor or friction coefficient at
  which a step becomes possible, found by the bisections of
  :mod:`topp_human.solver.search` on a solve callable.

Nothing here solves a step by itself: the searches are handed the solve they bisect on.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from ..constraints import remedies_of
from ..errors import ConfigError, InfeasibleError, ToppHumanError
from ..subject import Subject
from .options import SolveOptions
from .passes import LPBackend, stage_mvc
from .search import (
    COARSE_N_GRID,
    EXPLAIN_MAX_FRICTION,
    EXPLAIN_MAX_SCALE,
    EXPLAIN_MAX_SOLVES,
    EXPLAIN_N_GRID,
    EXPLAIN_RTOL,
    EXPLAIN_TOL,
    NotFound,
    bisect,
    has_step,
    scale_bound,
    scaled_subject,
)

logger = logging.getLogger(__name__)

__all__ = [
    "bottleneck_error",
    "envelope_proof",
    "explain_infeasible",
    "model_name",
    "with_verdict",
]


def model_name(torque_limits, velocity_dependent) -> str:
    """How an exact (velocity-independent) model is named in a proof of infeasibility."""
    if torque_limits == "anderson2007" and not velocity_dependent:
        return "static limits (velocity_dependent=False)"
    return f"torque_limits={torque_limits!r}"


def with_verdict(err, exact=False):
    """The error with a sentence on what was proven appended to its message.

    ``exact``: ``err.relaxation`` names the requested model itself (no velocity dependence),
    not a relaxation of Anderson's limits.
    """
    if err.proven and exact:
        what = (
            f"Proven on this grid: {err.relaxation} has no step (a model without velocity "
            "dependence: the solve is exact for it)."
        )
    elif err.proven:
        what = (
            f"Proven on this grid: the {err.relaxation} relaxation of Anderson's limits has no "
            "step, so Anderson's limits have none."
        )
    else:
        lower = (
            "none (no step that meets the limits was found)"
            if err.lower_bound is None
            else f"{3.6 * err.lower_bound:.4g} km/h (the last verified step)"
        )
        upper = (
            ""
            if err.upper_bound is None
            else f"; the {err.relaxation} relaxation allows up to {3.6 * err.upper_bound:.4g} km/h"
        )
        what = f"Not proven: a step may exist but none was found. Best lower bound: {lower}{upper}."
    out = InfeasibleError(f"{err} {what}")
    for name in (
        "phase", "s", "binding", "proven", "relaxation", "lower_bound", "upper_bound",
    ):  # fmt: skip
        setattr(out, name, getattr(err, name))
    return out


def envelope_proof(exc, problem, torque_limits):
    """The user's error for a proof by the velocity envelope (``exc``, proven) on ``problem``.

    It names where the step is impossible: the relaxation's own phase, s and rows where its
    sets emptied, else (its periodic search found none) the bottleneck of the stages without a
    reference. Returns a proven :class:`InfeasibleError` with its verdict.
    """
    if exc.phase is None:  # the relaxation's periodic search: name its bottleneck
        err = bottleneck_error(exc, problem.stages(None), 0, torque_limits, problem.backend)
    else:  # where the relaxation's own sets emptied (phase, s and rows are in exc)
        err = InfeasibleError(f"{exc} (torque_limits={torque_limits!r}).")
        err.phase, err.s, err.binding = exc.phase, exc.s, exc.binding
    err.proven, err.relaxation = True, exc.relaxation
    return with_verdict(err)


def bottleneck_error(exc, stages, iteration, torque_limits, backend=None):
    """An InfeasibleError naming the phase, s and the binding constraints at the bottleneck.

    The bottleneck is the stage with the lowest maximum velocity (or an empty one). For an empty
    stage, the conflicting constraints are those binding at the least-infeasible point: the
    solution of ``min t`` subject to ``G y <= h + t r`` (rows scaled by their size r).
    """
    backend = backend or LPBackend()
    mvc = [stage_mvc(stages, i, backend) for i in range(len(stages.G))]
    mvc = [-math.inf if x is None else x for x in mvc]
    i = int(np.argmin(mvc))
    G, h = stages.G[i], stages.h[i]
    names = stages.names[stages.phase_index[i]]
    m = len(names)
    r = 1.0 + np.abs(G).sum(axis=1)
    nv = G.shape[1]
    if math.isfinite(mvc[i]):
        c = np.zeros(nv)
        c[1] = -1.0
        y = backend.solve(c, G, h + 1e-9 * r)
        slack = (h - G @ y) / r
        kind = "bind"
    else:
        G1 = np.hstack([G, -r[:, None]])
        c = np.zeros(nv + 1)
        c[-1] = 1.0
        y = backend.solve(c, G1, h)
        slack = (h - G @ y[:nv]) / r - y[-1]
        kind = "conflict"
    order = np.argsort(slack)
    binding = [names[j % m] for j in order[:8] if j < 2 * m and slack[j] < 1e-6]
    binding = list(dict.fromkeys(binding))
    phase = stages.phases[stages.phase_index[i]].label
    where = (
        f"ṡ_max = {math.sqrt(max(mvc[i], 0.0)):.3f} /s"
        if math.isfinite(mvc[i])
        else "no admissible (s̈, ṡ²) at all"
    )
    msg = (
        f"{exc} (fixed-point iteration {iteration}, torque_limits={torque_limits!r}). "
        f"The bottleneck is in {phase} at s = {stages.s[i]:.4f} ({where}), where "
        f"{', '.join(binding) or 'no single row'} {kind}."
    )
    err = InfeasibleError(msg)
    err.phase = phase
    err.s = float(stages.s[i])
    err.binding = tuple(binding)
    err.proven = False
    return err


# ---------------------------------------------------------------------------------- explain
def binding_families(binding) -> set[str]:
    return {str(b).split(":", 1)[0] for b in binding}


def explain_infeasible(err: InfeasibleError, subject, options, solve_options) -> InfeasibleError:
    """The error of an infeasible solve, with the strength or friction that would allow a step.

    The factors are found by bisection (:func:`~topp_human.solver.search.bisect`) on whether
    ``solve_options`` finds a step; :func:`topp_human.solver.required.explain_infeasible` hands
    it :func:`topp_human.solver.engine.solve_options`.

    Parameters
    ----------
    err : InfeasibleError
        The error of :func:`~topp_human.solve` (with ``phase``, ``s``, ``binding``).
    subject : Subject or None
        The subject of that solve (None: the default subject).
    options : SolveOptions
        The options of that solve.
    solve_options : callable
        ``solve_options(subject, options) -> Result``, the solve bisected on (it raises
        :class:`~topp_human.InfeasibleError` without a step).

    Returns
    -------
    InfeasibleError
        A new error with the same ``phase``, ``s`` and ``binding``, and ``strength_scale``,
        ``friction_required`` (float or None) and their ``*_reason`` set; ``str()`` of it
        states them. :mod:`topp_human.solver.required` says which factor is searched.
    """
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

    # what relaxes the binding rows, as their families declare it (PathConstraint.remedies)
    knobs = remedies_of(getattr(err, "binding", ()) or ())
    want_friction = "friction" in knobs
    device = "device" in knobs
    want_strength = "strength" in knobs or not (want_friction or device)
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
        coarse = has_step(lambda: solve(subject, n_grid=None, tol=options.tol)) is True
        if coarse:
            parts.append(
                f"A step exists on the default grid: n_grid = {user_n} is too coarse for this "
                f"step (use n_grid >= {COARSE_N_GRID}, or the default); any factor that follows "
                "is for the coarse grid."
            )
    stages = total if isinstance(n, dict) else n
    grid = f"bisection on a grid of {stages} stages, {100 * EXPLAIN_RTOL:g} %"
    if want_strength:
        hi = scale_bound(subject, EXPLAIN_MAX_SCALE)

        def strong(k: float) -> bool | None:
            return has_step(lambda: solve(scaled_subject(subject, k)))

        try:
            k_value, k_lo, used = bisect(
                strong, 1.0, hi, EXPLAIN_RTOL, lo_known_infeasible=True,
                max_solves=EXPLAIN_MAX_SOLVES,
            )  # fmt: skip
            parts.append(
                f"A step becomes possible with every strength scale factor multiplied by "
                f"{k_value:.3g} (none found at {k_lo:.3g}; {grid}, {used} solves){toe_note}."
            )
        except NotFound as exc:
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
                return has_step(lambda: solve(subject, friction=mu))

            try:
                mu_value, mu_lo, used = bisect(
                    grippy, mu0, hi, EXPLAIN_RTOL, lo_known_infeasible=True,
                    max_solves=EXPLAIN_MAX_SOLVES,
                )  # fmt: skip
                parts.append(
                    f"A step becomes possible with friction >= {mu_value:.3g} (none found at "
                    f"{mu_lo:.3g}; {grid}, {used} solves)."
                )
            except NotFound as exc:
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
