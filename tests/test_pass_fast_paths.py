"""The passes' fast paths (issue 20) against the stage LPs they stand for.

Oracle: HiGHS's interior point (``scipy.optimize.linprog(method="highs-ipm")``) on the same LP.

* A forward step on the per-stage rows that the passes now reuse (:func:`stage_rows_to`,
  ``_forward_step``) against the LP built from the stage's rows at that x, on the stages of
  the default solve, largest and smallest s̈.
* d's interval at fixed (u, x) (:func:`~topp_human.solver.passes.continuous_accelerations`
  in single support) against the two one-variable LPs.
* :meth:`~topp_human.solver.backends.LPSolver.solve_point` (no LPResult) against
  :meth:`~topp_human.solver.backends.LPSolver.solve`: the same point.
* The forward passes' memo of their steps: passes from many starts equal the steps solved
  one by one (``_forward_step``, no memo).
* d's interval from the polygons of stages with one free component per end
  (``continuous_accelerations``) against the two LPs over (z_start, z_end, d).
* The periodic search's passes, which keep a polygon's u without the rest of the stage's
  solution: the same states as the full passes, and full passes over the steps they kept
  equal the steps solved one by one.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from topp_human.solver import passes
from topp_human.solver.backends import LP_BOX, LPSolver
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem


@pytest.fixture(scope="module")
def default_stages():
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)
    K, fail = passes.controllable_sets(stages, (0.0, passes.X_CAP), problem.backend)
    assert fail is None
    return stages, K


class _HiGHS:
    """A back end for the passes that answers every LP by HiGHS (the "scipy" back end)."""

    def __init__(self):
        self._solver = LPSolver("scipy")

    def solve(self, c, G, h):
        return self._solver.solve(c, G, h).y


@pytest.mark.parametrize("smallest", [False, True])
def test_forward_steps_of_the_default_stages_equal_the_lp(default_stages, smallest):
    """Every stage of the default solve's static stages, at x across its controllable set:
    the step's u equals the LP over the stage's rows at that x (HiGHS), built here from
    ``stages.G`` and ``stages.h`` as the passes did before they reused their rows."""
    stages, K = default_stages
    rng = np.random.default_rng(7)
    backend = _HiGHS()
    for i in range(len(stages.G)):
        lo, hi = K[i]
        for x in (lo, hi, lo + (hi - lo) * rng.uniform()):
            got = passes._forward_step(stages, i, x, K[i + 1], backend, smallest)
            band = np.zeros((2, stages.G[i].shape[1]))
            band[0, :2] = [2.0 * stages.delta[i], 1.0]
            band[1, :2] = [-2.0 * stages.delta[i], -1.0]
            G = np.vstack([stages.G[i], band])
            hh = passes.relaxed_rhs(np.concatenate([stages.h[i], [K[i + 1, 1], -K[i + 1, 0]]]), G)
            rows, rhs = np.delete(G, 1, axis=1), hh - G[:, 1] * x
            c = np.zeros(rows.shape[1])
            c[0] = 1.0 if smallest else -1.0
            res = linprog(c, A_ub=rows, b_ub=rhs, bounds=(-LP_BOX, LP_BOX), method="highs-ipm")
            if res.status == 2:  # rounding at a tight set: the pass retries from nearby x
                continue
            assert got is not None, (i, x)
            assert abs(got[0] - res.x[0]) <= 1e-7 * (1.0 + abs(res.x[0])), (i, x, got, res.x)
            assert got[1][1] == x
            # the rows handed to the LPs are the stage's, unchanged by the passes
            np.testing.assert_array_equal(passes.stage_rows_to(stages, i, K[i + 1])[0], G)


def test_d_interval_equals_the_one_variable_lps():
    """d's interval at fixed (u, x) equals the two one-variable LPs (min d, max d)."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        a = rng.normal(size=int(rng.integers(2, 20)))
        d0 = rng.normal()
        h = a * d0 + rng.uniform(0.0, 1.0, a.size)
        span = passes._interval_1d(a, h)
        lp = [
            linprog([s], A_ub=a[:, None], b_ub=h, bounds=(-LP_BOX, LP_BOX), method="highs-ipm")
            for s in (1.0, -1.0)
        ]
        if (a > 0).any() and (a < 0).any():
            assert span is not None
            np.testing.assert_allclose(span, [lp[0].x[0], lp[1].x[0]], rtol=1e-9, atol=1e-9)
        else:  # unbounded on a side (up to the box): left to the LP
            assert span is None


@pytest.mark.parametrize("n", [2, 3, 5, 7])
def test_solve_point_is_the_point_of_solve(n):
    """The fast path returns the point that the full path returns, for the exact solver
    (two variables) and DAQP (more), feasible and infeasible."""
    rng = np.random.default_rng(n)
    solver = LPSolver("auto")
    for _ in range(50):
        m = int(rng.integers(n + 2, 5 * n + 4))
        G = rng.normal(size=(m, n))
        y0 = rng.normal(size=n)
        h = G @ y0 + rng.uniform(-0.2 if rng.random() < 0.2 else 0.01, 1.0, m)
        c = rng.normal(size=n)
        full = solver.solve(c, G, h)
        point = solver.solve_point(c, G, h)
        if full.y is None:
            assert point is None
        else:
            np.testing.assert_array_equal(point, full.y)


def test_memoised_forward_passes_equal_their_steps(default_stages):
    """Forward passes (largest and smallest s̈) from starts across K_0, the later ones reusing
    the earlier ones' steps, equal the passes rebuilt step by step by ``_forward_step`` with
    the same clamping: the same x, u and y (exact equality: the same computations)."""
    stages, K = default_stages
    backend = passes.LPBackend()
    lo, hi = K[0]
    for smallest in (False, True):
        for x0 in np.linspace(lo, hi, 7)[1:-1]:
            prof = passes.forward_pass(stages, x0, K, backend, smallest)
            x = x0
            for i in range(len(stages.G)):
                u, y = passes._forward_step(stages, i, x, K[i + 1], backend, smallest)
                assert prof.x[i] == x and prof.u[i] == u
                np.testing.assert_array_equal(prof.y[i], y)
                x = min(max(x + 2.0 * stages.delta[i] * u, K[i + 1, 0]), K[i + 1, 1])
            assert prof.x[-1] == x
    assert len(stages.__dict__["_forward_steps"]) > 0


def test_d_interval_from_the_polygons_equals_the_lps(default_stages):
    """At the profile's (u, x) of every stage with one free component per end, the continuous
    choice of d stays inside the interval that the two LPs over (z_start, z_end, d) give
    (HiGHS), and lands on its nearest end when the target lies outside it."""
    stages, K = default_stages
    backend = passes.LPBackend()
    prof = passes.forward_pass(stages, 0.5 * (K[0, 0] + K[0, 1]), K, backend)
    out = passes.continuous_accelerations(stages, prof, backend)
    end_prev = None
    checked = 0
    for i, y in enumerate(out.y):
        if stages.k[i] == 1:
            u, x = float(y[0]), float(y[1])
            G, h = stages.G[i], passes.relaxed_h(stages, i)
            rows, rhs = G[:, 2:], h - G[:, 0] * u - G[:, 1] * x
            box = [(-LP_BOX, LP_BOX)] * 3
            lo = linprog([0, 0, 1.0], A_ub=rows, b_ub=rhs, bounds=box, method="highs")
            hi = linprog([0, 0, -1.0], A_ub=rows, b_ub=rhs, bounds=box, method="highs")
            assert lo.status == 0 and hi.status == 0
            d_lo, d_hi = lo.x[2], hi.x[2]
            target = 0.0 if end_prev is None else u - end_prev
            want = min(max(target, d_lo), d_hi)
            assert abs(y[-1] - want) <= 1e-7 * (1.0 + abs(want))
            checked += 1
        end_prev = float(y[0]) + float(y[-1])
    assert checked == int(np.sum(stages.k == 1))


def test_search_passes_keep_the_states_of_the_full_passes():
    """The periodic search's passes (``_walk`` with ``full=False``: a polygon's u alone, no d
    and no free components) reach the same states as the full passes; full passes that then
    meet the steps they kept (completed on first use) equal the steps solved one by one by
    ``_forward_step`` (exact equality: the same computations)."""
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)  # its own memo of steps
    K, fail = passes.controllable_sets(stages, (0.0, passes.X_CAP), problem.backend)
    assert fail is None
    backend = passes.LPBackend()
    lo, hi = K[0]
    for smallest in (False, True):
        for x0 in np.linspace(lo, hi, 5)[1:-1]:
            x_part, u_part, ys_part = passes._walk(stages, x0, K, backend, smallest, False)
            assert any(y is None for y in ys_part)  # polygon steps kept without their y
            stage_lp = [y for k, y in zip(stages.k, ys_part, strict=True) if k > 1]
            assert all(y is not None for y in stage_lp)  # the LP stages: their y
            prof = passes.forward_pass(stages, x0, K, backend, smallest)
            np.testing.assert_array_equal(x_part, prof.x)
            np.testing.assert_array_equal(u_part, prof.u)
            x = x0
            for i in range(len(stages.G)):
                u, y = passes._forward_step(stages, i, x, K[i + 1], backend, smallest)
                assert prof.x[i] == x and prof.u[i] == u
                np.testing.assert_array_equal(prof.y[i], y)
                x = min(max(x + 2.0 * stages.delta[i] * u, K[i + 1, 0]), K[i + 1, 1])
