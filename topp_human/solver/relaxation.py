"""Relaxations of Anderson's limits: upper bounds on the speed and proofs that no step exists.

A relaxation is a problem whose admissible set contains every step that meets Anderson's limits
(on the same grid). If it has no step, Anderson's limits have none either; if it has one, its
speed bounds Anderson's from above. Two are built here, both from the exact ranges of the
velocity factor (:meth:`~topp_human.subject.strength.AndersonParameters.velocity_factor_range`;
no sampling, so they are relaxations up to rounding):

* the **velocity envelope** (:func:`velocity_envelope`, :func:`solve_envelope`): at each
  grid point a window
  ``lb_i <= ṡ_i² <= ub_i`` that every step must respect, and inside it each limit replaced by
  a bound from outside: the chord of a concentric limit (convex in ṡ², see
  :meth:`~topp_human.constraints.TorqueLimits._outer`), the largest eccentric factor over the
  window's velocities. The windows come from bound tightening: start with ``[0, inf)``
  (concentric factor <= 1, the eccentric plateau, no row where it is unbounded), take the
  controllable sets (backward) and the reachable sets (forward) of that relaxation as the new
  windows, since every step lies in both, and repeat;
* the **constant** limits (:func:`constant_box`): for each joint and direction the largest
  Anderson limit over the angles the step visits and the velocities the velocity envelope
  allows, constant in angle and velocity (``torque_limits="constant"``).

By construction, on one grid: speed(Anderson) <= speed(velocity envelope) <= speed(constant).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from ..constraints.window import WINDOW_CAP
from ..dynamics.conventions import JOINT_ANGLE_JACOBIAN, JOINTS, joint_angles
from ..errors import Bottleneck, Certificate, ConfigError, InfeasibleError, NoStep, Verdict
from .backends import LP_BOX
from .fixed_point import per_phase, step_time, windows
from .options import SolveOptions
from .passes import stage_rows_to
from .problem import build_problem
from .stride import step_sources

logger = logging.getLogger(__name__)

__all__ = [
    "ENVELOPE",
    "TIGHTEN_ROUNDS",
    "SpeedBounds",
    "backward_sets",
    "constant_box",
    "reachable_sets",
    "Envelope",
    "solve_envelope",
    "speed_bounds",
    "velocity_envelope",
]

#: Name of the velocity-envelope relaxation (in messages and ``InfeasibleError.relaxation``).
ENVELOPE = "velocity envelope"
#: Largest number of bound-tightening rounds (each: one backward and one forward pass).
TIGHTEN_ROUNDS = 6
#: Tightening stops when no window end moved by more than this, relative in ṡ² [-].
TIGHTEN_RTOL = 1e-3


class SpeedBounds:
    """Windows ``lb <= ṡ² <= ub`` at the grid points that every step must respect.

    Attributes
    ----------
    lb, ub : ndarray, shape (N + 1,)
        [1/s²], from the relaxation's controllable and reachable sets.
    rounds : int
        Tightening rounds taken.
    settled : bool
        Whether the last round moved no window end by more than :data:`TIGHTEN_RTOL` (the
        tightening stopped there; :func:`speed_bounds` continued from these bounds adds no
        round).
    """

    def __init__(self, lb, ub, rounds, settled=False):
        self.lb = np.asarray(lb, dtype=float)
        self.ub = np.asarray(ub, dtype=float)
        self.rounds = int(rounds)
        self.settled = bool(settled)


#: Smallest share of the largest dual multiplier for a row to be named in a conflict.
CONFLICT_SHARE = 0.01


def conflict(stages, i, G, h):
    """Names of the rows of stage i that conflict in ``G y <= h`` (its rows and extra ones).

    The support of the infeasibility certificate: the least-infeasible point ``min t``
    subject to ``G y <= h + t r`` (rows scaled by their size r) is solved by scipy's HiGHS, and
    the physical rows whose dual multiplier there is at least :data:`CONFLICT_SHARE` of the
    largest physical one are reported, largest first (the rows with a nonzero multiplier
    alone leave no admissible point; the smallest shares are left out of the explanation).
    Only physical rows are named: not the speed windows of the tightening, nor the rows that
    tie the stage to the rest of the step (those are implied by the other stages).
    """
    names = stages.names[stages.phase_index[i]]
    m = len(names)
    r = 1.0 + np.abs(G).sum(axis=1)
    nv = G.shape[1]
    G1 = np.hstack([G / r[:, None], -np.ones((G.shape[0], 1))])
    c = np.zeros(nv + 1)
    c[-1] = 1.0
    box = [(-LP_BOX, LP_BOX)] * nv + [(None, None)]
    res = linprog(c, A_ub=G1, b_ub=h / r, bounds=box, method="highs")
    if res.status != 0:
        return ()
    duals = -np.asarray(res.ineqlin.marginals)
    physical = np.array(
        [j < 2 * m and not names[j % m].startswith("window:") for j in range(G.shape[0])]
    )
    duals = np.where(physical, duals, 0.0)
    top = duals.max(initial=0.0)
    out = [names[j % m] for j in np.argsort(-duals) if top > 0 and duals[j] >= CONFLICT_SHARE * top]
    return tuple(dict.fromkeys(out))


def _proven(message, certificate, stages=None, index=None, bounds=None, binding=()):
    """The failure of a proof by the velocity envelope: a proven verdict (not yet stated), with
    where its sets emptied, the last windows that were not empty (SpeedBounds) and the
    certificate."""
    bottleneck = None
    if stages is not None and index is not None:
        p = stages.phase_index[min(index, len(stages.G) - 1)]
        bottleneck = Bottleneck(
            stages.phases[p].label, float(stages.s[index]), tuple(binding), kind="relaxation"
        )
    verdict = Verdict(
        cause=message, bottleneck=bottleneck, proven=True, relaxation=ENVELOPE, bounds=bounds,
        certificate=certificate,
    )  # fmt: skip
    return NoStep(verdict)


#: Every interval of the bound tightening is widened by this, relatively (and absolutely in
#: 1/s²), beyond the LP's answer: an LP back end returns its extremes to its own tolerance,
#: and a bound that is too tight would make the "proof" wrong.
BOUND_MARGIN = 1e-7


def interval(c, G, h, backend):
    """``[min c·y, max c·y]`` over ``G y <= h``, or None if empty; widened by BOUND_MARGIN.

    Where the back end's two answers disagree (one LP solved, the other "infeasible", which
    happens near a point-like set), scipy's HiGHS decides both.
    """
    y_lo = backend.solve(c, G, h)
    y_hi = backend.solve(-c, G, h)
    if (y_lo is None) != (y_hi is None):
        box = [(-LP_BOX, LP_BOX)] * G.shape[1]
        res = [linprog(sg * c, A_ub=G, b_ub=h, bounds=box, method="highs") for sg in (1, -1)]
        if any(r.status == 2 for r in res):
            return None
        if any(r.status != 0 for r in res):  # undecided: claim nothing (the widest interval)
            return (-math.inf, math.inf)
        y_lo, y_hi = res[0].x, res[1].x
    if y_lo is None:
        return None
    lo, hi = float(c @ y_lo), float(c @ y_hi)
    pad = BOUND_MARGIN * (1.0 + abs(lo) + abs(hi))
    return min(lo, hi) - pad, max(lo, hi) + pad


def _stage_to(stages, i, k_next, r_now=None):
    """Stage i's rows with the next state in ``k_next`` (and x_i in ``r_now``), relaxed."""
    G, h = stage_rows_to(stages, i, k_next)
    if r_now is None:
        return G, h
    box = np.zeros((2, G.shape[1]))
    box[0, 1], box[1, 1] = 1.0, -1.0
    return np.vstack([G, box]), np.concatenate([h, [r_now[1], -r_now[0]]])


def backward_sets(stages, terminal, backend):
    """Controllable sets K (backward): the x_i from which some admissible motion reaches
    K_{i+1}, K_N = terminal; as :func:`~topp_human.solver.passes.controllable_sets` but with
    :func:`interval` (widened, never narrowed by a back end's failure), for proofs.

    Returns
    -------
    K : ndarray, shape (N + 1, 2)
        [1/s²], NaN rows from the first empty set on (backwards).
    fail : int or None
        The stage whose set is empty.
    """
    n = len(stages.G)
    K = np.full((n + 1, 2), np.nan)
    K[n] = terminal
    for i in range(n - 1, -1, -1):
        GG, hh = stage_rows_to(stages, i, K[i + 1])
        c = np.zeros(GG.shape[1])
        c[1] = 1.0
        rng = interval(c, GG, hh, backend)
        if rng is None:
            return K, i
        K[i] = [max(rng[0], 0.0), min(rng[1], WINDOW_CAP)]
    return K, None


def reachable_sets(stages, start, K, backend):
    """Forward pass: R_0 = start; R_{i+1} the states reachable from R_i that stay in K_{i+1}.

    Two LPs per stage (min and max of ``x + 2 Δ u``, :func:`interval`), on the same relaxed
    rows as the backward pass, so every state of an admissible profile inside K lies in R.

    Parameters
    ----------
    stages : Stages
    start : (float, float)
        R_0 [1/s²].
    K : ndarray, shape (N + 1, 2)
        Controllable sets of the same stages [1/s²].
    backend : LPBackend

    Returns
    -------
    R : ndarray, shape (N + 1, 2)
        [1/s²]; NaN rows from the first empty set on.
    fail : int or None
        Index of the first stage whose next set is empty.
    """
    n = len(stages.G)
    R = np.full((n + 1, 2), np.nan)
    R[0] = start
    for i in range(n):
        G, h = _stage_to(stages, i, K[i + 1], R[i])
        c = np.zeros(G.shape[1])
        c[0], c[1] = 2.0 * stages.delta[i], 1.0
        rng = interval(c, G, h, backend)
        if rng is None:
            return R, i
        R[i + 1] = [max(rng[0], 0.0), rng[1]]
    return R, None


def speed_bounds(problem, periodic=True, rounds=TIGHTEN_ROUNDS, start=None):
    """Windows of ṡ² that contain every step meeting Anderson's limits (bound tightening).

    Round 0 bounds each limit over all velocities (concentric factor <= 1, the eccentric
    factor's peak, no row where that is infinite); each round then takes the controllable sets
    (backward, terminal set the last point's window) and the reachable sets (forward, from the
    first point's window) of the relaxation over the current windows as the new windows,
    intersected with the old ones; for a periodic step the first and last windows are also
    intersected with each other. Every step of Anderson's limits is admissible in every round's
    relaxation (its windows contain it, by induction), so it lies in the new windows too.

    Parameters
    ----------
    problem : StepProblem
        With the Anderson torque limits.
    periodic : bool
        Whether the steps are periodic (ṡ(0) = ṡ(1)).
    rounds : int
        Largest number of rounds (counted from the first, ``start``'s included).
    start : SpeedBounds, optional
        Bounds of an earlier call on the same problem with fewer ``rounds``: the tightening
        goes on from them, to the same bounds (bit for bit) and the same proof as one call
        with ``rounds`` (a round depends on the windows before it only). Returned as they
        are when they had settled or already took ``rounds``.

    Returns
    -------
    SpeedBounds

    Raises
    ------
    NoStep
        Its verdict with ``proven = True`` and ``relaxation = "velocity envelope"``, if some
        window becomes empty: then no step meets Anderson's limits (on this grid). Its
        ``bounds`` hold the last windows that were not empty (still valid bounds), its
        ``certificate`` is a ``"bound tightening"`` one.
    """
    n = sum(ph.s.size for ph in problem.prepared) - len(problem.prepared) + 1
    if start is None:
        lb, ub, done = np.zeros(n), np.full(n, math.inf), 0
    else:
        if start.lb.shape != (n,) or start.ub.shape != (n,):
            raise ConfigError(
                f"speed_bounds: start bounds of {start.lb.size} grid points given for a problem "
                f"of {n}; continue from bounds of the same problem"
            )
        if start.settled or start.rounds >= rounds:
            return start
        lb, ub, done = start.lb, start.ub, start.rounds
    for r in range(done, rounds):
        ref = windows(problem.prepared, lb, ub, kind="outer")
        stages = problem.stages(ref)
        K, fail = backward_sets(stages, (lb[-1], min(ub[-1], WINDOW_CAP)), problem.backend)
        if fail is None:
            start = (max(lb[0], K[0, 0]), min(ub[0], K[0, 1]))
            if start[0] > start[1] * (1.0 + 1e-9) + 1e-12:
                fail = 0
        R = None
        if fail is None:
            R, fail = reachable_sets(stages, start, K, problem.backend)
        if fail is not None:
            G, h = _stage_to(stages, fail, K[fail + 1], None if R is None else R[fail])
            binding = conflict(stages, fail, G, h)
            what = (
                "has no admissible motion on the stage at s = {s:.4f} that reaches the rest of "
                "the step (empty controllable set"
                if R is None
                else "cannot pass the stage at s = {s:.4f} from the states it can reach (empty "
                "reachable set"
            )
            raise _proven(
                f"no step: even the {ENVELOPE} relaxation of Anderson's limits "
                f"{what.format(s=stages.s[fail])}, tightening round {r}; in conflict there: "
                f"{', '.join(binding) or 'no single row'})",
                Certificate("bound tightening", stage=int(fail)),
                stages,
                fail,
                SpeedBounds(lb, ub, r),
                binding,
            )
        new_lb = np.maximum(lb, np.maximum(K[:, 0], R[:, 0]))
        new_ub = np.minimum(ub, np.minimum(K[:, 1], R[:, 1]))
        if periodic:
            a, b = max(new_lb[0], new_lb[-1]), min(new_ub[0], new_ub[-1])
            new_lb[0] = new_lb[-1] = a
            new_ub[0] = new_ub[-1] = b
        # R lies in K and in the old windows by construction, so an empty intersection is
        # a contradiction beyond the widened sets' rounding: no step
        if np.any(new_lb > new_ub * (1.0 + 1e-9) + 1e-12):
            raise _proven(
                f"no step: the {ENVELOPE} relaxation of Anderson's limits leaves no admissible "
                "ṡ² at some grid point (its controllable and reachable sets do not meet"
                + (", or ṡ(0) = ṡ(1) lies outside one of the end windows" if periodic else "")
                + f", tightening round {r})",
                Certificate("bound tightening"),
                bounds=SpeedBounds(lb, ub, r),
            )
        new_ub = np.maximum(new_ub, new_lb)  # rounding only (checked just above)
        moved = _moved(lb, ub, new_lb, new_ub)
        lb, ub = new_lb, new_ub
        done = r + 1
        logger.info("speed bounds round %d: windows moved by %.3g (in ṡ)", r, moved)
        if moved < TIGHTEN_RTOL:
            return SpeedBounds(lb, ub, done, settled=True)
    return SpeedBounds(lb, ub, done)


def _moved(lb, ub, new_lb, new_ub) -> float:
    """Largest move of a window end, in ṡ relative to the new upper end [-] (inf from inf)."""
    scale = np.sqrt(np.maximum(new_ub, 1e-300))
    finite = np.isfinite(ub)
    d_ub = np.where(finite, np.abs(np.sqrt(np.where(finite, ub, 0.0)) - np.sqrt(new_ub)), np.inf)
    d_lb = np.abs(np.sqrt(new_lb) - np.sqrt(lb))
    return float(max(np.max(d_ub / scale), np.max(d_lb / scale)))


def solve_envelope(problem, bounds=None, v_guess=None):
    """The fastest step of the velocity-envelope relaxation (an upper bound on the speed).

    Parameters
    ----------
    problem : StepProblem
        With the Anderson torque limits.
    bounds : SpeedBounds, optional
        From :func:`speed_bounds` (computed if not given).
    v_guess : float, optional
        Warm start of the periodic search [1/s²].

    Returns
    -------
    stages, profile, K, v, bounds
        As :meth:`~topp_human.solver.fixed_point.StepProblem.solve`, and the windows used.

    Raises
    ------
    NoStep
        Its verdict ``proven = True`` (``relaxation = "velocity envelope"``) when the
        relaxation has no step: an empty window, or the periodic search finds none and an
        empty controllable set or the whole-step SOCP (clarabel: primal infeasible) confirms
        it (the verdict's ``certificate``); ``proven = False`` when the search finds none and
        neither confirms nor finds one.
    """
    if bounds is None:
        bounds = speed_bounds(problem, problem.periodic)
    ref = windows(problem.prepared, bounds.lb, bounds.ub, kind="outer")
    stages = problem.stages(ref)
    try:
        prof, K, v = problem.solve_stages(stages, v_guess, rescue=True)
    except NoStep as exc:
        if exc.verdict.certificate is not None:
            raise _proven(
                f"no step: even the {ENVELOPE} relaxation of Anderson's limits has none ({exc}; "
                "confirmed by the whole-step SOCP or an empty controllable set)",
                exc.verdict.certificate,
            ) from exc
        raise
    return stages, prof, K, v, bounds


def constant_box(problem, bounds) -> dict:
    """The box of ``torque_limits="constant"``: Anderson's limits over angles and velocities.

    For each joint (``"hip_r"``, ..., ``"ankle_l"``) and direction: the largest limit over the
    joint angles the step visits (the grid points and the path sampled at 2001 points) and
    over every joint velocity ``|theta_dot| <= Omega``, with ``Omega`` the largest
    ``|theta'(s_i)| sqrt(ub_i)`` over the grid points (``ub`` from :func:`speed_bounds`: no step
    moves faster), as the problem's strength family bounds it
    (:meth:`~topp_human.constraints.StrengthFamily.constant_box`; for Anderson's limits
    :func:`~topp_human.constraints.torque.constant_envelope`).

    Parameters
    ----------
    problem : StepProblem
    bounds : SpeedBounds

    Returns
    -------
    dict of str to (float, float)
        Joint to ``(tau_min, tau_max)`` [N·m].
    """
    jac = np.asarray(JOINT_ANGLE_JACOBIAN).T
    angles = {j: [] for j in JOINTS}  # the toes too: their passive spring depends on the angle
    speed = dict.fromkeys(angles, 0.0)
    ubs = per_phase(problem.prepared, bounds.ub)
    for ph, ub in zip(problem.prepared, ubs, strict=True):
        th = joint_angles(ph.dyn.q)
        dth = ph.dyn.dq @ jac
        sdot = np.sqrt(np.minimum(ub, WINDOW_CAP))
        for joint in ph.dyn.spec.actuated:
            if joint not in angles:
                continue
            k = JOINTS.index(joint)
            angles[joint].append(th[:, k])
            speed[joint] = max(speed[joint], float(np.max(np.abs(dth[:, k]) * sdot)))
    s_dense = np.linspace(0.0, 1.0, 2001)
    # every step of the periodic unit (a stride's second step is the mirror of the first)
    for source, _, _ in step_sources(problem.path, problem.steps):
        th_dense = joint_angles(source.q(s_dense))
        for joint in angles:
            angles[joint].append(th_dense[:, JOINTS.index(joint)])
    angles = {joint: np.concatenate(a) for joint, a in angles.items()}
    return problem.strength_family.constant_box(angles, speed)


@dataclass(frozen=True)
class Envelope:
    """The fastest step of the velocity-envelope relaxation (an upper bound on the speed).

    Attributes
    ----------
    speed : float
        Step length / step time [m/s]; no step that meets Anderson's limits on this grid is
        faster.
    step_time : float
        [s].
    s : ndarray, shape (N + 1,)
        Grid points [-].
    sdot : ndarray, shape (N + 1,)
        Its path velocity [1/s].
    lb, ub : ndarray, shape (N + 1,)
        The speed bounds (ṡ² windows [1/s²]) that every such step respects.
    rounds : int
        Bound-tightening rounds taken.
    """

    speed: float
    step_time: float
    s: np.ndarray
    sdot: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    rounds: int


def velocity_envelope(
    subject=None,
    *,
    pattern=None,
    step_length=None,
    friction=0.67,
    n_grid=None,
    solver=None,
    periodic=True,
    engine="toppra",
    zmp=True,
    toe="limited",
    rear_toe="rolling",
    path_fit="dynamic",
    constraints=None,
    stride=None,
) -> Envelope:
    """Solve the velocity-envelope relaxation of Anderson's limits (see the module docstring).

    Parameters are those of :func:`~topp_human.solve` (same meaning, same defaults; ``n_grid``
    is used as given, :data:`~topp_human.solver.problem.DEFAULT_N_GRID` if None). A
    velocity-dependent prosthetic ankle is relaxed the same way (its outer rows).

    Returns
    -------
    Envelope

    Raises
    ------
    InfeasibleError
        ``proven = True`` when the relaxation has no step (then Anderson's limits have none on
        this grid either); its verdict's ``bounds`` and ``certificate`` say how.
    """
    options = SolveOptions(
        pattern=pattern, step_length=step_length, friction=friction, n_grid=n_grid,
        solver=solver, periodic=periodic, engine=engine, zmp=zmp, toe=toe, rear_toe=rear_toe,
        path_fit=path_fit, constraints=constraints, stride=stride,
    )  # fmt: skip
    problem = build_problem(subject, options)
    try:
        stages, prof, _, _, bounds = solve_envelope(problem)
    except NoStep as exc:  # the edge of the public function: the caller's error
        raise InfeasibleError(exc.verdict) from exc
    t = step_time(stages, prof.x)

    def frozen(a):
        a = np.array(a, dtype=float)
        a.setflags(write=False)
        return a

    return Envelope(
        speed=problem.steps * problem.path.step_length / t,
        step_time=t,
        s=frozen(stages.s),
        sdot=frozen(np.sqrt(np.maximum(prof.x, 0.0))),
        lb=frozen(bounds.lb),
        ub=frozen(bounds.ub),
        rounds=bounds.rounds,
    )
