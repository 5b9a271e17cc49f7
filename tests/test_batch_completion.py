"""A full forward pass's stage solutions completed all at once (issue 20).

A full pass takes its steps as the periodic search does (a polygon's u alone), then the
stage solutions (d, and the free components) of all those steps at once
(``passes._polygon_ys``), where before each step was completed as it was taken
(``passes._polygon_y``). Oracles:

* the stage-by-stage completion ``_polygon_y``, at points of every projected stage of the
  default solve's stages: vertices of the stage's polygon, points inside it, on its edges and
  outside it (where the polygons do not settle d and the stage goes to its LP). The batch
  must give the same arrays, bit for bit (the same floating-point operations, element by
  element), and None where the stage-by-stage completion does;
* the pass stepped by ``passes._forward_step`` one stage at a time (each step completed as
  it is taken), bit for bit, also where a stage's polygons do not settle its solution and
  the full pass must take the stage LP's step there and run on from it.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topp_human.solver import passes
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem


@pytest.fixture(scope="module")
def projected():
    """The default solve's static stages (100), their polygons and controllable sets."""
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)
    K, fail = passes.controllable_sets(stages, (0.0, passes.X_CAP), problem.backend)
    assert fail is None
    polys = passes._polygons(stages, problem.backend)
    idx = [i for i, p in enumerate(polys) if p is not None]
    # both kinds of projected stage: no free component (flat foot), one per end (on the toe)
    assert {polys[i].k for i in idx} == {0, 1}
    return stages, K, polys, idx


def _same(a, b):
    """Both None, or the same float64 arrays bit for bit (signed zeros included)."""
    if a is None or b is None:
        return a is None and b is None
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def _points(poly, rng):
    """(u, x) points of a stage polygon: its vertices, its edges' midpoints, random points
    inside, and points outside it (beyond a vertex, away from the centroid)."""
    u, x = np.array(poly.u), np.array(poly.x)
    cu, cx = u.mean(), x.mean()
    pts = list(zip(u, x, strict=True))
    pts += [(0.5 * (u[j] + u[j - 1]), 0.5 * (x[j] + x[j - 1])) for j in range(u.size)]
    for _ in range(4):
        w = rng.dirichlet(np.ones(u.size))
        pts.append((float(w @ u), float(w @ x)))
    for j in range(0, u.size, 2):
        pts.append((u[j] + 0.3 * (u[j] - cu), x[j] + 0.3 * (x[j] - cx)))
    return [(float(a), float(b)) for a, b in pts]


def test_batch_equals_the_stage_by_stage_completion(projected):
    """Every projected stage, at its polygon's vertices, edge midpoints, inner and outer
    points, all stages in one batch: the arrays of ``_polygon_y``, bit for bit, and None
    where it gives None; both kinds of stage, where their end polygons settle d and where
    they do not, are met."""
    stages, _, polys, idx = projected
    rng = np.random.default_rng(11)
    todo = [(i, u, x) for i in idx for u, x in _points(polys[i], rng)]
    got = passes._polygon_ys(
        stages, polys, [t[0] for t in todo], [t[1] for t in todo], [t[2] for t in todo]
    )
    kinds = set()
    for (i, u, x), y in zip(todo, got, strict=True):
        want = passes._polygon_y(stages, i, polys[i], u, x)
        assert _same(y, want), (i, u, x, y, want)
        kinds.add((polys[i].k, polys[i].d_range(u, x) is None, want is None))
    # d settled by the end polygons, both kinds; not settled: d from the rows (no free
    # component), or no y (one free component: the caller's LP), which is also the answer
    # where d is settled but a free component's interval is empty
    assert kinds == {
        (0, False, False), (0, True, False), (1, False, False), (1, False, True), (1, True, True)
    }  # fmt: skip
    assert all(y is None or not y.flags.writeable for y in got)


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_batch_equals_the_stage_by_stage_completion_anywhere(projected, data):
    """Any subset of the projected stages, in any order, each at a point drawn in a box
    around its polygon (inside, on the boundary to rounding, or outside): the batch gives
    each stage what ``_polygon_y`` gives it alone."""
    stages, _, polys, idx = projected
    chosen = data.draw(st.lists(st.sampled_from(idx), min_size=1, max_size=12))
    us, xs = [], []
    for i in chosen:
        u, x = np.array(polys[i].u), np.array(polys[i].x)
        pad_u, pad_x = 0.2 * (np.ptp(u) + 1e-9), 0.2 * (np.ptp(x) + 1e-9)
        unit = st.floats(0.0, 1.0)
        us.append(float(u.min() - pad_u + data.draw(unit) * (np.ptp(u) + 2 * pad_u)))
        xs.append(float(x.min() - pad_x + data.draw(unit) * (np.ptp(x) + 2 * pad_x)))
    got = passes._polygon_ys(stages, polys, chosen, us, xs)
    for i, u, x, y in zip(chosen, us, xs, got, strict=True):
        assert _same(y, passes._polygon_y(stages, i, polys[i], u, x)), (i, u, x)


def _stepwise(stages, x0, K, backend, smallest):
    """The pass stepped by ``_forward_step`` stage by stage (each step completed as taken),
    with the forward pass's clamping: (x, u, ys)."""
    x, xs, us, ys = float(x0), [float(x0)], [], []
    for i in range(len(stages.G)):
        u, y = passes._forward_step(stages, i, x, K[i + 1], backend, smallest)
        us.append(u)
        ys.append(y)
        x = min(max(x + 2.0 * stages.delta[i] * u, K[i + 1, 0]), K[i + 1, 1])
        xs.append(x)
    return xs, us, ys


def _assert_same_pass(prof, ref):
    xs, us, ys = ref
    assert np.asarray(prof.x).tobytes() == np.asarray(xs).tobytes()
    assert np.asarray(prof.u).tobytes() == np.asarray(us, dtype=float).tobytes()
    for a, b in zip(prof.y, ys, strict=True):
        assert _same(a, b)


@pytest.mark.parametrize("smallest", [False, True])
def test_full_pass_after_search_passes_equals_the_stepwise_pass(smallest):
    """Search passes (u alone) from starts across K_0, then full passes from the same starts
    (completed in one batch) and from others (fresh steps, also completed in one batch):
    each equals the pass stepped and completed stage by stage, bit for bit."""
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)  # its own memo of steps
    backend = passes.LPBackend()
    K, _ = passes.controllable_sets(stages, (0.0, passes.X_CAP), backend)
    lo, hi = K[0]
    starts = np.linspace(lo, hi, 6)[1:-1]
    for x0 in starts[::2]:
        passes._walk(stages, x0, K, backend, smallest, False)
    for x0 in starts:
        prof = passes.forward_pass(stages, x0, K, backend, smallest)
        _assert_same_pass(prof, _stepwise(stages, x0, K, backend, smallest))


def test_a_stage_the_polygons_do_not_settle_takes_its_lp_and_the_pass_runs_on(monkeypatch):
    """Where a stage's solution cannot be recovered from its polygons, the full step there is
    the stage LP's (its u may differ from the polygon's): the batch's pass then runs on from
    that stage as the stepwise pass does. Made to happen by a completion that refuses three
    chosen stages (one flat-foot stage, two on the toe), in the batch and stage by stage
    alike; the pass must equal the stepwise pass bit for bit, and the refused stages' y must
    be their LP's."""
    problem = build_problem(None, SolveOptions(grid_tolerance=None), 100)
    stages = problem.stages(None)
    backend = passes.LPBackend()
    K, _ = passes.controllable_sets(stages, (0.0, passes.X_CAP), backend)
    polys = passes._polygons(stages, backend)
    flat = [i for i, p in enumerate(polys) if p is not None and p.k == 0]
    toe = [i for i, p in enumerate(polys) if p is not None and p.k == 1]
    refused = {flat[len(flat) // 2], toe[1], toe[-3]}

    scalar, batch = passes._polygon_y, passes._polygon_ys

    def refusing_y(stages_, i, poly, u, x):
        return None if i in refused else scalar(stages_, i, poly, u, x)

    def refusing_ys(stages_, polys_, idx, us, xs):
        out = batch(stages_, polys_, idx, us, xs)
        return [None if i in refused else y for i, y in zip(idx, out, strict=True)]

    monkeypatch.setattr(passes, "_polygon_y", refusing_y)
    monkeypatch.setattr(passes, "_polygon_ys", refusing_ys)
    x0 = 0.5 * (K[0, 0] + K[0, 1])
    passes._walk(stages, x0, K, backend, False, False)  # the search's steps, u alone
    lp_step, lp_calls = passes._lp_step, []

    def counted_lp_step(stages_, i, *args):
        lp_calls.append(i)
        return lp_step(stages_, i, *args)

    monkeypatch.setattr(passes, "_lp_step", counted_lp_step)
    prof = passes.forward_pass(stages, x0, K, backend)
    monkeypatch.setattr(passes, "_lp_step", lp_step)
    assert min(refused) in lp_calls  # the pass ran on from the first refused stage
    fresh = problem.stages(None)  # no memo: every step solved anew, stage by stage
    ref = _stepwise(fresh, x0, K, backend, False)
    _assert_same_pass(prof, ref)
    for i in refused:  # the LP's solution: [u, x, ...] with more entries than (u, x)
        lp = passes._lp_step(stages, i, prof.x[i], K[i + 1], backend, False)
        assert _same(prof.y[i], lp[1])


def _bits(value):
    """A result field as bytes (arrays and mappings of arrays, floats, tuples of floats)."""
    if isinstance(value, dict) or hasattr(value, "items"):
        return b"".join(k.encode() + _bits(v) for k, v in sorted(value.items()))
    if isinstance(value, (tuple, list)):
        return b"".join(_bits(v) for v in value)
    if isinstance(value, str):
        return value.encode()
    return np.asarray(value, dtype=float).tobytes()


@pytest.mark.parametrize(
    "kw",
    [
        {},  # the default verified solve: 100 stages, the check on 203
        {"subject": ("female", "55-65"), "step_length": 0.6},
        {"grid_tolerance": None, "n_grid": 400},
    ],
    ids=["default", "female 55-65", "400 stages"],
)
def test_solves_are_the_same_with_each_step_completed_as_taken(monkeypatch, kw):
    """Whole solves with the batch (``BATCH_COMPLETION``, the default) and with every step
    completed as it is taken (the code before the batch): the same speed, step time, ṡ, s̈,
    torques, contact forces, ZMP and grid-error speeds, bit for bit."""
    import topp_human as th

    kw = dict(kw)
    if "subject" in kw:
        sex, age = kw.pop("subject")
        kw["subject"] = th.Subject(sex=sex, age_group=age)
    fields = ("average_speed", "step_time", "sdot", "sddot", "torques", "contact_forces", "zmp")
    assert passes.BATCH_COMPLETION is True
    batch_ys, calls = passes._polygon_ys, []

    def counted(*args):
        calls.append(len(args[2]))
        return batch_ys(*args)

    monkeypatch.setattr(passes, "_polygon_ys", counted)
    batch = th.solve(explain=False, **kw)
    assert calls and sum(calls) > 100  # the batch completed the full passes' steps
    monkeypatch.setattr(passes, "BATCH_COMPLETION", False)
    calls.clear()
    each = th.solve(explain=False, **kw)
    assert not calls
    for name in fields:
        assert _bits(getattr(batch, name)) == _bits(getattr(each, name)), name
    assert batch.grid_speeds == each.grid_speeds
