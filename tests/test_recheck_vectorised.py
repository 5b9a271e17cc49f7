"""The dense re-check's vectorised parts (issue 20) against independent formulations.

* ``result._min_max_1d`` (the best force distribution with one free component, all points at
  once, from the crossings of rising and falling lines) against HiGHS solving each point's LP
  ``min t s.t. a z - t <= b`` (scipy's ``linprog``), on random lines (by hypothesis) and on
  the cases it must hand back to the LP (no falling line, a flat line at the minimum);
* ``result._best_distribution`` (the vectorised one-component points and the LP loop for
  the rest) against HiGHS point by point, on the default solve's own phases at perturbed
  speeds (so that many points violate something and the minimum is positive);
* ``result._dense_dynamics`` (the grid points' dynamics taken from the phase) against the
  phase's dynamics evaluated at every re-check point, and ``Result.verify`` against a
  re-check with every point evaluated.

Tolerances: the LP optimum is unique where the minimum is a V, so values agree to the
solvers' precision (HiGHS's 1e-9 feasibility, relative to rows of size 1 here); the dynamics
at ``s_j + Δ_j`` instead of ``s_{j+1}`` differ by the rounding of s (1e-12 relative is many
times that).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import topp_human as th
from topp_human import result as result_module
from topp_human.solver.assembly import eliminate, end_accelerations
from topp_human.solver.backends import LP_BOX

#: HiGHS's optimum against the vectorised one [-] (rows of unit size, optimum unique).
LP_TOL = 1e-7


def _highs_min_max(a, b, k=1):
    """(z, t) of min t s.t. A z - t <= b, |z|, |t| <= LP_BOX, by HiGHS."""
    A = np.reshape(a, (len(b), k))
    G = np.hstack([A, -np.ones((len(b), 1))])
    c = np.zeros(k + 1)
    c[-1] = 1.0
    res = linprog(c, A_ub=G, b_ub=b, bounds=[(-LP_BOX, LP_BOX)] * (k + 1), method="highs")
    assert res.status == 0, res.message
    return res.x[:k], res.x[-1]


lines = st.lists(
    st.tuples(
        st.floats(-5.0, 5.0).filter(lambda v: abs(v) > 1e-3),
        st.floats(-5.0, 5.0),
    ),
    min_size=2,
    max_size=12,
)


@settings(max_examples=200, deadline=None)
@given(pos=lines, neg=lines)
def test_min_max_1d_equals_highs(pos, neg):
    """Rising and falling lines both present: the minimiser is the V's tip."""
    a = np.array([abs(p) for p, _ in pos] + [-abs(q) for q, _ in neg])
    b = np.array([v for _, v in pos] + [v for _, v in neg])
    z = result_module._min_max_1d(a[None, :], b[None, :])[0]
    assert np.isfinite(z)
    z_ref, t_ref = _highs_min_max(a, b)
    t = float(np.max(a * z - b))
    assert t == pytest.approx(t_ref, abs=LP_TOL)
    # the minimiser is unique at a V: |z - z_ref| is bounded by the value gap over the
    # smallest slope of either side
    slope = min(np.min(a[a > 0]), np.min(-a[a < 0]))
    assert abs(z - z_ref[0]) <= 10.0 * LP_TOL / slope + 1e-9


def test_min_max_1d_hands_back_what_it_cannot_settle():
    a = np.array(
        [
            [1.0, 2.0, 0.5, 1.0],  # no falling line: unbounded below but for the LP box
            [1.0, -1.0, 0.0, 2.0],  # a flat line above the V's tip: the minimum is flat
            [1.0, -1.0, 0.0, 2.0],  # the same with the flat line below the tip: a V
        ]
    )
    b = np.array(
        [
            [0.0, 1.0, 2.0, 3.0],
            [0.0, 0.0, -1.0, 5.0],  # tip at z = 0, value 0; flat line at -b = 1 > 0
            [0.0, 0.0, 1.0, 5.0],  # flat line at -1 < 0
        ]
    )
    z = result_module._min_max_1d(a, b)
    assert np.isnan(z[0]) and np.isnan(z[1])
    assert z[2] == pytest.approx(0.0, abs=1e-15)


@functools.cache
def _default():
    return th.solve(grid_tolerance=None, explain=False)


@pytest.mark.parametrize("factor", [0.9, 1.0, 1.08])
def test_best_distribution_equals_highs_point_by_point(factor):
    """Every phase of the default solve at its grid points, ṡ² scaled by ``factor``: the
    largest relative violation of each family at the best distribution, against HiGHS's
    optimum (unique at one free component; the largest over the families, the LP's value,
    unique at any number)."""
    r = _default()
    ctx = r._ctx
    stages, prof = ctx["stages"], ctx["profile"]
    constraints = [c for c in ctx["constraints"] if c.physical]
    u_start, _ = end_accelerations(prof)
    first, positive = 0, 0
    for ph in stages.phases:
        n = ph.s.size - 1
        u = u_start[first : first + n]
        x = factor * np.asarray(prof.x[first : first + n], dtype=float)
        sel = np.arange(n)
        dyn, elim = result_module._dyn_at(ph.dyn, sel), result_module._elim_at(ph.elim, sel)
        k = elim.Nz.shape[2]
        first += n
        if k == 0:
            continue
        got = result_module._best_distribution(dyn, elim, constraints, u, x)
        parts = [c.rows(dyn, x) for c in constraints]
        wp = elim.w(u, x)
        for i in range(n):
            A = np.vstack([p.Cw[i] @ elim.Nz[i] / p.scale[:, None] for p in parts])
            b = np.concatenate(
                [(p.d[i] - p.Cx[i] * x[i] - p.Cw[i] @ wp[i]) / p.scale for p in parts]
            )
            z, t = _highs_min_max(A, b, k)
            viol = np.maximum(A @ z - b, 0.0)
            worst = max(float(got[c.family][i]) for c in constraints)
            assert worst == pytest.approx(max(t, 0.0), abs=LP_TOL)
            positive += t > 1e-6
            if k == 1:
                at = 0
                for c, p in zip(constraints, parts, strict=True):
                    m = len(p.names)
                    mine = float(got[c.family][i])
                    ref = float(viol[at : at + m].max(initial=0.0))
                    assert mine == pytest.approx(ref, abs=10 * LP_TOL), (c.family, i)
                    at += m
    if factor > 1.0:
        assert positive > 0  # the premise: some points have no admissible distribution


def test_dense_dynamics_equals_every_point_evaluated():
    r = _default()
    ctx = r._ctx
    stages, model = ctx["stages"], ctx["model"]
    theta = np.linspace(0.0, 1.0, 4)
    first = 0
    for ph in stages.phases:
        idx = np.arange(first, first + ph.s.size - 1)
        d = stages.delta[idx]
        ss = (stages.s[idx][:, None] + theta[None, :] * d[:, None]).ravel()
        dyn, elim = result_module._dense_dynamics(ph, model, r.path, ss, idx - first, theta.size)
        ref = ph.dynamics(model, r.path, ss)
        ref_elim = eliminate(ref)
        for f in result_module._PER_POINT:
            np.testing.assert_allclose(
                getattr(dyn, f), getattr(ref, f), rtol=1e-12, atol=1e-12, err_msg=f
            )
        for f in ("Wu", "Wx", "Wc"):
            np.testing.assert_allclose(getattr(elim, f), getattr(ref_elim, f), rtol=1e-10,
                                       atol=1e-9, err_msg=f)  # fmt: skip
        # the null space (its basis is not unique): the same projector
        P = np.einsum("njk,nik->nji", elim.Nz, elim.Nz)
        P_ref = np.einsum("njk,nik->nji", ref_elim.Nz, ref_elim.Nz)
        np.testing.assert_allclose(P, P_ref, atol=1e-10)
        first += ph.s.size - 1


def test_verify_equals_a_recheck_with_every_point_evaluated(monkeypatch):
    """``Result.verify`` with the grid points' dynamics taken from the phases against the
    same re-check evaluating the dynamics at every point (the previous code path)."""
    r = _default()
    fast = r.verify()

    def every_point(ph, model, path, ss, j0, n_theta):
        dyn = ph.dynamics(model, path, ss)
        return dyn, eliminate(dyn)

    monkeypatch.setattr(result_module, "_dense_dynamics", every_point)
    slow = r.verify()
    assert fast.keys() == slow.keys()
    for key in fast:
        assert fast[key] == pytest.approx(slow[key], rel=1e-9, abs=1e-13), key
