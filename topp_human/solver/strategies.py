"""The solve of one step on one grid: the velocity fixed point around the engine's passes.

:func:`solve_step` builds the problem (:func:`~topp_human.solver.problem.build_problem`),
replaces the torque limits by their constant box for ``torque_limits="constant"``, and runs:

- without velocity dependence, one exact solve (:func:`exact_model`);
- else the fixed point named by ``options.fixed_point`` from the registry
  :data:`FIXED_POINTS`: ``"restriction"`` (:func:`restriction_fixed_point`, the default: a
  climb through verified steps, with the velocity envelope to prove that none exists) or
  ``"tangent"`` (:func:`tangent_fixed_point`, the earlier iteration).

It returns a :class:`StepSolution` (the data a :class:`~topp_human.Result` is built from);
the solve of :mod:`topp_human.api` builds the Result, refines the grid and explains
an infeasibility. :func:`fixed_point_step` stops before what only a Result needs (a
:class:`PendingStep`, whose speed is final): the grid-error check uses it for its speed.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from ..constraints.base import Secant
from ..errors import ConvergenceError, NoStep, Verdict
from .assembly import step_clock
from .diagnosis import bottleneck_error, envelope_proof, model_name, with_verdict
from .fixed_point import (
    RHO_START,
    WARM_SAFETY,
    climb,
    envelope_candidates,
    feasible_start,
    held_by_true_limits,
    per_phase,
    settled,
    static_candidates,
    step_time,
    warm_change_estimate,
)
from .options import SolveOptions
from .passes import continuous_accelerations
from .problem import build_problem
from .relaxation import constant_box, solve_envelope, speed_bounds

logger = logging.getLogger(__name__)

#: Where the static solve's first start window has no verified step, the velocity envelope's
#: bound tightening (:func:`~topp_human.solver.relaxation.speed_bounds`) runs this many rounds
#: first, then the static shape's second window is tried, and only without a step there the
#: tightening goes on (to the same bounds) to the envelope's solve and its windows. The
#: envelope's proofs that no step exists came in rounds 0 to 2 on 78 drawn people of five
#: groups (29 of them with an envelope), its bounds of a step took 5 or 6 rounds; what a step
#: in the second window saves is measured in ``docs/benchmarks.md`` (issue 20's tenth step,
#: ``python benchmarks/envelope_order.py``). None: the whole envelope first, then the second
#: window among its others (the order until 2026-12-24).
EARLY_ENVELOPE_ROUNDS = 3

__all__ = [
    "EARLY_ENVELOPE_ROUNDS",
    "FIXED_POINTS",
    "PendingStep",
    "StepSolution",
    "exact_model",
    "fixed_point_step",
    "restriction_fixed_point",
    "solve_step",
    "tangent_fixed_point",
    "tangent_stages",
    "warm_candidates",
]


@dataclass(frozen=True)
class StepSolution:
    """What one solve of a step on one grid found: the arguments of
    :func:`~topp_human.result.build_result`.

    Attributes
    ----------
    subject : Subject
    path : StepPath
    model : PlanarHumanModel
    stages : Stages
        The stage problems of the returned profile (tangents exact at the step).
    profile : Profile
        ṡ² [1/s²], s̈ [1/s²] and the free variables at the grid points.
    controllable : ndarray, shape (N + 1, 2)
        The controllable sets [1/s²].
    constraints : list of PathConstraint
        The families of the solve.
    iterations : int
        Solves of the fixed point [-].
    timings : dict of str to float
        Wall time per part [s] (``path``, ``assembly``, ``passes``, ``result``).
    settings : dict
        The settings recorded in the Result (plain values).
    steps : int
        1 (a step) or 2 (a stride).
    elapsed : float
        Wall time of the solve [s] (the Result's ``solve_time``).
    """

    subject: object
    path: object
    model: object
    stages: object
    profile: object
    controllable: object
    constraints: list
    iterations: int
    timings: dict
    settings: dict
    steps: int
    elapsed: float = 0.0


def exact_model(problem, torque_limits, velocity_dependent):
    """One solve of a model without velocity dependence (exact for that model).

    Where the periodic search finds no step, :meth:`StepProblem.certify` decides: an empty
    controllable set or clarabel's certificate of primal infeasibility give ``proven = True``
    with the model named (and the certificate kept in the verdict); a step found by the SOCP
    is used.
    """
    stages = problem.stages(None)
    try:
        prof, K, _ = problem.solve_stages(stages, rescue=True)
    except NoStep as exc:
        certificate = exc.verdict.certificate
        proven = certificate is not None
        verdict = replace(
            bottleneck_error(exc.verdict, stages, 0, torque_limits, problem.backend),
            proven=proven,
            relaxation=model_name(torque_limits, velocity_dependent) if proven else None,
            certificate=certificate,
        )
        raise NoStep(with_verdict(verdict, exact=True)) from exc
    return stages, prof, K, 1


def tangent_fixed_point(problem, torque_limits, tol, max_iterations):
    """The earlier fixed point (``fixed_point="tangent"``): tangents at the previous iterate.

    Iteration 0 uses the static limits; iteration k linearises every velocity-dependent row
    around the previous iterate's x (tangent, exact there); stop when ``max |Δṡ| / ṡ < tol``.
    An iterate is not checked against the true limits (only the converged one is, by
    ``Result.verify``), and an iteration can leave no admissible motion although the previous
    iterate was admissible: it is then redone once with the secant through the static limits
    (a :class:`~topp_human.constraints.base.Secant` reference; the families are not changed).
    It proves nothing: its infeasibility has ``proven = False``.
    """
    x_ref = v_guess = None
    history = []
    secant_fallbacks = 0
    secant = False
    change = math.inf
    for it in range(max_iterations):
        while True:
            ref = None if x_ref is None else [Secant(x) for x in x_ref] if secant else x_ref
            stages = problem.stages(ref)
            try:
                prof, K, v = problem.solve_stages(stages, v_guess)
                break
            except NoStep as exc:
                if x_ref is None or secant:
                    verdict = bottleneck_error(exc.verdict, stages, it, torque_limits,
                                               problem.backend)  # fmt: skip
                    raise NoStep(with_verdict(verdict)) from exc
                secant_fallbacks += 1
                logger.info("iteration %d infeasible with tangent limits; secant instead", it)
                secant = True
        if secant and secant_fallbacks < 2:
            secant = False
        sdot = np.sqrt(prof.x)
        if history:
            prev = history[-1]
            change = float(np.max(np.abs(sdot - prev) / np.maximum(sdot, 1e-12)))
            logger.info("fixed point iteration %d: max |dsdot|/sdot = %.3g", it, change)
            if change < tol:
                history.append(sdot)
                break
        history.append(sdot)
        x_ref = per_phase(problem.prepared, prof.x)
        v_guess = v
    else:
        raise ConvergenceError(
            f"the velocity fixed point did not converge in {max_iterations} iterations "
            f"(last max |Δṡ|/ṡ = {change:.3g} > tol = {tol:g}); raise max_iterations or "
            "check the limits' velocity dependence"
        )
    speeds = tuple(
        problem.steps
        * problem.path.step_length
        / float(np.sum(2.0 * stages.delta / (h[1:] + h[:-1])))
        for h in history
    )
    info = {
        "fixed_point": "tangent",
        "secant_fallbacks": secant_fallbacks,
        "iterate_speeds": speeds,
    }
    return stages, prof, K, len(history), info


def _grid_points(problem) -> np.ndarray:
    """The grid points of a problem's stages, shape (N + 1,) (phase boundaries once)."""
    prepared = problem.prepared
    return np.concatenate([prepared[0].s[:1], *(ph.s[1:] for ph in prepared)])


def warm_candidates(problem, warm):
    """The start window of a solve warmed by the Result ``warm`` of another grid: its ṡ²
    interpolated (linearly in s) to this grid, x_w, gives the window ``[0, x_w (1 +
    RHO_START)²]`` anchored at x_w (the climb's first window, opened down to 0: a start).
    Any step it has meets the true limits (a restriction, re-checked as every start), and
    lies near the fixed point when x_w does, so the climb from it takes fewer solves than
    from the static solve's start. Nothing is yielded when ``warm`` does not fit (another
    unit, or a profile that stops).

    Yields ``(label, lo, hi, anchor)`` as
    :func:`~topp_human.solver.fixed_point.static_candidates`.
    """
    s = _grid_points(problem)
    s_w, sdot_w = np.asarray(warm.s, dtype=float), np.asarray(warm.sdot, dtype=float)
    if s_w.size < 2 or abs(s_w[0] - s[0]) > 1e-12 or abs(s_w[-1] - s[-1]) > 1e-12:
        return
    if not np.all(np.isfinite(sdot_w)) or np.any(sdot_w <= 0.0):
        return
    x_w = np.interp(s, s_w, sdot_w**2)
    yield "[0, x_w (1 + rho)²], anchor x_w (warm)", 0.0 * x_w, x_w * (1.0 + RHO_START) ** 2, x_w


def restriction_fixed_point(problem, torque_limits, tol, max_iterations, callback, warm=None):
    """The default fixed point, returning ``(stages, profile, K, solves, info)``: a climb
    through verified steps; ``stages`` have the tangents at the step (exact there). See
    :func:`_climb_to_fixed_point` for the algorithm."""
    _, prof, K, solves, info, _ = _climb_to_fixed_point(
        problem, torque_limits, tol, max_iterations, callback, warm
    )
    return tangent_stages(problem, prof), prof, K, solves, info


def tangent_stages(problem, profile):
    """The stage problems with every velocity-dependent row's tangent at ``profile.x``
    (exact at the step): the stages a :class:`~topp_human.Result` of a restriction step is
    built from."""
    return problem.stages(per_phase(problem.prepared, np.asarray(profile.x, dtype=float)))


def _climb_to_fixed_point(
    problem, torque_limits, tol, max_iterations, callback, warm=None, quick=False
):
    """:func:`restriction_fixed_point` returning the climb's last stages (restricted rows)
    instead of the tangent stages (a grid-error check needs its step's speed only,
    :func:`fixed_point_step`), and an :class:`_Early` (or None).

    The default fixed point: a climb through verified steps (see
    :mod:`topp_human.solver.fixed_point`), with the velocity envelope
    (:mod:`topp_human.solver.relaxation`) to prove that no step exists.

    0. With ``warm`` (the Result of the same problem on another grid: the grid-error check's
       coarser solve), the first start is tried on the window around its profile
       (:func:`warm_candidates`); with a verified step there, step 1 is skipped. With
       ``quick`` too, that start is the step returned, without step 3, where the warm
       result's climb puts the next change below ``tol / WARM_SAFETY``
       (:func:`~topp_human.solver.fixed_point.warm_change_estimate`) and the rows that bind
       it lie on the true limits there (:func:`~topp_human.solver.fixed_point.binding_gap`
       at most ``BINDING_GAP``); the :class:`_Early`
       returned with it lets :meth:`PendingStep.converged` climb on from it.
    1. The static solve gives the shape of a first start window; the first start is tried on
       it (:func:`~topp_human.solver.fixed_point.feasible_start`).
    2. Without a start, :data:`EARLY_ENVELOPE_ROUNDS` rounds of the velocity envelope's bound
       tightening run (an empty window there is a proof), then the static shape's second
       window is tried; without a step there either, the tightening goes on from those rounds
       and the velocity envelope decides: no step there is a proof
       (``proven = True``); else its fastest step and its speed bounds give further start
       windows (and the static shape more), with the SOCP to rescue the periodic search.
    3. From the start, :func:`~topp_human.solver.fixed_point.climb` climbs to the fixed point.
       Without any start the error says that a step may exist but none was found.
    """
    length = problem.steps * problem.path.step_length  # the periodic unit's [m]
    solves = 0
    static_exc = None
    start = None
    if warm is not None:  # a solve on another grid: its profile gives the first window
        window = list(warm_candidates(problem, warm))
        start, tried = feasible_start(problem, window)
        solves += tried
        if start is None:
            logger.info("the warm start window has no verified step; starting from static")
        elif quick and (est := _warm_estimate(problem, start, window[0], warm, tol)):
            early = _Early(start, est, tol, solves, max_iterations, callback)
            return start.stages, start.profile, start.K, solves, early.info(length), early
    shape = None
    if start is None:
        try:
            _, prof_s, _, _ = problem.solve(None)
            shape = prof_s.x
            start, tried = feasible_start(problem, list(static_candidates(shape))[:1])
            solves += 1 + tried
        except NoStep as exc:  # not a proof: the static limits are no relaxation
            static_exc, shape, start = exc, None, None
            solves += 1
    if start is None:
        try:
            bounds = None
            if shape is not None and EARLY_ENVELOPE_ROUNDS is not None:
                # the early rounds (where the proofs came), then the static second window
                bounds = speed_bounds(problem, problem.periodic, rounds=EARLY_ENVELOPE_ROUNDS)
                start, tried = feasible_start(problem, list(static_candidates(shape))[1:2])
                solves += tried
            if start is None:  # the tightening goes on from the early rounds' bounds
                bounds = speed_bounds(problem, problem.periodic, start=bounds)
                st_e, prof_e, _, _, bounds = solve_envelope(problem, bounds=bounds)
        except NoStep as exc:
            if not exc.verdict.proven:
                raise
            raise NoStep(envelope_proof(exc.verdict, problem, torque_limits)) from exc
    if start is None:
        candidates = list(envelope_candidates(prof_e.x, bounds.lb, bounds.ub))
        if shape is not None:
            candidates += list(static_candidates(shape))[1:]
        start, tried = feasible_start(problem, candidates, rescue=True)
        solves += 1 + tried
        if start is None:
            cause = (
                Verdict("no start window had a step that meets the true limits")
                if static_exc is None
                else static_exc.verdict
            )
            verdict = replace(
                bottleneck_error(cause, st_e, 0, torque_limits, problem.backend),
                proven=False,
                relaxation="velocity envelope",
                lower_bound=None,
                upper_bound=length / step_time(st_e, prof_e.x),
            )
            raise NoStep(with_verdict(verdict)) from static_exc
    return (*_climb_from(problem, start, solves, tol, max_iterations, callback), None)


def _climb_from(problem, start, solves, tol, max_iterations, callback):
    """Step 3 of :func:`_climb_to_fixed_point`: the climb from the verified ``start``, after
    ``solves`` solves, to ``(stages, profile, K, solves, info)``."""
    length = problem.steps * problem.path.step_length  # the periodic unit's [m]
    state, history, converged, climbed, stalled, changes = climb(
        problem, start, tol, max_iterations, callback
    )
    solves += climbed
    if stalled is not None:
        raise ConvergenceError(
            f"the velocity fixed point stalled at climb iteration {stalled}: no step of the "
            "restricted problem passed the re-check against the true limits, even with "
            f"narrower windows; its last verified step walks at {3.6 * length / history[-1]:.6g} "
            "km/h (a lower bound on the speed); raising max_iterations will not help, another "
            "n_grid or solver may"
        )
    if not converged:
        raise ConvergenceError(
            f"the velocity fixed point did not converge in {max_iterations} iterations; its "
            f"last verified step walks at {3.6 * length / history[-1]:.6g} km/h (a lower bound "
            "on the speed); raise max_iterations"
        )
    info = {
        "fixed_point": "restriction",
        "secant_fallbacks": 0,
        "iterate_speeds": tuple(length / t for t in history),
        "climb_changes": tuple(changes),
    }
    return state.stages, state.profile, state.K, solves, info


@dataclass(frozen=True)
class _Early:
    """A grid-error check's warm start taken as its fixed point by the estimate
    (:func:`_warm_estimate`): what :meth:`PendingStep.converged` needs to climb on from it."""

    start: object  # the verified warm start (fixed_point._State)
    estimate: float  # the estimated next change [-]
    tol: float
    solves: int  # solves so far
    max_iterations: int
    callback: object

    def info(self, length) -> dict:
        """The settings' fixed-point entries of the accepted start (``length`` [m]: the
        periodic unit's)."""
        return {
            "fixed_point": "restriction",
            "secant_fallbacks": 0,
            "iterate_speeds": (length / step_time(self.start.stages, self.start.x),),
            "climb_changes": (),
            "warm_change_estimate": self.estimate,
        }


def _warm_estimate(problem, start, window, warm, tol) -> float | None:
    """The estimated next change [-] of the verified warm ``start`` of ``window`` (``(label,
    lo, hi, anchor)``) where it lets the start stand for the fixed point: the warm Result's
    climb puts it below ``tol`` by the factor
    :data:`~topp_human.solver.fixed_point.WARM_SAFETY`
    (:func:`~topp_human.solver.fixed_point.warm_change_estimate`), the start meets every
    family the climb cannot restrict (:func:`~topp_human.solver.fixed_point.settled`), and
    every row that binds it lies within :data:`~topp_human.solver.fixed_point.BINDING_GAP` of
    the true limits there (:func:`~topp_human.solver.fixed_point.held_by_true_limits`: no
    chord of the wide window holds it back); else None."""
    _, _, hi, anchor = window
    est = warm_change_estimate(warm.settings.get("climb_changes", ()), start.x, anchor, hi)
    if est is None or not WARM_SAFETY * est < tol or not settled(problem, start):
        logger.info("warm start: next change estimated at %s; climbing", est)
        return None
    if not held_by_true_limits(problem, start, "warm start"):
        return None
    logger.info("warm start taken as the fixed point: next change estimated at %.3g", est)
    return float(est)


def _settings(problem, options: SolveOptions, n_grid, info) -> dict:
    """The settings recorded in a Result (plain values, JSON-friendly)."""
    path = problem.path
    return {
        "step_length": path.step_length,
        "pattern": getattr(path.pattern, "name", None),
        "friction": None if options.friction is None else float(options.friction),
        "torque_limits": options.torque_limits,
        "n_grid": n_grid,
        "solver": problem.backend.name,
        "periodic": options.periodic,
        "engine": options.engine,
        "tol": options.tol,
        "zmp": options.zmp,
        "velocity_dependent": options.velocity_dependent,
        "toe": options.toe,
        "rear_toe": options.rear_toe,
        "path_fit": options.path_fit,
        "steps": problem.steps,
        "prosthesis": tuple(repr(p) for p in problem.subject.prosthesis),
        "constraints": tuple(c.family for c in problem.constraints),
        "grid_tolerance": options.grid_tolerance,
        **info,
    }


def solve_step(subject, options: SolveOptions, n_grid, warm=None) -> StepSolution:
    """One solve on ``n_grid`` stages, without building its Result.

    :func:`fixed_point_step`, then :meth:`PendingStep.finish`.

    Parameters
    ----------
    subject : Subject or None
        None: :meth:`~topp_human.Subject.default`.
    options : SolveOptions
    n_grid : int or dict
        Stages over the step, or per phase.
    warm : Result or PendingStep, optional
        A solve of the same problem on another grid (the grid-error check's coarser solve),
        whose profile gives the velocity fixed point its first start window
        (:func:`restriction_fixed_point`).

    Returns
    -------
    StepSolution

    Raises
    ------
    NoStep
        No step, with its :class:`~topp_human.errors.Verdict`
        (:mod:`topp_human.solver.diagnosis`); :func:`~topp_human.solve` raises it as an
        :class:`~topp_human.InfeasibleError`.
    ConvergenceError
        The velocity fixed point did not converge.
    """
    return fixed_point_step(subject, options, n_grid, warm).finish()


@dataclass(frozen=True)
class PendingStep:
    """The step of one solve on one grid as the velocity fixed point returns it, before what
    only its :class:`~topp_human.Result` needs: the tangent stages at the step, the
    continuous s̈ and forces (:func:`~topp_human.solver.passes.continuous_accelerations`).

    Its speed is already final: those change neither ṡ nor the stage widths. A grid-error
    check whose solve does not become the result needs nothing more
    (:func:`topp_human.api.solve`); :meth:`finish` gives the rest.

    Attributes
    ----------
    problem : StepProblem
    stages : Stages
        The stage problems that gave the profile.
    retangent : bool
        Whether the Result's stages are the tangents at the profile's x
        (:func:`tangent_stages`, built by :meth:`finish`; the restriction's last stages have
        its restricted rows) rather than ``stages``.
    profile : Profile
        ṡ² [1/s²] and s̈ [1/s²] at the grid points, the stage solutions as the passes left
        them.
    controllable : ndarray, shape (N + 1, 2)
    iterations : int
    settings : dict
    elapsed : float
        Wall time of the solve so far [s].
    early : object or None
        Set when the step is a grid-error check's warm start taken as the fixed point by the
        estimate (:func:`fixed_point_step` with ``quick``): its speed is then within about
        the estimated change (``settings["warm_change_estimate"]``, below ``tol /
        WARM_SAFETY``) of the fixed point's; :meth:`converged` climbs on. None for a step the
        climb ended.
    """

    problem: object
    stages: object
    retangent: bool
    profile: object
    controllable: object
    iterations: int
    settings: dict
    elapsed: float
    early: object = None

    @property
    def s(self) -> np.ndarray:
        """The grid points [-], shape (N + 1,) (as :attr:`Result.s <topp_human.Result.s>`)."""
        return self.stages.s

    @property
    def sdot(self) -> np.ndarray:
        """ṡ at the grid points [1/s], shape (N + 1,) (as :attr:`Result.sdot
        <topp_human.Result.sdot>`)."""
        return np.sqrt(np.maximum(self.profile.x, 0.0))

    @property
    def step_time(self) -> float:
        """Time of one step [s], as :func:`~topp_human.result.build_result` computes it (the
        same operations in the same order, so the same value to the last bit)."""
        _, _, t = step_clock(self.stages.delta, self.profile.x)
        return float(t[-1]) / self.problem.steps

    @property
    def average_speed(self) -> float:
        """Average walking speed [m/s] (as :attr:`Result.average_speed
        <topp_human.Result.average_speed>`)."""
        return self.problem.path.step_length / self.step_time

    def converged(self) -> PendingStep:
        """This step climbed to the fixed point from its accepted warm start (:attr:`early`):
        the same climb, from the same start, as a solve without ``quick``, so the same step
        to the last bit; ``self`` when the climb already ended it."""
        if self.early is None:
            return self
        t0 = time.perf_counter()
        early = self.early
        stages, prof, K, solves, info = _climb_from(
            self.problem, early.start, early.solves, early.tol, early.max_iterations,
            early.callback,
        )  # fmt: skip
        settings = {k: v for k, v in self.settings.items() if k != "warm_change_estimate"}
        return replace(
            self,
            stages=stages,
            profile=prof,
            controllable=K,
            iterations=solves,
            settings={**settings, **info},
            elapsed=self.elapsed + time.perf_counter() - t0,
            early=None,
        )

    def finish(self) -> StepSolution:
        """The :class:`StepSolution` of this step: its tangent stages (where the fixed point
        left them to build) and its continuous s̈ and forces. A step accepted by the
        estimate (:attr:`early`) is climbed to the fixed point first (:meth:`converged`)."""
        if self.early is not None:
            return self.converged().finish()
        t0 = time.perf_counter()
        problem = self.problem
        stages = tangent_stages(problem, self.profile) if self.retangent else self.stages
        t1 = time.perf_counter()
        prof = continuous_accelerations(stages, self.profile, problem.backend)
        timings = problem.timings
        timings["passes"] += time.perf_counter() - t1  # engine-independent s̈ and forces
        return StepSolution(
            subject=problem.subject,
            path=problem.path,
            model=problem.model,
            stages=stages,
            profile=prof,
            controllable=self.controllable,
            constraints=problem.constraints,
            iterations=self.iterations,
            timings=timings,
            settings=self.settings,
            steps=problem.steps,
            elapsed=self.elapsed + time.perf_counter() - t0,
        )


def fixed_point_step(subject, options: SolveOptions, n_grid, warm=None, quick=False) -> PendingStep:
    """The velocity fixed point's step on ``n_grid`` stages (:func:`solve_step` before
    :meth:`PendingStep.finish`): what a grid-error check needs for its speed.

    Parameters and exceptions as :func:`solve_step`, and

    quick : bool
        With ``warm``: the warm start may stand for the fixed point without a climb
        iteration, where the warm result's climb estimates its next change below
        ``options.tol / WARM_SAFETY``
        (:func:`~topp_human.solver.fixed_point.warm_change_estimate`) and the rows that
        bind it lie on the true limits there
        (:func:`~topp_human.solver.fixed_point.binding_gap`). The
        PendingStep then has :attr:`PendingStep.early` set; :meth:`PendingStep.converged`
        climbs on from it (to the step a solve without ``quick`` returns, bit for bit).

    Returns
    -------
    PendingStep
    """
    t0 = time.perf_counter()
    problem = build_problem(subject, options, n_grid)
    torque_limits, periodic = options.torque_limits, options.periodic
    info = {"fixed_point": None, "secant_fallbacks": 0, "iterate_speeds": ()}
    extra = {}
    family = problem.strength_family
    if torque_limits == "constant" and family is not None:
        try:
            bounds = speed_bounds(problem, periodic)
        except NoStep as exc:  # Anderson has no step; the box needs bounds only
            bounds = exc.verdict.bounds  # speed_bounds raises only its proofs, which carry them
        box = constant_box(problem, bounds)
        problem.strength_family = family.with_box(box)
        extra["constant_box"] = MappingProxyType(dict(box))
    velocity_dependent = options.velocity_dependent
    retangent, early = False, None
    if not problem.depends_on_velocity:
        stages, prof, K, iterations = exact_model(problem, torque_limits, velocity_dependent)
    else:
        strategy = FIXED_POINTS[options.fixed_point]
        stages, prof, K, iterations, info, retangent, early = strategy(
            problem, options, warm, quick
        )
    return PendingStep(
        problem=problem,
        stages=stages,
        retangent=retangent,
        profile=prof,
        controllable=K,
        iterations=iterations,
        settings=_settings(problem, options, n_grid, {**info, **extra}),
        elapsed=time.perf_counter() - t0,
        early=early,
    )


def _restriction(problem, options: SolveOptions, warm=None, quick=False):
    """:func:`restriction_fixed_point` with the options of a solve (the tangent stages left
    to :meth:`PendingStep.finish`; ``quick``: see :func:`_climb_to_fixed_point`)."""
    *found, early = _climb_to_fixed_point(
        problem,
        options.torque_limits,
        options.tol,
        options.max_iterations,
        options.callback,
        warm,
        quick,
    )
    return (*found, True, early)


def _tangent(problem, options: SolveOptions, warm=None, quick=False):
    """:func:`tangent_fixed_point` with the options of a solve (``warm`` and ``quick`` are
    not used)."""
    found = tangent_fixed_point(problem, options.torque_limits, options.tol, options.max_iterations)
    return (*found, False, None)


#: The velocity fixed points by name (:attr:`SolveOptions.fixed_point`):
#: ``strategy(problem, options, warm, quick) -> (stages, profile, K, solves, info,
#: retangent, early)`` (``retangent``: the Result's stages are the tangents at the profile,
#: :func:`tangent_stages`, not ``stages``; ``early``: an :class:`_Early` when ``quick`` let
#: a warm start stand for the fixed point, else None; see :class:`PendingStep`). Its keys are
#: :data:`~topp_human.solver.options.FIXED_POINTS` (a test checks).
FIXED_POINTS = MappingProxyType({"restriction": _restriction, "tangent": _tangent})
