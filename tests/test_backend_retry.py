"""DAQP's certified second try (issue 20) against HiGHS.

DAQP reports "infeasible" on stage LPs whose admissible set is a point to rounding (a forward
step of double support from the top of its controllable set). Before HiGHS is asked,
:meth:`~topp_human.solver.backends.DAQPBackend.solve_retry` solves the LP again with a
stronger proximal term and keeps the point only if it meets its rows and DAQP's multipliers
certify it (:func:`~topp_human.solver.backends.kkt_certified`: the multipliers solved again
on the bounds DAQP names active).

Oracle: HiGHS's simplex (``scipy.optimize.linprog(method="highs")``) on the same LP. Tolerance
of the objectives: 1e-9 relative to 1 + |optimum| on random LPs (DAQP's stated accuracy,
``backends.DAQPBackend.accuracy``; HiGHS's is 1e-15 at a vertex), 1e-12 on the default solve's
own LPs, where the two were measured to agree to 1e-16.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import topp_human as th
from topp_human.solver import backends
from topp_human.solver.backends import LP_BOX, DAQPBackend, LPSolver, kkt_certified


def _highs(c, G, h):
    return linprog(c, A_ub=G, b_ub=h, bounds=(-LP_BOX, LP_BOX), method="highs")


def _point_like(seed, m, n):
    """A random bounded LP and, from its optimum in a random direction, the LP restricted to
    that optimum's face (``d·y >= d·y*``): an admissible set that is a point to rounding, as
    in the default solve's cases (DAQP's first call solves these random ones). Returns
    (c, G, h) of a random objective over that face, or None when HiGHS finds no optimum of
    the first LP."""
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(m, n))
    G = np.vstack([G, np.eye(n), -np.eye(n)])  # bounded: |y_j| <= 10 at most
    h = np.concatenate([rng.uniform(0.5, 2.0, m), np.full(2 * n, 10.0)])
    d = rng.normal(size=n)
    first = _highs(d, G, h)
    if first.status != 0:
        return None
    G2 = np.vstack([G, -d])  # d·y <= d·y* is the face of the minimum (a point, generically)
    h2 = np.concatenate([h, [-first.fun]])
    return rng.normal(size=n), G2, h2


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(4, 40), n=st.integers(2, 9))
def test_second_try_on_point_like_lps_equals_highs(seed, m, n):
    """Where the second try gives a point, its objective is HiGHS's optimum and it meets its
    rows; where it gives none, the solver's answer (HiGHS then) is HiGHS's."""
    lp = _point_like(seed, m, n)
    if lp is None:
        return
    c, G, h = lp
    ref = _highs(c, G, h)
    y = DAQPBackend().solve_retry(c, G, h)
    if y is not None:
        assert ref.status == 0
        assert abs(c @ y - ref.fun) <= 1e-9 * (1.0 + abs(ref.fun)), (c @ y, ref.fun)
        assert backends.row_excess(G, h, y) <= 1e-8
    res = LPSolver("auto").solve(c, G, h)
    if ref.status == 0:
        assert res.found
        assert abs(c @ res.y - ref.fun) <= 1e-9 * (1.0 + abs(ref.fun))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(4, 40), n=st.integers(2, 9))
def test_second_try_on_random_lps_equals_highs(seed, m, n):
    """On random bounded LPs (a full-dimensional admissible set, or an empty one) a point of
    the second try is HiGHS's optimum; an empty LP gives none."""
    rng = np.random.default_rng(seed)
    G = np.vstack([rng.normal(size=(m, n)), np.eye(n), -np.eye(n)])
    h = np.concatenate([rng.normal(0.3, 1.0, m), np.full(2 * n, 10.0)])
    c = rng.normal(size=n)
    ref = _highs(c, G, h)
    y = DAQPBackend().solve_retry(c, G, h)
    if ref.status == 2:
        assert y is None
    elif y is not None:
        assert abs(c @ y - ref.fun) <= 1e-9 * (1.0 + abs(ref.fun))
        assert backends.row_excess(G, h, y) <= 1e-8


def test_kkt_certificate_by_hand():
    """min -y0 - y1 s.t. y0 <= 1, y1 <= 2: the optimum (1, 2), both rows active (μ = 1, 1)."""
    c = np.array([-1.0, -1.0])
    G = np.eye(2)
    h = np.array([1.0, 2.0])
    both = np.array([0.0, 0.0, 1.0, 1.0])  # the box's two entries, then the rows'
    assert kkt_certified(c, G, h, np.array([1.0, 2.0]), both)
    # a feasible point that is not optimal: the gap 0.5 (row 2's slack times μ = 1)
    assert not kkt_certified(c, G, h, np.array([1.0, 1.5]), both)
    # an incomplete active set (row 1 alone cannot balance c): a residual
    assert not kkt_certified(c, G, h, np.array([1.0, 2.0]), np.array([0.0, 0.0, 1.0, 0.0]))
    # no active bound at all: the residual is c
    assert not kkt_certified(c, G, h, np.array([1.0, 2.0]), np.zeros(4))
    # a vertex that is not optimal: row 1 and the box's lower side of y1 (μ = (1, -1))
    assert not kkt_certified(c, G, h, np.array([1.0, -LP_BOX]), [0.0, -1.0, 1.0, 0.0])
    # the optimum on the box: min y0 at y0 = -LP_BOX (the box's lower side, μ = 1)
    c2 = np.array([1.0, 0.0])
    assert kkt_certified(c2, G, h, np.array([-LP_BOX, 0.0]), [-1.0, 0.0, 0.0, 0.0])
    assert not kkt_certified(c2, G, h, np.array([-LP_BOX + 1.0, 0.0]), [-1.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def default_solve_lps():
    """Every stage LP of a default verified solve that DAQP's first call does not settle,
    with the solver's answer."""
    seen = []
    original = LPSolver.solve

    def spy(self, c, G, h):
        res = original(self, c, G, h)
        seen.append((np.array(c), np.array(G), np.array(h), res))
        return res

    LPSolver.solve = spy
    try:
        th.solve()
    finally:
        LPSolver.solve = original
    return seen


def test_second_try_on_the_default_solve_equals_highs(default_solve_lps):
    """The default solve's LPs settled by the second try (13 measured on 2026-12-24; the test
    needs at least one): the objective is HiGHS's to 1e-12, the rows met."""
    second = [(c, G, h, r) for c, G, h, r in default_solve_lps if "second try" in r.message]
    assert second
    for c, G, h, res in second:
        ref = _highs(c, G, h)
        assert ref.status == 0
        assert abs(c @ res.y - ref.fun) <= 1e-12 * (1.0 + abs(ref.fun)), (c @ res.y, ref.fun)
        assert backends.row_excess(G, h, res.y) <= 1e-8


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    m=st.integers(0, 60),
    n=st.integers(1, 9),
    level=st.floats(-12.0, -4.0),
)
def test_meets_rows_equals_the_two_checks(seed, m, n, level):
    """:func:`~topp_human.solver.backends.meets_rows` gives the verdict of the absolute
    residual check, then :func:`~topp_human.solver.backends.row_excess`, one after the other
    (the check it replaces), on rows of scales 1e-3 to 1e4 with residuals about the
    tolerance: relative ones (``10**level`` of each row's size) and absolute ones."""
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(m, n)) * 10.0 ** rng.uniform(-3.0, 4.0, (m, 1))
    y = rng.normal(size=n) * 10.0 ** rng.uniform(-1.0, 3.0)
    size = 1.0 + np.abs(G) @ np.abs(y)
    h0 = G @ y + rng.normal(size=m) * size
    size = size + np.abs(h0)
    h = G @ y - 10.0**level * size * rng.uniform(-1.0, 1.5, m)
    h -= 10.0**level * rng.uniform(-1.0, 1.0, m) * (rng.uniform(size=m) < 0.3)
    tol = 1e-8
    two = m == 0 or (G @ y - h).max() <= tol or backends.row_excess(G, h, y) <= tol
    assert backends.meets_rows(G, h, y, tol) == two
