"""The dense re-check takes the LP back end's own optimum where its force distribution
certifies the point (``result._best_distribution``, issue 20).

At a re-check point with free contact-force components z, the LP is ``min t`` subject to
``A z - t <= b``; what the re-check reports is ``max(A z - b, 0)`` row by row. Where the back
end's unconfirmed z has ``A z <= b`` (in floating point), z is a distribution under which no
row is violated, so every reported value is exactly 0 whatever the LP's true optimum: no
confirmation can change it. Elsewhere the LP is solved confirmed, as before.

Oracles: the confirmed path (the back end's unconfirmed optimum switched off, so every LP is
solved as before the change, with HiGHS confirming DAQP's degenerate vertices) on an
isometric solve of 1600 stages, where DAQP's optimum misses the row of t on many points;
HiGHS (scipy's ``linprog``) on small LPs with a known optimum.

Tolerances: the certified points report exactly 0 and HiGHS's points meet their rows to its
feasibility tolerance (1e-9 on rows of unit size, scaled here by the rows' ``scale``), so the
two re-checks agree to 1e-9 in each family's largest relative violation.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy.optimize import linprog

import topp_human as th
from topp_human import result as result_module
from topp_human.solver import backends
from topp_human.solver.assembly import end_accelerations
from topp_human.solver.backends import LP_BOX, LPSolver
from topp_human.solver.passes import LPBackend

#: The two re-checks' agreement [-]: HiGHS's feasibility tolerance on rows of unit size.
RECHECK_TOL = 1e-9


def _lp(n):
    """A bounded LP in n variables with a unique optimum: min -sum(y) s.t. y_i <= i + 1 and
    sum(y) <= n (n + 1) / 2 + 1 (inactive), y >= -5."""
    c = -np.ones(n)
    G = np.vstack([np.eye(n), np.ones((1, n)), -np.eye(n)])
    h = np.concatenate([np.arange(1.0, n + 1), [n * (n + 1) / 2 + 1], np.full(n, 5.0)])
    return c, G, h


@pytest.mark.parametrize("name", ["auto", "scipy", "clarabel"])
@pytest.mark.parametrize("n", [2, 3, 5])
def test_unconfirmed_is_the_back_ends_optimum(name, n):
    c, G, h = _lp(n)
    ref = linprog(c, A_ub=G, b_ub=h, bounds=[(-LP_BOX, LP_BOX)] * n, method="highs")
    assert ref.status == 0
    y = LPSolver(name).unconfirmed(c, G.copy(), h)
    assert y is not None and not y.flags.writeable
    np.testing.assert_allclose(y, ref.x, atol=1e-6)  # clarabel's interior point: 1e-6


@pytest.mark.parametrize("name", ["auto", "scipy"])
def test_unconfirmed_is_none_on_an_infeasible_lp(name):
    # y0 + y1 + y2 <= -1 and y0 + y1 + y2 >= 1
    G = np.array([[1.0, 1.0, 1.0], [-1.0, -1.0, -1.0]])
    h = np.array([-1.0, -1.0])
    assert LPSolver(name).unconfirmed(np.zeros(3), G, h) is None


@functools.cache
def _fine_isometric():
    """The paper's isometric limits on one grid of 1600 stages: DAQP's optimum misses the row
    of t (by about 1e-6, relative) on many of the re-check's LPs."""
    return th.solve(grid_tolerance=None, torque_limits="isometric", n_grid=1600, explain=False)


def _counted(monkeypatch):
    """Count the confirmed LPs of the re-check and HiGHS's runs among them."""
    calls = {"confirmed": 0, "highs": 0}
    solve, run = LPBackend.solve, backends._run

    def counted_solve(self, c, G, h):
        calls["confirmed"] += 1
        return solve(self, c, G, h)

    def counted_run(backend, c, G, h):
        calls["highs"] += backend.name == "scipy"
        return run(backend, c, G, h)

    monkeypatch.setattr(LPBackend, "solve", counted_solve)
    monkeypatch.setattr(backends, "_run", counted_run)
    return calls


def test_certified_points_need_no_confirmation_and_report_what_the_confirmed_lp_does(
    monkeypatch,
):
    r = _fine_isometric()
    r.verify()  # the dense dynamics, kept on the phases, out of the counts
    with monkeypatch.context() as m:
        calls = _counted(m)
        fast = r.verify()
        fast_calls = dict(calls)
    with monkeypatch.context() as m:
        m.setattr(LPBackend, "unconfirmed", lambda self, c, G, h: None)
        calls = _counted(m)
        slow = r.verify()
        slow_calls = dict(calls)
    # the premise: before, DAQP's degenerate vertices went to HiGHS
    assert slow_calls["highs"] > 50, slow_calls
    assert fast_calls["highs"] == 0, fast_calls
    assert fast_calls["confirmed"] < slow_calls["confirmed"]
    assert fast.keys() == slow.keys()
    for key in fast:
        assert fast[key] == pytest.approx(slow[key], abs=RECHECK_TOL), key


@functools.cache
def _default():
    return th.solve(grid_tolerance=None, explain=False)


def _double_support_points(factor):
    """The default solve's first double-support phase at its grid points, ṡ² scaled by
    ``factor``: (dyn, elim, constraints, u, x)."""
    r = _default()
    ctx = r._ctx
    stages, prof = ctx["stages"], ctx["profile"]
    constraints = [c for c in ctx["constraints"] if c.physical]
    ph = stages.phases[0]
    assert ph.elim.Nz.shape[2] > 0  # double support: free force components
    n = ph.s.size - 1
    sel = np.arange(n)
    u = end_accelerations(prof)[0][:n]
    x = factor * np.asarray(prof.x[:n], dtype=float)
    return (result_module._dyn_at(ph.dyn, sel), result_module._elim_at(ph.elim, sel),
            constraints, u, x)  # fmt: skip


@pytest.mark.parametrize("factor", [0.9, 1.08])
def test_a_distribution_that_misses_a_row_is_confirmed(monkeypatch, factor):
    """An unconfirmed z outside some row certifies nothing: that point's LP is solved
    confirmed, and the re-check reports what it reports with no unconfirmed optimum."""
    args = _double_support_points(factor)
    with monkeypatch.context() as m:
        m.setattr(LPBackend, "unconfirmed", lambda self, c, G, h: None)
        ref = result_module._best_distribution(*args)

    def outside(self, c, G, h):
        """A z far along the z-slope of the first row that has one: outside that row."""
        k = G.shape[1] - 1
        j = int(np.flatnonzero(np.abs(G[:, :k]).sum(axis=1) > 0)[0])
        y = np.zeros(k + 1)
        y[:k] = 1e3 * (1.0 + abs(h[j])) * G[j, :k] / (G[j, :k] @ G[j, :k])
        assert G[j, :k] @ y[:k] > h[j]
        return y

    with monkeypatch.context() as m:
        m.setattr(LPBackend, "unconfirmed", outside)
        calls = _counted(m)
        got = result_module._best_distribution(*args)
    assert calls["confirmed"] == args[3].size  # every point's LP, confirmed
    assert got.keys() == ref.keys()
    for f in ref:
        np.testing.assert_array_equal(got[f], ref[f])
    if factor > 1.0:  # the premise: some points have no admissible distribution
        assert max(float(v.max()) for v in ref.values()) > 1e-6
