"""The step path: contacts that stay put, exact derivatives, continuity, periodicity, and the
fidelity to the pattern measured independently (joint angles rebuilt from the landmarks)."""

import numpy as np
import pytest

import topp_human as th
from topp_human.dynamics import PlanarHumanModel
from topp_human.dynamics import joint_angles as dyn_joint_angles
from topp_human.path import COORDINATES, PHASES, mirror

CONTACT_TOL = 1e-9  # [m] the requirement; the construction is exact up to rounding


@pytest.fixture(scope="module", params=["rolling", "flat"])
def path(request):
    """The default path (the rear foot rolls over its toe tip in DSP) and the paper's flat one."""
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


#: The contacts of each phase, as the paper describes them (Eqs. 1, 3, 5) with the rear toe's
#: contact as the data show (rolling) or as the paper has it (flat): (point, fixed axes).
EXPECTED_CONTACTS = {
    "rolling": {"DSP": [("heel_r", "xz"), ("tip_l", "xz")]},
    "flat": {"DSP": [("heel_r", "xz"), ("toe_l", "xz"), ("tip_l", "z")]},
    "both": {
        "SSP_FF": [("heel_r", "xz"), ("toe_r", "z")],
        "SSP_FR": [("toe_r", "xz"), ("tip_r", "z")],
    },
}


def _contacts(path):
    return {**EXPECTED_CONTACTS[path.rear_toe], **EXPECTED_CONTACTS["both"]}


def test_fixed_contacts_stay_put(path):
    """Each contact point keeps its position all phase long (landmarks from the dynamics model,
    independent of the path's own closures); z is on the ground, x where it was set down."""
    for name, points in _contacts(path).items():
        lm = path.landmarks(_grid(path, name), phase=name)
        for point, axes in points:
            xz = lm[point]
            np.testing.assert_allclose(xz[:, 1], 0.0, atol=CONTACT_TOL, err_msg=f"{name} {point} z")
            if "x" in axes:
                np.testing.assert_allclose(
                    xz[:, 0], xz[0, 0], atol=CONTACT_TOL, err_msg=f"{name} {point} x"
                )
                assert xz[0, 0] == pytest.approx(path.contacts[point], abs=CONTACT_TOL)
    # the stance foot lands on the heel strike point and the next step's rear foot is this one
    assert path.contacts["heel_r"] == 0.0
    foot = path.subject.foot
    assert path.contacts["toe_r"] == pytest.approx(foot.heel_back + foot.toe_forward, abs=1e-12)
    rear = "tip_l" if path.rear_toe == "rolling" else "toe_l"
    offset = foot.toe_length if path.rear_toe == "rolling" else 0.0
    assert path.contacts[rear] == pytest.approx(
        path.contacts["toe_r"] + offset - path.step_length, abs=1e-12
    )


def test_contact_velocities_vanish(path):
    """The contacts' velocities J(q) q' are zero (independent check through the dynamics model)."""
    model = PlanarHumanModel.from_subject(path.subject)
    for name, points in _contacts(path).items():
        q, dq, _ = path.evaluate(_grid(path, name), phase=name)
        for point, axes in points:
            v = model.point_velocity(point, q, dq)
            for k, axis in enumerate("xz"):
                if axis in axes:
                    np.testing.assert_allclose(v[:, k], 0.0, atol=1e-9, err_msg=f"{name} {point}")


def test_phase_specs_follow_the_contacts(path):
    """The equations of motion's unknowns derive from the phase table: the paper's actuators
    (hips, knees and ankles always; the toe joint whose toe link presses on the ground) and one
    force component per fixed axis of each contact."""
    toe = {"DSP": "toe_l", "SSP_FF": None, "SSP_FR": "toe_r"}
    for name, points in _contacts(path).items():
        spec = path.phase_spec(name)
        legs = {f"{j}_{s}" for s in "rl" for j in ("hip", "knee", "ankle")}
        assert set(spec.actuated) == legs | ({toe[name]} if toe[name] else set())
        assert set(spec.locked) == {"toe_r", "toe_l"} - set(spec.actuated)
        expected = {(p, a) for p, axes in points for a in axes}
        # the default feet also carry load along the sole from a pivot (its patch's edge)
        patches = {("fore_r", "z")} if name == "DSP" else set()
        patches |= {("hind_r", "z")} if name == "SSP_FR" else set()
        patches |= {("hind_l", "z")} if name == "DSP" and path.rear_toe == "flat" else set()
        # the rolling rear toe link turns about its tip: its patch's back edge
        patches |= {("toepad_l", "z")} if name == "DSP" and path.rear_toe == "rolling" else set()
        assert set(spec.contacts) == expected | patches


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


def test_closed_knee_is_flexed_and_the_hip_within_reach(path):
    """The rear leg's knee (closed by inverse kinematics in DSP) stays flexed, away from the
    singular straight knee; the hip is never higher than a straight leg on its ankle reaches."""
    g = path.geometry
    s = _grid(path, "DSP", 400)
    knee = path.joint_angles(s, phase="DSP")["knee_l"]
    assert np.degrees(knee).min() >= 5.0 - 1e-6
    s = np.linspace(0, 1, 1001)
    z = path.q(s)[:, 1]
    assert z.max() <= g.thigh + g.shank + g.ankle_height + 1e-9
    assert z.min() >= 0.8 * (g.thigh + g.shank)


def test_contacts_make_sense_and_the_swing_foot_clears_the_ground(path):
    """Heights from the dynamics model: a heel-pivoting front foot keeps its toes up, a
    toe-pivoting stance foot its heel up, the rolling rear toe joint stays above the ground, and
    the swing foot does not go through the floor (tolerance 1 mm, validation.LENGTH_TOLERANCE)."""
    tol = 1e-3
    lm = path.landmarks(_grid(path, "DSP"), phase="DSP")
    assert lm["toe_r"][:, 1].min() >= -tol  # front foot toes up
    if path.rear_toe == "rolling":
        assert lm["toe_l"][:, 1].min() >= -tol
    lm = path.landmarks(_grid(path, "SSP_FR"), phase="SSP_FR")
    assert lm["heel_r"][:, 1].min() >= -tol
    for name in ("SSP_FF", "SSP_FR"):
        lm = path.landmarks(_grid(path, name), phase=name)
        for point in ("heel_l", "toe_l", "tip_l"):
            assert lm[point][:, 1].min() >= -tol, (name, point)


def test_gait_phase_is_increasing_from_0_to_half(path):
    s = np.linspace(0.0, 1.0, 2001)
    phi = path.gait_phase(s)
    assert phi[0] == pytest.approx(0.0, abs=1e-12) and phi[-1] == pytest.approx(0.5, abs=1e-12)
    assert np.all(np.diff(phi) > 0.0)
    # the phase boundaries are the pattern's events
    for (name, _, end), event in zip(path.phases, ("left_toe_off", "right_heel_off"), strict=False):
        assert path.gait_phase([end])[0] == pytest.approx(path.events[event], abs=1e-12), name


def _independent_angles(path, s):
    """Joint angles rebuilt from landmark positions (segment directions), not from q."""
    lm = path.landmarks(s)

    def angle(a, b):
        d = lm[b] - lm[a]
        return np.arctan2(d[:, 1], d[:, 0])

    trunk = angle("hip", "shoulder")
    out = {}
    for side in "rl":
        thigh = angle("hip", f"knee_{side}")
        shank = angle(f"knee_{side}", f"ankle_{side}")
        sole = angle(f"heel_{side}", f"toe_{side}")
        out[f"hip_{side}"] = np.unwrap(thigh - trunk) + np.pi
        out[f"knee_{side}"] = np.unwrap(thigh - shank)
        out[f"ankle_{side}"] = np.unwrap(sole - shank) - 0.5 * np.pi
    return out


def _pattern_reference(path, phi):
    ch = path.pattern.channels
    even = ch["trunk"].even()
    ref = {}
    for side, shift in (("r", 0.0), ("l", 0.5)):
        p = phi + shift
        hip = ch["hip"](p)
        if path.hip_reference == "thigh":  # the pattern's thigh measured from its even trunk
            hip = hip + ch["trunk"](p) - even(p)
        ref[f"hip_{side}"] = hip
        ref[f"knee_{side}"] = ch["knee"](p)
        ref[f"ankle_{side}"] = ch["ankle"](p)
    return ref


def test_fidelity_table_matches_an_independent_measurement(path):
    """StepPath.fidelity() against angles rebuilt from the landmarks and the pattern's channels
    read directly: RMS and max agree to 1e-6 rad (the same points, the same trapezoid)."""
    s = np.linspace(0.0, 1.0, 2001)
    got = _independent_angles(path, s)
    ref = _pattern_reference(path, path.gait_phase(s))
    table = path.fidelity()
    for name, value in got.items():
        dev = value - ref[name]
        dev = (dev + np.pi) % (2 * np.pi) - np.pi
        rms = np.sqrt(np.sum(0.5 * (dev[1:] ** 2 + dev[:-1] ** 2) * np.diff(s)))
        row = table[name]
        assert row.rms == pytest.approx(rms, abs=1e-6), name
        assert row.max == pytest.approx(np.abs(dev).max(), abs=1e-6), name


def test_default_path_meets_the_fidelity_target():
    """The fidelity targets on the default subject at the pattern's own step length (measured
    independently, as in the test above): every knee and ankle angle within 5 deg RMS and 12
    deg max of the pattern, and the anatomical hips (thigh relative to trunk, what the default
    path follows) within 12 deg max but only 7 deg RMS: the stance hip inherits the recorded
    trunk's once-per-stride swing, which a mirror-symmetric step cannot follow (the test below
    and docs/dynamic-consistency.md). The kinematic path, which follows the thigh's angle, meets
    5 deg RMS at every joint against that reference."""
    from topp_human.path.step_path import path_fit_arguments

    s = np.linspace(0.0, 1.0, 2001)
    for path, hip_rms in (
        (th.step_path(), 7.0),
        (th.step_path(**path_fit_arguments("kinematic")), 5.0),
    ):
        got = _independent_angles(path, s)
        ref = _pattern_reference(path, path.gait_phase(s))
        for name, value in got.items():
            dev = np.degrees(value - ref[name])
            bound = hip_rms if name.startswith("hip") else 5.0
            assert np.sqrt(np.mean(dev**2)) <= bound, (path.hip_reference, name)
            assert np.abs(dev).max() <= 12.0, (path.hip_reference, name)


def test_the_recorded_hip_channel_differs_by_the_trunk_lines_swing():
    """Why the hip is compared with the pattern's thigh: a mirror-symmetric step shares one
    trunk, so hip_r - hip_l = thigh_r - thigh_l, while the pattern's recorded hips differ from
    its thighs' spread by trunk(phi) - trunk(phi + 0.5), the once-per-stride swing of Winter's
    trunk line (up to 18 deg). No symmetric path can follow both."""
    pattern = th.step_path().pattern
    ch = pattern.channels
    phi = np.linspace(0.0, 0.5, 501)
    thigh_spread = (ch["trunk"](phi) + ch["hip"](phi)) - (
        ch["trunk"](phi + 0.5) + ch["hip"](phi + 0.5)
    )
    hip_spread = ch["hip"](phi) - ch["hip"](phi + 0.5)
    gap = np.degrees(np.abs(thigh_spread - hip_spread))
    assert gap.max() > 15.0  # the two cannot both be matched within the 12 deg target
    path = th.step_path()
    s = np.linspace(0, 1, 501)
    a = path.joint_angles(s)
    phi_s = path.gait_phase(s)
    model_spread = a["hip_r"] - a["hip_l"]
    q = path.q(s)
    np.testing.assert_allclose(model_spread, q[:, 3] - q[:, 7], atol=1e-12)  # = thigh spread
    recorded = ch["hip"](phi_s) - ch["hip"](phi_s + 0.5)
    assert np.degrees(np.abs(model_spread - recorded)).max() > 12.0


def test_default_reproduces_documented_step_length(path):
    # Winter (2009) Appendix A: stride 1.414 m, so a step of about 0.707 m; the paper uses 0.7 m.
    assert path.step_length == pytest.approx(0.707, abs=0.01)
    assert path.step_length == path.pattern_step_length


def test_paths_are_cached_and_shared_by_strength_variants():
    a = th.step_path(th.Subject.default())
    b = th.step_path(th.Subject(strength_scale={"ankle_plantarflexion": 1.5}))
    assert b.parameters is a.parameters  # same lengths: the same fit
    assert b.subject.strength.scale != a.subject.strength.scale
    c = th.step_path(th.Subject(height=1.80))
    assert c.parameters is not a.parameters


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"rear_toe": "bent"}, "rear_toe"), ({"hip_reference": "pelvis"}, "hip_reference"),
     ({"fit_options": {"samples": 3}}, "fit_options")],
)  # fmt: skip
def test_bad_path_options_are_rejected(kwargs, match):
    with pytest.raises(th.ConfigError, match=match):
        th.step_path(**kwargs)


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


def test_path_command_prints_summary_and_fidelity(capsys):
    from topp_human.__main__ import main

    assert main(["path"]) == 0
    out = capsys.readouterr().out
    assert "step length" in out and "SSP_FR" in out
    assert "fidelity to the pattern" in out and "hip_r (recorded)" in out


def test_shipped_warm_start_is_current_and_reaches_the_cold_fit():
    """The shipped warm start (topp_human/data/path_warm_starts.json) matches the current
    formulas and fit options: for the default subject a warm-started fit lands on the path of
    a cold fit (the fit stops at a relative cost change of 1e-6, FitOptions.tolerance, so the
    paths agree to 2e-4 rad or m and the costs to 1e-6) in a few evaluations; for another body
    the warm start reaches a cost no higher than a cold start's (the dynamic fit has more than
    one local minimum: from the default subject's fit the 1.85 m subject lands lower, cost
    6.61 against 6.86 cold). If this fails after a change to the path or the fit, regenerate
    the file with
    ``python tools/write_warm_starts.py``."""
    from topp_human.path import StepPath

    s = np.linspace(0.0, 1.0, 401)
    subject = th.Subject.default()
    warm = StepPath(subject, th.step_path().pattern, None)
    cold = StepPath(subject, warm.pattern, None, warm=False)
    assert warm.fit.cost == pytest.approx(cold.fit.cost, rel=1e-6)
    np.testing.assert_allclose(warm.q(s), cold.q(s), atol=2e-4)
    assert warm.fit.evaluations <= 10  # the default subject starts at its own fit
    other = th.Subject(height=1.85, mass=80.0)
    warm = StepPath(other, warm.pattern, None)
    cold = StepPath(other, warm.pattern, None, warm=False)
    assert warm.fit.cost <= cold.fit.cost * (1 + 1e-6)
