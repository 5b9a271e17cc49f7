"""The exact projection of single-support stages onto (s̈, ṡ²) (issue 20).

Oracle: HiGHS (``scipy.optimize.linprog``) on the stage LP over the stage's own rows
``G y <= h`` (relaxed as the passes relax them) and the LP box, in y = [u, x, d].

* The polygon's support function equals the LP's optimum in random directions, on the
  stages of the default solve and on random stages of the same layout (hypothesis).
* The passes' questions (x's range inside a band, u's range at a given x) equal the LP's.
* Stages with free force components (double support) or another layout are not projected.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from topp_human.solver import passes
from topp_human.solver.backends import LP_BOX
from topp_human.solver.engine import build_problem
from topp_human.solver.options import SolveOptions
from topp_human.solver.projection import point_polygons, section_hull, stage_polygons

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
    for i, p in enumerate(polys):
        if stages.k[i] > 0:
            assert p is None  # free force components: the stage keeps its LPs
        else:
            assert p is not None, i  # every single-support stage of the default solve
            assert len(p.u) >= 3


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
    ssp = np.flatnonzero(stages.k == 0)
    i = int(ssp[index % ssp.size])
    direction = np.array([np.cos(angle), np.sin(angle)])
    c = np.zeros(stages.G[i].shape[1])
    c[:2] = -direction
    value, _ = _lp(c, stages.G[i], hs[i])
    got = _support(polys[i], direction)
    assert abs(got - (-value)) <= TOL * (1.0 + abs(value))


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
    steps), against the LP with the band's rows and with x fixed."""
    stages, hs, polys, _ = default_stages
    ssp = np.flatnonzero(stages.k == 0)
    i = int(ssp[index % ssp.size])
    poly = polys[i]
    x_lo, x_hi = min(poly.x), max(poly.x)
    w = sorted([x_lo + a * (x_hi - x_lo) * 1.5, x_lo + b * (x_hi - x_lo) * 1.5])
    G = np.vstack(
        [stages.G[i], [[2.0 * stages.delta[i], 1.0, 0.0], [-2.0 * stages.delta[i], -1.0, 0.0]]]
    )
    h = np.concatenate([hs[i], [w[1], -w[0]]])
    top, bottom = _lp(np.array([0.0, -1.0, 0.0]), G, h), _lp(np.array([0.0, 1.0, 0.0]), G, h)
    got = poly.x_range(w[0], w[1])
    if top is None:
        assert got is None or got[1] - got[0] <= TOL * (1.0 + abs(got[1]))
    else:
        assert got is not None
        assert abs(got[1] + top[0]) <= TOL * (1.0 + abs(top[0]))
        assert abs(got[0] - bottom[0]) <= TOL * (1.0 + abs(bottom[0]))
    x = x_lo + a * (x_hi - x_lo)
    Gx = stages.G[i][:, [0, 2]]
    hx = hs[i] - stages.G[i][:, 1] * x
    left, right = _lp(np.array([1.0, 0.0]), Gx, hx), _lp(np.array([-1.0, 0.0]), Gx, hx)
    span = poly.u_range(x)
    assert span is not None and left is not None and right is not None
    assert abs(span[0] - left[0]) <= TOL * (1.0 + abs(left[0]))
    assert abs(span[1] + right[0]) <= TOL * (1.0 + abs(right[0]))


def test_forward_steps_through_the_polygons_equal_the_lp(default_stages):
    """The passes' forward step with the default back end (polygons in single support)
    against the LP at that x, largest and smallest s̈, and its y meets the stage's rows."""
    stages, hs, _, backend = default_stages
    K, fail = passes.controllable_sets(stages, (0.0, passes.X_CAP), backend)
    assert fail is None
    for i in np.flatnonzero(stages.k == 0).tolist():
        lo, hi = K[i]
        for x in (lo, 0.5 * (lo + hi), hi):
            for smallest in (False, True):
                got = passes._forward_step(stages, i, x, K[i + 1], backend, smallest)
                G = np.vstack(
                    [
                        stages.G[i],
                        [[2.0 * stages.delta[i], 1.0, 0.0], [-2.0 * stages.delta[i], -1.0, 0.0]],
                    ]
                )
                h = passes._rhs_to(passes._stage_cache(stages, i), K[i + 1])
                res = _lp(np.array([1.0 if smallest else -1.0, 0.0]), G[:, [0, 2]], h - G[:, 1] * x)
                assert got is not None and res is not None
                want = res[0] if smallest else -res[0]
                assert abs(got[0] - want) <= TOL * (1.0 + abs(want))
                y = got[1]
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
