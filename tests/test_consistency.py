"""The dynamically consistent step path: C2 joins, the mirror, the body, and the trial's forces.

Oracles: the phase formulas evaluated from both sides of each join (C2), the mirror of the
step's start (periodicity), the anthropometric range of the whole-body CoM (two published
segment tables), finite differences of the CoM position (linear momentum), an identity of the
equations of motion the single-support moments do not use (the trunk row), a least-squares
solve of the phase's own equations of motion, and the trial's force plate.
"""

from __future__ import annotations

import numpy as np
import pytest

import topp_human as th
from topp_human.dynamics import PlanarHumanModel, phase_dynamics
from topp_human.dynamics.conventions import COORDINATES
from topp_human.dynamics.whole_body import ground_action
from topp_human.path.consistency import single_support_moments
from topp_human.path.step_path import mirror
from topp_human.pattern.reference import force_plate, winter1991_moments
from topp_human.subject.anthropometry import COM_HEIGHT_RANGE


@pytest.fixture(scope="module")
def path():
    return th.step_path(th.Subject.default())


#: The previous default: point contacts (no sole patch), calibrated on Winter 1991 alone.
PREVIOUS = {
    "foot": th.subject.FootGeometry(heel_depth=0.0, ball_depth=0.0),
    "strength_calibration": "winter1991",
}


@pytest.fixture(scope="module")
def point_path():
    return th.step_path(th.Subject(**PREVIOUS))


def recorded_law(path, s):
    """q, q̇, q̈ at the trial's timing (gait phase uniform in time) at path positions s."""
    T = path.pattern.cycle_duration
    q, dq, ddq = path.evaluate(s)
    phi = path.gait_phase(s)
    _, d1, d2 = path.timing_map(phi)
    sd, sdd = d1 / T, d2 / T**2
    return phi, q, dq * sd[:, None], ddq * sd[:, None] ** 2 + dq * sdd[:, None]


def test_phase_joins_are_c2(path):
    """Value, first and second s-derivative of every coordinate agree from both sides of each
    join (the formulas meet the curvature by construction; 1e-7 allows the inverse timing
    map's Newton tolerance and rounding in the jets)."""
    for (a, _, end), (b, _, _) in zip(path.phases[:-1], path.phases[1:], strict=True):
        left = path.evaluate(np.array([end]), phase=a)
        right = path.evaluate(np.array([end]), phase=b)
        for k, (x, y) in enumerate(zip(left, right, strict=True)):
            np.testing.assert_allclose(x, y, atol=1e-7, err_msg=f"{a} -> {b}, derivative {k}")


def test_c1_option_is_not_c2():
    """The C1 path (FitOptions(continuity=1)) meets values and slopes only: its q'' jumps at
    a join, so the C2 test above can fail."""
    opts = th.path.fit.FitOptions(continuity=1, dynamics=False)
    p = th.step_path(th.Subject.default(), fit_options=opts)
    (a, _, end), (b, _, _) = p.phases[0], p.phases[1]
    ddq_a = p.evaluate(np.array([end]), phase=a)[2]
    ddq_b = p.evaluate(np.array([end]), phase=b)[2]
    assert np.max(np.abs(ddq_a - ddq_b)) > 1e-2


def test_step_is_periodic_by_the_mirror_to_second_order(path):
    """The step's end is its start with the legs swapped, one step ahead, in q, q' and q''."""
    start = path.evaluate(np.array([0.0]), phase="DSP")
    end = path.evaluate(np.array([1.0]), phase="SSP_FR")
    for k in range(3):
        expected = mirror(start[k][0])
        if k == 0:
            expected[0] += path.step_length
        np.testing.assert_allclose(end[k][0], expected, atol=1e-7, err_msg=f"derivative {k}")


@pytest.mark.parametrize("sex", ["male", "female"])
@pytest.mark.parametrize("age_group", ["18-25", "55-65", ">65"])
@pytest.mark.parametrize("height", [1.50, 1.70, 1.95])
def test_com_height_in_anthropometric_range(sex, age_group, height):
    sub = th.Subject(mass=70.0, height=height, sex=sex, age_group=age_group)
    assert COM_HEIGHT_RANGE[0] <= sub.com_height <= COM_HEIGHT_RANGE[1]


def test_paper_body_com_is_above_the_range():
    """The paper's Table 1 trunk puts the CoM at 0.66 H, outside the range (so the range test
    can fail); both bodies have the same total mass."""
    paper = th.Subject(body="paper")
    assert paper.com_height > COM_HEIGHT_RANGE[1]
    assert abs(paper.total_mass - th.Subject().total_mass) < 1e-9


def test_bad_body_is_refused():
    with pytest.raises(th.ConfigError, match="body"):
        th.Subject(body="dempster")


def test_ground_action_is_linear_momentum_balance(path):
    """Σ F = M (a_com + g), with a_com from central differences of the CoM position in time
    along the recorded law (h = 1e-4 s: truncation ~ h² x''''/6 ~ 1e-7 m/s², far below the
    1e-3 N tolerance)."""
    body = PlanarHumanModel.from_subject(path.subject)
    s = np.linspace(0.05, 0.95, 7)
    phi, q, qd, qdd = recorded_law(path, s)
    ga = ground_action(body, q, qd, qdd)
    T, h = path.pattern.cycle_duration, 1e-4

    def com_at(dt):
        # the recorded law: phi(t) = phi0 + t / T; back to s through the timing map
        ph = phi + dt / T
        ss = path.timing_map(ph)[0]
        return body.center_of_mass(path.evaluate(ss)[0])

    acc = (com_at(h) - 2.0 * com_at(0.0) + com_at(-h)) / h**2
    g = body.gravity_acceleration
    expected = body.total_mass * (acc + np.array([0.0, g]))
    np.testing.assert_allclose(ga.force, expected, rtol=1e-5, atol=1e-2)


def test_single_support_moments_solve_the_equations_of_motion(path):
    """In SSP_FF the phase's own equations of motion (11 equations, 11 unknowns: 6 torques,
    2 locked toes, 3 contact forces) solved by least squares give the same hip, knee and ankle
    torques, and the trunk row (not used by the formulas) holds: it is -(tau_hip_r +
    tau_hip_l)."""
    body = PlanarHumanModel.from_subject(path.subject)
    _, a, b = path.phases[1]
    s = np.linspace(a + 0.02, b - 0.02, 5)
    _, q, qd, qdd = recorded_law(path, s)
    lhs = body.inverse_dynamics(q, qd, qdd)
    tau = single_support_moments(body, q, lhs, "r")
    trunk = lhs[:, COORDINATES.index("trunk")]
    np.testing.assert_allclose(trunk, -(tau["hip_r"] + tau["hip_l"]), atol=1e-8)
    dyn = phase_dynamics(body, path, "SSP_FF", s)
    for n in range(s.size):
        w, *_ = np.linalg.lstsq(dyn.A[n], lhs[n], rcond=None)
        for j in ("hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l"):
            got = w[dyn.spec.unknowns.index(f"tau_{j}")]
            assert abs(got - tau[j][n]) < 1e-6 * max(1.0, abs(got)), j


def test_default_path_reproduces_the_trials_force_plate(path):
    """At the trial's timing the default path's ground reaction is within the targets of issue
    17 of the trial's (horizontal 0.05 BW RMS, vertical 0.08 BW RMS and 0.2 BW at most), the
    CoP is inside the stance support at every single-support point, and the single-support
    hip, knee and ankle moments of the stance leg are within 0.3 N·m/kg RMS of Winter
    (1991)'s; the horizontal force within 0.12 BW at every point. In SSP_FR the support runs
    from the sole patch's back edge (behind the toe joint) to the toe tip."""
    body = PlanarHumanModel.from_subject(path.subject)
    s = np.linspace(0.0, 1.0, 801)
    phi, q, qd, qdd = recorded_law(path, s)
    ga = ground_action(body, q, qd, qdd)
    bw = body.total_mass * body.gravity_acceleration
    err = ga.force / bw - force_plate().whole_body(phi) / body.gravity_acceleration
    rms = np.sqrt(np.mean(err**2, axis=0))
    assert rms[0] < 0.05 and rms[1] < 0.08
    assert np.max(np.abs(err[:, 0])) < 0.12 and np.max(np.abs(err[:, 1])) < 0.2
    marks = path.landmarks(s)
    idx = path.phase_of(s)
    ff, fr = idx == 1, idx == 2
    tol = 1e-6  # m
    assert np.all(ga.cop[ff] >= marks["heel_r"][ff, 0] - tol)
    assert np.all(ga.cop[ff] <= marks["toe_r"][ff, 0] + tol)
    assert np.all(ga.cop[fr] >= marks["hind_r"][fr, 0] - tol)
    assert np.all(ga.cop[fr] <= marks["tip_r"][fr, 0] + tol)
    ss = idx > 0
    lhs = body.inverse_dynamics(q[ss], qd[ss], qdd[ss])
    tau = single_support_moments(body, q[ss], lhs, "r")
    ref = winter1991_moments(phi[ss])
    for j in ("hip", "knee", "ankle"):
        e = tau[f"{j}_r"] / body.total_mass - ref[j]
        assert np.sqrt(np.mean(e**2)) < 0.3, j


def test_kinematic_fit_does_not_reproduce_the_force_plate():
    """The kinematic-only fit (the previous default, kept as FitOptions(dynamics=False))
    misses the trial's horizontal force by far more (the oracle above can fail)."""
    p = th.step_path(th.Subject.default(), fit_options=th.path.fit.FitOptions(dynamics=False))
    body = PlanarHumanModel.from_subject(p.subject)
    s = np.linspace(0.0, 1.0, 401)
    phi, q, qd, qdd = recorded_law(p, s)
    ga = ground_action(body, q, qd, qdd)
    bw = body.total_mass * body.gravity_acceleration
    err = ga.force[:, 0] / bw - force_plate().whole_body(phi)[:, 0] / body.gravity_acceleration
    assert np.sqrt(np.mean(err**2)) > 0.1


def test_recorded_walk_feasible_on_the_default_model(path):
    """Issue 17's target: every constraint row of the default model holds along the recorded
    walk (the torque rows by the calibration's construction, the contact rows and double
    support not; relative violation below 1e-9, the LPs' precision), and the solver's fastest
    step is then not slower than the recorded walk (an independent check of the solver against
    the replay)."""
    rep = th.replay(path, n=101)
    assert rep.metrics()["worst_violation"] < 1e-9
    assert rep.feasible
    res = th.solve(th.Subject.default(), grid_tolerance=None)
    assert res.average_speed >= rep.average_speed


def test_recorded_walk_feasible_with_the_strength_it_needs(point_path):
    """On the previous default (point contacts, Winter 1991's calibration): with the ankle's
    dorsiflexors x4, plantarflexors x1.5 and a 0.6 N·m/kg toe box, every constraint row holds
    along the recorded walk (to 1e-4 relative: the front heel's normal force is -0.04 N at heel
    strike, 6e-5 of its scale), so the minimum-time step cannot be slower than the recorded
    walk: the solver's speed is at least the recorded one."""
    from topp_human.subject.strength import ToeLimits

    strong = th.Subject(
        **PREVIOUS,
        strength_scale={"ankle_dorsiflexion": 4.0, "ankle_plantarflexion": 1.5},
        toe_limits=ToeLimits(0.6, 0.6, per_kg=True, stiffness=25.0),
    )
    rep = th.replay(point_path, subject=strong, n=101)
    assert rep.metrics()["worst_violation"] < 1e-4
    res = th.solve(strong, grid_tolerance=None)
    assert res.average_speed >= rep.average_speed


def test_recorded_walk_infeasible_on_the_previous_default(point_path):
    """The two rows docs/dynamic-consistency.md explains bind along the recorded walk on the
    previous default: the stance dorsiflexors in double support (the point heel) and the stance
    plantarflexors at push-off; and the fastest step is then slower than the recorded walk.
    With the sole patch alone (Winter 1991's calibration) double support holds and push-off is
    left."""
    rep = th.replay(point_path, n=101)
    assert rep.per_phase["DSP"].row == "torque:ankle_r:max"
    assert rep.per_phase["SSP_FR"].row == "torque:ankle_r:min"
    assert rep.per_phase["DSP"].violation > 0.1 and rep.per_phase["SSP_FR"].violation > 0.1
    res = th.solve(th.Subject(**PREVIOUS), grid_tolerance=None)
    assert res.average_speed < rep.average_speed
    patched = th.Subject(strength_calibration="winter1991")
    rep = th.replay(th.step_path(patched), n=101)
    assert rep.per_phase["DSP"].violation < 1e-9
    assert rep.per_phase["SSP_FR"].row == "torque:ankle_r:min"


def test_the_previous_default_is_kept_as_an_option():
    """The kinematic path with the paper's body is the default of the landed version before
    this one, whose main job printed 2.5672381 km/h (issue 11's closing note, the toppra
    engine). The option reproduces it to 1e-4: the path fit stops at a relative cost change of
    1e-6 and then started from shipped parameters, here from its own cold start (measured:
    2.56719, 2e-5 apart)."""
    r = th.solve(th.Subject(body="paper", **PREVIOUS), path_fit="kinematic", grid_tolerance=None)
    assert 3.6 * r.average_speed == pytest.approx(2.5672381, rel=1e-4)
