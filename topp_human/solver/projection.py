"""Exact projection of the stage problems with at most one free force component per end onto
(s̈, ṡ²).

A stage built by :func:`~topp_human.solver.assembly.build_stages` with ``k = 0`` free
contact-force components per end (single support on the flat foot) has the unknowns
``y = [u, x, d]`` and the rows

    start (m rows):  a_j (u - d) + c_j x             <= b_j    (the phase at s_i),
    end (m rows):    a'_j (u + d) + c'_j (x + 2Δu)   <= b'_j   (the phase at s_{i+1}),
    -x <= b_x                                                    (x >= 0),

all with their right-hand sides relaxed by ``ROW_TOL`` as the passes relax them
(:func:`~topp_human.solver.passes.relaxed_rhs`). The start rows are a polygon ``Q_s`` in the
start point's (s̈, ṡ²) = (u - d, x) and the end rows a polygon ``Q_e`` in the end point's
(s̈, ṡ²) = (u + d, x + 2Δu). Since ``x + 2Δu = x + Δ((u - d) + (u + d))``, the stage's
admissible set of (u, x) is the image of

    { (p, q) in Q_s × Q_e :  q_x = p_x + Δ (p_s + q_s) },    (u, x) = ((p_s + q_s) / 2, p_x),

a plane section of the product of two polygons. The vertices of a section of a polytope lie on
the polytope's edges, and the edges of ``Q_s × Q_e`` are (vertex of one) × (edge of the other),
so the stage's polygon ``S`` is the convex hull of the images of those section points: a few
dozen points per stage, all computed without an LP. (``q_x`` is the next state
``x + 2Δu``; the passes' band on it is then a slab of ``S``.)

The passes ask ``S`` what they asked the stage LP: the range of x over ``S`` inside the band
``k_lo <= x + 2Δu <= k_hi`` (the controllable sets) and the range of u at a given x (the
forward steps). Whatever the polygons cannot settle with a clear margin (an empty or
degenerate polygon, a band that misses ``S``, a start outside it) returns None, and the caller
solves the stage LP as before: every "infeasible" verdict stays the LP's.

With ``k = 1`` (single support on the toe: the patch force has one free component z per end,
``y = [u, x, z_start, z_end, d]``) each end's rows are on (s̈, ṡ², z); z is eliminated by
Fourier-Motzkin (:func:`eliminate_free`: the rows without z, and one row per pair of rows
with opposite signs of z, the LP box on z included), which gives the end polygons, and the
rest is as above. A forward step recovers each z at the step's (u, x, d) from its rows
(the admitted value closest to 0, as DAQP returns it).

Stages with more free components (double support: three per end), or whose rows do not have
the layout above, are not projected (:func:`stage_polygons` gives None for them) and keep
their LPs.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from functools import partial

import numpy as np

from .. import kernels
from .backends import LP_BOX

logger = logging.getLogger(__name__)

__all__ = [
    "POLY_TOL",
    "StagePolygon",
    "eliminate_free",
    "free_mask",
    "point_polygons",
    "section_hull",
    "stage_polygons",
]

POLY_TOL = 1e-9
"""Relative feasibility tolerance of a polygon vertex (dimensionless): a vertex lies at most
``POLY_TOL (1 + |v|)`` outside each unit-normal row (the exact 2-D solver's LP2D_TOL)."""

#: Two unit row normals whose cross product is at most this define no vertex [-].
PARALLEL_TOL = 1e-12

#: A vertex beyond this fraction of LP_BOX means a polygon unbounded but for the box: the
#: stage keeps its LPs (whose box is on u, x, d, not on s̈).
FAR = 0.5

#: Points closer than this (relative to 1 + their size) are one vertex [-].
MERGE_TOL = 1e-12

#: :func:`point_polygons` computes from a subset of the rows with at least this many
#: polygons [-] ...
SUBSET_MIN = 24
#: ... of at least this many rows [-]:
SUBSET_ROWS = 16
#: the rows that bound a sample of the polygons, every SUBSET_STEP-th [-], ...
SUBSET_STEP = 6
#: ... unless they are more than this share of the rows [-];
SUBSET_SHARE = 0.6
#: a vertex of a subset's polygon may lie this far outside another row, relative to the
#: row's size at the vertex (``|(a, c)| (1 + |v|) + |b|``) [-]: a row through the vertex,
#: to rounding.
SUBSET_TOL = 1e-13

#: :func:`point_polygons` cuts the rows' lines of blocks of polygons with about this many
#: row pairs at a time [-] (the (polygons × rows × rows) arrays of a fine grid would run at
#: memory speed).
POLY_BLOCK = 65536

FREE_TOL = 1e-12
"""A free force component's coefficient in a row at most this share of the row's
``|a| + |c| + |g|`` counts as 0 (:func:`free_mask`): the elimination of the equations of
motion leaves about 1e-17 there in the rows of joints the contact force does not reach [-]."""


@dataclass(frozen=True)
class StagePolygon:
    """The admissible (u, x) of one stage and its two end polygons.

    Attributes
    ----------
    u, x : tuple of float, shape (n,)
        The vertices of ``S`` counter-clockwise in (u, x) [1/s²], n >= 3.
    delta : float
        The stage's width Δ [-].
    start, end : tuple of (tuple of float, tuple of float)
        ``Q_s`` and ``Q_e``: (s̈, ṡ²) of their vertices, counter-clockwise [1/s²] (with
        free components, the projections of the ends' rows: the components eliminated).
    k : int
        Free force components per end (0 or 1).
    """

    u: tuple
    x: tuple
    delta: float
    start: tuple
    end: tuple
    k: int = 0

    def x_range(self, w_lo: float, w_hi: float):
        """(min, max) of x over ``S`` with ``w_lo <= x + 2Δu <= w_hi``, or None when the slab
        misses ``S``: the caller decides by its LP.

        Parameters
        ----------
        w_lo, w_hi : float
            The (already relaxed) band on the next state [1/s²].
        """
        return _x_range(self.u, self.x, 2.0 * self.delta, w_lo, w_hi)

    def u_range(self, x: float):
        """(min, max) of u over ``S`` at this x, or None when the line misses ``S``.

        Vertices within ``POLY_TOL (1 + |x|)`` of the level count as on it, as the stage LP's
        tolerance counts them (along a nearly level edge of ``S``, at the top or the bottom
        of the controllable sets, where the passes run, the LP reaches the edge's far end);
        a level just above the top of ``S`` (below its bottom) is read there.
        """
        xs = self.x
        slack = POLY_TOL * (1.0 + abs(x))
        top, bottom = max(xs), min(xs)
        if top < x <= top + slack:
            x = top
        elif bottom - slack <= x < bottom:
            x = bottom
        return _slice(self.u, xs, x, slack)

    def d_range(self, u: float, x: float):
        """(min, max) of d with (u - d, x) in ``Q_s`` and (u + d, x + 2Δu) in ``Q_e``, or
        None when a level misses its polygon by more than rounding; (lo, hi) with lo > hi
        (by rounding) at a vertex of ``S``, where d is unique."""
        w = x + 2.0 * self.delta * u
        a = _slice(*self.start, x, POLY_TOL * (1.0 + abs(x)))
        b = _slice(*self.end, w, POLY_TOL * (1.0 + abs(w)))
        if a is None or b is None:
            return None
        return max(u - a[1], b[0] - u), min(u - a[0], b[1] - u)


def _x_range_python(us, xs, two_d, w_lo, w_hi):
    """:meth:`StagePolygon.x_range` of the polygon with vertices ``us``, ``xs`` (u, x) and
    ``two_d`` = 2Δ: the pure-Python twin of the compiled kernel (the oracle, and the fallback
    where the kernels are not built; :mod:`topp_human.kernels`)."""
    n = len(us)
    lo, hi = math.inf, -math.inf
    ws = [xs[j] + two_d * us[j] for j in range(n)]
    for j in range(n):
        wj, xj = ws[j], xs[j]
        if w_lo <= wj <= w_hi:
            if xj < lo:
                lo = xj
            if xj > hi:
                hi = xj
        k = j + 1 if j + 1 < n else 0
        wk = ws[k]
        if wj == wk:
            continue
        for level in (w_lo, w_hi):
            # the edge crosses the level strictly between its ends: decided by the ends,
            # not by t, which rounds to 0 or 1 when the level is within an ulp of an end
            # (the crossing is then that end, to rounding; a test of 0 < t < 1 dropped it)
            if wj < level < wk or wk < level < wj:
                t = min(max((level - wj) / (wk - wj), 0.0), 1.0)
                xt = xj + t * (xs[k] - xj)
                if xt < lo:
                    lo = xt
                if xt > hi:
                    hi = xt
    if lo > hi:
        return None
    return lo, hi


def _slice_python(px, py, level, slack=0.0):
    """(min, max) of the first coordinate of a convex polygon (vertex lists px, py) on the line
    second coordinate = level, or None when the line misses it; vertices within ``slack`` of
    the line count as on it."""
    n = len(px)
    lo, hi = math.inf, -math.inf
    for j in range(n):
        yj = py[j]
        if abs(yj - level) <= slack:
            v = px[j]
            if v < lo:
                lo = v
            if v > hi:
                hi = v
        k = j + 1 if j + 1 < n else 0
        yk = py[k]
        if (yj < level < yk) or (yk < level < yj):
            v = px[j] + (level - yj) / (yk - yj) * (px[k] - px[j])
            if v < lo:
                lo = v
            if v > hi:
                hi = v
    if lo > hi:
        return None
    return lo, hi


def point_polygons(a, c, b, tol: float = POLY_TOL):
    """The polygons ``{(s, x): a_j s + c_j x <= b_j}`` of many point row sets at once.

    The rows that bound the polygons are few (a polygon of a phase's point has about five
    vertices, of about 40 rows in single support on the toe) and much the same from point to
    point, so with many polygons of many rows (:data:`SUBSET_MIN`) the polygons are first
    computed from a subset: every row that is an edge (or touches the polygon) at a sample
    of the points, every :data:`SUBSET_STEP`-th. A polygon of the subset contains the true
    one; it is the true one when each of its vertices meets every other row, to
    :data:`SUBSET_TOL` of the row's size (a row through a vertex to rounding). Every polygon
    that fails this, or is flagged, is computed again from all its rows.

    Each row's line is cut by the other rows (and the box ``|s|, |x| <= LP_BOX``) to the
    segment that meets them all, a 1-D LP per line (O(r²) per polygon, not the O(r³) of
    testing every pair's meeting point); the segments' ends are the polygon's vertices. Sorted
    by their angle about their mean, they are its boundary counter-clockwise (repeated and
    collinear vertices included: they add no section point).

    Parameters
    ----------
    a, c, b : ndarray, shape (E, r)
        Rows of E polygons (coefficients of s̈ and ṡ², right-hand sides; a zero row with
        b >= 0 is no constraint).
    tol : float
        Relative feasibility tolerance of a vertex (:data:`POLY_TOL`).

    Returns
    -------
    vertices : ndarray, shape (E, V, 2)
        Each polygon's vertices counter-clockwise, padded by repeating its last one.
    ok : ndarray of bool, shape (E,)
        False for an empty, degenerate (no area: a segment or a point) or box-bounded polygon,
        whose vertices are not to be used.
    """
    a = np.asarray(a, dtype=float)
    c = np.asarray(c, dtype=float)
    b = np.asarray(b, dtype=float)
    E, r = a.shape
    if E < SUBSET_MIN or r < SUBSET_ROWS:
        return _point_polygons(a, c, b, tol)[:2]
    sample = np.unique(np.append(np.arange(0, E, SUBSET_STEP), E - 1))
    edges = _point_polygons(a[sample], c[sample], b[sample], tol, True)[2]
    rows = np.flatnonzero(edges.any(axis=0))
    # no edge at any sampled point (their polygons are empty or box-bounded): nothing to take
    # a subset of
    if rows.size == 0 or rows.size > SUBSET_SHARE * r:
        return _point_polygons(a, c, b, tol)[:2]
    out, ok, _ = _point_polygons(a[:, rows], c[:, rows], b[:, rows], tol)
    # a zero row that fails (no polygon at all), as the full computation flags it
    norms = np.hypot(a, c)
    zero = norms <= 1e-12 * np.maximum(norms.max(axis=1, keepdims=True), 1e-300)
    ok &= ~np.any(zero & (b < -tol), axis=1)
    # each vertex on every row: a polygon of the subset with a vertex outside one is not the
    # true polygon
    # (E, V, r) arrays, so in place: the operations of a s + c x - b > SUBSET_TOL * size
    excess = a[:, None, :] * out[:, :, :1]
    excess += c[:, None, :] * out[:, :, 1:]
    excess -= b[:, None, :]
    size = norms[:, None, :] * (1.0 + np.abs(out).max(axis=2, keepdims=True))
    size += np.abs(b)[:, None, :]
    size *= SUBSET_TOL
    again = np.flatnonzero(~ok | np.any(excess > size, axis=(1, 2)))
    if again.size:
        out2, ok2, _ = _point_polygons(a[again], c[again], b[again], tol)
        V = max(out.shape[1], out2.shape[1])
        out = np.concatenate([out, np.repeat(out[:, -1:], V - out.shape[1], axis=1)], axis=1)
        out[again] = np.concatenate(
            [out2, np.repeat(out2[:, -1:], V - out2.shape[1], axis=1)], axis=1
        )
        ok[again] = ok2
    return out, ok


def _point_polygons(a, c, b, tol, edges_only=False):
    """:func:`point_polygons` from all the rows given: ``(vertices, ok, edges)``, edges shape
    (E, r) of bool: the rows whose line meets the polygon (its edges, and rows touching it);
    with ``edges_only`` (the sample of the subset path, whose polygons are not used)
    ``(None, None, edges)``."""
    E = a.shape[0]
    norms = np.hypot(a, c)
    scale = norms.max(axis=1, keepdims=True)
    zero = norms <= 1e-12 * np.maximum(scale, 1e-300)
    bad = np.any(zero & (b < -tol), axis=1)
    safe = np.where(zero, 1.0, norms)
    box = float(LP_BOX)
    R = np.empty((E, a.shape[1] + 4, 3))  # unit rows [a, c, -b]: R · (s, x, 1) <= 0
    R[:, :-4, 0] = np.where(zero, 0.0, a / safe)
    R[:, :-4, 1] = np.where(zero, 0.0, c / safe)
    R[:, :-4, 2] = -np.where(zero, 1.0, b / safe)
    R[:, -4:] = [[1.0, 0.0, -box], [-1.0, 0.0, -box], [0.0, 1.0, -box], [0.0, -1.0, -box]]
    A, C, B = R[..., 0], R[..., 1], -R[..., 2]  # (E, r)
    line, Vt = _ends(A, C, B, _zero_full(zero), tol, vertices=not edges_only)
    if edges_only:
        return None, None, line[:, :-4]
    feas = line
    mag = np.maximum(np.abs(Vt[..., 0]), np.abs(Vt[..., 1]))
    count = feas.sum(axis=1)
    ok = ~bad & (count >= 3)
    far = np.where(feas, mag, 0.0).max(axis=1) >= FAR * box
    ok &= ~far
    # sort each polygon's vertices by angle about their mean; the infeasible ones last
    w = feas / np.maximum(count, 1)[:, None]
    cs = (w * Vt[..., 0]).sum(axis=1)
    cx = (w * Vt[..., 1]).sum(axis=1)
    ang = np.arctan2(Vt[..., 1] - cx[:, None], Vt[..., 0] - cs[:, None])
    ang = np.where(feas, ang, np.inf)
    V = int(count.max(initial=1))
    order = np.argsort(ang, axis=1)[:, :V]
    last = np.take_along_axis(order, np.maximum(count - 1, 0)[:, None], axis=1)
    order = np.where(np.arange(V)[None, :] < count[:, None], order, last)
    out = np.take_along_axis(Vt, order[:, :, None], axis=1)
    # no area: a segment or a point (shoelace)
    xs, ys = out[..., 0], out[..., 1]
    area = 0.5 * (xs * _next(ys) - _next(xs) * ys).sum(axis=1)
    big = 1.0 + np.abs(out).max(axis=(1, 2))
    ok &= area > 1e-10 * big * big
    return out, ok, line[:, :-4]


def _ends_python(A, C, B, zero, tol, vertices=True):
    """Which rows' lines meet the polygons, and the far end of each one's segment: ``(line,
    ends)``, shapes (E, r) of bool and (E, r, 2) (None without ``vertices``), for the unit rows
    A, C, B, shape (E, r) each, and ``zero`` (E, r) the rows that are no constraint. The twin
    of the compiled kernel (``_ends`` is the one that runs, :func:`_bind`)."""
    t_hi, t_lo, par = _segments_python(A, C, B, tol)
    line = ~zero & ~par
    line &= t_lo <= t_hi + tol * (1.0 + np.abs(t_lo) + np.abs(t_hi))
    if not vertices:
        return line, None
    with np.errstate(invalid="ignore"):  # (lines of zero rows: not used)
        t_hi = np.where(t_lo > t_hi, 0.5 * (t_lo + t_hi), t_hi)
    # walking along (-C_i, A_i) is walking counter-clockwise (the normals point out): each
    # vertex ends one edge, so the segments' far ends are all the vertices
    tt = np.where(line, t_hi, 0.0)
    return line, np.stack([B * A - tt * C, B * C + tt * A], axis=2)  # (E, r, 2)


def _segments_python(A, C, B, tol):
    """:func:`_line_segments` of every polygon, by blocks of polygons (each polygon's numbers
    its own: the same as in one piece), whose (E, r, r) temporaries stay in the cache on fine
    grids."""
    t_hi, t_lo, par = np.empty(A.shape), np.empty(A.shape), np.empty(A.shape, dtype=bool)
    step = max(1, POLY_BLOCK // (A.shape[1] * A.shape[1]))
    for i in range(0, A.shape[0], step):
        part = slice(i, i + step)
        t_hi[part], t_lo[part], par[part] = _line_segments(A[part], C[part], B[part], tol)
    return t_hi, t_lo, par


def _line_segments(A, C, B, tol):
    """Each unit row's line cut by the others (:func:`_point_polygons`): the ends ``t_lo``,
    ``t_hi`` of the segment along it and whether a parallel row excludes it, shape (E, r)
    each."""
    # line i: p_i + t (-C_i, A_i), p_i = B_i (A_i, C_i); row j on it: t coef_ij <= rhs_ij
    coef = A[:, :, None] * C[:, None, :] - C[:, :, None] * A[:, None, :]  # n_i × n_j
    rhs = B[:, None, :] - B[:, :, None] * (
        A[:, :, None] * A[:, None, :] + C[:, :, None] * C[:, None, :]
    )
    up, dn = coef > PARALLEL_TOL, coef < -PARALLEL_TOL
    q = rhs / np.where(up | dn, coef, 1.0)
    t_hi = np.where(up, q, np.inf).min(axis=2)  # (E, r)
    t_lo = np.where(dn, q, -np.inf).max(axis=2)
    par = ~(up | dn) & (rhs < -tol * (1.0 + np.abs(B)[:, :, None]))
    return t_hi, t_lo, par.any(axis=2)


def _next(v):
    """``np.roll(v, -1, axis=1)``: each entry's successor along axis 1 (cyclically), without
    roll's general-purpose overhead (these arrays are small and many)."""
    return np.concatenate((v[:, 1:], v[:, :1]), axis=1)


def _zero_full(zero):
    """The zero-row mask of :func:`point_polygons` with the box's four rows (never zero)."""
    return np.concatenate([zero, np.zeros((zero.shape[0], 4), dtype=bool)], axis=1)


def _hull_python(P):
    """Vertices of the convex hull of points P (a sequence of (x, y)) counter-clockwise, a
    list of tuples without collinear or repeated points (a repeated point makes a zero cross
    product, so it goes with the collinear ones); None when fewer than three remain (no
    area). The pure-Python twin of the compiled kernel (:mod:`topp_human.kernels`; ``_hull`` is
    the one that runs, :func:`_bind`)."""
    pts = sorted(map(tuple, P))
    # (sorted by the first coordinate: its largest magnitude is at an end)
    size = 1.0 + max(abs(pts[0][0]), abs(pts[-1][0]), max(abs(p[1]) for p in pts))
    eps_area = MERGE_TOL * size * size
    lower = _chain_python(pts, eps_area)
    pts.reverse()
    hull = lower[:-1] + _chain_python(pts, eps_area)[:-1]
    if len(hull) < 3:
        return None
    return hull


def _chain_python(points, eps_area):
    """The monotone chain of :func:`_hull` over sorted points (tuples (x, y)): the points
    kept, each turn left by more than ``eps_area`` (twice the triangle's area)."""
    out = []
    pop, push = out.pop, out.append
    n = 0
    for p in points:
        px, py = p
        while n >= 2:
            ox, oy = out[n - 2]
            qx, qy = out[n - 1]
            if (qx - ox) * (py - oy) - (qy - oy) * (px - ox) <= eps_area:
                pop()
                n -= 1
            else:
                break
        push(p)
        n += 1
    return out


def _padded(polys, V):
    """Polygons (each shape (n_j, 2), n_j <= V) as one array (len, V, 2), each padded by
    repeating its last vertex (zero-length edges, which add no section point)."""
    out = np.empty((len(polys), V, 2))
    for j, P in enumerate(polys):
        n = P.shape[0]
        out[j, :n] = P
        out[j, n:] = P[-1]
    return out


def _section_points_python(Qs, Qe, delta):
    """The section points of many stages at once (see the module notes): the twin of the
    compiled kernel (``_section_points`` is the one that runs, :func:`_bind`).

    Parameters
    ----------
    Qs, Qe : ndarray, shape (S, V, 2)
        Padded end polygons (:func:`_padded`).
    delta : ndarray, shape (S,)

    Returns
    -------
    stage : ndarray of int, shape (n,)
        The stage of each point, sorted.
    points : ndarray, shape (n, 2)
        (u, x) of the points.
    """
    dl = delta[:, None]
    psi_s = Qs[:, :, 1] + dl * Qs[:, :, 0]  # (S, V)
    psi_e = Qe[:, :, 1] - dl * Qe[:, :, 0]
    stages, points = [], []
    for V, W, psi_v, psi_w, first in ((Qs, Qe, psi_s, psi_e, True), (Qe, Qs, psi_e, psi_s, False)):
        # the vertices of V against the edges of W; psi_w(w) = psi_v(v) is the section either
        # way (psi_e(q) = psi_s(p))
        W2 = _next(W)
        f1 = psi_w[:, None, :] - psi_v[:, :, None]  # (S, n_v, n_w)
        f2 = _next(psi_w)[:, None, :] - psi_v[:, :, None]
        den = f1 - f2
        cross = ((f1 <= 0.0) & (f2 >= 0.0) | (f1 >= 0.0) & (f2 <= 0.0)) & (den != 0.0)
        # a vertex repeating the one before (the padding) gives the same points again
        again = np.zeros(V.shape[:2], dtype=bool)
        again[:, 1:] = np.all(V[:, 1:] == V[:, :-1], axis=2)
        cross &= ~again[:, :, None]
        k, iv, iw = np.nonzero(cross)
        t = (f1[k, iv, iw] / den[k, iv, iw])[:, None]
        w0 = W[k, iw]
        w = w0 + t * (W2[k, iw] - w0)
        v = V[k, iv]
        p, q = (v, w) if first else (w, v)
        stages.append(k)
        points.append(np.stack([0.5 * (p[:, 0] + q[:, 0]), p[:, 1]], axis=1))
    k = np.concatenate(stages)
    order = np.argsort(k, kind="stable")
    return k[order], np.concatenate(points)[order]


def _first_of_repeats(Q):
    """Which vertices of padded polygons (shape (S, V, 2)) differ from the one before them
    (the first always), shape (S, V) of bool."""
    out = np.ones(Q.shape[:2], dtype=bool)
    out[:, 1:] = np.any(Q[:, 1:] != Q[:, :-1], axis=2)
    return out


def _distinct_vertices(Q):
    """The vertices of padded polygons (shape (S, V, 2)) that differ from the one before
    them (:func:`_first_of_repeats`), as one list of ``[s, x]`` lists, and where each
    polygon's start in it (a list of S + 1 offsets): selected in numpy, so that only the
    vertices kept become Python floats."""
    first = _first_of_repeats(Q)
    at = np.concatenate([[0], np.cumsum(first.sum(axis=1))])
    return Q[first].tolist(), at.tolist()


def _stage_parts_python(pts, bounds, Qs, Qe):
    """Each stage's ``(u, x, start, end)`` of a :class:`StagePolygon`, or None where its hull
    has no area (or it has no section points): the twin of the compiled kernel
    (``_stage_parts`` is the one that runs, :func:`_bind`).

    Parameters
    ----------
    pts : ndarray, shape (n, 2)
        The section points of all stages, by stage (:func:`_section_points`).
    bounds : ndarray of int, shape (S + 1,)
        Stage j's points are ``pts[bounds[j]:bounds[j + 1]]``.
    Qs, Qe : ndarray, shape (S, V, 2)
        The padded end polygons; each one's vertices are kept without those equal to the one
        before them (the padding: a repeated vertex adds a zero-length edge and its own value
        again, so the slices are the same).
    """
    bounds = bounds.tolist()
    qs, at_s = _distinct_vertices(Qs)
    qe, at_e = _distinct_vertices(Qe)
    pl = pts.tolist()
    out = []
    for j in range(len(bounds) - 1):
        a, b = bounds[j], bounds[j + 1]
        P = _hull(pl[a:b]) if b > a else None
        if P is None:
            out.append(None)
            continue
        pu, px = zip(*P, strict=True)
        start = qs[at_s[j] : at_s[j + 1]]  # the polygon's vertices, as [s̈, ṡ²]
        end = qe[at_e[j] : at_e[j + 1]]
        out.append((pu, px, tuple(zip(*start, strict=True)), tuple(zip(*end, strict=True))))
    return out


def section_hull(Qs, Qe, delta: float):
    """The stage polygon ``S`` in (u, x) of end polygons ``Q_s`` and ``Q_e`` (see the module
    notes): counter-clockwise vertices, shape (n, 2), or None when it has no area.

    Parameters
    ----------
    Qs, Qe : ndarray, shape (n_s, 2) and (n_e, 2)
        The end polygons' vertices (s̈, ṡ²), counter-clockwise [1/s²].
    delta : float
        The stage's width Δ [-].
    """
    V = max(Qs.shape[0], Qe.shape[0])
    _, pts = _section_points(_padded([Qs], V), _padded([Qe], V), np.array([float(delta)]))
    # (one stage; stage_polygons does the same for many at once)
    hull = _hull(pts.tolist()) if pts.shape[0] else None
    return None if hull is None else np.asarray(hull)


def _layouts(Gs, delta, k):
    """Which stages (rows Gs, shape (S, M, 3 + 2k)) have the layout of the module notes with
    ``k`` free components per end (columns ``[u, x, z_start, z_end, d]``), shape (S,) of
    bool."""
    S, M, n = Gs.shape
    if n != 3 + 2 * k or M < 3 or M % 2 == 0:
        return np.zeros(S, dtype=bool)
    m = (M - 1) // 2
    last = np.zeros(n)
    last[1] = -1.0
    ok = np.all(Gs[:, 2 * m] == last, axis=1)
    ok &= np.all(Gs[:, :m, -1] == -Gs[:, :m, 0], axis=1)
    end = Gs[:, m : 2 * m]
    expect = end[:, :, -1] + 2.0 * delta[:, None] * end[:, :, 1]
    scale = np.abs(end).sum(axis=2) + 1.0
    ok &= np.all(np.abs(end[:, :, 0] - expect) <= 1e-12 * scale, axis=1)
    if k:  # each end's components only in its own rows
        ok &= np.all(Gs[:, :m, 2 + k : 2 + 2 * k] == 0.0, axis=(1, 2))
        ok &= np.all(Gs[:, m : 2 * m, 2 : 2 + k] == 0.0, axis=(1, 2))
    return ok


def free_mask(a, c, g):
    """Which rows carry the free component: ``|g| > FREE_TOL (|a| + |c| + |g|)``, shape as
    ``g``; the others' g (rounding of the elimination, about 1e-17 of the row) counts as 0."""
    return np.abs(g) > FREE_TOL * (np.abs(a) + np.abs(c) + np.abs(g))


def eliminate_free(a, c, g, b):
    """Fourier-Motzkin elimination of one free component z from many point row sets.

    The rows ``a_j s + c_j x + g_j z <= b_j`` of E points become rows on (s, x) alone whose
    polygon is the projection ``{(s, x): some z meets the rows}``: the rows without z (in the
    sense of :func:`free_mask`) as they are, and for each pair of rows with opposite signs of
    g the combination ``|g_n| row_p + g_p row_n``; every other entry of the output is the
    row ``0 <= 1``. The LP box ``|z| <= LP_BOX`` takes part as two rows. Only the rows that
    carry z at some point enter the pairs (the same
    layout at every point of a phase: a handful).

    Parameters
    ----------
    a, c, g, b : ndarray, shape (E, r)

    Returns
    -------
    a, c, b : ndarray, shape (E, r')
        Rows on (s̈, ṡ²) for :func:`point_polygons`.
    """
    E = a.shape[0]
    # the LP box on z, |z| <= LP_BOX, as two more rows (the projection is then that of the
    # stage LP's own set)
    zero = np.zeros((E, 2))
    a = np.concatenate([a, zero], axis=1)
    c = np.concatenate([c, zero], axis=1)
    g = np.concatenate([g, np.tile([1.0, -1.0], (E, 1))], axis=1)
    b = np.concatenate([b, np.full((E, 2), float(LP_BOX))], axis=1)
    free = free_mask(a, c, g)
    cols = np.flatnonzero(free.any(axis=0))
    keep = ~free
    a0, c0, b0 = np.where(keep, a, 0.0), np.where(keep, c, 0.0), np.where(keep, b, 1.0)
    if not cols.size:
        return a0, c0, b0
    ga = np.where(free[:, cols], g[:, cols], 0.0)
    gp = np.maximum(ga, 0.0)[:, :, None]  # row p: g > 0
    gn = np.maximum(-ga, 0.0)[:, None, :]  # row n: g < 0
    pair = (gp > 0.0) & (gn > 0.0)
    ac, cc, bc = a[:, cols], c[:, cols], b[:, cols]

    def comb(v):
        return (gn * v[:, :, None] + gp * v[:, None, :]).reshape(E, -1)

    pair = pair.reshape(E, -1)
    used = np.flatnonzero(pair.any(axis=0))  # pairs of opposite signs somewhere
    pair = pair[:, used]

    def comb(v, comb=comb):
        return comb(v)[:, used]

    a1 = np.where(pair, comb(ac), 0.0)
    c1 = np.where(pair, comb(cc), 0.0)
    b1 = np.where(pair, comb(bc), 1.0)
    return (
        np.concatenate([a0, a1], axis=1),
        np.concatenate([c0, c1], axis=1),
        np.concatenate([b0, b1], axis=1),
    )


def stage_polygons(G_list, h_list, delta, padded=None) -> list:
    """The :class:`StagePolygon` of every projectable stage (None for the others).

    Parameters
    ----------
    G_list : list of ndarray, shape (m_i, n_i)
        The stages' rows on ``y = [u, x, ...]``.
    h_list : list of ndarray, shape (m_i,)
        Their right-hand sides, relaxed as the passes relax them.
    delta : ndarray, shape (N,)
        Stage widths [-].
    padded : dict, optional
        Filled, when given, with the end polygons as arrays, per number of free components k:
        ``padded[k]`` a list (one entry per group of stages of one shape) of ``(stages,
        delta, start, end)``: the stages (indices) that have a polygon, their Δ, and each end
        polygon's ``(px, py, pxn, pyn)``, shape (S, V) each: the vertices counter-clockwise,
        padded by repeating a polygon's last vertex, and each one's successor (the first after
        the last). Repeats included, these are the vertices of :attr:`StagePolygon.start` and
        ``end``: a repeat adds a zero-length edge, which no level crosses, and its own value
        again, so the slices of the arrays are those of the polygon.

    Returns
    -------
    list of StagePolygon or None, length N
    """
    N = len(G_list)
    out = [None] * N
    delta = np.asarray(delta, dtype=float)
    groups: dict = {}
    for i in range(N):
        groups.setdefault(G_list[i].shape, []).append(i)
    for shape, idx in groups.items():
        if len(shape) != 2 or shape[1] not in (3, 5):
            continue
        k = (shape[1] - 3) // 2
        idx = np.asarray(idx)
        Gs = np.stack([G_list[i] for i in idx])  # (S, M, 3 + 2k)
        ok = _layouts(Gs, delta[idx], k)
        idx, Gs = idx[ok], Gs[ok]
        if not idx.size:
            continue
        Hs = np.stack([h_list[i] for i in idx])  # (S, M)
        S, M = Hs.shape
        m = (M - 1) // 2
        # start polygon: the start rows and x >= 0; end polygon: the end rows (one padding
        # row 0 <= 1 to keep the shapes equal); with a free component z per end, z
        # eliminated
        a_s = np.concatenate([Gs[:, :m, 0], Gs[:, 2 * m : 2 * m + 1, 0]], axis=1)
        c_s = np.concatenate([Gs[:, :m, 1], Gs[:, 2 * m : 2 * m + 1, 1]], axis=1)
        b_s = np.concatenate([Hs[:, :m], Hs[:, 2 * m : 2 * m + 1]], axis=1)
        a_e = np.concatenate([Gs[:, m : 2 * m, -1], np.zeros((S, 1))], axis=1)
        c_e = np.concatenate([Gs[:, m : 2 * m, 1], np.zeros((S, 1))], axis=1)
        b_e = np.concatenate([Hs[:, m : 2 * m], np.ones((S, 1))], axis=1)
        if k:
            g_s = np.concatenate([Gs[:, :m, 2], np.zeros((S, 1))], axis=1)
            g_e = np.concatenate([Gs[:, m : 2 * m, 3], np.zeros((S, 1))], axis=1)
            a2, c2, b2 = eliminate_free(
                np.concatenate([a_s, a_e]),
                np.concatenate([c_s, c_e]),
                np.concatenate([g_s, g_e]),
                np.concatenate([b_s, b_e]),
            )
            Q, good = point_polygons(a2, c2, b2)
        else:
            Q, good = point_polygons(
                np.concatenate([a_s, a_e]), np.concatenate([c_s, c_e]), np.concatenate([b_s, b_e])
            )
        keep = np.flatnonzero(good[:S] & good[S:])
        if not keep.size:
            continue
        Qs, Qe = Q[keep], Q[S + keep]
        dl = delta[idx[keep]]
        which, pts = _section_points(Qs, Qe, dl)
        bounds = np.searchsorted(which, np.arange(keep.size + 1))
        parts = _stage_parts(pts, bounds, Qs, Qe)
        dls = dl.tolist()
        made = []
        for j, (i, part) in enumerate(zip(idx[keep].tolist(), parts, strict=True)):
            if part is None:
                continue
            made.append(j)
            pu, px, start, end = part
            out[i] = StagePolygon(pu, px, dls[j], start, end, k)
        if padded is not None and made:
            ends = [(Q[:, :, 0], Q[:, :, 1], _next(Q[:, :, 0]), _next(Q[:, :, 1]))
                    for Q in (Qs[made], Qe[made])]  # fmt: skip
            padded.setdefault(k, []).append((idx[keep][made].tolist(), dl[made], *ends))
    logger.debug("projected %d of %d stages onto (s̈, ṡ²)", sum(p is not None for p in out), N)
    return out


def _bind(compiled) -> None:
    """Run the compiled kernels ``compiled`` (:func:`topp_human.kernels.compiled`), or their
    twins above where it is None: the polygon queries, the hull, the rows' segments' ends, the
    section points and the stage polygons' parts, bound once (at import)."""
    global _x_range, _slice, _hull, _ends, _section_points, _stage_parts
    if compiled is None:
        _x_range, _slice, _hull = _x_range_python, _slice_python, _hull_python
        _ends, _section_points = _ends_python, _section_points_python
        _stage_parts = _stage_parts_python
    else:
        _stage_parts = partial(compiled.stage_parts, merge_tol=MERGE_TOL)
        _x_range, _slice = compiled.x_range, compiled.slice_range
        _hull = partial(compiled.hull, merge_tol=MERGE_TOL)
        _ends = partial(compiled.segment_ends, parallel_tol=PARALLEL_TOL)
        _section_points = compiled.section_points


_bind(kernels.compiled())
