"""Many steps that differ only in strength: one shared step problem, one tangent iteration each.

A population study (:mod:`topp_human.studies.monte_carlo`) solves the same step, on the same path,
grid and contact model, for many people whose Anderson torque limits differ. Everything but the
torque limits is shared: the step path, the grid, the phases' dynamics and the elimination of
their forces, the contact rows. :class:`StrengthBatch` holds that shared
:class:`~topp_human.solver.problem.StepProblem` and solves one strength after the other on it.

The iteration (:meth:`StrengthBatch.solve`) is the tangent iteration of the velocity fixed
point: each Anderson limit replaced by its tangent in ṡ² at the last iterate (no windows), the
step of those rows solved by the whole-step SOCP (:func:`~topp_human.solver.socp.solve_socp`),
started at an anchor step (the group mean's, say). It stops as the default fixed point does
(``max |Δṡ| / ṡ < tol``, or quadratic convergence puts the next change below it). At the fixed
point the tangent rows and the true limits agree, so both iterations reach the same step
(docs/theory.md); the step is accepted only if it meets the true limits at every grid point
(:func:`~topp_human.solver.fixed_point.grid_torque_violation`, the check every iterate of the
default climb passes) and its stages are consistent
(:func:`~topp_human.solver.fixed_point.consistent`).

**Starts.** The iteration is Newton's on the fixed point: fast near it, not from anywhere.
From far away the tangent rows at a step faster than the person's can leave no step at all
(a weak person from the group mean's step), and the iterates can cycle between two steps
(measured on the young men: cycles of 0.35 to 0.86 in ṡ). So :meth:`StrengthBatch.solve`
tries, in turn: the caller's start (the same person's step on the coarser grid, when the
population checks the grid error) and the anchors, then two damped rescues: from the first
anchor (the caller's start without one) and from its ṡ² times :data:`SLOW_START`. In a damped
iteration an iterate that does not contract (its change above :data:`CONTRACTION` times the
one before, and above :data:`DAMPED_ABOVE`) starts the next from the midpoint in ṡ of its
start and its result (the rescues come last because the midpoint also slows some iterations
that converge undamped; the first anchor's damped rescue repeats its undamped iteration up
to the first iterate the midpoint changes, so it continues from there, and where no iterate
would be changed it is not run again). An iteration still changing by more than
:data:`GIVE_UP_CHANGE` at iterate :data:`GIVE_UP_AFTER` is left for the next start. None of
this moves the fixed point: the stopping test compares an SOCP's result with its own start,
whatever that start was.

Every row is given to each SOCP. (Leaving out the rows far from binding at the last
iterate, and putting back those the solution violated, cost 1.7 times as much per strength on
the default 100 stages: the re-solves outweighed the smaller SOCPs; measured side by side,
2026-12-24.)

What :meth:`StrengthBatch.solve` does not decide is left to the caller, with a reason
(:class:`BatchStep`): an SOCP without a step at some iterate is no proof that the true limits
have none (the tangent rows are not a relaxation); :meth:`StrengthBatch.prove_none` is the
proof (the velocity-envelope relaxation of the strength's limits, as the full solve's). The
grid error and the dense re-check between grid points are the caller's
(:func:`topp_human.solve` runs them).
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, InfeasibleError, NoStep, ToppHumanError
from .diagnosis import envelope_proof
from .fixed_point import ITERATE_TOL, SUPERLINEAR, consistent, grid_torque_violation, per_phase
from .problem import StepProblem
from .relaxation import solve_envelope
from .socp import solve_socp

logger = logging.getLogger(__name__)

__all__ = [
    "BATCH_ITERATIONS",
    "BATCH_SOCP_TOL",
    "MAX_ANCHORS",
    "BatchStep",
    "StrengthBatch",
]

#: Largest number of tangent iterates (SOCPs of the tangent rows) before :meth:`StrengthBatch.
#: solve` gives up ("not converged").
BATCH_ITERATIONS = 8
#: Largest number of anchors (the first one's and the steps of strengths solved otherwise,
#: :meth:`StrengthBatch.add_anchor`) an iteration may start from.
MAX_ANCHORS = 4
#: clarabel's tolerances in the batch's SOCPs [-] (the engine's SOCP uses 1e-10).
BATCH_SOCP_TOL = 1e-9

#: In a damped iteration, an iterate whose change is above this fraction of the one before
#: does not contract: the next one starts from the midpoint (in ṡ) of its start and its
#: result, not from its result (the tangent iteration from far away can cycle between two
#: steps; the midpoint breaks the cycle) ...
CONTRACTION = 0.5
#: ... when that change is above this [-] (below it the changes are the SOCP's own scatter
#: near the fixed point, about 1e-5 in ṡ, which the midpoint would only slow down).
DAMPED_ABOVE = 1e-2
#: An iteration whose change is still above GIVE_UP_CHANGE at iterate GIVE_UP_AFTER is given up
#: (the next start is tried): measured on the young men and the women 55-65, converging
#: iterations are below 0.1 by their fifth iterate (one woman's at 0.12 at its fourth).
GIVE_UP_AFTER = 5
GIVE_UP_CHANGE = 0.1
#: The last (damped) start is the first anchor's ṡ² times this [-]: the tangent rows at a
#: faster step than a weak person's can leave no step at all.
SLOW_START = 0.5

#: :attr:`BatchStep.status` values.
STATUSES = ("step", "no SOCP step", "declined")


@dataclass(frozen=True)
class BatchStep:
    """What :meth:`StrengthBatch.solve` found for one strength.

    Attributes
    ----------
    status : {"step", "no SOCP step", "declined"}
        ``"step"``: a converged step that meets the true limits at every grid point.
        ``"no SOCP step"``: the SOCP of some iterate's tangent rows has no step (no proof: try
        :meth:`StrengthBatch.prove_none`). ``"declined"``: no verdict (no anchor, no
        convergence in ``max_iterations``, a violation of the true limits, an inconsistent
        stage, a failed SOCP): the caller solves the strength in full.
    reason : str
        Why, for any status but ``"step"`` ("" for a step).
    speed : float or None
        Average speed [m/s] (step length / step time).
    step_time : float or None
        Step time [s], ``sum 2 Δ_i / (ṡ_i + ṡ_{i+1})``.
    sdot_sq : ndarray, shape (N + 1,), or None
        ṡ² at the grid points [1/s²].
    grid : ndarray, shape (N + 1,), or None
        The grid points [-].
    binding : tuple of (str, float)
        The three constraint rows that bind longest, with their share of the step time [-]
        (a stage's rows counted on its own time), longest first.
    phase : str or None
        The phase where ṡ is lowest.
    s : float or None
        Where ṡ is lowest [-].
    iterations : int
        Tangent iterates (one SOCP each), over every anchor tried.
    """

    status: str
    reason: str = ""
    speed: float | None = None
    step_time: float | None = None
    sdot_sq: np.ndarray | None = field(default=None, repr=False)
    grid: np.ndarray | None = field(default=None, repr=False)
    binding: tuple = ()
    phase: str | None = None
    s: float | None = None
    iterations: int = 0


class StrengthBatch:
    """Solve many strengths on one shared step problem (see the module docstring).

    Parameters
    ----------
    problem : StepProblem
        The shared problem (:func:`~topp_human.solver.problem.build_problem`) with Anderson's
        velocity-dependent torque limits (:class:`~topp_human.constraints.TorqueLimits`); it is
        not modified.
    anchor : array_like, shape (N + 1,), optional
        ṡ² at the grid points of a step of a nearby strength [1/s²] (the group mean's): the
        first iterate. Without one, :meth:`solve` declines until :meth:`set_anchor` gives one.
    max_iterations : int, default :data:`BATCH_ITERATIONS`
        Largest number of tangent iterates per strength.

    Raises
    ------
    ConfigError
        When ``problem`` has no velocity-dependent Anderson torque limits (a constant box has
        no tangent iteration: solve it with :func:`topp_human.solve`), or a bad anchor.

    Notes
    -----
    Not thread-safe: :meth:`add_anchor` changes the starts of later strengths.
    """

    def __init__(
        self, problem: StepProblem, anchor=None, *, max_iterations: int = BATCH_ITERATIONS
    ):
        family = problem.strength_family
        if family is None or not family.depends_on_velocity:
            raise ConfigError(
                "StrengthBatch needs a step problem whose strength family (StrengthFamily) "
                "is velocity-dependent, as Anderson's torque limits are (torque_limits="
                f"'anderson2007', velocity_dependent=True), got {family!r}; solve other "
                "problems with topp_human.solve."
            )
        if (
            isinstance(max_iterations, bool)
            or not isinstance(max_iterations, int)
            or max_iterations < 1
        ):
            raise ConfigError(f"max_iterations = {max_iterations!r} must be an integer >= 1.")
        self.problem = problem
        self.max_iterations = max_iterations
        self.n_points = sum(ph.s.size for ph in problem.prepared) - (len(problem.prepared) - 1)
        self.n_stages = self.n_points - 1
        prepared = problem.prepared
        #: The grid points of the shared problem, shape (N + 1,) [-].
        self.s = np.concatenate([ph.s[:-1] for ph in prepared[:-1]] + [prepared[-1].s])
        self.anchors: list = []  # the first is the anchor; then other strengths' steps
        if anchor is not None:
            self.set_anchor(anchor)

    @property
    def anchor(self):
        """The first iterate of every strength, shape (N + 1,) [1/s²], or None."""
        return self.anchors[0] if self.anchors else None

    def set_anchor(self, anchor) -> None:
        """Set the first iterate: ṡ² at the grid points, shape (N + 1,) [1/s²], all > 0."""
        x = self._checked(anchor)
        self.anchors[:1] = [x]

    def add_anchor(self, sdot_sq) -> None:
        """Add a step of another strength (ṡ² at the grid points, shape (N + 1,) [1/s²]) as a
        further start: a strength whose iteration from the anchor finds no step or does not
        converge is iterated again from these (the latest :data:`MAX_ANCHORS` - 1 kept). A
        start decides where the iteration begins, not the fixed point it stops at."""
        x = self._checked(sdot_sq)
        if not self.anchors:
            self.anchors.append(x)
            return
        self.anchors.append(x)
        if len(self.anchors) > MAX_ANCHORS:
            del self.anchors[1]

    def _checked(self, anchor):
        x = np.asarray(anchor, dtype=float)
        if x.shape != (self.n_points,) or not np.all(np.isfinite(x)) or not np.all(x > 0.0):
            raise ConfigError(
                f"anchor: ṡ² at the {self.n_points} grid points of the shared problem, finite "
                f"and > 0 [1/s²], got shape {x.shape}; give the sdot**2 of a Result on the "
                "same grid."
            )
        return x

    def variant(self, strength) -> StepProblem:
        """The shared problem with ``strength``'s Anderson limits in place of its own (a copy;
        the shared dynamics, path and rows are not copied)."""
        person = dataclasses.replace(
            self.problem, constraints=list(self.problem.constraints), timings={}
        )
        person.strength_family = self.problem.strength_family.with_strength(strength)
        return person

    def solve(self, strength, tol: float = 1e-6, *, start=None) -> BatchStep:
        """The step of ``strength`` by the tangent iteration from ``start`` (when given), then
        from the anchor and the further anchors (:meth:`add_anchor`), while it finds no
        converged step.

        Parameters
        ----------
        strength : Strength
            The limits (its calibration and scale applied, as the solver applies them).
        tol : float, default 1e-6
            The fixed point's tolerance on ``max |Δṡ| / ṡ`` [-], as ``solve(tol=...)``.
        start : BatchStep, optional
            A step of the same strength on another grid of the same path (the same person on
            the coarser grid, say): its ṡ², interpolated linearly in s onto this problem's
            grid, is the first start. A start decides where the iteration begins, not the
            fixed point it stops at; a start that is no step (``start.status != "step"``) is
            ignored.

        Returns
        -------
        BatchStep
        """
        starts = list(self.anchors)
        if start is not None and start.status == "step":
            starts.insert(0, self._interpolated(start))
        if not starts:
            return BatchStep("declined", "no anchor step")
        person = self.variant(strength)
        iterations = 0
        failed = []
        plain = len(starts)
        first = plain - len(self.anchors) if self.anchors else 0  # the first anchor's start
        starts += [starts[first], SLOW_START * starts[first]]  # the rescues, damped
        fork = None  # where the first anchor's damped rescue leaves its undamped iteration
        for k, x in enumerate(starts):
            if k == plain:  # the first anchor, damped: its iterates are the undamped ones'
                if fork is None:  # ... to the end, where no iterate would have been damped
                    failed.append(failed[first])
                    continue
                out, _ = self._iterate(person, fork[1], tol, damped=True, resume=fork)
            else:
                out, forked = self._iterate(person, x, tol, damped=k >= plain)
                if k == first:
                    fork = forked
            iterations += out.iterations - (fork[0] if k == plain else 0)
            if out.status == "step":
                return dataclasses.replace(out, iterations=iterations)
            failed.append(out)
        status = "no SOCP step" if any(f.status == "no SOCP step" for f in failed) else "declined"
        names = (
            (["the start"] if plain > len(self.anchors) else [])
            + [f"anchor {k}" for k in range(len(self.anchors))]
            + ["the first anchor, damped", f"{SLOW_START:g} x the first anchor, damped"]
        )
        reason = "; ".join(f"from {k}: {f.reason}" for k, f in zip(names, failed, strict=False))
        return BatchStep(status, reason, iterations=iterations)

    def _interpolated(self, step: BatchStep) -> np.ndarray:
        """ṡ² of ``step`` interpolated linearly in s onto this problem's grid, shape (N + 1,)."""
        grid = np.asarray(step.grid, dtype=float)
        x = np.asarray(step.sdot_sq, dtype=float)
        if (
            grid.ndim != 1
            or grid.shape != x.shape
            or abs(grid[0] - self.s[0]) > 1e-12
            or abs(grid[-1] - self.s[-1]) > 1e-12
        ):
            raise ConfigError(
                f"start: a step on a grid from s = {self.s[0]:g} to {self.s[-1]:g} (the same "
                f"path), got a grid of shape {grid.shape} over [{grid[0]:g}, {grid[-1]:g}]; "
                "give a BatchStep of the same step path."
            )
        return self._checked(np.interp(self.s, grid, x))

    def _iterate(self, person, x, tol, damped=False, resume=None):
        """The tangent iteration of ``person`` from ṡ² = ``x`` (``damped``: an iterate that
        does not contract starts the next from the midpoint; see the module docstring).

        Returns ``(step, fork)``. ``fork``, of an undamped iteration: ``(it, x, prev)``, its
        state after iterate ``it`` had it been damped (the first iterate the damping would
        have changed: ``x`` the midpoint, ``prev`` that iterate's change), or None where
        damping would have changed none of its iterates (the damped iteration from the same
        start is then the same iteration: the same SOCPs, the same step or reason). A damped
        iteration given ``resume`` (such a fork) continues from it: the same iterates as the
        damped iteration from the start, without solving the first ``it`` SOCPs again;
        its ``iterations`` count them."""
        periodic = bool(self.problem.periodic)
        settings = {"tol_gap_abs": BATCH_SOCP_TOL, "tol_gap_rel": BATCH_SOCP_TOL,
                    "tol_feas": BATCH_SOCP_TOL}  # fmt: skip
        prev, fork, begin = None, None, 1
        if resume is not None:
            begin, x, prev = resume[0] + 1, resume[1], resume[2]
        for it in range(begin, self.max_iterations + 1):
            stages = person.stages(per_phase(person.prepared, x))
            try:
                prof = solve_socp(stages, periodic, settings)
            except InfeasibleError as exc:
                return BatchStep("no SOCP step", str(exc), iterations=it), fork
            except ToppHumanError as exc:
                return BatchStep("declined", f"SOCP failed: {exc}", iterations=it), fork
            sd_old, sd_new = np.sqrt(x), np.sqrt(np.maximum(prof.x, 0.0))
            change = float(np.max(np.abs(sd_new - sd_old) / np.maximum(sd_new, 1e-12)))
            x = np.maximum(prof.x, 0.0)
            logger.debug("batch iterate %d: change %.3g", it, change)
            if change < tol or (
                prev is not None and change < SUPERLINEAR * prev and change**2 / prev < tol
            ):
                break
            if it >= GIVE_UP_AFTER and change > GIVE_UP_CHANGE:
                return BatchStep("declined", f"not contracting (change {change:.3g} at "
                                 f"iterate {it})", iterations=it), fork  # fmt: skip
            if prev is not None and change > max(CONTRACTION * prev, DAMPED_ABOVE):
                mid = (0.5 * (sd_old + sd_new)) ** 2  # no contraction: the midpoint in ṡ
                if damped:
                    x = mid
                elif fork is None and it < self.max_iterations:
                    fork = (it, mid, change)  # (at the last iterate both stop alike)
            prev = change
        else:
            return BatchStep("declined", f"not converged in {self.max_iterations} iterates "
                             f"(last change {change:.3g})",
                             iterations=self.max_iterations), fork  # fmt: skip
        done = {"iterations": it}
        if not np.all(x > 0.0):
            return BatchStep("declined", "ṡ = 0 at some grid point", **done), fork
        prof, defect = consistent(stages, prof, person.backend)
        if defect > 1e-6:
            return BatchStep("declined", f"inconsistent stage (defect {defect:.3g})",
                             **done), fork  # fmt: skip
        viol = float(grid_torque_violation(stages, prof, person.strength_family).max(initial=0.0))
        if viol > ITERATE_TOL:
            return BatchStep("declined", f"violation {viol:.3g} of the true limits",
                             **done), fork  # fmt: skip
        return _step_of(stages, prof, person.path.step_length, done), fork

    def prove_none(self, strength):
        """The proof that ``strength`` has no step, or None when the proof does not close.

        The velocity-envelope relaxation of the strength's Anderson limits on the shared
        problem (:func:`~topp_human.solver.relaxation.solve_envelope`), the full solve's
        proof: when it has no step, neither do the true limits.

        Returns
        -------
        InfeasibleError or None
            The proven error the full solve raises (``proven`` True, with its verdict), or
            None.
        """
        person = self.variant(strength)
        try:
            solve_envelope(person)
        except NoStep as exc:
            if exc.verdict.proven:
                return InfeasibleError(envelope_proof(exc.verdict, person, "anderson2007"))
        return None


def _step_of(stages, prof, step_length, done) -> BatchStep:
    """The :class:`BatchStep` of a stage solution: the three rows that bind longest (share of
    the step time, a stage's rows counted on its own time) and where ṡ is lowest."""
    sd = np.sqrt(np.asarray(prof.x, dtype=float))
    dt = 2.0 * stages.delta / (sd[1:] + sd[:-1])
    T = float(dt.sum())
    totals: dict = {}
    for i, G in enumerate(stages.G):
        y = np.asarray(prof.y[i], dtype=float)
        slack = (stages.h[i] - G @ y) / (1.0 + np.abs(G).sum(axis=1))
        names = stages.names[stages.phase_index[i]]
        m = len(names)
        for name in dict.fromkeys(names[j % m] for j in np.flatnonzero(slack < 1e-7) if j < 2 * m):
            totals[name] = totals.get(name, 0.0) + dt[i]
    top = tuple((k, v / T) for k, v in sorted(totals.items(), key=lambda kv: -kv[1])[:3])
    i = int(np.argmin(sd))
    st = min(i, len(stages.G) - 1)
    return BatchStep(
        "step", speed=step_length / T, step_time=T, sdot_sq=np.asarray(prof.x, dtype=float),
        grid=np.asarray(stages.s, dtype=float),
        binding=top, phase=stages.phases[stages.phase_index[st]].name, s=float(stages.s[i]),
        **done,
    )  # fmt: skip
