"""The step path: contacts that stay put, exact derivatives, continuity, periodicity."""

import numpy as np
import pytest

import topp_human as th
from topp_human.dynamics import PlanarHumanModel
from topp_human.dynamics import joint_angles as dyn_joint_angles
from topp_human.path import COORDINATES, PHASES, mirror

CONTACT_TOL = 1e-9  # [m] the requirement; the construction is exact up to rounding


@pytest.fixture(scope="module", params=["flat", "rolling"])
def path(request):
    """The default path with the paper's flat rear toe in DSP, and with the rolling one."""
    return th.step_path(th.Subject.default(), rear_toe=request.param)


def _grid(path, name, n=300):
    _, a, b = next(p for p in path.phases if p[0] == name)
    return np.linspace(a, b, n)


def test_phases_are_ordered_and_cover_the_step(path):
    names = [p[0] for p in path.phases]
    assert names == list(PHASES)
    assert path.phases[0][1] == 0.0 and path.phases[-1][2] == 1.0
    for (_, _, end), (_, start, _) in zip(path.phases[:-1], path.phases[1:], strict=True):
        assert end == start
    s_c1, s_c2 = path.phases[0][2], path.phases[1][2]
    assert 0.0 < s_c1 < s_c2 < 1.0


def test_fixed_contacts_stay_put(path):
    c = path.contacts
    # DSP: front (right) heel fixed, rear (left) toe joint fixed, rear toe tip on the ground
    lm = path.landmarks(_grid(path, "DSP"), phase="DSP")
    np.testing.assert_allclose(
        lm["heel_r"], np.tile([c["heel_r"], 0.0], (300, 1)), atol=CONTACT_TOL
    )
    if path.rear_toe == "flat":
        np.testing.assert_allclose(
            lm["toe_l"], np.tile([c["toe_l"], 0.0], (300, 1)), atol=CONTACT_TOL
        )
        np.testing.assert_allclose(lm["tip_l"][:, 1], 0.0, atol=CONTACT_TOL)
    else:  # the tip is pinned, the toe joint rises from the ground to l_toe sin(60 deg)
        tip = c["toe_l"] + path.subject.foot.toe_length
        np.testing.assert_allclose(lm["tip_l"], np.tile([tip, 0.0], (300, 1)), atol=CONTACT_TOL)
        rise = lm["toe_l"][:, 1]
        assert rise[0] == pytest.approx(0.0, abs=CONTACT_TOL) and np.all(np.diff(rise) >= 0)
        lift = path.subject.foot.toe_length * np.sin(np.radians(60.0))
        assert rise[-1] == pytest.approx(lift, rel=1e-9)
    # SSP_FF: stance heel fixed, stance toe joint on the ground
    lm = path.landmarks(_grid(path, "SSP_FF"), phase="SSP_FF")
    np.testing.assert_allclose(
        lm["heel_r"], np.tile([c["heel_r"], 0.0], (300, 1)), atol=CONTACT_TOL
    )
    np.testing.assert_allclose(lm["toe_r"], np.tile([c["toe_r"], 0.0], (300, 1)), atol=CONTACT_TOL)
    # SSP_FR: stance toe joint fixed, stance toe tip on the ground
    lm = path.landmarks(_grid(path, "SSP_FR"), phase="SSP_FR")
    np.testing.assert_allclose(lm["toe_r"], np.tile([c["toe_r"], 0.0], (300, 1)), atol=CONTACT_TOL)
    np.testing.assert_allclose(lm["tip_r"][:, 1], 0.0, atol=CONTACT_TOL)


def test_contact_velocities_vanish(path):
    """The contacts' velocities J(q) q' are zero (independent check through the dynamics model)."""
    model = PlanarHumanModel.from_subject(path.subject)
    rear = "toe_l" if path.rear_toe == "flat" else "tip_l"
    fixed = {"DSP": ("heel_r", rear), "SSP_FF": ("heel_r", "toe_r"), "SSP_FR": ("toe_r",)}
    for name, points in fixed.items():
        q, dq, _ = path.evaluate(_grid(path, name), phase=name)
        for point in points:
            v = model.point_velocity(point, q, dq)
            np.testing.assert_allclose(v, 0.0, atol=1e-9)


def test_s_is_hip_progress(path):
    s = np.linspace(0, 1, 501)
    q = path.q(s)
    np.testing.assert_allclose((q[:, 0] - path.x_initial) / path.step_length, s, atol=1e-12)


@pytest.mark.parametrize("name", PHASES)
def test_derivatives_match_finite_differences(path, name):
    s = _grid(path, name, 60)[2:-2]
    h = 1e-5
    q0, dq, ddq = path.evaluate(s, phase=name)
    qp = path.evaluate(s + h, phase=name)[0]
    qm = path.evaluate(s - h, phase=name)[0]
    # central differences: truncation h^2 q'''/6 (q''' reaches ~1e4 at the swing-correction
    # windows' edges, so up to ~2e-7), rounding ~1e-16 / h^2 ~ 1e-6 for the second difference
    np.testing.assert_allclose(dq, (qp - qm) / (2 * h), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(ddq, (qp - 2 * q0 + qm) / h**2, rtol=1e-4, atol=1e-3)
    dqp = path.evaluate(s + h, phase=name)[1]
    dqm = path.evaluate(s - h, phase=name)[1]
    np.testing.assert_allclose(ddq, (dqp - dqm) / (2 * h), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("name", PHASES)
def test_phase_end_points_use_their_own_phase_formulas(path, name):
    """At a phase's first and last points, q'' is the limit from inside that phase: one-sided
    second-order differences of q' from inside agree with it. The path is only C1 at the
    events (the stance foot lands flat, the heel rises), so the other phase's q'' differs by
    O(1) (the foot angle's q'' is 11.4 /1 in DSP at left toe-off and 0 in SSP_FF); evaluating
    an end point with the neighbour's formula puts a phantom constraint on ṡ² there that no
    grid refinement removes. Truncation ~h^2 q^(4) / 3 with h = 1e-5: well below atol."""
    _, a, b = next(p for p in path.phases if p[0] == name)
    h = 1e-5
    for end, sign in ((a, 1.0), (b, -1.0)):
        s = end + sign * h * np.arange(3)
        _, dq, ddq = path.evaluate(s, phase=name)
        one_sided = sign * (-3.0 * dq[0] + 4.0 * dq[1] - dq[2]) / (2.0 * h)
        np.testing.assert_allclose(
            ddq[0], one_sided, rtol=1e-4, atol=1e-3, err_msg=f"{name} at s = {end:.6f}"
        )


def test_configuration_is_continuous_across_phase_boundaries(path):
    for (a, _, end), (b, _, _) in zip(path.phases[:-1], path.phases[1:], strict=True):
        qa = path.q([end], phase=a)
        qb = path.q([end], phase=b)
        np.testing.assert_allclose(qa, qb, atol=1e-9, err_msg=f"{a} -> {b}")


def test_step_end_is_mirror_of_start(path):
    q0 = path.q([0.0], phase="DSP")[0]
    q1 = path.q([1.0], phase="SSP_FR")[0]
    expected = mirror(q0)
    expected[0] += path.step_length
    np.testing.assert_allclose(q1, expected, atol=1e-9)


def test_joint_angles_agree_with_dynamics_conventions(path):
    s = np.linspace(0, 1, 101)
    ours = path.joint_angles(s)
    theirs = dyn_joint_angles(path.q(s))
    from topp_human.dynamics import JOINTS

    for k, name in enumerate(JOINTS):
        np.testing.assert_allclose(ours[name], theirs[..., k], atol=1e-12)
    # derivative of the angles is the derivative of G q
    d = path.joint_angles(s, deriv=1)
    h = 1e-6
    fd = {
        k: (path.joint_angles(s[1:-1] + h)[k] - path.joint_angles(s[1:-1] - h)[k]) / (2 * h)
        for k in d
    }
    for k in d:
        np.testing.assert_allclose(d[k][1:-1], fd[k], atol=1e-5)


def test_landmarks_agree_with_dynamics_model(path):
    model = PlanarHumanModel.from_subject(path.subject)
    s = np.linspace(0, 1, 57)
    ours = path.landmarks(s)
    theirs = model.landmarks(path.q(s))
    for name, value in ours.items():
        np.testing.assert_allclose(value, theirs[name], atol=1e-12, err_msg=name)
    assert value.shape == (57, 2)


def test_knees_and_hip_are_well_conditioned(path):
    s = np.linspace(0, 1, 1001)
    ang = path.joint_angles(s)
    assert np.degrees(ang["knee_r"]).min() >= 5.0 - 1e-6
    z = path.q(s)[:, 1]
    assert 0.6 < z.min() and z.max() < 1.0


def test_default_reproduces_documented_step_length(path):
    # Winter (2009) Appendix A: stride 1.414 m, so a step of about 0.707 m; the paper uses 0.7 m.
    assert path.step_length == pytest.approx(0.707, abs=0.01)
    assert path.step_length == path.pattern_step_length


def test_requested_step_length_is_used():
    p = th.step_path(step_length=0.65)
    assert p.step_length == 0.65
    q = p.q(np.array([0.0, 1.0]))
    assert q[1, 0] - q[0, 0] == pytest.approx(0.65, abs=1e-12)


@pytest.mark.parametrize("bad", [-0.1, 0.0, float("nan"), "long"])
def test_bad_step_length_is_rejected(bad):
    with pytest.raises(th.ConfigError, match="step_length"):
        th.step_path(step_length=bad)


def test_unreachable_step_length_names_the_valid_range():
    with pytest.raises(th.PathError, match="valid range"):
        th.step_path(step_length=1.6)


@pytest.mark.parametrize("bad", [[-0.5], [1.5], [np.nan]])
def test_bad_s_is_rejected(path, bad):
    with pytest.raises(th.ConfigError, match="outside the valid range"):
        path.evaluate(bad)


def test_toppra_path_interface(path):
    ph = path.phase("SSP_FF")
    s = np.linspace(ph.s_start, ph.s_end, 5)
    np.testing.assert_array_equal(ph(s, 1), path.evaluate(s, phase="SSP_FF")[1])
    assert ph.dof == len(COORDINATES)
    np.testing.assert_array_equal(ph.path_interval, [ph.s_start, ph.s_end])


@pytest.mark.parametrize("pattern", ["winter2009", "winter1991"])
def test_builtin_patterns_build_valid_paths(pattern):
    p = th.step_path(pattern=pattern)
    assert "DSP" in p.summary()


def test_main_prints_summary(capsys):
    from topp_human.__main__ import main

    assert main([]) == 0
    out = capsys.readouterr().out
    assert "step length" in out and "SSP_FR" in out
