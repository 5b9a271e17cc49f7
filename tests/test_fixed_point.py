"""The velocity fixed point: verified iterates, proofs of infeasibility, relaxations.

Oracles (none derived from the code under test):

* every iterate of the climb is re-checked here against the true Anderson limits
  (``TorqueLimits.limits`` at the iterate's own joint velocities), from its stage solutions;
* the earlier tangent fixed point, an independent iteration, converges to the same step;
* a relaxation's admissible set contains Anderson's, so its speed can only be higher, and
  the constant limits contain the relaxation's;
* a proof of infeasibility is checked by brute force: at the stage it names, no ṡ² on a
  dense log grid admits any motion under the true limits;
* (in tests/test_properties.py, with the project's hypothesis profiles) a property over
  subjects, step lengths and strength scales.

Every model choice is passed explicitly (``PATH``: the contact model and the pattern), so the
tests keep their meaning if a default changes; no speed computed by the code is hard-coded.
"""

from __future__ import annotations

import numpy as np
import pytest

import topp_human as th
from topp_human.constraints import TorqueLimits
from topp_human.dynamics.conventions import JOINT_ANGLE_JACOBIAN, JOINTS, joint_angles
from topp_human.solver.assembly import end_accelerations

#: Every solve of this file names its model choices.
PATH = dict(rear_toe="rolling", pattern="winter2009")
GROUPS = [(s, a) for s in ("male", "female") for a in ("18-25", "55-65", ">65")]
#: LP rows hold to ~1e-9 of their size; the engine accepts iterates to 1e-7 of 0.1 m g h.
TRUE_TOL = 1e-7


def true_violation(stages, profile, strength, toe="limited"):
    """Largest violation of the true limits at the grid points, relative to 0.1 m g h.

    Each grid point is checked with both stages that meet there: the torques are rebuilt from
    the stage solutions y = [u, x, z_start, z_end, d] through the phase's elimination
    w = Wu s̈ + Wx x + Wc + Nz z, at s̈ = u - d (stage start) and u + d (stage end)."""
    limits = TorqueLimits(strength, "anderson2007", toe=toe)
    jac = np.asarray(JOINT_ANGLE_JACOBIAN).T
    u_start, u_end = end_accelerations(profile)
    worst = 0.0
    first = 0
    for ph in stages.phases:
        n = ph.s.size
        theta = joint_angles(ph.dyn.q)
        dtheta = ph.dyn.dq @ jac
        for j in range(n - 1):
            i = first + j
            y = np.asarray(profile.y[i], dtype=float)
            k = int(stages.k[i])
            for end, (jj, acc, z) in enumerate(
                ((j, u_start[i], y[2 : 2 + k]), (j + 1, u_end[i], y[2 + k : 2 + 2 * k]))
            ):
                x = max(float(profile.x[i + end]), 0.0)
                e = ph.elim
                w = e.Wu[jj] * acc + e.Wx[jj] * x + e.Wc[jj] + (e.Nz[jj] @ z if k else 0.0)
                for col, joint in enumerate(ph.dyn.spec.actuated):
                    q = JOINTS.index(joint)
                    lo, hi = limits.limits(joint, theta[jj, q], dtheta[jj, q] * np.sqrt(x))
                    excess = max(float(w[col] - hi), float(lo - w[col]))
                    worst = max(worst, excess / (0.1 * strength.torque_unit))
        first += n - 1
    return worst


def test_every_iterate_is_a_verified_step_and_speeds_never_fall():
    """Default subject at D_s = 0.55 m: each climb iterate meets the true limits at every grid
    point (checked here from its stage solutions) and no iterate is slower than the previous
    one (equal within 1e-9, the LP rows' tolerance)."""
    seen = []
    subject = th.Subject.default()
    r = th.solve(subject, step_length=0.55, n_grid=100, explain=False, callback=seen.append, **PATH)
    assert len(seen) >= 2
    for it in seen:
        assert true_violation(it.stages, it.profile, subject.strength) <= TRUE_TOL
    times = [it.step_time for it in seen]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(times, times[1:], strict=False))
    assert r.step_time <= times[0] * (1 + 1e-9)
    assert r.settings["fixed_point"] == "restriction"
    assert r.verify()["torque_grid"] < 1e-6


def test_restriction_and_tangent_fixed_points_agree():
    """Default subject at D_s = 0.55 m, 100 stages: the earlier tangent iteration (6
    iterations, unverified iterates) and the climb converge to the same step. Both stop at
    max |Δṡ|/ṡ < 1e-6, so their step times agree to that order (measured: 3e-8)."""
    kw = dict(step_length=0.55, n_grid=100, explain=False, **PATH)
    a = th.solve(**kw)
    b = th.solve(fixed_point="tangent", **kw)
    assert b.settings["fixed_point"] == "tangent"
    assert a.step_time == pytest.approx(b.step_time, rel=1e-6)
    np.testing.assert_allclose(a.sdot, b.sdot, rtol=1e-4)


def test_engines_agree_on_the_climb():
    """The SOCP engine solves the same restricted rows at every iterate: the step times of
    both engines agree to 1e-6 (interior-point gap 1e-10, rows to 1e-9; measured 1.5e-9).
    100 stages: at 60 and 80 the sole patches' push-off fails the re-check between grid
    points."""
    kw = dict(step_length=0.55, n_grid=100, explain=False, **PATH)
    a = th.solve(**kw)
    b = th.solve(engine="socp", **kw)
    assert b.step_time == pytest.approx(a.step_time, rel=1e-6)


def _stage_admits_motion(subject, step_length, s, n_grid, xs):
    """Brute force: at the stage starting nearest to s, for which ṡ² in xs does some (s̈, d,
    free forces) satisfy every row with the TRUE limits evaluated at that ṡ² (tangents at x
    are exact at x)?"""
    from topp_human.constraints import ContactConditions
    from topp_human.dynamics import PlanarHumanModel
    from topp_human.solver.assembly import build_stages, make_grid, prepare_phases
    from topp_human.solver.fixed_point import per_phase
    from topp_human.solver.passes import LPBackend, u_range

    path = th.step_path(subject, step_length=step_length, **PATH)
    model = PlanarHumanModel.from_subject(subject)
    grids = make_grid(path, n_grid)
    prepared = prepare_phases(model, path, grids)
    cons = [TorqueLimits(subject.strength), ContactConditions(0.67)]
    n = sum(g.size for g in grids) - len(grids) + 1
    out = []
    for x in xs:
        stages = build_stages(
            model, path, grids, cons, per_phase(prepared, np.full(n, x)), prepared
        )
        i = int(np.argmin(np.abs(stages.s[:-1] - s)))
        out.append(u_range(stages, i, x, LPBackend()) is not None)
    return np.array(out)


@pytest.mark.parametrize(
    "subject,step_length",
    [
        # the static limits have a step, Anderson's (velocity-dependent) limits have none
        pytest.param(th.Subject(sex="female"), None, id="young-female"),
        pytest.param(th.Subject(strength_calibration="none"), None, id="anderson-means"),
        # the static limits have a step and so do Anderson's, found by the climb
        pytest.param(th.Subject(age_group=">65"), 0.6, id="male-over-65"),
    ],
)
def test_issue_cases_give_a_verified_step_or_a_proof(subject, step_length):
    """Cases like issue 12's, where the static limits (theta_dot = 0) have a step. (The issue's
    own two cases were defined on the earlier step path, foot geometry and toe limits, which
    no longer exist.) Either the climb returns a step (it must meet the true limits and be no
    faster than the velocity envelope), or the error is a proof that names its relaxation;
    then brute force at the stage it names confirms that no ṡ² in [1e-4, 30] 1/s² admits any
    motion there under the true limits."""
    kw = dict(step_length=step_length, n_grid=100, explain=False, **PATH)
    static = th.solve(subject, velocity_dependent=False, **kw)
    assert static.average_speed > 0
    try:
        r = th.solve(subject, **kw)
    except th.InfeasibleError as err:
        assert err.proven
        assert err.relaxation == "velocity envelope"
        assert "velocity envelope" in str(err) and "Proven on this grid" in str(err)
        assert err.phase in ("DSP", "SSP_FF", "SSP_FR") and err.binding
        xs = np.geomspace(1e-4, 30.0, 25)
        admits = _stage_admits_motion(subject, step_length, err.s, kw["n_grid"], xs)
        if np.any(admits):
            # the stage admits some motion by itself: the proof is that none of it reaches
            # the end of the step (bound tightening), which a pointwise test cannot show; the
            # same proof must then hold on the doubled grid (no discretisation artefact)
            assert "reaches the rest of the step" in str(err)
            with pytest.raises(th.InfeasibleError) as finer:
                th.solve(subject, **{**kw, "n_grid": 200})
            assert finer.value.proven and finer.value.phase == err.phase
        return
    assert true_violation(r._ctx["stages"], r._ctx["profile"], subject.strength) <= TRUE_TOL
    envelope = th.velocity_envelope(subject, step_length=step_length, n_grid=100, **PATH)
    assert r.average_speed <= envelope.speed * (1 + 1e-9)


@pytest.mark.parametrize(
    "age_group,n_grid",
    [
        pytest.param(">65", 200, id="male-over-65-200-stages"),
        pytest.param("55-65", 100, id="male-55-65-100-stages"),
    ],
)
def test_climb_does_not_stall_on_a_solver_point_outside_its_rows(age_group, n_grid):
    """Cases where the climb used to stall ("no verified step after 6 redos", then
    ConvergenceError) although the neighbouring grids have a step: DAQP returned the optimal
    s̈ of a degenerate double-support stage with its free force components off, so the point
    violated its own (restricted) torque row by ~2e-5 N·m and the exact re-check rejected it at
    every redo, however narrow the window. Such points are now re-solved by HiGHS
    (``backends.row_excess``). The climb must return a step whose every iterate meets the true
    limits, whose speeds never fall, and which is no faster than the velocity envelope. The
    cases were found on the kinematic path (``path_fit="kinematic"``), kept here as they were
    (on the dynamically consistent path the male >65 has no step at 0.6 m, proven)."""
    subject = th.Subject(age_group=age_group)
    kw = dict(step_length=0.6, n_grid=n_grid, path_fit="kinematic", **PATH)
    seen = []
    r = th.solve(subject, explain=False, callback=seen.append, **kw)
    for it in seen:
        assert true_violation(it.stages, it.profile, subject.strength) <= TRUE_TOL
    times = [it.step_time for it in seen]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(times, times[1:], strict=False))
    assert true_violation(r._ctx["stages"], r._ctx["profile"], subject.strength) <= TRUE_TOL
    check = r.verify()
    assert max(v for k, v in check.items() if k.endswith("_grid")) < 1e-6
    envelope = th.velocity_envelope(subject, **kw)
    assert r.average_speed <= envelope.speed * (1 + 1e-9)


def test_a_stalled_climb_says_so(monkeypatch):
    """When no step of a climb iteration passes the re-check, even with narrower windows, the
    ConvergenceError says that the climb stalled (not "raise max_iterations") and gives the
    last verified step's speed. Forced here by failing every re-check after the start's."""
    import topp_human.solver.fixed_point as fp

    real = fp._verified
    calls = []

    def failing(problem, stages, prof, K, v):
        state, viol = real(problem, stages, prof, K, v)
        calls.append(state.violation)
        if len(calls) > 1:  # the start passes, every climb iterate fails
            state.violation = 1e-3
            viol = np.full_like(viol, 1e-3)
        return state, viol

    monkeypatch.setattr(fp, "_verified", failing)
    with pytest.raises(th.ConvergenceError, match="stalled at climb iteration 1") as info:
        th.solve(step_length=0.55, n_grid=40, explain=False, **PATH)
    assert "raising max_iterations will not help" in str(info.value)
    assert "km/h (a lower bound on the speed)" in str(info.value)
    assert len(calls) == 1 + fp.MAX_REDOS + 1


def test_a_failure_that_proves_nothing_says_so(monkeypatch):
    """When no start is found and the relaxation has a step, the error is not a proof: its
    message says "a step may exist but none was found" and gives the bounds. Forced here by
    giving the search no start windows at all."""
    import topp_human.solver.strategies as strategies  # the fixed point that uses them

    monkeypatch.setattr(strategies, "static_candidates", lambda *a, **k: iter(()))
    monkeypatch.setattr(strategies, "envelope_candidates", lambda *a, **k: iter(()))
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(step_length=0.55, n_grid=40, explain=False, **PATH)
    err = info.value
    assert not err.proven
    assert "a step may exist but none was found" in str(err)
    assert err.lower_bound is None and err.upper_bound > 0
    assert err.relaxation == "velocity envelope"


def test_static_and_isometric_infeasibility_is_exact_for_the_model():
    """A model without velocity dependence is decided by its own solve: a proof naming it.
    The extensors at 0.2: on the default model (sole patches, the trial's calibration) 0.3
    still has a static-limits step at 0.55 m on 40 stages (measured 0.82 m/s), 0.2 has none."""
    weak = th.Subject.default().replace(
        strength_scale={k: 0.2 for k in ("hip_extension", "knee_extension", "ankle_plantarflexion")}
    )
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(weak, step_length=0.55, n_grid=40, explain=False, velocity_dependent=False, **PATH)
    assert info.value.proven and "static limits" in info.value.relaxation


def test_relaxations_are_ordered_for_every_group():
    """speed(Anderson) <= speed(velocity envelope) <= speed(constant), for every group with a
    step at D_s = 0.55 m, on a coarse grid (120 stages; at 60 the sole patches' push-off fails
    the re-check between grid points): on any one grid the envelope's
    admissible set contains every Anderson step (its rows bound the true limits from outside
    over windows that every step respects) and the constant box contains the envelope's rows
    (its angles and velocities include theirs), and both optima are global (convex problems),
    so the order holds on every grid. The static limits are reported beside them but are no
    relaxation (the eccentric factor exceeds 1), so nothing is asserted about them."""
    kw = dict(step_length=0.55, n_grid=120, explain=False, **PATH)
    found = 0
    for sex, age in GROUPS:
        subject = th.Subject(sex=sex, age_group=age)
        try:
            result = th.solve(subject, **kw)
        except th.InfeasibleError as err:  # (the speed windows are then checked elsewhere)
            assert err.proven or "a step may exist" in str(err)
            continue
        found += 1
        anderson = result.average_speed
        env = th.velocity_envelope(subject, step_length=0.55, n_grid=120, **PATH)
        constant = th.solve(subject, torque_limits="constant", **kw).average_speed
        assert anderson <= env.speed * (1 + 1e-9) <= constant * (1 + 2e-9)
        # the windows hold every Anderson step: this one too (they are widened by 1e-7)
        x = result.sdot**2
        assert np.all(x >= env.lb * (1 - 1e-6) - 1e-9) and np.all(x <= env.ub * (1 + 1e-6))
    assert found >= 2  # the young groups walk at this step length


def _population_young_man(index):
    """The population study's young man ``index`` (the default body, calibration "young")."""
    from topp_human.studies import monte_carlo as P

    strength = P.person_strength(
        "male", "18-25", P.draw("male", "18-25", index), mass=70.0, height=1.70, calibration="young"
    )
    return P.with_strength(th.Subject(mass=70.0, height=1.70, sex="male", age_group="18-25"),
                           strength)  # fmt: skip


def test_a_stalled_stop_needs_the_rows_that_bind_the_step_on_the_true_limits(monkeypatch, caplog):
    """The stalled stop (an iterate no faster than the last accepted step, to within STALLED,
    its change above tol) assumes, like the superlinear stop, that only the true limits hold
    the step back: where a row that binds it lies further inside them than BINDING_GAP, the
    climb goes on. Forced here on the default step (100 stages, no grid check): with
    SAME_TIME = -1 no iterate is ever accepted and with STALLED = 1 every one is a stall, so
    the climb's first iterate stalls at the start. With the gap allowed (BINDING_GAP = inf)
    the climb stops there, converged, at the start (no change recorded); with a gap of 1,
    above BINDING_GAP, it climbs on, asks for the gap of the start at every stall, and ends
    without converging (ConvergenceError)."""
    import logging

    from topp_human.solver import fixed_point as F

    kw = dict(explain=False, grid_tolerance=None, **PATH)  # the default step, 100 stages
    monkeypatch.setattr(F, "SAME_TIME", -1.0)
    monkeypatch.setattr(F, "STALLED", 1.0)
    monkeypatch.setattr(F, "BINDING_GAP", np.inf)
    stopped = th.solve(**kw, max_iterations=3)
    assert stopped.settings["climb_changes"] == ()  # stopped at the start, on its first stall
    monkeypatch.setattr(F, "BINDING_GAP", 5e-6)
    asked = []

    def held_back(problem, state):
        asked.append(state)
        return 1.0

    monkeypatch.setattr(F, "binding_gap", held_back)
    with caplog.at_level(logging.INFO, logger=F.__name__):
        with pytest.raises(th.ConvergenceError):
            th.solve(**kw, max_iterations=3)
    assert len(asked) == 3  # one stall per iteration, every one at the start
    assert all(state is asked[0] for state in asked)
    refused = [r for r in caplog.records if r.getMessage().startswith("climb (stalled): a row")]
    assert len(refused) == 3


def test_a_superlinear_stop_needs_the_rows_that_bind_the_iterate_on_the_true_limits(monkeypatch):
    """The population's young man 9: his sixth change (1.7e-4) fell 500 times below the fifth
    (0.085), so change² / previous change (3.4e-7) put the next below tol, but a chord to the
    far window top of that iteration bound it (gap 1.1e-5): the next change was 1.1e-5 and the
    climb stopped 9.5e-6 below its fixed point in speed. The oracle is the climb without the
    superlinear stop (only max |Δṡ|/ṡ < tol ends it): the same iterates, so the same speed."""
    from topp_human.solver import fixed_point as F

    subject = _population_young_man(9)
    kw = dict(explain=False, grid_tolerance=None)
    r = th.solve(subject, **kw)
    monkeypatch.setattr(F, "SUPERLINEAR", 0.0)  # no early stop: the tol stop alone
    to_tol = th.solve(subject, **kw)
    assert r.average_speed == to_tol.average_speed
    assert r.settings["climb_changes"] == to_tol.settings["climb_changes"]
    assert r.settings["climb_changes"][-1] < 1e-6  # it ended on the tol stop
    monkeypatch.undo()
    monkeypatch.setattr(F, "BINDING_GAP", np.inf)  # the stop as it was before the gap
    early = th.solve(subject, **kw)
    assert len(early.settings["climb_changes"]) < len(r.settings["climb_changes"])
    assert early.average_speed < r.average_speed * (1.0 - 5e-6)  # measured 9.5e-6 below
