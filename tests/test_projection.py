"""The exact projection of the stages without or with one free force component per end onto
(s̈, ṡ²) (issue 20).

Oracle: HiGHS (``scipy.optimize.linprog``) on the stage LP over the stage's own rows
``G y <= h`` (relaxed as the passes relax them) and the LP box, in y = [u, x, d] (single
support on the flat foot) or y = [u, x, z_start, z_end, d] (one free contact-force component
per end: single support on the toe, whose patch force has a free component), the free
components eliminated by the projection and kept as variables by the LP.

* The polygon's support function equals the LP's optimum in random directions, on the
  stages of the default solve and on random stages of both layouts (hypothesis).
* The passes' questions (x's range inside a band, u's range at a given x) equal the LP's.
* The passes' forward steps through the polygons equal the LP's and their y (with the free
  components recovered) meets the stage's rows.
* Stages with more free components (double support: three per end) or another layout are
  not projected.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from topp_human.solver import passes
from topp_human.solver.backends import LP_BOX
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem
from topp_human.solver.projection import (
    SUBSET_MIN,
    SUBSET_ROWS,
    point_polygons,
    section_hull,
    stage_polygons,
)

#: Agreement of the polygon's answers with HiGHS, relative to 1 + |answer| [-] (both are
#: exact to rounding; HiGHS's own tolerances are about 1e-9).
TOL = 1e-7


def _lp(c, G, h):
    """min c·y over G y <= h and the LP box, by HiGHS: (value, y) or None if infeasible."""
    res = linprog(c, A_ub=G, b_ub=h, bounds=[(-LP_BOX, LP_BOX)] * G.shape[1], method="highs")
    if res.status == 2:
        return None
    assert res.status == 0, res.message
    return res.fun, res.x


def _support(poly, direction):
    """max of direction · (u, x) over the polygon's vertices."""
    return max(direction[0] * u + direction[1] * x for u, x in zip(poly.u, poly.x, strict=True))


@pytest.fixture(scope="module")
def default_stages():
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)
    n = len(stages.G)
    hs = [passes.relaxed_rhs(stages.h[i], stages.G[i]) for i in range(n)]
    return stages, hs, stage_polygons(stages.G, hs, stages.delta), problem.backend


def test_single_support_is_projected_and_double_support_is_not(default_stages):
    stages, _, polys, _ = default_stages
    assert set(stages.k.tolist()) == {0, 1, 3}  # the default model's three phases
    for i, p in enumerate(polys):
        if stages.k[i] > 1:
            assert p is None  # three free components per end: the stage keeps its LPs
        else:
            assert p is not None, i  # every single-support stage of the default solve
            assert len(p.u) >= 3
            assert p.k == stages.k[i]


def test_another_layout_is_not_projected(default_stages):
    stages, hs, _, _ = default_stages
    i = int(np.flatnonzero(stages.k == 0)[0])
    G = stages.G[i].copy()
    G[0, 2] += 1.0  # the start rows' d column is no longer -(u column)
    assert stage_polygons([G], [hs[i]], stages.delta[i : i + 1]) == [None]


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(index=st.integers(0, 10_000), angle=st.floats(0.0, 2.0 * np.pi))
def test_support_function_equals_the_lp_on_the_default_stages(default_stages, index, angle):
    stages, hs, polys, _ = default_stages
    ssp = np.flatnonzero(stages.k <= 1)
    i = int(ssp[index % ssp.size])
    direction = np.array([np.cos(angle), np.sin(angle)])
    c = np.zeros(stages.G[i].shape[1])
    c[:2] = -direction
    value, _ = _lp(c, stages.G[i], hs[i])
    got = _support(polys[i], direction)
    assert abs(got - (-value)) <= TOL * (1.0 + abs(value))


def _random_free_stage(rng, m, delta, n_free, bounded=True):
    """Rows of a random stage with one free component per end: start rows on
    (u - d, x, z_start), end rows on (u + d, x + 2Δu, z_end), x >= 0. ``n_free`` random rows
    per end carry z (the others carry rounding-sized 1e-17, as the eliminated equations of
    motion leave). ``bounded``: each end also has the rows |s̈| <= 5, |ṡ²| <= 5 and two rows
    bounding z with both signs, so its polygon is bounded; without them z may be bounded by
    the LP box alone. Each end admits (s̈, ṡ², z) = (0, 1, 0) strictly."""
    extra = 6 if bounded else 0
    r = m + extra
    G = np.zeros((2 * r + 1, 5))
    h = np.zeros(2 * r + 1)
    for end in (0, 1):
        ang = rng.uniform(0.0, 2.0 * np.pi, m)
        a, c = np.cos(ang), np.sin(ang)
        g = rng.choice([-1e-17, 1e-17], m)
        g[:n_free] = rng.uniform(-2.0, 2.0, n_free)
        b = c * 1.0 + rng.uniform(0.05, 2.0, m)  # (0, 1, 0) strictly inside
        if bounded:
            a = np.concatenate([a, [1.0, -1.0, 0.0, 0.0, 0.3, -0.2]])
            c = np.concatenate([c, [0.0, 0.0, 1.0, -1.0, 0.2, 0.1]])
            g = np.concatenate([g, [0.0, 0.0, 0.0, 0.0, 1.0, -1.0]])
            b = np.concatenate([b, [5.0, 5.0, 5.0, 5.0, 4.0, 4.0]])
        rows = slice(end * r, (end + 1) * r)
        if end == 0:
            G[rows] = np.stack([a, c, g, 0.0 * a, -a], axis=1)
        else:
            G[rows] = np.stack([a + 2.0 * delta * c, c, 0.0 * a, g, a], axis=1)
        h[rows] = b
    G[2 * r] = [0.0, -1.0, 0.0, 0.0, 0.0]
    return G, h


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    m=st.integers(3, 12),
    n_free=st.integers(1, 6),
    delta=st.floats(1e-3, 0.1),
    angle=st.floats(0.0, 2.0 * np.pi),
)
def test_support_function_equals_the_lp_with_a_free_component(seed, m, n_free, delta, angle):
    """The projection with z eliminated (Fourier-Motzkin) against the LP in (u, x, z, z, d)."""
    rng = np.random.default_rng(seed)
    G, h = _random_free_stage(rng, m, delta, min(n_free, m))
    (poly,) = stage_polygons([G], [h], np.array([delta]))
    direction = np.array([np.cos(angle), np.sin(angle)])
    res = _lp(np.array([-direction[0], -direction[1], 0.0, 0.0, 0.0]), G, h)
    assert res is not None  # (u, x, z, z, d) = (0, 1, 0, 0, 0) is admitted
    assert poly is not None and poly.k == 1  # bounded, with area: projected
    assert abs(_support(poly, direction) + res[0]) <= TOL * (1.0 + abs(res[0]))


def test_a_free_component_bounded_by_the_box_alone_is_not_trusted():
    """All z coefficients of one sign: z runs to the LP box, and the polygon's vertices with
    it; such a polygon is flagged (far) and the stage keeps its LP."""
    rng = np.random.default_rng(3)
    G, h = _random_free_stage(rng, 6, 0.01, 6, bounded=False)
    G[:6, 2] = np.abs(G[:6, 2]) + 0.1
    (poly,) = stage_polygons([G], [h], np.array([0.01]))
    assert poly is None


def _random_stage(rng, m, delta):
    """Rows of a random stage in the single-support layout: start rows on (u - d, x), end rows
    on (u + d, x + 2Δu), x >= 0; each polygon bounded (rows around the unit circle) and
    containing a point near (0, 1)."""
    G = np.zeros((2 * m + 1, 3))
    h = np.zeros(2 * m + 1)
    for end in (0, 1):
        ang = rng.uniform(0.0, 2.0 * np.pi, m)
        a, c = np.cos(ang), np.sin(ang)
        b = a * 0.0 + c * 1.0 + rng.uniform(0.05, 2.0, m)  # (0, 1) strictly inside
        rows = slice(end * m, (end + 1) * m)
        if end == 0:
            G[rows] = np.stack([a, c, -a], axis=1)
        else:
            G[rows] = np.stack([a + 2.0 * delta * c, c, a], axis=1)
        h[rows] = b
    G[2 * m] = [0.0, -1.0, 0.0]
    return G, h


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    m=st.integers(3, 12),
    delta=st.floats(1e-3, 0.1),
    angle=st.floats(0.0, 2.0 * np.pi),
)
def test_support_function_equals_the_lp_on_random_stages(seed, m, delta, angle):
    rng = np.random.default_rng(seed)
    G, h = _random_stage(rng, m, delta)
    (poly,) = stage_polygons([G], [h], np.array([delta]))
    direction = np.array([np.cos(angle), np.sin(angle)])
    res = _lp(np.array([-direction[0], -direction[1], 0.0]), G, h)
    if poly is None:  # only without area (the random end polygons never are empty)
        assert res is not None
        return
    assert res is not None
    assert abs(_support(poly, direction) + res[0]) <= TOL * (1.0 + abs(res[0]))


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(index=st.integers(0, 10_000), a=st.floats(0.0, 1.0), b=st.floats(0.0, 1.0))
def test_band_and_level_queries_equal_the_lp(default_stages, index, a, b):
    """x's range inside a band (the controllable sets) and u's range at a level x (the forward
    steps), against the LP with the band's rows and with x fixed (free components kept as
    variables)."""
    stages, hs, polys, _ = default_stages
    ssp = np.flatnonzero(stages.k <= 1)
    i = int(ssp[index % ssp.size])
    poly = polys[i]
    n = stages.G[i].shape[1]
    x_lo, x_hi = min(poly.x), max(poly.x)
    w = sorted([x_lo + a * (x_hi - x_lo) * 1.5, x_lo + b * (x_hi - x_lo) * 1.5])
    band = np.zeros((2, n))
    band[:, :2] = [[2.0 * stages.delta[i], 1.0], [-2.0 * stages.delta[i], -1.0]]
    G = np.vstack([stages.G[i], band])
    h = np.concatenate([hs[i], [w[1], -w[0]]])
    c = np.zeros(n)
    c[1] = -1.0
    top = _lp(c, G, h)
    bottom = _lp(-c, G, h)
    got = poly.x_range(w[0], w[1])
    if top is None:
        assert got is None or got[1] - got[0] <= TOL * (1.0 + abs(got[1]))
    else:
        assert got is not None
        assert abs(got[1] + top[0]) <= TOL * (1.0 + abs(top[0]))
        assert abs(got[0] - bottom[0]) <= TOL * (1.0 + abs(bottom[0]))
    x = x_lo + a * (x_hi - x_lo)
    Gx = np.delete(stages.G[i], 1, axis=1)
    hx = hs[i] - stages.G[i][:, 1] * x
    c = np.zeros(n - 1)
    c[0] = 1.0
    left, right = _lp(c, Gx, hx), _lp(-c, Gx, hx)
    span = poly.u_range(x)
    assert span is not None and left is not None and right is not None
    assert abs(span[0] - left[0]) <= TOL * (1.0 + abs(left[0]))
    assert abs(span[1] + right[0]) <= TOL * (1.0 + abs(right[0]))


@pytest.mark.parametrize("k", [0, 1])
def test_forward_steps_through_the_polygons_equal_the_lp(default_stages, k):
    """The passes' forward step with the default back end (polygons in single support)
    against the LP at that x, largest and smallest s̈, and its y (d and the free components
    recovered from the polygons and the rows) meets the stage's rows."""
    stages, hs, polys, backend = default_stages
    K, fail = passes.controllable_sets(stages, (0.0, passes.X_CAP), backend)
    assert fail is None
    for i in np.flatnonzero(stages.k == k).tolist():
        assert polys[i] is not None
        n = stages.G[i].shape[1]
        band = np.zeros((2, n))
        band[:, :2] = [[2.0 * stages.delta[i], 1.0], [-2.0 * stages.delta[i], -1.0]]
        G = np.vstack([stages.G[i], band])
        h = passes._rhs_to(passes._stage_cache(stages, i), K[i + 1])
        lo, hi = K[i]
        for x in (lo, 0.5 * (lo + hi), hi):
            for smallest in (False, True):
                got = passes._forward_step(stages, i, x, K[i + 1], backend, smallest)
                c = np.zeros(n - 1)
                c[0] = 1.0 if smallest else -1.0
                res = _lp(c, np.delete(G, 1, axis=1), h - G[:, 1] * x)
                assert got is not None and res is not None
                want = res[0] if smallest else -res[0]
                assert abs(got[0] - want) <= TOL * (1.0 + abs(want))
                y = got[1]
                assert y.shape == (n,) and y[1] == x
                assert np.all(G @ y - h <= 1e-9 * (1.0 + np.abs(h)))


def test_empty_and_degenerate_end_polygons_are_flagged():
    # empty: s <= -1 and s >= 1; a segment: x <= 1 and x >= 1 with |s| <= 1
    a = np.array([[1.0, -1.0, 0.0, 0.0], [1.0, -1.0, 0.0, 0.0]])
    c = np.array([[0.0, 0.0, 1.0, -1.0], [0.0, 0.0, 1.0, -1.0]])
    b = np.array([[-1.0, -1.0, 2.0, 0.0], [1.0, 1.0, 1.0, -1.0]])
    _, ok = point_polygons(a, c, b)
    assert not ok.any()


def test_section_of_two_squares():
    """Q_s = Q_e = the square |s| <= 1, 0 <= x <= 1 and Δ -> 0: S is {|u| <= 1, 0 <= x <= 1}."""
    Q = np.array([[-1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [-1.0, 1.0]])
    S = section_hull(Q, Q, 1e-12)
    assert S is not None
    np.testing.assert_allclose(sorted(map(tuple, S)), sorted(map(tuple, Q)), atol=1e-9)


def _point_family(rng, E, r, tight):
    """Row sets of E points in (s̈, ṡ²) that change little from point to point, as a phase's
    points do: four rows around ``(0, 1)`` and six more in random directions within 4 of it
    (``(0, 1)`` strictly inside), the other rows farther than the four allow (redundant), all
    turned and moved a little per point; at the points ``tight`` one of the redundant rows is
    moved in to cut the polygon there alone."""
    ang0 = rng.uniform(0.0, 2.0 * np.pi, r)
    ang0[:4] = [0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi]
    b0 = np.concatenate([rng.uniform(0.3, 3.0, 10), rng.uniform(10.0, 14.0, r - 10)])
    t = np.linspace(0.0, 1.0, E)[:, None]
    ang = ang0 + 0.2 * np.sin(3.0 * t + ang0)
    a, c = np.cos(ang), np.sin(ang)
    b = c + b0 * (1.0 + 0.3 * np.cos(5.0 * t + b0))
    # (the four rows keep the polygon within 3.9 of (0, 1) along each axis, the redundant
    # ones at least 7 from it, beyond the corners of those four turned by 0.2)
    b[tight, r - 1] = c[tight, r - 1] + 0.05  # this row now bounds the polygon near (0, 1)
    return a, c, b


@settings(max_examples=15, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    E=st.integers(24, 60),
    r=st.integers(20, 40),
    angle=st.floats(0.0, 2.0 * np.pi),
)
def test_polygons_of_many_points_from_a_subset_equal_the_lp(seed, E, r, angle):
    """Many polygons of many rows (the subset of the rows that bound a sample, then every
    polygon checked on all its rows, and computed again where it fails): each polygon's
    support function equals HiGHS on all the point's rows, in random directions, at the
    sampled points, at the others and at those where a row left out of the subset cuts."""
    from topp_human.solver import projection

    rng = np.random.default_rng(seed)
    tight = np.array([j for j in range(1, E - 1) if j % projection.SUBSET_STEP][:3])
    a, c, b = _point_family(rng, E, r, tight)
    calls = []
    full = projection._point_polygons

    def spy(*args):
        calls.append(args[0].shape)
        return full(*args)

    projection._point_polygons = spy
    try:
        V, ok = point_polygons(a, c, b)
    finally:
        projection._point_polygons = full
    # the sample, the subset for all points, and all rows again at the points that cut
    assert len(calls) == 3, calls
    assert calls[1][0] == E and calls[1][1] < r
    assert calls[2][0] >= tight.size
    assert ok.all()  # bounded, with area
    for e in range(E):
        for turn in (0.0, 2.1, 4.2):
            d = np.array([np.cos(angle + turn), np.sin(angle + turn)])
            res = _lp(-d, np.stack([a[e], c[e]], axis=1), b[e])
            assert res is not None
            got = float(np.max(V[e] @ d))
            assert abs(got + res[0]) <= TOL * (1.0 + abs(res[0])), (e, turn)


def test_subset_path_with_only_empty_polygons_flags_them_all():
    """Every point's rows contradict each other (s̈ <= -1 - k and -s̈ <= -1: s̈ >= 1), so no
    polygon exists: with enough points and rows for the subset path, no row is an edge at the
    sampled points, and every polygon is flagged (HiGHS agrees that each point is infeasible)."""
    E, r = SUBSET_MIN + 6, SUBSET_ROWS + 2
    a = np.zeros((E, r))
    c = np.zeros((E, r))
    b = np.zeros((E, r))
    a[:, 0::2], b[:, 0::2] = 1.0, -1.0 - np.arange(r // 2)  # s̈ <= -1 - k
    a[:, 1::2], b[:, 1::2] = -1.0, -1.0  # s̈ >= 1
    _, ok = point_polygons(a, c, b)
    assert not ok.any()
    for k in (0, E - 1):
        res = linprog(
            [0.0, 0.0], A_ub=np.column_stack([a[k], c[k]]), b_ub=b[k],
            bounds=[(-LP_BOX, LP_BOX)] * 2, method="highs",
        )  # fmt: skip
        assert res.status == 2  # infeasible
