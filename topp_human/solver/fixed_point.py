"""The velocity fixed point: a climb through verified steps (convex restriction).

The Anderson limits depend on x = ṡ² through the joint velocity ``theta' ṡ``, so the stage rows
are not linear in x. This module replaces them, at every grid point i, by linear functions of x
that lie *inside* the true limits over a window ``x^k_i <= x_i <= X_i`` around a step ``x^k``
that is already known to meet them (see :class:`~topp_human.constraints.TorqueLimits` with an
inner :class:`~topp_human.constraints.base.SpeedWindow`). Every motion the restricted problem
admits then meets the true limits at the grid points, and ``x^k`` itself is admissible (the
bounds are exact at x^k), so the next iterate exists, is a step, and is at least as fast:

1. **Start.** A window ``[lo, hi]`` with lines anchored anywhere in it is a restriction too:
   if it has a step, that step meets the true limits. The engine tries ``[0, x_s]`` anchored at
   ``0.5 x_s`` (x_s the static solution, :func:`static_candidates`), and, without a step
   there, windows from the velocity envelope (:func:`envelope_candidates`);
   :func:`feasible_start` takes the first that gives a verified step.
2. **Climb** (:func:`climb`). From a verified step x^k: windows
   ``[x^k (1 - slack), x^k (1 + rho)²]`` with the lines anchored at x^k, solve, re-check the
   true limits at the grid points (the slopes come from samples; where sampling missed a dip
   the window is narrowed there and the iteration redone), accept if not slower. ``rho``
   follows the progress: where an iterate reaches its window's top the window grows,
   elsewhere it shrinks with the last change, so the lines tend to the tangents and the climb
   to the fixed point of the tangent iteration.
3. Stop when ``max |Δṡ| / ṡ < tol``, or when superlinear convergence puts the next change
   below it, or when an iterate is no faster than the last accepted step (to within
   :data:`STALLED`); the two last only where the rows that bind the step lie on the true
   limits (:func:`binding_gap`).

A grid-error check starts from the window around the coarser solve's step (its warm start);
it may take that start as its fixed point without climbing when the coarser climb's observed
quadratic rate puts the next change below half the tolerance (:func:`warm_change_estimate`,
:data:`WARM_SAFETY`) and the rows that bind the start lie on the true limits there
(:func:`binding_gap`, :data:`BINDING_GAP`).

See ``docs/theory.md`` ("The velocity fixed point") for the guarantee and its proof.
"""

from __future__ import annotations

import itertools
import logging
import math
from dataclasses import dataclass

import numpy as np

from ..constraints.base import PathConstraint, SpeedWindow
from ..errors import NoStep
from .assembly import end_accelerations
from .passes import Profile, relaxed_h
from .problem import StepProblem  # its earlier home: keep `fixed_point.StepProblem` working

logger = logging.getLogger(__name__)

__all__ = [
    "Iterate",
    "StepProblem",
    "climb",
    "feasible_start",
    "warm_change_estimate",
    "BINDING_GAP",
    "WARM_SAFETY",
    "binding_gap",
    "held_by_true_limits",
    "grid_torque_violation",
    "grid_violation",
    "relative_violations",
    "ENVELOPE_ANCHORS",
    "START_ANCHORS",
    "START_TOPS",
    "envelope_candidates",
    "static_candidates",
    "ITERATE_TOL",
]

#: Tops of the start windows, as fractions of the static solution's ṡ² [-], tried in turn.
START_TOPS = (1.0, 0.5, 0.2, 0.05)
#: Anchors of the start windows' inner lines, fractions of the static solution's ṡ² [-]
#: (capped at the top), tried in turn for each top.
START_ANCHORS = (0.5, 0.15)
#: Anchors of the start windows built from the velocity envelope, fractions of its fastest
#: step's ṡ² [-].
ENVELOPE_ANCHORS = (1.0, 0.8, 0.5, 0.25)
#: Largest violation of the true torque limits accepted at an iterate's grid points, relative
#: to 0.1 m g h [-] (the LP rows hold to ROW_TOL, about 1e-9 of that; VERIFY_GRID_TOL is 1e-6).
ITERATE_TOL = 1e-7
#: The climb's windows start this far below the iterate, relatively in ṡ² [-]: the iterate
#: meets the new rows only to the LP's tolerance, and where the admissible ṡ² is pinned
#: (a bottleneck at the maximum velocity curve) a window starting exactly at it could leave
#: no admissible motion by rounding alone. The lines are still exact at the iterate. Where
#: an iteration has no step all the same, the slack grows tenfold, up to MAX_SLACK.
LOWER_SLACK = 1e-6
MAX_SLACK = 1e-3
#: Stages whose relative defect |x_{i+1} - x_i - 2 Δ_i u_i| / x_{i+1} exceeds this are
#: repaired by :func:`consistent` (rounding leaves ~1e-8) ...
REPAIR_TOL = 1e-7
#: ... and an iterate whose largest defect stays above this is not accepted (its step time
#: would be off by about as much).
CONSISTENCY_TOL = 1e-6
#: Initial half-width of the climb's windows, in ṡ: X = x (1 + rho)² [-].
RHO_START = 0.1
#: Bounds of rho [-]: the floor keeps a window open well above the tolerance of the fixed
#: point; the ceiling keeps the chords of concave limits from becoming too conservative.
RHO_MIN, RHO_MAX = 1e-5, 3.0
#: Where an iterate reached the top of its window (relatively, in x), the window grows by
#: this factor in rho.
RHO_GROW = 4.0
#: The climb stops early when the last change fell below this fraction of the one before
#: (superlinear convergence) and the next change, estimated as change² / previous change,
#: is below the tolerance (and the rows that bind the iterate lie on the true limits:
#: :data:`BINDING_GAP`).
SUPERLINEAR = 0.05
#: Step times equal to within this (relative) count as equal: an iterate slower by no
#: more is accepted (the LP rows hold to ~1e-9).
SAME_TIME = 1e-9
#: An iterate slower than the last accepted one by at most this (relative; or by the current
#: slack, if larger) ends the climb there, where the rows that bind the accepted step lie on
#: the true limits (:data:`BINDING_GAP`): no further progress is possible beyond the passes'
#: rounding. (Where a bottleneck pins ṡ² at the maximum velocity curve, the forward pass clips
#: to a controllable set that is nearly a point, and a step is reproduced only to about 1e-5
#: in ṡ².)
STALLED = 1e-5
#: A grid-error check takes its warm start as its fixed point only where its estimated next
#: change (:func:`warm_change_estimate`) times this is below ``tol``: the estimate is not a bound.
#: On 22 drawn people (``python benchmarks/warm_check.py``) the true next change was 0.004 to
#: 1.36 times the estimate.
WARM_SAFETY = 2.0
#: Both estimates of a next change (the climb's superlinear stop, a check's warm start) hold
#: only where every row that binds the step lies within this of the true limits there,
#: relative to the row's size (:func:`binding_gap`) [-]: they assume lines exact at their
#: anchor, and a chord below the limit (a wide window's, or one to a far window top) that
#: stops the step holds it back by about its gap. Measured with numpy's AVX2 kernels:
#: the 48 warm starts taken on 60 drawn people (``python benchmarks/warm_check.py 60``) had
#: gaps of 2.6e-8 to 1.8e-6, the superlinear stops of 78 people drawn by the population
#: study up to 2.0e-6; the warm start that missed its fixed point by 3.7e-5 in speed had
#: 1.9e-3, the superlinear stop that missed it by 9.5e-6 (a young man) 1.1e-5.
BINDING_GAP = 5e-6
#: A stage row binds a step where its slack is at most this, relative to the row's size
#: ``|h| + |G| |y|`` [-] (the rows hold to ROW_TOL, 1e-9 of their scale; the LPs to about
#: 1e-9 too).
BINDING_TOL = 1e-7
#: How many times one climb iteration may be redone with narrower windows before the climb
#: stops at its last verified step.
MAX_REDOS = 6


@dataclass(frozen=True)
class Iterate:
    """One verified step of the climb (given to ``solve``'s ``callback``).

    Attributes
    ----------
    index : int
        0 for the start, then 1, 2, ...
    stages : Stages
        The restricted stage problems that produced it.
    profile : Profile
        Its profile (x at the grid points, u and the stage solutions).
    step_time : float
        Its step time [s] (the stages' own rule, 2 Δ / (ṡ_i + ṡ_{i+1})).
    violation : float
        Largest violation of the true torque limits at its grid points, relative to
        0.1 m g h [-] (at most :data:`ITERATE_TOL`).
    """

    index: int
    stages: object
    profile: object
    step_time: float
    violation: float


def per_phase(phases, x) -> list:
    """Split grid values, shape (N + 1,), into per-phase arrays (shared boundaries repeated).

    ``phases`` is the list of :class:`~topp_human.solver.assembly.PhaseGrid` (``stages.phases``
    or the problem's ``prepared``)."""
    out, start = [], 0
    for ph in phases:
        n = ph.s.size
        out.append(np.asarray(x[start : start + n]))
        start += n - 1
    return out


def windows(phases, lo, hi, kind="inner", anchor=None, checked=False) -> list:
    """Per-phase :class:`SpeedWindow` from grid arrays lo, hi (and anchor) of shape (N + 1,)
    [1/s²]."""
    anchors = [None] * len(phases) if anchor is None else per_phase(phases, anchor)
    return [
        SpeedWindow(a, b, kind, c, checked)
        for a, b, c in zip(per_phase(phases, lo), per_phase(phases, hi), anchors, strict=True)
    ]


def step_time(stages, x) -> float:
    """Step time [s] of grid values x = ṡ², shape (N + 1,) (2 Δ / (ṡ_i + ṡ_{i+1}) per stage)."""
    sd = np.sqrt(np.maximum(x, 0.0))
    return float(np.sum(2.0 * stages.delta / np.maximum(sd[1:] + sd[:-1], 1e-300)))


def grid_violation(stages, profile, constraints) -> np.ndarray:
    """Exact violation of constraint families at every grid point of a profile.

    Each grid point is checked with the unknowns of both stages that meet there (the end of
    the one before, the start of the one after), from the stage solutions ``y``, against each
    family's true rows at the point's own ṡ (tangents at x are exact at x;
    :meth:`~topp_human.constraints.PathConstraint.relative_violation`).

    Parameters
    ----------
    stages : Stages
    profile : Profile
    constraints : list of PathConstraint

    Returns
    -------
    ndarray, shape (N + 1,)
        Largest violation [-], relative to each row's typical magnitude (0.1 m g h for the
        torque rows); 0 where every row holds.
    """
    out = np.zeros(stages.s.size)
    if not constraints:
        return out
    u_start, u_end = end_accelerations(profile)
    x_all = np.maximum(np.asarray(profile.x, dtype=float), 0.0)
    first = 0
    for ph in stages.phases:
        n = ph.s.size
        idx = np.arange(first, first + n - 1)  # the phase's stages
        k = int(stages.k[idx[0]])
        x = x_all[first : first + n]
        ys = np.array([np.asarray(profile.y[i], dtype=float)[: 2 + 2 * k] for i in idx])
        e = ph.elim
        w_s = e.Wu[:-1] * u_start[idx, None] + e.Wx[:-1] * x[:-1, None] + e.Wc[:-1]
        w_e = e.Wu[1:] * u_end[idx, None] + e.Wx[1:] * x[1:, None] + e.Wc[1:]
        if k:
            w_s = w_s + np.einsum("njk,nk->nj", e.Nz[:-1], ys[:, 2 : 2 + k])
            w_e = w_e + np.einsum("njk,nk->nj", e.Nz[1:], ys[:, 2 + k : 2 + 2 * k])
        after = np.concatenate([w_s, w_e[-1:]])  # each point with the stage after it
        before = np.concatenate([w_s[:1], w_e])  # ... and with the stage before it
        sdot = np.sqrt(x)
        viol = np.zeros(n)
        for c in constraints:
            for v in relative_violations(c, ph.dyn, (after, before), sdot):
                viol = np.maximum(viol, v)
        out[first : first + n] = np.maximum(out[first : first + n], viol)
        first += n - 1
    return out


def relative_violations(family, dyn, ws, sdot) -> list:
    """``family.relative_violation(dyn, w, sdot)`` for each ``w`` of ``ws``, the family's rows
    at ``sdot`` built once for all of them where the family keeps the base class's
    :meth:`~topp_human.constraints.PathConstraint.relative_violation` (the same operations,
    so the same values to the last bit); else that method, once per ``w``.

    Parameters
    ----------
    family : PathConstraint
    dyn : PhaseDynamics
        At N points.
    ws : sequence of ndarray, shape (N, n_w) each
        Unknowns at the points.
    sdot : ndarray, shape (N,)
        Path velocity [1/s].

    Returns
    -------
    list of ndarray, shape (N,) each
        [-], relative to each row's ``Rows.scale``.
    """
    if type(family).relative_violation is not PathConstraint.relative_violation:
        return [family.relative_violation(dyn, w, sdot) for w in ws]
    x = np.asarray(sdot, dtype=float) ** 2
    rows = family.rows(dyn, x)  # exact at x (the tangent point)
    if rows.d.shape[1] == 0:
        return [np.zeros(np.shape(w)[0]) for w in ws]
    out = []
    for w in ws:
        lhs = np.einsum("nmj,nj->nm", rows.Cw, w) + rows.Cx * x[:, None]
        out.append(np.max(np.maximum(lhs - rows.d, 0.0) / rows.scale[None, :], axis=1))
    return out


def grid_torque_violation(stages, profile, torque) -> np.ndarray:
    """:func:`grid_violation` of one family (the torque limits), shape (N + 1,) [-]."""
    return grid_violation(stages, profile, [torque])


@dataclass
class _State:
    """A verified step: its stages, profile, controllable sets and boundary value."""

    stages: object
    profile: object
    K: object
    v: float
    violation: float

    @property
    def x(self):
        return np.asarray(self.profile.x, dtype=float)


def consistent(stages, profile, backend):
    """The profile with each stage's mean s̈ consistent with its ends' ṡ².

    The discretisation ties them: x_{i+1} = x_i + 2 Δ_i u_i. The forward pass keeps that to
    rounding, except where it is stuck at a point-like controllable set and restarts from a
    marginally lower state: the stage before then keeps its u. Such a stage (defect above
    :data:`REPAIR_TOL`, relatively) is re-solved with u fixed to ``(x_{i+1} - x_i) / (2
    Δ_i)``: any s̈ half-difference and free forces that its rows admit there are taken.

    Returns
    -------
    profile : Profile
    defect : float
        Largest remaining ``|x_{i+1} - x_i - 2 Δ_i u_i| / x_{i+1}`` [-] (where no admissible
        repair exists).
    """
    x = np.asarray(profile.x, dtype=float)
    u = np.asarray(profile.u, dtype=float)
    delta = stages.delta
    defect = np.abs(x[1:] - x[:-1] - 2.0 * delta * u) / np.maximum(np.abs(x[1:]), 1e-12)
    bad = np.flatnonzero(defect > REPAIR_TOL)
    if bad.size == 0:
        return profile, float(defect.max(initial=0.0))
    ys, us = list(profile.y), u.copy()
    for i in bad:
        ui = (x[i + 1] - x[i]) / (2.0 * delta[i])
        G, h = stages.G[i], relaxed_h(stages, i)
        if G.shape[1] <= 2:  # no free variables: the rows decide alone
            ok = np.all(G @ np.array([ui, x[i]]) <= h)
            y = np.array([ui, x[i]]) if ok else None
        else:
            rest = backend.solve(
                np.zeros(G.shape[1] - 2), G[:, 2:], h - G[:, 0] * ui - G[:, 1] * x[i]
            )
            y = None if rest is None else np.concatenate([[ui, x[i]], rest])
        if y is not None:
            ys[i], us[i] = y, ui
            defect[i] = 0.0
    logger.info("made %d stage(s) consistent; largest defect left %.3g", bad.size, defect.max())
    return Profile(profile.x, us, ys), float(defect.max(initial=0.0))


def _verified(problem, stages, prof, K, v):
    """The solve's step, made consistent, with its violation of the true limits of the
    families checked during the climb (a defect that could not be repaired counts as a
    violation)."""
    prof, defect = consistent(stages, prof, problem.backend)
    viol = grid_violation(stages, prof, problem.checked_families())
    worst = float(viol.max(initial=0.0))
    if defect > CONSISTENCY_TOL:
        worst = max(worst, math.inf)
    return _State(stages, prof, K, v, worst), viol


def settled(problem, state) -> bool:
    """Whether a step meets, at its grid points, every velocity-dependent family exactly:
    also those the climb cannot restrict (an equality curved in ṡ², such as a damper), which
    it meets only at its fixed point (to :data:`ITERATE_TOL`)."""
    late = [c for c in problem.checked_families(climb=False) if not c.inner_is_restriction]
    if not late:
        return True
    worst = float(grid_violation(state.stages, state.profile, late).max(initial=0.0))
    logger.info("climb: the families met at the fixed point only are violated by %.3g", worst)
    return worst <= ITERATE_TOL


def binding_gap(problem, state) -> float:
    """How far the rows that bind a verified step lie inside the true limits there [-].

    The step's stages hold the restricted rows (lines inside the limits over their windows).
    The same step is put into the rows of the true limits at its own ṡ² (the tangents, exact
    at x), row by row (rows matched by phase and name; the windows' own bounds have no
    counterpart). For each row that binds the step (its restricted slack at most
    :data:`BINDING_TOL` of the row's size ``|h| + |G| |y|``), the gap is its true slack less
    its restricted slack, relative to that size: where a line lies on the true limit at the
    step the gap is 0 to the line's curvature (a line exact at its anchor near the step);
    where a chord below the limit stops the step, the gap is how much further the true limit
    would let it go. Rows of families that do not depend on ṡ are the same in both, gap 0.

    Parameters
    ----------
    problem : StepProblem
    state : _State
        A verified step (its stages the restricted ones it was solved on).

    Returns
    -------
    float
        The largest gap over the binding rows [-] (0 where none binds).
    """
    st = state.stages
    tangent = problem.stages(per_phase(problem.prepared, state.x))
    worst = 0.0
    for p in range(len(st.phases)):
        idx = np.flatnonzero(st.phase_index == p)
        if idx.size == 0:
            continue
        rows_r, rows_t = _matched_rows(st.names[p], tangent.names[p])
        G = np.stack([st.G[i] for i in idx])[:, rows_r]  # (S, r, n)
        h = np.stack([st.h[i] for i in idx])[:, rows_r]
        Gt = np.stack([tangent.G[i] for i in idx])[:, rows_t]
        ht = np.stack([tangent.h[i] for i in idx])[:, rows_t]
        y = np.stack([np.asarray(state.profile.y[i], dtype=float) for i in idx])  # (S, n)
        size = np.abs(h) + np.einsum("srn,sn->sr", np.abs(G), np.abs(y)) + 1e-300
        slack = (h - np.einsum("srn,sn->sr", G, y)) / size
        slack_true = (ht - np.einsum("srn,sn->sr", Gt, y)) / size
        binds = slack <= BINDING_TOL
        if np.any(binds):
            worst = max(worst, float(np.max((slack_true - slack)[binds])))
    return worst


def held_by_true_limits(problem, state, what: str) -> bool:
    """Whether every row that binds a verified step lies within :data:`BINDING_GAP` of the
    true limits there (:func:`binding_gap`), as the estimates that end a climb early assume
    (the superlinear and stalled stops, a check's warm start: a chord below a limit that binds
    the step would hold it back unseen). Logs the gap where not; ``what`` names the estimate.
    """
    gap = binding_gap(problem, state)
    if gap > BINDING_GAP:
        logger.info("%s: a row that binds the step lies %.3g inside the true limits (above "
                    "%g); climbing on", what, gap, BINDING_GAP)  # fmt: skip
    return gap <= BINDING_GAP


def _matched_rows(names, names_true):
    """Indices into the stage rows ``[start rows, end rows, x >= 0]`` of two row layouts (row
    labels ``names`` and ``names_true`` per point) of the rows they share, start and end, in
    the same order: ``(rows, rows_true)``, arrays of int. A label that repeats is matched
    occurrence by occurrence."""

    def keyed(labels):
        seen: dict = {}
        out = []
        for label in labels:
            seen[label] = seen.get(label, -1) + 1
            out.append((label, seen[label]))
        return out

    where = {key: j for j, key in enumerate(keyed(names))}
    pairs = [(where[key], j) for j, key in enumerate(keyed(names_true)) if key in where]
    m, m_t = len(names), len(names_true)
    a = np.array([i for i, _ in pairs], dtype=int)
    b = np.array([j for _, j in pairs], dtype=int)
    return np.concatenate([a, m + a]), np.concatenate([b, m_t + b])


def static_candidates(shape, anchors=START_ANCHORS, tops=START_TOPS):
    """Start windows ``[0, c shape]`` anchored at ``a shape`` (``a`` capped at ``c``).

    Parameters
    ----------
    shape : ndarray, shape (N + 1,)
        A profile of ṡ² [1/s²] (the static solution).
    anchors, tops : sequence of float
        Fractions ``a`` and ``c`` of ``shape`` [-], every anchor for each top.

    Yields
    ------
    (label, lo, hi, anchor)
        ndarray, shape (N + 1,) each [1/s²].
    """
    shape = np.maximum(np.asarray(shape, dtype=float), 0.0)
    for c in tops:
        for a in anchors:
            yield (f"[0, {c:g} x_s], anchor {min(a, c):g} x_s", 0.0 * shape, c * shape,
                   min(a, c) * shape)  # fmt: skip


def envelope_candidates(x_env, lb, ub, fractions=ENVELOPE_ANCHORS):
    """Start windows ``[lb, ub]`` (the speed bounds no step leaves) anchored at ``f x_env``.

    ``x_env`` is the velocity envelope's fastest step [1/s²]; the anchors are clipped into
    the windows. Yields ``(label, lo, hi, anchor)`` as :func:`static_candidates`.
    """
    for f in fractions:
        anchor = np.clip(f * np.asarray(x_env, dtype=float), lb, ub)
        yield f"[lb, ub], anchor {f:g} x_envelope", lb, ub, anchor


def feasible_start(problem, candidates, rescue=False):
    """A step that meets the true limits: the first inner window of ``candidates`` with a step.

    In a window ``[lo, hi]`` each limit is replaced by the line that lies inside it over the
    window and is tightest at the anchor (see :class:`~topp_human.constraints.TorqueLimits`),
    so every step of the restricted problem meets the true limits at the grid points; it is
    re-checked (:func:`grid_violation`).

    Parameters
    ----------
    problem : StepProblem
    candidates : iterable of (str, ndarray, ndarray, ndarray)
        ``(label, lo, hi, anchor)``, arrays of shape (N + 1,) [1/s²], tried in turn.
    rescue : bool
        Let the whole-step SOCP decide where the periodic search finds no step
        (:meth:`StepProblem.solve_stages`).

    Returns
    -------
    state : _State or None
        The first verified step found, or None.
    tried : int
        How many windows were solved.
    """
    tried = 0
    for label, lo, hi, anchor in candidates:
        for checked in (False, True):  # checked lines only when the cheap ones fail the check
            ref = windows(problem.prepared, lo, np.maximum(hi, lo), anchor=anchor, checked=checked)
            tried += 1
            try:
                st, prof, K, v = problem.solve(ref, rescue=rescue)
            except NoStep as exc:
                logger.info("start window %s: no step (%s)", label, exc)
                break
            state, _ = _verified(problem, st, prof, K, v)
            if state.violation <= ITERATE_TOL:
                logger.info("start window %s: step time %.6g s", label, step_time(st, prof.x))
                return state, tried
            logger.info("start window %s: violation %.3g", label, state.violation)
    return None, tried


def warm_change_estimate(changes, start_x, anchor, top) -> float | None:
    """The estimated change of the next climb iteration from a warm start, or None.

    A grid-error check's warm start is the step of the window ``[0, top]`` with its lines
    anchored at ``anchor`` (the coarser grid's step interpolated), that is one climb
    iteration from ``anchor``; its change is ``c0 = max |Δṡ| / ṡ`` between the two. The lines
    are exact at their anchor and inner around it, so the climb's map is a Newton-type
    iteration: near the fixed point the change falls quadratically, ``c_{k+1} ≈ C c_k²``.
    The coarser climb (same subject, path and limits, another grid) shows ``C``: the largest
    ratio ``c_{k+1} / c_k²`` over its iterates whose change fell. The next change from the
    start is then estimated at ``C c0²``.

    Like the climb's own superlinear stop (:data:`SUPERLINEAR`), this is an estimate from the
    observed rate, not a bound. Measured on the reference cases of issue 20
    (``tests/data/make_perf_reference.py``): estimates 1e-7 to 5e-7 where the next change is
    1.5e-9 to 1.8e-8; on 22 drawn people the next change was 0.004 to 1.36 times the estimate
    (``benchmarks/warm_check.py``), hence the factor :data:`WARM_SAFETY` on its use.

    Parameters
    ----------
    changes : sequence of float
        The coarser climb's changes [-] (:func:`climb`), in order.
    start_x, anchor, top : ndarray, shape (N + 1,)
        The warm start's ṡ², the window's anchor and top [1/s²].

    Returns
    -------
    float or None
        The estimate [-]; None where it cannot be made: no falling change in ``changes``
        (no rate observed), a start at its window's top somewhere (the window, not the
        limits, stopped it there), or a start or anchor that is not positive.
    """
    start_x = np.asarray(start_x, dtype=float)
    anchor = np.asarray(anchor, dtype=float)
    if np.any(start_x <= 0.0) or np.any(anchor <= 0.0):
        return None
    if np.any(start_x >= np.asarray(top, dtype=float) * (1.0 - 1e-6)):
        return None
    rates = [b / a**2 for a, b in itertools.pairwise(changes) if 0.0 < b < a]
    if not rates:
        return None
    sd = np.sqrt(start_x)
    c0 = float(np.max(np.abs(sd - np.sqrt(anchor)) / sd))
    return max(rates) * c0**2


def climb(problem, start, tol, max_iterations, callback=None):
    """Climb from a verified step to the fixed point through verified steps.

    Returns
    -------
    state : _State
        The last verified step (converged when ``converged``).
    history : list of float
        Step times [s] of the start and of every accepted iterate (non-increasing).
    converged : bool
    solves : int
        Restricted problems solved (redone and rejected iterations included).
    stalled : int or None
        The iteration at which no step passed the re-check after :data:`MAX_REDOS` redos (the
        climb stopped there, not at ``max_iterations``), or None.
    changes : list of float
        The change max |Δṡ|/ṡ [-] of every accepted iterate, in order (one per entry of
        ``history`` after the first): the climb's observed rate of convergence, which
        :func:`warm_change_estimate` reads.
    """
    state = start
    n = state.x.size
    rho = np.full(n, RHO_START)
    history = [step_time(state.stages, state.x)]
    changes = []
    if callback is not None:
        callback(Iterate(0, state.stages, state.profile, history[-1], state.violation))
    change = math.inf
    prev_change = None
    slack = LOWER_SLACK
    solves = 0
    for it in range(1, max_iterations + 1):
        x = state.x
        for _ in range(MAX_REDOS + 1):
            hi = x * (1.0 + rho) ** 2
            ref = windows(problem.prepared, x * (1.0 - slack), hi, anchor=x)
            solves += 1
            try:
                st, prof, K, v = problem.solve(ref, v_guess=state.v, rescue=True)
            except NoStep as exc:
                # not expected in exact arithmetic: the previous step is admissible (the
                # bounds are exact at it); at a pinned bottleneck the LP's tolerances can do
                # it. Open the window further below the iterate and redo.
                slack = min(10.0 * slack, MAX_SLACK)
                logger.info("climb iteration %d: no step (%s); slack %.0e", it, exc, slack)
                continue
            new, viol = _verified(problem, st, prof, K, v)
            if new.violation <= ITERATE_TOL:
                break
            bad = viol > ITERATE_TOL
            logger.info(
                "climb iteration %d: %d grid points violate the true limits (%.3g); narrowing",
                it,
                int(bad.sum()),
                new.violation,
            )
            rho = np.where(bad, np.maximum(rho / RHO_GROW, RHO_MIN), rho)
        else:
            logger.warning("climb iteration %d: no verified step after %d redos", it, MAX_REDOS)
            return state, history, False, solves, it, changes
        sd_old, sd_new = np.sqrt(x), np.sqrt(new.x)
        rel = (sd_new - sd_old) / np.maximum(sd_new, 1e-12)
        # a fall inside the window's slack below the iterate is rounding, not progress
        change = float(max(np.max(rel), np.max(-rel - 0.5 * slack), 0.0))
        t_new = step_time(new.stages, new.x)
        logger.info(
            "climb iteration %d: step time %.9g s, max |dsdot|/sdot = %.3g", it, t_new, change
        )
        if t_new > history[-1] * (1.0 + SAME_TIME):
            # slower (the windows start a slack below the iterate, and the SOCP rescue
            # minimises time rather than taking the pointwise-highest profile): keep the
            # faster step, so the accepted speeds never decrease. Slower by less than
            # STALLED: the fixed point is reached up to the passes' rounding, where the rows
            # that bind the last accepted step lie on the true limits (a chord below a limit
            # that binds it could hold back every iterate as well: BINDING_GAP)
            stalled = change >= tol and t_new <= history[-1] * (1.0 + max(STALLED, slack))
            if (
                (change < tol or stalled)
                and settled(problem, state)
                and (not stalled or held_by_true_limits(problem, state, "climb (stalled)"))
            ):
                return state, history, True, solves, None, changes
            rho = np.maximum(rho / RHO_GROW, RHO_MIN)
            continue
        history.append(t_new)
        changes.append(change)
        slack = max(slack / 10.0, LOWER_SLACK)
        top = new.x >= hi * (1.0 - 1e-6)
        step = np.sqrt(np.maximum(new.x, 0.0) / np.maximum(x, 1e-300)) - 1.0
        rho = np.where(
            top,
            np.minimum(rho * RHO_GROW, RHO_MAX),
            np.clip(np.maximum(2.0 * change, 4.0 * step), RHO_MIN, RHO_MAX),
        )
        state = new
        if callback is not None:
            callback(Iterate(it, st, prof, history[-1], state.violation))
        if change < tol and settled(problem, state):
            return state, history, True, solves, None, changes
        # superlinear convergence observed (no window reached, the change fell by more than
        # SUPERLINEAR): the next change is estimated at change² / previous change
        if (
            prev_change is not None
            and not np.any(top)
            and change < SUPERLINEAR * prev_change
            and change**2 / prev_change < tol
            and settled(problem, state)
        ):
            # the estimate assumes lines exact at their anchor: a chord to a far window top
            # that binds the iterate holds it back (a young man: 9.5e-6 in speed, BINDING_GAP)
            if held_by_true_limits(problem, state, "climb (superlinear)"):
                logger.info("climb: next change estimated at %.3g < tol", change**2 / prev_change)
                return state, history, True, solves, None, changes
        prev_change = change
    return state, history, False, solves, None, changes
