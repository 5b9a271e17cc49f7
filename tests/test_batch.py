"""The batch solver (topp_human.solver.batch): many strengths on one shared step problem.

Oracle: :func:`topp_human.solve` of the same person (the same strength, calibration included,
the same body, grid and options), an independent solve (its own problem, static start and
windowed climb of the velocity fixed point). Both solve one problem; the batch's tangent
iteration must stop at the same fixed point, so the speeds agree to 1e-6 relatively, and the
verdicts (a step, or a proof that there is none) agree. Both stop their iterations at
``max |Δṡ| / ṡ < TOL`` with ``TOL = 1e-8``, so each speed is within a few 1e-8 of the fixed
point's, and 1e-6 leaves room for the SOCP's own tolerance (1e-9) and the climb's rounding.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topp_human
from topp_human.errors import ConfigError, InfeasibleError
from topp_human.solver import batch as batch_module
from topp_human.solver.batch import MAX_ANCHORS, BatchStep, StrengthBatch
from topp_human.solver.grid import check_grid
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem
from topp_human.studies import monte_carlo as P

#: A coarse grid (the dense re-check passes on it for these people; see test_population.py),
#: no refinement, so that both solves stay on the same grid.
OPTIONS = {"n_grid": 60, "grid_tolerance": None, "tol": 1e-8, "explain": False}
BODY = {"mass": 70.0, "height": 1.7}
#: Two groups, the people drawn of each.
GROUPS = {("male", "18-25"): range(6), ("female", "55-65"): range(6)}


def _batch(sex, age):
    subject = topp_human.Subject(**BODY, sex=sex, age_group=age)
    problem = build_problem(subject, SolveOptions(**OPTIONS), OPTIONS["n_grid"])
    mean = topp_human.solve(subject, **OPTIONS)
    return subject, StrengthBatch(problem, np.asarray(mean.sdot) ** 2)


@pytest.mark.parametrize("group", list(GROUPS))
def test_the_batch_agrees_with_the_full_solve(group):
    subject, batch = _batch(*group)
    steps = proofs = 0
    for i in GROUPS[group]:
        strength = P.person_strength(*group, P.draw(*group, i), **BODY)
        fast = batch.solve(strength, OPTIONS["tol"])
        try:
            full = topp_human.solve(P.with_strength(subject, strength), **OPTIONS)
        except InfeasibleError as exc:
            full, verdict = None, exc
        if fast.status == "step":
            assert full is not None, f"person {i}: a batch step where the full solve has none"
            assert fast.speed == pytest.approx(full.average_speed, rel=1e-6), i
            assert fast.step_time == pytest.approx(full.step_time, rel=1e-6), i
            steps += 1
        elif fast.status == "no SOCP step":
            proof = batch.prove_none(strength)
            if proof is not None:  # a proof: the full solve must prove the same
                assert proof.proven
                assert full is None and getattr(verdict, "proven", False), i
                proofs += 1
        # "declined": no verdict, the population solves the person in full
    # both verdicts were exercised in each group (measured: 3 steps and 1 proof of the young
    # men, 4 and 1 of the women 55-65)
    assert steps >= 1 and steps + proofs >= 4, (steps, proofs)


def _full_speed(subject, strength, **options):
    try:
        return topp_human.solve(P.with_strength(subject, strength), **options).average_speed
    except InfeasibleError:
        return None


def test_the_rescues_find_the_full_solves_step(monkeypatch):
    """Young men 3 and 5: the tangent iteration from the group mean's step has no SOCP step
    (the tangent rows at the mean's faster step admit none); the damped rescues from the
    slower start find a step, at the full solve's speed (1e-6). Without the rescues (the
    midpoint and the slower start turned off) the same batch finds none, so the rescues are
    what is tested here."""
    group = ("male", "18-25")
    subject, batch = _batch(*group)
    for i in (3, 5):
        strength = P.person_strength(*group, P.draw(*group, i), **BODY)
        fast = batch.solve(strength, OPTIONS["tol"])
        assert fast.status == "step", (i, fast.reason)
        assert fast.speed == pytest.approx(_full_speed(subject, strength, **OPTIONS), rel=1e-6)
    with monkeypatch.context() as m:
        m.setattr(batch_module, "CONTRACTION", np.inf)
        m.setattr(batch_module, "SLOW_START", 1.0)
        for i in (3, 5):
            strength = P.person_strength(*group, P.draw(*group, i), **BODY)
            assert batch.solve(strength, OPTIONS["tol"]).status == "no SOCP step", i


def test_a_start_on_the_coarser_grid():
    """The grid check's start (the same person's step on the coarser grid, interpolated): the
    step on the check grid equals topp_human.solve on that grid (1e-6), in fewer iterates than
    from the group mean's step there."""
    group = ("male", "18-25")
    subject, coarse = _batch(*group)
    fine_grid = check_grid(coarse.problem.path, OPTIONS["n_grid"])
    fine_options = {**OPTIONS, "n_grid": fine_grid}
    problem = build_problem(subject, SolveOptions(**fine_options), fine_grid)
    mean = topp_human.solve(subject, **fine_options)
    fine = StrengthBatch(problem, np.asarray(mean.sdot) ** 2)
    assert fine.n_stages == sum(fine_grid.values()) > coarse.n_stages
    for i in (0, 1):
        strength = P.person_strength(*group, P.draw(*group, i), **BODY)
        step = coarse.solve(strength, OPTIONS["tol"])
        assert step.status == "step", (i, step.reason)
        started = fine.solve(strength, OPTIONS["tol"], start=step)
        anchored = fine.solve(strength, OPTIONS["tol"])
        v = _full_speed(subject, strength, **fine_options)
        assert started.speed == pytest.approx(v, rel=1e-6), i
        assert anchored.speed == pytest.approx(v, rel=1e-6), i
        assert started.iterations < anchored.iterations, i
    # a start that is no step is ignored; one of another path's grid is refused
    assert fine.solve(strength, OPTIONS["tol"], start=BatchStep("declined")).speed == (
        anchored.speed
    )
    other = BatchStep("step", sdot_sq=np.ones(3), grid=np.array([0.0, 0.5, 2.0]))
    with pytest.raises(ConfigError, match="same step path"):
        fine.solve(strength, OPTIONS["tol"], start=other)


def test_solve_person_with_its_grid_check_agrees_with_the_full_solve():
    """The population's record with the grid check on (``grid_tolerance`` at its default; the
    check grid's iteration started from the coarse step) against topp_human.solve of the same
    person with the same options: the speed to 1e-6, the grid error to 5e-6 (it is 4/3 of the
    relative difference of two speeds, each within 1e-6 of the full solve's)."""
    group = ("male", "18-25")
    options = {"n_grid": OPTIONS["n_grid"], "tol": OPTIONS["tol"]}
    subject = topp_human.Subject(**BODY, sex=group[0], age_group=group[1])
    for i in (0, 1, 4):
        params = P.draw(*group, i)
        task = {"sex": group[0], "age_group": group[1], "index": i, "parameters": params,
                "body": BODY, "calibration": "young", "options": options,
                "fast": True}  # fmt: skip
        rec = P.solve_person(task)
        assert rec["solved by"] == "fast path", (i, rec["reason"])
        strength = P.person_strength(*group, params, calibration="young", **BODY)
        full = topp_human.solve(P.with_strength(subject, strength), **options, explain=False)
        assert rec["speed [m/s]"] == pytest.approx(full.average_speed, rel=1e-6), i
        assert rec["grid error [-]"] == pytest.approx(full.grid_error, abs=5e-6), i


def test_solve_person_agrees_with_the_full_solve():
    """The population's record (fast path, its grid check off) against topp_human.solve of the
    same person: same speed to 1e-6, same step / no step, the two groups."""
    options = {k: v for k, v in OPTIONS.items() if k != "explain"}
    for group in GROUPS:
        subject = topp_human.Subject(**BODY, sex=group[0], age_group=group[1])
        fast_ones = 0
        for i in list(GROUPS[group])[:4]:
            params = P.draw(*group, i)
            task = {"sex": group[0], "age_group": group[1], "index": i, "parameters": params,
                    "body": BODY, "calibration": "young", "options": options,
                    "fast": True}  # fmt: skip
            rec = P.solve_person(task)
            strength = P.person_strength(*group, params, calibration="young", **BODY)
            try:
                v = topp_human.solve(P.with_strength(subject, strength), **OPTIONS).average_speed
            except InfeasibleError:
                v = None
            assert (rec["status"] == "ok") == (v is not None), (group, i, rec["status"])
            if v is not None:
                assert rec["speed [m/s]"] == pytest.approx(v, rel=1e-6), (group, i)
            fast_ones += rec["solved by"] in ("fast path", "fast proof")
        assert fast_ones >= 2, group  # the fast path decided for some of them


def test_bad_problems_and_anchors_are_refused():
    subject = topp_human.Subject()
    constant = build_problem(subject, SolveOptions(n_grid=30, velocity_dependent=False), 30)
    with pytest.raises(ConfigError, match="velocity-dependent"):
        StrengthBatch(constant)
    problem = build_problem(subject, SolveOptions(n_grid=30), 30)
    batch = StrengthBatch(problem)
    assert batch.n_points == 31 and batch.s.shape == (31,)
    assert batch.solve(subject.strength) == BatchStep("declined", "no anchor step")
    with pytest.raises(ConfigError, match="anchor"):
        batch.set_anchor(np.ones(30))
    with pytest.raises(ConfigError, match="anchor"):
        batch.set_anchor(np.zeros(31))
    batch.set_anchor(np.ones(31))
    for k in range(2, 8):  # the first anchor stays; the latest MAX_ANCHORS - 1 others
        batch.add_anchor(k * np.ones(31))
    assert [float(a[0]) for a in batch.anchors] == [1.0, 5.0, 6.0, 7.0][:MAX_ANCHORS]
    with pytest.raises(ConfigError, match="anchor"):
        batch.add_anchor(np.ones(5))
    with pytest.raises(ConfigError, match="max_iterations"):
        StrengthBatch(problem, max_iterations=0)


def test_own_calibration_beyond_the_scale_range_is_a_clear_error():
    """A drawn person whose own gait calibration needs a factor above Strength's range (50):
    the error names the calibration, the row and the factor (measured: person 19 of the young
    women, ankle dorsiflexion, 868; docs/tutorials/population.md quotes the count over the six
    groups, tests/test_docs_numbers.py checks it)."""
    params = P.draw("female", "18-25", 19)
    with pytest.raises(ConfigError, match="calibration='own'.*ankle dorsiflexion") as info:
        P.person_strength("female", "18-25", params, calibration="own")
    assert float(str(info.value).split("factor of ")[1].split()[0]) > 50
    # the default calibration builds the same person
    assert P.person_strength("female", "18-25", params).calibration


def _assert_same_step(a, b, label):
    """Every field of two BatchSteps equal, the arrays to the last bit."""
    for f in dataclasses.fields(BatchStep):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f"{label}: {f.name}")
        else:
            assert x == y, (label, f.name, x, y)


def test_the_damped_rescue_reuses_the_undamped_iterates():
    """The first anchor's damped rescue continues its undamped iteration from the first
    iterate the damping changes (``fork``): oracle, the damped iteration from the first
    anchor run from scratch (the iteration before the reuse). Both solve the same SOCPs in the
    same order, so the steps are the same to the last bit (speeds and ṡ² compared exactly),
    and so are the reasons; where no iterate would have been damped (no fork) the damped
    iteration is the undamped one. Young men 1, 5, 8, 9, 15 on the test grid, strong and weak:
    both cases occur. The starts: the anchor and a quarter of its ṡ² (any start will do: the
    claim is the iteration's, not the start's); measured, forks for 6 of the 10 (people 9, 15
    from the anchor; 5, 8, 9, 15 from the slower start), the others without one."""
    group = ("male", "18-25")
    _, batch = _batch(*group)
    tol = OPTIONS["tol"]
    forks = plain = 0
    for i, c in itertools.product((1, 5, 8, 9, 15), (1.0, 0.25)):
        person = batch.variant(P.person_strength(*group, P.draw(*group, i), **BODY))
        undamped, fork = batch._iterate(person, c * batch.anchor, tol)
        scratch, _ = batch._iterate(person, c * batch.anchor, tol, damped=True)
        if fork is None:
            reused = undamped
            plain += 1
        else:
            assert 1 <= fork[0] < batch.max_iterations
            reused, _ = batch._iterate(person, fork[1], tol, damped=True, resume=fork)
            forks += 1
        _assert_same_step(reused, scratch, (i, c))
    assert forks >= 1 and plain >= 1, (forks, plain)


@functools.cache
def _young_men_batch():
    return _batch("male", "18-25")[1]


@settings(max_examples=12, deadline=None)
@given(i=st.integers(0, 30), c=st.floats(0.1, 1.5))
def test_the_reuse_holds_from_any_start(i, c):
    """The same claim as above from any start (c times the anchor's ṡ², c in [0.1, 1.5]) and
    any of young men 0..30: the reused damped iteration is the damped one from scratch, bit
    for bit (the claim is about the iteration, so any start is a fair test case)."""
    batch = _young_men_batch()
    person = batch.variant(P.person_strength("male", "18-25", P.draw("male", "18-25", i), **BODY))
    undamped, fork = batch._iterate(person, c * batch.anchor, OPTIONS["tol"])
    scratch, _ = batch._iterate(person, c * batch.anchor, OPTIONS["tol"], damped=True)
    if fork is None:
        reused = undamped
    else:
        reused, _ = batch._iterate(person, fork[1], OPTIONS["tol"], damped=True, resume=fork)
    _assert_same_step(reused, scratch, (i, c))


def test_the_grid_check_beyond_max_n_grid_keeps_the_finest_estimate():
    """With the next check grid beyond ``max_n_grid`` the full solve returns its finest
    result with an estimate (the error above the tolerance, a warning); the population's fast
    path returns the same step and estimate (it fell back to the full solve before). Oracle:
    topp_human.solve of the same person and options: the speed to 1e-6 (each within 1e-6 of
    the fixed point's), the grid error to 1e-5 (measured 5.4e-6 of 4.2e-4: the check grid's
    fast step is 4.1e-6 slower than the full solve's there, the same on main before this
    change; the estimate is 4/3 of the speeds' relative difference). The smallest tolerance
    (1e-5) is below the estimate on the default grid (100 stages; asserted below), so that
    step is refined once (its check of 203 stages becomes the step) and the next check (409
    stages) exceeds max_n_grid = 300: the result is the 100 stages' step with its estimate."""
    group = ("male", "18-25")
    options = {"grid_tolerance": 1e-5, "max_n_grid": 300, "tol": OPTIONS["tol"]}
    subject = topp_human.Subject(**BODY, sex=group[0], age_group=group[1])
    params = P.draw(*group, 1)
    task = {"sex": group[0], "age_group": group[1], "index": 1, "parameters": params,
            "body": BODY, "calibration": "young", "options": options, "fast": True}  # fmt: skip
    rec = P.solve_person(task)
    assert rec["solved by"] == "fast path", rec["reason"]
    strength = P.person_strength(*group, params, calibration="young", **BODY)
    full = topp_human.solve(P.with_strength(subject, strength), **options, explain=False)
    assert full.settings["grid_status"].startswith("the check grid of 409 stages exceeds")
    assert len(full.s) - 1 == 100  # the default grid's result, with the estimate of 203
    assert rec["speed [m/s]"] == pytest.approx(full.average_speed, rel=1e-6)
    assert rec["grid error [-]"] == pytest.approx(full.grid_error, abs=1e-5)
    assert rec["grid error [-]"] > options["grid_tolerance"]
