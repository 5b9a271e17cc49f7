"""The periodic search's passes (issue 20): fewer passes, the same boundary value and profile.

:func:`~topp_human.solver.passes.periodic_profile` finds the largest v with e(v) >= v, e(v)
the end of the greedy pass from x_0 = v inside the free terminal set's controllable sets K.
Its first step after the pass from the top of K_0 is a pass from w = e(K_0 max): e grows with
v, so e(w) <= w, with equality (w the root) where e is constant on [w, K_0 max]. The final
profile is the greedy pass inside K when all its states lie in the terminal set's sets K_v
(then it is the pass inside K_v), the pass inside K_v otherwise.

Oracles:

* the boundary value against an independent bisection on e(v) - v with plain forward passes
  (to 1e-12 relative; the search stops at rtol = 1e-10), on the default subject's static
  stages, where e is constant near the root, with and without a guess of v;
* an analytic periodic step where e is not constant: s̈ <= a - b ṡ² (a drag-like bound) and
  s̈ >= -c, whose periodic optimum is the fixed point ṡ² = a / b of the free-running
  profile, constant over the step;
* the final profile against the greedy pass inside K_v, bit for bit, on the default stages
  (the pass inside K taken) and on a box where reaching the terminal set needs a braking arc
  that K does not see (the pass inside K_v taken);
* counted passes: 3 search passes where e is constant near the root (5 before).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_engine import constant_row_stages

from topp_human.solver import passes
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem


@pytest.fixture(scope="module")
def static_stages():
    """The default subject's static stages (100 stages) and their free controllable sets."""
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)
    K, fail = passes.controllable_sets(stages, (0.0, passes.X_CAP), problem.backend)
    assert fail is None
    return stages, K, problem.backend


def _end(stages, v, K, backend):
    """e(v): the end state of the greedy pass from v inside K (a full pass)."""
    return passes.forward_pass(stages, v, K, backend).x[-1]


def _bisected_root(stages, K, backend, lo, hi, rtol=1e-12):
    """The root of e(v) - v between lo (e >= v) and hi (e < v), by bisection."""
    assert _end(stages, lo, K, backend) >= lo and _end(stages, hi, K, backend) < hi
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if _end(stages, mid, K, backend) >= mid:
            lo = mid
        else:
            hi = mid
    return lo


class _Counting:
    """Counts the search passes (``_walk`` with ``full=False``) and the full passes."""

    def __init__(self, monkeypatch):
        self.search = self.full = 0
        walk = passes._walk

        def counted(stages, x0, K, backend, smallest, full):
            self.search += not full
            self.full += full
            return walk(stages, x0, K, backend, smallest, full)

        monkeypatch.setattr(passes, "_walk", counted)


@pytest.mark.parametrize("guess", [None, 1.0 + 1e-4, 1.0 - 3e-3])
def test_boundary_value_equals_a_bisection_where_the_end_is_pinned(
    static_stages, guess, monkeypatch
):
    """Default static stages: e(K_0 max) is the root (e is constant above it), found in three
    search passes (the top of K_0, e(K_0 max), the probe just above it that closes the
    bracket), with or without a guess near v, as a bisection over [K_0 min, K_0 max] finds
    it."""
    stages, K, backend = static_stages
    v_ref = _bisected_root(stages, K, backend, K[0, 0], K[0, 1])
    # e is constant around the root: the pass from the top of K_0 ends at it
    assert _end(stages, K[0, 1], K, backend) == pytest.approx(v_ref, rel=1e-12)
    count = _Counting(monkeypatch)
    v_guess = None if guess is None else guess * v_ref
    prof, Kv, v = passes.periodic_profile(stages, backend, v_guess=v_guess, free=(K, None))
    assert v == pytest.approx(v_ref, rel=1e-10)
    assert count.search == 3
    assert prof.x[0] == pytest.approx(v, rel=1e-9) and prof.x[-1] == pytest.approx(v, rel=1e-9)


def test_drag_limited_periodic_step_is_the_free_running_fixed_point(monkeypatch):
    """s̈ <= a - b ṡ² and s̈ >= -c (rows at both ends of each stage): from x_0 = v the greedy
    pass relaxes towards a / b geometrically, so e(v) - v changes sign at v = a / b only and
    e is not constant there (the pass from e(K_0 max) ends below its start: the step narrows
    the bracket from above instead). The periodic optimum is x = a / b at every point; the
    rows are relaxed by ROW_TOL = 1e-9 (relative), hence 1e-8."""
    a, b, c, n = 2.0, 1.0, 3.0, 200
    st = constant_row_stages(np.array([1.0, -1.0]), np.array([b, 0.0]), np.array([a, c]), n)
    backend = passes.LPBackend()
    K, fail = passes.controllable_sets(st, (0.0, passes.X_CAP), backend)
    assert fail is None
    top_end = _end(st, K[0, 1], K, backend)
    assert a / b < top_end < K[0, 1]
    assert _end(st, top_end, K, backend) < top_end * (1 - 1e-3)  # e is not constant there
    count = _Counting(monkeypatch)
    prof, _, v = passes.periodic_profile(st, backend)
    assert v == pytest.approx(a / b, rel=1e-8)
    np.testing.assert_allclose(prof.x, a / b, rtol=1e-8)
    # false position, not bisection (which takes 36 passes to 1e-10 on [0, K_0 max]): the
    # pass from e(K_0 max) costs one pass here (8 before it)
    assert count.search <= 9


def test_final_profile_is_the_pass_inside_the_terminal_sets(static_stages, monkeypatch):
    """On the default static stages the greedy pass inside K from the periodic v ends at v and
    lies in K_v (so it is the one returned, one full pass) and equals the pass inside K_v,
    bit for bit."""
    stages, K, backend = static_stages
    _, _, v = passes.periodic_profile(stages, backend, free=(K, None))
    terminal = (v * (1 - 1e-9), v * (1 + 1e-9))
    Kv, fail = passes.controllable_sets(stages, terminal, backend)
    assert fail is None
    x0 = min(max(v, Kv[0, 0]), Kv[0, 1])
    free_pass = passes.forward_pass(stages, x0, K, backend)
    assert terminal[0] <= free_pass.x[-1] <= terminal[1]
    assert np.all(Kv[:, 0] <= free_pass.x) and np.all(free_pass.x <= Kv[:, 1])
    # the pass inside K_v on a copy of the stages without the memo of steps: solved afresh
    fresh = dataclasses.replace(stages)  # a new object: its own (empty) caches
    assert not any(k.startswith("_") for k in vars(fresh))
    ref = passes.forward_pass(fresh, x0, Kv, backend)
    count = _Counting(monkeypatch)
    got = passes._periodic_pass(stages, x0, K, Kv, terminal, backend, free_pass.x[-1])
    assert count.full == 1
    np.testing.assert_array_equal(got.x, ref.x)
    np.testing.assert_array_equal(got.u, ref.u)
    for y_got, y_ref in zip(got.y, ref.y, strict=True):
        np.testing.assert_array_equal(y_got, y_ref)


def test_final_profile_brakes_where_the_free_sets_do_not():
    """|s̈| <= 1, from x_0 = 1 to the terminal set {1} (ṡ² = x, x' = 2 s̈): the greedy pass
    inside K accelerates all the way and ends at x = 3 (outside K_v), so the pass inside K_v
    is taken, whatever end state the caller passes: accelerate to x = 2 at s = 1/2, then
    brake to 1 (u = +1, then -1; the switch at a grid point, so exact up to ROW_TOL)."""
    n = 100
    st = constant_row_stages(
        np.array([1.0, -1.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, 4.0]), n
    )
    backend = passes.LPBackend()
    K, _ = passes.controllable_sets(st, (0.0, passes.X_CAP), backend)
    terminal = (1.0 - 1e-9, 1.0 + 1e-9)
    Kv, fail = passes.controllable_sets(st, terminal, backend)
    assert fail is None
    free_pass = passes.forward_pass(st, 1.0, K, backend)
    assert free_pass.x[-1] == pytest.approx(3.0, rel=1e-8)  # outside K_v: not taken
    ref = passes.forward_pass(dataclasses.replace(st), 1.0, Kv, backend)
    for end_state in (free_pass.x[-1], None, 1.0):  # the search's end, unknown, a wrong one
        got = passes._periodic_pass(st, 1.0, K, Kv, terminal, backend, end_state)
        np.testing.assert_array_equal(got.x, ref.x)
        np.testing.assert_array_equal(got.u, ref.u)
    assert got.x[-1] == pytest.approx(1.0, rel=1e-8)
    assert got.x[n // 2] == pytest.approx(2.0, rel=1e-8)
    np.testing.assert_allclose(got.u[: n // 2], 1.0, rtol=1e-7)
    np.testing.assert_allclose(got.u[n // 2 + 1 :], -1.0, rtol=1e-7)  # stage n/2 meets K_v


def test_illinois_probes_a_narrow_bracket_instead_of_bisecting():
    """A bracket narrower than 1e-3 whose good end is the root (f(good) = 0, f = e - v with a
    constant end state e, as where the pass from e(K_0 max) settles the search): one probe
    just above the good end closes it. Before, the first step's bisection for narrow brackets
    overrode the probe, and the search bisected to 1e-10 (25 passes on the prosthesis stride's
    stages)."""
    calls = []
    e = 3.3498473926469927

    def f(v):
        calls.append(v)
        return e - v

    root = passes._illinois(f, e, 0.0, 3.353140120955425, f(3.353140120955425), 1e-10, 100)
    assert root == e
    assert len(calls) == 2  # the bad end given, then the probe
    assert f(root) >= 0.0
