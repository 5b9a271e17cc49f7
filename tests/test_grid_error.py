"""The speed's grid error (issue 22): ``Result.grid_error`` against an 8N solve.

Oracle: the same step solved on eight times the stages of the returned result (``n_grid =
8 N``, no estimate), taken as the grid-converged speed. Nothing here stores a speed: every
expected value is computed in the test.

How a bracket is judged: the estimate must be within a factor :data:`FACTOR` of the true
error, both taken at least :data:`PRECISION`. Below that the speed is at the velocity fixed
point's own precision (``tol = 1e-6`` in ṡ: speeds of one step on 200, 400, 800 and 1600
stages scatter by about 2e-6), so an estimate and a true error that are both below it agree,
and one below it cannot be more than a factor 3 off one above ``3 * PRECISION``.
"""

import functools
import logging

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import topp_human as th
from topp_human.errors import ConfigError
from topp_human.solver.assembly import make_grid
from topp_human.solver.grid import check_grid, grid_error

#: Bracket: estimate / true error within [1 / FACTOR, FACTOR].
FACTOR = 3.0
#: Errors below this are at the solver's precision and compared as this value [-].
PRECISION = 1e-5

#: The issue's four cases: solve keyword arguments. The male 55-65 at 0.6 m was measured on
#: the kinematic path (the default when the issue was filed); on the dynamically consistent
#: path he has no step there (proven), so the case keeps its path.
CASES = {
    "default": {},
    "isometric": {"torque_limits": "isometric"},
    "flat rear toe": {"rear_toe": "flat"},
    "male 55-65, 0.6 m": {
        "subject": th.Subject(age_group="55-65"),
        "step_length": 0.6,
        "path_fit": "kinematic",
    },
}


def _stages(result) -> int:
    """Stages of the result's grid (per step), counted on its grid points."""
    return (len(result.s) - 1) // result.steps


def _against_8n(kwargs):
    """(result, true error against the 8N solve); checks the result's refinement record."""
    result = th.solve(**kwargs)
    assert result.grid_converged is True, result.settings["grid_status"]
    assert result.grid_error <= result.settings["grid_tolerance"]
    n = _stages(result)
    reference = th.solve(**{**kwargs, "n_grid": 8 * n, "grid_tolerance": None, "explain": False})
    assert reference.grid_error is None
    v, v8 = result.average_speed, reference.average_speed
    # the sequence of the refinement: each check grid has 2 m + 1 stages in each phase of m
    grids = [g for g, _ in result.grid_speeds]
    phases = len(result.path.phases)
    assert all(b == 2 * a + phases for a, b in zip(grids[:-1], grids[1:], strict=True))
    assert (n, v) in result.grid_speeds
    return result, abs(v - v8) / v8


def _brackets(result, true) -> bool:
    est, ref = max(result.grid_error, PRECISION), max(true, PRECISION)
    return 1.0 / FACTOR <= est / ref <= FACTOR


def _check_against_8n(kwargs):
    result, true = _against_8n(kwargs)
    assert true <= result.settings["grid_tolerance"], (result.grid_speeds, true)
    assert _brackets(result, true), (result.settings["n_grid"], result.grid_error, true)


@functools.cache
def _case(name):
    return _against_8n(CASES[name])


@pytest.mark.parametrize("case", list(CASES))
def test_returned_speed_within_the_tolerance_of_8n(case):
    result, true = _case(case)
    assert true <= result.settings["grid_tolerance"], (result.grid_speeds, true)


@pytest.mark.parametrize(
    "case",
    [
        pytest.param(
            c,
            marks=pytest.mark.xfail(
                strict=True,
                reason="on the sole-patch feet the flat rear toe's speed varies by up to 0.2 % "
                "between grids (1.15264, 1.15533, 1.15312, 1.15323, 1.15327, 1.15269, 1.15270 "
                "m/s on 100 to 1600 stages): the estimate on 100 stages (8.4e-4) is 20 times the "
                "error against 800 stages (4.2e-5), on the safe side but outside the factor 3",
            ),
        )
        if c == "flat rear toe"
        else c
        for c in CASES
    ],
)
def test_estimate_brackets_the_error_against_8n(case):
    """The male 55-65 at 0.6 m is the case of a bottleneck between grid points: his speed on
    200, 400 and 800 nested stages is the same to 2e-5, then drops by 8e-5 at 1600, which
    samples his bottleneck at new points (docs/grid-convergence.md); a doubled check grid
    missed that error by a factor 4.7 (10 on the model on which the case was found)."""
    result, true = _case(case)
    assert _brackets(result, true), (result.settings["n_grid"], result.grid_error, true)


def test_default_solve_is_the_default_grid_with_an_estimate():
    """The default solve keeps its grid when its estimate is below the tolerance, and then
    its speed is the one solve's without the estimate (to the last digit)."""
    with_estimate = th.solve()
    without = th.solve(grid_tolerance=None)
    assert without.grid_error is None and without.grid_converged is None
    if with_estimate.settings["n_grid"] == without.settings["n_grid"]:
        assert with_estimate.average_speed == without.average_speed
    else:  # refinement moved the grid: legitimate only if the first grid's estimate was high
        (n0, v0), (n1, v1) = with_estimate.grid_speeds[:2]
        assert grid_error(v0, v1, ratio=n1 / n0) > with_estimate.settings["grid_tolerance"]
    assert "km/h ± " in with_estimate.summary()
    assert "grid error not estimated" in without.summary()


@settings(
    max_examples=3,
    deadline=None,
    derandomize=True,
    phases=(Phase.generate,),  # no shrinking: each example is three or four full solves
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    age=st.sampled_from(["18-25", "55-65", ">65"]),
    mass=st.floats(60.0, 85.0),
    height=st.floats(1.62, 1.85),
    step_ratio=st.floats(0.30, 0.35),
)
def test_returned_speed_within_the_tolerance_on_drawn_subjects(age, mass, height, step_ratio):
    """Drawn men at D_s = r H (where each group has a step on the default path): the speed
    returned is within the tolerance of the 8N speed, and the estimate brackets its error."""
    subject = th.Subject(mass=mass, height=height, sex="male", age_group=age)
    try:
        result, true = _against_8n(
            {"subject": subject, "step_length": step_ratio * height, "explain": False}
        )
    except th.InfeasibleError:  # no step for this draw: nothing to estimate
        return
    assert true <= result.settings["grid_tolerance"], (result.grid_speeds, true)
    assert _brackets(result, true), (result.settings["n_grid"], result.grid_error, true)


#: A drawn subject whose speed converges non-monotonically: its error changes sign from grid
#: to grid (-1.3e-4 on 100 stages, +1.1e-4 on 200; docs/grid-convergence.md). On the model on
#: which it was drawn (the kinematic path with the paper's body, kept here), the estimate from
#: the 200 grid was 12 times its error against 800.
NON_MONOTONE = {"subject": th.Subject(mass=80.29972242670493, height=1.62, age_group=">65",
                                       body="paper"),
                "step_length": 0.3168911931996382 * 1.62, "path_fit": "kinematic"}  # fmt: skip


def test_estimate_brackets_the_error_on_a_drawn_subject():
    result, true = _against_8n(NON_MONOTONE)
    assert true <= result.settings["grid_tolerance"]
    assert _brackets(result, true), (result.settings["n_grid"], result.grid_error, true)


def test_a_cap_too_small_reports_and_does_not_raise(caplog):
    """A tolerance that the default solve's estimate (3e-5) does not meet, and a cap that
    allows its first check (201 stages) but not the next (405): the result is the default
    grid's with its estimate, flagged, and a warning."""
    tolerance = 1e-5
    with caplog.at_level(logging.WARNING, logger="topp_human.api"):
        result = th.solve(grid_tolerance=tolerance, max_n_grid=300)
    assert result.settings["n_grid"] == 100
    assert len(result.grid_speeds) == 2
    assert result.grid_error > tolerance  # the premise (else the case converged)
    assert result.grid_converged is False
    assert "max_n_grid = 300" in result.settings["grid_status"]
    assert any("grid_tolerance" in r.getMessage() for r in caplog.records)
    assert "above the grid tolerance" in result.summary()


def test_a_cap_below_the_first_check_leaves_no_estimate(caplog):
    with caplog.at_level(logging.WARNING, logger="topp_human.api"):
        result = th.solve(max_n_grid=150)
    assert result.grid_error is None and result.grid_converged is False
    assert "max_n_grid = 150" in result.settings["grid_status"]
    assert any("not estimated" in r.getMessage() for r in caplog.records)


def test_explicit_grid_is_kept_and_checked():
    result = th.solve(torque_limits="isometric", n_grid=60)  # 50 fail the dense re-check
    assert result.settings["n_grid"] == 60
    n = _stages(result)
    assert [g for g, _ in result.grid_speeds] == [n, 2 * n + 3]
    v, v_check = (v for _, v in result.grid_speeds)
    assert result.grid_error == pytest.approx(grid_error(v, v_check, ratio=(2 * n + 3) / n))
    assert result.grid_converged is (result.grid_error <= 1e-3)


@pytest.mark.parametrize("n_grid", [50, 99, 100, 1000, {"DSP": 7, "SSP_FF": 30, "SSP_FR": 12}])
def test_check_grid_shares_no_interior_point(n_grid):
    """Each phase of the check grid has 2 m + 1 stages, and none of its interior points is
    one of the checked grid's (they would sample a bottleneck at the same point): on a
    phase of length L the nearest are L / (m (2 m + 1)) apart, one check stage over m."""
    path = th.step_path()
    check = check_grid(path, n_grid)
    for coarse, fine in zip(make_grid(path, n_grid), make_grid(path, check), strict=True):
        m = coarse.size - 1
        assert fine.size - 1 == 2 * m + 1
        gap = np.abs(fine[1:-1, None] - coarse[None, :]).min()
        assert gap == pytest.approx((fine[-1] - fine[0]) / (m * (2 * m + 1)), rel=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"grid_tolerance": 0.0}, ["grid_tolerance = 0.0", "[1e-05, 0.1]"]),
        ({"grid_tolerance": 0.5}, ["grid_tolerance = 0.5", "[1e-05, 0.1]"]),
        ({"grid_tolerance": "1e-3"}, ["grid_tolerance = '1e-3'"]),
        ({"grid_tolerance": True}, ["grid_tolerance = True"]),
        ({"max_n_grid": 10}, ["max_n_grid = 10", "[24, 20000]"]),
        ({"max_n_grid": 2.5}, ["max_n_grid = 2.5", "[24, 20000]"]),
    ],
)
def test_range_checks_name_the_value_and_the_range(kwargs, words):
    with pytest.raises(ConfigError) as info:
        th.SolveOptions(**kwargs)
    for word in words:
        assert word in str(info.value)


@pytest.mark.parametrize("finer", [200, 203, 201, 301])
def test_richardson_estimate_on_a_second_order_sequence(finer):
    """An exact second-order sequence v_N = v + C / N^2: the estimate is the error itself."""
    v, c = 2.0, 50.0
    speeds = {n: v + c / n**2 for n in (100, finer)}
    est = grid_error(speeds[100], speeds[finer], ratio=finer / 100)
    assert est == pytest.approx(abs(speeds[100] - v) / v, rel=1e-12)
