"""Numerical robustness at the conditions where TOPP-RA implementations are known to fail.

toppra users report: the path velocity driven to zero at one position (hungpham2511/toppra#44),
failures at the first grid point of the forward pass (#226), and trouble at singular points,
where a constraint's coefficient of s̈ vanishes (zero inertia along the path), and at the
ends of the grid. Here the same conditions are set up on the step path: grid points exactly at
the phase boundaries s_c1 and s_c2, very fine (2000 stages) and very coarse (12-20 stages)
grids, the zero crossings of the s̈ coefficients of the torque rows, step lengths at the edges
of the path's valid range (a nearly straight stance knee), strength just above the threshold
of feasibility, and strengths so small that no step exists. Every solve either passes its own
re-check with finite arrays or raises a typed error that says why.
"""

import numpy as np
import pytest
from test_properties import assert_finite_and_verified

import topp_human as th
from topp_human.errors import VerificationError
from topp_human.solver.search import scaled_subject as _scaled_subject
from topp_human.subject.strength import ACTION_KEYS

STEP = 0.6  # [m], a step length with steps for the default subject (shorter than its own)


@pytest.fixture(scope="module")
def fine():
    """2000 stages: grid points very close to every singular point of the path."""
    return th.solve(step_length=STEP, n_grid=2000)


@pytest.fixture(scope="module")
def regular():
    return th.solve(step_length=STEP, n_grid=200)


def test_phase_boundaries_are_grid_points(regular):
    r = regular
    (_, _, sc1), (_, _, sc2), _ = r.phases
    for sc in (sc1, sc2):
        i = int(np.argmin(np.abs(r.s - sc)))
        assert r.s[i] == sc  # exactly on the grid, shared by both phases
        assert np.isfinite(r.sdot[i]) and r.sdot[i] > 0
        for tau in (r.torques[j][i] for j in ("hip_r", "knee_r", "ankle_r", "hip_l", "knee_l")):
            assert np.isfinite(tau)
    # the rear toe leaves the ground at s_c1: its normal force is zero from there on
    i1 = int(np.argmin(np.abs(r.s - sc1)))
    fz = np.asarray(r.contact_forces["toe_l"])[:, 1]
    assert abs(fz[i1]) < 1e-6 * 9.81 * 70.0
    assert np.all(np.abs(fz[i1 + 1 :]) < 1e-9)
    assert_finite_and_verified(r)


def test_first_and_last_grid_points(regular):
    r = regular
    assert r.s[0] == 0.0 and r.s[-1] == 1.0
    assert r.t[0] == 0.0 and r.t[-1] == pytest.approx(r.step_time)
    assert r.sdot[0] == pytest.approx(r.sdot[-1], rel=1e-9)  # periodic (Eq. 33)
    # s̈ is linear over a stage: sddot[-2] is the last stage's start value, sddot[-1] its end
    # value, and ṡ² integrates it exactly (trapezoidal rule of ṡ²' = 2 s̈)
    ds = r.s[-1] - r.s[-2]
    assert r.sdot[-1] ** 2 - r.sdot[-2] ** 2 == pytest.approx(
        ds * (r.sddot[-2] + r.sddot[-1]),
        rel=1e-6,  # x_N is clipped into K_N by rounding
    )
    for forces in r.contact_forces.values():
        assert np.all(np.isfinite(np.asarray(forces)[[0, -1]]))


def test_very_fine_grid(fine, regular):
    assert_finite_and_verified(fine)
    assert fine.s.size >= 2001
    # the discretisation converges: 200 -> 2000 stages changes the step time by < 2 %
    assert fine.step_time == pytest.approx(regular.step_time, rel=0.02)


def test_zero_inertia_points_are_crossed(fine):
    """The s̈ coefficient of single-support torque rows changes sign: singular points exist
    along the path, and the solution passes through them with finite, positive ṡ."""
    stages = fine._ctx["stages"]
    crossings = 0
    for p, phase in enumerate(stages.phases):
        if phase.name == "DSP":
            continue  # free force components: the s̈ coefficient is not a single number
        idx = np.flatnonzero(stages.phase_index == p)
        names = stages.names[p]
        m = len(names)
        a = np.array([stages.G[i][:m, 0] for i in idx])  # (stages, rows)
        for j, name in enumerate(names):
            if not name.startswith("torque:") or name.startswith("torque:toe"):
                continue
            signs = np.sign(a[:, j])
            flips = np.flatnonzero(signs[:-1] * signs[1:] < 0)
            crossings += flips.size
            for f in flips:
                k = idx[f]
                assert np.isfinite(fine.sdot[k]) and fine.sdot[k] > 0.1 * fine.sdot.max()
    assert crossings > 0


@pytest.mark.parametrize("n_grid", [12, 14, 16, 20, 40])
def test_very_coarse_grids_are_verified_or_explained(n_grid):
    """A coarse grid gives a verified step, an explained infeasibility, or a VerificationError
    (the motion between its grid points breaks a constraint by more than the dense tolerance)
    that names the grid and a finer one; never an unchecked result."""
    try:
        r = th.solve(step_length=STEP, n_grid=n_grid, explain=False)
    except th.InfeasibleError as err:
        assert err.binding and err.phase in ("DSP", "SSP_FF", "SSP_FR")
        assert 0.0 <= err.s <= 1.0
        return
    except VerificationError as err:
        assert f"with n_grid = {n_grid} " in str(err)
        assert f"n_grid = {2 * n_grid}" in str(err)
        assert "between grid points" in str(err)
        return
    assert_finite_and_verified(r)


@pytest.mark.parametrize("n_grid", [12, {"DSP": 4, "SSP_FF": 4, "SSP_FR": 6}])
def test_coarse_grid_failure_names_the_grid(n_grid):
    """12 to 14 stages: no verified step on that grid; the error says the grid is the cause
    (an infeasibility flagged grid_too_coarse, or a failed re-check naming a finer grid). On
    the kinematic path, where the case was found (the smoother dynamically consistent path
    solves on these grids)."""
    with pytest.raises((th.InfeasibleError, VerificationError)) as info:
        th.solve(step_length=STEP, n_grid=n_grid, path_fit="kinematic")
    err = info.value
    if isinstance(err, th.InfeasibleError):
        assert err.grid_too_coarse
        assert f"n_grid = {n_grid} is too coarse" in str(err)
    else:
        assert f"with n_grid = {n_grid} " in str(err) and "try a finer grid" in str(err)


def _edges():
    from topp_human.path.validation import valid_range

    return valid_range(th.Subject.default(), th.step_path().pattern, "rolling")


@pytest.mark.parametrize("side", ["low", "high"])
def test_edges_of_the_valid_step_range(side):
    """Just inside the path's valid range (validation.valid_range, for the default subject
    about 0.14 to 0.77 m): either a valid path with finite derivatives (then a verified step
    or an explained infeasibility) or a PathError that names the valid range."""
    lo, hi = _edges()
    step_length = 1.03 * lo if side == "low" else 0.98 * hi
    try:
        path = th.step_path(None, None, step_length)
    except th.PathError as err:
        assert "valid range" in str(err)
        return
    s = np.linspace(0.0, 1.0, 2001)
    for arr in path.evaluate(s):
        assert np.all(np.isfinite(arr))
    try:
        r = th.solve(step_length=step_length, n_grid=60, explain=False)
    except (th.InfeasibleError, th.PathError) as err:
        # no step: where and why; a path that cannot be built: the valid range
        assert err.binding if isinstance(err, th.InfeasibleError) else "valid range" in str(err)
        return
    assert_finite_and_verified(r)


def test_beyond_the_valid_range_is_a_path_error():
    """Past the upper edge the legs cannot span the step: a PathError that names the range.
    (The lower edge is where the unfitted path's rear leg stops reaching; the fit can still
    repair somewhat shorter steps, so it is no hard limit.)"""
    _, hi = _edges()
    with pytest.raises(th.PathError, match="valid range"):
        th.step_path(step_length=1.2 * hi)


def test_just_above_the_strength_threshold():
    """The weakest subject that still walks (0.1 % above the factor of test_infeasible:
    ``InfeasibleError.strength_scale`` of the every-joint-0.3 subject at 0.55 m, measured
    1.27594 on the default model; it was 3.3274 with point contacts and "winter1991")."""
    weak = th.Subject(strength_scale=dict.fromkeys(ACTION_KEYS, 0.3))
    r = th.solve(_scaled_subject(weak, 1.27594 * 1.001), step_length=0.55, n_grid=80)
    assert_finite_and_verified(r)


def test_slow_single_step_keeps_positive_velocity():
    """periodic=False with every strength factor just above the smallest one with a single
    step (found by bisection): the fastest step is slow somewhere, yet its ṡ stays positive
    and the step time finite (on the kinematic path, where the case was measured)."""
    from topp_human.required import minimum_strength_scale

    kw = dict(step_length=STEP, n_grid=60, periodic=False, path_fit="kinematic")
    k = minimum_strength_scale(th.Subject.default(), **kw)
    weak = th.Subject(strength_scale=dict.fromkeys(ACTION_KEYS, 1.02 * k))
    r = th.solve(weak, **kw)
    assert_finite_and_verified(r)
    # slow somewhere: measured min 0.35 /s, max 1.15 /s (at full strength the min is 1.14)
    assert 0.0 < r.sdot.min() < 0.5 * r.sdot.max()
    assert np.isfinite(r.step_time)


@pytest.mark.parametrize("factor", [0.01, 0.0])
def test_tiny_or_zero_strength_is_explained(factor):
    subject = th.Subject(strength_scale=dict.fromkeys(ACTION_KEYS, factor))
    with pytest.raises(th.InfeasibleError) as info:
        th.solve(subject, step_length=STEP, n_grid=60)
    err = info.value
    assert err.strength_scale is None
    assert "no step even with every strength scale factor multiplied by" in str(err)


def test_zero_toe_torque_is_honoured():
    """Toe limits (0, 0): a passive toe hinge. The step that exists keeps every toe torque at
    zero (the toe rows bind throughout the toe-supported phases) and passes its re-check.
    120 stages: at 60 the sole patches' push-off fails the re-check between grid points."""
    subject = th.Subject(toe_limits=th.subject.strength.ToeLimits(0.0, 0.0))
    try:
        r = th.solve(subject, step_length=STEP, n_grid=120, explain=False)
    except th.InfeasibleError as err:  # a passive toe pins the centre of pressure to the MTP
        assert any("toe" in b or "zmp" in b for b in err.binding)
        return
    assert_finite_and_verified(r)
    for joint in ("toe_r", "toe_l"):
        assert np.nanmax(np.abs(r.torques[joint])) < 1e-6
