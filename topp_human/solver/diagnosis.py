"""What an infeasible solve means: the bottleneck, what is proven, what would help, as a
:class:`~topp_human.errors.Verdict` (the message of its error is built from it).

- :func:`bottleneck_error`: the verdict naming the phase, the path position s and the
  constraint rows that bind (or conflict) at the stage with the lowest maximum velocity;
- :func:`with_verdict`: that verdict stating what was proven (a relaxation or the exact model
  has no step) or not (the best lower and upper bounds);
- :func:`envelope_proof`: the verdict of a proof by the velocity envelope;
- :func:`explain_infeasible`: the verdict with the strength factor or friction coefficient at
  which a step becomes possible (its :class:`~topp_human.errors.Explanation`), found by the
  bisections of :mod:`topp_human.solver.search` on a solve callable.

Every function takes and returns frozen verdicts; nothing here raises a "no step" nor solves a
step by itself: the searches are handed the solve they bisect on.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace

import numpy as np

from ..constraints import remedies_of
from ..errors import Bottleneck, ConfigError, Explanation, ToppHumanError, Verdict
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


def with_verdict(verdict: Verdict, exact: bool = False) -> Verdict:
    """The verdict stating what was proven (its message gets the sentence,
    :meth:`~topp_human.errors.Verdict.proof_sentence`).

    ``exact``: ``verdict.relaxation`` names the requested model itself (no velocity
    dependence), not a relaxation of Anderson's limits.
    """
    return replace(verdict, stated=True, exact=exact)


def envelope_proof(verdict: Verdict, problem, torque_limits) -> Verdict:
    """The user's verdict for a proof by the velocity envelope (``verdict``, proven) on
    ``problem``.

    It names where the step is impossible: the relaxation's own phase, s and rows where its
    sets emptied, else (its periodic search found none) the bottleneck of the stages without a
    reference. Returns a proven :class:`~topp_human.errors.Verdict` that states it, with the
    relaxation's bounds and certificate.
    """
    if verdict.bottleneck is None:  # the relaxation's periodic search: name its bottleneck
        out = bottleneck_error(verdict, problem.stages(None), 0, torque_limits, problem.backend)
    else:  # where the relaxation's own sets emptied (its bottleneck, named by its cause)
        out = Verdict(
            cause=verdict.message,
            context=f"torque_limits={torque_limits!r}",
            bottleneck=verdict.bottleneck,
        )
    out = replace(
        out, proven=True, relaxation=verdict.relaxation, bounds=verdict.bounds,
        certificate=verdict.certificate,
    )  # fmt: skip
    return with_verdict(out)


def bottleneck_error(cause, stages, iteration, torque_limits, backend=None) -> Verdict:
    """A verdict (not proven) naming the phase, s and the binding constraints at the
    bottleneck, after ``cause`` (a :class:`~topp_human.errors.Verdict`, or its words).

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
    sdot_max = math.sqrt(max(mvc[i], 0.0)) if math.isfinite(mvc[i]) else None
    return Verdict(
        cause=str(cause),
        context=f"fixed-point iteration {iteration}, torque_limits={torque_limits!r}",
        bottleneck=Bottleneck(phase, float(stages.s[i]), tuple(binding), kind, sdot_max),
    )


# ---------------------------------------------------------------------------------- explain
def explain_infeasible(verdict: Verdict, subject, options, solve_options) -> Verdict:
    """The verdict of an infeasible solve, with the strength or friction that would allow a
    step.

    The factors are found by bisection (:func:`~topp_human.solver.search.bisect`) on whether
    ``solve_options`` finds a step; :func:`topp_human.required.explain_infeasible` hands
    it :func:`topp_human.api.solve_options`.

    Parameters
    ----------
    verdict : Verdict
        The verdict of the solve (its bottleneck's binding rows say what is searched).
    subject : Subject or None
        The subject of that solve (None: the default subject).
    options : SolveOptions
        The options of that solve.
    solve_options : callable
        ``solve_options(subject, options) -> Result``, the solve bisected on (it raises
        :class:`~topp_human.InfeasibleError` without a step).

    Returns
    -------
    Verdict
        The same verdict with its :class:`~topp_human.errors.Explanation`
        (``strength_scale``, ``friction_required``, float or None, their ``*_reason`` and the
        sentences its message ends with). :mod:`topp_human.required` says which factor
        is searched.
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
    knobs = remedies_of(verdict.binding)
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
    explanation = Explanation(
        strength_scale=k_value,
        strength_scale_reason=k_reason,
        friction_required=mu_value,
        friction_reason=mu_reason,
        grid_too_coarse=coarse,
        sentences=tuple(parts),
    )
    return replace(verdict, explanation=explanation)
