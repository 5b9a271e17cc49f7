"""The projection's cheaper paths (issue 20) against the code they replaced, bit for bit.

Oracles:

- the code as it stood before the change (main at 46a9a7a), written out below: the hull's
  monotone chains, the point polygons (with ``np.roll``, the subset check not in place, the
  sample's polygons computed in full) and the section points; every number the new code
  returns must be the same float (compared by their bytes, so even the sign of a zero
  counts);
- HiGHS (``scipy.optimize.linprog``) for the band query ``x_range`` (unchanged: a faster
  walk paid 0.2 ms of a solve and was dropped): the range of x over the convex hull of the
  polygon's vertices inside the band, an LP over the vertices' weights (another formulation
  than the edge walk), to ``TOL``;
- the support function of the points themselves for the hull (the largest d·p over all
  points equals the largest over the hull's vertices, to 1e-6 of the points' size: the
  chains drop points whose turn is within MERGE_TOL's area, 1e-12 of the size squared, so a
  dropped point lies at most about 1e-6 of the size outside the hull on these clouds).
"""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from topp_human.solver import passes, projection
from topp_human.solver.backends import LP_BOX
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem

#: Agreement with HiGHS relative to 1 + |answer| [-] (both exact to rounding; HiGHS's own
#: feasibility tolerance is about 1e-9, on vertex weights of order 1).
TOL = 1e-7


# ---- the code before the change, as it stood ----------------------------------------------


def old_hull(P):
    pts = sorted(map(tuple, P))
    size = 1.0 + max(abs(pts[0][0]), abs(pts[-1][0]), max(abs(p[1]) for p in pts))
    eps_area = projection.MERGE_TOL * size * size

    def chain(points):
        out = []
        for p in points:
            while len(out) >= 2:
                o, q = out[-2], out[-1]
                if (q[0] - o[0]) * (p[1] - o[1]) - (q[1] - o[1]) * (p[0] - o[0]) <= eps_area:
                    out.pop()
                else:
                    break
            out.append(p)
        return out

    hull = chain(pts)[:-1] + chain(pts[::-1])[:-1]
    if len(hull) < 3:
        return None
    return hull


def old_point_polygons(a, c, b, tol=projection.POLY_TOL):
    a = np.asarray(a, dtype=float)
    c = np.asarray(c, dtype=float)
    b = np.asarray(b, dtype=float)
    E, r = a.shape
    if E < projection.SUBSET_MIN or r < projection.SUBSET_ROWS:
        return old_point_polygons_all(a, c, b, tol)[:2]
    sample = np.unique(np.append(np.arange(0, E, projection.SUBSET_STEP), E - 1))
    edges = old_point_polygons_all(a[sample], c[sample], b[sample], tol)[2]
    rows = np.flatnonzero(edges.any(axis=0))
    if rows.size == 0 or rows.size > projection.SUBSET_SHARE * r:
        return old_point_polygons_all(a, c, b, tol)[:2]
    out, ok, _ = old_point_polygons_all(a[:, rows], c[:, rows], b[:, rows], tol)
    norms = np.hypot(a, c)
    zero = norms <= 1e-12 * np.maximum(norms.max(axis=1, keepdims=True), 1e-300)
    ok &= ~np.any(zero & (b < -tol), axis=1)
    excess = a[:, None, :] * out[:, :, :1] + c[:, None, :] * out[:, :, 1:] - b[:, None, :]
    size = (
        norms[:, None, :] * (1.0 + np.abs(out).max(axis=2, keepdims=True)) + np.abs(b)[:, None, :]
    )
    again = np.flatnonzero(~ok | np.any(excess > projection.SUBSET_TOL * size, axis=(1, 2)))
    if again.size:
        out2, ok2, _ = old_point_polygons_all(a[again], c[again], b[again], tol)
        V = max(out.shape[1], out2.shape[1])
        out = np.concatenate([out, np.repeat(out[:, -1:], V - out.shape[1], axis=1)], axis=1)
        out[again] = np.concatenate(
            [out2, np.repeat(out2[:, -1:], V - out2.shape[1], axis=1)], axis=1
        )
        ok[again] = ok2
    return out, ok


def old_point_polygons_all(a, c, b, tol):
    E = a.shape[0]
    norms = np.hypot(a, c)
    scale = norms.max(axis=1, keepdims=True)
    zero = norms <= 1e-12 * np.maximum(scale, 1e-300)
    bad = np.any(zero & (b < -tol), axis=1)
    safe = np.where(zero, 1.0, norms)
    box = float(LP_BOX)
    R = np.empty((E, a.shape[1] + 4, 3))
    R[:, :-4, 0] = np.where(zero, 0.0, a / safe)
    R[:, :-4, 1] = np.where(zero, 0.0, c / safe)
    R[:, :-4, 2] = -np.where(zero, 1.0, b / safe)
    R[:, -4:] = [[1.0, 0.0, -box], [-1.0, 0.0, -box], [0.0, 1.0, -box], [0.0, -1.0, -box]]
    A, C, B = R[..., 0], R[..., 1], -R[..., 2]
    t_hi, t_lo, par = np.empty(A.shape), np.empty(A.shape), np.empty(A.shape, dtype=bool)
    step = max(1, projection.POLY_BLOCK // (A.shape[1] * A.shape[1]))
    for i in range(0, E, step):
        part = slice(i, i + step)
        t_hi[part], t_lo[part], par[part] = old_line_segments(A[part], C[part], B[part], tol)
    full = np.concatenate([zero, np.zeros((zero.shape[0], 4), dtype=bool)], axis=1)
    line = ~full & ~par
    line &= t_lo <= t_hi + tol * (1.0 + np.abs(t_lo) + np.abs(t_hi))
    with np.errstate(invalid="ignore"):
        t_hi = np.where(t_lo > t_hi, 0.5 * (t_lo + t_hi), t_hi)
    tt = np.where(line, t_hi, 0.0)
    Vt = np.stack([B * A - tt * C, B * C + tt * A], axis=2)
    feas = line
    mag = np.maximum(np.abs(Vt[..., 0]), np.abs(Vt[..., 1]))
    count = feas.sum(axis=1)
    ok = ~bad & (count >= 3)
    far = np.where(feas, mag, 0.0).max(axis=1) >= projection.FAR * box
    ok &= ~far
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
    xs, ys = out[..., 0], out[..., 1]
    area = 0.5 * (xs * np.roll(ys, -1, axis=1) - np.roll(xs, -1, axis=1) * ys).sum(axis=1)
    big = 1.0 + np.abs(out).max(axis=(1, 2))
    ok &= area > 1e-10 * big * big
    return out, ok, line[:, :-4]


def old_line_segments(A, C, B, tol):
    coef = A[:, :, None] * C[:, None, :] - C[:, :, None] * A[:, None, :]
    rhs = B[:, None, :] - B[:, :, None] * (
        A[:, :, None] * A[:, None, :] + C[:, :, None] * C[:, None, :]
    )
    up, dn = coef > projection.PARALLEL_TOL, coef < -projection.PARALLEL_TOL
    q = rhs / np.where(up | dn, coef, 1.0)
    t_hi = np.where(up, q, np.inf).min(axis=2)
    t_lo = np.where(dn, q, -np.inf).max(axis=2)
    par = ~(up | dn) & (rhs < -tol * (1.0 + np.abs(B)[:, :, None]))
    return t_hi, t_lo, par.any(axis=2)


def old_section_points(Qs, Qe, delta):
    dl = delta[:, None]
    psi_s = Qs[:, :, 1] + dl * Qs[:, :, 0]
    psi_e = Qe[:, :, 1] - dl * Qe[:, :, 0]
    stages, points = [], []
    for V, W, psi_v, psi_w, first in ((Qs, Qe, psi_s, psi_e, True), (Qe, Qs, psi_e, psi_s, False)):
        W2 = np.roll(W, -1, axis=1)
        f1 = psi_w[:, None, :] - psi_v[:, :, None]
        f2 = np.roll(psi_w, -1, axis=1)[:, None, :] - psi_v[:, :, None]
        den = f1 - f2
        cross = ((f1 <= 0.0) & (f2 >= 0.0) | (f1 >= 0.0) & (f2 <= 0.0)) & (den != 0.0)
        again = np.zeros(V.shape[:2], dtype=bool)
        again[:, 1:] = np.all(V[:, 1:] == V[:, :-1], axis=2)
        cross &= ~again[:, :, None]
        k, iv, iw = np.nonzero(cross)
        t = (f1[k, iv, iw] / den[k, iv, iw])[:, None]
        w = W[k, iw] + t * (W2[k, iw] - W[k, iw])
        v = V[k, iv]
        p, q = (v, w) if first else (w, v)
        stages.append(k)
        points.append(np.stack([0.5 * (p[:, 0] + q[:, 0]), p[:, 1]], axis=1))
    k = np.concatenate(stages)
    order = np.argsort(k, kind="stable")
    return k[order], np.concatenate(points)[order]


# ---- comparison helpers --------------------------------------------------------------------


def _bits(v):
    """A value's exact bits: floats by their bytes (so -0.0 != 0.0), arrays by dtype, shape
    and bytes, sequences element by element."""
    if v is None or isinstance(v, (bool, int, np.bool_)):
        return v
    if isinstance(v, float):
        return struct.pack("<d", v)
    if isinstance(v, np.ndarray):
        return (v.dtype.str, v.shape, v.tobytes())
    return tuple(_bits(x) for x in v)


def _polygon(seed, n, scale, spread):
    """A convex polygon counter-clockwise (the old hull of n random points), as (u, x)."""
    rng = np.random.default_rng(seed)
    pts = rng.normal(0.0, scale, (n, 2)) * [1.0, spread]
    pts[:, 1] += 2.0 * scale * spread  # x mostly positive, as the passes' ṡ²
    hull = old_hull(pts.tolist())
    return None if hull is None else tuple(zip(*hull, strict=True))


# ---- x_range (unchanged; checked against HiGHS) ------------------------------------------


def _lp_x_range(u, x, delta, w_lo, w_hi):
    """(min, max) of x over conv(vertices) with w_lo <= x + 2Δu <= w_hi, by HiGHS over the
    vertices' weights λ >= 0, Σ λ = 1; None when infeasible."""
    u, x = np.asarray(u), np.asarray(x)
    w = x + 2.0 * delta * u
    A_ub = np.vstack([w, -w])
    b_ub = [w_hi, -w_lo]
    A_eq, b_eq = np.ones((1, u.size)), [1.0]
    out = []
    for sign in (1.0, -1.0):
        res = linprog(sign * x, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, method="highs")
        if res.status == 2:
            return None
        assert res.status == 0, res.message
        out.append(sign * res.fun)
    return out[0], out[1]


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    n=st.integers(3, 14),
    delta=st.sampled_from([0.0, 0.005, 0.02, 0.3]),
    a=st.floats(-0.2, 1.2),
    b=st.floats(-0.2, 1.2),
)
def test_x_range_equals_highs(seed, n, delta, a, b):
    """The band query against the LP over the vertices' weights (a band that misses the
    polygon: None, or an interval of no width where it touches to rounding)."""
    poly = _polygon(seed, n, 1.0, 1.0)
    if poly is None:
        return
    u, x = poly
    w = [xi + 2.0 * delta * ui for ui, xi in zip(u, x, strict=True)]
    lo, hi = min(w), max(w)
    w_lo, w_hi = sorted([lo + a * (hi - lo), lo + b * (hi - lo)])
    got = projection.StagePolygon(u, x, delta, ((), ()), ((), ())).x_range(w_lo, w_hi)
    want = _lp_x_range(u, x, delta, w_lo, w_hi)
    if want is None:
        assert got is None or got[1] - got[0] <= TOL * (1.0 + abs(got[1]))
        return
    if got is None:  # only where the band misses the polygon by less than HiGHS's tolerance
        assert min(abs(w_hi - lo), abs(w_lo - hi)) <= TOL * (1.0 + max(map(abs, w)))
        return
    assert abs(got[0] - want[0]) <= TOL * (1.0 + abs(want[0]))
    assert abs(got[1] - want[1]) <= TOL * (1.0 + abs(want[1]))


def test_x_range_keeps_a_crossing_within_an_ulp_of_a_vertex():
    """A band whose upper end is an ulp below a vertex's w: the edge from that vertex crosses
    the level at t of the order of 1e-16 from it, which can round to 0 or 1. The crossing is
    that vertex to rounding, so the smallest x in the band is about the vertex's -0.92 (HiGHS
    agrees). The query used to test 0 < t < 1 and dropped the crossing: it returned 12.49.
    (A random search over counter-clockwise triangles with band ends an ulp from a vertex
    found this in about 1.5 % of the cases.)"""
    u = (2.1220885877582916, 18.381349144340604, -16.927116829524167)
    x = (-0.9212737050527031, 9.444174224646813, 13.06477582231125)
    delta, w_lo, w_hi = 0.5, -4.862341007212917, 1.2008148827055882
    got = projection.StagePolygon(u, x, delta, ((), ()), ((), ())).x_range(w_lo, w_hi)
    want = _lp_x_range(u, x, delta, w_lo, w_hi)
    assert want is not None and want[0] < 0.0  # the oracle sees the vertex's corner
    assert got is not None
    assert abs(got[0] - want[0]) <= TOL * (1.0 + abs(want[0]))
    assert abs(got[1] - want[1]) <= TOL * (1.0 + abs(want[1]))


# ---- the hull -----------------------------------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    n=st.integers(1, 30),
    kind=st.sampled_from(["normal", "grid", "line", "repeats", "tiny"]),
)
def test_hull_equals_the_old_chains_bit_for_bit(seed, n, kind):
    """Random points, points on a small integer grid (collinear and repeated ones), on a
    line (no area: None), many repeats, and a tiny cloud far from the origin: the same list
    of the same tuples as the chains before the change; and every point lies inside it (the
    largest d·p over the points is reached at a hull vertex, to rounding)."""
    rng = np.random.default_rng(seed)
    if kind == "normal":
        pts = rng.normal(0.0, 3.0, (n, 2))
    elif kind == "grid":
        pts = rng.integers(-2, 3, (n, 2)).astype(float) / 2.0
    elif kind == "line":
        t = rng.normal(0.0, 1.0, n)
        pts = np.stack([t, 2.0 * t + 1.0], axis=1)
    elif kind == "repeats":
        pts = rng.normal(0.0, 1.0, (3, 2))[rng.integers(0, 3, n)]
    else:
        pts = 1e3 + rng.normal(0.0, 1e-9, (n, 2))
    pl = pts.tolist()
    got, want = projection._hull(pl), old_hull(pl)
    assert _bits(got) == _bits(want)
    if got is not None:
        H = np.asarray(got)
        for ang in np.linspace(0.0, 2.0 * np.pi, 7):
            d = np.array([np.cos(ang), np.sin(ang)])
            top, best = float(np.max(pts @ d)), float(np.max(H @ d))
            assert best <= top + 1e-12 * (1.0 + np.abs(pts).max())
            assert top - best <= 1e-6 * (1.0 + np.abs(pts).max())


# ---- the point polygons and the section points ---------------------------------------------


def _rows(seed, E, r):
    """E random row sets of r rows around the origin (bounded, some empty, with repeated,
    parallel and zero rows), most of them the same rows shifted a little from point to point
    (as a phase's points: the subset path's case), a few with a row that cuts elsewhere."""
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0.0, 2 * np.pi, r) + rng.normal(0.0, 0.02, (E, r))
    size = rng.uniform(0.5, 2.0, r) * (1.0 + rng.normal(0.0, 0.01, (E, r)))
    a, c = np.cos(ang) * size, np.sin(ang) * size
    b = rng.uniform(0.2, 1.0, r) + rng.normal(0.0, 0.01, (E, r))
    b[rng.integers(0, E, max(1, E // 10)), rng.integers(0, r)] = -0.05  # cuts at a few
    if r > 3:
        a[:, 1], c[:, 1], b[:, 1] = a[:, 0], c[:, 0], b[:, 0]  # a repeated row
        a[:, 2], c[:, 2], b[:, 2] = -a[:, 0], -c[:, 0], rng.uniform(-1.0, 1.0, E)  # parallel
        a[::3, 3], c[::3, 3] = 0.0, 0.0  # zero rows, b >= 0 or not
    return a, c, b


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(1, 80), st.integers(3, 44))
def test_point_polygons_equal_the_old_ones_bit_for_bit(seed, E, r):
    """Both paths (all rows; a subset, checked and recomputed where it fails): the same
    vertices and flags as before the change."""
    a, c, b = _rows(seed, E, r)
    got, want = projection.point_polygons(a, c, b), old_point_polygons(a, c, b)
    assert _bits(got) == _bits(want)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 2**31 - 1),
    st.integers(1, 12),
    st.integers(3, 9),
    st.sampled_from([0.0, 0.01, 0.3]),
)
def test_section_points_equal_the_old_ones_bit_for_bit(seed, S, V, delta):
    """Random end polygons (the old hull of random points, padded by repeating the last
    vertex, as stage_polygons pads them): the same stages and points as before."""
    rng = np.random.default_rng(seed)
    polys = []
    while len(polys) < 2 * S:
        h = old_hull(rng.normal(0.0, 1.0, (V, 2)).tolist())
        if h is not None:
            polys.append(np.asarray(h))
    width = max(p.shape[0] for p in polys)
    Q = projection._padded(polys, width)
    dl = np.full(S, delta) * rng.uniform(0.5, 1.5, S)
    got = projection._section_points(Q[:S], Q[S:], dl)
    want = old_section_points(Q[:S], Q[S:], dl)
    assert _bits(got) == _bits(want)


# ---- the default solve's stages -------------------------------------------------------------


@pytest.mark.parametrize("n", [100, 203])
def test_stage_polygons_of_the_default_solve_equal_the_old_ones(n, monkeypatch):
    """The default problem's stages on 100 and 203 points: every StagePolygon's vertices,
    width and end polygons the same floats with the new code as with the old hull, point
    polygons and section points put back in."""
    problem = build_problem(None, SolveOptions(grid_tolerance=None), n)
    stages = problem.stages(None)
    hs = [passes.relaxed_rhs(stages.h[i], stages.G[i]) for i in range(len(stages.G))]
    got = projection.stage_polygons(stages.G, hs, stages.delta)
    monkeypatch.setattr(projection, "_hull", old_hull)
    monkeypatch.setattr(projection, "point_polygons", old_point_polygons)
    monkeypatch.setattr(projection, "_section_points", old_section_points)
    want = projection.stage_polygons(stages.G, hs, stages.delta)
    monkeypatch.undo()
    assert sum(p is not None for p in got) > n // 3  # single support is projected
    for p, q in zip(got, want, strict=True):
        assert (p is None) == (q is None)
        if p is None:
            continue
        for field in ("u", "x", "delta", "start", "end", "k"):
            assert _bits(getattr(p, field)) == _bits(getattr(q, field)), field
