"""The TOPP-RA engine: analytic time-optimal problems, toppra's own solver, physical checks."""

import math

import numpy as np
import pytest

import topp_human as th
from topp_human.api import solve
from topp_human.constraints import ContactConditions, TorqueLimits
from topp_human.dynamics import PlanarHumanModel
from topp_human.solver.assembly import Stages, build_stages, make_grid
from topp_human.solver.passes import LPBackend, controllable_sets, forward_pass, periodic_profile


def constant_row_stages(rows_u, rows_x, rhs, n, extra=None):
    """Stages of a single-phase problem with constant rows ``a u + b x <= h`` at every point
    (also used by test_verdict.py)."""
    s = np.linspace(0.0, 1.0, n + 1)
    delta = np.diff(s)
    G, h = [], []
    for d in delta:
        start = np.column_stack([rows_u, rows_x])
        end = np.column_stack([rows_u + 2 * d * rows_x, rows_x])
        G.append(np.vstack([start, end, [[0.0, -1.0]]]))
        h.append(np.concatenate([rhs, rhs, [0.0]]))
    return Stages(s, delta, np.zeros(n, int), G, h, np.zeros(n, int), [], [()])


def _trap_stages(n, bound):
    """Stages in the solver's own layout y = [u, x, d] (s̈ = u - d at a stage's start, u + d at
    its end) with the single row ``s̈ <= bound(s)`` at both ends, plus x >= 0."""
    s = np.linspace(0.0, 1.0, n + 1)
    G = [np.array([[1.0, 0.0, -1.0], [1.0, 0.0, 1.0], [0.0, -1.0, 0.0]]) for _ in range(n)]
    h = [np.array([bound(s[i]), bound(s[i + 1]), 0.0]) for i in range(n)]
    return Stages(s, np.diff(s), np.zeros(n, int), G, h, np.zeros(n, int), [], [()])


def _time(x, delta):
    sd = np.sqrt(np.maximum(x, 0.0))
    return float(np.sum(2 * delta / (sd[1:] + sd[:-1])))


def test_point_mass_on_a_line_bang_bang():
    """m L s'' = F, |F| <= F_max, rest to rest: T = 2 sqrt(m L / F_max) (accelerate, brake)."""
    m, L, fmax = 2.0, 3.0, 5.0
    st = constant_row_stages(np.array([m * L, -m * L]), np.zeros(2), np.array([fmax, fmax]), 200)
    be = LPBackend()
    K, fail = controllable_sets(st, (0.0, 0.0), be)
    assert fail is None
    prof = forward_pass(st, 0.0, K, be)
    # the switch is at a grid point (even N) and u is piecewise constant, so the discrete
    # solution is the exact one up to the rows' feasibility relaxation (ROW_TOL = 1e-9 on the
    # rows, which moves the ends of the rest-to-rest profile by ~1e-9 in x): 1e-6 relative
    assert _time(prof.x, st.delta) == pytest.approx(2 * math.sqrt(m * L / fmax), rel=1e-6)
    umax = fmax / (m * L)
    np.testing.assert_allclose(prof.u[:100], umax, rtol=1e-7)
    np.testing.assert_allclose(prof.u[101:-1], -umax, rtol=1e-7)  # stage 100 meets K_101


def test_circle_with_centripetal_limit():
    """Arc of length L, radius R: |m L s''| <= F_t, m L^2 s'^2 / R <= F_n.

    Rest to rest: accelerate to the speed limit, cruise, brake. Periodic: cruise at the limit.
    """
    m, L, R, ft, fn = 1.0, 2.0, 0.5, 4.0, 3.0
    st = constant_row_stages(
        np.array([m * L, -m * L, 0.0]),
        np.array([0.0, 0.0, m * L**2 / R]),
        np.array([ft, ft, fn]),
        400,
    )
    be = LPBackend()
    umax = ft / (m * L)
    xmax = fn * R / (m * L**2)
    sdmax = math.sqrt(xmax)
    t_acc = sdmax / umax
    s_acc = xmax / (2 * umax)
    exact = 2 * t_acc + (1 - 2 * s_acc) / sdmax
    K, _ = controllable_sets(st, (0.0, 0.0), be)
    prof = forward_pass(st, 0.0, K, be)
    # the switches fall between grid points: first-order error in the stage width (1/400)
    assert _time(prof.x, st.delta) == pytest.approx(exact, rel=5e-3)
    prof, _, v = periodic_profile(st, be)
    assert v == pytest.approx(xmax, rel=1e-8)  # ROW_TOL relaxation: 4e-9 here
    assert _time(prof.x, st.delta) == pytest.approx(1 / sdmax, rel=1e-8)


@pytest.fixture(scope="module")
def ssp_stages():
    subject = th.Subject.default()
    model = PlanarHumanModel.from_subject(subject)
    path = th.step_path(subject)
    grids = make_grid(path, 60)
    cons = [TorqueLimits(subject.strength, "isometric"), ContactConditions(0.67)]
    return path, build_stages(model, path, grids, cons)


def test_controllable_sets_agree_with_toppra_seidel(ssp_stages):
    """Single phase without extra variables (SSP_FF): toppra's seidel solver on the same rows.

    toppra's "interpolation" scheme has one s̈ per stage at both ends; ours is that scheme with
    the s̈ half-difference d as an extra column, so with the column dropped (d = 0) our passes
    must reproduce toppra's controllable sets."""
    toppra = pytest.importorskip("toppra")
    from toppra.constraint import DiscretizationType, LinearConstraint
    from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

    path, st = ssp_stages
    idx = np.flatnonzero(st.phase_index == 1)
    grid = st.s[idx[0] : idx[-1] + 2]
    m = (st.G[idx[0]].shape[0] - 1) // 2
    # collocation rows at each grid point (the start rows of each stage, the end rows of the last)
    a = np.array(
        [st.G[i][:m, 0] for i in idx]
        + [st.G[idx[-1]][m : 2 * m, 0] - 2 * st.delta[idx[-1]] * st.G[idx[-1]][m : 2 * m, 1]]
    )
    b = np.array([st.G[i][:m, 1] for i in idx] + [st.G[idx[-1]][m : 2 * m, 1]])
    g = np.array([st.h[i][:m] for i in idx] + [st.h[idx[-1]][m : 2 * m]])

    class Rows(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.discretization_type = DiscretizationType.Interpolation

        def compute_constraint_params(self, _path, gridpoints):
            n = gridpoints.size
            F = np.broadcast_to(np.eye(m), (n, m, m)).copy()
            return canlinear_colloc_to_interpolate(
                a, b, np.zeros_like(a), F, g, None, None, gridpoints
            )

    algo = toppra.algorithm.TOPPRA(
        [Rows()], path.phase("SSP_FF"), gridpoints=grid, solver_wrapper="seidel"
    )
    K_ref = algo.compute_controllable_sets(0.0, 3.0)
    sub = Stages(
        grid,
        np.diff(grid),
        np.zeros(idx.size, int),
        [st.G[i][:, :-1] for i in idx],  # without d: s̈ constant over each stage
        [st.h[i] for i in idx],
        np.zeros(idx.size, int),
        [],
        [()],
    )
    K, fail = controllable_sets(sub, (0.0, 9.0), LPBackend())
    assert fail is None
    # seidel's own tolerance is ~1e-9 absolute on rows of order 100 N
    np.testing.assert_allclose(K, K_ref, rtol=1e-6, atol=1e-7)


@pytest.fixture(scope="module")
def periodic_result():
    # a case with a periodic step on the current path (see docs/status.md for the default)
    return solve(step_length=0.6, torque_limits="isometric", n_grid=100)


def test_periodic_solution_physics(periodic_result):
    r = periodic_result
    assert r.sdot[-1] == pytest.approx(r.sdot[0], rel=1e-9)  # Eq. 33
    assert np.all(r.sdot > 0) and np.all(np.isfinite(r.sdot))
    assert r.average_speed == pytest.approx(0.6 / r.step_time)
    # torques within their limits at the solution's own angles and velocities (solve grid)
    for joint, tau in r.torques.items():
        ok = ~np.isnan(tau)
        lo, hi = r.torque_limits[joint][ok].T
        scale = 1.0 + np.abs(tau[ok])
        assert np.all(tau[ok] >= lo - 1e-6 * scale) and np.all(tau[ok] <= hi + 1e-6 * scale), joint
    # contact conditions: normal forces >= 0 (to the LP rows' relaxation, 1e-9 of the rows'
    # coefficient sums, ~1e-6 N here; stated against body weight)
    weight = 70.0 * 9.81
    for point, f in r.contact_forces.items():
        assert np.all(f[:, 1] >= -1e-8 * weight), point
        assert np.all(
            np.abs(f[:, 0])
            <= 0.67 * np.maximum(f[:, 1], 0)
            + 1e-8 * weight
            + 0.67
            * sum(g[:, 1] for q, g in r.contact_forces.items() if q != point and q[-1] == point[-1])
        ), point
    # whole-body linear momentum: sum of contact forces = sum m (a_com + g)
    subject = th.Subject.default()
    total = sum(f for f in r.contact_forces.values())
    dt = np.diff(r.t)
    coms = {k: v["com"] for k, v in r.links.items()}
    mass = sum(v["mass"] for v in r.links.values())
    com = sum(v["mass"] * coms[k] for k, v in r.links.items()) / mass
    # finite differences of the CoM in time: second-order accurate away from phase switches
    acc = np.gradient(np.gradient(com, r.t, axis=0), r.t, axis=0)
    expected = subject.mass * (acc + np.array([0.0, 9.81]))
    mid = slice(5, -5)
    # the vertical balance holds to the finite-difference error of the CoM acceleration
    err = np.abs(total[mid, 1] - expected[mid, 1]) / (subject.mass * 9.81)
    assert np.median(err) < 0.05
    assert dt.min() > 0


def test_verify_reports_every_family(periodic_result):
    rep = periodic_result.verify(n_dense=6)
    for key in ("torque", "contact", "eom", "torque_grid", "contact_grid", "periodicity"):
        assert key in rep
    assert rep["eom"] < 1e-9
    assert rep["torque_grid"] < 1e-6 and rep["contact_grid"] < 1e-6


def test_isometric_is_faster_than_anderson_without_periodicity():
    iso = solve(step_length=0.6, torque_limits="isometric", n_grid=100, periodic=False)
    anderson = solve(step_length=0.6, torque_limits="anderson2007", n_grid=100, periodic=False)
    assert anderson.iterations > 1
    assert iso.average_speed > anderson.average_speed


def test_default_subject_walks_and_the_papers_strength_model_cannot():
    """The main job: the default subject (gait-calibrated Anderson limits) has a verified
    periodic step at the pattern's own step length; with Anderson's published means
    (``strength_calibration="none"``, the paper's model) no step exists, proven by the velocity
    envelope relaxation, at the end of single support (the push-off, docs/reproduction.md)."""
    r = solve(n_grid=60)
    assert r.path.step_length == r.path.pattern_step_length
    report = r.verify()
    assert report["torque_grid"] < 1e-6 and report["periodicity_grid"] < 1e-6
    with pytest.raises(th.InfeasibleError) as info:
        solve(th.Subject(strength_calibration="none"), n_grid=60, explain=False)
    err = info.value
    assert err.proven is True and err.relaxation
    assert err.phase == "SSP_FR" and 0.9 <= err.s <= 1.0
    assert "torque:ankle_r:min" in err.binding
    assert err.binding[0] in str(err)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"friction": -1.0}, "friction"),
        ({"torque_limits": "hill"}, "torque_limits"),
        ({"n_grid": 3}, "n_grid"),
        ({"solver": "nope"}, "solver"),
        ({"solver": "exact"}, "two-variable stage solver"),
    ],
)
def test_bad_options_are_explained(kwargs, match):
    with pytest.raises(th.ConfigError, match=match):
        solve(**kwargs)


def test_stage_backends_agree():
    """An independent LP back end (scipy's HiGHS) gives the same step as the default (DAQP)."""
    kw = dict(step_length=0.6, torque_limits="isometric", n_grid=100)
    ref = solve(**kw, solver="scipy")
    fast = solve(**kw)
    # both are vertex-exact simplex / active-set solvers; they differ by the rows' feasibility
    # relaxation (1e-9) and the forward pass's rounding retries (x shrunk by <= 1e-5 at a
    # tight controllable bound), so the step times agree to 1e-6 and the profiles to 1e-5
    assert fast.step_time == pytest.approx(ref.step_time, rel=1e-6)
    np.testing.assert_allclose(fast.sdot, ref.sdot, rtol=1e-5)


@pytest.fixture(scope="module")
def anderson_result():
    # velocity-dependent limits with a periodic step (D_s = 0.55 m: see docs/reproduction.md)
    return solve(step_length=0.55, n_grid=200)


def test_anderson_periodic_step(anderson_result):
    r = anderson_result
    assert r.iterations > 1  # the velocity fixed point moved the limits
    assert r.sdot[-1] == pytest.approx(r.sdot[0], rel=1e-9)
    rep = r.verify()
    assert rep["torque_grid"] < 1e-6  # the TRUE Anderson limits at the solution's velocities
    # torque limits reported at the solution's own joint angle and velocity bracket the torques
    for joint, tau in r.torques.items():
        ok = ~np.isnan(tau)
        lo, hi = r.torque_limits[joint][ok].T
        assert np.all(tau[ok] <= hi + 1e-6 * (1 + np.abs(hi))), joint
        assert np.all(tau[ok] >= lo - 1e-6 * (1 + np.abs(lo))), joint
    # the stance ankle is the most saturated actuator of single support (the paper's finding)
    top = max(r.saturation["SSP_FF"].items(), key=lambda kv: kv[1])[0]
    assert top == "torque:ankle_r:max"


def test_anderson_slower_than_isometric(anderson_result):
    iso = solve(step_length=0.55, torque_limits="isometric", n_grid=200)
    assert iso.average_speed > anderson_result.average_speed


def test_no_periodic_step_when_the_path_forces_acceleration():
    """1 <= s'' <= 2 everywhere: from any ṡ(0)^2 = v the step ends at >= v + 2 > v."""
    st = constant_row_stages(
        np.array([-1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([-1.0, 2.0, 10.0]), 50
    )
    with pytest.raises(th.InfeasibleError, match="no periodic step"):
        periodic_profile(st, LPBackend())


def test_periodic_search_below_the_greedy_bound():
    """s'' >= -1 and s'' <= 1 - x: e(v) >= v for all v <= 1, the lowest end l(v) = v - 2 < v.

    The periodic optimum is the fixed point of the free-running profile x' = 2 (1 - x): x = 1.
    """
    st = constant_row_stages(
        np.array([-1.0, 1.0, 0.0]), np.array([0.0, 1.0, 1.0]), np.array([1.0, 1.0, 4.0]), 200
    )
    prof, _, v = periodic_profile(st, LPBackend())
    assert v == pytest.approx(1.0, rel=1e-6)
    np.testing.assert_allclose(prof.x, 1.0, rtol=1e-6)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(step_length=0.6, torque_limits="isometric", n_grid=100),
        dict(n_grid=100),
        dict(n_grid=100, periodic=False),
    ],
)
def test_socp_engine_agrees_with_toppra(kwargs):
    """The whole step as one convex program (global optimum) gives the TOPP-RA step time.

    The SOCP is solved by an interior-point method to a relative gap of 1e-10; TOPP-RA's rows
    carry a 1e-9 feasibility relaxation and the periodic search a 1e-10 bisection tolerance;
    measured differences are ~1e-6, the test allows 1e-5. The fixed point may take one solve
    fewer with the SOCP: its time-optimal iterate can be slower than the previous one by ~1e-7
    (the climb's windows start 1e-7 below the iterate), and the climb then stops at the faster.
    """
    a = solve(**kwargs)
    b = solve(engine="socp", **kwargs)
    assert b.step_time == pytest.approx(a.step_time, rel=1e-5)
    assert abs(b.iterations - a.iterations) <= 1
    np.testing.assert_allclose(b.sdot, a.sdot, rtol=1e-3, atol=1e-4)
    # what is not unique at a given (s̈ mean, ṡ²) -- the s̈ split between a stage's ends and
    # the double-support force distribution -- is chosen the same way after either engine
    # (passes.continuous_accelerations), so the grid-point torques agree too: measured
    # <= 8e-4 N·m with point contacts, 0.18 N·m with the sole patches (double support has
    # three free force components, and the feasibility LP that picks them may return another
    # vertex of a near-degenerate face when (u, x) moves by ~1e-6); allowed 0.5 N·m (4e-3 of
    # 0.1 m g h) -- away from the switch points of s̈: at the grid points within two stages of
    # one the interval of d that keeps s̈ continuous is narrow and moves with (u, x), and the
    # engines' profiles differ by ~1e-7 relatively (measured with the sole patches, 0.6 m
    # isometric: 1.1 N·m and 0.03 in s̈ at the two points before the switch at s = 0.129 on 100
    # stages, 7.6 N·m on 120); there both are verified steps (solve re-checks each)
    switches = np.asarray([*a.switch_points, *b.switch_points])
    ds = float(np.max(np.diff(a.s)))
    away = np.array([np.all(np.abs(switches - si) > 2.5 * ds) for si in a.s])
    assert np.sum(~away) <= 5 * switches.size
    for joint, tau in a.torques.items():
        np.testing.assert_allclose(b.torques[joint][away], tau[away], atol=0.5, err_msg=joint)
    np.testing.assert_allclose(b.sddot[away], a.sddot[away], atol=1e-3)


GROUPS = [(sex, age) for sex in ("male", "female") for age in ("18-25", "55-65", ">65")]


@pytest.mark.parametrize("torque_limits", ["isometric", "anderson2007"])
@pytest.mark.parametrize("sex,age_group", GROUPS)
def test_engines_agree_for_each_anderson_group(sex, age_group, torque_limits):
    """Issue 4: for each of the six Anderson groups both engines reach the same verdict, and
    where a step exists the same step time within 0.1 % (measured: ~1e-6, see the test above).

    Coarse grid (80 stages: on 60 the female 18-25's isometric step fails the dense re-check with
    the sole patches) at the pattern's own step length (its path fit is shipped warm) to keep
    CI fast; the benchmark compares them at the default grid.
    """
    subject = th.Subject(mass=70.0, height=1.70, sex=sex, age_group=age_group)
    kw = dict(n_grid=80, torque_limits=torque_limits, explain=False)
    outcome = {}
    for engine in ("toppra", "socp"):
        try:
            outcome[engine] = solve(subject, engine=engine, **kw).step_time
        except th.InfeasibleError:
            outcome[engine] = None
    if outcome["toppra"] is None or outcome["socp"] is None:
        assert outcome["toppra"] is None and outcome["socp"] is None, outcome
    else:
        assert outcome["socp"] == pytest.approx(outcome["toppra"], rel=1e-3)


def test_socp_engine_reports_infeasibility():
    with pytest.raises(th.InfeasibleError):
        solve(th.Subject(strength_calibration="none"), engine="socp", n_grid=60, explain=False)


def test_toppra_algorithm_with_our_stage_solver_plugin():
    """toppra's own TOPPRA algorithm, driven by our solver-wrapper plugin (extra variables in
    double support), reproduces our controllable sets and our fixed-boundary profile."""
    pytest.importorskip("toppra")
    from topp_human.solver.toppra_plugin import toppra_algorithm

    subject = th.Subject.default()
    model = PlanarHumanModel.from_subject(subject)
    path = th.step_path(subject, step_length=0.55)
    cons = [TorqueLimits(subject.strength, "isometric"), ContactConditions(0.67)]
    st = build_stages(model, path, make_grid(path, 80), cons)
    be = LPBackend()
    K, fail = controllable_sets(st, (0.0, 4.0), be)
    assert fail is None
    algo = toppra_algorithm(st, be)
    K_ref = algo.compute_controllable_sets(0.0, 2.0)  # toppra takes sd bounds: 2**2 = 4
    np.testing.assert_allclose(K, K_ref, rtol=1e-6, atol=1e-8)
    x0 = 0.5 * K[0, 1]
    ours = forward_pass(st, x0, K, be)
    _, sd, _ = algo.compute_parameterization(math.sqrt(x0), math.sqrt(ours.x[-1]))
    # toppra shrinks each next state by max(1e-8, 1e-4 relative) when it meets its bound (its
    # own safety margin, TINY/0.9999 in toppra's forward pass); measured difference 1e-7
    np.testing.assert_allclose(sd**2, ours.x, rtol=1e-5)


def test_minimum_strength_scale_brackets_feasibility():
    """The returned factor walks, and a factor 10 % below it does not (the factor scales every
    active torque and both toe limits, as the search does)."""
    from dataclasses import replace

    kw = dict(step_length=0.55, n_grid=100, grid_tolerance=None)
    k = th.minimum_strength_scale(rtol=0.02, **kw)
    assert 0.25 <= k <= 4.0
    base = th.Subject.default()
    toe = base.strength.toe

    def scaled(f):
        return base.replace(
            strength_scale={key: f for key in base.strength.scale},
            toe_limits=replace(toe, flexion=toe.flexion * f, extension=toe.extension * f),
        )

    solve(scaled(k), **kw)  # feasible
    with pytest.raises(th.InfeasibleError):
        solve(scaled(k / 1.1), **kw)


def test_fixed_point_budget_is_reported():
    """One climb iteration does not reach the fixed point from the start (about 4 % below
    it); the error gives the last verified step's speed as a lower bound. The tangent fixed
    point takes 6 iterations."""
    with pytest.raises(th.ConvergenceError, match="did not converge") as info:
        solve(step_length=0.55, n_grid=100, max_iterations=1)
    assert "lower bound" in str(info.value)
    with pytest.raises(th.ConvergenceError, match="did not converge"):
        solve(step_length=0.55, n_grid=100, max_iterations=2, fixed_point="tangent")


def test_trapezoidal_stages_follow_a_moving_bound_to_second_order():
    """s̈ <= 1 + s from ṡ(0) = 1: the greedy profile is ṡ² = (1 + s)², T = ln 2. With s̈ free to
    differ at a stage's two ends the stages integrate ṡ²' = 2 s̈ exactly at the grid points
    (to ROW_TOL's relaxation, 1e-8 here), and the step time converges to second order (error
    ratio 4.00 per doubling, measured; a constant s̈ per stage must meet the smaller bound, an
    O(Δ) loss, first order)."""
    be = LPBackend()
    errors = []
    for n in (10, 20, 40):
        st = _trap_stages(n, lambda s: 1.0 + s)
        K, _ = controllable_sets(st, (0.0, 1e4), be)
        prof = forward_pass(st, 1.0, K, be)
        np.testing.assert_allclose(prof.x, (1.0 + st.s) ** 2, atol=2e-8)
        errors.append(_time(prof.x, st.delta) / math.log(2.0) - 1.0)
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((3.5 < ratios) & (ratios < 4.5)), (errors, ratios)


@pytest.mark.parametrize("torque_limits", ["anderson2007", "constant"])
def test_doubling_the_default_grid_changes_the_speed_below_0_1_percent(torque_limits):
    """The grid criterion of docs/grid-convergence.md on the documented case (default subject
    at the pattern's own step length): the speed on the default grid and on twice as many
    stages differ by less than 0.1 % (docs/grid-convergence.md has the measured values)."""
    from topp_human.solver.problem import DEFAULT_N_GRID

    v = [
        solve(n_grid=n, torque_limits=torque_limits, explain=False).average_speed
        for n in (DEFAULT_N_GRID, 2 * DEFAULT_N_GRID)
    ]
    assert abs(v[1] / v[0] - 1.0) < 1e-3, v


@pytest.mark.parametrize("linearisation", ["tangent", "secant"])
def test_linearised_limits_are_exact_at_the_reference(linearisation):
    """Both linearisations of the velocity-dependent limits equal the true Anderson limits at
    x = x_ref (so a converged fixed point meets the true limits), and the secant equals the
    static limits at x = 0 (the chord through both)."""
    from topp_human.dynamics.phases import phase_dynamics

    subject = th.Subject.default()
    path = th.step_path(subject, step_length=0.55)
    model = PlanarHumanModel.from_subject(subject)
    _, a, b = path.phases[2]
    dyn = phase_dynamics(model, path, "SSP_FR", np.linspace(a, b, 9))
    torque = TorqueLimits(subject.strength, "anderson2007")
    torque.linearisation = linearisation
    x_ref = np.linspace(0.5, 3.0, 9)  # ṡ² [1/s²]
    rows = torque.rows(dyn, x_ref)
    angles = path.joint_angles(dyn.s, phase="SSP_FR")
    rates = path.joint_angles(dyn.s, deriv=1, phase="SSP_FR")
    for r, joint in enumerate(n.split(":")[1] for n in rows.names[::2]):
        lo, hi = torque.limits(joint, angles[joint], rates[joint] * np.sqrt(x_ref))
        # row 2r: tau <= d + (-Cx) x ... evaluated at x = x_ref gives the true bound
        np.testing.assert_allclose(rows.d[:, 2 * r] - rows.Cx[:, 2 * r] * x_ref, hi, atol=1e-9)
        np.testing.assert_allclose(
            -rows.d[:, 2 * r + 1] + rows.Cx[:, 2 * r + 1] * x_ref, lo, atol=1e-9
        )
        if linearisation == "secant":
            lo0, hi0 = torque.limits(joint, angles[joint], np.zeros(9))
            np.testing.assert_allclose(rows.d[:, 2 * r], hi0, atol=1e-9)
            np.testing.assert_allclose(-rows.d[:, 2 * r + 1], lo0, atol=1e-9)


def test_secant_fallback_when_a_tangent_iteration_is_infeasible():
    """The tangent fixed point (``fixed_point="tangent"``, no longer the default).

    The default subject on the kinematic path (``path_fit="kinematic"``, where the case was
    found) at the pattern's own step length on 60 stages: a tangent-linearised iteration has
    no admissible motion (the tangent under-estimates a convex limit below x_ref); the solver
    redoes it with the secant and converges to a verified step. At D_s = 0.6 m the same grid
    needs no fallback; both are checked against the true limits. The case is the previous
    default model's (point contacts, Winter 1991's calibration): on the sole patches' default the
    tangent iteration needs no fallback at either length."""
    point = th.Subject(foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0),
                       strength_calibration="winter1991")  # fmt: skip
    kw = dict(n_grid=60, explain=False, fixed_point="tangent", path_fit="kinematic")
    r = solve(point, **kw)
    assert r.settings["secant_fallbacks"] == 1
    report = r.verify()
    assert report["torque_grid"] < 1e-6
    assert solve(point, step_length=0.6, **kw).settings["secant_fallbacks"] == 0


def test_no_periodic_step_when_every_start_ends_slower():
    """|s̈| box, ṡ² >= 1.5 at s = 0.5 and ṡ² <= 0.2 at s = 1: every controllable start
    (ṡ(0)² >= 0.5) ends slower than it starts, so no periodic step exists; the error says so
    (before, the search ran on a bracket without a sign change and blamed the opposite)."""
    n = 20
    s = np.linspace(0.0, 1.0, n + 1)
    G, h = [], []
    for i, d in enumerate(np.diff(s)):
        rows = [[1.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [0.0, -1.0]]
        rhs = [1.0, 10.0, 1.0, 10.0, 0.0]
        if i == n // 2:
            rows.append([0.0, -1.0])
            rhs.append(-1.5)
        if i == n - 1:
            rows.append([2.0 * d, 1.0])
            rhs.append(0.2)
        G.append(np.array(rows))
        h.append(np.array(rhs))
    st = Stages(s, np.diff(s), np.zeros(n, int), G, h, np.zeros(n, int), [], [()])
    with pytest.raises(th.InfeasibleError, match="ends slower than it starts"):
        periodic_profile(st, LPBackend())


def test_continuous_accelerations_keep_the_rows_and_jump_only_where_needed(anderson_result):
    """After continuous_accelerations every stage's rows still hold (to twice the passes'
    ROW_TOL = 1e-9 relaxation, relative to the row's scale: the LP back end's own tolerance
    comes on top), applying it again changes nothing, and s̈ jumps at no more grid points than
    the step has switch points and phase boundaries."""
    from topp_human.solver.assembly import end_accelerations
    from topp_human.solver.passes import continuous_accelerations

    r = anderson_result
    stages, prof = r._ctx["stages"], r._ctx["profile"]
    for i, y in enumerate(prof.y):
        G, h = stages.G[i], stages.h[i]
        scale = 1.0 + np.abs(h) + np.abs(G).sum(axis=1)
        assert np.max((G @ y - h) / scale) <= 2e-9
    again = continuous_accelerations(stages, prof, LPBackend())
    for y0, y1 in zip(prof.y, again.y, strict=True):
        np.testing.assert_allclose(y1[-1], y0[-1], atol=1e-7)
    start, end = end_accelerations(prof)
    jumps = int(np.sum(np.abs(start[1:] - end[:-1]) > 1e-6))
    assert jumps <= len(r.switch_points) + 2, (jumps, r.switch_points)


def test_illinois_closes_the_bracket_when_the_secant_is_exact():
    """The periodic search's root finder on f(v) = e - v with a constant end state e (the end
    of a step pinned by a cap): the secant hits the root at once, and one probe just beyond it
    closes the bracket. Without the probe, Illinois fell back to ~30 bisections to 1e-10."""
    from topp_human.solver.passes import _illinois

    calls = []

    def f(v):
        calls.append(v)
        return 0.6258641734769963 - v

    root = _illinois(f, 0.4875, f(0.4875), 0.84, f(0.84), 1e-10, 100)
    assert root == pytest.approx(0.6258641734769963, rel=1e-10)
    assert f(root) >= 0.0
    assert len(calls) <= 6


def test_the_papers_qualitative_findings_that_hold():
    """Issue 11: on the default subject at the pattern's own step length, the findings of the
    paper that hold (docs/reproduction.md explains the ones that do not): the stance ankle is
    the muscle-driven actuator that binds longest over the step, and constant limits (which
    contain Anderson's) walk faster than Anderson's. The slowest ṡ is in SSP_FF on the
    dynamically consistent path, where the stance dorsiflexors hold the heel strike's load
    (docs/dynamic-consistency.md), and with the sole patches on the kinematic path
    (``path_fit="kinematic"``) too (measured); with the paper's point contacts (and the previous
    calibration) it is in SSP_FR on the kinematic path, as in the paper."""
    from topp_human.paper import step_findings

    r = solve()
    f = step_findings(r)
    assert f["most saturated actuator"].startswith("torque:ankle_r:")
    assert f["most restrictive phase"] == "SSP_FF"
    kinematic = step_findings(solve(path_fit="kinematic"))
    assert kinematic["most restrictive phase"] == "SSP_FF"
    point = th.Subject(foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0),
                       strength_calibration="winter1991")  # fmt: skip
    paper_like = step_findings(solve(point, path_fit="kinematic"))
    assert paper_like["most restrictive phase"] == "SSP_FR"
    constant = solve(torque_limits="constant")
    assert constant.average_speed > r.average_speed
    # the step-level shares are the per-phase shares weighted by the phases' durations
    shares = r.step_saturation()
    durations = r.phase_durations
    assert sum(durations.values()) == pytest.approx(r.step_time, rel=1e-9)
    name = f["most saturated actuator"]
    expected = sum(r.saturation[p].get(name, 0.0) * d for p, d in durations.items())
    assert shares[name] == pytest.approx(expected / r.step_time, rel=1e-12)
