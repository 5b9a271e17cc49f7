"""Typed verdicts: an infeasible solve's findings are a frozen :class:`~topp_human.errors.Verdict`
that its :class:`~topp_human.InfeasibleError` carries and builds its message from.

Oracles: a subject without strength calibration has no step (proven by the velocity
envelope's bound tightening); a subject at 0.3 of the default strength with the static limits
has none either (an exact model), which the ``"toppra"`` and ``"socp"`` engines reach by
different failures (TOPP-RA's empty controllable set, clarabel's infeasible SOCP); and the
analytic stages ``1 <= s̈ <= 2`` of test_engine, on which every motion ends faster than it
starts (ṡ(1)² >= ṡ(0)² + 2), so no periodic step exists while the controllable sets are not
empty: only clarabel's certificate proves it.
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
from test_engine import constant_row_stages

import topp_human as th
from topp_human.errors import (
    Bottleneck,
    Certificate,
    Explanation,
    InfeasibleError,
    NoStep,
    Verdict,
)
from topp_human.solver.options import SolveOptions
from topp_human.solver.passes import LPBackend
from topp_human.solver.problem import Decision, StepProblem, build_problem
from topp_human.solver.relaxation import SpeedBounds
from topp_human.solver.search import scaled_subject

N_GRID = 60


def _no_step(subject, **kw):
    with pytest.raises(InfeasibleError) as info:
        th.solve(subject, n_grid=N_GRID, explain=False, grid_tolerance=None, **kw)
    return info.value


@pytest.fixture(scope="module")
def uncalibrated():
    """The InfeasibleError of a subject without strength calibration, per engine."""
    subject = th.Subject(strength_calibration="none")
    return {engine: _no_step(subject, engine=engine) for engine in ("toppra", "socp")}


@pytest.fixture(scope="module")
def weak_static():
    """The InfeasibleError of 0.3 x the default strength with the static limits, per engine."""
    subject = scaled_subject(th.Subject.default(), 0.3)
    return {
        engine: _no_step(subject, engine=engine, velocity_dependent=False)
        for engine in ("toppra", "socp")
    }


def test_the_verdict_is_frozen(uncalibrated):
    err = uncalibrated["toppra"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        err.verdict.proven = False
    with pytest.raises(dataclasses.FrozenInstanceError):
        err.verdict.bottleneck.s = 0.5
    with pytest.raises(AttributeError):  # the error's attributes read the verdict
        err.proven = False
    with pytest.raises(AttributeError):
        err.phase = "DSP"


def test_the_error_at_the_edge_carries_the_verdict(uncalibrated):
    """solve raises the public error (the solver's internal NoStep is its cause), whose
    attributes are the verdict's fields: a proof by the velocity envelope's bound tightening,
    at the grid point of the stage where its sets emptied, with its last windows."""
    err = uncalibrated["toppra"]
    assert type(err) is InfeasibleError
    assert isinstance(err.__cause__, NoStep)
    v = err.verdict
    assert (err.phase, err.s, err.binding) == (v.phase, v.s, v.binding)
    assert (err.proven, err.relaxation) == (v.proven, v.relaxation) == (True, "velocity envelope")
    assert err.bounds is v.bounds and err.certificate is v.certificate
    assert v.bottleneck.kind == "relaxation" and v.bottleneck.binding
    assert v.certificate.kind == "bound tightening"
    # the certificate's stage is the bottleneck's: its first grid point, on the solve's grid
    problem = build_problem(th.Subject(strength_calibration="none"), SolveOptions(), N_GRID)
    prepared = problem.prepared
    s = np.concatenate([prepared[0].s[:1], *(ph.s[1:] for ph in prepared)])
    assert v.s == pytest.approx(s[v.certificate.stage], abs=1e-12)
    # the windows are bounds on ṡ² at every grid point, lower below upper
    assert isinstance(v.bounds, SpeedBounds)
    assert v.bounds.lb.shape == v.bounds.ub.shape == s.shape
    assert np.all(v.bounds.lb <= v.bounds.ub)
    assert err.strength_scale is None and not err.grid_too_coarse  # explain=False
    assert v.explanation is None


def test_both_engines_reach_the_same_verdict(uncalibrated, weak_static):
    """The proof by bound tightening does not depend on the engine: the verdicts are equal.
    The exact model's failure does (TOPP-RA's empty controllable set against clarabel's
    infeasible SOCP: two causes), yet both engines certify it by the same empty controllable
    set and name the same bottleneck: the verdicts are equal but for the cause."""
    assert uncalibrated["toppra"].verdict == uncalibrated["socp"].verdict
    a, b = weak_static["toppra"].verdict, weak_static["socp"].verdict
    assert a.proven and a.exact and a.relaxation == "static limits (velocity_dependent=False)"
    assert a.cause != b.cause
    assert "empty controllable set" in a.cause and "clarabel: PrimalInfeasible" in b.cause
    assert a.certificate.kind == "controllable set"
    assert dataclasses.replace(a, cause="") == dataclasses.replace(b, cause="")


def test_the_message_is_built_from_the_verdict(uncalibrated):
    """str(err) is the verdict's message, and each part of it follows a field."""
    for err in uncalibrated.values():
        assert str(err) == err.verdict.message
    v = Verdict(
        "no step here",
        context="fixed-point iteration 3, torque_limits='anderson2007'",
        bottleneck=Bottleneck("SSP_FF", 0.25, ("torque:knee_r:max", "zmp:heel_r"), "bind", 1.5),
        proven=True,
        relaxation="velocity envelope",
        stated=True,
    )
    text = str(InfeasibleError(v))
    assert text == (
        "no step here (fixed-point iteration 3, torque_limits='anderson2007'). The bottleneck "
        "is in SSP_FF at s = 0.2500 (ṡ_max = 1.500 /s), where torque:knee_r:max, zmp:heel_r "
        "bind. Proven on this grid: the velocity envelope relaxation of Anderson's limits has "
        "no step, so Anderson's limits have none."
    )
    unproven = dataclasses.replace(v, proven=False, lower_bound=1.0, upper_bound=0.5)
    assert str(InfeasibleError(unproven)).endswith(
        "Not proven: a step may exist but none was found. Best lower bound: 3.6 km/h (the last "
        "verified step); the velocity envelope relaxation allows up to 1.8 km/h."
    )
    exact = dataclasses.replace(v, relaxation="torque_limits='isometric'", exact=True)
    assert "Proven on this grid: torque_limits='isometric' has no step" in exact.message
    assert dataclasses.replace(v, stated=False).message.endswith("zmp:heel_r bind.")
    conflict = Bottleneck("DSP", 0.1, (), "conflict")
    assert "(no admissible (s̈, ṡ²) at all), where no single row conflict." in str(
        Verdict("x", bottleneck=conflict)
    )
    explained = dataclasses.replace(
        v, explanation=Explanation(strength_scale=1.3, sentences=("Stronger.", "Or not."))
    )
    err = InfeasibleError(explained)
    assert str(err) == v.message + " Stronger. Or not." and err.strength_scale == 1.3
    assert str(InfeasibleError("plain words")) == "plain words"  # a cause alone


def test_the_verdict_survives_a_pickle(uncalibrated):
    """Studies solve in other processes: the error comes back with its verdict."""
    err = uncalibrated["toppra"]
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is InfeasibleError and str(back) == str(err)
    assert back.verdict == err.verdict


def test_a_bad_kind_is_refused():
    with pytest.raises(th.ConfigError, match="Bottleneck.kind"):
        Bottleneck("DSP", 0.1, (), "stuck")
    with pytest.raises(th.ConfigError, match="Certificate.kind"):
        Certificate("hunch")


def _problem(engine):
    """A StepProblem holding only what solving given stages needs (back end, engine)."""
    return StepProblem(None, None, [], [], [], None, LPBackend(), engine, True)


@pytest.mark.parametrize("engine", ["toppra", "socp"])
def test_certify_decides_by_clarabels_typed_status(engine):
    """1 <= s̈ <= 2 and ṡ² <= 10: every motion ends faster than it starts, so no periodic
    step exists, but the controllable sets are not empty: the proof is clarabel's
    (status PrimalInfeasible), whichever engine failed first."""
    stages = constant_row_stages(
        np.array([-1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([-1.0, 2.0, 10.0]), 20
    )
    problem = _problem(engine)
    with pytest.raises(NoStep) as info:
        problem.solve_stages(stages, rescue=True)
    clarabel = Certificate("clarabel", status="PrimalInfeasible")
    assert info.value.verdict.certificate == clarabel
    decision = problem.certify(stages)
    assert decision == Decision(certificate=clarabel) and decision.proven
    with pytest.raises(NoStep) as plain:  # without rescue: only the SOCP engine's own
        problem.solve_stages(stages)
    assert plain.value.verdict.certificate == (None if engine == "toppra" else clarabel)


def test_certify_returns_the_socps_step():
    """-1 <= s̈ <= 1 and ṡ² <= 4 has periodic steps (ṡ² = 4 throughout is one, the fastest):
    certify finds it by the SOCP, as a Decision with a step and no certificate."""
    stages = constant_row_stages(
        np.array([-1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, 4.0]), 20
    )
    decision = _problem("toppra").certify(stages)
    assert decision.certificate is None and not decision.proven
    prof, K, v = decision.step
    np.testing.assert_allclose(prof.x, 4.0, rtol=1e-6)  # clarabel's tolerance 1e-10
    assert v == pytest.approx(4.0, rel=1e-6)
