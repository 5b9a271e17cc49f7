"""The minimum-time step, the library's front desk: :func:`solve` and its grid refinement.

The solver returns a solution and this layer builds the :class:`~topp_human.Result`. The solve
of one grid is :func:`~topp_human.solver.strategies.solve_step` (the problem of
:mod:`~topp_human.solver.problem`, the fixed point of :mod:`~topp_human.solver.strategies`),
which returns a :class:`~topp_human.solver.strategies.StepSolution`; this module builds its
Result (:func:`~topp_human.result.build_result`), doubles the default grid while the dense
re-check fails, estimates the grid error (:func:`~topp_human.solver.grid.grid_error` on
:func:`~topp_human.solver.grid.check_grid`) and explains an infeasibility
(:func:`~topp_human.solver.diagnosis.explain_infeasible`). Nothing under
:mod:`topp_human.solver` imports this module or :mod:`topp_human.result`.

Algorithm (``fixed_point="restriction"``, the default; docs/theory.md has the guarantee):

1. Build the step path and the per-phase grids; evaluate the dynamics once.
2. Solve with the static limits (theta_dot = 0): its profile shapes the first start window.
3. Find a start that meets the true limits: a restriction of them over windows of ṡ²
   (:func:`~topp_human.solver.fixed_point.feasible_start`). Without one, the velocity envelope
   (:mod:`~topp_human.solver.relaxation`) either proves that no step exists or gives more start
   windows.
4. Climb from the start through verified steps
   (:func:`~topp_human.solver.fixed_point.climb`): every iterate meets the true limits at the
   grid points and none is slower than the one before. Stop when ``max |Δṡ| / ṡ < tol``
   (default 1e-6), or when superlinear convergence puts the next change below it. Fail with
   :class:`~topp_human.errors.ConvergenceError` after ``max_iterations``.

``fixed_point="tangent"`` keeps the earlier iteration: tangents at the previous iterate (with a
secant fallback), iterates unverified, infeasibility unproven.

Each solve is one TOPP-RA problem over the whole step (the three phases chained on one grid, ṡ
continuous), with the periodic boundary ṡ(0) = ṡ(1) (Eq. 33) found as in
:func:`~topp_human.solver.passes.periodic_profile`.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from types import MappingProxyType

from .errors import ConfigError, InfeasibleError, NoStep, ToppHumanError, VerificationError
from .presets import apply_preset
from .result import build_result
from .solver.diagnosis import explain_infeasible
from .solver.grid import check_grid, grid_error, phase_stages, total_stages
from .solver.options import MAX_N_GRID, SolveOptions
from .solver.problem import DEFAULT_N_GRID
from .solver.strategies import fixed_point_step, solve_step
from .subject import Subject

logger = logging.getLogger(__name__)

__all__ = ["MAX_REFINEMENTS", "solve", "solve_options"]

#: With the default grid, how often solve doubles the grid when the dense re-check fails.
MAX_REFINEMENTS = 2


def solve(
    subject=None,
    *,
    preset: str | None = None,
    pattern=None,
    step_length=None,
    friction: float | None = 0.67,
    torque_limits: str = "anderson2007",
    n_grid=None,
    solver=None,
    periodic: bool = True,
    tol: float = 1e-6,
    max_iterations: int = 50,
    engine: str = "toppra",
    zmp: bool = True,
    velocity_dependent: bool = True,
    toe: str = "limited",
    rear_toe: str = "rolling",
    path_fit: str = "dynamic",
    explain: bool = True,
    fixed_point: str = "restriction",
    callback=None,
    constraints=None,
    stride: bool | None = None,
    grid_tolerance: float | None = 1e-3,
    max_n_grid: int = MAX_N_GRID,
):
    """The fastest step of a subject along the normal pattern of motion.

    Parameters
    ----------
    subject : Subject, optional
        Defaults to :meth:`Subject.default` (young male, 70 kg, 1.70 m).
    preset : {"paper"}, optional
        A named set of modelling choices (:mod:`topp_human.presets`): ``"paper"`` is the
        reference paper's setup (Anderson's means with their eccentric form, Table 1's body,
        the flat rear toe, the kinematic path fit, 0.70 m). It sets those of the subject's
        fields and of ``rear_toe``, ``path_fit`` and ``step_length`` that are at the library
        defaults; a value other than the default wins over the preset.
    pattern : GaitPattern or str or path-like, optional
        Normal pattern of motion (default ``"winter2009"``).
    step_length : float, optional
        Step length D_s [m] (default: the pattern's own, see :func:`~topp_human.step_path`).
    friction : float or None, default 0.67
        Coulomb friction coefficient [-] (the paper's value), in (0, 5]. ``None`` drops the
        friction rows (no slipping whatever the tangential force); the normal-force rows stay.
    torque_limits : {"anderson2007", "isometric", "constant"}
        ``"anderson2007"``: Anderson's angle- and velocity-dependent limits. ``"isometric"``:
        constant peak active isometric torques (the paper's comparison case; no passive torque,
        no eccentric gain: neither inside nor outside Anderson's limits). ``"constant"``: for
        each joint and direction the largest Anderson limit (active and passive, eccentric
        factor included) over the angles the step visits and the velocities any step can reach
        (bounded by :func:`~topp_human.solver.relaxation.speed_bounds`), constant in angle and
        velocity: a relaxation, so its speed bounds Anderson's from above.
    n_grid : int or dict, optional
        Number of stages over the step, in [12, 20000] (split over the phases in proportion
        to their length), or a dict ``{"DSP": m1, "SSP_FF": m2, "SSP_FR": m3}`` of stages per
        phase, each in [4, 20000]. By default :data:`~topp_human.solver.problem.DEFAULT_N_GRID`,
        doubled (up to :data:`MAX_REFINEMENTS` times) while the solution fails its re-check
        between grid points, and then while the speed's grid error is above
        ``grid_tolerance``; an explicit ``n_grid`` is used as given (its grid error is still
        estimated and checked against ``grid_tolerance``).
    solver : str, optional
        Stage LP back end for the double-support stages (see
        :class:`~topp_human.solver.passes.LPBackend`): ``None`` / ``"auto"`` (DAQP, with the
        exact two-variable solver for the single-support forward steps), or a name such as
        ``"clarabel"``, ``"highs"``, ``"osqp"``, ``"scipy"``.
    periodic : bool, default True
        Impose ṡ(0) = ṡ(1) (a step that repeats). ``False`` lets both ends free (the fastest
        single step from and to any admissible velocity), useful to diagnose infeasible cases.
    tol : float, default 1e-6
        Convergence tolerance of the velocity fixed point, ``max |Δṡ| / ṡ``.
    max_iterations : int, default 50
        Iteration budget of the fixed point.
    engine : {"toppra", "socp"}
        ``"toppra"``: TOPP-RA passes with the periodic search of
        :func:`~topp_human.solver.passes.periodic_profile`; ``"socp"``: the whole step as one
        second-order cone program solved by clarabel (:mod:`topp_human.solver.socp`), an
        independent check of the first. Both use the same constraint rows.
    zmp : bool, default True
        ``False`` drops the unilateral normal-force rows of each contact point (which keep the
        centre of pressure, hence the ZMP, inside the support) and keeps one row per supporting
        body, ``sum of its normal forces >= 0``, so that no foot is pulled up from the ground
        (see :class:`~topp_human.constraints.ContactConditions`). For ablation studies.
    velocity_dependent : bool, default True
        ``False`` evaluates the Anderson limits at zero joint velocity at every speed (angle
        dependence only; one TOPP-RA solve, no fixed point). Ignored by ``"isometric"``.
    toe : {"limited", "locked", "free"}, default "limited"
        The actuated toe joint (rear foot in DSP, stance foot in SSP_FR): ``"limited"`` the
        subject's toe torque box (:class:`~topp_human.subject.strength.ToeLimits`);
        ``"locked"`` unbounded toe torque (a rigid foot: the joint transmits whatever torque
        the motion needs); ``"free"`` zero toe torque (a passive hinge: the toe link carries no
        moment, so the centre of pressure of the stance toe link sits at the toe joint up to
        the toe link's own weight and inertia). The toe's prescribed motion is the same in all
        three; only its torque limits change.
    rear_toe : {"rolling", "flat"}, default "rolling"
        The contact model of the step path (see :func:`~topp_human.step_path`): the rear foot
        rolls over its toe tip in double support, as the gait data show, or the paper's flat
        rear toe link with its toe joint fixed (``docs/reproduction.md``).
    path_fit : {"dynamic", "kinematic", "continued"}, default "dynamic"
        How the step path is fitted to the pattern (:data:`~topp_human.path.PATH_FITS`):
        ``"dynamic"``, dynamically consistent with the trial's force plate (the default for the
        rolling toe and the built-in pattern; the kinematic fit otherwise), or ``"kinematic"``,
        the joint angles only (the previous path, C1 joins, the pattern's trunk, the thigh's
        angle): ``docs/dynamic-consistency.md`` has both side by side; ``"continued"``, the
        dynamic fit continued along step length (no dips in speed between nearby step lengths,
        several fits per step length away from the pattern's own: ``docs/step-path.md``).
    explain : bool, default True
        On infeasibility, search (by bisection, a few extra coarse solves) the smallest
        uniform strength factor and/or friction coefficient that would allow a step, and put
        them in the error (``err.strength_scale``, ``err.friction_required``) and its message;
        see :func:`topp_human.required.explain_infeasible`. ``False`` raises at once
        (a feasible solve costs the same either way).
    fixed_point : {"restriction", "tangent"}, default "restriction"
        The velocity fixed point: ``"restriction"`` climbs through steps that each meet the
        true limits at the grid points (a convex restriction of them around the last step)
        and proves infeasibility by the velocity-envelope relaxation; ``"tangent"`` is the
        earlier tangent iteration (unverified iterates; its failures prove nothing). When both
        converge they agree to the fixed point's tolerance.
    callback : callable, optional
        With ``"restriction"``: called as ``callback(iterate)`` with each verified step of the
        climb, a :class:`~topp_human.solver.fixed_point.Iterate` (its stages, profile, step time
        and violation of the true limits), of the solve on the first grid (not of the grid-error
        check solves).
    constraints : list, optional
        The constraint families (:mod:`topp_human.constraints`; one class each on
        :class:`~topp_human.constraints.PathConstraint`). None:
        :func:`~topp_human.solver.problem.default_constraints` (the torque limits, the contact
        conditions and the subject's prosthetic ankles). Else each item is a family (a
        ``PathConstraint`` instance) or a callable ``f(subject, options)`` returning one or a
        list, e.g. ``[default_constraints, MyLimit()]`` to add a family to the default ones.
    stride : bool, optional
        ``True``: solve a stride of two steps, the step and its mirror (legs exchanged, one
        step length ahead), with ṡ continuous between them and ṡ(0) = ṡ(2)
        (:mod:`topp_human.solver.stride`): the periodic unit of a subject whose legs differ.
        ``False``: one step (the next one is taken to be its mirror image). Default (None): a
        stride exactly when the subject has a prosthesis.
    grid_tolerance : float or None, default 1e-3
        Largest accepted estimate of the speed's relative error against the grid-converged
        speed [-], in [1e-5, 0.1]. The estimate (:attr:`Result.grid_error`) compares the
        solve with one on its check grid, ``2 m + 1`` stages in each phase of ``m``
        (:func:`~topp_human.solver.grid.check_grid`; Richardson, second order; docs/theory.md,
        "Grid error"); with the default grid the check becomes the result, and its own check
        the next check, until the estimate is below the tolerance or the next check would
        exceed ``max_n_grid``. Then (or with an explicit ``n_grid`` above the tolerance) the
        result says so (``Result.grid_converged`` False) and a warning is logged; nothing is
        raised. ``None``: one solve, no estimate.
    max_n_grid : int, default :data:`~topp_human.solver.options.MAX_N_GRID`
        Cap on the stages of any solve of the refinement, the check grid included [-], in
        [24, 20000]. The returned result has at most half of it (less 3 stages).

    Returns
    -------
    Result

    Raises
    ------
    ConfigError
        An invalid argument (the message names it, its value and the valid range or options).
    InfeasibleError
        No (periodic) step was found; the message names where (``err.phase``, ``err.s``) and
        which constraints bind (``err.binding``), and, with ``explain``, the strength factor or
        friction coefficient at which a step becomes possible. ``err.proven`` tells whether it
        is proven that none exists (on this grid; ``err.relaxation`` names what has no step);
        if not, the message says "a step may exist but none was found" and gives the best
        lower bound (``err.lower_bound``) and the relaxation's speed (``err.upper_bound``).
        These attributes read ``err.verdict``, a frozen :class:`~topp_human.errors.Verdict`
        (with the bottleneck, the certificate and the explanation), from which the message is
        built.
    ConvergenceError
        The velocity fixed point did not converge (the message gives the speed of its last
        verified step, a lower bound).
    """
    if preset is not None:
        subject, chosen = apply_preset(
            preset, Subject.default() if subject is None else subject,
            {"rear_toe": rear_toe, "path_fit": path_fit, "step_length": step_length},
        )  # fmt: skip
        rear_toe, path_fit, step_length = (
            chosen[k] for k in ("rear_toe", "path_fit", "step_length")
        )
    options = SolveOptions(
        pattern=pattern, step_length=step_length, friction=friction,
        torque_limits=torque_limits, n_grid=n_grid, solver=solver, periodic=periodic, tol=tol,
        max_iterations=max_iterations, engine=engine, zmp=zmp,
        velocity_dependent=velocity_dependent, toe=toe, rear_toe=rear_toe, path_fit=path_fit,
        explain=explain,
        fixed_point=fixed_point, callback=callback, constraints=constraints, stride=stride,
        grid_tolerance=grid_tolerance, max_n_grid=max_n_grid,
    )  # fmt: skip
    return solve_options(subject, options)


def solve_options(subject, options: SolveOptions):
    """:func:`solve` with its options as a :class:`SolveOptions` record.

    Parameters
    ----------
    subject : Subject or None
    options : SolveOptions

    Returns
    -------
    Result
    """
    if not isinstance(options, SolveOptions):
        raise ConfigError(f"options = {options!r} must be a SolveOptions.")
    t0 = time.perf_counter()
    result = _solve_verified(subject, options)
    if options.grid_tolerance is None:
        return result
    return _refine(subject, options, result, t0)


def _solve_verified(subject, options: SolveOptions):
    """One solve on ``options.n_grid`` (default grid: doubled while the re-check fails)."""
    n = DEFAULT_N_GRID if options.n_grid is None else options.n_grid
    refinements = 0 if options.n_grid is not None else MAX_REFINEMENTS
    for attempt in range(refinements + 1):
        try:
            return _solve_once(subject, options, n)
        except (NoStep, InfeasibleError) as exc:  # the edge: the one error the caller sees
            verdict = exc.verdict
            if options.explain:
                verdict = explain_infeasible(verdict, subject, options, solve_options)
            raise InfeasibleError(verdict) from exc
        except VerificationError as exc:
            if attempt == refinements:
                finer = (
                    {k: min(2 * v, 20000) for k, v in n.items()}
                    if isinstance(n, dict)
                    else min(2 * n, 20000)
                )
                raise VerificationError(
                    f"with n_grid = {n} {exc}; try a finer grid, for example n_grid = {finer}"
                ) from exc
            logger.info("verification failed at n_grid = %s (%s); doubling the grid", n, exc)
            n *= 2  # only the default grid (an int) is refined
    raise AssertionError("unreachable")


def _refine(subject, options: SolveOptions, result, t0):
    """The grid refinement: ``result`` with its grid error, refined while it is too large.

    The error of the solve on N stages is estimated from the solve on the check grid of
    about 2N stages (:func:`~topp_human.solver.grid.check_grid`,
    :func:`~topp_human.solver.grid.grid_error`). Above
    ``options.grid_tolerance`` with the default grid, the check solve becomes the result and
    its own check grid the next check, and so on while the check has at most
    ``options.max_n_grid`` stages. Returns the finest result whose error was estimated (or
    the first one, without an estimate, when no check could be solved), with
    ``grid_error``, ``grid_converged`` and ``grid_speeds`` set.

    A check's speed is that of its step as the velocity fixed point returns it
    (:func:`~topp_human.solver.strategies.fixed_point_step`: verified at its grid points);
    its Result (the tangent stages, the continuous s̈ and forces, the re-check between grid
    points) is built only when the check becomes the result, so that every returned result
    is re-checked and no discarded one is built. A check that becomes the result and fails
    its re-check ends the refinement at the result before it (with its estimate).

    A check's fixed point may be its warm start (the step of the window around the coarser
    step), with no climb iteration, where the coarser climb's observed rate estimates the
    next change below ``options.tol`` by a factor 2
    (:func:`~topp_human.solver.fixed_point.warm_change_estimate`; the Result's
    ``settings["check_change_estimate"]``) and the rows that bind the start lie on the true
    limits there (:func:`~topp_human.solver.fixed_point.binding_gap`). A check whose
    grid-error estimate is above ``options.grid_tolerance`` (it decides a refinement, or
    becomes the result) is climbed to its fixed point first
    (:meth:`~topp_human.solver.strategies.PendingStep.converged`), so a result is always a
    climb's.
    """
    tol, cap = options.grid_tolerance, options.max_n_grid
    check_options = options.replace(explain=False, callback=None)
    n = result.settings["n_grid"]
    speeds = [(total_stages(phase_stages(result.path, n)), result.average_speed)]
    error, status = None, None
    best = None  # (n, result, error, check estimate): the finest result with an estimate
    while True:
        finer = check_grid(result.path, n)
        if total_stages(finer) > cap:
            status = f"the check grid of {total_stages(finer)} stages exceeds max_n_grid = {cap}"
            break
        ratio = total_stages(finer) / speeds[-1][0]
        try:  # the check's step and speed; its Result only if it becomes the result
            # the result's subject: the same one, without building the default again; its
            # warm start stands for its fixed point where the estimate allows (quick)
            check = fixed_point_step(result.subject, check_options, finer, warm=result, quick=True)
            error = grid_error(result.average_speed, check.average_speed, ratio=ratio)
            if error > tol and check.early is not None:  # it decides: climb to the end
                check = check.converged()
                error = grid_error(result.average_speed, check.average_speed, ratio=ratio)
        except ToppHumanError as exc:
            status = _check_failed(finer, exc)
            break
        speeds.append((total_stages(finer), check.average_speed))
        estimate = check.settings.get("warm_change_estimate")
        logger.info("grid error at n_grid = %s: %.3g (tolerance %g)", n, error, tol)
        best = (n, result, error, estimate)
        if error <= tol:
            break
        if options.n_grid is not None:
            status = f"n_grid = {n} was given (no refinement)"
            break
        try:  # the check becomes the result: now it needs one, re-checked between grid points
            check = _result_of(check.finish())
        except ToppHumanError as exc:
            status = _check_failed(finer, exc)
            break
        n, result, error = finer, check, None
    estimate = None
    if best is not None:  # the finest result with an estimate (not a later one without)
        n, result, error, estimate = best
    converged = error is not None and error <= tol
    if not converged:
        est = "not estimated" if error is None else f"estimated at {100 * error:.2g} %"
        logger.warning(
            "the speed's grid error on %d stages is %s, above grid_tolerance = %g %%: %s; "
            "raise max_n_grid or give a finer n_grid",
            total_stages(n), est, 100 * tol, status,
        )  # fmt: skip
    settings = {
        **result.settings,
        "grid_tolerance": tol,
        "max_n_grid": cap,
        "grid_status": "converged" if converged else status,
        "check_change_estimate": estimate,
    }
    timings = {**result.timings, "grid_error": time.perf_counter() - t0 - result.solve_time}
    return dataclasses.replace(
        result,
        grid_error=error,
        grid_converged=converged,
        grid_speeds=tuple(speeds),
        solve_time=time.perf_counter() - t0,
        settings=MappingProxyType(settings),
        timings=MappingProxyType(timings),
    )


def _check_failed(finer, exc) -> str:
    """The refinement's status when the check solve on ``finer`` failed with ``exc``."""
    logger.info("grid check at n_grid = %s failed: %s", finer, exc)
    return f"the check on {total_stages(finer)} stages failed ({type(exc).__name__})"


def _solve_once(subject, options: SolveOptions, n_grid, warm=None):
    """One solve on ``n_grid`` stages (:func:`~topp_human.solver.strategies.solve_step`) and
    its Result. ``warm``: the Result of a solve of the same problem on another grid."""
    return _result_of(solve_step(subject, options, n_grid, warm))


def _result_of(sol):
    """The :class:`~topp_human.Result` of a :class:`~topp_human.solver.strategies.StepSolution`
    (built and re-checked between grid points: :func:`~topp_human.result.build_result`)."""
    return build_result(
        subject=sol.subject,
        path=sol.path,
        model=sol.model,
        stages=sol.stages,
        profile=sol.profile,
        controllable=sol.controllable,
        constraints=sol.constraints,
        iterations=sol.iterations,
        solve_time=sol.elapsed,
        timings=sol.timings,
        settings=sol.settings,
        steps=sol.steps,
    )
