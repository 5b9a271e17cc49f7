"""Which capacity to train: exact sensitivities of the speed from one solve's multipliers.

For a solved step (a :class:`~topp_human.Result`), :func:`sensitivity` gives, for every
capacity of the subject, the derivative of the average speed with respect to the logarithm of
that capacity's factor,

    dv / d ln k   [m/s]   (the speed gained per relative change of the capacity),

for the six Anderson strength scales of ``Subject(strength_scale=...)`` (both legs), the toe
joint's active flexor and extensor capacities and the friction coefficient. No solve is
repeated per capacity: the derivatives come from the optimal multipliers of the converged
problem (the envelope theorem).

The method
----------
1. **The converged, window-free problem.** The velocity fixed point ends at a step x* = ṡ²
   whose restricted rows carry windows ``x >= x^k (1 - slack)`` that are tight at convergence;
   their multipliers would leak into any sensitivity read from that problem. So the stage rows
   are rebuilt at x* with every Anderson limit replaced by its tangent in x at x* (its value and
   its slope in x = ṡ² at the step's own joint velocity) and without windows. At the fixed point
   x* is optimal for its own tangents (a KKT point of the discretised problem, docs/theory.md);
   this problem is convex, and its optimum is x* again.
2. **Its multipliers.** The whole-step SOCP of :mod:`topp_human.solver.socp` (step time
   ``T = sum 2 Δ_i / (ṡ_i + ṡ_{i+1})``, the stage rows ``G_i y_i <= h_i``, ``x_{i+1} = x_i + 2
   Δ_i u_i`` and the periodic boundary ``x_0 = x_N``) is solved once by clarabel, with its
   duals lambda >= 0. Its step time is compared with the result's (``step_time_gap``).
3. **Envelope theorem.** For a parameter theta of the rows,
   ``dT/dtheta = -sum_i lambda_i · (dh_i/dtheta - dG_i/dtheta · y_i*)``, and with the step
   length D fixed, ``v = D / T`` gives ``dv/dtheta = -(v / T) dT/dtheta``. Every capacity enters
   its rows linearly (an Anderson scale multiplies the active torque, not the passive one; a toe
   capacity shifts its box; mu multiplies the normal forces in the friction rows), so the row
   derivatives are exact differences of rebuilt rows: ``rows(k) - rows(0)`` for
   ``d/d ln k`` (``2 (rows(mu) - rows(mu / 2))`` for friction). This is assembly, not a solve.
4. **How the velocity dependence enters.** A tangent row reads ``tau - beta x <= tau_lim(x*) -
   beta x*`` with ``beta = dtau_lim/dx`` at x*; a scale k multiplies both the active part of
   ``tau_lim(x*)`` and of ``beta``. In ``dh - dG · y*`` the slope terms cancel at y* (they
   leave ``dbeta (x - x*)``, zero at the step), so each row contributes its multiplier times
   the **active torque at the step's own joint angle and velocity**, ``k A(theta*,
   theta_dot*)`` (concentric: less than isometric; eccentric: more). The slopes ``beta`` still
   matter: they are in the stationarity conditions that fix the multipliers.
5. **Degeneracy.** The optimal multipliers need not be unique (degenerate or switching active
   sets); then the speed has different one-sided derivatives. With the primal step unique (its
   ṡ² and s̈ are; forces and s̈ differences do not enter the strength rows' derivatives), the
   derivative for an increase of the factor is the smallest, for a decrease the largest value
   of ``(v / T) lambda · (dh - dG y*)`` over the optimal dual face (Gol'shtein's theorem). The
   face is the polyhedron of multipliers >= 0 of the rows active at the optimum that satisfy
   the stationarity conditions of the SOCP (reduced to ṡ², s̈ and the stages' extra
   variables); two small LPs per capacity (HiGHS) give its extremes. Where they differ by more
   than :data:`KINK_ATOL` m/s and :data:`KINK_RTOL` relatively, the capacity is reported not
   differentiable, with both one-sided values and no two-sided one.

The breakdowns per side (right and left leg) and per phase use the SOCP's multipliers (an
interior point: about the centre of the optimal dual face); where the derivative exists they
add up to it.

Oracle: central finite differences of full solves
(:func:`topp_human.sensitivities.finite_difference`, ``tests/test_sensitivity.py``).

This module reads a Result (duck-typed) and never solves a step: it sits below the solve of
:mod:`topp_human.api` and the report that draws it. :mod:`topp_human.sensitivities`
is its public home (re-exports, and the finite-difference oracle, which solves).
"""

from __future__ import annotations

import dataclasses
import logging
import textwrap
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from scipy import sparse
from scipy.optimize import linprog
from scipy.sparse import hstack, vstack

from .constraints import ContactConditions
from .errors import ConfigError, SolverError
from .solver.assembly import build_stages
from .solver.fixed_point import per_phase, step_time
from .solver.socp import solve_socp
from .subject.strength import ACTION_KEYS

logger = logging.getLogger(__name__)

__all__ = [
    "CAPACITIES",
    "CAPACITY_ROWS",
    "KINK_ATOL",
    "KINK_RTOL",
    "STRENGTH_NAMES",
    "Sensitivity",
    "binding_shares",
    "sensitivity",
]

#: The six Anderson scales, as ``Subject(strength_scale=...)`` names them.
STRENGTH_NAMES = (
    "hip_flexion",
    "hip_extension",
    "knee_flexion",
    "knee_extension",
    "ankle_plantarflexion",
    "ankle_dorsiflexion",
)
#: Every capacity of :attr:`Sensitivity.speed`, in this order.
CAPACITIES = (*STRENGTH_NAMES, "toe_flexion", "toe_extension", "friction")
#: The rows each capacity enters (``<joint>`` any side): its torque direction's limit rows
#: (flexion and dorsiflexion are the ``max`` rows, :mod:`topp_human.glossary`), or friction.
CAPACITY_ROWS = MappingProxyType(
    {
        "hip_flexion": ("torque:hip_", ":max"),
        "hip_extension": ("torque:hip_", ":min"),
        "knee_flexion": ("torque:knee_", ":max"),
        "knee_extension": ("torque:knee_", ":min"),
        "ankle_plantarflexion": ("torque:ankle_", ":min"),
        "ankle_dorsiflexion": ("torque:ankle_", ":max"),
        "toe_flexion": ("torque:toe_", ":min"),
        "toe_extension": ("torque:toe_", ":max"),
        "friction": ("friction:", ""),
    }
)
#: Points where ṡ is within this share of the maximum velocity curve touch it [-].
TOUCH_RTOL = 1e-6
#: One-sided derivatives closer than this [m/s] (or than KINK_RTOL relatively) are one value.
KINK_ATOL = 1e-5
#: ... relative part of the same test [-]: the LP and SOCP tolerances leave about 1e-7.
KINK_RTOL = 1e-3
#: A row counts as active at the optimum when its slack, divided by ``1 + sum |G_row|``, is
#: at most this [-] (clarabel's optimum holds the active rows to about 1e-9 of that scale; the
#: inactive rows of the default subject have 1e-2 and more).
ACTIVE_TOL = 1e-6
#: Smallest residual allowed in the stationarity conditions of the optimal dual face,
#: relative to max |grad T| [-]. The face is taken with twice the smallest residual that any
#: multipliers reach (about 1e-9 for the default subject): the spread of the extremes grows
#: with the residual allowed (1e-7 m/s on the toe extensors at 1e-8, 4e-4 m/s at 1e-5), so it
#: must be as small as the LP can hold.
FACE_TOL = 1e-10
#: Times the face's residual is widened (by 4 each) when HiGHS reports a face LP infeasible.
FACE_RETRIES = 6
#: Torque models whose rows are linear in the capacities (``"constant"`` is not: its box is
#: a maximum over the step's angles and reachable velocities).
SUPPORTED_MODELS = ("anderson2007", "isometric")

_PHASES = ("DSP", "SSP_FF", "SSP_FR")
_SIDES = ("right", "left")


def _frozen_map(d: dict) -> Mapping:
    return MappingProxyType(dict(d))


@dataclass(frozen=True)
class Sensitivity:
    """The speed's sensitivities to every capacity of the subject, from one solve.

    All derivatives are per unit of ln(factor): ``0.1 * speed[name]`` is about the speed gained
    [m/s] by a capacity 10 % larger.

    Attributes
    ----------
    speed : mapping of str to float or None
        Name (:data:`CAPACITIES`) to dv/d ln k [m/s]; None where the speed is not
        differentiable in that capacity (see :attr:`increase`, :attr:`decrease`).
    increase, decrease : mapping of str to float
        One-sided derivatives [m/s]: ``lim (v(k (1 + h)) - v(k)) / ln(1 + h)`` for h -> 0+
        (the capacity grows) and for h -> 0- (it shrinks). Equal (to tolerance) where
        :attr:`differentiable`; otherwise ``increase < decrease`` (a kink: another constraint
        takes over).
    differentiable : mapping of str to bool
    notes : mapping of str to str
        Why a capacity has a kink or no effect ("" when nothing needs saying).
    by_side : mapping of str to mapping of str to float
        Name to ``{"right": ..., "left": ...}`` [m/s], the contributions of each leg's rows
        (the stance leg is the right one over the whole step). Friction: the right foot's and
        the left toe's rows.
    by_phase : mapping of str to mapping of str to float
        Name to ``{"DSP": ..., "SSP_FF": ..., "SSP_FR": ...}`` [m/s], the contributions of
        each phase's stages (a phase boundary belongs to the stage before it for its end rows).
    by_point : mapping of str to ndarray, shape (N + 1,)
        Name to the contribution of the rows at each grid point [m/s] (sums to the central
        value).
    central : mapping of str to float
        Name to the derivative with the SOCP's own multipliers [m/s] (the breakdowns add up to
        it); between :attr:`increase` and :attr:`decrease`.
    capacity : mapping of str to float
        The capacity itself: peak isometric active torque of that joint direction, one leg
        [N·m] (``scale * calibration * C1 m g h``); the toe's active capacity [N·m]; the
        friction coefficient [-] (None: no friction rows).
    per_torque : mapping of str to float or None
        dv/dC [m/s per N·m] for the torque capacities (``speed / capacity``: the speed per N·m
        of peak torque added to that direction of both legs); None for friction, where the
        speed is not differentiable, or where the capacity is 0.
    average_speed : float
        The result's speed [m/s].
    step_time : float
        The result's step time [s].
    step_time_gap : float
        |T(SOCP of the window-free tangent rows) - T(result)| / T(result) [-]: how close the
        result is to the optimum of its own tangents (the fixed point's tolerance).
    timings : mapping of str to float
        Wall time [s] of the assembly, the SOCP and the face LPs.
    binding_share : mapping of str to float
        Name to the share of the step time during which any of its rows binds [-]
        (:data:`CAPACITY_ROWS`; the stages whose start point lists the row in
        ``result.active``).
    peak_s : mapping of str to float or None
        Name to the path position of its largest contribution (:attr:`by_point`) [-]; None
        where it contributes nothing.
    peak_share : mapping of str to float
        Name to the share of its central derivative that comes from that one point [-].
    touch_points : tuple of float
        Path positions where ṡ touches the maximum velocity curve (within
        :data:`TOUCH_RTOL`): the points that set the speed of the arcs on either side.
    """

    speed: Mapping
    increase: Mapping
    decrease: Mapping
    differentiable: Mapping
    notes: Mapping
    by_side: Mapping
    by_phase: Mapping
    by_point: Mapping = field(repr=False)
    central: Mapping = field(repr=False)
    capacity: Mapping = field(repr=False)
    per_torque: Mapping = field(repr=False)
    average_speed: float = 0.0
    step_time: float = 0.0
    step_time_gap: float = 0.0
    timings: Mapping = field(default_factory=dict, repr=False)
    binding_share: Mapping = field(default_factory=dict, repr=False)
    peak_s: Mapping = field(default_factory=dict, repr=False)
    peak_share: Mapping = field(default_factory=dict, repr=False)
    touch_points: tuple = ()

    def ranked(self) -> tuple:
        """Capacity names, the largest gain for an increase first."""
        return tuple(sorted(CAPACITIES, key=lambda n: -self.increase[n]))

    def to_text(self) -> str:
        """A ranked table: derivative [m/s], +10 % in km/h, per N·m, main phase and side."""
        head = (
            f"speed {self.average_speed:.4f} m/s = {3.6 * self.average_speed:.3f} km/h; "
            "d(speed)/d(ln capacity), ranked by the gain of an increase"
        )
        cols = (
            "capacity",
            "dv/dlnk [m/s]",
            "+10% [km/h]",
            "dv/dC [m/s/N·m]",
            "right [m/s]",
            "left [m/s]",
            "DSP",
            "SSP_FF",
            "SSP_FR",
            "note",
        )
        rows = []
        for name in self.ranked():
            value = self.speed[name]
            if value is None:
                text = f"+{self.increase[name]:.4g} / -{self.decrease[name]:.4g}"
            else:
                text = f"{value:.4g}"
            per = self.per_torque[name]
            rows.append(
                (
                    name,
                    text,
                    f"{3.6 * 0.1 * self.increase[name]:.3g}",
                    "-" if per is None else f"{per:.3g}",
                    f"{self.by_side[name]['right']:.3g}",
                    f"{self.by_side[name]['left']:.3g}",
                    *(f"{self.by_phase[name][p]:.3g}" for p in _PHASES),
                    self.notes[name],
                )
            )
        widths = [max(len(c), *(len(r[k]) for r in rows)) for k, c in enumerate(cols)]
        lines = [head, "  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True))]
        lines.append("  ".join("-" * w for w in widths))
        for r in rows:
            lines.append("  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)).rstrip())
        lines.append(
            "(a kink shows +increase / -decrease: the one-sided derivatives for a larger and "
            "a smaller capacity)"
        )
        lines += self._why_text()
        return "\n".join(lines)

    def _why_text(self) -> list:
        """Why the ranking is not the saturation table's: each leading capacity's share of the
        summed gains, of the step time it binds, and where its gain comes from."""
        if not self.binding_share:
            return []
        gains = {n: max(self.increase[n], 0.0) for n in CAPACITIES}
        total = sum(gains.values())
        top = [n for n in self.ranked() if gains[n] > 0.0][:4]
        if total <= 0.0 or not top:
            return []
        touch = ", ".join(f"{s:.3f}" for s in self.touch_points) or "none"
        why = (
            "Binding time is not influence: a capacity's gain is the step time its rows' "
            "multipliers save, and these are large only where a row holds ṡ on the maximum "
            f"velocity curve (ṡ touches it at s = {touch}), since that point sets the speed of "
            "the arcs on either side; a row binding along an arc only shapes that arc."
        )
        lines = [
            "",
            *textwrap.wrap(why, 96),
            f"  {'capacity':20s}  {'share of the gains':>18s}  {'binds [% of step]':>17s}  "
            "from one point",
        ]
        for n in top:
            peak = self.peak_s.get(n)
            where = "-" if peak is None else f"{100 * self.peak_share[n]:.0f} % at s = {peak:.3f}"
            lines.append(
                f"  {n:20s}  {100 * gains[n] / total:17.0f}%  "
                f"{100 * self.binding_share.get(n, 0.0):16.0f}%  {where}"
            )
        return lines

    def __str__(self) -> str:
        return self.to_text()


# --------------------------------------------------------------------------------------------
# The rows and their derivatives
# --------------------------------------------------------------------------------------------


def _context(result):
    """model, path, prepared phases, torque and contact constraints of a result."""
    ctx = getattr(result, "_ctx", None)
    if not isinstance(ctx, dict) or "stages" not in ctx:
        raise ConfigError(
            f"sensitivity needs a Result of topp_human.solve, got {type(result).__name__}."
        )
    torque, contact, *others = ctx["constraints"]
    if others:
        names = ", ".join(type(c).__name__ for c in others)
        raise ConfigError(
            f"sensitivity supports results constrained by the torque limits and the contact "
            f"conditions only; this result also has {names} (e.g. a prosthesis). Use "
            "studies.strength for it (finite differences by re-solving)."
        )
    model = getattr(torque, "model", None)
    if model not in SUPPORTED_MODELS:
        raise ConfigError(
            f"sensitivity: torque_limits = {model!r} is not supported; give a result solved "
            f"with one of {SUPPORTED_MODELS} (the 'constant' box is a maximum over the step's "
            "angles and reachable velocities, not linear in the capacities)."
        )
    return ctx["model"], result.path, list(ctx["stages"].phases), torque, contact


def _zeroed(name, torque, contact):
    """(torque, contact, factor): the constraints with capacity ``name`` removed (or halved,
    for friction) and the factor that turns ``rows - rows_zeroed`` into d rows / d ln k."""

    strength = torque.strength
    if name in STRENGTH_NAMES:
        return torque.with_strength(strength.with_scale({name: 0.0})), contact, 1.0
    if name in ("toe_flexion", "toe_extension"):
        field_name = name.split("_", 1)[1]
        toe = dataclasses.replace(strength.toe, **{field_name: 0.0})
        return torque.with_strength(strength.with_toe(toe)), contact, 1.0
    half = ContactConditions(0.5 * contact.friction, zmp=contact.zmp)
    return torque, half, 2.0


def _stages(model, path, prepared, constraints, x):
    grids = [ph.s for ph in prepared]
    return build_stages(model, path, grids, constraints, per_phase(prepared, x), prepared)


def _capacity(name, torque, contact) -> float | None:
    strength = torque.strength
    if name in STRENGTH_NAMES:
        key = next(k for k in ACTION_KEYS if f"{k[0]}_{k[1]}" == name)
        return float(strength.peak_isometric(*key))
    if name == "toe_flexion":
        return float(-strength.toe.bounds(strength)[0])
    if name == "toe_extension":
        return float(strength.toe.bounds(strength)[1])
    return None if contact.friction is None else float(contact.friction)


def _note_inactive(name, torque, contact) -> str:
    if name == "friction" and contact.friction is None:
        return "no friction rows (friction=None)"
    if name.startswith("toe_") and torque.toe != "limited":
        return f"toe={torque.toe!r}: the toe capacities have no rows"
    return ""


# --------------------------------------------------------------------------------------------
# The optimal dual face
# --------------------------------------------------------------------------------------------


def _layout(stages):
    """Primal layout of the reduced KKT system: u (N), x (N + 1), extras per stage."""
    n = len(stages.G)
    ne = np.array([G.shape[1] - 2 for G in stages.G])
    zoff = 2 * n + 1 + np.concatenate([[0], np.cumsum(ne)])
    return n, ne, zoff, int(zoff[-1])


class _Face:
    """The optimal dual face of the window-free SOCP: multipliers >= 0 of the active rows and
    free multipliers of the equalities that satisfy the stationarity conditions.

    In the primal variables p = [u_0..u_{N-1}, x_0..x_N, extras of each stage] the conditions
    read ``grad T(x) + E^T mu + sum_j lambda_j g_j = 0`` with ``g_j`` the row's coefficients,
    ``E`` the rows ``x_{i+1} - x_i - 2 Δ_i u_i = 0`` (and ``x_0 - x_N = 0``). The multipliers
    are those of the rows scaled by ``1 + sum |G_row|`` (as in the SOCP) and the conditions are
    divided by ``max |grad T|``, so that the LPs are well scaled; their residual is allowed up
    to the smallest one possible (an LP) times 2, and at least :data:`FACE_TOL`.
    """

    def __init__(self, stages, profile, lam, periodic):
        n, ne, zoff, nvar = _layout(stages)
        x = np.asarray(profile.x, dtype=float)
        sd = np.sqrt(np.maximum(x, 1e-300))
        # grad of T = sum 2 Δ_i / (sd_i + sd_{i+1}) in x: -2 Δ / (sd_i + sd_{i+1})² / (2 sd)
        w = 2.0 * stages.delta / (sd[:-1] + sd[1:]) ** 2
        grad = np.zeros(nvar)
        grad[n : 2 * n] -= w / (2.0 * sd[:-1])
        grad[n + 1 : 2 * n + 1] -= w / (2.0 * sd[1:])
        rows, cols, vals = [], [], []
        self.index = []  # (stage, row) of each multiplier column
        scaled = []
        col = 0
        for i in range(n):
            G, h = stages.G[i], stages.h[i]
            y = np.asarray(profile.y[i], dtype=float)
            scale = 1.0 + np.abs(G).sum(axis=1)
            slack = (h - G @ y) / scale
            active = np.flatnonzero(slack <= ACTIVE_TOL)
            var = np.concatenate([[i, n + i], zoff[i] + np.arange(ne[i])])
            for j in active:
                g = G[j] / scale[j]
                nz = np.flatnonzero(g)
                rows.append(var[nz])
                cols.append(np.full(nz.size, col))
                vals.append(g[nz])
                self.index.append((i, j))
                scaled.append(lam[i][j] * scale[j])
                col += 1
        n_lam = col
        # equality multipliers
        k = np.arange(n)
        rows += [n + k + 1, n + k, k]
        cols += [n_lam + k] * 3
        vals += [np.ones(n), -np.ones(n), -2.0 * stages.delta]
        n_mu = n
        if periodic:
            rows.append(np.array([n, 2 * n]))
            cols.append(np.array([n_lam + n, n_lam + n]))
            vals.append(np.array([1.0, -1.0]))
            n_mu += 1
        unit = float(np.max(np.abs(grad)))  # the conditions divided by it: O(1) for HiGHS
        self.M = sparse.csr_matrix(
            (np.concatenate(vals) / unit, (np.concatenate(rows), np.concatenate(cols))),
            shape=(nvar, n_lam + n_mu),
        )
        self.grad = grad / unit
        self.unit = unit
        self.n_lam, self.n_mu = n_lam, n_mu
        self.scaled = np.asarray(scaled)
        self.eps = self._residual()

    def _residual(self) -> float:
        """Smallest ``max |M v + grad|`` over the face's sign conditions (an LP): the face is
        taken with twice this residual allowed (at least :data:`FACE_TOL`)."""
        m = self.M.shape[0]
        ones = np.ones((m, 1))
        A = vstack([hstack([self.M, -ones]), hstack([-self.M, -ones])]).tocsr()
        b = np.concatenate([-self.grad, self.grad])
        c = np.zeros(self.M.shape[1] + 1)
        c[-1] = 1.0
        bounds = [(0, None)] * self.n_lam + [(None, None)] * self.n_mu + [(0, None)]
        res = linprog(c, A_ub=A, b_ub=b, bounds=bounds, method="highs")
        if res.status != 0:
            raise SolverError(f"sensitivity: the stationarity LP failed ({res.message})")
        return max(2.0 * float(res.x[-1]), FACE_TOL)

    def extremes(self, coef):
        """(min, max) of ``coef · lambda`` (coef per multiplier column, scaled rows) over the
        face (the multipliers in the units of :func:`~topp_human.solver.socp.solve_socp`)."""
        if not np.any(coef):
            return 0.0, 0.0
        A = vstack([self.M, -self.M]).tocsr()
        c = np.concatenate([coef, np.zeros(self.n_mu)])
        bounds = [(0, None)] * self.n_lam + [(None, None)] * self.n_mu
        out = []
        for sign in (1.0, -1.0):
            eps = self.eps
            for _ in range(FACE_RETRIES):  # HiGHS's tolerances can miss a face this thin
                b = np.concatenate([-self.grad + eps, self.grad + eps])
                res = linprog(sign * c, A_ub=A, b_ub=b, bounds=bounds, method="highs")
                if res.status == 0:
                    break
                eps *= 4.0
            else:
                raise SolverError(f"sensitivity: a dual-face LP failed ({res.message})")
            out.append(sign * float(res.fun))
        return out[0], out[1]


# --------------------------------------------------------------------------------------------
# The public function
# --------------------------------------------------------------------------------------------


def sensitivity(result) -> Sensitivity:
    """Sensitivities of the speed to every capacity, from the multipliers of one solve.

    See the module docstring for the method (envelope theorem on the window-free tangent rows
    at the converged step, one SOCP with duals, two LPs per capacity over the optimal dual
    face).

    Parameters
    ----------
    result : Result
        A periodic or free-ended step of :func:`topp_human.solve` with
        ``torque_limits="anderson2007"`` (velocity dependent or static) or ``"isometric"``.

    Returns
    -------
    Sensitivity

    Raises
    ------
    ConfigError
        For a result of ``torque_limits="constant"``, one with constraint families beyond the
        torque limits and the contact conditions (a prosthesis), or an object that is not a
        Result.
    SolverError
        If clarabel or HiGHS fails on the window-free problem.

    Examples
    --------
    >>> import topp_human
    >>> sens = topp_human.sensitivity(topp_human.solve())   # doctest: +SKIP
    >>> print(sens.to_text())                                # doctest: +SKIP
    """
    model, path, prepared, torque, contact = _context(result)
    periodic = bool(result.settings.get("periodic", True))
    timings = {}
    t0 = time.perf_counter()
    x_star = np.asarray(result.sdot, dtype=float) ** 2
    base = _stages(model, path, prepared, [torque, contact], x_star)
    timings["assembly"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    try:
        profile, lam = solve_socp(base, periodic, duals=True)
    except Exception as exc:
        raise SolverError(
            f"sensitivity: the window-free SOCP at the converged step failed ({exc})"
        ) from exc
    timings["socp"] = time.perf_counter() - t1
    x = np.asarray(profile.x, dtype=float)
    T = step_time(base, x)
    v = result.path.step_length / T
    gap = abs(T - result.step_time) / result.step_time
    if gap > 1e-4:
        logger.warning(
            "sensitivity: the window-free tangent problem's optimum differs from the result by "
            "%.2g in step time (the result is not at its fixed point?)",
            gap,
        )
    t2 = time.perf_counter()
    face = _Face(base, profile, lam, periodic)
    timings["face"] = time.perf_counter() - t2
    active = [np.zeros_like(m) for m in lam]  # the multipliers of the active rows only
    for i, j in face.index:
        active[i][j] = lam[i][j]
    lam = active
    factor = v / T  # dv = (v / T) * lambda · (dh - dG y)
    out = {k: {} for k in ("speed", "inc", "dec", "diff", "notes", "side", "phase", "point")}
    out["central"], out["capacity"], out["per"] = {}, {}, {}
    names = base.names
    n_st = len(base.G)
    for name in CAPACITIES:
        note = _note_inactive(name, torque, contact)
        out["capacity"][name] = _capacity(name, torque, contact)
        if note:
            rows = [np.zeros(G.shape[0]) for G in base.G]
        else:
            t3 = time.perf_counter()
            tq, ct, scale = _zeroed(name, torque, contact)
            zero = _stages(model, path, prepared, [tq, ct], x_star)
            timings["assembly"] += time.perf_counter() - t3
            rows = []  # d(h - G y) / d ln k per stage row, at the SOCP's optimum
            for i in range(n_st):
                dG = scale * (base.G[i] - zero.G[i])
                dh = scale * (base.h[i] - zero.h[i])
                rows.append(dh - dG @ np.asarray(profile.y[i], dtype=float))
        contrib = [factor * lam[i] * rows[i] for i in range(n_st)]
        central = float(sum(c.sum() for c in contrib))
        t4 = time.perf_counter()
        coef = np.array(
            [factor * rows[i][j] / (1.0 + np.abs(base.G[i][j]).sum()) for i, j in face.index]
        )
        lo, hi = face.extremes(coef)
        timings["face"] += time.perf_counter() - t4
        inc, dec = lo, hi  # an increase: the smallest value over the face (see the module doc)
        kink = dec - inc > max(KINK_ATOL, KINK_RTOL * max(abs(inc), abs(dec)))
        if kink:
            note = (
                f"not differentiable: +{inc:.4g} m/s for an increase, {dec:.4g} m/s for a "
                "decrease (degenerate or switching active set)"
            )
        out["inc"][name], out["dec"][name] = inc, dec
        out["diff"][name] = not kink
        out["speed"][name] = None if kink else 0.5 * (inc + dec)
        out["notes"][name] = note
        out["central"][name] = central
        side = {"right": 0.0, "left": 0.0}
        phase = dict.fromkeys(_PHASES, 0.0)
        point = np.zeros(n_st + 1)
        for i, c in enumerate(contrib):
            labels = names[base.phase_index[i]]
            m = len(labels)
            phase[base.phases[base.phase_index[i]].name] += float(c.sum())
            for j in np.flatnonzero(c):
                label = labels[j % m] if j < 2 * m else ""
                item = label.split(":")[1] if ":" in label else ""
                side["left" if item.endswith("_l") else "right"] += float(c[j])
                point[i + (1 if m <= j < 2 * m else 0)] += float(c[j])
        point.setflags(write=False)
        out["side"][name] = _frozen_map(side)
        out["phase"][name] = _frozen_map(phase)
        out["point"][name] = point
        cap = out["capacity"][name]
        per_ok = name != "friction" and not kink and cap is not None and cap > 0.0
        out["per"][name] = out["speed"][name] / cap if per_ok else None
    grid_s = np.asarray(result.s, dtype=float)
    peak_s, peak_share = {}, {}
    for name in CAPACITIES:
        point = out["point"][name]
        k = int(np.argmax(np.abs(point)))
        central = out["central"][name]
        if point[k] == 0.0 or central == 0.0:
            peak_s[name], peak_share[name] = None, 0.0
        else:
            peak_s[name], peak_share[name] = float(grid_s[k]), float(point[k] / central)
    touch = np.flatnonzero(result.sdot >= (1.0 - TOUCH_RTOL) * result.sdot_max)
    return Sensitivity(
        speed=_frozen_map(out["speed"]),
        increase=_frozen_map(out["inc"]),
        decrease=_frozen_map(out["dec"]),
        differentiable=_frozen_map(out["diff"]),
        notes=_frozen_map(out["notes"]),
        by_side=_frozen_map(out["side"]),
        by_phase=_frozen_map(out["phase"]),
        by_point=_frozen_map(out["point"]),
        central=_frozen_map(out["central"]),
        capacity=_frozen_map(out["capacity"]),
        per_torque=_frozen_map(out["per"]),
        average_speed=float(result.average_speed),
        step_time=float(result.step_time),
        step_time_gap=float(gap),
        timings=_frozen_map(timings),
        binding_share=_frozen_map(binding_shares(result)),
        peak_s=_frozen_map(peak_s),
        peak_share=_frozen_map(peak_share),
        touch_points=tuple(float(grid_s[i]) for i in touch),
    )


def binding_shares(result) -> dict:
    """Per capacity, the share of the step time during which any of its rows binds [-].

    A stage counts when its start point lists a row of the capacity (:data:`CAPACITY_ROWS`)
    in ``result.active``; each stage weighs its duration.

    Parameters
    ----------
    result : Result

    Returns
    -------
    dict of str to float
    """
    dt = np.diff(np.asarray(result.t, dtype=float))
    total = float(result.t[-1])
    out = {}
    for name, (prefix, suffix) in CAPACITY_ROWS.items():
        on = np.array(
            [any(k.startswith(prefix) and k.endswith(suffix) for k in a) for a in result.active]
        )
        out[name] = float(np.sum(dt[on[:-1]]) / total)
    return out
