"""The start's order: the envelope's early rounds, the static second window, then the rest.

Where the static solve's first start window has no verified step, the solve now runs
``EARLY_ENVELOPE_ROUNDS`` rounds of the velocity envelope's bound tightening (where its proofs
come), tries the static shape's second window, and only then finishes the envelope (issue 20's
tenth step). Oracles:

- the tightening continued from an earlier call's bounds gives the bounds (bit for bit) and
  the proof (word for word) of one call: a round depends on the windows before it only;
- the solve in the old order (``EARLY_ENVELOPE_ROUNDS = None``, the whole envelope first) is an
  independent route to the same fixed point: a drawn young man whose first window fails gets
  the same speed both ways, and the new order does not solve the envelope at all;
- a proven "no step" is the same proof in both orders (same message, same certificate).

The people are drawn by the population study (``male``, ``18-25``, calibration ``"young"``, the
default body); their indices were found by a survey of 78 people (``docs/benchmarks.md``,
issue 20's tenth step): #8's first start window has no step, #2 and male 55-65 #11 have none
(proven in tightening rounds 1 and 2).
"""

from __future__ import annotations

import numpy as np
import pytest

import topp_human as th
from topp_human.errors import ConfigError, NoStep
from topp_human.solver import relaxation as R
from topp_human.solver import strategies as S
from topp_human.solver.options import SolveOptions
from topp_human.solver.problem import build_problem
from topp_human.studies import monte_carlo as P

#: Two climbs to one fixed point from different starts each stop where their next change is
#: estimated below tol = 1e-6 (in ṡ), which is not a bound on the distance to the fixed point:
#: on the 12 people with an envelope in the survey the two orders' speeds differed by at most
#: 1.9e-6 (relative). 1e-5 bounds that with room and is still ten times below the 1e-4 of a
#: grid error the default refinement accepts.
SAME_FIXED_POINT = 1e-5


def _person(sex, age_group, index):
    strength = P.person_strength(
        sex, age_group, P.draw(sex, age_group, index), mass=70.0, height=1.70,
        calibration="young",
    )  # fmt: skip
    return P.with_strength(th.Subject(mass=70.0, height=1.70, sex=sex, age_group=age_group),
                           strength)  # fmt: skip


@pytest.fixture(scope="module")
def problem():
    """The 100-stage problem of young man #8 (his envelope's bounds take all 6 rounds)."""
    return build_problem(_person("male", "18-25", 8), SolveOptions(), 100)


@pytest.mark.parametrize("first", [1, 2, 3, 5])
def test_continued_tightening_equals_one_call(problem, first):
    whole = R.speed_bounds(problem, problem.periodic)
    early = R.speed_bounds(problem, problem.periodic, rounds=first)
    assert early.rounds == first and not early.settled
    cont = R.speed_bounds(problem, problem.periodic, start=early)
    assert cont.rounds == whole.rounds and cont.settled == whole.settled
    np.testing.assert_array_equal(cont.lb, whole.lb)
    np.testing.assert_array_equal(cont.ub, whole.ub)


def test_settled_or_finished_bounds_are_returned_as_they_are(problem):
    whole = R.speed_bounds(problem, problem.periodic)
    assert R.speed_bounds(problem, problem.periodic, start=whole) is whole  # took all rounds
    settled = R.SpeedBounds(whole.lb, whole.ub, 2, settled=True)
    assert R.speed_bounds(problem, problem.periodic, start=settled) is settled


def test_bounds_of_another_grid_are_refused(problem):
    other = R.SpeedBounds(np.zeros(7), np.ones(7), 1)
    with pytest.raises(ConfigError, match="7 grid points given for a problem of 101"):
        R.speed_bounds(problem, problem.periodic, start=other)


@pytest.mark.parametrize("who", [("male", "18-25", 2), ("male", "55-65", 11)])
def test_continued_tightening_gives_the_same_proof(who):
    problem = build_problem(_person(*who), SolveOptions(), 100)
    with pytest.raises(NoStep) as whole:
        R.speed_bounds(problem, problem.periodic)
    proof_round = whole.value.verdict.bounds.rounds
    early = R.speed_bounds(problem, problem.periodic, rounds=proof_round)  # just before it
    with pytest.raises(NoStep) as cont:
        R.speed_bounds(problem, problem.periodic, start=early)
    assert str(cont.value) == str(whole.value)
    assert cont.value.verdict.certificate == whole.value.verdict.certificate


def _solve_recording_envelopes(subject, monkeypatch, early_rounds):
    monkeypatch.setattr(S, "EARLY_ENVELOPE_ROUNDS", early_rounds)
    calls = []
    original = R.solve_envelope  # the function itself (S's name may hold an earlier recorder)

    def recording(problem, *args, **kwargs):
        calls.append(problem)
        return original(problem, *args, **kwargs)

    monkeypatch.setattr(S, "solve_envelope", recording)
    return th.solve(subject), calls


def test_second_static_window_replaces_the_envelope(monkeypatch):
    subject = _person("male", "18-25", 8)
    new, new_calls = _solve_recording_envelopes(subject, monkeypatch, S.EARLY_ENVELOPE_ROUNDS)
    old, old_calls = _solve_recording_envelopes(subject, monkeypatch, None)
    assert old_calls and not new_calls  # the old order solved the envelope, the new one not
    np.testing.assert_allclose(new.average_speed, old.average_speed, rtol=SAME_FIXED_POINT)
    np.testing.assert_allclose(new.step_time, old.step_time, rtol=SAME_FIXED_POINT)
    report = new.verify()  # the returned step meets every constraint at its grid points
    assert max(v for k, v in report.items() if k.endswith("_grid")) <= 1e-6


@pytest.mark.parametrize("who", [("male", "18-25", 2), ("male", "55-65", 11)])
def test_proofs_are_the_same_in_both_orders(monkeypatch, who):
    subject = _person(*who)
    errors = []
    for early in (S.EARLY_ENVELOPE_ROUNDS, None):
        monkeypatch.setattr(S, "EARLY_ENVELOPE_ROUNDS", early)
        with pytest.raises(th.InfeasibleError) as info:
            th.solve(subject, explain=False)
        errors.append(info.value)
    new, old = errors
    assert new.proven and old.proven
    assert str(new) == str(old)
