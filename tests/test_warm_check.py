"""A grid-error check's warm start standing for its fixed point (issue 20, seventh step).

The check on the finer grid starts from the window around the coarser step; where the
coarser climb's observed quadratic rate puts the next change below ``tol``, that start is
taken as the check's fixed point without a climb iteration
(:func:`~topp_human.solver.fixed_point.warm_change_estimate`).

Oracles:

* the estimate's formula on hand-made changes and profiles (``C c0²`` with ``C`` the largest
  ``c_{k+1} / c_k²`` of the falling pairs, computed here by hand), and the cases where it
  must refuse (no falling pair, a start at its window's top, a profile that stops);
* the climb itself: on every reference case where the start is accepted, the climb from it
  (:meth:`PendingStep.converged`) makes a next change below the estimate, and the accepted
  speed is within ``tol`` of the climbed one; the climbed step equals, bit for bit, the check
  solved without ``quick`` (the code path of the solve before this step);
* a refinement (the check becomes the result) returns a climbed step, equal bit for bit to
  the check solved without ``quick``.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import topp_human as th
from topp_human.api import solve_options
from topp_human.solver.fixed_point import (
    BINDING_GAP,
    BINDING_TOL,
    WARM_SAFETY,
    binding_gap,
    feasible_start,
    per_phase,
    step_time,
    warm_change_estimate,
)
from topp_human.solver.grid import check_grid
from topp_human.solver.strategies import fixed_point_step, warm_candidates

TOL = 1e-6  # SolveOptions.tol's default: the climb's stop [-]

sys.path.insert(0, str(Path(__file__).with_name("data")))
from make_perf_reference import cases  # noqa: E402


def test_estimate_is_the_largest_falling_rate_times_the_start_change_squared():
    anchor = np.array([1.0, 4.0, 9.0])
    start = np.array([1.0, 4.0, 9.0]) * (1.0 + 1e-3) ** 2  # ṡ 1e-3 above the anchor
    c0 = 1e-3 / 1.001  # |Δṡ| / ṡ, with ṡ the start's
    top = 2.0 * anchor
    # pairs: 1e-2 -> 2e-5 (rate 0.2), 2e-5 -> 3e-5 (rising: not a rate), 3e-5 -> 1e-10
    changes = [1e-2, 2e-5, 3e-5, 1e-10]
    rates = [2e-5 / 1e-2**2, 1e-10 / 3e-5**2]
    est = warm_change_estimate(changes, start, anchor, top)
    assert est == pytest.approx(max(rates) * c0**2, rel=1e-12)


@pytest.mark.parametrize(
    "changes", [(), (1e-3,), (1e-3, 2e-3), (1e-3, 0.0)], ids=["none", "one", "rising", "zero"]
)
def test_no_estimate_without_a_falling_pair(changes):
    x = np.array([1.0, 2.0])
    assert warm_change_estimate(changes, 1.01 * x, x, 2.0 * x) is None


def test_no_estimate_at_the_windows_top_or_a_stop():
    x = np.array([1.0, 2.0, 3.0])
    changes = (1e-2, 1e-6)
    top = 1.21 * x
    at_top = x.copy()
    at_top[1] = top[1]
    assert warm_change_estimate(changes, at_top, x, top) is None
    stopped = 1.01 * x
    stopped[0] = 0.0
    assert warm_change_estimate(changes, stopped, x, top) is None
    assert warm_change_estimate(changes, 1.01 * x, np.where(x > 2.5, 0.0, x), top) is None
    assert warm_change_estimate(changes, 1.01 * x, x, top) is not None


@settings(max_examples=50, deadline=None)
@given(
    st.floats(1e-6, 1e-2),
    st.floats(1e-4, 0.5),
    st.floats(1.01, 100.0),
)
def test_estimate_scales_as_the_start_change_squared(c0, rate, k):
    """Doubling the start's distance from the anchor (in ṡ, relatively) quadruples the
    estimate; the rate enters linearly."""
    anchor = np.linspace(1.0, 5.0, 7)
    top = 10.0 * anchor

    def start(c):  # |Δṡ| / ṡ = c exactly: ṡ = ṡ_anchor / (1 - c)
        return anchor / (1.0 - c) ** 2

    changes = (1e-1, rate * 1e-2)
    e1 = warm_change_estimate(changes, start(c0), anchor, top)
    e2 = warm_change_estimate(changes, start(min(k * c0, 0.09)), anchor, top)
    assert e1 == pytest.approx(rate * c0**2, rel=1e-9)  # C = rate 1e-2 / (1e-1)² = rate
    assert e2 / e1 == pytest.approx((min(k * c0, 0.09) / c0) ** 2, rel=1e-9)


#: The reference cases of issue 20 (tests/data/make_perf_reference.py) whose coarse solve
#: climbs and has a check.
CASES = {k: v for k, v in cases().items() if k in ("default", "flat toe", "male >65", "prosthesis")}


@functools.cache
def _coarse_and_checks(name):
    subject, kw = CASES[name]
    options = th.SolveOptions(grid_tolerance=None, explain=False, **kw)
    coarse = solve_options(subject, options)
    finer = check_grid(coarse.path, coarse.settings["n_grid"])
    quick = fixed_point_step(coarse.subject, options, finer, warm=coarse, quick=True)
    full = fixed_point_step(coarse.subject, options, finer, warm=coarse)
    return coarse, quick, full


@pytest.fixture(scope="module", params=list(CASES))
def checks(request):
    return request.param, *_coarse_and_checks(request.param)


def test_an_accepted_start_is_within_its_estimate_of_the_climbs_fixed_point(checks):
    name, coarse, quick, full = checks
    assert full.early is None
    if quick.early is None:  # refused: the same climb as without quick
        assert name == "prosthesis"  # its coarse climb's rate (1.2) puts c0² C above tol
        assert quick.average_speed == full.average_speed
        return
    est = quick.settings["warm_change_estimate"]
    assert WARM_SAFETY * est < TOL
    climbed = quick.converged()
    # the climb's next change from the accepted start: below the estimate
    next_change = climbed.settings["climb_changes"][0]
    assert next_change <= est, (next_change, est)
    # the speed moves by less than the largest change of ṡ
    assert abs(quick.average_speed / full.average_speed - 1.0) <= est
    assert quick.iterations < full.iterations


def test_climbing_on_from_the_start_is_the_check_without_quick_to_the_last_bit(checks):
    _, _, quick, full = checks
    climbed = quick.converged()
    assert climbed.early is None
    assert climbed.average_speed == full.average_speed
    np.testing.assert_array_equal(climbed.profile.x, full.profile.x)
    assert climbed.iterations == full.iterations
    assert dict(climbed.settings) == dict(full.settings)
    assert climbed.converged() is climbed
    # finish() climbs first, so a finished quick step is the full one's
    assert quick.finish().profile.x.tolist() == full.finish().profile.x.tolist()


def test_a_warm_result_without_a_climb_record_is_not_accepted():
    """The tangent iteration records no climb changes, so a check warmed by it climbs."""
    options = th.SolveOptions(grid_tolerance=None, explain=False)
    coarse = solve_options(None, th.SolveOptions(grid_tolerance=None, fixed_point="tangent"))
    assert "climb_changes" not in coarse.settings
    finer = check_grid(coarse.path, coarse.settings["n_grid"])
    quick = fixed_point_step(coarse.subject, options, finer, warm=coarse, quick=True)
    assert quick.early is None
    assert "warm_change_estimate" not in quick.settings


def test_the_default_solve_records_its_checks_estimate():
    r = th.solve()
    est = r.settings["check_change_estimate"]
    assert est is not None and 0.0 < WARM_SAFETY * est < TOL
    assert r.settings["climb_changes"][-1] < TOL  # the result's own climb ended below tol


def test_a_refined_result_is_a_climbed_step_equal_to_the_check_without_quick():
    """grid_tolerance 1e-5: the default's estimate (3.8e-4) is above it, so the check on 203
    stages decides and becomes the result, estimated by its own check on 409 stages (the
    next one, 821, is over max_n_grid = 409)."""
    r = th.solve(grid_tolerance=1e-5, max_n_grid=409)
    finer = check_grid(r.path, 100)
    assert r.settings["n_grid"] == finer
    assert [n for n, _ in r.grid_speeds] == [100, 203, 409]
    assert "warm_change_estimate" not in r.settings  # a climb's step
    assert len(r.settings["climb_changes"]) >= 1
    options = th.SolveOptions(grid_tolerance=None, explain=False)
    coarse = solve_options(None, options)
    full = fixed_point_step(coarse.subject, options, finer, warm=coarse)
    assert r.average_speed == full.average_speed
    np.testing.assert_array_equal(r.sdot, full.sdot)
    assert r.grid_speeds[1] == (203, full.average_speed)
    # the 409 check was warmed by the climbed 203 step, whose climb (from the accepted
    # start) has one change: no rate, so that check climbed too
    assert r.settings["check_change_estimate"] is None


#: docs/theory.md's figures of the rule ("The velocity fixed point", *A grid-error check's
#: start*), checked against a fresh run by :func:`test_theory_page_figures`.
THEORY_FIGURES = (
    "the default C = {C_default}, estimate {est_default}, next change {next_default}; the flat "
    "rear toe {est_flat} against {next_flat}; the male over 65 at 0.6 m {est_male} against "
    "{next_male}; the check's speed moves by {move_min} to {move_max}. The prosthesis (C = "
    "{C_prosthesis}, estimate {est_prosthesis}) climbs."
)
#: (page, exact substring) claimed for tests/test_docs_inventory.py: every number in it is
#: checked here (the case names' 65 and 0.6 m are the cases' inputs).
CLAIMS: list[tuple[str, str]] = [
    (
        "docs/theory.md",
        "the default C = 0.1, estimate 4.7e-7, next change 1.5e-9; the flat rear toe 1.1e-7 "
        "against 1.8e-8; the male over 65 at 0.6 m 1.8e-7 against 4.6e-9; the check's speed "
        "moves by 4e-10 to 1e-8. The prosthesis (C = 1.2, estimate 4.3e-6) climbs.",
    )
]


def _e(x: float, digits: int = 2) -> str:
    """``x`` as the page writes it: ``digits`` significant, ``4.7e-7`` (no exponent zero)."""
    return f"{x:.{digits}g}".replace("e-0", "e-").replace("e+0", "e")


def test_theory_page_figures():
    from test_docs_numbers import page_text

    figures, moves = {}, []
    for name, key in [
        ("default", "default"),
        ("flat toe", "flat"),
        ("male >65", "male"),
        ("prosthesis", "prosthesis"),
    ]:
        coarse, quick, full = _coarse_and_checks(name)
        changes = coarse.settings["climb_changes"]
        rate = max(b / a**2 for a, b in itertools.pairwise(changes) if b < a)
        figures[f"C_{key}"] = _e(rate)
        if quick.early is None:  # refused: the estimate from the warm start, solved here
            assert key == "prosthesis"
            window = list(warm_candidates(full.problem, coarse))
            start, _ = feasible_start(full.problem, window)
            _, _, hi, anchor = window[0]
            figures[f"est_{key}"] = _e(warm_change_estimate(changes, start.x, anchor, hi))
            continue
        figures[f"est_{key}"] = _e(quick.settings["warm_change_estimate"])
        figures[f"next_{key}"] = _e(quick.converged().settings["climb_changes"][0])
        moves.append(abs(quick.average_speed / full.average_speed - 1.0))
    figures["move_min"], figures["move_max"] = _e(min(moves), 1), _e(max(moves), 1)
    text = THEORY_FIGURES.format(**figures)
    assert text in page_text("docs/theory.md"), text


@settings(
    max_examples=6,
    deadline=None,
    derandomize=True,
    phases=(Phase.generate,),  # no shrinking: each example is three solves
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    sex=st.sampled_from(["male", "female"]),
    age=st.sampled_from(["18-25", "55-65", ">65"]),
    mass=st.floats(55.0, 90.0),
    height=st.floats(1.55, 1.90),
    step_ratio=st.floats(0.30, 0.36),
)
def test_on_drawn_subjects_an_accepted_start_is_within_its_estimate(
    sex, age, mass, height, step_ratio
):
    """Drawn people at D_s = r H: wherever the start is accepted, the climb from it moves by
    less than WARM_SAFETY times the estimate, and the check's speed by less than tol (the
    issue's 1e-6 bound)."""
    subject = th.Subject(mass=mass, height=height, sex=sex, age_group=age)
    options = th.SolveOptions(grid_tolerance=None, explain=False, step_length=step_ratio * height)
    try:
        coarse = solve_options(subject, options)
    except th.InfeasibleError:  # no step for this draw: no check
        return
    finer = check_grid(coarse.path, coarse.settings["n_grid"])
    quick = fixed_point_step(coarse.subject, options, finer, warm=coarse, quick=True)
    full = fixed_point_step(coarse.subject, options, finer, warm=coarse)
    climbed = quick.converged()
    assert climbed.average_speed == full.average_speed  # the climb from the same start
    if quick.early is None:
        assert quick.average_speed == full.average_speed
        return
    est = quick.settings["warm_change_estimate"]
    assert WARM_SAFETY * est < TOL  # the rule
    # the estimate is not a bound (benchmarks/warm_check.py: up to 1.36 times it); the rule's
    # premise is that the factor covers it, and the bound that the speed moves < 1e-6
    next_change = climbed.settings["climb_changes"][0]
    assert next_change <= WARM_SAFETY * est
    assert abs(quick.average_speed / full.average_speed - 1.0) < TOL


# --- a start that a chord holds back (the binding rows' gap, fixed_point.binding_gap) -------

#: Person 59 of ``python benchmarks/warm_check.py 60`` (seed 5): a woman over 65, 70.52 kg,
#: 1.6415 m, at D_s = 0.3028 H. Her warm start passed the estimate (2 C c0² = 1.4e-7 < tol)
#: but a chord of the wide window [0, x_w (1.1)²], below the true limit at its anchor, bound
#: it: the check's fixed point lies 1.4e-4 further in ṡ and 3.7e-5 higher in speed.
HELD_BACK = dict(mass=70.5222506808189, height=1.6415034940673052, sex="female", age_group=">65")
HELD_BACK_RATIO = 0.30280149692231545  # D_s / H


@functools.cache
def _held_back():
    subject = th.Subject(**HELD_BACK)
    length = HELD_BACK_RATIO * HELD_BACK["height"]
    options = th.SolveOptions(grid_tolerance=None, explain=False, step_length=length)
    coarse = solve_options(subject, options)
    finer = check_grid(coarse.path, coarse.settings["n_grid"])
    quick = fixed_point_step(coarse.subject, options, finer, warm=coarse, quick=True)
    full = fixed_point_step(coarse.subject, options, finer, warm=coarse)
    window = list(warm_candidates(full.problem, coarse))
    start, _ = feasible_start(full.problem, window)
    return subject, length, coarse, quick, full, window[0], start


def test_a_start_that_a_chord_holds_back_is_climbed():
    subject, length, coarse, quick, full, window, start = _held_back()
    _, _, hi, anchor = window
    est = warm_change_estimate(coarse.settings["climb_changes"], start.x, anchor, hi)
    assert WARM_SAFETY * est < TOL  # the estimate alone would take the start
    assert binding_gap(full.problem, start) > 100 * BINDING_GAP  # measured 1.9e-3
    # the start's own speed is far from the check's fixed point (what it would have returned)
    unit = full.problem.steps * coarse.path.step_length
    start_speed = unit / step_time(start.stages, start.x)
    assert abs(start_speed / full.average_speed - 1.0) > 10 * TOL  # measured 3.7e-5
    # refused: the check climbs, the same climb as without quick
    assert quick.early is None
    assert quick.average_speed == full.average_speed
    r = th.solve(subject, step_length=length, explain=False)
    assert r.settings["check_change_estimate"] is None
    assert r.grid_speeds[1][1] == full.average_speed


def _gap_row_by_row(problem, state):
    """binding_gap's number computed stage by stage, rows matched by their labels in a dict
    (an independent writing of the same definition, for the oracle below)."""
    tangent = problem.stages(per_phase(problem.prepared, state.x))
    worst = 0.0
    for i in range(len(state.stages.G)):
        p = int(state.stages.phase_index[i])
        names, names_t = list(state.stages.names[p]), list(tangent.names[p])
        assert len(set(names_t)) == len(names_t)  # (labels unique: a dict matches them)
        where = {n: j for j, n in enumerate(names)}
        pairs = [(where[n], j) for j, n in enumerate(names_t) if n in where]
        m, m_t = len(names), len(names_t)
        rows = [a for a, _ in pairs] + [m + a for a, _ in pairs]
        rows_t = [b for _, b in pairs] + [m_t + b for _, b in pairs]
        y = np.asarray(state.profile.y[i], dtype=float)
        G, h = state.stages.G[i][rows], state.stages.h[i][rows]
        Gt, ht = tangent.G[i][rows_t], tangent.h[i][rows_t]
        for g, hh, gt, hht in zip(G, h, Gt, ht, strict=True):
            size = abs(hh) + float(np.abs(g) @ np.abs(y)) + 1e-300
            slack = (hh - float(g @ y)) / size
            if slack <= BINDING_TOL:
                worst = max(worst, (hht - float(gt @ y)) / size - slack)
    return worst


@pytest.mark.parametrize("case", ["default", "held back"])
def test_binding_gap_row_by_row_and_zero_on_the_true_rows(case):
    if case == "default":
        coarse, quick, full = _coarse_and_checks("default")
        problem, start = full.problem, quick.early.start
    else:
        *_, full, _, start = _held_back()
        problem = full.problem
    gap = binding_gap(problem, start)
    # the same number written row by row (einsum against dot products: rounding of the sums
    # of about ten products of numbers near 1, relative to the rows' sizes: 1e-14)
    assert abs(gap - _gap_row_by_row(problem, start)) <= 1e-12
    assert gap <= BINDING_GAP if case == "default" else gap > BINDING_GAP
    # the step put into its own tangent rows: every matched row is the same, so 0 exactly
    tangent = problem.stages(per_phase(problem.prepared, start.x))
    assert binding_gap(problem, dataclasses.replace(start, stages=tangent)) == 0.0
