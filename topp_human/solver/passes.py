"""TOPP-RA passes over the stage problems: controllable sets, greedy forward pass, periodic step.

Notation: x_i = ṡ² at grid point i, u_i = the mean s̈ on stage i, x_{i+1} = x_i + 2 Δ_i u_i
(see :mod:`~topp_human.solver.assembly` for the stages' other variables).

* Controllable sets (backward): K_N is given; K_i is the interval of x_i from which some
  admissible u_i reaches K_{i+1}. Two LPs per stage (min and max of x).
* Greedy forward pass: from x_0, at each stage the largest admissible u_i that stays in K_{i+1}.
  With K computed for a terminal set, this is the time-optimal profile for that boundary
  condition (Pham & Pham 2018, TOPP-RA).
* Periodic step (Eq. 33, ṡ(0) = ṡ(1)): see :func:`periodic_profile`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ..constraints.window import WINDOW_CAP
from ..errors import InfeasibleError, SolverError
from .backends import LPSolver, LPStatus, available_backends
from .projection import POLY_TOL, free_mask, stage_polygons

logger = logging.getLogger(__name__)

__all__ = [
    "LPBackend",
    "Profile",
    "continuous_accelerations",
    "controllable_sets",
    "forward_pass",
    "periodic_profile",
    "relaxed_rhs",
    "stage_mvc",
    "stage_rows_to",
    "u_range",
]

#: Feasibility tolerance of the stage rows, relative to the row's scale (rows are in N or N·m).
ROW_TOL = 1e-9

#: Relative inconsistency of a forward step's u bounds accepted as rounding (see LP2D_TOL).
FORWARD_TOL = 1e-7

#: Upper bound of x = ṡ² used where no bound exists [1/s²]; ṡ = 100 /s is a step of 10 ms
#: (the speed windows' stand-in for an infinite end, the same cap).
X_CAP = WINDOW_CAP

#: A full forward pass completes its polygon steps' stage solutions all at once after the
#: pass (:func:`_walk`, :func:`_polygon_ys`); False: each as it is taken, as before
#: 2026-12-25 (the same numbers, bit for bit: ``tests/test_batch_completion.py``; for
#: ``benchmarks/batch_completion.py``).
BATCH_COMPLETION = True


class LPBackend:
    """The passes' stage LP solver: the optimal y of ``minimise c·y subject to G y <= h``.

    A thin layer over :class:`~topp_human.solver.backends.LPSolver` (the box, the back ends
    and the HiGHS confirmation of "not found" are there) that gives the passes what they use:
    y, or None for an infeasible stage.

    Parameters
    ----------
    name : str, default "auto"
        ``"auto"``: two-variable LPs (the forward steps of single support, in (u, d) at a
        fixed x) by the exact solver, larger ones (the backward pass, and double support with
        its free contact-force components) by DAQP in its own layout (``"daqp_direct"``), or
        scipy's HiGHS when DAQP is missing. Any other name of
        :func:`~topp_human.solver.backends.available_backends` (``"clarabel"``,
        ``"daqp"``, ``"highs"``, ``"osqp"``, ``"scipy"``, ...) is used for every LP.

    Raises
    ------
    SolverError
        For ``"exact"`` (the step's LPs have more than two variables) or a name that is not
        available (the message lists the valid ones and the pip command).
    """

    def __init__(self, name: str = "auto"):
        if name == "exact":
            raise SolverError(
                "solver = 'exact' is the two-variable stage solver, which 'auto' already uses "
                "wherever a stage LP has two variables; the step's stage LPs have three or more "
                "(s̈, ṡ², the s̈ half-difference and contact-force components), so pick 'auto' or "
                "an LP back end: "
                + ", ".join(repr(n) for n in available_backends() if n != "exact")
                + "."
            )
        self.name = name
        self._solver = LPSolver(name)

    def solve(self, c, G, h):
        """The optimal y, shape (n,) (read-only), or None when the LP is infeasible.

        Parameters
        ----------
        c : ndarray, shape (n,)
            Objective to minimise.
        G : ndarray, shape (m, n)
            Rows on the stage's stacked vector y.
        h : ndarray, shape (m,)
            Right-hand sides.

        Raises
        ------
        SolverError
            When neither the back end nor the HiGHS confirmation gives a verdict.
        """
        if (
            type(G) is np.ndarray
            and G.dtype == np.float64
            and G.flags.writeable
            and type(c) is np.ndarray
            and c.dtype == np.float64
            and type(h) is np.ndarray
            and h.dtype == np.float64
            and G.ndim == 2
            and c.shape == (G.shape[1],)
            and h.shape == (G.shape[0],)
        ):
            return self._solver.solve_point(c, G, h)
        res = self._solver.solve(c, G, h)
        if res.status is LPStatus.OPTIMAL:
            return res.y
        if res.status is LPStatus.INFEASIBLE:
            return None
        raise SolverError(f"stage LP: {res.solver} gave no verdict ({res.message})")

    def unconfirmed(self, c, G, h):
        """The back end's own optimum, unchecked (see
        :meth:`~topp_human.solver.backends.LPSolver.unconfirmed`): y, shape (n,), or None."""
        return self._solver.unconfirmed(c, G, h)


def _solve_stage_lp(backend, c, G, h):
    """``backend.solve(c, G, h)`` for the passes' own stage LPs (c, G, h float64 arrays of
    matching shapes, G writable: the kept rows of :func:`_stage_cache`): an
    :class:`LPBackend` goes to its solver's fast path without re-checking the arrays (the
    same call as :meth:`LPBackend.solve` makes for them)."""
    if type(backend) is LPBackend:
        return backend._solver.solve_point(c, G, h)
    return backend.solve(c, G, h)


def relaxed_rhs(h, G):
    """Right-hand sides relaxed by the feasibility tolerance ROW_TOL (absorbs rounding).

    Parameters
    ----------
    h : ndarray, shape (m,)
        Right-hand sides of the rows ``G y <= h``.
    G : ndarray, shape (m, n)
        The rows; row i's tolerance is ROW_TOL (1 + |h_i| + sum_j |G_ij|).

    Returns
    -------
    ndarray, shape (m,)
    """
    return h + ROW_TOL * (1.0 + np.abs(h) + np.abs(G).sum(axis=1))


def stage_rows_to(stages, i, k_next):
    """Stage i's rows plus ``k_next[0] <= x + 2 Δ u <= k_next[1]``, relaxed by ROW_TOL.

    Returns
    -------
    G : ndarray, shape (m + 2, n)
    h : ndarray, shape (m + 2,)
    """
    cache = _stage_cache(stages, i)
    return cache.G_to.copy(), _rhs_to(cache, k_next)


def _band_rows(delta, k_next):
    """The next-state rows ``k_next[0] <= x + 2 Δ u <= k_next[1]`` on (u, x), relaxed by
    ROW_TOL: rows shape (2, 2), right-hand sides shape (2,)."""
    band = np.array([[2.0 * delta, 1.0], [-2.0 * delta, -1.0]])
    return band, relaxed_rhs(np.array([k_next[1], -k_next[0]]), band)


@dataclass(frozen=True)
class _StageRows:
    """What the passes reuse of one stage across their LPs (the same arrays, same values, as
    building them on every call: :func:`stage_rows_to`, :func:`_forward_step`).

    Attributes
    ----------
    h : ndarray, shape (m,)
        The stage's right-hand sides relaxed by ROW_TOL.
    G_to : ndarray, shape (m + 2, n)
        The stage's rows and the two next-state rows (not to be modified: the LPs of the
        passes read it in place).
    band_sum : float
        ``sum_j |band_ij|`` of a next-state row, ``2 Δ + 1`` (their ROW_TOL scale).
    G_fixed_x : ndarray, shape (m + 2, n - 1)
        ``G_to`` without its x column: the rows of a forward step, on ``[u, z..., d]``.
    x_col : ndarray, shape (m + 2,)
        ``G_to``'s x column.
    """

    h: np.ndarray
    G_to: np.ndarray
    band_sum: float
    G_fixed_x: np.ndarray
    x_col: np.ndarray


def _stage_cache(stages, i) -> _StageRows:
    """Stage i's :class:`_StageRows`, built on first use and kept on ``stages``; built for
    every stage of i's shape at once (the same numbers as stage by stage: the band rows
    ``[2Δ, 1]``, ``[-2Δ, -1]`` appended, the x column taken out)."""
    cache = stages.__dict__.setdefault("_stage_rows_cache", {})
    rows = cache.get(i)
    if rows is None:
        shape = stages.G[i].shape
        idx = [j for j in range(len(stages.G)) if stages.G[j].shape == shape and j not in cache]
        two_d = [2.0 * float(stages.delta[j]) for j in idx]
        m, n = shape
        G_to = np.zeros((len(idx), m + 2, n))
        G_to[:, :m] = np.stack([stages.G[j] for j in idx])
        G_to[:, m, 0] = two_d
        G_to[:, m, 1] = 1.0
        G_to[:, m + 1, 0] = [-t for t in two_d]
        G_to[:, m + 1, 1] = -1.0
        G_fixed_x = np.delete(G_to, 1, axis=2)
        x_col = G_to[:, :, 1].copy()
        for k, j in enumerate(idx):
            cache[j] = _StageRows(
                h=relaxed_h(stages, j),
                G_to=G_to[k],
                band_sum=abs(two_d[k]) + 1.0,
                G_fixed_x=G_fixed_x[k],
                x_col=x_col[k],
            )
        rows = cache[i]
    return rows


def _rhs_to(cache: _StageRows, k_next) -> np.ndarray:
    """The right-hand sides of :func:`stage_rows_to` (the band's relaxed as relaxed_rhs does)."""
    hi, lo = float(k_next[1]), -float(k_next[0])
    s = cache.band_sum
    out = np.empty(cache.h.size + 2)
    out[:-2] = cache.h
    out[-2] = hi + ROW_TOL * (1.0 + abs(hi) + s)
    out[-1] = lo + ROW_TOL * (1.0 + abs(lo) + s)
    return out


def relaxed_h(stages, i):
    """Stage i's right-hand sides relaxed by ROW_TOL (as in :func:`stage_rows_to`), cached;
    on first use computed for every stage of i's shape at once (the same numbers as
    :func:`relaxed_rhs` stage by stage: each row's sum over its own entries)."""
    cache = stages.__dict__.setdefault("_relaxed_h_cache", {})
    if i not in cache:
        shape = stages.G[i].shape
        idx = [j for j in range(len(stages.G)) if stages.G[j].shape == shape and j not in cache]
        G = np.stack([stages.G[j] for j in idx])
        h = np.stack([stages.h[j] for j in idx])
        out = h + ROW_TOL * (1.0 + np.abs(h) + np.abs(G).sum(axis=2))
        cache.update(zip(idx, out, strict=True))
    return cache[i]


def _polygons(stages, backend):
    """The stages' exact (s̈, ṡ²) polygons (:mod:`~topp_human.solver.projection`), computed on
    first use and kept on ``stages``; None entries (and every entry for a back end chosen by
    name, whose LPs the user asked for) keep their LPs."""
    if getattr(backend, "name", None) != "auto":
        return None
    polys = stages.__dict__.get("_stage_polygons")
    if polys is None:
        n = len(stages.G)
        padded = {}
        h = [relaxed_h(stages, i) for i in range(n)]
        polys = stage_polygons(stages.G, h, stages.delta, padded=padded)
        stages.__dict__["_stage_polygons"] = polys
        stages.__dict__["_padded_polygons"] = padded
    return polys


def _half_difference(stages, i, u, x) -> float:
    """The d of a projected stage's solution at (u, x): the admitted value closest to 0 (what
    the stage LP's DAQP returns, to rounding: its proximal iterations start at y = 0), or the
    middle of an interval empty by rounding (a vertex of the stage's polygon)."""
    G, h = stages.G[i], relaxed_h(stages, i)
    a = G[:, 2]
    r = h - G[:, 0] * u - G[:, 1] * x
    up, dn = a > 0.0, a < 0.0
    hi = float(np.min(r[up] / a[up])) if up.any() else math.inf
    lo = float(np.max(r[dn] / a[dn])) if dn.any() else -math.inf
    if lo <= hi:
        return min(max(0.0, lo), hi)
    return 0.5 * (lo + hi)


def _with_free(stages, i, u, x, d):
    """``[u, x, z_start, z_end, d]`` of a projected stage with one free component per end:
    each z the admitted value closest to 0 at the stage's (u, x, d), or the middle of an
    interval empty by rounding (an end at a vertex of its polygon); None when a z is not
    settled (a side without a row, or an interval empty by more than rounding: the caller's
    LP decides)."""
    rows = _free_rows(stages, i)
    if rows is None:
        return None
    zs = []
    for up, dn in rows:  # (g, h, a_u, a_x, a_d) of the rows bounding z above, below
        hi = min((h - au * u - ax * x - ad * d) / g for g, h, au, ax, ad in up)
        lo = max((h - au * u - ax * x - ad * d) / g for g, h, au, ax, ad in dn)
        if lo <= hi:
            zs.append(min(max(0.0, lo), hi))
        elif lo - hi <= POLY_TOL * (1.0 + abs(lo) + abs(hi)):
            zs.append(0.5 * (lo + hi))
        else:
            return None
    return np.array([u, x, zs[0], zs[1], d])


def _free_rows(stages, i):
    """The rows of stage i that carry its free components (one per end), per end the rows
    with g > 0 and those with g < 0 as tuples ``(g, h, G_u, G_x, G_d)`` (h relaxed); None
    when an end's component is not bounded on both sides by its rows. Computed for every
    stage of i's shape at once on first use, kept on ``stages``."""
    cache = stages.__dict__.setdefault("_free_rows_cache", {})
    if i in cache:
        return cache[i]
    shape = stages.G[i].shape
    idx = [j for j in range(len(stages.G)) if stages.G[j].shape == shape]
    ends = []
    for sel, up, dn in _free_arrays(stages, idx)[1]:
        some = np.flatnonzero((up | dn).any(axis=0))  # the rows that carry z at some stage
        ends.append((sel[:, some].tolist(), up[:, some].tolist(), dn[:, some].tolist()))
    for n, j in enumerate(idx):
        out = []
        for sel, up, dn in ends:
            rows_up = [r for r, keep in zip(sel[n], up[n], strict=True) if keep]
            rows_dn = [r for r, keep in zip(sel[n], dn[n], strict=True) if keep]
            if not (rows_up and rows_dn):
                out = None
                break
            out.append((rows_up, rows_dn))
        cache[j] = out
    return cache[i]


def _band(delta, k_next):
    """The relaxed band ``w_lo <= x + 2Δu <= w_hi`` of :func:`_rhs_to` (the same numbers)."""
    hi, lo = float(k_next[1]), -float(k_next[0])
    s = 2.0 * float(delta) + 1.0
    return -(lo + ROW_TOL * (1.0 + abs(lo) + s)), hi + ROW_TOL * (1.0 + abs(hi) + s)


def controllable_sets(stages, terminal, backend):
    """Backward pass: K_i for i = N..0, shape (N + 1, 2) [1/s²]; NaN rows where empty.

    Parameters
    ----------
    stages : Stages
    terminal : (float, float)
        K_N (x bounds at s = 1).
    backend : LPBackend
    """
    n = len(stages.G)
    K = np.full((n + 1, 2), np.nan)
    K[n] = terminal
    polys = _polygons(stages, backend)
    deltas = _deltas(stages)
    # the sets as Python floats (the same numbers as K's rows: float64 either way), written to
    # K at the end or where the pass stops
    rows = [None] * (n + 1)
    rows[n] = k_next = (float(K[n, 0]), float(K[n, 1]))
    for i in range(n - 1, -1, -1):
        poly = None if polys is None else polys[i]
        if poly is not None:
            span = poly.x_range(*_band(deltas[i], k_next))
            if span is not None:
                lo, hi = max(span[0], 0.0), min(span[1], X_CAP)
                rows[i] = k_next = (hi if lo > hi else lo, hi)
                continue
        cache = _stage_cache(stages, i)
        GG, hh = cache.G_to, _rhs_to(cache, k_next)
        band = (-float(hh[-1]), float(hh[-2]))  # w_lo <= x + 2Δu <= w_hi, relaxed
        y_hi = _band_optimum(stages, i, backend, GG, hh, band, -1.0)
        if y_hi is None:
            K[i + 1 :] = rows[i + 1 :]
            return K, i
        y_lo = _band_optimum(stages, i, backend, GG, hh, band, 1.0)
        if y_lo is None:  # the back end's tolerance, near a degenerate (point-like) set
            y_lo = y_hi  # conservative: K_i shrinks to the point found, never grows
        lo, hi = float(max(y_lo[1], 0.0)), float(min(y_hi[1], X_CAP))
        rows[i] = k_next = (hi if lo > hi else lo, hi)
    K[:] = rows
    return K, None


#: A band row counts as inactive at a kept optimum (:func:`_band_optimum`) when the optimum's
#: next state ``x + 2Δu`` is farther than this from it, relative to ``1 + |x + 2Δu|`` [-]
#: (far beyond the LP's accuracy, 1e-9).
BAND_MARGIN = 1e-7


def _band_optimum(stages, i, backend, G, h, band, sign):
    """The optimum of ``minimise sign·x`` over stage i's rows G y <= h (its next-state band
    ``band = (w_lo, w_hi)`` the last two rows): the backward pass's LP, or the optimum kept
    from an earlier pass over the same stage where it is still optimal.

    The passes over one stage problem (the periodic search's free terminal set, then {v})
    differ in the band only. A kept optimum y of the band (a, b) is the optimum of the new
    band (a', b') when it lies in the new band and each side that changed (a' != a, b' != b)
    was inactive at y (farther than :data:`BAND_MARGIN`): an LP's optimum does not depend on
    its inactive rows, so y is also optimal without those sides, hence over every smaller set
    that holds y, the new band's among them. (Where the band is the same, the LP is the
    same.) Otherwise the LP is solved, and its optimum kept. None when the LP is infeasible.

    Parameters
    ----------
    stages : Stages
    i : int
        The stage.
    backend : LPBackend
    G : ndarray, shape (m + 2, n)
        The stage's rows and its two band rows (:func:`_stage_cache`'s ``G_to``).
    h : ndarray, shape (m + 2,)
        Their right-hand sides (:func:`_rhs_to`).
    band : (float, float)
        The relaxed band ``(w_lo, w_hi)`` on ``x + 2Δu`` [1/s²], the same numbers as h's last
        two entries (``-h[-1]``, ``h[-2]``).
    sign : float
        -1.0 for the largest x, 1.0 for the smallest.

    Returns
    -------
    ndarray, shape (n,), or None
    """
    name = getattr(backend, "name", None)
    kept = stages.__dict__.setdefault("_band_optima", {})
    key = (i, sign, name)
    entry = kept.get(key) if name is not None else None
    w_lo, w_hi = band
    if entry is not None:
        y, a, b, w = entry
        margin = BAND_MARGIN * (1.0 + abs(w))
        if w_lo <= w <= w_hi and (b == w_hi or w < b - margin) and (a == w_lo or w > a + margin):
            return y
    c = np.zeros(G.shape[1])
    c[1] = sign
    y = _solve_stage_lp(backend, c, G, h)
    if y is not None and name is not None:
        kept[key] = (y, w_lo, w_hi, float(y[1] + 2.0 * float(stages.delta[i]) * y[0]))
    return y


def _deltas(stages) -> list:
    """The stages' widths Δ as Python floats (``stages.delta``'s values), kept on ``stages``."""
    out = stages.__dict__.get("_delta_list")
    if out is None:
        out = stages.__dict__["_delta_list"] = [float(d) for d in stages.delta]
    return out


def _forward_step(stages, i, x, k_next, backend, smallest=False, full=True):
    """Largest (or smallest) u at stage i from x, staying in k_next; returns (u, y) or None.

    With ``full=False`` (the periodic search's passes, which read only the states) a stage's
    polygon gives u alone, ``(u, None)``: its half-difference and free components (and the
    LP the full step falls back to where they cannot be recovered from the polygon) are left
    out; :func:`_complete_step` adds them, as the full step takes them.
    """
    polys = _polygons(stages, backend) if stages.G[i].shape[1] != 2 else None
    return _step_at(stages, polys, i, x, k_next, backend, smallest, full)


def _step_at(stages, polys, i, x, k_next, backend, smallest, full):
    """:func:`_forward_step` with the stages' polygons (:func:`_polygons`) given."""
    # the same relaxed rows as the backward pass, so that every x it declared controllable
    # passes here too
    if stages.G[i].shape[1] == 2:
        G = stages.G[i]
        band, hb = _band_rows(stages.delta[i], k_next)
        a = np.concatenate([G[:, 0], band[:, 0]])
        hh = np.concatenate([relaxed_h(stages, i) - G[:, 1] * x, hb - band[:, 1] * x])
        up = a > 0
        dn = a < 0
        if np.any(hh[~(up | dn)] < 0):
            return None
        u_hi = np.min(hh[up] / a[up]) if np.any(up) else math.inf
        u_lo = np.max(hh[dn] / a[dn]) if np.any(dn) else -math.inf
        if u_lo > u_hi:
            # the exact 2-D solver of the backward pass accepts rows to its own relative
            # tolerance (LP2D_TOL); accept the same tiny inconsistency here
            if u_lo - u_hi > FORWARD_TOL * (1.0 + abs(u_lo) + abs(u_hi)):
                return None
            u_hi = u_lo = 0.5 * (u_lo + u_hi)
        u = u_lo if smallest else u_hi
        return u, np.array([u, x])
    poly = None if polys is None else polys[i]
    if poly is not None:
        u = _polygon_u(stages, i, poly, x, k_next, smallest)
        if u is not None:
            if not full:
                return u, None
            y = _polygon_y(stages, i, poly, u, x)
            if y is not None:
                return u, y
    return _lp_step(stages, i, x, k_next, backend, smallest)


def _complete_step(stages, i, x, k_next, backend, smallest, u):
    """The full :func:`_forward_step` of a step whose polygon gave ``u`` (``(u, None)``)."""
    y = _polygon_y(stages, i, _polygons(stages, backend)[i], u, x)
    if y is not None:
        return u, y
    return _lp_step(stages, i, x, k_next, backend, smallest)


def _polygon_u(stages, i, poly, x, k_next, smallest):
    """The forward step's u from stage i's polygon, or None where the polygon does not
    settle it (the caller's LP decides)."""
    span = poly.u_range(x)
    if span is None:
        return None
    delta = _deltas(stages)[i]
    w_lo, w_hi = _band(delta, k_next)
    two_d = 2.0 * delta
    lo, hi = max(span[0], (w_lo - x) / two_d), min(span[1], (w_hi - x) / two_d)
    if hi < lo <= hi + POLY_TOL * (1.0 + abs(lo) + abs(hi)):
        lo = hi = 0.5 * (lo + hi)  # the band touches S at a vertex (rounding)
    if lo > hi:
        return None
    return lo if smallest else hi


def _polygon_y(stages, i, poly, u, x):
    """The forward step's y at the polygon's (u, x): d the admitted value closest to 0 (from
    the end polygons, or the rows), and the free components (:func:`_with_free`); None where
    they are not settled (the caller's LP decides)."""
    span = poly.d_range(u, x)
    if span is None and not poly.k:
        d = _half_difference(stages, i, u, x)
    elif span is not None:
        d = min(max(0.0, span[0]), span[1]) if span[0] <= span[1] else 0.5 * sum(span)
    if not poly.k:
        return np.array([u, x, d])
    return None if span is None else _with_free(stages, i, u, x, d)


def _polygon_ys(stages, polys, idx, us, xs):
    """:func:`_polygon_y` of the stages ``idx`` at their ``(us, xs)``, all at once: the same
    arrays (the same floating-point operations, element by element), read-only; where the
    polygons and the free rows do not settle a stage with the common case (an end's level
    that misses its polygon, a z interval empty by more than rounding) :func:`_polygon_y`
    decides it alone (its y, or None: the caller's LP).

    Parameters
    ----------
    stages : Stages
    polys : list of StagePolygon or None
        The stages' polygons (:func:`_polygons`, which keeps their arrays on ``stages``);
        ``polys[i]`` is not None for i in idx.
    idx : list of int
        The stages.
    us, xs : list of float
        Each stage's u and x [1/s²].

    Returns
    -------
    list of ndarray or None
        Per stage ``[u, x, d]`` (no free component) or ``[u, x, z_start, z_end, d]``.
    """
    out = [None] * len(idx)
    settled = set()
    for group in _polygon_groups(stages):
        sel = [j for j, i in enumerate(idx) if i in group["row"]]
        if not sel:
            continue
        rows = np.array([group["row"][idx[j]] for j in sel])
        u = np.array([us[j] for j in sel])
        x = np.array([xs[j] for j in sel])
        d, ok = _d_batch(group, rows, u, x)
        if group["k"] == 0:
            Y = np.stack([u, x, d], axis=1)
        else:
            zs, ok_z = zip(*(_z_batch(end, rows, u, x, d) for end in group["free"]), strict=True)
            ok = ok & group["has_free"][rows] & ok_z[0] & ok_z[1]
            Y = np.stack([u, x, zs[0], zs[1], d], axis=1)
        Y.setflags(write=False)
        for r, j in enumerate(sel):
            if ok[r]:
                out[j] = Y[r]
                settled.add(j)
    for j, i in enumerate(idx):  # the others (a level that misses, no polygon arrays): alone
        if j not in settled:
            out[j] = _read_only(_polygon_y(stages, i, polys[i], us[j], xs[j]))
    return out


def _read_only(y):
    """``y`` made read-only (None stays None)."""
    if y is not None:
        y.setflags(write=False)
    return y


def _polygon_groups(stages):
    """The groups of :func:`_polygon_ys`, kept on ``stages``: per group of stages of one
    shape that have polygons (``stage_polygons``' ``padded``), the stages, the row of each,
    its Δ and its end polygons as arrays, and with one free component per end
    (``k = 1``) the free rows (:func:`_free_arrays`)."""
    groups = stages.__dict__.get("_polygon_groups")
    if groups is None:
        groups = []
        for k, parts in stages.__dict__.get("_padded_polygons", {}).items():
            for idx, delta, start, end in parts:
                group = {"k": k, "row": {i: r for r, i in enumerate(idx)}, "delta": delta,
                         "start": start, "end": end}  # fmt: skip
                if k == 1:
                    group["has_free"], group["free"] = _free_arrays(stages, idx)
                groups.append(group)
        stages.__dict__["_polygon_groups"] = groups
    return groups


def _free_arrays(stages, idx):
    """The rows of the stages ``idx`` (one shape, one free component per end) that carry the
    free components: ``(has_free, ends)``, where ``has_free``, shape (S,), is where each
    end's component is bounded on both sides by its rows, and per end ``(rows, up, dn)``: the
    rows ``(g, h, a_u, a_x, a_d)`` of that end's block, shape (S, R, 5) (h relaxed), and the
    masks, shape (S, R), of those that carry it (:func:`free_mask`) with g > 0 (bound it
    above) and g < 0 (below). :func:`_free_rows` is these, stage by stage."""
    G = np.stack([stages.G[i] for i in idx])  # (S, 2m + 1, 5)
    h = np.stack([relaxed_h(stages, i) for i in idx])
    m = (G.shape[1] - 1) // 2
    has_free = np.ones(len(idx), dtype=bool)
    ends = []
    for col, rows in ((2, slice(0, m)), (3, slice(m, 2 * m))):
        g = G[:, rows, col]
        free = free_mask(G[:, rows, 0], G[:, rows, 1], g)
        sel = np.stack([g, h[:, rows], G[:, rows, 0], G[:, rows, 1], G[:, rows, 4]], axis=2)
        up, dn = free & (g > 0.0), free & (g < 0.0)
        has_free &= up.any(axis=1) & dn.any(axis=1)
        ends.append((sel, up, dn))
    return has_free, ends


def _slices(polygon, rows, level, slack):
    """:func:`~topp_human.solver.projection._slice` of the polygons ``rows`` of a padded
    ``polygon`` (:func:`_polygon_groups`) at each row's ``level`` with its ``slack``:
    ``(lo, hi)``, shape (S,) each, and where the line meets the polygon (lo <= hi)."""
    px, py, pxn, pyn = (a[rows] for a in polygon)
    level, slack = level[:, None], slack[:, None]
    on = np.abs(py - level) <= slack
    cross = ((py < level) & (level < pyn)) | ((pyn < level) & (level < py))
    with np.errstate(divide="ignore", invalid="ignore"):
        v = px + (level - py) / (pyn - py) * (pxn - px)
    lo = np.minimum(
        np.where(on, px, math.inf).min(axis=1), np.where(cross, v, math.inf).min(axis=1)
    )
    hi = np.maximum(
        np.where(on, px, -math.inf).max(axis=1), np.where(cross, v, -math.inf).max(axis=1)
    )
    return lo, hi, lo <= hi


def _d_batch(group, rows, u, x):
    """d of :func:`_polygon_y` from the end polygons (:meth:`StagePolygon.d_range`, then the
    admitted value closest to 0, or the middle of an interval empty by rounding), and where
    both ends' levels meet their polygons."""
    w = x + 2.0 * group["delta"][rows] * u
    a_lo, a_hi, ok_a = _slices(group["start"], rows, x, POLY_TOL * (1.0 + np.abs(x)))
    b_lo, b_hi, ok_b = _slices(group["end"], rows, w, POLY_TOL * (1.0 + np.abs(w)))
    with np.errstate(invalid="ignore"):  # (inf - inf where a level misses: not ok)
        p, q = u - a_hi, b_lo - u
        s0 = np.where(q > p, q, p)  # max(p, q)
        p, q = u - a_lo, b_hi - u
        s1 = np.where(q < p, q, p)  # min(p, q)
        m = np.where(s0 > 0.0, s0, 0.0)  # max(0.0, s0)
        d = np.where(s0 <= s1, np.where(s1 < m, s1, m), 0.5 * ((0.0 + s0) + s1))
    return d, ok_a & ok_b


def _z_batch(end, rows, u, x, d):
    """One end's free component of :func:`_with_free` at each stage's (u, x, d), and where it
    is settled (its interval not empty by more than rounding)."""
    sel, up, dn = (a[rows] for a in end)
    g, h, au, ax, ad = (sel[:, :, c] for c in range(5))
    u, x, d = u[:, None], x[:, None], d[:, None]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # (not ok there)
        bound = (h - au * u - ax * x - ad * d) / g
        hi = np.where(up, bound, math.inf).min(axis=1)
        lo = np.where(dn, bound, -math.inf).max(axis=1)
        m = np.where(lo > 0.0, lo, 0.0)  # max(0.0, lo)
        near = lo - hi <= POLY_TOL * (1.0 + np.abs(lo) + np.abs(hi))
        z = np.where(lo <= hi, np.where(hi < m, hi, m), 0.5 * (lo + hi))
    return z, (lo <= hi) | near


def _lp_step(stages, i, x, k_next, backend, smallest):
    """The forward step by the stage LP at fixed x: (u, y) or None."""
    cache = _stage_cache(stages, i)
    hh = _rhs_to(cache, k_next) - cache.x_col * x
    GG = cache.G_fixed_x  # variables [u, z..., d]
    c = np.zeros(GG.shape[1])
    c[0] = 1.0 if smallest else -1.0
    y = _solve_stage_lp(backend, c, GG, hh)
    if y is None:
        return None
    out = np.empty(y.size + 1)
    out[0] = y[0]
    out[1] = x
    out[2:] = y[1:]
    return y[0], out


@dataclass(frozen=True)
class Profile:
    """A velocity profile on the grid.

    Attributes
    ----------
    x : ndarray, shape (N + 1,)
        ṡ² at the grid points [1/s²].
    u : ndarray, shape (N,)
        s̈ on the stages [1/s²].
    y : list of ndarray
        The stage LP solution of each stage (u, x, z_start, z_end, d).
    """

    x: np.ndarray
    u: np.ndarray
    y: list


def forward_pass(stages, x0, K, backend, smallest=False):
    """Greedy forward pass from x0 inside the controllable sets K.

    With ``smallest=True`` each stage takes its smallest admissible u instead, which gives the
    lowest reachable terminal value. Returns the Profile, or raises InfeasibleError at the first
    stage where it gets stuck.
    """
    x, u, ys = _walk(stages, x0, K, backend, smallest, True)
    return Profile(x, u, ys)


def _walk(stages, x0, K, backend, smallest, full):
    """:func:`forward_pass`'s states, means and stage solutions ``(x, u, ys)``; with
    ``full=False`` the stage solutions are not all computed (the entries are None where a
    polygon gave u alone: :func:`_forward_step`), for the periodic search, which reads the
    states only.

    A full pass takes its steps as the search does (u alone where a polygon gives it), then
    the missing stage solutions of all those steps at once (:func:`_polygon_ys`, the numbers
    :func:`_polygon_y` gives stage by stage). Where they cannot be recovered from a polygon,
    the full step there takes the stage LP, whose u may differ: the pass is then run on from
    that stage with each step completed as it is taken (the states before it are the same
    either way), so the pass is the one that completes every step as it goes."""
    n = len(stages.G)
    # states, means and sets as Python floats (the same float64 numbers as arrays would hold,
    # with the same operations), the arrays built at the end
    x = [0.0] * (n + 1)
    u = [0.0] * n
    ys = [None] * n
    x[0] = float(x0)
    Kl = np.asarray(K, dtype=float).tolist()
    deltas = _deltas(stages)
    memo = stages.__dict__.setdefault("_forward_steps", {})
    name = getattr(backend, "name", None)  # (a back end without a name: no memo)
    polys = _polygons(stages, backend) if any(G.shape[1] != 2 for G in stages.G) else None

    def _step(i, xi, deferred):
        # a forward step depends on (stage, x, K_{i+1}, direction, back end) alone, and the
        # periodic search's passes from nearby starts meet on the same clamped states after a
        # few stages: each distinct step is solved once per stages (the same answer); a step
        # kept without its y (a search's) gets it on its first full use (deferred: after the
        # pass, with the others)
        k_next = Kl[i + 1]
        if name is None:
            return _step_at(stages, polys, i, xi, k_next, backend, smallest, full)
        key = (i, xi, k_next[0], k_next[1], smallest, name)
        res = memo.get(key, False)
        if res is False:
            res = _step_at(stages, polys, i, xi, k_next, backend, smallest, full and not deferred)
        elif full and not deferred and res is not None and res[1] is None:
            res = _complete_step(stages, i, xi, k_next, backend, smallest, res[0])
        else:
            return res
        if res is not None and res[1] is not None:
            res[1].setflags(write=False)
        memo[key] = res
        return res

    def _run(start, deferred):
        # the pass from stage ``start`` on; returns the (stage, state before any retry) of
        # the steps whose y is left to complete (deferred only)
        pending = []
        for i in range(start, n):
            xi = x0i = x[i]
            res = _step(i, xi, deferred)
            if res is None:
                # rounding at a tight controllable bound: retry from marginally lower states
                # (at the upper bound of K_i) or higher ones (at its lower bound, where the
                # smallest-s̈ pass runs), staying inside K_i
                lo, hi = Kl[i]
                sign = 1.0 if xi - lo < hi - xi else -1.0
                for shrink in (1e-9, 1e-7, 1e-5):
                    xs = min(max(xi * (1.0 + sign * shrink), lo), hi)
                    res = _step(i, xs, deferred)
                    if res is not None:
                        x[i] = xi = xs
                        break
                if res is None:
                    raise InfeasibleError(
                        f"forward pass stuck at stage {i} (s = {stages.s[i]:.4f}, x = {xi:.6g})"
                    )
            ui, y = res
            ui = u[i] = float(ui)
            ys[i] = y
            if deferred and y is None:
                pending.append((i, x0i))
            k_next = Kl[i + 1]
            x[i + 1] = min(max(xi + 2.0 * deltas[i] * ui, k_next[0]), k_next[1])
        return pending

    pending = _run(0, full and name is not None and BATCH_COMPLETION)
    if pending:
        idx = [i for i, _ in pending]
        done = _polygon_ys(stages, polys, idx, [u[i] for i in idx], [x[i] for i in idx])
        for (i, x_before), y in zip(pending, done, strict=True):
            if y is None:  # the LP's step here: on from this stage as the full pass goes
                x[i] = x_before
                _run(i, False)
                break
            k_next = Kl[i + 1]
            memo[(i, x[i], k_next[0], k_next[1], smallest, name)] = (u[i], y)
            ys[i] = y
    return np.array(x), np.array(u), ys


def periodic_profile(
    stages, backend, rtol: float = 1e-10, max_iter: int = 100, v_guess=None, free=None
):
    """The time-optimal periodic profile: the largest v with x_0 = x_N = v feasible.

    Why it is optimal: for a fixed boundary value v, the greedy profile inside the controllable
    sets of the terminal set {v} is pointwise the highest admissible profile, so the step time
    decreases with v, and the optimum is the largest feasible v.

    How v is found: with the controllable sets K of the free terminal set, the states reachable
    at s = 1 from x_0 = v form an interval [l(v), e(v)]: e(v) from the greedy (largest s̈)
    forward pass, l(v) from the smallest-s̈ pass. v is periodic-feasible if and only if
    l(v) <= v <= e(v). Both ends grow with v, so the largest v with e(v) >= v is found by
    false position on K_0 = [K_0 min, K_0 max] (no other start reaches the end of the step),
    after two passes: from K_0 max (if e(K_0 max) >= K_0 max, v = K_0 max), then from
    w = e(K_0 max). As e grows, e(w) <= w: where the passes from w up meet on a bottleneck
    (the upper bound of a controllable set) before the end, e is constant there, e(w) = w and
    w is the largest root (one more pass just above it closes the bracket: three passes in
    all); else w bounds the root from above. If e(v) < v already at K_0 min, a few starts
    across K_0 are tried for one with e(v) >= v, and without one no periodic step exists (the
    step ends slower than it starts). If l(v) > v at the v found (the step cannot end as
    slowly as it started, as when the body falls forward over the toe in SSP_FR), the largest
    v with l(v) <= v <= e(v) is searched below it, and if there is none no periodic step
    exists. The final profile is the greedy pass inside the controllable sets of the terminal
    set {v} (:func:`_periodic_pass`: the search's own pass from v where that one ends at v).

    ``v_guess`` (for example the previous fixed-point iterate's v) narrows the bracket to
    v_guess (1 +- 1e-3) when that brackets the root and the pass from w did not settle it.
    ``free``: ``(K, fail)`` of :func:`controllable_sets` with the free terminal set
    ``(0, X_CAP)`` on these stages, when the caller has them.

    Returns
    -------
    Profile, K (controllable sets of the final terminal set), v
    """
    K, fail = free if free is not None else controllable_sets(stages, (0.0, X_CAP), backend)
    if fail is not None:
        raise InfeasibleError(
            f"no admissible motion through the step: from s = {stages.s[fail]:.4f} on, no state "
            "can reach the end of the step (empty controllable set)",
        )
    v_min, vmax = K[0]

    ends = {}  # e(v) of the greedy passes so far, by v

    def end(v, smallest=False):
        # outside K_0 no motion reaches the end of the step: no end state (the searches below
        # read -inf / +inf as "not periodic-feasible")
        if not v_min * (1 - 1e-9) - 1e-12 <= v <= vmax * (1 + 1e-9):
            return math.inf if smallest else -math.inf
        e = _walk(stages, v, K, backend, smallest, False)[0][-1]
        if not smallest:
            ends[v] = e
        return e

    def feasible(v):
        return end(v, smallest=True) <= v * (1 + 1e-9) + 1e-12 and end(v) >= v * (1 - 1e-9)

    lo, hi = v_min, vmax
    f_hi = end(hi) - hi
    if f_hi >= -rtol * hi:
        v = hi
    else:
        # largest root of f(v) = e(v) - v: Illinois (regula falsi) on the bracket [lo, hi]
        # with f(lo) >= 0 > f(hi), keeping the feasible side lo; bisection if it stalls
        f_lo = None
        top_end = hi + f_hi  # e(K_0 max)
        if v_min < top_end < hi:
            # e grows with v, so e(w) <= e(K_0 max) = w at w = e(K_0 max): w is the root
            # when e is constant on [w, K_0 max] (the passes from there meet on a bottleneck,
            # the upper bound of a controllable set, and end alike), else above it
            f_w = end(top_end) - top_end
            if f_w >= 0.0:
                lo, f_lo = top_end, f_w
            else:
                hi, f_hi = top_end, f_w
        if f_lo is None and v_guess is not None and lo < v_guess < hi:
            bracket = _bracket_near(lambda w: end(w) - w, v_guess, hi, f_hi)
            if bracket is not None:
                lo, f_lo, hi, f_hi = bracket
        if f_lo is None:
            f_lo = end(lo) - lo
        if f_lo < 0.0:
            # even the lowest controllable start ends slower than it starts: look for any
            # start in K_0 with e(v) >= v before giving up
            for w in np.geomspace(max(lo, 1e-9), hi, 10)[1:-1]:
                f_w = end(w) - w
                if f_w >= 0.0:
                    lo, f_lo = w, f_w
                    break
            else:
                raise InfeasibleError(
                    "no periodic step: from every admissible start tried, ṡ(0) = "
                    f"{math.sqrt(v_min):.4f} to {math.sqrt(vmax):.4f} /s, the step ends slower "
                    f"than it starts (from the lowest, ṡ(1) <= {math.sqrt(max(f_lo + lo, 0.0)):.4f}"
                    " /s), so ṡ(0) = ṡ(1) cannot hold"
                )
        v = _illinois(lambda w: end(w) - w, lo, f_lo, hi, f_hi, rtol, max_iter)
    terminal = (v * (1 - 1e-9), v * (1 + 1e-9))
    Kv, fail = controllable_sets(stages, terminal, backend)
    if fail is not None or not (Kv[0, 0] - 1e-8 * v <= v <= Kv[0, 1] + 1e-8 * v):
        # v is not controllable from itself: the lowest reachable end exceeds v; look below
        # for l(v) <= v <= e(v)
        v = _largest_periodic_below(v, v_guess, end, feasible, rtol, max_iter, v_min)
        terminal = (v * (1 - 1e-9), v * (1 + 1e-9))
        Kv, fail = controllable_sets(stages, terminal, backend)
        if fail is not None or not (Kv[0, 0] - 1e-8 * v <= v <= Kv[0, 1] + 1e-8 * v):
            raise InfeasibleError(f"periodic boundary ṡ² = {v:.6g} is not controllable")
    x0 = min(max(v, Kv[0, 0]), Kv[0, 1])
    prof = _periodic_pass(stages, x0, K, Kv, terminal, backend, ends.get(x0))
    logger.debug("periodic v = %.9g, end %.9g", v, prof.x[-1])
    return prof, Kv, v


def _periodic_pass(stages, x0, K, Kv, terminal, backend, end_state=None):
    """The greedy pass from x0 inside the controllable sets ``Kv`` of the terminal set
    ``terminal`` (the periodic profile), taken from the greedy pass inside the free terminal
    set's sets ``K`` where that one ends in the terminal set.

    The greedy pass inside K from x0 is pointwise the highest admissible profile from x0.
    If it ends in the terminal set, it is a periodic profile, and every state of it lies in
    ``Kv`` (its own continuation reaches the terminal set), so no step of it was cut where
    the pass inside ``Kv`` would cut more: the two passes are the same profile. Its steps
    are then those of the periodic search's pass from x0 (remembered per stage problem,
    :func:`_walk`), so only their stage solutions are added. ``end_state`` is that search
    pass's end state (None: not known); where it is outside the terminal set (a braking arc
    that K does not see), or a state of the pass leaves ``Kv`` by more than the rounding of
    the two backward passes (1e-12, relatively), the pass inside ``Kv`` is run.
    """
    band = terminal
    if end_state is not None and band[0] <= end_state <= band[1]:
        try:
            prof = forward_pass(stages, x0, K, backend)
        except InfeasibleError:
            prof = None
        if prof is not None and band[0] <= prof.x[-1] <= band[1]:
            slack = 1e-12 * np.maximum(np.abs(prof.x), 1e-300)
            if np.all(Kv[:, 0] - slack <= prof.x) and np.all(prof.x <= Kv[:, 1] + slack):
                return prof
    return forward_pass(stages, x0, Kv, backend)


def _largest_periodic_below(v_top, v_guess, end, feasible, rtol, max_iter, v_min=0.0):
    """The largest v < v_top with l(v) <= v <= e(v), when l(v_top) > v_top.

    g(v) = v - l(v) is negative at v_top. A bracket g(good) >= 0 > g(bad) is taken near
    ``v_guess`` (:func:`_bracket_near`) or else from a fixed ladder below v_top; then Illinois
    (regula falsi) on g, one smallest-s̈ forward pass per step, with bisection if it stalls.
    The result is checked with both ends (``feasible``).
    """

    def g(w):
        return w - end(w, smallest=True)

    bracket = None
    if v_guess is not None and 0.0 < v_guess < v_top:
        bracket = _bracket_near(g, v_guess, v_top, g(v_top))
    if bracket is None:
        ladder = [v_top] + [v_top * (1.0 - d) for d in (1e-3, 1e-2, 0.03, 0.1, 0.2, 0.35, 0.5)]
        ladder += [v_top * (1.0 - d) for d in (0.7, 0.9)]
        # no start below K_0's lower bound v_min is controllable: end the ladder there
        ladder = [w for w in ladder if w > v_min] + ([v_min] if v_min < v_top else [])
        prev = (v_top, g(v_top))
        for w in ladder[1:]:
            gw = g(w)
            if gw >= 0.0 and feasible(w):
                bracket = (w, gw, prev[0], prev[1])
                break
            prev = (w, gw)
    if bracket is None:
        l_v = end(v_top, smallest=True)
        raise InfeasibleError(
            f"no periodic step: starting at the highest admissible ṡ(0) = {math.sqrt(v_top):.4f} "
            f"/s the step cannot end slower than ṡ(1) = {math.sqrt(l_v):.4f} /s (and from "
            "lower starts no better), so ṡ(0) = ṡ(1) cannot hold"
        )
    good = _illinois(g, *bracket, rtol, max_iter)
    if not feasible(good):  # not expected (both ends grow with v); keep the old safe search
        raise InfeasibleError(
            f"periodic boundary search: ṡ² = {good:.6g} with l(v) <= v fails e(v) >= v"
        )
    return good


def _illinois(f, good, f_good, bad, f_bad, rtol, max_iter):
    """The root of f between ``good`` (f >= 0) and ``bad`` (f < 0), from the ``good`` side.

    Illinois (regula falsi that halves the stale end's value when one end repeats), with a
    bisection step when the secant leaves the bracket or stalls; stops when the bracket is
    ``rtol`` (relative) wide. Returns the last point with f >= 0. Works for good < bad and for
    good > bad.
    """
    side = 0
    probed = False
    for _ in range(max_iter):
        if abs(bad - good) <= rtol * max(abs(good), abs(bad), 1e-12):
            break
        if f_bad != f_good:
            mid = (good * f_bad - bad * f_good) / (f_bad - f_good)
        else:
            mid = 0.5 * (good + bad)
        near = 0.5 * rtol * max(abs(good), 1e-12)
        stalled = abs(bad - good) < 1e-3 * max(abs(good), abs(bad)) and side == 0
        if not probed and abs(mid - good) <= near:
            # the secant lands on the good end (f(good) ~ 0, e.g. where f is flat): one probe
            # just beyond it closes the bracket at once if the root is there
            probed = True
            mid = good + math.copysign(near, bad - good)
        elif not min(good, bad) < mid < max(good, bad) or stalled:
            mid = 0.5 * (good + bad)
        f_mid = f(mid)
        if f_mid >= 0.0:
            good, f_good = mid, f_mid
            if side == 1:
                f_bad *= 0.5
            side = 1
        else:
            bad, f_bad = mid, f_mid
            if side == -1:
                f_good *= 0.5
            side = -1
    return good


def _bracket_near(f, guess, vmax, f_vmax, eps=1e-3, grow=4.0, eps_max=0.5):
    """A bracket ``(a, f(a), b, f(b))`` with f(a) >= 0 > f(b) around ``guess``, or None.

    Starts at guess (1 +- eps) and widens the side where the sign change lies by ``grow`` per
    step (one forward pass each) until it brackets, up to guess (1 +- eps_max); ``f(vmax) =
    f_vmax < 0`` is known. A good guess (the previous fixed-point iterate's v, within 0.1 %)
    costs two passes; a rough one (a coarser grid's, within a few %) a few more, instead of a
    bisection over [0, vmax].
    """
    a, b = guess * (1.0 - eps), guess * (1.0 + eps)
    if b >= vmax:
        b, f_b = vmax, f_vmax
    else:
        f_b = f(b)
    f_a = f(a)
    while True:
        if f_a >= 0.0 > f_b:
            return a, f_a, b, f_b
        eps *= grow
        if eps > eps_max:
            return None
        if f_a < 0.0:  # the sign change is below a
            b, f_b = a, f_a
            a = guess * (1.0 - eps)
            f_a = f(a)
        else:  # f(b) >= 0: the sign change is above b
            a, f_a = b, f_b
            b = guess * (1.0 + eps)
            if b >= vmax:
                b, f_b = vmax, f_vmax
            else:
                f_b = f(b)


def continuous_accelerations(stages, profile, backend) -> Profile:
    """The same profile (u, x) with each stage's s̈ half-difference d chosen to keep s̈
    continuous at the grid points wherever the stage admits it.

    A stage's d (and, in double support, its free force components) is not unique at a given
    (u, x): the TOPP-RA passes and the SOCP return whichever vertex or interior point their
    solver finds, so s̈ could jump at grid points where the motion does not need it, and the
    grid-point torques would depend on the engine. Here, stage by stage, the interval of d
    admitted at the profile's (u, x) is found (two LPs, or the stage's polygons where it has
    them) and d is set to the value closest to ``u_i - s̈_end(i-1)`` (0 for the first stage),
    so s̈ jumps only where no continuous choice exists (a switch); then the free force
    components are taken at that d. (u, x), and so the step time, are unchanged. Stages
    without d (rows in (u, x) only) are kept as they are.

    Returns
    -------
    Profile
    """
    ys = []
    end_prev = None
    polys = _polygons(stages, backend)
    for i, y in enumerate(profile.y):
        y = np.asarray(y, dtype=float)
        if y.size <= 2:
            ys.append(y)
            end_prev = float(y[0])
            continue
        u, x = float(y[0]), float(y[1])
        G, h = stages.G[i], relaxed_h(stages, i)
        rows = G[:, 2:]  # [z_start, z_end, d] at the fixed (u, x)
        rhs = h - G[:, 0] * u - G[:, 1] * x
        span = _interval_1d(rows[:, 0], rhs) if rows.shape[1] == 1 else None
        if span is None and polys is not None and polys[i] is not None and polys[i].k:
            # one free component per end: d's interval from the stage's end polygons (the
            # components eliminated), as its two LPs would give it; a vertex's interval empty
            # by rounding is its point
            span = polys[i].d_range(u, x)
            if span is not None and span[0] > span[1]:
                span = (0.5 * (span[0] + span[1]),) * 2
        if span is not None:  # d alone (single support), or from the polygons
            lo, hi = np.array([span[0]]), np.array([span[1]])
        else:
            c = np.zeros(rows.shape[1])
            c[-1] = 1.0
            lo = backend.solve(c, rows, rhs)
            c[-1] = -1.0
            hi = backend.solve(c, rows, rhs)
        chosen = y
        if lo is not None and hi is not None:
            target = 0.0 if end_prev is None else u - end_prev
            d = min(max(target, float(lo[-1])), float(hi[-1]))
            z = np.zeros(0)
            if rows.shape[1] > 1:
                z = backend.solve(np.zeros(rows.shape[1] - 1), rows[:, :-1], rhs - rows[:, -1] * d)
            if z is not None:
                chosen = np.concatenate([[u, x], z, [d]])
        ys.append(chosen)
        end_prev = u + float(chosen[-1])
    return Profile(profile.x, profile.u, ys)


def _interval_1d(a, h):
    """``[min, max]`` of d with ``a d <= h``, or None where that is not clear-cut (a row
    without d that fails, an unbounded side, an interval empty to rounding): the caller's LP
    decides those."""
    up, dn = a > 0.0, a < 0.0
    if not (up.any() and dn.any()) or np.any(h[~(up | dn)] < 0.0):
        return None
    hi = float(np.min(h[up] / a[up]))
    lo = float(np.max(h[dn] / a[dn]))
    return (lo, hi) if lo <= hi else None


def stage_mvc(stages, i, backend):
    """Largest admissible x at stage i alone (the maximum velocity curve there), or None if the
    stage admits no (u, x) at all."""
    polys = _polygons(stages, backend)
    if polys is not None and polys[i] is not None:
        return max(max(polys[i].x), 0.0)
    G, h = stages.G[i], stages.h[i]
    c = np.zeros(G.shape[1])
    c[1] = -1.0
    y = backend.solve(c, G, relaxed_rhs(h, G))
    return None if y is None else max(float(y[1]), 0.0)


def u_range(stages, i, x, backend):
    """(min, max) admissible s̈ at stage i for ṡ² = x (no next-state constraint), or None."""
    polys = _polygons(stages, backend)
    if polys is not None and polys[i] is not None:
        span = polys[i].u_range(x)
        if span is not None:
            return span
    G, h = stages.G[i], stages.h[i]
    hh = relaxed_rhs(h, G) - G[:, 1] * x
    GG = np.delete(G, 1, axis=1)
    if GG.shape[1] == 1:
        a = GG[:, 0]
        up, dn = a > 0, a < 0
        if np.any(hh[~(up | dn)] < 0):
            return None
        hi = np.min(hh[up] / a[up]) if np.any(up) else math.inf
        lo = np.max(hh[dn] / a[dn]) if np.any(dn) else -math.inf
        return (lo, hi) if lo <= hi else None
    c = np.zeros(GG.shape[1])
    c[0] = -1.0
    yh = backend.solve(c, GG, hh)
    c[0] = 1.0
    yl = backend.solve(c, GG, hh)
    if yh is None or yl is None:
        return None
    return float(yl[0]), float(yh[0])
