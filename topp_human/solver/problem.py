"""The stage problem of one step (or stride): path, dynamics, constraint families and engine.

- :func:`default_constraints` and :func:`constraint_families`: the constraint families of a
  solve (the subject's strength, the contact conditions, its prostheses, any the caller adds);
- :func:`build_problem`: the step path, the grid and the phases' dynamics, evaluated once, as a
  :class:`StepProblem`, which every solve of that step shares;
- :data:`ENGINES`: the registry of engines (``"toppra"``, ``"socp"`` and any added by
  :func:`~topp_human.solver.engines.register_engine`; :mod:`topp_human.solver.engines`), each
  a function ``engine(problem, stages, v_guess) -> (profile, K, v)`` that raises
  :class:`~topp_human.errors.NoStep` (one :class:`~topp_human.errors.Verdict`) without a step;
- :class:`Decision`: what :meth:`StepProblem.certify` decides about stages without a step
  found (a certificate, a step, or neither).

Building a problem is separate from solving it: nothing here runs the velocity fixed point
(:mod:`topp_human.solver.strategies`) nor builds a :class:`~topp_human.Result`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace

from ..constraints import ContactConditions, PathConstraint, StrengthFamily, TorqueLimits
from ..constraints.window import WindowRows
from ..dynamics import PlanarHumanModel
from ..errors import Certificate, ConfigError, InfeasibleError, NoStep, SolverError
from ..path import step_path
from ..path.step_path import path_fit_arguments
from ..subject import Subject
from .assembly import build_stages, make_grid, prepare_phases
from .engines import ENGINES, get_engine
from .options import SolveOptions
from .passes import X_CAP, LPBackend, controllable_sets
from .socp import solve_socp

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_N_GRID",
    "Decision",
    "ENGINES",
    "StepProblem",
    "build_problem",
    "constraint_families",
    "default_constraints",
]


#: Default number of stages over the step (split over the phases by length, a grid point on
#: each phase boundary and path knot). Chosen by the convergence study of
#: docs/grid-convergence.md: for the default solve the speed changes by less than 0.001 %
#: (Anderson) and 0.004 % (constant envelope) when it is doubled; the isometric limits need
#: 200 stages for 0.1 %. A stride has this many per step.
DEFAULT_N_GRID = 100


def default_constraints(subject, options: SolveOptions) -> list:
    """The constraint families of a solve: what the subject and the options ask for.

    * :class:`~topp_human.constraints.TorqueLimits`: the subject's strength in the requested
      model (``torque_limits``, ``velocity_dependent``, ``toe``), without the ankles that a
      prosthesis replaces;
    * :class:`~topp_human.constraints.ContactConditions` (``friction``, ``zmp``);
    * the subject's prosthetic ankles (:attr:`~topp_human.Subject.prosthesis`), each its own
      family.

    With ``torque_limits="constant"`` the torque family is Anderson's here; the solver
    replaces it by the constant box once the step's speed bounds are known.

    Parameters
    ----------
    subject : Subject
    options : SolveOptions

    Returns
    -------
    list of PathConstraint
    """
    model = "anderson2007" if options.torque_limits == "constant" else options.torque_limits
    velocity_dependent = True if options.torque_limits == "constant" else options.velocity_dependent
    exclude = subject.prosthetic_joints  # the ankle and the toe of each prosthesis
    torque = TorqueLimits(
        subject.strength, model, velocity_dependent=velocity_dependent, toe=options.toe,
        exclude=exclude,
    )  # fmt: skip
    contact = ContactConditions(options.friction, zmp=options.zmp)
    return [torque, contact, *subject.prosthesis]


def constraint_families(subject, options: SolveOptions) -> list:
    """The families of ``options.constraints`` (None: :func:`default_constraints`) for this
    subject: factories called, every family given its subject defaults
    (:meth:`~topp_human.constraints.PathConstraint.for_subject`)."""
    items = (default_constraints,) if options.constraints is None else options.constraints
    out = []
    for item in items:
        made = item if isinstance(item, PathConstraint) else item(subject, options)
        made = [made] if isinstance(made, PathConstraint) else list(made)
        for c in made:
            if not isinstance(c, PathConstraint):
                raise ConfigError(
                    f"constraints: {item!r} gave {c!r}, which is not a PathConstraint family."
                )
            out.append(c.for_subject(subject))
    families = [c.family for c in out]
    if not out:
        raise ConfigError(
            "constraints = []: a solve needs at least one constraint family (the default: "
            "default_constraints, the torque limits, contact conditions and prostheses)."
        )
    logger.debug("constraint families: %s", families)
    return out


@dataclass(frozen=True)
class Decision:
    """What :meth:`StepProblem.certify` decided about stages on which no step was found.

    Exactly one of the two is set, or neither (undecided: the SOCP failed or was
    inconclusive).

    Attributes
    ----------
    certificate : Certificate or None
        The stages have no step: an empty controllable set (exact), or clarabel's certificate
        that the whole-step SOCP is primal infeasible.
    step : (profile, K, v) or None
        A step, found by the whole-step SOCP (the periodic search missed it).
    """

    certificate: Certificate | None = None
    step: tuple | None = None

    @property
    def proven(self) -> bool:
        """Whether the stages are certified to have no step."""
        return self.certificate is not None


@dataclass
class StepProblem:
    """What every solve of one step (or stride) shares: the phases' dynamics, the constraint
    families, the engine.

    ``solve(ref)`` assembles the stages with the reference ``ref`` (None, an x_ref list or a
    list of per-phase :class:`SpeedWindow`) and returns ``(stages, profile, K, v)``; it raises
    :class:`~topp_human.errors.NoStep` when they have no step.

    Attributes
    ----------
    constraints : list of PathConstraint
        The physical constraint families of the solve (torque limits, contact conditions,
        prosthetic ankles, any the caller added); the window rows are a device of the solver
        and kept apart (``window``).
    steps : int
        1 (one step) or 2 (a stride, :mod:`topp_human.solver.stride`).
    """

    model: object
    path: object
    grids: list
    prepared: list
    constraints: list
    window: object
    backend: object
    engine: str
    periodic: bool
    timings: dict = field(default_factory=dict)
    subject: object = None
    steps: int = 1

    @property
    def strength_family(self):
        """The first family with the :class:`~topp_human.constraints.StrengthFamily`
        capability (by default :class:`~topp_human.constraints.TorqueLimits`), or None."""
        return next((c for c in self.constraints if isinstance(c, StrengthFamily)), None)

    @strength_family.setter
    def strength_family(self, new):
        """Replace the strength family (e.g. by the constant box of its speed bounds)."""
        old = self.strength_family
        self.constraints = [new if c is old else c for c in self.constraints]
        if old is None:
            self.constraints.insert(0, new)

    @property
    def depends_on_velocity(self) -> bool:
        """Whether some family's rows change with ṡ (the solver then runs the fixed point)."""
        return any(c.depends_on_velocity for c in self.constraints)

    def stages(self, ref):
        """The stage problems for reference ``ref`` (every family, and the window rows)."""
        t0 = time.perf_counter()
        cons = [*self.constraints, self.window]
        st = build_stages(self.model, self.path, self.grids, cons, ref, self.prepared)
        self.timings["assembly"] = self.timings.get("assembly", 0.0) + time.perf_counter() - t0
        return st

    def solve_stages(self, stages, v_guess=None, rescue=False):
        """``(profile, K, v)`` of the stages (raises :class:`~topp_human.errors.NoStep`
        without a step).

        With ``rescue``, a TOPP-RA failure whose controllable sets are not empty (the periodic
        search's scans are heuristic) is handed to the whole-step SOCP (:meth:`certify`): its
        step is returned if it finds one; else the failure is raised with its verdict's
        ``certificate`` set (the stages are proven infeasible) or None (undecided).
        """
        t0 = time.perf_counter()
        try:
            return self._profile(stages, v_guess)
        except NoStep as exc:
            if not rescue:
                raise
            decision = self.certify(stages, exc)
            if decision.step is not None:
                return decision.step
            verdict = replace(exc.verdict, certificate=decision.certificate)
            raise NoStep(verdict, exc.controllable, exc.socp) from exc
        finally:
            self.timings["passes"] = self.timings.get("passes", 0.0) + time.perf_counter() - t0

    def _profile(self, stages, v_guess=None):
        """``(profile, K, v)`` by this problem's engine (:data:`ENGINES`); a failure carries
        what it computed (:attr:`NoStep.controllable <topp_human.errors.NoStep>`, the sets of
        the free terminal set and the stage where they empty; ``socp``, the SOCP's own verdict)
        for :meth:`certify`."""
        return get_engine(self.engine)(self, stages, v_guess)

    def certify(self, stages, failure=None) -> Decision:
        """Decide stages on which TOPP-RA found no step: exactly, or by the whole-step SOCP.

        ``failure``: the :class:`~topp_human.errors.NoStep` of the solve that found none; what
        it computed on the same stages (its controllable sets, or the SOCP's verdict) is not
        computed again.

        Returns
        -------
        Decision
            ``certificate`` set: no step (an empty controllable set, exact, or clarabel's
            status ``PrimalInfeasible`` for the SOCP, a certificate); ``step`` set: the SOCP's
            step (the periodic search missed it); neither: undecided (the SOCP failed or was
            inconclusive).
        """
        known = None if failure is None else failure.controllable
        K, fail = known or controllable_sets(stages, (0.0, X_CAP), self.backend)
        if fail is not None:
            return Decision(certificate=Certificate("controllable set", stage=int(fail)))
        socp = None if failure is None else failure.socp  # the SOCP's, if it was the engine
        if socp is None:
            try:
                prof = solve_socp(stages, self.periodic)
            except InfeasibleError as exc:
                socp = exc.verdict
            except SolverError as exc:
                logger.info("the SOCP could not decide: %s", exc)
                return Decision()
            else:
                logger.info("the periodic search found no step; the whole-step SOCP did")
                return Decision(step=(prof, K, float(prof.x[0])))
        return Decision(certificate=socp.certificate)

    def solve(self, ref, v_guess=None, rescue=False):
        """``(stages, profile, K, v)`` for the reference ``ref``."""
        st = self.stages(ref)
        prof, K, v = self.solve_stages(st, v_guess, rescue)
        return st, prof, K, v

    def checked_families(self, climb: bool = True) -> list:
        """The families re-checked exactly at the fixed point's iterates.

        ``climb``: those whose inner-window rows are a restriction (every accepted iterate meets
        them); else every velocity-dependent family (the converged step meets them all).
        """
        return [
            c
            for c in self.constraints
            if c.depends_on_velocity and (c.inner_is_restriction or not climb)
        ]


def build_problem(subject, options: SolveOptions, n_grid=None):
    """The step's path, dynamics, constraint families and engine, shared by every solve.

    Parameters
    ----------
    subject : Subject or None
        None: :meth:`~topp_human.Subject.default`.
    options : SolveOptions
    n_grid : int or dict, optional
        Stages per step (default ``options.n_grid``, else :data:`DEFAULT_N_GRID`).

    Returns
    -------
    StepProblem
        With ``constraints`` the families of :func:`constraint_families` (for
        ``"constant"`` Anderson's torque limits, replaced by the caller once the speed bounds
        are known), ``subject``, ``steps`` and ``timings`` set.
    """
    t0 = time.perf_counter()
    timings = {"path": 0.0, "assembly": 0.0, "passes": 0.0, "result": 0.0}
    if subject is None:
        subject = Subject.default()
    if n_grid is None:
        n_grid = DEFAULT_N_GRID if options.n_grid is None else options.n_grid
    # the path depends on the segment lengths only: a prosthesis' masses leave it unchanged
    path_subject = subject.intact() if getattr(subject, "prosthesis", ()) else subject
    path = step_path(path_subject, options.pattern, options.step_length,
                     rear_toe=options.rear_toe, **path_fit_arguments(options.path_fit))  # fmt: skip
    model = PlanarHumanModel.from_subject(subject)
    constraints = constraint_families(subject, options)
    steps = options.steps(subject)
    grids = make_grid(path, n_grid)
    timings["path"] = time.perf_counter() - t0
    try:
        backend = LPBackend("auto" if options.solver is None else options.solver)
    except SolverError as exc:
        raise ConfigError(str(exc)) from exc
    t1 = time.perf_counter()
    locked = tuple(p.toe for p in subject.prosthesis)
    prepared = prepare_phases(model, path, grids, steps=steps, locked=locked)
    timings["assembly"] += time.perf_counter() - t1
    problem = StepProblem(
        model, path, grids, prepared, constraints, WindowRows(), backend, options.engine,
        options.periodic, timings, subject, steps,
    )  # fmt: skip
    return problem
