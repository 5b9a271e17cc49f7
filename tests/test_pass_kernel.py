"""The backward pass's kept optima (issue 20) against the stage LPs they stand for.

:func:`~topp_human.solver.passes._band_optimum` returns an optimum kept from an earlier pass
over the same stage where the next-state band changed but the optimum is provably still
optimal (it lies in the new band, and each band row that changed is inactive at it).

Oracle: HiGHS's simplex (``scipy.optimize.linprog(method="highs")``) on the LP of the new band.
Tolerance: 1e-9 relative to 1 + |x*| (DAQP's accuracy, ``backends.DAQPBackend.accuracy``).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from topp_human.solver import passes
from topp_human.solver.backends import LP_BOX, LPSolver, meets_rows
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem


def _stage(rng, m, n, delta):
    """Random rows on y = [u, x, z...] with a bounded admissible set around a feasible point,
    and x >= 0."""
    y0 = np.concatenate([[rng.normal(), rng.uniform(1.0, 5.0)], rng.normal(size=n - 2)])
    G = rng.normal(size=(m, n))
    h = G @ y0 + rng.uniform(0.1, 2.0, m)
    box = np.vstack([np.eye(n), -np.eye(n)])
    G = np.vstack([G, box, -np.eye(n)[1:2]])
    h = np.concatenate([h, np.abs(y0).max() + 10.0 + np.zeros(2 * n), [0.0]])
    return G, h, y0, delta


def _with_band(G, h, delta, band):
    rows = np.zeros((2, G.shape[1]))
    rows[0, :2] = [2.0 * delta, 1.0]
    rows[1, :2] = [-2.0 * delta, -1.0]
    return np.vstack([G, rows]), np.concatenate([h, [band[1], -band[0]]])


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    m=st.integers(3, 30),
    n=st.integers(2, 9),
    delta=st.floats(0.002, 0.05),
    bands=st.lists(
        st.tuples(st.floats(-0.5, 1.5), st.floats(0.0, 2.0), st.integers(0, 2)),
        min_size=2,
        max_size=6,
    ),
)
def test_kept_optima_equal_highs_on_random_stages(seed, m, n, delta, bands):
    """A sequence of bands over one random stage, some sharing a side with the one before
    (the case of a kept optimum with that side active): each answer is HiGHS's optimum of
    its own band's LP, largest and smallest x, and meets its rows."""
    rng = np.random.default_rng(seed)
    G0, h0, y0, delta = _stage(rng, m, n, delta)
    w0 = y0[1] + 2.0 * delta * y0[0]
    stages = SimpleNamespace(delta=np.array([delta]))
    backend = passes.LPBackend()
    prev = None
    for start, width, share in bands:
        band = (w0 - start * abs(w0), w0 - start * abs(w0) + width * (1.0 + abs(w0)))
        if prev is not None and share == 1:
            band = (prev[0], band[1])  # the same lower side
        elif prev is not None and share == 2:
            band = (band[0], prev[1])  # the same upper side
        if band[0] > band[1]:
            continue
        prev = band
        G, h = _with_band(G0, h0, delta, band)
        for sign in (-1.0, 1.0):
            got = passes._band_optimum(stages, 0, backend, G, h, band, sign)
            c = np.zeros(n)
            c[1] = sign
            ref = linprog(c, A_ub=G, b_ub=h, bounds=(-LP_BOX, LP_BOX), method="highs")
            if ref.status == 2:
                assert got is None
                continue
            assert got is not None
            assert abs(got[1] - ref.x[1]) <= 1e-9 * (1.0 + abs(ref.x[1])), (got, ref.x, band)
            assert meets_rows(G, h, got, 1e-8)


def test_kept_optimum_is_used_where_the_band_is_inactive():
    """A band that does not touch the stage's largest-x vertex: the second pass returns the
    kept optimum itself (no LP), which is HiGHS's optimum of the new band; a band that cuts
    the vertex off is solved again."""
    G = np.array([[0.0, 1.0], [1.0, 0.0], [-1.0, 0.0], [0.0, -1.0]])  # x <= 2, |u| <= 1, x >= 0
    h = np.array([2.0, 1.0, 1.0, 0.0])
    delta = 0.01
    stages = SimpleNamespace(delta=np.array([delta]))
    backend = passes.LPBackend()
    calls = []

    class Counting:
        name = "auto"

        def solve(self, c, G, h):
            calls.append(1)
            return backend.solve(c, G, h)

    counting = Counting()
    first = passes._band_optimum(stages, 0, counting, *_with_band(G, h, delta, (-5.0, 5.0)),
                                 (-5.0, 5.0), -1.0)  # fmt: skip
    assert first[1] == 2.0 and len(calls) == 1
    band = (-4.0, 4.0)  # narrower, the vertex x = 2 (x + 2Δu <= 2.02) still inside
    again = passes._band_optimum(stages, 0, counting, *_with_band(G, h, delta, band), band, -1.0)
    assert again is first and len(calls) == 1
    band = (-4.0, 1.5)  # the vertex cut off: x <= 1.5 + 0.02
    cut = passes._band_optimum(stages, 0, counting, *_with_band(G, h, delta, band), band, -1.0)
    assert len(calls) == 2
    assert abs(cut[1] - 1.52) <= 1e-12


def test_controllable_sets_with_kept_optima_equal_fresh_ones():
    """The default solve's static stages: the periodic search's sets of its terminal set {v},
    computed after the pass with the free terminal set (optima kept), equal those computed on
    the stages built again (every LP solved) to 1e-12, and HiGHS's sets to 1e-7 relative."""
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)
    _, kept, v = passes.periodic_profile(stages, problem.backend)
    assert len(stages.__dict__["_band_optima"]) > 0
    terminal = (v * (1 - 1e-9), v * (1 + 1e-9))
    fresh = problem.stages(None)  # built again: nothing kept
    assert "_band_optima" not in fresh.__dict__
    again, _ = passes.controllable_sets(fresh, terminal, problem.backend)
    np.testing.assert_allclose(kept, again, rtol=1e-12, atol=1e-12)

    class HiGHS:
        name = "scipy"
        _solver = LPSolver("scipy")

        def solve(self, c, G, h):
            return self._solver.solve(c, G, h).y

    ref, _ = passes.controllable_sets(problem.stages(None), terminal, HiGHS())
    np.testing.assert_allclose(kept, ref, rtol=1e-7, atol=1e-9)
