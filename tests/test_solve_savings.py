"""Solve-level savings of issue 20: a grid-error check builds no Result it does not return.

The default solve's check on 2 m + 1 stages per phase is used for its speed alone unless it
becomes the result (its estimate above the tolerance). Its speed is taken from the fixed
point's step (:class:`~topp_human.solver.strategies.PendingStep`) without the tangent stages,
the continuous s̈ and the dense re-check that only a Result needs.

Oracles:

* the speed, step time, grid and ṡ of the pending step equal, bit for bit, those of the
  Result that :func:`~topp_human.result.build_result` (its own arithmetic) builds from the
  same step once finished, for each kind of solve (the restriction climb, the tangent
  iteration, a model without velocity dependence, a stride);
* a finished restriction step's Result is built on the stages linearised at the step's own
  ṡ² (assembled here from that reference), not on the climb's restricted ones;
* counted calls: a default solve builds one Result; a refined one builds one per grid it
  moves to, and returns a result that passes its own re-check;
* a check that becomes the result and fails its re-check ends the refinement at the result
  before it, flagged, without raising.
"""

from __future__ import annotations

import numpy as np
import pytest

import topp_human as th
from topp_human import api
from topp_human import result as result_module
from topp_human.api import solve_options
from topp_human.errors import VerificationError
from topp_human.solver import strategies
from topp_human.solver.fixed_point import per_phase, relative_violations
from topp_human.solver.grid import check_grid, grid_error
from topp_human.solver.strategies import fixed_point_step

#: Solves of every kind that reach the Result: keyword arguments of SolveOptions.
KINDS = {
    "restriction": {},
    "tangent": {"fixed_point": "tangent"},
    "isometric (no fixed point)": {"torque_limits": "isometric"},
    "stride": {"stride": True},
}


@pytest.fixture(scope="module", params=list(KINDS))
def coarse_and_check(request):
    """(options, coarse Result, pending check step, its finished Result)."""
    options = th.SolveOptions(grid_tolerance=None, explain=False, **KINDS[request.param])
    coarse = solve_options(None, options)
    finer = check_grid(coarse.path, coarse.settings["n_grid"])
    pending = fixed_point_step(None, options, finer, warm=coarse)
    sol = pending.finish()
    built = result_module.build_result(
        subject=sol.subject, path=sol.path, model=sol.model, stages=sol.stages,
        profile=sol.profile, controllable=sol.controllable, constraints=sol.constraints,
        iterations=sol.iterations, solve_time=sol.elapsed, settings=sol.settings,
        timings=sol.timings, steps=sol.steps,
    )  # fmt: skip
    return options, coarse, pending, built


def test_pending_speed_is_the_results_to_the_last_bit(coarse_and_check):
    _, _, pending, built = coarse_and_check
    assert pending.average_speed == built.average_speed
    assert pending.step_time == built.step_time
    np.testing.assert_array_equal(pending.s, built.s)
    np.testing.assert_array_equal(pending.sdot, built.sdot)


def test_finished_stages_are_the_tangents_at_the_step(coarse_and_check):
    """A restriction step's Result is built on the stages with every velocity-dependent row
    linearised at the step's own ṡ² (a reference of grid values: the tangent iteration's
    kind), not on the climb's last stages (inner lines over windows, which differ); the
    other solves' Results on the stages that gave their profile."""
    options, _, pending, built = coarse_and_check
    stages = built._ctx["stages"]
    if not pending.retangent:
        assert options.fixed_point == "tangent" or options.torque_limits == "isometric"
        assert stages is pending.stages
        return
    assert options.fixed_point == "restriction"
    problem = pending.problem
    x = np.asarray(pending.profile.x, dtype=float)
    tangents = problem.stages(per_phase(problem.prepared, x))
    assert len(stages.G) == len(tangents.G) == len(pending.stages.G)
    for G, h, G_t, h_t in zip(stages.G, stages.h, tangents.G, tangents.h, strict=True):
        np.testing.assert_array_equal(G, G_t)
        np.testing.assert_array_equal(h, h_t)
    differs = [
        G.shape != G_c.shape or not (np.array_equal(G, G_c) and np.array_equal(h, h_c))
        for G, h, G_c, h_c in zip(stages.G, stages.h, pending.stages.G, pending.stages.h,
                                  strict=True)
    ]  # fmt: skip
    assert any(differs)


def test_a_default_solve_builds_one_result(monkeypatch):
    counts = {"build": 0, "continuous": 0}
    build, continuous = api.build_result, strategies.continuous_accelerations

    def counted_build(**kw):
        counts["build"] += 1
        return build(**kw)

    def counted_continuous(*args):
        counts["continuous"] += 1
        return continuous(*args)

    monkeypatch.setattr(api, "build_result", counted_build)
    monkeypatch.setattr(strategies, "continuous_accelerations", counted_continuous)
    result = th.solve()
    assert result.grid_converged is True
    assert len(result.grid_speeds) == 2  # the check was solved ...
    assert counts == {"build": 1, "continuous": 1}  # ... but not built
    report = result.verify()
    assert max(v for k, v in report.items() if k.endswith("_grid")) <= 1e-6


def test_a_refined_solve_builds_the_result_it_moves_to(monkeypatch):
    """The flat rear toe with Anderson's means and isometric limits needs the check grid (its
    estimate on 100 stages is above 1e-3): the check becomes the result, built and verified."""
    counts = {"build": 0}
    build = api.build_result

    def counted_build(**kw):
        counts["build"] += 1
        return build(**kw)

    monkeypatch.setattr(api, "build_result", counted_build)
    subject = th.Subject(strength_calibration="none")
    result = th.solve(subject, torque_limits="isometric", rear_toe="flat", explain=False)
    grids = [n for n, _ in result.grid_speeds]
    assert len(grids) >= 3 and (len(result.s) - 1) == grids[-2]  # moved to the first check
    assert counts["build"] == len(grids) - 1  # the first grid and each check moved to
    assert result.grid_converged is True
    report = result.verify()
    assert all(v <= 1e-6 for k, v in report.items() if k.endswith("_grid"))


def test_a_check_that_fails_its_recheck_ends_the_refinement(monkeypatch):
    """The same refined case, with the promoted check's Result failing its re-check: the
    result is the first grid's, with the estimate its check gave, flagged as not converged."""
    calls = {"n": 0}
    build = api.build_result

    def failing_second(**kw):
        calls["n"] += 1
        if calls["n"] == 2:
            raise VerificationError("the solution fails its own re-check (by the test)")
        return build(**kw)

    monkeypatch.setattr(api, "build_result", failing_second)
    subject = th.Subject(strength_calibration="none")
    result = th.solve(subject, torque_limits="isometric", rear_toe="flat", explain=False)
    assert calls["n"] == 2
    assert result.settings["n_grid"] == 100
    assert result.grid_converged is False
    assert "failed (VerificationError)" in result.settings["grid_status"]
    (n0, v0), (n1, v1) = result.grid_speeds
    assert result.grid_error == grid_error(v0, v1, ratio=n1 / n0)
    assert result.grid_error > 1e-3


@pytest.mark.parametrize("factor", [1.0, 1.1])
def test_relative_violations_equal_the_method_bit_for_bit(factor):
    """The climb's grid check builds each family's rows once for both unknowns at a grid
    point (the stage before and after): the same values as the family's own
    ``relative_violation`` called once per unknown, to the last bit, at the solve's speeds
    and above them (where rows are violated)."""
    r = th.solve(grid_tolerance=None, explain=False)
    ctx = r._ctx
    stages = ctx["stages"]
    rng = np.random.default_rng(3)
    checked = 0
    for ph in stages.phases:
        n = ph.s.size
        sdot = factor * rng.uniform(0.8, 1.2, n) * r.sdot[:n]
        ws = [rng.normal(0.0, 50.0, (n, ph.elim.Wc.shape[1])) + ph.elim.Wc for _ in range(2)]
        for c in ctx["constraints"]:
            fast = relative_violations(c, ph.dyn, ws, sdot)
            for w, v in zip(ws, fast, strict=True):
                np.testing.assert_array_equal(v, c.relative_violation(ph.dyn, w, sdot))
                checked += int(np.count_nonzero(v))
    assert checked > 0  # some rows are violated: the comparison is not of zeros only
